//! The navigator's view on the app: the view file and the stored view, the keyboard, the range
//! scale and the trial manoeuvre.

use super::RANGE_SCALES;
use super::app::LookoutApp;
use super::palette::Palette;
use super::tools::KeyAction;
use crate::core::geo::NM_M;
use crate::core::picture::Picture;
use crate::core::radar_tools::view_file::{MessageLanguage, ViewSettings};
use crate::core::radar_tools::{CourseUp, Motion};
use crate::core::sensors::Command;

impl LookoutApp {
    /// Takes the view the window's storage kept from the last run. One that no longer reads (an
    /// older program's) is left, and the defaults stand.
    pub fn restore(&mut self, storage: &dyn eframe::Storage) {
        if let Some(v) = storage
            .get_string(super::VIEW_STORAGE_KEY)
            .and_then(|s| ViewSettings::parse(&s, "the stored view").ok())
        {
            self.set_view(v);
        }
    }

    /// Where a position is drawn in the chart view now (for tests that click it).
    pub fn screen_of(&self, p: crate::core::geo::LatLon) -> egui::Pos2 {
        let plane = crate::ui::chart::display_plane(&self.picture());
        self.view.to_screen(plane.to_local(p))
    }

    /// The ENC's areas moved to the screen on the CPU each frame, not kept on the GPU: the
    /// path a window without wgpu takes, for comparing the two.
    pub fn set_enc_on_cpu(&mut self, on: bool) {
        self.geometry.enc_on_cpu = on;
    }

    /// Whether the last frame drew the ENC's areas on the GPU (`None`: no ENC shown).
    pub fn enc_areas_on_gpu(&self) -> Option<bool> {
        self.geometry.enc.as_ref().map(|e| e.on_gpu)
    }

    /// Shows the ENC cells the navigator opened, with the session's own where it has one.
    pub fn open_enc(&mut self, cells: std::sync::Arc<crate::core::enc::cell_set::CellSet>) {
        self.geometry.open_enc(cells);
        // a pick report names cells by their place in the set, which is another now
        self.tools.picked = None;
    }

    /// Takes a view: orientation, motion, palette, markers, the vector settings and the range.
    pub fn set_view(&mut self, v: ViewSettings) {
        self.target_settings.vector_min = v.vector_min;
        self.target_settings.relative_vectors = v.relative_vectors;
        if let Some(r) = v.range_nm {
            self.range_idx = super::scale_for(r * NM_M * 0.95);
            self.set_range_command();
            self.view.fit_radius(RANGE_SCALES[self.range_idx].range_nm * NM_M);
        }
        self.palette = Palette::for_view(v.palette, v.brightness);
        self.course_up = CourseUp::default();
        let pic = self.picture();
        if v.cpa_limit_nm.is_some() || v.tcpa_limit_min.is_some() {
            let cpa_m = v.cpa_limit_nm.map_or(pic.targets.cpa_limit_m, |c| c * NM_M);
            let tcpa_s = v.tcpa_limit_min.map_or(pic.targets.tcpa_limit_s, |t| t * 60.0);
            self.mode.session_mut().command(&Command::SetCpaLimits { cpa_m, tcpa_s });
        }
        if let Some(l) = v.language {
            let korean = l == MessageLanguage::Korean;
            if korean != (pic.language == crate::core::monitor::Language::Korean) {
                self.mode.session_mut().command(&Command::SetLanguage { korean });
            }
        }
        self.follow = true;
        self.view_settings = v;
    }

    /// The view as it is now, for the view file and the stored settings.
    pub fn view(&self) -> ViewSettings {
        let pic = self.picture();
        let korean = pic.language == crate::core::monitor::Language::Korean;
        ViewSettings {
            cpa_limit_nm: Some((pic.targets.cpa_limit_m / NM_M * 1000.0).round() / 1000.0),
            tcpa_limit_min: Some((pic.targets.tcpa_limit_s / 60.0 * 1000.0).round() / 1000.0),
            language: Some(if korean { MessageLanguage::Korean } else { MessageLanguage::English }),
            vector_min: self.target_settings.vector_min,
            relative_vectors: self.target_settings.relative_vectors,
            range_nm: Some(RANGE_SCALES[self.range_idx].range_nm),
            ..self.view_settings.clone()
        }
    }

    /// Loads a view file, or saves the view to one, chosen with a file dialog.
    pub(super) fn view_file_dialog(&mut self, load: bool) {
        let dialog = rfd::FileDialog::new().add_filter("View (TOML)", &["toml"]);
        let result = if load {
            dialog.pick_file().map(|path| ViewSettings::load(&path).map(|v| self.set_view(v)))
        } else {
            dialog.set_file_name("view.toml").save_file().map(|path| self.view().save(&path))
        };
        if let Some(Err(e)) = result {
            self.open_error = Some(e.to_string());
        }
    }

    /// The range scale `i`: the drill's radar takes it, the view fits it.
    pub(super) fn set_range_scale(&mut self, i: usize) {
        self.range_idx = i.min(RANGE_SCALES.len() - 1);
        self.set_range_command();
        self.view.fit_radius(RANGE_SCALES[self.range_idx].range_nm * NM_M);
        self.follow = true;
    }

    /// A key the navigator pressed.
    pub(super) fn key(&mut self, k: KeyAction) {
        let pic = self.picture();
        let plane = crate::ui::chart::display_plane(&pic);
        let frame = super::chart::own_frame(&pic, plane);
        match k {
            KeyAction::RangeUp | KeyAction::RangeDown => {
                let i = if k == KeyAction::RangeUp {
                    (self.range_idx + 1).min(RANGE_SCALES.len() - 1)
                } else {
                    self.range_idx.saturating_sub(1)
                };
                self.set_range_scale(i);
            }
            KeyAction::SelectEbl | KeyAction::SelectVrm => {
                if let Some(f) = frame {
                    self.tools
                        .select(k == KeyAction::SelectEbl, &mut self.view_settings, &f, RANGE_SCALES[self.range_idx].range_nm);
                }
            }
            KeyAction::Nudge(steps) => self.tools.nudge(steps, &mut self.view_settings),
            KeyAction::Acknowledge => {
                if let Some(a) = pic.alerts.first() {
                    let c = Command::AcknowledgeAlert { key: a.key.clone() };
                    self.mode.session_mut().command(&c);
                }
            }
            KeyAction::Orientation => {
                self.view_settings.orientation = self.view_settings.orientation.next();
                self.course_up.reset(pic.own_ship.heading_deg);
            }
            KeyAction::ResetCourseUp => self.course_up.reset(pic.own_ship.heading_deg),
            KeyAction::Motion => {
                self.view_settings.motion = match self.view_settings.motion {
                    Motion::Relative => Motion::True,
                    Motion::True => Motion::Relative,
                };
                self.follow = true;
            }
            KeyAction::Palette => self.view_settings.palette = self.view_settings.palette.next(),
            KeyAction::Rings => self.view_settings.range_rings = !self.view_settings.range_rings,
            KeyAction::Help => self.tools.help_open = !self.tools.help_open,
            KeyAction::TrialToggle => self.toggle_trial(&pic),
        }
    }

    /// Starts the trial manoeuvre from its draft, or ends it.
    /// Only on the chart: in the radar's own frame the tracks' velocities are relative and own
    /// ship's course unknown, so a trial course means nothing there.
    pub fn toggle_trial(&mut self, pic: &Picture) {
        let running = matches!((self.tools.trial, pic.time), (Some(t), Some(now)) if t.running(now));
        self.tools.trial = match (running, pic.time) {
            (false, Some(now)) if pic.radar.frame.on_chart() => {
                let d = self.tools.trial_draft;
                Some(crate::core::radar_tools::encounter::TrialManoeuvre {
                    course_deg: d.course_deg,
                    speed_kn: d.speed_kn,
                    delay_s: d.delay_min * 60.0,
                    planned_at: now,
                })
            }
            _ => None,
        };
    }

    /// A library built behind the drill is attached once it is ready.
    pub(super) fn poll_library(&mut self) {
        let Some(done) = self.library_job.as_mut().and_then(|j| j.poll()) else {
            return;
        };
        self.library_job = None;
        match (done, &mut self.mode) {
            (Ok(library), crate::ui::Mode::Drill { session, .. }) => {
                eprintln!("library of earlier voyages: {}", library.path.display());
                session.attach_library(library);
            }
            (Ok(_), _) => {}
            (Err(e), _) => self.open_error = Some(format!("building the library of earlier voyages: {e}")),
        }
    }

    /// The library's progress, while it is built, and what waits for it.
    pub(super) fn library_window(&self, ui: &mut egui::Ui) {
        let Some(job) = &self.library_job else { return };
        egui::Window::new("First run: the library of earlier voyages")
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_BOTTOM, egui::vec2(0.0, -40.0))
            .show(ui.ctx(), |ui| {
                let f = if job.total > 0 { job.done as f32 / job.total as f32 } else { 0.0 };
                let text = if job.total == 0 {
                    "starting".to_string()
                } else {
                    format!("reference voyages {}/{}", job.done, job.total)
                };
                ui.add(egui::ProgressBar::new(f).text(text));
                ui.label("Route monitoring's history area (B) and the radar fix start when it is ready; built once.");
            });
    }
}
