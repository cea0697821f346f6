//! The developer's inspector (issue 17): why the tracker and the plot extractor did what they
//! did in the last scan, while a recording is stepped or a drill is paused. A window with two
//! pages — the track inspector (a track's gate, filter, the plots in and near its gate with
//! their cost and why each was or was not taken, its history) and the plot extractor (the
//! scan's plots and the echoes that gave none, by reason). The chart draws the selected
//! track's gate and the candidates (`chart/inspect.rs`).
//!
//! The engine keeps the reasons only while the inspector is open ([`Command::Inspect`]); the
//! panel only reads [`InspectionPicture`] and pushes commands.

use super::UiCommand;
use crate::core::picture::{InspectedTrack, InspectionPicture, Picture};
use crate::core::sensors::Command;
use crate::ui::palette::Palette;

/// Which page the inspector shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Page {
    #[default]
    Tracks,
    Plots,
}

/// The inspector between frames.
#[derive(Debug, Clone, Default)]
pub struct InspectorState {
    pub open: bool,
    pub page: Page,
    /// The track shown (and asked of the engine, so its history stays after it is deleted).
    pub selected: Option<u32>,
    /// What the last "Save this moment as a test" did.
    pub saved: Option<String>,
    /// Where moments are saved (default `tests/regressions`, under the working directory).
    pub moments_root: Option<std::path::PathBuf>,
}

impl InspectorState {
    /// The command that keeps the engine's reasons as the inspector needs them.
    pub fn command(&self) -> Command {
        Command::Inspect {
            on: self.open,
            track: self.selected,
        }
    }
}

/// The inspector's window, while it is open. A picture without an inspection (a replay sought
/// back to before the inspector was opened) asks for it again.
pub fn window(ctx: &egui::Context, pic: &Picture, replaying: bool, s: &mut InspectorState, pal: &Palette, cmds: &mut Vec<UiCommand>) {
    if !s.open {
        return;
    }
    let Some(ins) = pic.inspection.as_ref() else {
        cmds.push(UiCommand::Engine(s.command()));
        return;
    };
    let mut open = true;
    // low on the left, clear of own ship at the chart's centre and of the side panel
    let screen = ctx.content_rect();
    egui::Window::new("Developer's inspector")
        .open(&mut open)
        .pivot(egui::Align2::LEFT_BOTTOM)
        .default_pos(egui::pos2(screen.left() + 8.0, screen.bottom() - 64.0))
        .default_size(egui::vec2(480.0, 360.0))
        .show(ctx, |ui| {
            ui.label(format!(
                "scan {} · {} · {} plots, {} echoes without a plot",
                ins.scan,
                ins.time,
                ins.plots.len(),
                ins.rejected_plots.len()
            ));
            ui.horizontal(|ui| {
                ui.selectable_value(&mut s.page, Page::Tracks, "Tracks");
                ui.selectable_value(&mut s.page, Page::Plots, "Plot extractor");
                if replaying
                    && ui
                        .button("Save this moment as a test")
                        .on_hover_text("The recording up to now and the picture, into tests/regressions/")
                        .clicked()
                {
                    cmds.push(UiCommand::SaveMoment);
                }
            });
            if let Some(saved) = &s.saved {
                ui.label(saved);
            }
            ui.separator();
            egui::ScrollArea::vertical().show(ui, |ui| match s.page {
                Page::Tracks => tracks_page(ui, ins, s, pal, cmds),
                Page::Plots => plots_page(ui, ins),
            });
        });
    if !open {
        s.open = false;
        cmds.push(UiCommand::Engine(s.command()));
    }
}

fn tracks_page(ui: &mut egui::Ui, ins: &InspectionPicture, s: &mut InspectorState, pal: &Palette, cmds: &mut Vec<UiCommand>) {
    if ins.tracks.is_empty() {
        ui.label("No track in this scan.");
        return;
    }
    // a busy picture has a hundred tracks: the list scrolls on its own, the details stay in view
    egui::ScrollArea::vertical().id_salt("inspector_track_list").max_height(72.0).show(ui, |ui| {
        ui.horizontal_wrapped(|ui| {
            for t in &ins.tracks {
                let text = format!("{} {}", t.id, t.status);
                if ui.selectable_label(s.selected == Some(t.id), text).clicked() {
                    s.selected = Some(t.id);
                    cmds.push(UiCommand::Engine(s.command()));
                }
            }
        });
    });
    let shown = s.selected.and_then(|id| ins.tracks.iter().find(|t| t.id == id)).unwrap_or(&ins.tracks[0]);
    ui.separator();
    track_details(ui, shown, pal);
}

fn track_details(ui: &mut egui::Ui, t: &InspectedTrack, pal: &Palette) {
    ui.heading(format!("Track {} — {}", t.id, t.status));
    if let Some(now) = &t.now {
        egui::Grid::new("track_state").num_columns(2).show(ui, |ui| {
            ui.label("score");
            ui.label(format!("{:.1} (highest {:.1})", now.score, now.score_max));
            ui.end_row();
            ui.label("hits / misses running");
            ui.label(format!("{} / {}", now.hits, now.consecutive_misses));
            ui.end_row();
            if let Some(g) = &now.gate {
                ui.label("gate");
                ui.label(format!(
                    "±{:.0} m × ±{:.2}°, step {} of 10, σ {:.0} m / {:.0} m",
                    g.half_range_m,
                    g.half_bearing_deg,
                    g.step + 1,
                    g.sigma_range_m,
                    g.sigma_across_m
                ));
                ui.end_row();
            }
            ui.label("gains α, β");
            ui.label(now.gains.map_or("— (no plot this scan)".into(), |(a, b)| format!("{a:.3}, {b:.3}")));
            ui.end_row();
            ui.label("innovation");
            ui.label(now.innovation_m.map_or("—".into(), |i| format!("{:.1} m E, {:.1} m N", i.east_m, i.north_m)));
            ui.end_row();
            ui.label("manoeuvring");
            ui.label(if now.manoeuvring { "yes" } else { "no" });
            ui.end_row();
        });
        ui.label(egui::RichText::new("Plots in and near the gate").strong());
        if now.candidates.is_empty() {
            ui.label("none");
        }
        egui::Grid::new("candidates").striped(true).num_columns(3).show(ui, |ui| {
            for c in &now.candidates {
                ui.label(c.plot.map_or("echo".into(), |p| format!("plot {p}")));
                ui.label(if c.cost.is_finite() { format!("D² {:.2}", c.cost) } else { "—".into() });
                let colour = if c.chosen { pal.safe } else { pal.text };
                ui.colored_label(colour, &c.reason);
                ui.end_row();
            }
        });
    }
    ui.label(egui::RichText::new("History").strong());
    egui::Grid::new("history").striped(true).num_columns(3).show(ui, |ui| {
        for e in t.history.iter().rev() {
            ui.label(format!("scan {}", e.scan));
            ui.label(e.status);
            ui.label(&e.reason);
            ui.end_row();
        }
    });
}

fn plots_page(ui: &mut egui::Ui, ins: &InspectionPicture) {
    ui.label(egui::RichText::new(format!("{} plots", ins.plots.len())).strong());
    egui::Grid::new("plots").striped(true).num_columns(5).show(ui, |ui| {
        for p in &ins.plots {
            ui.label(format!("plot {}", p.index));
            ui.label(format!("{:.0} m {:.1}°", p.range_m, p.bearing_deg));
            ui.label(format!("{:.0} m × {:.1}°", p.range_extent_m, p.bearing_extent_deg));
            ui.label(format!("strength {:.0}{}", p.amplitude, if p.still { ", still" } else { "" }));
            ui.label(p.track.map_or("no track".into(), |t| format!("track {t}")));
            ui.end_row();
        }
    });
    ui.separator();
    let mut reasons: Vec<(&str, usize)> = Vec::new();
    for r in &ins.rejected_plots {
        match reasons.iter_mut().find(|(why, _)| *why == r.reason) {
            Some((_, n)) => *n += 1,
            None => reasons.push((r.reason, 1)),
        }
    }
    ui.label(egui::RichText::new("Echoes without a plot").strong());
    for (why, n) in reasons {
        egui::CollapsingHeader::new(format!("{n} {why}")).id_salt(why).show(ui, |ui| {
            for r in ins.rejected_plots.iter().filter(|r| r.reason == why).take(200) {
                ui.label(format!(
                    "{:.0} m {:.1}°, {:.0} m × {:.1}°, strength {:.0}",
                    r.range_m, r.bearing_deg, r.range_extent_m, r.bearing_extent_deg, r.amplitude
                ));
            }
        });
    }
}
