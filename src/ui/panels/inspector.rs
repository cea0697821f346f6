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
    RadarFix,
}

/// The inspector between frames.
#[derive(Clone, Default)]
pub struct InspectorState {
    pub open: bool,
    pub page: Page,
    /// The track shown (and asked of the engine, so its history stays after it is deleted).
    pub selected: Option<u32>,
    /// What the last "Save this moment as a test" did.
    pub saved: Option<String>,
    /// Where moments are saved (default `tests/regressions`, under the working directory).
    pub moments_root: Option<std::path::PathBuf>,
    /// The spoke traced: at this bearing, or through the track (`None`).
    pub spoke_bearing_deg: Option<f64>,
    /// The radar fix's score map as a texture, and the match it is of.
    heat_map: Option<(crate::core::sensors::UtcTime, egui::TextureHandle)>,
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
        cmds.push(UiCommand::InspectAgain);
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
            if ins.scan == 0 {
                ui.label("no radar scan yet since the inspector was opened");
            } else {
                ui.label(format!(
                    "scan {} · {} · {} plots, {} echoes without a plot",
                    ins.scan,
                    ins.time,
                    ins.plots.len(),
                    ins.rejected_plots.len()
                ));
            }
            ui.horizontal(|ui| {
                ui.selectable_value(&mut s.page, Page::Tracks, "Tracks");
                ui.selectable_value(&mut s.page, Page::Plots, "Plot extractor");
                ui.selectable_value(&mut s.page, Page::RadarFix, "Radar-fix match");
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
                Page::Plots => plots_page(ui, ins, s, cmds),
                Page::RadarFix => radar_fix_page(ui, ins, &mut s.heat_map, pal),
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
        innovation_plot(ui, t);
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

/// The track's last innovations along the line of sight and across it, in units of their
/// predicted σ: a filter that fits its target stays within ±2.
fn innovation_plot(ui: &mut egui::Ui, t: &InspectedTrack) {
    use egui_plot::{HLine, Line, Plot, PlotPoints};
    if t.innovations.len() < 2 {
        return;
    }
    let (along, across, bound) = (egui::Color32::from_rgb(220, 80, 60), egui::Color32::from_rgb(60, 120, 220), egui::Color32::GRAY);
    let series = |f: fn(&crate::core::ata::inspect::Innovation) -> f64| -> PlotPoints { t.innovations.iter().map(|i| [i.scan as f64, f(i)]).collect() };
    ui.horizontal_wrapped(|ui| {
        ui.label(egui::RichText::new(format!("Innovations of the last {} plots, in σ:", t.innovations.len())).strong());
        ui.colored_label(along, "along the line of sight");
        ui.colored_label(across, "across it");
        ui.colored_label(bound, "±2σ");
    });
    // the legend would cover the latest scans: the colours are named above
    // fixed to follow the scans: nothing to drag or zoom in 24 points
    Plot::new(("innovations_sigma", t.id))
        .height(100.0)
        .allow_scroll(false)
        .allow_drag(false)
        .allow_zoom(false)
        .allow_boxed_zoom(false)
        .default_y_bounds(-3.0, 3.0)
        .x_axis_label("scan")
        .show(ui, |p| {
            p.line(Line::new("along", series(|i| i.range_m / i.sigma_range_m.max(1e-6))).color(along));
            p.line(Line::new("across", series(|i| i.across_m / i.sigma_across_m.max(1e-6))).color(across));
            p.hline(HLine::new("+2σ", 2.0).color(bound));
            p.hline(HLine::new("-2σ", -2.0).color(bound));
        });
}

/// The threshold along the traced spoke: the video, the level it had to pass, the hits, and the
/// cells over it that binary integration refused.
fn spoke_plot(ui: &mut egui::Ui, ins: &InspectionPicture) {
    use egui_plot::{Line, Plot, PlotPoints, Points};
    let Some(t) = &ins.spoke else {
        ui.label("No spoke traced yet (one is, through the selected track, from the next scan).");
        return;
    };
    ui.label(egui::RichText::new(format!("Threshold along the spoke at {:.1}°", t.bearing_deg)).strong());
    let at = |j: usize| j as f64 * t.metres_per_cell;
    let series = |v: &[f32]| -> PlotPoints { v.iter().enumerate().map(|(j, y)| [at(j), *y as f64]).collect() };
    let cells = |flag: &[bool]| -> PlotPoints { flag.iter().enumerate().filter(|(_, f)| **f).map(|(j, _)| [at(j), t.video[j] as f64]).collect() };
    Plot::new("spoke_threshold")
        .height(140.0)
        .allow_scroll(false)
        .x_axis_label("range m")
        .legend(egui_plot::Legend::default())
        .show(ui, |p| {
            // fixed colours: egui_plot's own follow the items drawn, and a spoke without hits
            // would give "not in every spoke" the hits' colour
            use egui::Color32;
            p.line(Line::new("video", series(&t.video)).color(Color32::from_rgb(200, 70, 60)));
            p.line(Line::new("threshold", series(&t.threshold)).color(Color32::from_rgb(60, 110, 200)));
            p.points(Points::new("hits", cells(&t.hit)).radius(2.5).color(Color32::from_rgb(90, 170, 40)));
            p.points(
                Points::new("not in every spoke", cells(&t.not_in_every_spoke))
                    .radius(2.5)
                    .color(Color32::from_rgb(190, 60, 190)),
            );
        });
}

/// Which spoke is traced: through the selected track, or at a bearing the developer types.
fn spoke_choice(ui: &mut egui::Ui, s: &mut InspectorState, cmds: &mut Vec<UiCommand>) {
    ui.horizontal(|ui| {
        let before = s.spoke_bearing_deg;
        ui.label("Trace the spoke");
        ui.radio_value(&mut s.spoke_bearing_deg, None, "through the track");
        let mut at = before.unwrap_or(0.0);
        let chosen = ui.radio(before.is_some(), "at a bearing").clicked();
        let typed = ui.add(egui::DragValue::new(&mut at).range(0.0..=359.9).speed(0.5).suffix("°"));
        if chosen || typed.changed() {
            s.spoke_bearing_deg = Some(at);
        }
        if s.spoke_bearing_deg != before {
            cmds.push(UiCommand::Engine(Command::TraceSpoke {
                bearing_deg: s.spoke_bearing_deg,
            }));
        }
    });
}

fn plots_page(ui: &mut egui::Ui, ins: &InspectionPicture, s: &mut InspectorState, cmds: &mut Vec<UiCommand>) {
    spoke_choice(ui, s, cmds);
    spoke_plot(ui, ins);
    ui.separator();
    ui.label(egui::RichText::new(format!("{} plots", ins.plots.len())).strong());
    egui::Grid::new("plots").striped(true).num_columns(5).show(ui, |ui| {
        for p in &ins.plots {
            let e = &p.echo;
            ui.label(format!("plot {}", p.index));
            ui.label(format!("{:.0} m {:.1}°", e.range_m, e.bearing_deg));
            ui.label(format!("{:.0} m × {:.1}°", e.range_extent_m, e.bearing_extent_deg));
            ui.label(format!("strength {:.0}{}", e.amplitude, if p.still { ", still" } else { "" }));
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
                let e = &r.echo;
                ui.label(format!(
                    "{:.0} m {:.1}°, {:.0} m × {:.1}°, strength {:.0}",
                    e.range_m, e.bearing_deg, e.range_extent_m, e.bearing_extent_deg, e.amplitude
                ));
            }
        });
    }
}

/// The last radar fix's match: the coarse score map of the best heading as a heat map, the
/// best placement and the runner-up marked on it, and what was searched and how long it took.
fn radar_fix_page(ui: &mut egui::Ui, ins: &InspectionPicture, heat: &mut Option<(crate::core::sensors::UtcTime, egui::TextureHandle)>, pal: &Palette) {
    let Some(f) = &ins.radar_fix else {
        ui.label("No radar fix has been matched in this session yet.");
        return;
    };
    ui.horizontal_top(|ui| {
        heat_map(ui, f, heat, pal);
        ui.vertical(|ui| match_figures(ui, f, pal));
    });
}

fn match_figures(ui: &mut egui::Ui, f: &crate::core::fix::session::FixInspection, pal: &Palette) {
    let jaccard = |c: &crate::core::fix::matching::Candidate| {
        format!(
            "J {:.3}, {:+.1}° heading, {:+} / {:+} px",
            c.jaccard,
            c.heading_deg,
            c.dx_px - f.start_px.0,
            c.dy_px - f.start_px.1
        )
    };
    egui::Grid::new("fix_match").num_columns(2).show(ui, |ui| {
        ui.label("best");
        ui.colored_label(pal.safe, jaccard(&f.best));
        ui.end_row();
        ui.label("runner-up");
        ui.colored_label(pal.warning, f.runner_up.as_ref().map_or("none".into(), jaccard));
        ui.end_row();
        ui.label("window");
        ui.label(format!(
            "{} × {} px at {:.1} m/px, searched ±{} px",
            f.window_px.0, f.window_px.1, f.metres_per_px, f.search_px
        ));
        ui.end_row();
        ui.label("headings tried");
        ui.label(f.headings_deg.iter().map(|h| format!("{h:+.1}°")).collect::<Vec<_>>().join(" "));
        ui.end_row();
        ui.label("placements scored");
        ui.label(format!("{} in {:.0} ms", f.evaluated, f.took_ms));
        ui.end_row();
    });
}

/// The coarse score map, the best placement ringed green and the runner-up orange.
fn heat_map(
    ui: &mut egui::Ui,
    f: &crate::core::fix::session::FixInspection,
    heat: &mut Option<(crate::core::sensors::UtcTime, egui::TextureHandle)>,
    pal: &Palette,
) {
    let Some(map) = &f.score_map else {
        return;
    };
    let side = map.side();
    if heat.as_ref().is_none_or(|(at, _)| *at != f.at) {
        let (lo, hi) = map.values.iter().fold((f32::MAX, f32::MIN), |(lo, hi), v| (lo.min(*v), hi.max(*v)));
        let pixels: Vec<egui::Color32> = map
            .values
            .iter()
            .map(|v| {
                let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.0 };
                // dark blue (poor fit) through to yellow (best)
                egui::Color32::from_rgb((255.0 * t) as u8, (60.0 + 180.0 * t) as u8, (140.0 * (1.0 - t)) as u8)
            })
            .collect();
        let image = egui::ColorImage::new([side, side], pixels);
        *heat = Some((f.at, ui.ctx().load_texture("radar_fix_score_map", image, egui::TextureOptions::NEAREST)));
    }
    let Some((_, texture)) = heat.as_ref() else { return };
    let size = egui::vec2(180.0, 180.0);
    let (rect, _) = ui.allocate_exact_size(size, egui::Sense::hover());
    ui.painter().text(
        rect.left_bottom() + egui::vec2(4.0, -4.0),
        egui::Align2::LEFT_BOTTOM,
        format!("score map, coarse level ({} px a cell), best heading", map.step_px),
        egui::FontId::proportional(10.0),
        egui::Color32::WHITE,
    );
    ui.painter().image(
        texture.id(),
        rect,
        egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
        egui::Color32::WHITE,
    );
    let cell = |c: &crate::core::fix::matching::Candidate| {
        let (cx, cy) = (
            (c.dx_px - f.start_px.0) as f32 / map.step_px as f32 + map.half as f32 + 0.5,
            (c.dy_px - f.start_px.1) as f32 / map.step_px as f32 + map.half as f32 + 0.5,
        );
        rect.min + egui::vec2(cx / side as f32 * rect.width(), cy / side as f32 * rect.height())
    };
    ui.painter().circle_stroke(cell(&f.best), 7.0, egui::Stroke::new(2.0, pal.safe));
    if let Some(r) = &f.runner_up {
        ui.painter().circle_stroke(cell(r), 7.0, egui::Stroke::new(2.0, pal.warning));
    }
}
