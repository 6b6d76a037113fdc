//! A legend drawn as one or more rows of swatches and labels, in pixel coordinates, so that
//! figures with several panels share one legend outside the data.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::draw_err;
use super::style::{self, TagColor};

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

/// Draws `items` left to right from `(x, y)` (the row's vertical centre), wrapping at
/// `max_x`; returns the y of the last row drawn.
pub fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    items: &[(Swatch, String)],
    (x0, y0): (i32, i32),
    max_x: i32,
) -> Result<i32> {
    let font = style::text(style::TICK_PX, style::INK).pos(Pos::new(HPos::Left, VPos::Center));
    let row_px = (style::TICK_PX * 1.6) as i32;
    let (mut x, mut y) = (x0, y0);
    for (swatch, label) in items {
        let (w, _) = area
            .estimate_text_size(label, &font)
            .map_err(draw_err("legend"))?;
        let width = SWATCH_PX + 8 + w as i32 + 22;
        if x + width > max_x && x > x0 {
            x = x0;
            y += row_px;
        }
        let mid = x + SWATCH_PX / 2;
        match *swatch {
            Swatch::Line(t) => area.draw(&PathElement::new(
                vec![(x, y), (x + SWATCH_PX, y)],
                t.stroke(),
            )),
            Swatch::Circle(t) => area.draw(&Circle::new((mid, y), 5, t.fill())),
            Swatch::Square(t) => area.draw(&Rectangle::new(
                [(mid - 5, y - 5), (mid + 5, y + 5)],
                t.fill(),
            )),
            Swatch::Plus(t) => area
                .draw(&PathElement::new(
                    vec![(mid - 7, y), (mid + 7, y)],
                    t.stroke(),
                ))
                .and_then(|_| {
                    area.draw(&PathElement::new(
                        vec![(mid, y - 7), (mid, y + 7)],
                        t.stroke(),
                    ))
                }),
        }
        .map_err(draw_err("legend"))?;
        area.draw(&Text::new(
            label.clone(),
            (x + SWATCH_PX + 8, y),
            font.clone(),
        ))
        .map_err(draw_err("legend"))?;
        x += width;
    }
    Ok(y)
}
