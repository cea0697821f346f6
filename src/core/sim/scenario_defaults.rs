//! The defaults of the scenario file's keys (serde's `default = "…"`).

pub(super) fn d_turn() -> f64 {
    1.0
}
pub(super) fn d_accel() -> f64 {
    0.05
}
pub(super) fn d_max_speed() -> f64 {
    16.0
}
pub(super) fn d_draught() -> f64 {
    3.0
}
pub(super) fn d_ukc() -> f64 {
    1.0
}
pub(super) fn d_length() -> f64 {
    45.0
}
pub(super) fn d_sigma() -> f64 {
    2.5
}
pub(super) fn d_tau() -> f64 {
    60.0
}
pub(super) fn d_white() -> f64 {
    1.0
}
pub(super) fn d_hdop() -> f32 {
    0.9
}
pub(super) fn d_sats() -> u32 {
    9
}
pub(super) fn d_spokes() -> u16 {
    2048
}
pub(super) fn d_cells() -> usize {
    1024
}
pub(super) fn d_rpm() -> f64 {
    24.0
}
pub(super) fn d_range() -> f64 {
    6.0
}
pub(super) fn d_beam() -> f64 {
    1.8
}
pub(super) fn d_pulse() -> f64 {
    40.0
}
pub(super) fn d_clutter() -> f64 {
    0.5
}
pub(super) fn d_wind() -> f64 {
    315.0
}
pub(super) fn d_noise() -> f64 {
    10.0
}
pub(super) fn d_target_turn() -> f64 {
    0.5
}

pub(super) fn d_leeway() -> f64 {
    0.03
}

pub(super) fn d_one() -> f64 {
    1.0
}

pub(super) fn d_eddies() -> f64 {
    0.1
}

pub(super) fn d_speed_factor() -> f64 {
    1.0
}
