//! The MSE curves as a PNG (plotters, bitmap backend, a bundled font so it works headless).

use super::study::MseTable;
use plotters::prelude::*;
use std::path::Path;

static FONT: &[u8] = include_bytes!("../../../assets/fonts/Hack-Regular.ttf");

/// Writes `table` as a log-scale line plot of MSE against target radius.
pub fn write_mse_plot(table: &MseTable, title: &str, path: &Path) -> Result<(), String> {
    // registering twice is harmless; a bad font is our bug, not the user's
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let (w, h) = (960u32, 600u32);
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let all: Vec<f64> = table.mse_m2.iter().flatten().copied().filter(|v| *v > 0.0).collect();
        let lo = all.iter().cloned().fold(f64::MAX, f64::min) * 0.7;
        let hi = all.iter().cloned().fold(f64::MIN, f64::max) * 1.4;
        let xmax = table.radii_m.last().copied().unwrap_or(1000.0);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(0f64..xmax * 1.05, (lo.max(1e-6)..hi.max(1e-5)).log_scale())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("radius of the target disc (m)")
            .y_desc("mean square error (m²)")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
        let colours = [
            RGBColor(30, 90, 200),
            RGBColor(40, 150, 60),
            RGBColor(220, 60, 20),
            RGBColor(150, 60, 170),
            RGBColor(120, 120, 120),
        ];
        for (k, name) in table.schemes.iter().enumerate() {
            let c = colours[k % colours.len()];
            let pts: Vec<(f64, f64)> = table.radii_m.iter().zip(&table.mse_m2).map(|(r, row)| (*r, row[k])).collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2)));
            chart
                .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, c.filled())))
                .map_err(|e| e.to_string())?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    let img = image::RgbImage::from_raw(w, h, rgb).ok_or("plot buffer has the wrong size")?;
    img.save(path).map_err(|e| e.to_string())
}
