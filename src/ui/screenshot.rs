//! `gui --screenshot OUT.png`: the window's frame rendered off-screen, for tests, the README's
//! pictures and bug reports. The app is the real one and the frame goes through the same
//! egui-wgpu renderer and radar paint callback as the window (egui_kittest's wgpu harness); only
//! the clock is fixed, so the same arguments give the same picture.

use super::LookoutApp;
use crate::core::drill::{DrillSetup, open_drill};
use crate::core::radar_tools::view_file::ViewSettings;
use crate::core::replay::Replay;
use anyhow::Context;
use std::path::{Path, PathBuf};

/// What the frame shows.
pub struct Screenshot {
    pub view: Option<ViewSettings>,
    /// ENC cells to show, with the session's own where it has one.
    pub enc: Option<std::sync::Arc<crate::core::enc::cell_set::CellSet>>,
    /// The window's size, points.
    pub size: (f32, f32),
    /// Simulated (or replayed) seconds before the frame.
    pub run_s: f64,
    /// A trial manoeuvre in progress: course, speed, delay in minutes, planned a minute before
    /// the frame.
    pub trial: Option<(f64, f64, f64)>,
    pub instructor: bool,
    /// The developer's inspector open from the start, on this track if one is named.
    pub inspector: Option<Option<u32>>,
}

pub enum ShotSource {
    Drill(DrillSetup),
    /// A voyage database, or a capture or NMEA log (imported beside itself), and the voyage.
    Replay(PathBuf, Option<i64>),
}

/// Simulated seconds per frame: a sweep of the drill's radar is 2.5 s, so ten frames a sweep.
const STEP_S: f64 = 0.25;

pub fn screenshot(source: ShotSource, shot: &Screenshot, out: &Path) -> anyhow::Result<()> {
    let mut h = match source {
        ShotSource::Drill(setup) => {
            // a first run of a scenario builds its library of earlier voyages: a minute or two
            let mut said = false;
            let progress = |done: usize, total: usize| {
                if !said && done < total {
                    eprintln!("building the library of earlier voyages for this drill ({total} voyages, once)…");
                    said = true;
                }
            };
            let drill = open_drill(&setup, progress, |n| eprintln!("{n}"))?;
            let instructor = shot.instructor;
            harness(shot).build_eframe(move |cc| {
                let mut app = LookoutApp::new(cc, drill);
                app.set_instructor(instructor);
                app
            })
        }
        ShotSource::Replay(recording, voyage) => {
            // a capture or an NMEA log is imported beside itself first, as the window does
            let db = crate::core::replay::voyage_for(&recording, |_| {})?;
            let replay = Replay::open(&db, voyage)?;
            harness(shot).build_eframe(move |cc| LookoutApp::with_replay(cc, replay))
        }
    };
    h.state_mut().fixed_step_s = Some(STEP_S);
    if let Some(track) = shot.inspector {
        h.state_mut().open_inspector(track);
    }
    if let Some(v) = &shot.view {
        h.state_mut().set_view(v.clone());
    }
    if let Some(cells) = &shot.enc {
        h.state_mut().open_enc(cells.clone());
    }
    let trial_at_s = shot.run_s - 60.0;
    let steps = (shot.run_s / STEP_S).ceil().max(2.0) as usize;
    for k in 0..steps {
        h.step();
        if let (Some((c, s, d)), true) = (shot.trial, (k as f64 * STEP_S) >= trial_at_s && h.state().tools.trial.is_none()) {
            let app = h.state_mut();
            app.tools.trial_draft = super::tools::TrialDraft {
                course_deg: c,
                speed_kn: s,
                delay_min: d,
            };
            let pic = app.picture();
            app.toggle_trial(&pic);
        }
    }
    h.state_mut().paused = true;
    h.run_steps(2);
    let image = h.render().map_err(|e| anyhow::anyhow!("rendering the frame off-screen: {e}"))?;
    image.save(out).with_context(|| format!("writing {}", out.display()))?;
    Ok(())
}

fn harness(shot: &Screenshot) -> egui_kittest::HarnessBuilder<LookoutApp> {
    egui_kittest::Harness::builder()
        .with_size(egui::vec2(shot.size.0, shot.size.1))
        .with_pixels_per_point(1.0)
        .wgpu()
}
