//! Bode diagrams like the paper's Figs. 8-9: the magnitude (dB) and phase (deg) of the transfer
//! from one input wrench component to one output DOF, on a logarithmic frequency axis, for the
//! equivalent model and each strut-mass ratio; beside them, the magnitude zoomed around one
//! chosen mode on a linear frequency axis, computed on its own dense grid, where the shifts
//! between the models show, with each curve's peak frequency in the window listed below it.
//!
//! Magnitudes are in dB of the SI ratio (`20 log10 |H|`, `|H|` in m/N, rad/(N m), ...);
//! phases are wrapped to (−180°, 180°].

use anyhow::{Result, bail};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{Axis, DEFAULT_TICKS};
use super::fine::{self, Layer, Map};
use super::legend::{self, Swatch};
use super::style::{self, SeriesStyle, TagColor, Tags};
use super::{Figure, draw_err, finite_extent, heading, padded, svg};

/// Figure size (px).
const SIZE_PX: (u32, u32) = (1300, 820);

/// One frequency-response curve.
#[derive(Debug, Clone)]
pub struct BodeCurve {
    /// Legend label (the model: "equivalent model", "strut mass ratio 1%").
    pub label: String,
    /// `|H|` (SI output per input) at each frequency.
    pub magnitude: Vec<f64>,
    /// Phase (deg) at each frequency.
    pub phase_deg: Vec<f64>,
}

/// What to draw.
#[derive(Debug, Clone)]
pub struct BodePlot {
    /// Title.
    pub title: String,
    /// A line under the title.
    pub subtitle: String,
    /// Frequencies (Hz, ascending, positive), shared by the curves.
    pub frequencies_hz: Vec<f64>,
    /// The curves, the equivalent model first.
    pub curves: Vec<BodeCurve>,
    /// The magnitude's unit (`m/N`, `rad/(N m)`, ...).
    pub unit: String,
    /// The zoomed panel.
    pub zoom: Option<BodeZoom>,
    /// File stem of the figure.
    pub name: String,
}

/// The zoomed panel: the magnitudes near one mode on their own, denser grid.
#[derive(Debug, Clone)]
pub struct BodeZoom {
    /// The mode's frequency (Hz), the window's centre.
    pub centre_hz: f64,
    /// The window's grid (Hz, ascending).
    pub frequencies_hz: Vec<f64>,
    /// `|H|` of each curve (in [`BodePlot::curves`]' order) on that grid.
    pub magnitudes: Vec<Vec<f64>>,
}

/// The frequency (Hz) of the largest finite value of `magnitude` on `frequencies_hz`.
pub fn peak_hz(frequencies_hz: &[f64], magnitude: &[f64]) -> Option<f64> {
    frequencies_hz
        .iter()
        .zip(magnitude)
        .filter(|(_, m)| m.is_finite())
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(f, _)| *f)
}

/// How a peak frequency is written in the zoomed panel: to 0.1 mHz, finer than the smallest
/// strut-mass shift drawn (1e-4 relative of 120 Hz is 12 mHz).
pub fn peak_label(frequency_hz: f64) -> String {
    format!("peak {frequency_hz:.4} Hz")
}

fn db(m: f64) -> f64 {
    20.0 * m.max(f64::MIN_POSITIVE).log10()
}

/// Draws magnitude or phase curves on a log-frequency chart; `y` is the value axis.
#[allow(clippy::too_many_arguments)]
fn log_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &mut Pen<'_>,
    f: &[f64],
    curves: &[(Vec<f64>, TagColor)],
    y_desc: &str,
    x_desc: Option<&str>,
    y: Axis,
    heading: &str,
) -> Result<()> {
    let x = Axis::log(f[0], f[f.len() - 1]);
    let (xf, yf) = (x.clone(), y.clone());
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .margin_top(32)
        .margin_right(20)
        .x_label_area_size(if x_desc.is_some() { 48 } else { 28 })
        .y_label_area_size(78)
        .build_cartesian_2d(x, y)
        .map_err(draw_err("bode"))?;
    let (xl, yl) = (|v: &f64| xf.label(*v), |v: &f64| yf.label(*v));
    let mut mesh = chart.configure_mesh();
    style::mesh(&mut mesh)
        .y_desc(y_desc)
        .x_label_formatter(&xl)
        .y_label_formatter(&yl);
    if let Some(x) = x_desc {
        mesh.x_desc(x);
    }
    mesh.draw().map_err(draw_err("bode"))?;
    area.draw(&Text::new(
        heading.to_string(),
        (90, 6),
        style::text(style::LABEL_PX, style::INK).pos(Pos::new(HPos::Left, VPos::Top)),
    ))
    .map_err(draw_err("bode"))?;
    let map = Map::of(&chart);
    let mut svg = String::new();
    for (values, tag) in curves {
        let points: Vec<(f64, f64)> = f.iter().copied().zip(values.iter().copied()).collect();
        svg.push_str(&fine::curve(pen.tags, *tag, &map, &points));
    }
    pen.layer.place_clipped(area, &map, svg)
}

/// The figure's series tags and sub-pixel layer, lent to each panel.
struct Pen<'a> {
    tags: &'a Tags,
    layer: &'a mut Layer,
}

/// The zoomed panel: magnitudes on a linear frequency axis (top) and each curve's peak
/// frequency in the window (below).
fn zoom_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &mut Pen<'_>,
    plot: &BodePlot,
    zoom: &BodeZoom,
    tagged: &[TagColor],
    mag_desc: &str,
    fallback_range: (f64, f64),
) -> Result<()> {
    let f = &zoom.frequencies_hz;
    let (z0, z1) = (f[0], f[f.len() - 1]);
    let inside: Vec<(Vec<(f64, f64)>, TagColor)> = zoom
        .magnitudes
        .iter()
        .zip(tagged)
        .map(|(m, &t)| {
            (
                f.iter()
                    .copied()
                    .zip(m.iter().map(|&v| db(v)))
                    .filter(|(_, y)| y.is_finite())
                    .collect(),
                t,
            )
        })
        .collect();
    let range = finite_extent(inside.iter().flat_map(|(p, _)| p.iter().map(|q| q.1)))
        .map_or(fallback_range, |(lo, hi)| padded(lo, hi, 0.05));
    let rows = plot.curves.len() as u32 + 1;
    let list_px = (rows as f64 * style::TICK_PX * 1.6) as u32 + 16;
    let h = area.dim_in_pixel().1;
    let (chart_area, list) = area.split_vertically(h.saturating_sub(list_px));
    let (xa, ya) = (
        Axis::linear(z0, z1, 5),
        Axis::linear(range.0, range.1, DEFAULT_TICKS),
    );
    let (xf, yf) = (xa.clone(), ya.clone());
    let mut chart = ChartBuilder::on(&chart_area)
        .margin(10)
        .margin_top(32)
        .margin_left(16)
        .x_label_area_size(48)
        .y_label_area_size(78)
        .build_cartesian_2d(xa, ya)
        .map_err(draw_err("bode"))?;
    style::mesh(&mut chart.configure_mesh())
        .x_desc("Frequency (Hz)")
        .y_desc(mag_desc.to_string())
        .x_label_formatter(&|v| xf.label(*v))
        .y_label_formatter(&|v| yf.label(*v))
        .draw()
        .map_err(draw_err("bode"))?;
    chart_area
        .draw(&Text::new(
            format!("Zoom: magnitude near {:.1} Hz", zoom.centre_hz),
            (94, 6),
            style::text(style::LABEL_PX, style::INK).pos(Pos::new(HPos::Left, VPos::Top)),
        ))
        .map_err(draw_err("bode"))?;
    let map = Map::of(&chart);
    let svg: String = inside
        .iter()
        .map(|(points, tag)| fine::curve(pen.tags, *tag, &map, points))
        .collect();
    pen.layer.place_clipped(area, &map, svg)?;
    let row_px = (style::TICK_PX * 1.6) as i32;
    list.draw(&Text::new(
        "Peak in the window".to_string(),
        (110, 4),
        style::text(style::TICK_PX, style::INK).pos(Pos::new(HPos::Left, VPos::Top)),
    ))
    .map_err(draw_err("bode"))?;
    let mut swatches = String::new();
    for (i, (m, tag)) in zoom.magnitudes.iter().zip(tagged).enumerate() {
        let y = 4 + row_px * (i as i32 + 1) + row_px / 2;
        let label = peak_hz(f, m).map_or_else(|| "no peak".to_string(), peak_label);
        let (xr, yr) = list.get_pixel_range();
        let (ox, oy) = (f64::from(xr.start), f64::from(yr.start + y));
        swatches += &fine::segment(
            pen.tags,
            *tag,
            (ox + 110.0, oy),
            (ox + 146.0, oy),
            f64::from(tag.width),
        );
        list.draw(&Text::new(
            label,
            (154, y),
            style::text(style::TICK_PX, style::INK).pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(draw_err("bode"))?;
    }
    pen.layer.place(area, swatches)
}

/// The Bode figure.
pub fn figure(plot: &BodePlot) -> Result<Figure> {
    super::font::register();
    let f = &plot.frequencies_hz;
    if f.len() < 2 || f.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        bail!("a Bode diagram needs at least two positive frequencies");
    }
    if plot
        .curves
        .iter()
        .any(|c| c.magnitude.len() != f.len() || c.phase_deg.len() != f.len())
    {
        bail!("every Bode curve needs one value per frequency");
    }
    if let Some(z) = &plot.zoom
        && (z.frequencies_hz.len() < 2
            || z.magnitudes.len() != plot.curves.len()
            || z.magnitudes
                .iter()
                .any(|m| m.len() != z.frequencies_hz.len()))
    {
        bail!("the zoomed Bode panel needs one value per frequency of each curve");
    }
    let mut tags = Tags::new();
    let mut layer = Layer::new();
    let tagged: Vec<TagColor> = plot
        .curves
        .iter()
        .enumerate()
        .map(|(i, c)| tags.series(c.label.clone(), SeriesStyle::nth(i)))
        .collect();
    let mags: Vec<(Vec<f64>, TagColor)> = plot
        .curves
        .iter()
        .zip(&tagged)
        .map(|(c, &t)| (c.magnitude.iter().map(|&m| db(m)).collect(), t))
        .collect();
    let phases: Vec<(Vec<f64>, TagColor)> = plot
        .curves
        .iter()
        .zip(&tagged)
        .map(|(c, &t)| (c.phase_deg.clone(), t))
        .collect();
    let (lo, hi) = finite_extent(mags.iter().flat_map(|(x, _)| x.iter().copied()))
        .unwrap_or((f64::INFINITY, f64::NEG_INFINITY));
    let mag_range = padded(lo, hi, 0.05);
    let mut raw = String::new();
    {
        let root = SVGBackend::with_string(&mut raw, SIZE_PX).into_drawing_area();
        heading(&root, &plot.title, &plot.subtitle).map_err(draw_err("bode"))?;
        let body = root.margin(70, 64, 8, 8);
        let (main, side) = match plot.zoom {
            Some(_) => {
                let (a, b) = body.split_horizontally(body.dim_in_pixel().0 * 63 / 100);
                (a, Some(b))
            }
            None => (body, None),
        };
        let h = main.dim_in_pixel().1;
        let (top, bottom) = main.split_vertically(h / 2);
        let mag_desc = format!("|H| (dB re 1 {})", plot.unit);
        let mut pen = Pen {
            tags: &tags,
            layer: &mut layer,
        };
        log_panel(
            &top,
            &mut pen,
            f,
            &mags,
            &mag_desc,
            None,
            Axis::linear(mag_range.0, mag_range.1, DEFAULT_TICKS),
            "Magnitude",
        )?;
        log_panel(
            &bottom,
            &mut pen,
            f,
            &phases,
            "Phase (deg)",
            Some("Frequency (Hz)"),
            Axis::phase_deg(-190.0, 190.0),
            "Phase",
        )?;
        if let (Some(area), Some(zoom)) = (side, &plot.zoom) {
            zoom_panel(&area, &mut pen, plot, zoom, &tagged, &mag_desc, mag_range)?;
        }
        let items: Vec<(Swatch, String)> = plot
            .curves
            .iter()
            .zip(&tagged)
            .map(|(c, &t)| (Swatch::Line(t), c.label.clone()))
            .collect();
        legend::draw(
            &root,
            (&tags, &mut layer),
            &items,
            (32, SIZE_PX.1 as i32 - 34),
            SIZE_PX.0 as i32 - 24,
        )?;
        root.present().map_err(draw_err("bode"))?;
    }
    let svg = svg::finish(&raw, &layer, &tags, &plot.title)?;
    Ok(Figure {
        name: plot.name.clone(),
        title: plot.title.clone(),
        svg,
        series: tags.labels(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A single-DOF oscillator's receptance `1 / (k - m ω²)` (undamped): its magnitude falls
    /// 40 dB per decade above resonance and its phase steps from 0 to −180°.
    fn oscillator(f: &[f64], f_n: f64) -> BodeCurve {
        let k = 1e7;
        let (magnitude, phase_deg) = f
            .iter()
            .map(|&x| {
                let h = 1.0 / (k * (1.0 - (x / f_n).powi(2)));
                (h.abs(), if h >= 0.0 { 0.0 } else { -180.0 })
            })
            .unzip();
        BodeCurve {
            label: format!("oscillator at {f_n} Hz"),
            magnitude,
            phase_deg,
        }
    }

    #[test]
    fn a_bode_figure_has_one_series_per_curve_in_every_panel() {
        let f: Vec<f64> = (0..400)
            .map(|i| 10f64.powf(1.0 + 2.0 * f64::from(i) / 399.0))
            .collect();
        // 110 to 130 Hz by 0.1 Hz: the peaks fall on grid points next to the poles.
        let zoom_f: Vec<f64> = (0..=200)
            .map(|i| 110.0 + 0.1 * f64::from(i) + 0.03)
            .collect();
        let plot = BodePlot {
            title: "test".into(),
            subtitle: "two oscillators".into(),
            frequencies_hz: f.clone(),
            curves: vec![oscillator(&f, 120.0), oscillator(&f, 118.0)],
            unit: "m/N".into(),
            zoom: Some(BodeZoom {
                centre_hz: 120.0,
                frequencies_hz: zoom_f.clone(),
                magnitudes: vec![
                    oscillator(&zoom_f, 120.0).magnitude,
                    oscillator(&zoom_f, 118.0).magnitude,
                ],
            }),
            name: "bode-test".into(),
        };
        let fig = figure(&plot).unwrap();
        assert_eq!(fig.series, ["oscillator at 120 Hz", "oscillator at 118 Hz"]);
        // Three panels draw each curve (magnitude, phase, zoom) with sub-pixel coordinates.
        for label in &fig.series {
            let n = fig.svg.matches(&format!("data-series=\"{label}\"")).count();
            assert!(n >= 4, "{label}: {n}");
        }
        assert_eq!(fig.svg.matches("clip-path=").count(), 3);
        for axis in ["|H| (dB re 1 m/N)", "Phase (deg)", "Frequency (Hz)"] {
            assert!(fig.svg.contains(axis), "{axis}");
        }
        // The peaks next to 120 and 118 Hz, each listed under the zoom.
        assert!(fig.svg.contains("peak 120.0300 Hz"), "{}", fig.svg.len());
        assert!(fig.svg.contains("peak 118.0300 Hz"));
        let bad = BodePlot {
            frequencies_hz: vec![1.0],
            ..plot
        };
        assert!(figure(&bad).is_err());
    }
}
