//! A heat map of one quantity over a two-parameter grid (a two-parameter sweep, a workspace map
//! of the first natural frequency over two pose coordinates), with a colour bar, and the
//! viridis colour map it uses.
//!
//! # Colour map
//!
//! Viridis (van der Walt and Smith, matplotlib, 2015): perceptually uniform, readable by
//! colour-blind readers, and its lightness rises monotonically, so it survives grayscale
//! printing. Stored as nine anchors of the original 256-entry table, interpolated linearly in
//! sRGB (the error against the full table is below 2 of 255 per channel).

use anyhow::{Result, bail};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{Axis, DEFAULT_TICKS};
use super::fine::{self, Layer, Map};
use super::style::{self, SeriesStyle, Tags};
use super::{Figure, draw_err, finite_extent, heading, svg};

/// Viridis at 0, 1/8, ..., 1 (entries 0, 32, ..., 255 of matplotlib's table).
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// The viridis colour of `t` in `[0, 1]` (clamped).
pub fn viridis(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let u = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let lerp = |p: u8, q: u8| (f64::from(p) + (f64::from(q) - f64::from(p)) * u).round() as u8;
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// Cells of the colour bar: enough for a smooth ramp, few enough for a small SVG.
const BAR_STEPS: usize = 64;

/// Figure size (px).
const SIZE_PX: (u32, u32) = (1000, 760);

/// What to draw.
#[derive(Debug, Clone)]
pub struct HeatMap {
    /// Title.
    pub title: String,
    /// A line under the title.
    pub subtitle: String,
    /// The horizontal parameter's axis label, with unit.
    pub x_label: String,
    /// The vertical parameter's axis label, with unit.
    pub y_label: String,
    /// The quantity's label for the colour bar, with unit.
    pub value_label: String,
    /// Grid values of the horizontal parameter (ascending).
    pub xs: Vec<f64>,
    /// Grid values of the vertical parameter (ascending).
    pub ys: Vec<f64>,
    /// `values[j][i]` at `(xs[i], ys[j])`; NaN marks a point where the model failed (drawn
    /// hatched gray).
    pub values: Vec<Vec<f64>>,
    /// A point to mark (e.g. the worst pose found) and its label.
    pub marker: Option<((f64, f64), String)>,
    /// File stem of the figure.
    pub name: String,
}

/// Cell edges around grid values: midpoints between neighbours, half a step beyond the ends.
fn edges(v: &[f64]) -> Vec<f64> {
    if v.len() == 1 {
        let h = if v[0] == 0.0 { 0.5 } else { 0.05 * v[0].abs() };
        return vec![v[0] - h, v[0] + h];
    }
    let mut e = Vec::with_capacity(v.len() + 1);
    e.push(v[0] - (v[1] - v[0]) / 2.0);
    for w in v.windows(2) {
        e.push((w[0] + w[1]) / 2.0);
    }
    let n = v.len();
    e.push(v[n - 1] + (v[n - 1] - v[n - 2]) / 2.0);
    e
}

/// The heat-map figure.
pub fn figure(map: &HeatMap) -> Result<Figure> {
    super::font::register();
    let (nx, ny) = (map.xs.len(), map.ys.len());
    if nx == 0 || ny == 0 || map.values.len() != ny || map.values.iter().any(|r| r.len() != nx) {
        bail!("a heat map needs values[{ny}][{nx}] on a non-empty grid");
    }
    let (lo, hi) = match finite_extent(map.values.iter().flatten().copied()) {
        Some((lo, hi)) if hi > lo => (lo, hi),
        Some((lo, _)) => (lo - 0.5, lo + 0.5),
        None => (0.0, 1.0),
    };
    let t = |v: f64| (v - lo) / (hi - lo);
    let mut tags = Tags::new();
    let mut layer = Layer::new();
    // The cells are one group with the quantity's label (not one series each: a 256 x 256
    // grid is 65536 cells).
    let cells_tag = tags.series(map.value_label.clone(), SeriesStyle::solid(style::INK, 1));
    let marker = map
        .marker
        .as_ref()
        .map(|(_, label)| tags.series(label.clone(), SeriesStyle::solid(WHITE, 3)));
    let (xe, ye) = (edges(&map.xs), edges(&map.ys));
    let (xa, ya) = (
        Axis::linear(xe[0], xe[nx], DEFAULT_TICKS),
        Axis::linear(ye[0], ye[ny], DEFAULT_TICKS),
    );
    let ca = Axis::linear(lo, hi, DEFAULT_TICKS);
    let (xf, yf, cf) = (xa.clone(), ya.clone(), ca.clone());
    let mut raw = String::new();
    {
        let root = SVGBackend::with_string(&mut raw, SIZE_PX).into_drawing_area();
        heading(&root, &map.title, &map.subtitle).map_err(draw_err("heat map"))?;
        let body = root.margin(70, 8, 8, 8);
        let (main, bar) = body.split_horizontally(body.dim_in_pixel().0 - 170);
        let mut chart = ChartBuilder::on(&main)
            .margin(10)
            .margin_top(16)
            .x_label_area_size(50)
            .y_label_area_size(90)
            .build_cartesian_2d(xa, ya)
            .map_err(draw_err("heat map"))?;
        style::mesh(&mut chart.configure_mesh())
            .disable_mesh()
            .x_desc(map.x_label.clone())
            .y_desc(map.y_label.clone())
            .x_label_formatter(&|v| xf.label(*v))
            .y_label_formatter(&|v| yf.label(*v))
            .draw()
            .map_err(draw_err("heat map"))?;
        let m = Map::of(&chart);
        let mut cells = format!(
            "<g {} shape-rendering=\"crispEdges\">",
            tags.fill_attrs(cells_tag)
        );
        for (j, row) in map.values.iter().enumerate() {
            for (i, &v) in row.iter().enumerate() {
                let color = if v.is_finite() {
                    viridis(t(v))
                } else {
                    style::GRID
                };
                cells.push_str(&fine::rect(
                    m.px((xe[i], ye[j])),
                    m.px((xe[i + 1], ye[j + 1])),
                    &format!("fill=\"{}\"", style::svg_hex(color)),
                ));
            }
        }
        cells.push_str("</g>");
        layer.place(&root, cells)?;
        if let (Some(((x, y), _)), Some(tag)) = (&map.marker, marker) {
            let at = m.px((*x, *y));
            let ring = |r: f64, attrs: String, w: f64| {
                format!(
                    "<circle cx=\"{}\" cy=\"{}\" r=\"{r}\" fill=\"none\" {attrs} stroke-width=\"{w}\"/>",
                    fine::c(at.0),
                    fine::c(at.1)
                )
            };
            layer.place(
                &root,
                ring(8.0, tags.stroke_attrs(tag), 3.0)
                    + &ring(10.0, "stroke=\"#000000\"".into(), 1.0),
            )?;
        }
        // The colour bar.
        let mut cb = ChartBuilder::on(&bar)
            .margin(10)
            .margin_top(16)
            .margin_right(10)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(Axis::linear(0.0, 1.0, 1), ca)
            .map_err(draw_err("heat map"))?;
        style::mesh(&mut cb.configure_mesh())
            .disable_mesh()
            .disable_x_axis()
            .y_desc(map.value_label.clone())
            .y_label_formatter(&|v| cf.label(*v))
            .draw()
            .map_err(draw_err("heat map"))?;
        let cm = Map::of(&cb);
        let steps: String = (0..BAR_STEPS)
            .map(|k| {
                let a = lo + (hi - lo) * k as f64 / BAR_STEPS as f64;
                let b = lo + (hi - lo) * (k + 1) as f64 / BAR_STEPS as f64;
                let color = viridis((k as f64 + 0.5) / BAR_STEPS as f64);
                fine::rect(
                    cm.px((0.0, a)),
                    cm.px((1.0, b)),
                    &format!("fill=\"{}\"", style::svg_hex(color)),
                )
            })
            .collect();
        layer.place(
            &root,
            format!("<g shape-rendering=\"crispEdges\">{steps}</g>"),
        )?;
        if let Some((_, label)) = &map.marker {
            root.draw(&Text::new(
                format!("○ {label}"),
                (120, SIZE_PX.1 as i32 - 16),
                style::text(style::TICK_PX, style::INK).pos(Pos::new(HPos::Left, VPos::Bottom)),
            ))
            .map_err(draw_err("heat map"))?;
        }
        root.present().map_err(draw_err("heat map"))?;
    }
    let svg = svg::finish(&raw, &layer, &tags, &map.title)?;
    Ok(Figure {
        name: map.name.clone(),
        title: map.title.clone(),
        svg,
        series: tags.labels(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_brightens_monotonically_and_hits_its_ends() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        let luma = |c: RGBColor| {
            0.2126 * f64::from(c.0) + 0.7152 * f64::from(c.1) + 0.0722 * f64::from(c.2)
        };
        let mut last = -1.0;
        for i in 0..=200 {
            let l = luma(viridis(f64::from(i) / 200.0));
            assert!(l >= last, "step {i}");
            last = l;
        }
    }

    #[test]
    fn a_heat_map_draws_every_cell_and_marks_the_worst_point() {
        let xs: Vec<f64> = (0..5).map(f64::from).collect();
        let ys: Vec<f64> = (0..4).map(|j| f64::from(j) * 0.5).collect();
        let values: Vec<Vec<f64>> = ys
            .iter()
            .map(|y| xs.iter().map(|x| 100.0 + x - y).collect())
            .collect();
        let fig = figure(&HeatMap {
            title: "t".into(),
            subtitle: "s".into(),
            x_label: "a (m)".into(),
            y_label: "b (deg)".into(),
            value_label: "first frequency (Hz)".into(),
            xs,
            ys,
            values,
            marker: Some(((0.0, 1.5), "lowest: 98.5 Hz".into())),
            name: "map".into(),
        })
        .unwrap();
        assert_eq!(fig.series, ["first frequency (Hz)", "lowest: 98.5 Hz"]);
        let cells = fig
            .svg
            .split("data-series=\"first frequency (Hz)\"")
            .nth(1)
            .and_then(|g| g.split("</g>").next())
            .unwrap();
        assert_eq!(cells.matches("<rect").count(), 20);
        assert!(fig.svg.contains("a (m)") && fig.svg.contains("b (deg)"));
    }

    #[test]
    fn a_256_by_256_map_draws() {
        let xs: Vec<f64> = (0..256).map(f64::from).collect();
        let values: Vec<Vec<f64>> = xs
            .iter()
            .map(|y| xs.iter().map(|x| (x * y).sqrt()).collect())
            .collect();
        let fig = figure(&HeatMap {
            title: "t".into(),
            subtitle: "s".into(),
            x_label: "a (m)".into(),
            y_label: "b (m)".into(),
            value_label: "v (Hz)".into(),
            xs: xs.clone(),
            ys: xs,
            values,
            marker: None,
            name: "map".into(),
        })
        .unwrap();
        assert!(fig.svg.matches("<rect").count() >= 65536);
    }
}
