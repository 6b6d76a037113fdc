//! The mode chart: each mode's natural frequency (bars, left) beside its modal effective mass
//! fractions per DOF (a table of shaded cells, right; see `hexaflex::modal_mass`). A column
//! sums to 100%: it shows which modes carry that DOF's mass; a row shows the mode's dominant
//! DOFs. Cells are shaded on a single-hue scale whose lightness falls with the fraction, so
//! the chart reads the same in grayscale, and each cell prints its value.

use anyhow::Result;
use hexaflex::modal_mass::ModalMass;
use hexaflex::modes::Modes;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::Axis;
use super::fine::{self, Layer, Map};
use super::style::{self, SeriesStyle, Tags};
use super::{Figure, draw_err, heading, svg};

/// Figure size (px).
const SIZE_PX: (u32, u32) = (1200, 600);

/// Fractions below this print as a blank cell (0.05%: below the one decimal shown).
const BLANK_BELOW: f64 = 5e-4;

/// The shade of a fraction `f` in `[0, 1]`: white to Okabe-Ito blue's dark end, linear in
/// sRGB between white, blue (`#0072B2`) at 60% and a dark blue (`#002A4A`) at 100%, so
/// lightness falls monotonically.
pub fn shade(f: f64) -> RGBColor {
    let f = f.clamp(0.0, 1.0);
    let lerp =
        |a: u8, b: u8, t: f64| (f64::from(a) + (f64::from(b) - f64::from(a)) * t).round() as u8;
    let (from, to, t) = if f <= 0.6 {
        ((255, 255, 255), (0x00, 0x72, 0xB2), f / 0.6)
    } else {
        ((0x00, 0x72, 0xB2), (0x00, 0x2A, 0x4A), (f - 0.6) / 0.4)
    };
    RGBColor(
        lerp(from.0, to.0, t),
        lerp(from.1, to.1, t),
        lerp(from.2, to.2, t),
    )
}

/// The mode chart of `modes` with their effective masses `mass`, DOFs named by `dofs`.
pub fn figure(model_name: &str, modes: &Modes, mass: &ModalMass, dofs: &[&str]) -> Result<Figure> {
    super::font::register();
    let n = modes.len();
    let f = modes.frequencies_hz();
    let f_max = f.iter().copied().fold(0.0, f64::max).max(1e-300);
    let mut tags = Tags::new();
    let mut layer = Layer::new();
    let bar = tags.series("natural frequency", SeriesStyle::solid(style::BLUE, 1));
    // One series per DOF column; each cell carries its own shade.
    let columns: Vec<String> = (0..n)
        .map(|r| {
            let label = format!("effective mass fraction {}", dofs[r]);
            tags.series(label.clone(), SeriesStyle::solid(shade(0.6), 1));
            label
        })
        .collect();
    let title = format!("{model_name}: natural modes");
    let mut raw = String::new();
    {
        let root = SVGBackend::with_string(&mut raw, SIZE_PX).into_drawing_area();
        heading(&root, &title, "Left: frequencies of K φ = ω² M φ. Right: share of each DOF's mass (kg, or kg m² for rotations) carried by each mode; columns sum to 100%.").map_err(draw_err("modes"))?;
        let body = root.margin(80, 8, 8, 16);
        let (left, right) = body.split_horizontally(body.dim_in_pixel().0 * 9 / 20);
        let rows = 0.5..(n as f64 + 0.5);
        let y_of = |j: usize| (n - j) as f64;
        // Left: frequency bars, mode 1 at the top.
        let xa = Axis::linear(0.0, f_max * 1.28, 6);
        let xf = xa.clone();
        let mut chart = ChartBuilder::on(&left)
            .margin(10)
            .margin_top(30)
            .x_label_area_size(50)
            .y_label_area_size(84)
            .build_cartesian_2d(xa, Axis::linear(rows.start, rows.end, 1))
            .map_err(draw_err("modes"))?;
        style::mesh(&mut chart.configure_mesh())
            .disable_y_mesh()
            .disable_y_axis()
            .x_desc("Natural frequency (Hz)")
            .x_label_formatter(&|v| xf.label(*v))
            .draw()
            .map_err(draw_err("modes"))?;
        let map = Map::of(&chart);
        let fill = tags.fill_attrs(bar);
        let bars: String = (0..n)
            .map(|j| {
                fine::rect(
                    map.px((0.0, y_of(j) - 0.32)),
                    map.px((f[j], y_of(j) + 0.32)),
                    &fill,
                )
            })
            .collect();
        layer.place(&root, bars)?;
        let row_font =
            style::text(style::LABEL_PX, style::INK).pos(Pos::new(HPos::Right, VPos::Center));
        let value_font =
            style::text(style::TICK_PX, style::INK).pos(Pos::new(HPos::Left, VPos::Center));
        for j in 0..n {
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((0.0, y_of(j)))
                        + Text::new(format!("mode {}", j + 1), (-10, 0), row_font.clone()),
                ))
                .map_err(draw_err("modes"))?;
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((f[j], y_of(j)))
                        + Text::new(format!("{:.2} Hz", f[j]), (6, 0), value_font.clone()),
                ))
                .map_err(draw_err("modes"))?;
        }
        // Right: the fractions, one row per mode, one column per DOF.
        let mut table = ChartBuilder::on(&right)
            .margin(10)
            .margin_top(30)
            .x_label_area_size(50)
            .y_label_area_size(10)
            .build_cartesian_2d(
                Axis::linear(0.0, n as f64, 1),
                Axis::linear(rows.start, rows.end, 1),
            )
            .map_err(draw_err("modes"))?;
        style::mesh(&mut table.configure_mesh())
            .disable_mesh()
            .disable_axes()
            .x_desc("Modal effective mass fraction per DOF (%)")
            .draw()
            .map_err(draw_err("modes"))?;
        let tm = Map::of(&table);
        let border = format!("fill=\"none\" stroke=\"{}\"", style::svg_hex(style::GRID));
        let mut cells = String::new();
        let head_font =
            style::text(style::LABEL_PX, style::INK).pos(Pos::new(HPos::Center, VPos::Bottom));
        for (r, name) in dofs.iter().enumerate().take(n) {
            table
                .draw_series(std::iter::once(
                    EmptyElement::at((r as f64 + 0.5, n as f64 + 0.5))
                        + Text::new(name.to_string(), (0, -6), head_font.clone()),
                ))
                .map_err(draw_err("modes"))?;
        }
        for j in 0..n {
            for (r, label) in columns.iter().enumerate() {
                let (x0, y0) = (r as f64, y_of(j) - 0.5);
                let (a, b) = (tm.px((x0, y0)), tm.px((x0 + 1.0, y0 + 1.0)));
                cells.push_str(&fine::rect(
                    a,
                    b,
                    &format!(
                        "fill=\"{}\" data-series=\"{}\"",
                        style::svg_hex(shade(mass.fraction(j, r))),
                        svg::escape_attr(label)
                    ),
                ));
                cells.push_str(&fine::rect(a, b, &border));
            }
        }
        layer.place(&root, cells)?;
        for j in 0..n {
            for r in 0..n {
                let v = mass.fraction(j, r);
                if v >= BLANK_BELOW {
                    let ink = if v > 0.45 { WHITE } else { style::INK };
                    table
                        .draw_series(std::iter::once(
                            EmptyElement::at((r as f64 + 0.5, y_of(j)))
                                + Text::new(
                                    percent_label(100.0 * v),
                                    (0, 0),
                                    style::text(style::TICK_PX, ink)
                                        .pos(Pos::new(HPos::Center, VPos::Center)),
                                ),
                        ))
                        .map_err(draw_err("modes"))?;
                }
            }
        }
        root.present().map_err(draw_err("modes"))?;
    }
    let svg = svg::finish(&raw, &layer, &tags, &title)?;
    Ok(Figure {
        name: "modes".to_string(),
        title,
        svg,
        series: tags.labels(),
    })
}

/// A cell's percentage to one decimal, a whole number without its ".0" (`100`, `99.5`).
fn percent_label(p: f64) -> String {
    let s = format!("{p:.1}");
    s.strip_suffix(".0").map_or(s.clone(), str::to_string)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rec. 709 luma of a colour (0 to 255).
    fn luma(c: RGBColor) -> f64 {
        0.2126 * f64::from(c.0) + 0.7152 * f64::from(c.1) + 0.0722 * f64::from(c.2)
    }

    #[test]
    fn the_shade_darkens_monotonically() {
        let mut last = f64::INFINITY;
        for i in 0..=100 {
            let l = luma(shade(f64::from(i) / 100.0));
            assert!(l < last || i == 0, "step {i}: {l} !< {last}");
            last = l;
        }
        assert_eq!(shade(0.0), WHITE);
    }
}
