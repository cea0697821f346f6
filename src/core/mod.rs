//! Lookout's headless core: every algorithm, no UI.
//!
//! # Brief overview
//! Sources ([`sim::Sim`], recordings, live feeds) produce timestamped [`sensors::SensorEvent`]s;
//! the [`engine::Engine`] turns them, with the navigator's [`sensors::Command`]s, into an
//! immutable [`engine::Picture`] that the UI draws. Around it:
//! [`geo`] (WGS84, local plane), [`nmea`] (IEC 61162-1 in/out), [`route`] (RTZ, corridor),
//! [`chart`] (coastline, land raster), [`radar`] (polar image), [`voyage`] (SQLite recording).
//!
//! Nothing here imports egui, eframe, wgpu, winit or rfd (`tests/layering.rs` checks).

pub mod acquisition;
pub mod ais;
pub mod alerts;
pub mod ata;
pub mod capture;
pub mod chart;
pub mod csvutil;
pub mod debrief;
pub mod drill;
pub mod engine;
pub mod fix;
pub mod geo;
pub mod gnss;
pub mod import;
pub mod library;
pub mod monitor;
pub mod nmea;
pub mod own_ship;
pub mod picture;
pub mod radar;
pub mod relpos;
pub mod replay;
pub mod report;
pub mod rng;
pub mod route;
pub mod sensors;
pub mod session;
pub mod sim;
pub mod time;
pub mod truth;
pub mod voyage;
