//! The look shared by every figure: sizes, fonts, the palette, and how each data series is
//! drawn so that it stays distinguishable in colour, for colour-blind readers and in grayscale.
//!
//! # Palette
//!
//! Okabe and Ito's colour-blind-safe palette ("Color Universal Design", 2002; Wong, *Nature
//! Methods* 8, 441, 2011), in an order chosen so that the first series also differ in
//! lightness (black L* 0, blue L* 46, orange L* 70, then vermillion, bluish green, reddish
//! purple, sky blue): a grayscale print separates the first three by lightness alone. Every series also gets its own
//! dash pattern ([`DASHES`]), so no two series rely on colour alone.
//!
//! # Series tags
//!
//! plotters' SVG backend writes colours but no dash patterns and no way to name a series. So a
//! figure draws each series in a unique *tag colour* (`#01HHLL`, never a real colour of the
//! palette), and [`Tags::apply`] replaces each tag's `stroke`/`fill` attribute in the finished
//! SVG by the series' real colour, its dash pattern and a `data-series="label"` attribute (which
//! the tests count). Legend swatches use the same tag, so they show the same dash.

use plotters::chart::MeshStyle;
use plotters::coord::ranged1d::Ranged;
use plotters::prelude::DrawingBackend;
use plotters::style::{RGBColor, WHITE};

/// Title size (px): readable at half size on a page.
pub const TITLE_PX: f64 = 21.0;
/// Axis label size (px).
pub const LABEL_PX: f64 = 17.0;
/// Tick label and legend size (px).
pub const TICK_PX: f64 = 15.0;
/// Annotation size (px): leg numbers, cell values.
pub const NOTE_PX: f64 = 14.0;

/// Okabe-Ito black.
pub const BLACK: RGBColor = RGBColor(0x00, 0x00, 0x00);
/// Okabe-Ito vermillion.
pub const VERMILLION: RGBColor = RGBColor(0xD5, 0x5E, 0x00);
/// Okabe-Ito blue.
pub const BLUE: RGBColor = RGBColor(0x00, 0x72, 0xB2);
/// Okabe-Ito bluish green.
pub const GREEN: RGBColor = RGBColor(0x00, 0x9E, 0x73);
/// Okabe-Ito orange.
pub const ORANGE: RGBColor = RGBColor(0xE6, 0x9F, 0x00);
/// Okabe-Ito reddish purple.
pub const PURPLE: RGBColor = RGBColor(0xCC, 0x79, 0xA7);
/// Okabe-Ito sky blue.
pub const SKY: RGBColor = RGBColor(0x56, 0xB4, 0xE9);

/// Series colours in order of use.
pub const PALETTE: [RGBColor; 7] = [BLACK, BLUE, ORANGE, VERMILLION, GREEN, PURPLE, SKY];

/// SVG dash patterns (`stroke-dasharray`, px) in order of use; the first is solid.
pub const DASHES: [&str; 7] = ["", "9 4", "2 3", "10 3 2 3", "14 5", "5 5", "1 2"];

/// Grid lines.
pub const GRID: RGBColor = RGBColor(0xDD, 0xDD, 0xDD);
/// Axes, ticks and text.
pub const INK: RGBColor = RGBColor(0x22, 0x22, 0x22);
/// Secondary text and the rest pose of a displaced figure.
pub const MUTED: RGBColor = RGBColor(0x88, 0x88, 0x88);

/// A series' look: colour, dash pattern and line width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeriesStyle {
    /// The colour.
    pub color: RGBColor,
    /// The SVG `stroke-dasharray` (empty: solid).
    pub dash: &'static str,
    /// Line width (px).
    pub width: u32,
}

impl SeriesStyle {
    /// The `i`-th series style of a figure: palette colour and dash pattern `i` (cycling).
    pub fn nth(i: usize) -> Self {
        Self {
            color: PALETTE[i % PALETTE.len()],
            dash: DASHES[i % DASHES.len()],
            width: 2,
        }
    }

    /// A solid style of one colour.
    pub fn solid(color: RGBColor, width: u32) -> Self {
        Self {
            color,
            dash: "",
            width,
        }
    }

    /// The same style with another dash pattern.
    pub fn dashed(self, dash: &'static str) -> Self {
        Self { dash, ..self }
    }
}

/// One tagged group of elements: the real look and the label.
#[derive(Debug, Clone)]
struct Tag {
    style: SeriesStyle,
    label: String,
}

/// The series (and other named element groups) of one figure, see the module doc.
#[derive(Debug, Clone, Default)]
pub struct Tags {
    tags: Vec<Tag>,
}

/// The SVG colour string plotters writes for `c` (`#RRGGBB`, upper-case hex).
pub fn svg_hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

impl Tags {
    /// A new, empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Registers a series and returns the tag colour to draw it with.
    pub fn series(&mut self, label: impl Into<String>, style: SeriesStyle) -> TagColor {
        let id = self.tags.len();
        assert!(id < 0xFFFF, "too many tagged series in one figure");
        self.tags.push(Tag {
            style,
            label: label.into(),
        });
        TagColor {
            color: RGBColor(0x01, (id >> 8) as u8, (id & 0xFF) as u8),
            width: style.width,
        }
    }

    /// The distinct labels of the registered series, in order of first use.
    pub fn labels(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for t in &self.tags {
            if !out.contains(&t.label) {
                out.push(t.label.clone());
            }
        }
        out
    }

    fn tag_of(&self, t: TagColor) -> Option<&Tag> {
        let id = (usize::from(t.color.1) << 8) | usize::from(t.color.2);
        self.tags.get(id).filter(|_| t.color.0 == 0x01)
    }

    /// The stroke attributes of a tagged series: real colour, dash pattern and label.
    pub fn stroke_attrs(&self, t: TagColor) -> String {
        match self.tag_of(t) {
            Some(tag) => {
                let dash = if tag.style.dash.is_empty() {
                    String::new()
                } else {
                    format!(" stroke-dasharray=\"{}\"", tag.style.dash)
                };
                format!(
                    "stroke=\"{}\"{dash} data-series=\"{}\"",
                    svg_hex(tag.style.color),
                    super::svg::escape_attr(&tag.label)
                )
            }
            None => format!("stroke=\"{}\"", svg_hex(t.color)),
        }
    }

    /// The fill attributes of a tagged series: real colour and label.
    pub fn fill_attrs(&self, t: TagColor) -> String {
        match self.tag_of(t) {
            Some(tag) => format!(
                "fill=\"{}\" data-series=\"{}\"",
                svg_hex(tag.style.color),
                super::svg::escape_attr(&tag.label)
            ),
            None => format!("fill=\"{}\"", svg_hex(t.color)),
        }
    }

    /// Replaces each tag colour in `svg` by its real colour, dash pattern and series label.
    pub fn apply(&self, svg: &str) -> String {
        let mut out = svg.to_string();
        for id in 0..self.tags.len() {
            let color = RGBColor(0x01, (id >> 8) as u8, (id & 0xFF) as u8);
            let t = TagColor { color, width: 1 };
            let hex = svg_hex(color);
            out = out
                .replace(&format!("stroke=\"{hex}\""), &self.stroke_attrs(t))
                .replace(&format!("fill=\"{hex}\""), &self.fill_attrs(t));
        }
        out
    }
}

/// The colour a tagged series is drawn with, and its width.
#[derive(Debug, Clone, Copy)]
pub struct TagColor {
    /// The tag colour.
    pub color: RGBColor,
    /// Line width (px).
    pub width: u32,
}

/// A text style in the embedded font.
pub fn text(size_px: f64, color: RGBColor) -> plotters::style::TextStyle<'static> {
    use plotters::style::{Color, IntoFont};
    (super::font::PLOT_FAMILY, size_px)
        .into_font()
        .color(&color.to_rgba())
}

/// The house style of a chart's mesh: axis titles at label size, tick labels at tick size, a
/// gray grid at the major ticks only (minor lines white), axes in ink.
pub fn mesh<'m, 'a, 'b, X: Ranged, Y: Ranged, DB: DrawingBackend>(
    m: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB> {
    m.axis_desc_style(text(LABEL_PX, INK))
        .label_style(text(TICK_PX, INK))
        .light_line_style(WHITE)
        .bold_line_style(GRID)
        .axis_style(INK)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// CIE lightness L* (0 black to 100 white) of an sRGB colour, from its relative luminance.
    fn lightness(c: RGBColor) -> f64 {
        let lin = |v: u8| {
            let v = f64::from(v) / 255.0;
            if v <= 0.03928 {
                v / 12.92
            } else {
                ((v + 0.055) / 1.055).powf(2.4)
            }
        };
        let y = 0.2126 * lin(c.0) + 0.7152 * lin(c.1) + 0.0722 * lin(c.2);
        116.0 * y.cbrt() - 16.0
    }

    #[test]
    fn the_first_three_series_differ_in_grayscale_lightness() {
        let l: Vec<f64> = PALETTE[..3].iter().map(|&c| lightness(c)).collect();
        for i in 0..3 {
            for j in i + 1..3 {
                assert!(
                    (l[i] - l[j]).abs() > 20.0,
                    "series {i} and {j}: {l:?} too close"
                );
            }
        }
    }

    #[test]
    fn every_series_has_its_own_dash_pattern() {
        let set: std::collections::BTreeSet<_> = DASHES.iter().collect();
        assert_eq!(set.len(), DASHES.len());
    }

    #[test]
    fn tags_become_real_colours_dashes_and_labels() {
        let mut tags = Tags::new();
        let a = tags.series("analytic", SeriesStyle::nth(0));
        let b = tags.series("RK4 <sim>", SeriesStyle::nth(1));
        let svg = format!(
            "<polyline stroke=\"{}\"/><rect fill=\"{}\"/>",
            svg_hex(a.color),
            svg_hex(b.color)
        );
        assert_eq!(
            tags.apply(&svg),
            "<polyline stroke=\"#000000\" data-series=\"analytic\"/>\
             <rect fill=\"#0072B2\" data-series=\"RK4 &lt;sim&gt;\"/>"
        );
    }
}
