//! Histograms of Monte Carlo samples: one panel per natural frequency (small multiples on a
//! grid), each with its mean and ±1σ marked, bins chosen by the Freedman-Diaconis rule
//! (bin width `2 IQR n^(-1/3)`; Freedman and Diaconis, *Z. Wahrscheinlichkeitstheorie* 57, 1981),
//! capped at [`MAX_BINS`].

use anyhow::{Result, bail};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::Axis;
use super::fine::{self, Layer, Map};
use super::legend::{self, Swatch};
use super::style::{self, SeriesStyle, Tags};
use super::{Figure, draw_err, heading, svg};

/// Most bins per histogram: beyond this a panel of ~350 px shows no more detail.
pub const MAX_BINS: usize = 60;

/// Figure size (px).
const SIZE_PX: (u32, u32) = (1200, 760);

/// One histogram panel: a label (the mode) and its samples (Hz).
#[derive(Debug, Clone)]
pub struct Panel {
    /// The panel's heading (e.g. "mode 1").
    pub label: String,
    /// The samples; non-finite ones are ignored (and counted by the caller).
    pub samples: Vec<f64>,
}

/// Bin edges for `sorted` samples: Freedman-Diaconis width, between 1 and [`MAX_BINS`] bins.
pub fn bin_edges(sorted: &[f64]) -> Vec<f64> {
    let n = sorted.len();
    let (lo, hi) = (sorted[0], sorted[n - 1]);
    if hi <= lo {
        let h = if lo == 0.0 { 0.5 } else { 1e-6 * lo.abs() };
        return vec![lo - h, hi + h];
    }
    let q = |p: f64| sorted[((n - 1) as f64 * p).round() as usize];
    let iqr = q(0.75) - q(0.25);
    let width = 2.0 * iqr * (n as f64).powf(-1.0 / 3.0);
    let bins = if width > 0.0 {
        (((hi - lo) / width).ceil() as usize).clamp(1, MAX_BINS)
    } else {
        MAX_BINS.min(n)
    };
    (0..=bins)
        .map(|k| lo + (hi - lo) * k as f64 / bins as f64)
        .collect()
}

/// Counts of `samples` in the bins of `edges` (the last bin closed).
pub fn counts(samples: &[f64], edges: &[f64]) -> Vec<usize> {
    let bins = edges.len() - 1;
    let (lo, hi) = (edges[0], edges[bins]);
    let mut c = vec![0; bins];
    for &s in samples {
        if s.is_finite() && s >= lo && s <= hi {
            let k = (((s - lo) / (hi - lo)) * bins as f64).floor() as usize;
            c[k.min(bins - 1)] += 1;
        }
    }
    c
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
            let mut sorted: Vec<f64> = panel
                .samples
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .collect();
            if sorted.is_empty() {
                continue;
            }
            sorted.sort_by(f64::total_cmp);
            let edges = bin_edges(&sorted);
            let c = counts(&sorted, &edges);
            let n = sorted.len() as f64;
            let m = sorted.iter().sum::<f64>() / n;
            let sd =
                (sorted.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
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
    fn freedman_diaconis_bins_hold_every_sample() {
        // A deterministic, roughly normal sample: sums of 12 uniform steps (Irwin-Hall).
        let mut s: Vec<f64> = (0..5000u64)
            .map(|i| {
                (0..12u64)
                    .map(|k| ((i * 7919 + k * 104_729) % 1000) as f64 / 1000.0)
                    .sum::<f64>()
            })
            .collect();
        s.sort_by(f64::total_cmp);
        let e = bin_edges(&s);
        let c = counts(&s, &e);
        assert_eq!(c.iter().sum::<usize>(), 5000);
        assert!((2..=MAX_BINS).contains(&c.len()), "{} bins", c.len());
        let fig = figure(
            "mc",
            "s",
            &[Panel {
                label: "mode 1".into(),
                samples: s,
            }],
            3,
            "hist",
        )
        .unwrap();
        assert_eq!(fig.series, ["samples per bin", "mean", "mean ± 1σ"]);
        // One bar per bin, and the legend's swatch.
        assert_eq!(
            fig.svg.matches("data-series=\"samples per bin\"").count(),
            c.len() + 1
        );
    }
}
