//! The picture controls every radar has (MSC.192(79) §5.8–5.10): gain, sea clutter (manual or
//! automatic) and rain clutter (differentiation).
//!
//! On the simulated radar they act inside its own processing chain, before the spoke is sent
//! (`core::sim::video`), as a real radar's controls act in the radar. A recording or a live
//! radar has been processed already by the radar that sent it: there they act on the display
//! side, on the echoes as drawn — [`PictureControls::display_thresholds`] gives the threshold per
//! range cell the sweep and the echo trails use, and [`PictureControls::rain_cells`] the
//! differentiator's length. Either way the state and level are shown, with where they act.

use super::PolarImage;
use serde::{Deserialize, Serialize};

/// Sea clutter: automatic (the radar or the display measures the clutter) or a manual level.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "mode")]
pub enum SeaControl {
    Auto,
    /// 0 … 100.
    Manual {
        level: f64,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PictureControls {
    /// 0 … 100; 50 is the radar's own setting.
    pub gain: f64,
    pub sea: SeaControl,
    /// 0 (off) … 100.
    pub rain: f64,
}

impl Default for PictureControls {
    fn default() -> Self {
        PictureControls {
            gain: 50.0,
            sea: SeaControl::Auto,
            rain: 0.0,
        }
    }
}

/// The display's echo threshold at gain 50: what it drew before it had controls.
pub const DISPLAY_THRESHOLD: f64 = 35.0;
/// Manual sea clutter acts out to this range at full level, metres (the clutter of a small
/// ship's radar is gone by about 2 NM).
const SEA_RANGE_M: f64 = 3700.0;

impl PictureControls {
    /// "GAIN 50  SEA AUTO  RAIN OFF"
    pub fn describe(&self) -> String {
        let sea = match self.sea {
            SeaControl::Auto => "AUTO".to_string(),
            SeaControl::Manual { level } => format!("{level:.0}"),
        };
        let rain = if self.rain <= 0.0 { "OFF".to_string() } else { format!("{:.0}", self.rain) };
        format!("GAIN {:.0}  SEA {sea}  RAIN {rain}", self.gain)
    }

    /// The simulated radar's gain floor, echo units, for its default of `floor_at_50`: each 25
    /// steps of gain halve or double it.
    pub fn gain_floor(&self, floor_at_50: f32) -> f32 {
        floor_at_50 * 2f32.powf(((50.0 - self.gain) / 25.0) as f32)
    }

    /// How many cells back the rain differentiator looks (0: off): up to 12.
    pub fn rain_cells(&self) -> usize {
        (self.rain.clamp(0.0, 100.0) / 100.0 * 12.0).round() as usize
    }

    /// Display-side: the echo threshold (0 … 255) in each range cell of `image` — the gain's
    /// base, raised near own ship by a manual sea level along an STC curve. Automatic sea on
    /// the display side is the radar's own automatic, which the picture has been through already:
    /// nothing is added (a display-side estimate of the clutter takes land, which covers many
    /// bearings at one range in a harbour, for clutter, and cut it).
    pub fn display_thresholds(&self, image: &PolarImage) -> Vec<u8> {
        let base = (DISPLAY_THRESHOLD + (50.0 - self.gain) * 2.4).clamp(0.0, 250.0);
        let cell_m = image.range_m / image.cells.max(1) as f64;
        let mut out = vec![base as u8; image.cells];
        match self.sea {
            SeaControl::Manual { level } => {
                let reach = SEA_RANGE_M * (level / 100.0).sqrt();
                for (j, t) in out.iter_mut().enumerate() {
                    let r = (j as f64 + 0.5) * cell_m;
                    if r < reach {
                        let stc = 220.0 * (level / 100.0) * (1.0 - r / reach).powi(2);
                        *t = (base + stc).min(250.0) as u8;
                    }
                }
            }
            SeaControl::Auto => {}
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Manual sea raises the threshold along its curve, near own ship and not far out; gain moves
    /// the base; automatic adds nothing on the display side.
    #[test]
    fn manual_sea_follows_its_curve_and_gain_moves_the_base() {
        let img = PolarImage::new(512, 256, 6000.0);
        let auto = PictureControls::default().display_thresholds(&img);
        assert!(auto.iter().all(|&t| t == DISPLAY_THRESHOLD as u8), "automatic: the radar's own, nothing added");
        let manual = PictureControls {
            sea: SeaControl::Manual { level: 60.0 },
            ..Default::default()
        }
        .display_thresholds(&img);
        assert!(manual[5] > manual[60] && manual[60] > manual[200], "the STC curve falls with range");
        assert_eq!(manual[255], DISPLAY_THRESHOLD as u8, "no sea control far out");
        let low_gain = PictureControls {
            gain: 20.0,
            ..Default::default()
        }
        .display_thresholds(&img);
        assert!(low_gain[200] > auto[200]);
        let high_gain = PictureControls {
            gain: 80.0,
            ..Default::default()
        }
        .display_thresholds(&img);
        assert!(high_gain[200] < auto[200]);
        assert_eq!(PictureControls::default().describe(), "GAIN 50  SEA AUTO  RAIN OFF");
        assert_eq!(
            PictureControls {
                rain: 100.0,
                ..Default::default()
            }
            .rain_cells(),
            12
        );
        assert!(
            (PictureControls {
                gain: 75.0,
                ..Default::default()
            }
            .gain_floor(68.0)
                - 34.0)
                .abs()
                < 1e-3
        );
    }
}
