//! Lookout's headless core: every algorithm, no UI.
//!
//! # Brief overview
//! A [`session::Session`] feeds a source's inputs — the simulator ([`drill`]), a recording
//! ([`replay`]) or live sensors (`crate::live`) — to the [`engine::Engine`], which says what
//! each event changed ([`picture::Changes`]) and makes the immutable [`picture::Picture`] the UI
//! draws; the session hands both to its sinks (the [`voyage`] recorder, the NMEA output).
//!
//! The algorithms know nothing of the engine, the store or the simulator: [`nmea`], [`route`],
//! [`chart`], [`radar`], [`ata`] with [`acquisition`], [`ais`], [`alerts`], [`gnss`] with
//! [`own_ship`], [`monitor`], [`fix`], [`relpos`], [`capture`], on the base data of [`time`],
//! [`sensors`], [`geo`] and [`truth`]. `docs/ARCHITECTURE.md` is the map.
//!
//! Nothing here imports egui, eframe, wgpu, winit or rfd, or opens a socket
//! (`tests/layering.rs` checks, with the other layer rules).

pub mod acquisition;
pub mod ais;
pub mod alerts;
pub mod ata;
pub mod capture;
pub mod chart;
pub mod csvutil;
pub mod current;
pub mod debrief;
pub mod dirs;
pub mod drill;
pub mod enc;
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
pub mod radar_tools;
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
