//! The bench's plot: milliseconds per step against particles per system, log-log, per method
//! (the thesis's figures 3.1/3.2 for this run).

use bevy_ips::prelude::*;

use super::runner::Row;

/// The thesis's figures 3.1/3.2 for this run: ms per step against N, log-log, per method.
pub fn plot(rows: &[Row], path: &str) -> Result<(), Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        epaint_default_fonts::UBUNTU_LIGHT,
    )
    .map_err(|_| "font")?;
    let root = BitMapBackend::new(path, (1400, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 2));
    let colors = [BLACK, RED, BLUE, RGBColor(0, 150, 0), MAGENTA];
    for (panel, (systems, scene)) in panels.iter().zip([(2, "soup2"), (3, "soup3")]) {
        let pts: Vec<&Row> = rows
            .iter()
            .filter(|r| {
                r.case.scene == scene && !r.case.dense && r.median.is_finite() && r.median > 0.0
            })
            .collect();
        if pts.is_empty() {
            continue;
        }
        let xmax = pts.iter().map(|r| r.case.n).max().unwrap_or(100) as f64 * 1.5;
        let ymin = pts.iter().map(|r| r.median).fold(f64::INFINITY, f64::min) / 1.5;
        let ymax = pts.iter().map(|r| r.median).fold(0.0, f64::max) * 1.5;
        let mut chart = ChartBuilder::on(panel)
            .caption(
                format!(
                    "Particle soup, {systems} systems (cf. thesis fig. 3.{})",
                    systems - 1
                ),
                ("sans-serif", 24),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d((60.0..xmax).log_scale(), (ymin..ymax).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("particles per system")
            .y_desc("simulation ms per step")
            .label_style(("sans-serif", 15))
            .draw()?;
        for (k, m) in DetectionMethod::ALL.iter().enumerate() {
            let mut line: Vec<(f64, f64)> = pts
                .iter()
                .filter(|r| r.case.method == *m)
                .map(|r| (r.case.n as f64, r.median))
                .collect();
            line.sort_by(|a, b| a.0.total_cmp(&b.0));
            if line.is_empty() {
                continue;
            }
            let color = colors[k % colors.len()];
            chart
                .draw_series(LineSeries::new(line.clone(), color.stroke_width(2)))?
                .label(m.name())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            chart.draw_series(line.iter().map(|p| Circle::new(*p, 3, color.filled())))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 15))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}
