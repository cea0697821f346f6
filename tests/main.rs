//! Integration tests, one binary (linking the eframe stack once), a module per area:
//! - `ais`: AIS targets on the drill associated with the radar tracks of the same ships;
//! - `ata`: tracking from the drill's radar video against the truth, minute by minute;
//! - `cli`: the `lookout` verbs as a user runs them, bad input included;
//! - `fix`: radar-fix matching on simulated radar pictures with ground truth, and the drill's fix;
//! - `fleet`: the fleet library on a real PostgreSQL + PostGIS (push, pull, the monitor and the
//!   radar fix from the server, roles, TLS, a cut connection);
//! - `gnss`: GNSS integrity on the drill's faults and on real NMEA logs;
//! - `gnss_faults`: a jump and a loss put into real NMEA logs, found within their limits;
//! - `import`: real captures and logs into voyage databases, bad input included;
//! - `import_tcp`: NMEA over TCP in captures built here (reordered, retransmitted, lost
//!   segments) and the real capture's TCP flows;
//! - `inspect`: the developer's inspector on a recording where a target fades: the reasons
//!   `lookout inspect` prints and the picture's, the same;
//! - `layering`: the layers of DESIGN.md and the size of the code's units;
//! - `live`: live sources and outputs end to end, over real sockets;
//! - `monitor`: route monitoring on simulated voyages with ground truth;
//! - `radar_tracks`: real radar captures through the whole engine: head-up scans and tracks
//!   without position or heading, the moored 4G's still echoes, the HALO20's range changes;
//! - `radar_tools`: the operator's tools (EBL/VRM, orientation, motion, palettes, trial) in the
//!   real app, checked on the readouts and the rendered pixels;
//! - `regressions`: moments saved from replays (`tests/regressions/`), each replayed to the same
//!   picture, and the saving itself;
//! - `replay`: replay, seeking and stepping, recordings read while written, `kill -9`;
//! - `route_land`: the shipped route and its corridor against the real coastline;
//! - `ui`: the real app off-screen through egui_kittest on wgpu (software Vulkan/GL here);
//! - `util`: shared fixtures (the `lookout` command, scenarios, AIS sentences, a truth sink).
//!
//! The flooded-feed test is a binary of its own (`tests/flood.rs`): its counting allocator
//! would otherwise wrap every test here.

mod ais;
mod ata;
mod chesapeake;
mod cli;
mod enc;
mod fix;
mod fleet;
mod gnss;
mod gnss_faults;
mod import;
mod import_tcp;
mod inspect;
mod layering;
mod live;
mod monitor;
mod radar_tools;
mod radar_tracks;
mod regressions;
mod replay;
mod route_land;
mod ui;
mod util;
