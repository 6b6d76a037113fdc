//! A line chart of several quantities against one parameter: the natural frequencies along a
//! one-parameter sweep (`hexaflex sweep --param NAME=FROM:TO:N`), one series per mode.

use anyhow::{Result, bail};
use plotters::prelude::*;

use super::axis::{Axis, DEFAULT_TICKS};
use super::fine::{self, Layer, Map};
use super::legend::{self, Swatch};
use super::style::{self, SeriesStyle, TagColor, Tags};
use super::{Figure, draw_err, finite_extent, heading, padded, svg};

/// Figure size (px).
const SIZE_PX: (u32, u32) = (1000, 640);

/// Markers are drawn on sweeps with at most this many points (more would blur into the line).
const MARKERS_UP_TO: usize = 40;

/// What to draw.
#[derive(Debug, Clone)]
pub struct LineChart {
    /// Title.
    pub title: String,
    /// A line under the title.
    pub subtitle: String,
    /// The parameter's axis label, with unit.
    pub x_label: String,
    /// The quantity's axis label, with unit.
    pub y_label: String,
    /// The parameter values (ascending).
    pub xs: Vec<f64>,
    /// Each series: a label and one value per parameter value (NaN where the model failed).
    pub series: Vec<(String, Vec<f64>)>,
    /// Intervals of the parameter where the series' identity is uncertain (mode tracking
    /// ambiguous), shaded; empty for none.
    pub ambiguous: Vec<(f64, f64)>,
    /// The legend entry of the shaded intervals.
    pub ambiguous_label: String,
    /// File stem of the figure.
    pub name: String,
}

/// The shade of the bands where mode tracking is ambiguous: a light gray under the curves.
const AMBIGUOUS: RGBColor = RGBColor(0xE4, 0xE4, 0xE4);

/// The line chart.
pub fn figure(chart: &LineChart) -> Result<Figure> {
    super::font::register();
    if chart.xs.len() < 2 || chart.series.iter().any(|(_, v)| v.len() != chart.xs.len()) {
        bail!("a line chart needs at least two points and one value per point in each series");
    }
    let mut tags = Tags::new();
    let mut layer = Layer::new();
    let tagged: Vec<TagColor> = chart
        .series
        .iter()
        .enumerate()
        .map(|(i, (label, _))| tags.series(label.clone(), SeriesStyle::nth(i)))
        .collect();
    let band = (!chart.ambiguous.is_empty()).then(|| {
        tags.series(
            chart.ambiguous_label.clone(),
            SeriesStyle::solid(AMBIGUOUS, 1),
        )
    });
    let (x0, x1) = finite_extent(chart.xs.iter().copied()).unwrap_or((0.0, 1.0));
    let (y0, y1) = finite_extent(chart.series.iter().flat_map(|(_, v)| v.iter().copied()))
        .map_or((0.0, 1.0), |(lo, hi)| padded(lo, hi, 0.05));
    let (xa, ya) = (
        Axis::linear(x0, x1, DEFAULT_TICKS),
        Axis::linear(y0, y1, DEFAULT_TICKS),
    );
    let (xf, yf) = (xa.clone(), ya.clone());
    let mut raw = String::new();
    {
        let root = SVGBackend::with_string(&mut raw, SIZE_PX).into_drawing_area();
        heading(&root, &chart.title, &chart.subtitle).map_err(draw_err("line chart"))?;
        let mut items: Vec<(Swatch, String)> = chart
            .series
            .iter()
            .zip(&tagged)
            .map(|((label, _), &t)| (Swatch::Line(t), label.clone()))
            .collect();
        if let Some(tag) = band {
            items.push((Swatch::Square(tag), chart.ambiguous_label.clone()));
        }
        // The legend's extra rows (many modes) take room from the chart, not the canvas.
        let extra = (legend::rows(&root, &items, 32, SIZE_PX.0 as i32 - 24)? - 1) * legend::ROW_PX;
        let body = root.margin(70, 60 + extra as u32, 8, 8);
        let mut c = ChartBuilder::on(&body)
            .margin(10)
            .margin_right(24)
            .x_label_area_size(50)
            .y_label_area_size(90)
            .build_cartesian_2d(xa, ya)
            .map_err(draw_err("line chart"))?;
        style::mesh(&mut c.configure_mesh())
            .x_desc(chart.x_label.clone())
            .y_desc(chart.y_label.clone())
            .x_label_formatter(&|v| xf.label(*v))
            .y_label_formatter(&|v| yf.label(*v))
            .draw()
            .map_err(draw_err("line chart"))?;
        let map = Map::of(&c);
        if let Some(tag) = band {
            let fill = tags.fill_attrs(tag);
            let bands: String = chart
                .ambiguous
                .iter()
                .map(|&(a, b)| fine::rect(map.px((a, y0)), map.px((b, y1)), &fill))
                .collect();
            layer.place_clipped(&root, &map, bands)?;
        }
        let mut svg = String::new();
        for ((_, values), &tag) in chart.series.iter().zip(&tagged) {
            // A failed point (NaN) breaks the line rather than bridging it.
            let points: Vec<(f64, f64)> = chart
                .xs
                .iter()
                .copied()
                .zip(values.iter().copied())
                .collect();
            svg.push_str(&fine::curve(&tags, tag, &map, &points));
            if chart.xs.len() <= MARKERS_UP_TO {
                for &p in points.iter().filter(|p| p.1.is_finite()) {
                    svg.push_str(&fine::dot(&tags, tag, map.px(p), 3.0));
                }
            }
        }
        layer.place_clipped(&root, &map, svg)?;
        legend::draw(
            &root,
            (&tags, &mut layer),
            &items,
            (32, SIZE_PX.1 as i32 - 34 - extra),
            SIZE_PX.0 as i32 - 24,
        )?;
        root.present().map_err(draw_err("line chart"))?;
    }
    let svg = svg::finish(&raw, &layer, &tags, &chart.title)?;
    Ok(Figure {
        name: chart.name.clone(),
        title: chart.title.clone(),
        svg,
        series: tags.labels(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sweep_draws_one_series_per_mode_and_breaks_at_failures() {
        let xs: Vec<f64> = (0..11).map(|i| 10.0 + 5.0 * f64::from(i)).collect();
        let series: Vec<(String, Vec<f64>)> = (1..=6)
            .map(|j| {
                let v = xs
                    .iter()
                    .map(|x| {
                        if *x == 35.0 {
                            f64::NAN
                        } else {
                            100.0 * f64::from(j) + x
                        }
                    })
                    .collect();
                (format!("mode {j}"), v)
            })
            .collect();
        let fig = figure(&LineChart {
            title: "sweep".into(),
            subtitle: "s".into(),
            x_label: "base_angle_deg (deg)".into(),
            y_label: "Natural frequency (Hz)".into(),
            xs,
            series,
            ambiguous: vec![(30.0, 40.0)],
            ambiguous_label: "tracking ambiguous".into(),
            name: "sweep".into(),
        })
        .unwrap();
        assert_eq!(fig.series.len(), 7);
        // Each mode: one path (broken at the failure), ten markers, one legend swatch.
        assert_eq!(fig.svg.matches("data-series=\"mode 3\"").count(), 12);
        let path = fig
            .svg
            .split("<path d=\"")
            .find(|p| p.contains("data-series=\"mode 3\""))
            .unwrap();
        assert_eq!(path.matches('M').count(), 2, "{path}");
        assert!(fig.svg.contains("base_angle_deg (deg)"));
    }
}
