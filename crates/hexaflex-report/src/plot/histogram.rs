//! Histograms of Monte Carlo samples: one panel per natural frequency (small multiples on a
//! grid), each with its mean and ±1σ marked. The bins and counts are the run's
//! ([`hexaflex::uncertainty::Histogram`]: Scott's rule, counted while the run streams).

use anyhow::{Result, bail};
use hexaflex::uncertainty::Histogram;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::Axis;
use super::fine::{self, Layer, Map};
use super::legend::{self, Swatch};
use super::style::{self, SeriesStyle, Tags};
use super::{Figure, draw_err, heading, svg};

/// Figure size (px).
const SIZE_PX: (u32, u32) = (1200, 760);

/// One histogram panel: a label (the mode), its histogram and the samples' mean and standard
/// deviation (Hz).
#[derive(Debug, Clone)]
pub struct Panel {
    /// The panel's heading (e.g. "mode 1").
    pub label: String,
    /// The bins and their counts.
    pub histogram: Histogram,
    /// The samples' mean (Hz).
    pub mean: f64,
    /// The samples' standard deviation (Hz).
    pub std: f64,
}

/// The histogram figure: `panels` on a grid of `columns` columns.
pub fn figure(
    title: &str,
    subtitle: &str,
    panels: &[Panel],
    columns: usize,
    name: &str,
) -> Result<Figure> {
    super::font::register();
    if panels.is_empty() || columns == 0 {
        bail!("a histogram figure needs at least one panel");
    }
    let mut tags = Tags::new();
    let mut layer = Layer::new();
    let bars = tags.series("samples per bin", SeriesStyle::solid(style::SKY, 1));
    let mean = tags.series("mean", SeriesStyle::solid(style::BLACK, 2));
    let sigma = tags.series(
        "mean ± 1σ",
        SeriesStyle::solid(style::VERMILLION, 2).dashed("6 4"),
    );
    let rows = panels.len().div_ceil(columns);
    let mut raw = String::new();
    {
        let root = SVGBackend::with_string(&mut raw, SIZE_PX).into_drawing_area();
        heading(&root, title, subtitle).map_err(draw_err("histogram"))?;
        let body = root.margin(70, 44, 8, 8);
        let areas = body.split_evenly((rows, columns));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            let (edges, c) = (&panel.histogram.edges, &panel.histogram.counts);
            if c.iter().sum::<u64>() == 0 {
                continue;
            }
            let (m, sd) = (panel.mean, panel.std);
            let top = c.iter().copied().max().unwrap_or(1) as f64 * 1.12;
            let (x0, x1) = (edges[0], edges[edges.len() - 1]);
            let (xa, ya) = (Axis::linear(x0, x1, 4), Axis::linear(0.0, top, 4));
            let (xf, yf) = (xa.clone(), ya.clone());
            let mut chart = ChartBuilder::on(area)
                .margin(8)
                .margin_top(30)
                .margin_right(16)
                .x_label_area_size(44)
                .y_label_area_size(64)
                .build_cartesian_2d(xa, ya)
                .map_err(draw_err("histogram"))?;
            style::mesh(&mut chart.configure_mesh())
                .x_desc("Frequency (Hz)")
                .y_desc("Samples per bin")
                .x_label_formatter(&|v| xf.label(*v))
                .y_label_formatter(&|v| yf.label(*v))
                .axis_desc_style(style::text(style::TICK_PX, style::INK))
                .label_style(style::text(style::NOTE_PX, style::INK))
                .draw()
                .map_err(draw_err("histogram"))?;
            area.draw(&Text::new(
                format!("{}: {:.3} ± {:.3} Hz", panel.label, m, sd),
                (72, 6),
                style::text(style::TICK_PX, style::INK).pos(Pos::new(HPos::Left, VPos::Top)),
            ))
            .map_err(draw_err("histogram"))?;
            let map = Map::of(&chart);
            let fill = tags.fill_attrs(bars);
            let mut svg: String = c
                .iter()
                .enumerate()
                .map(|(k, &count)| {
                    fine::rect(
                        map.px((edges[k], 0.0)),
                        map.px((edges[k + 1], count as f64)),
                        &fill,
                    )
                })
                .collect();
            let vertical = |x: f64| [(x, 0.0), (x, top)];
            svg.push_str(&fine::curve(&tags, mean, &map, &vertical(m)));
            for x in [m - sd, m + sd] {
                svg.push_str(&fine::curve(&tags, sigma, &map, &vertical(x)));
            }
            layer.place_clipped(&root, &map, svg)?;
        }
        legend::draw(
            &root,
            (&tags, &mut layer),
            &[
                (Swatch::Square(bars), "samples per bin".to_string()),
                (Swatch::Line(mean), "mean of the samples".to_string()),
                (
                    Swatch::Line(sigma),
                    "mean ± 1σ (sample standard deviation)".to_string(),
                ),
            ],
            (32, SIZE_PX.1 as i32 - 24),
            SIZE_PX.0 as i32 - 24,
        )?;
        root.present().map_err(draw_err("histogram"))?;
    }
    let svg = svg::finish(&raw, &layer, &tags, title)?;
    Ok(Figure {
        name: name.to_string(),
        title: title.to_string(),
        svg,
        series: tags.labels(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_bin_is_a_bar_and_the_legend_names_every_line() {
        let histogram = Histogram {
            edges: vec![10.0, 11.0, 12.0, 13.0],
            counts: vec![3, 9, 4],
        };
        let fig = figure(
            "mc",
            "s",
            &[Panel {
                label: "mode 1".into(),
                histogram,
                mean: 11.4,
                std: 0.7,
            }],
            3,
            "hist",
        )
        .unwrap();
        assert_eq!(fig.series, ["samples per bin", "mean", "mean ± 1σ"]);
        // One bar per bin, and the legend's swatch.
        assert_eq!(
            fig.svg.matches("data-series=\"samples per bin\"").count(),
            4
        );
        assert!(fig.svg.contains("mean ± 1σ (sample standard deviation)"));
    }
}
