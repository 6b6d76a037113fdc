//! The time-response figure, like the paper's Figs. 4-7: one output DOF's response to an
//! impulse, the analytic sum of sines and any simulations overlaid (top panel), and each
//! simulation's residual, simulation minus analytic, below on its own scale (bottom panel).
//!
//! Values are shown with an SI prefix chosen per panel (m → mm, µm, nm; rad → mrad, µrad,
//! nrad), time in ms. Curves with more points than the plot has pixels are reduced by a
//! min-max envelope ([`super::decimate`]), which keeps every peak.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{Axis, DEFAULT_TICKS};
use super::fine::{self, Layer, Map};
use super::legend::{self, Swatch};
use super::style::{self, SeriesStyle, TagColor, Tags};
use super::{Figure, decimate, draw_err, heading, padded, svg};

/// Points kept per curve after decimation: about two per horizontal pixel of the plot.
const MAX_POINTS: usize = 2400;

/// Figure size (px).
const SIZE_PX: (u32, u32) = (1100, 760);

/// A sampled curve: a label for the legend and `(t_s, value)` points.
#[derive(Debug, Clone)]
pub struct Curve {
    /// Legend label (names the model or method).
    pub label: String,
    /// `(time s, value SI)`.
    pub points: Vec<(f64, f64)>,
}

/// A simulation to overlay: its curve and its residual against the analytic response.
#[derive(Debug, Clone)]
pub struct Simulated {
    /// The simulated response.
    pub curve: Curve,
    /// `(time s, simulation − analytic)` at the simulation's samples.
    pub residual: Vec<(f64, f64)>,
}

/// What to draw.
pub struct ResponsePlot<'a> {
    /// Title (the model's name and the case).
    pub title: String,
    /// A line under the title.
    pub subtitle: String,
    /// The output DOF's name (`x`, `ry`, ...).
    pub output: &'a str,
    /// Whether the output is a rotation (rad) rather than a translation (m).
    pub rotation: bool,
    /// The analytic response.
    pub analytic: Curve,
    /// Simulations overlaid on it.
    pub simulations: Vec<Simulated>,
}

/// The SI prefix that shows values up to `max_abs` as numbers below 1000: its name and
/// factor (value × factor = shown number).
pub fn si_prefix(max_abs: f64) -> (&'static str, f64) {
    const PREFIXES: [(&str, f64); 7] = [
        ("", 1.0),
        ("m", 1e3),
        ("µ", 1e6),
        ("n", 1e9),
        ("p", 1e12),
        ("f", 1e15),
        ("a", 1e18),
    ];
    if !(max_abs.is_finite() && max_abs > 0.0) {
        return PREFIXES[0];
    }
    PREFIXES
        .iter()
        .copied()
        .find(|&(_, f)| max_abs * f >= 1.0)
        .unwrap_or(PREFIXES[PREFIXES.len() - 1])
}

fn extent(points: &[(f64, f64)]) -> (f64, f64, f64, f64) {
    points.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), &(x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)),
    )
}

/// Draws one panel of curves; returns nothing. `unit` is the SI unit, values scaled to the
/// panel's own prefix.
#[allow(clippy::too_many_arguments)]
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (tags, layer): (&Tags, &mut Layer),
    curves: &[(&[(f64, f64)], TagColor)],
    y_name: &str,
    unit: &str,
    x_desc: Option<&str>,
    heading: &str,
    zero_line: bool,
) -> Result<()> {
    let all: Vec<(f64, f64)> = curves.iter().flat_map(|(p, _)| p.iter().copied()).collect();
    let (t0, t1, lo, hi) = extent(&all);
    let (prefix, factor) = si_prefix(lo.abs().max(hi.abs()));
    let (y0, y1) = padded(lo * factor, hi * factor, 0.06);
    let (t0, t1) = if t1 > t0 {
        (t0 * 1e3, t1 * 1e3)
    } else {
        (0.0, 1.0)
    };
    let (xa, ya) = (Axis::linear(t0, t1, DEFAULT_TICKS), Axis::linear(y0, y1, 6));
    let (xf, yf) = (xa.clone(), ya.clone());
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .margin_top(34)
        .margin_right(24)
        .x_label_area_size(if x_desc.is_some() { 50 } else { 30 })
        .y_label_area_size(90)
        .build_cartesian_2d(xa, ya)
        .map_err(draw_err("response"))?;
    let y_desc = format!("{y_name} ({prefix}{unit})");
    let (xl, yl) = (|v: &f64| xf.label(*v), |v: &f64| yf.label(*v));
    let mut mesh = chart.configure_mesh();
    style::mesh(&mut mesh)
        .y_desc(y_desc)
        .x_label_formatter(&xl)
        .y_label_formatter(&yl);
    if let Some(x) = x_desc {
        mesh.x_desc(x);
    }
    mesh.draw().map_err(draw_err("response"))?;
    area.draw(&Text::new(
        heading.to_string(),
        (100, 8),
        style::text(style::LABEL_PX, style::INK).pos(Pos::new(HPos::Left, VPos::Top)),
    ))
    .map_err(draw_err("response"))?;
    let map = Map::of(&chart);
    let mut svg = String::new();
    if zero_line {
        svg.push_str(&format!(
            "<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1\"/>",
            fine::path_data([map.px((t0, 0.0)), map.px((t1, 0.0))]),
            style::svg_hex(style::MUTED)
        ));
    }
    for (points, tag) in curves {
        let scaled: Vec<(f64, f64)> = decimate(points, MAX_POINTS)
            .into_iter()
            .map(|(t, v)| (t * 1e3, v * factor))
            .collect();
        svg.push_str(&fine::curve(tags, *tag, &map, &scaled));
    }
    layer.place_clipped(area, &map, svg)
}

/// The time-response figure.
pub fn figure(plot: &ResponsePlot<'_>) -> Result<Figure> {
    super::font::register();
    let unit = if plot.rotation { "rad" } else { "m" };
    let mut tags = Tags::new();
    let mut layer = Layer::new();
    let analytic = tags.series(plot.analytic.label.clone(), SeriesStyle::nth(0));
    let sims: Vec<TagColor> = plot
        .simulations
        .iter()
        .enumerate()
        .map(|(i, s)| tags.series(s.curve.label.clone(), SeriesStyle::nth(i + 1)))
        .collect();
    let residual_tags: Vec<TagColor> = plot
        .simulations
        .iter()
        .enumerate()
        .map(|(i, s)| {
            tags.series(
                format!("{} − analytic", s.curve.label),
                SeriesStyle::nth(i + 1),
            )
        })
        .collect();
    let mut raw = String::new();
    {
        let root = SVGBackend::with_string(&mut raw, SIZE_PX).into_drawing_area();
        heading(&root, &plot.title, &plot.subtitle).map_err(draw_err("response"))?;
        let body = root.margin(70, 60, 8, 8);
        let mut top_curves: Vec<(&[(f64, f64)], TagColor)> =
            vec![(plot.analytic.points.as_slice(), analytic)];
        top_curves.extend(
            plot.simulations
                .iter()
                .zip(&sims)
                .map(|(s, &t)| (s.curve.points.as_slice(), t)),
        );
        if plot.simulations.is_empty() {
            panel(
                &body,
                (&tags, &mut layer),
                &top_curves,
                plot.output,
                unit,
                Some("Time (ms)"),
                "Response",
                true,
            )?;
        } else {
            let h = body.dim_in_pixel().1;
            let (top, bottom) = body.split_vertically(h * 3 / 5);
            panel(
                &top,
                (&tags, &mut layer),
                &top_curves,
                plot.output,
                unit,
                None,
                "Response",
                true,
            )?;
            let residuals: Vec<(&[(f64, f64)], TagColor)> = plot
                .simulations
                .iter()
                .zip(&residual_tags)
                .map(|(s, &t)| (s.residual.as_slice(), t))
                .collect();
            panel(
                &bottom,
                (&tags, &mut layer),
                &residuals,
                &format!("Δ{}", plot.output),
                unit,
                Some("Time (ms)"),
                "Residual: simulation − analytic (own scale)",
                true,
            )?;
        }
        let mut items = vec![(Swatch::Line(analytic), plot.analytic.label.clone())];
        items.extend(
            plot.simulations
                .iter()
                .zip(&sims)
                .map(|(s, &t)| (Swatch::Line(t), s.curve.label.clone())),
        );
        legend::draw(
            &root,
            (&tags, &mut layer),
            &items,
            (32, SIZE_PX.1 as i32 - 30),
            SIZE_PX.0 as i32 - 24,
        )?;
        root.present().map_err(draw_err("response"))?;
    }
    let svg = svg::finish(&raw, &layer, &tags, &plot.title)?;
    Ok(Figure {
        name: format!("response-{}", plot.output),
        title: plot.title.clone(),
        svg,
        series: tags.labels(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefixes_keep_numbers_below_a_thousand() {
        assert_eq!(si_prefix(1.31e-6).0, "µ");
        assert_eq!(si_prefix(4.5e-7).0, "n");
        assert_eq!(si_prefix(2.0).0, "");
        assert_eq!(si_prefix(0.0).0, "");
    }
}
