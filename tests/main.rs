//! Integration tests, one binary (linking the eframe stack once):
//! - `cli`: the `lookout` verbs as a user runs them, bad input included;
//! - `monitor`: route monitoring on simulated voyages with ground truth;
//! - `fix`: radar-fix matching on simulated radar pictures with ground truth;
//! - `ui`: the real app off-screen through egui_kittest on wgpu (software Vulkan/GL here);
//! - `route_land`: the shipped route and its corridor against the real coastline;
//! - `layering`: `src/core` stays headless.

mod ais;
mod ata;
mod cli;
mod fix;
mod flood;
mod gnss;
mod import;
mod layering;
mod live;
mod monitor;
mod replay;
mod route_land;
mod ui;
mod util;
