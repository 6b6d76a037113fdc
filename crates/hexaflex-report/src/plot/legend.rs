//! A legend drawn as one or more rows of swatches and labels, in pixel coordinates, so that
//! figures with several panels share one legend outside the data.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::draw_err;
use super::fine::{self, Layer};
use super::style::{self, TagColor, Tags};

/// What a legend entry shows beside its label.
#[derive(Debug, Clone, Copy)]
pub enum Swatch {
    /// A line segment in the series' style (its dash pattern comes with the tag).
    Line(TagColor),
    /// A filled circle.
    Circle(TagColor),
    /// A filled square.
    Square(TagColor),
    /// A plus sign.
    Plus(TagColor),
}

/// Width (px) of a line swatch: long enough to show two periods of every dash pattern.
const SWATCH_PX: i32 = 36;

/// Height (px) of a legend row: the text boxes of two rows do not touch.
pub const ROW_PX: i32 = (style::TICK_PX * 1.8) as i32;

/// Where each of `items` goes when laid out left to right from `x0`, wrapping at `max_x`: its
/// swatch's left edge and its row (0 first).
fn layout<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    items: &[(Swatch, String)],
    x0: i32,
    max_x: i32,
) -> Result<Vec<(i32, i32)>> {
    let font = style::text(style::TICK_PX, style::INK);
    let (mut x, mut row) = (x0, 0);
    let mut places = Vec::with_capacity(items.len());
    for (_, label) in items {
        let (w, _) = area
            .estimate_text_size(label, &font)
            .map_err(draw_err("legend"))?;
        let width = SWATCH_PX + 8 + w as i32 + 22;
        if x + width > max_x && x > x0 {
            x = x0;
            row += 1;
        }
        places.push((x, row));
        x += width;
    }
    Ok(places)
}

/// The rows that [`draw`] needs for `items` between `x0` and `max_x`.
pub fn rows<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    items: &[(Swatch, String)],
    x0: i32,
    max_x: i32,
) -> Result<i32> {
    Ok(layout(area, items, x0, max_x)?
        .last()
        .map_or(1, |&(_, row)| row + 1))
}

/// Draws `items` left to right from `(x, y)` (the row's vertical centre), wrapping at
/// `max_x`; returns the y of the last row drawn. The swatches are sub-pixel elements of
/// `layer` in the series' styles of `tags`; `area` must be the figure's root.
pub fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (tags, layer): (&Tags, &mut Layer),
    items: &[(Swatch, String)],
    (x0, y0): (i32, i32),
    max_x: i32,
) -> Result<i32> {
    let font = style::text(style::TICK_PX, style::INK).pos(Pos::new(HPos::Left, VPos::Center));
    let mut y = y0;
    let mut svg = String::new();
    for ((swatch, label), (x, row)) in items.iter().zip(layout(area, items, x0, max_x)?) {
        y = y0 + row * ROW_PX;
        let (fx, fy) = (f64::from(x), f64::from(y));
        let mid = fx + f64::from(SWATCH_PX) / 2.0;
        svg += &match *swatch {
            Swatch::Line(t) => fine::segment(
                tags,
                t,
                (fx, fy),
                (fx + f64::from(SWATCH_PX), fy),
                f64::from(t.width),
            ),
            Swatch::Circle(t) => fine::dot(tags, t, (mid, fy), 5.0),
            Swatch::Square(t) => fine::rect(
                (mid - 5.0, fy - 5.0),
                (mid + 5.0, fy + 5.0),
                &tags.fill_attrs(t),
            ),
            Swatch::Plus(t) => {
                let w = f64::from(t.width);
                fine::segment(tags, t, (mid - 7.0, fy), (mid + 7.0, fy), w)
                    + &fine::segment(tags, t, (mid, fy - 7.0), (mid, fy + 7.0), w)
            }
        };
        area.draw(&Text::new(
            label.clone(),
            (x + SWATCH_PX + 8, y),
            font.clone(),
        ))
        .map_err(draw_err("legend"))?;
    }
    layer.place(area, svg)?;
    Ok(y)
}
