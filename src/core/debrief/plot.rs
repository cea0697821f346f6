//! The debrief's picture: the tracks over the drill's chart with the route's corridor (above), and
//! how far GNSS, dead reckoning and the radar fix were from the truth against time (below), the
//! faults shaded and each confirmed fix marked — what a trainer explains from.

use super::{Debrief, DrillChart};
use crate::core::geo::{LatLon, LocalPlane};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const SOURCES: [(&str, &str, RGBColor); 3] = [
    ("GNSS", "GNSS", RGBColor(40, 160, 60)),
    ("DR", "dead reckoning", RGBColor(230, 130, 0)),
    ("RADAR FIX + DR", "radar fix + DR", RGBColor(40, 90, 230)),
];
const LAND: RGBColor = RGBColor(236, 222, 190);
const CORRIDOR: RGBColor = RGBColor(60, 170, 120);
const FAULT: RGBColor = RGBColor(250, 215, 215);

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

impl Debrief {
    /// The tracks over the chart and the errors against time, as a PNG.
    pub fn write_plot(&self, path: &Path) -> Result<(), String> {
        static FONT: &[u8] = include_bytes!("../../../assets/fonts/Hack-Regular.ttf");
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
        let origin = self
            .truth
            .first()
            .map(|t| t.1)
            .or(self.track.first().map(|t| t.1))
            .ok_or("nothing to plot: no positions recorded")?;
        let (w, h) = (1000u32, 1300u32);
        let mut rgb = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            let (upper, lower) = root.split_vertically(820);
            self.draw_map(&upper, LocalPlane::new(origin))?;
            self.draw_errors(&lower)?;
            root.present().map_err(err)?;
        }
        let img = image::RgbImage::from_raw(w, h, rgb).ok_or("plot buffer has the wrong size")?;
        img.save(path).map_err(|e| format!("{}: {e}", path.display()))
    }

    fn draw_map(&self, area: &Area, plane: LocalPlane) -> Result<(), String> {
        let xy = |p: LatLon| {
            let e = plane.to_local(p);
            (e.east_m, e.north_m)
        };
        let all: Vec<(f64, f64)> = self.truth.iter().map(|t| xy(t.1)).chain(self.track.iter().map(|t| xy(t.1))).collect();
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for (x, y) in &all {
            (x0, x1, y0, y1) = (x0.min(*x), x1.max(*x), y0.min(*y), y1.max(*y));
        }
        // square metres: the wider side sets the scale
        let half = ((x1 - x0).max(y1 - y0) * 0.55).max(500.0);
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let mut chart = ChartBuilder::on(area)
            .caption(format!("Drill debrief: {}", self.voyage.name), ("sans-serif", 20))
            .margin(16)
            .x_label_area_size(36)
            .y_label_area_size(70)
            .build_cartesian_2d(cx - half * 1.2..cx + half * 1.2, cy - half..cy + half)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("east (m)")
            .y_desc("north (m)")
            .label_style(("sans-serif", 13))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(err)?;
        if let Some(c) = &self.chart {
            draw_chart(&mut chart, c, &xy)?;
        }
        if !self.truth.is_empty() {
            let truth: Vec<(f64, f64)> = self.truth.iter().map(|t| xy(t.1)).collect();
            chart
                .draw_series(LineSeries::new(truth, BLACK.stroke_width(2)))
                .map_err(err)?
                .label("true track")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLACK.stroke_width(2)));
        }
        for (source, label, colour) in SOURCES {
            let pts = self.track.iter().filter(|t| t.2 == source).map(|t| xy(t.1));
            draw_points(&mut chart, pts, label, colour)?;
        }
        for f in &self.fixes {
            if let Some((_, p, _)) = self.track.iter().find(|(t, _, s)| *t >= f.confirmed && s.starts_with("RADAR FIX")) {
                chart
                    .draw_series(std::iter::once(Cross::new(xy(*p), 8, RGBColor(40, 90, 230).stroke_width(3))))
                    .map_err(err)?;
            }
        }
        draw_legend(&mut chart)
    }

    fn draw_errors(&self, area: &Area) -> Result<(), String> {
        if self.truth.is_empty() {
            // a real recording: nothing to measure the positions against
            let text = "No ground truth in this voyage (a real recording): position errors cannot be given";
            use plotters::style::text_anchor::{HPos, Pos, VPos};
            let style = TextStyle::from(("sans-serif", 18).into_font()).pos(Pos::new(HPos::Center, VPos::Center));
            let (w, h) = area.dim_in_pixel();
            return area.draw_text(text, &style, (w as i32 / 2, h as i32 / 2)).map_err(err);
        }
        let t0 = self.truth.first().map(|t| t.0).or(self.track.first().map(|t| t.0));
        let Some(t0) = t0 else { return Ok(()) };
        let errors = self.errors();
        let minutes = |t: crate::core::sensors::UtcTime| t.seconds_since(t0) / 60.0;
        let t_end = errors.iter().map(|e| minutes(e.0)).fold(1.0, f64::max);
        let top = errors.iter().map(|e| e.1).fold(10.0, f64::max) * 1.5;
        let mut chart = ChartBuilder::on(area)
            .caption("Position error against the truth", ("sans-serif", 18))
            .margin(16)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t_end, (0.5..top).log_scale())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("minutes into the drill")
            .y_desc("error (m)")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(err)?;
        // the faults, shaded
        chart
            .draw_series(
                self.faults
                    .iter()
                    .map(|f| Rectangle::new([(minutes(f.start).max(0.0), 0.5), (minutes(f.end).min(t_end), top)], FAULT.filled())),
            )
            .map_err(err)?;
        for (source, label, colour) in SOURCES {
            let pts = errors.iter().filter(|e| e.2 == source).map(|e| (minutes(e.0), e.1.max(0.5)));
            draw_points(&mut chart, pts, label, colour)?;
        }
        for f in &self.fixes {
            let m = minutes(f.confirmed);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(m, 0.5), (m, top)],
                    RGBColor(40, 90, 230).stroke_width(2),
                )))
                .map_err(err)?;
        }
        draw_legend(&mut chart)
    }
}

type Chart<'a, 'b> = ChartContext<'a, BitMapBackend<'b>, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// One source's positions or errors as dots, with its entry in the legend.
fn draw_points<'a, Y: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>,
    pts: impl Iterator<Item = (f64, f64)>,
    label: &str,
    colour: RGBColor,
) -> Result<(), String> {
    chart
        .draw_series(pts.map(|p| Circle::new(p, 2, colour.filled())))
        .map_err(err)?
        .label(label)
        .legend(move |(x, y)| Circle::new((x + 12, y), 4, colour.filled()));
    Ok(())
}

/// The legend, top left, of either panel.
fn draw_legend<'a, Y: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(err)
}

/// Land and the corridor under the tracks.
fn draw_chart(chart: &mut Chart<'_, '_>, c: &DrillChart, xy: &impl Fn(LatLon) -> (f64, f64)) -> Result<(), String> {
    for poly in &c.coastline.polygons {
        if let Some(outer) = poly.rings.first() {
            let pts: Vec<(f64, f64)> = outer.iter().map(|p| xy(*p)).collect();
            chart
                .draw_series(std::iter::once(Polygon::new(pts, LAND.filled())))
                .map_err(|e| e.to_string())?;
        }
    }
    for leg in &c.corridor {
        let mut pts: Vec<(f64, f64)> = leg.iter().map(|p| xy(*p)).collect();
        pts.push(pts[0]);
        chart
            .draw_series(std::iter::once(PathElement::new(pts, CORRIDOR.stroke_width(1))))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}
