//! The radar tools panel: orientation and motion, palette and brightness, rings and stern line,
//! the two EBLs and two VRMs (typed to 0.1° and 0.01 NM, true or relative, origin on own ship,
//! carried or fixed on the ground), the parallel index lines, the trial manoeuvre with every
//! target's CPA/TCPA under it, and the view file.

use super::UiCommand;
use crate::core::geo::NM_M;
use crate::core::picture::Picture;
use crate::core::radar_tools::view_file::{
    MAX_EBL, MAX_PARALLEL_INDEX, MAX_VRM, PaletteName, PictureControls, SeaControl, TRAIL_MINUTES, TrailReference, ViewSettings,
};
use crate::core::radar_tools::{BearingRef, Motion, Orientation, Origin, OwnFrame, ParallelIndex};
use crate::ui::palette::Palette;
use crate::ui::tools::{KeyAction, Tool, ToolState, ensure};

/// What the panel shows the tools against.
pub struct ToolsContext<'a> {
    pub pic: &'a Picture,
    pub own: Option<OwnFrame>,
    pub range_nm: f64,
    pub pal: &'a Palette,
    pub own_velocity: crate::core::geo::EastNorth,
    /// The ENC shown (its settings and pick report are offered).
    pub enc: Option<&'a crate::core::enc::cell_set::CellSet>,
}

pub fn ui(ui: &mut egui::Ui, v: &mut ViewSettings, t: &mut ToolState, cx: &ToolsContext<'_>, cmds: &mut Vec<UiCommand>) {
    if let Some(cells) = cx.enc {
        super::chart_settings::ui(ui, &mut v.chart, cx.pic, cmds, |ui| super::chart_settings::pick_ui(ui, t, cells));
    }
    egui::CollapsingHeader::new("Radar tools").default_open(false).show(ui, |ui| {
        display_ui(ui, v, cmds);
        ui.separator();
        markers_ui(ui, v, t, cx);
        ui.separator();
        index_lines_ui(ui, v);
        ui.separator();
        trial_ui(ui, t, cx, cmds);
        ui.horizontal(|ui| {
            if ui.button("Load view…").clicked() {
                cmds.push(UiCommand::LoadView);
            }
            if ui.button("Save view…").clicked() {
                cmds.push(UiCommand::SaveView);
            }
            if ui.button("Keys (?)").clicked() {
                cmds.push(UiCommand::Key(KeyAction::Help));
            }
        });
    });
}

fn display_ui(ui: &mut egui::Ui, v: &mut ViewSettings, cmds: &mut Vec<UiCommand>) {
    ui.horizontal(|ui| {
        for o in Orientation::ALL {
            if ui.selectable_label(v.orientation == o, o.label()).clicked() && v.orientation != o {
                v.orientation = o;
                cmds.push(UiCommand::Key(KeyAction::ResetCourseUp));
            }
        }
        if v.orientation == Orientation::CourseUp && ui.small_button("Reset").on_hover_text("Course up on the present heading (C)").clicked() {
            cmds.push(UiCommand::Key(KeyAction::ResetCourseUp));
        }
    });
    ui.horizontal(|ui| {
        for (m, name) in [(Motion::Relative, "Relative motion"), (Motion::True, "True motion")] {
            if ui.selectable_label(v.motion == m, name).clicked() && v.motion != m {
                cmds.push(UiCommand::Key(KeyAction::Motion));
            }
        }
    });
    ui.horizontal(|ui| {
        ui.label("Off-centre");
        let mut up = v.off_centre[1];
        if ui
            .add(egui::Slider::new(&mut up, -0.75..=0.0).show_value(false))
            .on_hover_text("Own ship below the centre, to see further ahead (up to 75 % of the radius)")
            .changed()
        {
            v.off_centre = [0.0, (up * 100.0).round() / 100.0];
            cmds.push(UiCommand::CentreOnOwnShip);
        }
        ui.monospace(format!("{:.0} %", v.off_centre[1].abs() * 100.0));
    });
    ui.horizontal(|ui| {
        for p in PaletteName::ALL {
            let name = match p {
                PaletteName::Day => "Day",
                PaletteName::Dusk => "Dusk",
                PaletteName::Night => "Night",
            };
            if ui.selectable_label(v.palette == p, name).clicked() {
                v.palette = p;
            }
        }
        ui.add(egui::Slider::new(&mut v.brightness, 0.2..=1.0).text("Brightness").show_value(false));
    });
    ui.horizontal(|ui| {
        ui.checkbox(&mut v.range_rings, "Range rings");
        ui.checkbox(&mut v.stern_line, "Stern line");
    });
    trails_ui(ui, v, cmds);
    controls_ui(ui, &mut v.controls);
}

/// Gain, sea (automatic or manual) and rain.
fn controls_ui(ui: &mut egui::Ui, c: &mut PictureControls) {
    ui.horizontal(|ui| {
        ui.add(egui::Slider::new(&mut c.gain, 0.0..=100.0).text("Gain").fixed_decimals(0));
    });
    ui.horizontal(|ui| {
        let mut auto = c.sea == SeaControl::Auto;
        if ui.checkbox(&mut auto, "Sea auto").changed() {
            c.sea = if auto { SeaControl::Auto } else { SeaControl::Manual { level: 50.0 } };
        }
        if let SeaControl::Manual { level } = &mut c.sea {
            ui.add(egui::Slider::new(level, 0.0..=100.0).text("Sea").fixed_decimals(0));
        }
    });
    ui.horizontal(|ui| {
        ui.add(egui::Slider::new(&mut c.rain, 0.0..=100.0).text("Rain").fixed_decimals(0));
    });
}

fn trail_text(min: f64) -> String {
    match min {
        m if m < 0.0 => "continuous".into(),
        0.0 => "off".into(),
        0.5 => "30 s".into(),
        m => format!("{m} min"),
    }
}

/// Echo trails: length, true or relative, and clear.
fn trails_ui(ui: &mut egui::Ui, v: &mut ViewSettings, cmds: &mut Vec<UiCommand>) {
    ui.horizontal(|ui| {
        egui::ComboBox::from_label("Trails")
            .selected_text(trail_text(v.echo_trails_min))
            .show_ui(ui, |ui| {
                for m in TRAIL_MINUTES {
                    if ui.selectable_label(v.echo_trails_min == m, trail_text(m)).clicked() {
                        v.echo_trails_min = m;
                    }
                }
            });
        for (r, name) in [(TrailReference::True, "T"), (TrailReference::Relative, "R")] {
            if ui
                .selectable_label(v.trails == r, name)
                .on_hover_text("True trails (on the ground) or relative (to own ship)")
                .clicked()
            {
                v.trails = r;
            }
        }
        if ui.small_button("Clear").clicked() {
            cmds.push(UiCommand::ClearTrails);
        }
    });
}

fn origin_text(o: &Origin) -> &'static str {
    match o {
        Origin::OwnShip => "own ship",
        Origin::Carried { .. } => "offset, carried",
        Origin::Ground { .. } => "offset, on the ground",
    }
}

/// A marker's origin buttons; the next click on the chart places an offset one.
fn origin_ui(ui: &mut egui::Ui, tool: Tool, origin: &mut Origin, t: &mut ToolState) {
    ui.menu_button(format!("from {}", origin_text(origin)), |ui| {
        if ui.button("Own ship").clicked() {
            *origin = Origin::OwnShip;
            ui.close();
        }
        if ui.button("Offset, carried with own ship: click the chart").clicked() {
            t.active = Some(tool);
            t.placing_origin = Some(false);
            ui.close();
        }
        if ui.button("Offset, fixed on the ground: click the chart").clicked() {
            t.active = Some(tool);
            t.placing_origin = Some(true);
            ui.close();
        }
    });
}

fn markers_ui(ui: &mut egui::Ui, v: &mut ViewSettings, t: &mut ToolState, cx: &ToolsContext<'_>) {
    let Some(own) = cx.own else {
        ui.label("EBL/VRM: no own ship yet");
        return;
    };
    for i in 0..MAX_EBL {
        ui.horizontal(|ui| {
            let tool = Tool::Ebl(i);
            if ui.selectable_label(t.active == Some(tool), tool.label()).clicked() {
                ensure(tool, v, &own, cx.range_nm);
                t.active = Some(tool);
            }
            let Some(e) = v.ebl.get_mut(i) else { return };
            ui.checkbox(&mut e.on, "");
            ui.add(
                egui::DragValue::new(&mut e.bearing_deg)
                    .range(0.0..=359.9)
                    .speed(0.2)
                    .fixed_decimals(1)
                    .suffix("°"),
            );
            let reference = own.usable_reference(e.reference);
            if ui.selectable_label(reference == BearingRef::True, "T").clicked() && own.north_up {
                e.reference = BearingRef::True;
            }
            if ui.selectable_label(reference == BearingRef::Relative, "R").clicked() {
                e.reference = BearingRef::Relative;
            }
            origin_ui(ui, tool, &mut e.origin, t);
        });
    }
    for i in 0..MAX_VRM {
        ui.horizontal(|ui| {
            let tool = Tool::Vrm(i);
            if ui.selectable_label(t.active == Some(tool), tool.label()).clicked() {
                ensure(tool, v, &own, cx.range_nm);
                t.active = Some(tool);
            }
            let Some(m) = v.vrm.get_mut(i) else { return };
            ui.checkbox(&mut m.on, "");
            ui.add(
                egui::DragValue::new(&mut m.range_nm)
                    .range(0.01..=96.0)
                    .speed(0.01)
                    .fixed_decimals(2)
                    .suffix(" NM"),
            );
            origin_ui(ui, tool, &mut m.origin, t);
        });
    }
    if t.placing_origin.is_some() {
        ui.colored_label(cx.pal.tool, "Click the chart where the origin goes");
    }
}

fn index_lines_ui(ui: &mut egui::Ui, v: &mut ViewSettings) {
    let mut remove = None;
    for (i, p) in v.parallel_index.iter_mut().enumerate() {
        ui.horizontal(|ui| {
            ui.checkbox(&mut p.on, format!("PI{}", i + 1));
            ui.add(
                egui::DragValue::new(&mut p.bearing_deg)
                    .range(0.0..=359.9)
                    .speed(0.2)
                    .fixed_decimals(1)
                    .suffix("°"),
            );
            ui.add(
                egui::DragValue::new(&mut p.offset_nm)
                    .range(-24.0..=24.0)
                    .speed(0.01)
                    .fixed_decimals(2)
                    .suffix(" NM"),
            )
            .on_hover_text("Abeam distance: positive to starboard of the line's direction");
            if ui.small_button("Remove").clicked() {
                remove = Some(i);
            }
        });
    }
    if let Some(i) = remove {
        v.parallel_index.remove(i);
    }
    if v.parallel_index.len() < MAX_PARALLEL_INDEX && ui.button("Add index line").clicked() {
        let bearing = v.parallel_index.last().map_or(0.0, |p| p.bearing_deg);
        let offset = v.parallel_index.last().map_or(0.5, |p| -p.offset_nm);
        v.parallel_index.push(ParallelIndex {
            on: true,
            bearing_deg: bearing,
            offset_nm: offset,
        });
    }
}

fn trial_ui(ui: &mut egui::Ui, t: &mut ToolState, cx: &ToolsContext<'_>, cmds: &mut Vec<UiCommand>) {
    let running = match (t.trial, cx.pic.time) {
        (Some(tr), Some(now)) => tr.running(now).then_some((tr, now)),
        _ => None,
    };
    ui.horizontal(|ui| {
        ui.label("Trial");
        let d = &mut t.trial_draft;
        ui.add(
            egui::DragValue::new(&mut d.course_deg)
                .range(0.0..=359.9)
                .speed(0.5)
                .fixed_decimals(1)
                .suffix("°"),
        );
        ui.add(
            egui::DragValue::new(&mut d.speed_kn)
                .range(0.0..=40.0)
                .speed(0.1)
                .fixed_decimals(1)
                .suffix(" kn"),
        );
        ui.add(
            egui::DragValue::new(&mut d.delay_min)
                .range(0.1..=30.0)
                .speed(0.1)
                .fixed_decimals(1)
                .prefix("in ")
                .suffix(" min"),
        );
        let on_chart = cx.pic.radar.frame.on_chart();
        let button = ui
            .add_enabled(
                on_chart || running.is_some(),
                egui::Button::new(if running.is_some() { "End trial" } else { "Start trial" }),
            )
            .on_disabled_hover_text("A trial manoeuvre needs own ship's position and heading");
        if button.clicked() {
            cmds.push(UiCommand::Key(KeyAction::TrialToggle));
        }
    });
    let (Some((trial, now)), Some(own)) = (running, cx.own) else { return };
    egui::Grid::new("trial_cpa").striped(true).num_columns(3).show(ui, |ui| {
        for h in ["ID", "trial CPA NM", "TCPA min"] {
            ui.strong(h);
        }
        ui.end_row();
        for x in crate::ui::chart::trial_targets(cx.pic, &trial, now, own.position, cx.own_velocity) {
            let colour = if x.dangerous { cx.pal.danger } else { ui.visuals().text_color() };
            let c = x.cpa;
            ui.colored_label(colour, x.name);
            ui.colored_label(colour, format!("{:.2}", c.cpa_m / NM_M));
            ui.colored_label(colour, format!("{:.1}", c.tcpa_s / 60.0));
            ui.end_row();
        }
    });
}
