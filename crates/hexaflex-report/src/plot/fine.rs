//! Sub-pixel data elements: curves, markers, bars, cells and legs written with coordinates to
//! 0.01 px.
//!
//! plotters' backends take integer pixel coordinates (`BackendCoord = (i32, i32)`): a curve
//! drawn through them is rounded to whole pixels and reads stair-stepped when zoomed or printed.
//! No plotters backend does better, and scaling the whole drawing would scale plotters' fixed
//! pixel offsets with it, so the data elements are written here instead (axes, grid and labels
//! stay plotters', on whole pixels, which keeps them crisp):
//!
//! * [`Map`] maps data to pixels with the affine map plotters uses (its plotting area's pixel
//!   range, `x = x₀ + (x₁ − 1 − x₀) t`, `y = y₁ − 1 − (y₁ − 1 − y₀) t`, `t` the
//!   [`Axis::fraction`]), without the rounding;
//! * [`Layer`] collects the SVG of each group of elements, draws a one-pixel placeholder of a
//!   unique colour (`#02HHLL`) where plotters would have drawn the group, and
//!   [`Layer::apply`] replaces each placeholder by its group, so the drawing order (legs under
//!   the points, curves over the grid) is kept. The PNG is rendered from the same SVG.

use std::fmt::Write;

use anyhow::Result;
use plotters::coord::Shift;
use plotters::coord::cartesian::Cartesian2d;
use plotters::prelude::*;

use super::axis::Axis;
use super::draw_err;
use super::style::{TagColor, Tags};

/// The data-to-pixel map of one chart (see the module doc).
#[derive(Debug, Clone)]
pub struct Map {
    x: Axis,
    y: Axis,
    /// Pixel of `t = 0` and `t = 1` horizontally.
    px: (f64, f64),
    /// Pixel of `t = 0` and `t = 1` vertically.
    py: (f64, f64),
}

impl Map {
    /// The map of a chart built on two [`Axis`].
    pub fn of<DB: DrawingBackend>(chart: &ChartContext<'_, DB, Cartesian2d<Axis, Axis>>) -> Self {
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        let spec = chart.as_coord_spec();
        Self {
            x: spec.x_spec().clone(),
            y: spec.y_spec().clone(),
            px: (f64::from(xr.start), f64::from(xr.end - 1)),
            py: (f64::from(yr.end - 1), f64::from(yr.start)),
        }
    }

    /// The pixel of the data point `(x, y)`.
    pub fn px(&self, (x, y): (f64, f64)) -> (f64, f64) {
        let (tx, ty) = (self.x.fraction(x), self.y.fraction(y));
        (
            self.px.0 + (self.px.1 - self.px.0) * tx,
            self.py.0 + (self.py.1 - self.py.0) * ty,
        )
    }

    /// The plotting area `(x, y, width, height)` in pixels.
    pub fn area(&self) -> (f64, f64, f64, f64) {
        let (x0, x1) = (self.px.0.min(self.px.1), self.px.0.max(self.px.1));
        let (y0, y1) = (self.py.0.min(self.py.1), self.py.0.max(self.py.1));
        (x0, y0, x1 - x0 + 1.0, y1 - y0 + 1.0)
    }
}

/// A coordinate written to 0.01 px.
pub fn c(v: f64) -> String {
    let s = format!("{v:.2}");
    if s == "-0.00" { "0.00".to_string() } else { s }
}

/// The `d` attribute of a polyline through `points` (pixels); non-finite points break it.
pub fn path_data(points: impl IntoIterator<Item = (f64, f64)>) -> String {
    let mut d = String::new();
    let mut pen_down = false;
    for (x, y) in points {
        if !(x.is_finite() && y.is_finite()) {
            pen_down = false;
            continue;
        }
        let _ = write!(d, "{}{} {}", if pen_down { "L" } else { "M" }, c(x), c(y));
        pen_down = true;
    }
    d
}

/// The SVG groups of one figure and their placeholders (see the module doc).
#[derive(Debug, Default)]
pub struct Layer {
    groups: Vec<String>,
    clips: usize,
}

fn placeholder_hex(id: usize) -> String {
    format!("#02{:02X}{:02X}", (id >> 8) & 0xFF, id & 0xFF)
}

impl Layer {
    /// A new, empty layer.
    pub fn new() -> Self {
        Self::default()
    }

    /// Places `svg` (elements in pixel coordinates) at this point of the drawing order.
    pub fn place<DB: DrawingBackend>(
        &mut self,
        area: &DrawingArea<DB, Shift>,
        svg: String,
    ) -> Result<()> {
        let id = self.groups.len();
        if id >= 0xFFFF {
            anyhow::bail!("a figure holds at most 65535 groups of data elements");
        }
        self.groups.push(svg);
        area.draw_pixel(
            (0, 0),
            &RGBColor(0x02, ((id >> 8) & 0xFF) as u8, (id & 0xFF) as u8),
        )
        .map_err(draw_err("figure"))?;
        Ok(())
    }

    /// Places `svg` clipped to the plotting area of `map`.
    pub fn place_clipped<DB: DrawingBackend>(
        &mut self,
        area: &DrawingArea<DB, Shift>,
        map: &Map,
        svg: String,
    ) -> Result<()> {
        let (x, y, w, h) = map.area();
        let id = format!("clip{}", self.clips);
        self.clips += 1;
        let group = format!(
            "<clipPath id=\"{id}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath><g clip-path=\"url(#{id})\">{svg}</g>",
            c(x),
            c(y),
            c(w),
            c(h)
        );
        self.place(area, group)
    }

    /// Replaces every placeholder in plotters' SVG `raw` by its group.
    pub fn apply(&self, raw: &str) -> String {
        let mut out = raw.to_string();
        for (id, group) in self.groups.iter().enumerate() {
            let needle = format!("fill=\"{}\"", placeholder_hex(id));
            let Some(at) = out.find(&needle) else {
                continue;
            };
            let (Some(start), Some(end)) = (out[..at].rfind("<rect"), out[at..].find("/>")) else {
                continue;
            };
            out.replace_range(start..at + end + 2, group);
        }
        out
    }
}

/// A curve through data `points` on `map`, in the series style of `tag`.
pub fn curve(tags: &Tags, tag: TagColor, map: &Map, points: &[(f64, f64)]) -> String {
    format!(
        "<path d=\"{}\" fill=\"none\" {} stroke-width=\"{}\" stroke-linejoin=\"round\" stroke-linecap=\"round\"/>",
        path_data(points.iter().map(|&p| map.px(p))),
        tags.stroke_attrs(tag),
        tag.width
    )
}

/// A straight segment between two pixels, in the series style of `tag` (width `width`).
pub fn segment(tags: &Tags, tag: TagColor, a: (f64, f64), b: (f64, f64), width: f64) -> String {
    format!(
        "<path d=\"{}\" fill=\"none\" {} stroke-width=\"{}\" stroke-linecap=\"round\"/>",
        path_data([a, b]),
        tags.stroke_attrs(tag),
        width
    )
}

/// A filled circle at a pixel.
pub fn dot(tags: &Tags, tag: TagColor, at: (f64, f64), radius: f64) -> String {
    format!(
        "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" {}/>",
        c(at.0),
        c(at.1),
        c(radius),
        tags.fill_attrs(tag)
    )
}

/// A filled rectangle between two pixels (any corners), with raw fill attributes.
pub fn rect(a: (f64, f64), b: (f64, f64), fill: &str) -> String {
    let (x0, x1) = (a.0.min(b.0), a.0.max(b.0));
    let (y0, y1) = (a.1.min(b.1), a.1.max(b.1));
    format!(
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" {fill}/>",
        c(x0),
        c(y0),
        c(x1 - x0),
        c(y1 - y0)
    )
}

/// A filled polygon through pixels, with raw fill and stroke attributes.
pub fn polygon(points: &[(f64, f64)], attrs: &str) -> String {
    format!(
        "<path d=\"{}Z\" {attrs}/>",
        path_data(points.iter().copied())
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_carry_two_decimals_and_break_at_gaps() {
        assert_eq!(
            path_data([(1.0, 2.345), (f64::NAN, 0.0), (3.0, -0.001), (4.5, 6.0)]),
            "M1.00 2.35M3.00 0.00L4.50 6.00"
        );
    }

    #[test]
    fn placeholders_are_replaced_in_drawing_order() {
        let mut layer = Layer::new();
        let mut raw = String::new();
        {
            let root = SVGBackend::with_string(&mut raw, (10, 10)).into_drawing_area();
            layer.place(&root, "<path id=\"a\"/>".to_string()).unwrap();
            root.draw_pixel((3, 3), &BLACK).unwrap();
            layer.place(&root, "<path id=\"b\"/>".to_string()).unwrap();
            root.present().unwrap();
        }
        let out = layer.apply(&raw);
        let (a, b) = (out.find("id=\"a\"").unwrap(), out.find("id=\"b\"").unwrap());
        let black = out.find("fill=\"#000000\"").unwrap();
        assert!(a < black && black < b, "{out}");
        assert!(!out.contains("#02"), "{out}");
    }
}
