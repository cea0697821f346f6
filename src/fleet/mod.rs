//! A fleet's library of earlier voyages on PostgreSQL + PostGIS.
//!
//! One ship's own library is a voyage database (SQLite, `core::voyage`) and stays the default. A
//! fleet — a ferry company, a pilot service, a training centre — keeps the voyages and the
//! geo-referenced radar frames of all its ships and simulators on one server, and every ship
//! draws from it:
//!
//! - [`connect`]: the URL (argument or `LOOKOUT_LIBRARY_URL`), the password (only from
//!   `PGPASSWORD` or the password file) and TLS;
//! - [`schema`]: the server's tables (schema `lookout`), versioned and migrated by the program; a
//!   server with a newer schema is refused;
//! - [`push`]: whole voyages sent from a voyage database in one transaction each; a voyage keeps
//!   a stable id, so pushing it again changes nothing;
//! - [`query`]: what the route monitor (the history area) and the radar fix (the frame to match)
//!   ask at sea, answered by SQL on spatial indexes rather than by pulling everything;
//! - [`pull`]: the voyages of a route (and the frames near a place) into a local voyage database,
//!   for when the ship is offline; the monitor and the fix ask that local library first.
//!
//! This is I/O, like [`crate::live`]: the core knows only the [`HistorySource`] and
//! [`FrameSource`] traits these implement.
//!
//! [`HistorySource`]: crate::core::monitor::HistorySource
//! [`FrameSource`]: crate::core::fix::FrameSource

pub mod connect;
pub mod pull;
pub mod push;
pub mod query;
pub mod schema;

pub use connect::{Server, URL_ENV, is_server_url, resolve_url};
pub use query::{FleetFrames, FleetHistory, open_sources};

use crate::core::voyage::VoyageError;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum FleetError {
    /// Said as it is: a bad URL, a password where none belongs, TLS that cannot be set up, a
    /// pulled file that cannot be moved into place.
    #[error("{0}")]
    Said(String),
    // `cause`, not `source`: its words are in the message already, and a chain would repeat them
    #[error("fleet library {at}: {what}: {}", describe(cause))]
    Sql { at: String, what: String, cause: postgres::Error },
    #[error("fleet library {at}: {why}")]
    Library { at: String, why: String },
    #[error(transparent)]
    Voyage(#[from] VoyageError),
}

/// The server's own words (its message, detail and hint), or the client's error with its causes.
pub(crate) fn describe(e: &postgres::Error) -> String {
    if let Some(db) = e.as_db_error() {
        let mut s = db.message().to_owned();
        if let Some(d) = db.detail() {
            s += &format!(" ({d})");
        }
        if let Some(h) = db.hint() {
            s += &format!("; {h}");
        }
        return s;
    }
    let mut s = e.to_string();
    let mut cause = std::error::Error::source(e);
    while let Some(c) = cause {
        let c_text = c.to_string();
        if !s.contains(&c_text) {
            s += &format!(": {c_text}");
        }
        cause = c.source();
    }
    s
}

impl FleetError {
    pub(crate) fn sql(at: &str, what: impl Into<String>) -> impl FnOnce(postgres::Error) -> FleetError {
        let (at, what) = (at.to_owned(), what.into());
        move |cause| FleetError::Sql { at, what, cause }
    }
}
