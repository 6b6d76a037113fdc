//! The hexapod geometry figure: a top view (looking down `-z`, `x` right, `y` up) and a side
//! view (from `-y`, `x` right, `z` up, `y` into the page), both at equal scale on both axes,
//! with the base and platform attachment points, the legs numbered, the reference point and
//! the platform frame's axes.
//!
//! With a mode, the platform is also drawn displaced along that mode shape (exaggerated), the
//! rest pose in gray dashes beside it: the mass-normalised shape `φ = [t; θ]` (twist at the
//! reference point `o`) scaled by a modal coordinate `q` moves platform point `p_i` to
//! `o + q t + R(q θ) (p_i - o)` (the exact rotation, so the platform keeps its shape however
//! large the exaggeration). By default `q` makes the largest linearised point displacement
//! `|q (t + θ × (p_i - o))|` equal [`DEFAULT_EXAGGERATION`] of the platform's size.

use anyhow::{Result, bail};
use hexaflex::Model;
use hexaflex::analysis::to_dynamic;
use hexaflex::math::Vec3;
use hexaflex::modal_mass::ModalMass;
use hexaflex::modes::Modes;
use hexaflex::stiffness::DOF_NAMES;
use nalgebra::Rotation3;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::legend::{self, Swatch};
use super::style::{self, SeriesStyle, TagColor, Tags};
use super::{Figure, draw_err, svg};

/// Largest drawn displacement of a platform point along a mode, as a fraction of the
/// platform's size (its largest attachment-point distance from the reference point): 15%,
/// visible at a glance yet small enough that the displaced platform does not cover the base.
pub const DEFAULT_EXAGGERATION: f64 = 0.15;

/// Mode fractions below this are not named in the mode's caption (1%: the DOFs a reader would
/// call the mode's own).
const NAMED_FRACTION: f64 = 0.01;

/// The platform plate's tint and edge: a very light and a light vermillion, the colour of the
/// platform points.
const PLATE: RGBColor = RGBColor(0xFB, 0xEB, 0xE0);
const PLATE_EDGE: RGBColor = RGBColor(0xE9, 0xA8, 0x80);

/// Figure size (px): two square-ish panels side by side with a title and a legend.
const SIZE_PX: (u32, u32) = (1200, 640);

/// A mode to draw: its index (0-based) in the modes and, optionally, the modal coordinate.
#[derive(Debug, Clone, Copy)]
pub struct ModeRequest {
    /// Which mode (0-based, in ascending frequency).
    pub index: usize,
    /// The modal coordinate `q` (kg^½ m) to displace by; `None` for the default exaggeration.
    pub modal_coordinate: Option<f64>,
}

/// The platform points displaced along a mode, and the caption describing it.
struct Displaced {
    platform: Vec<Vec3>,
    reference: Vec3,
    caption: String,
}

fn displaced(model: &Model, modes: &Modes, request: ModeRequest) -> Result<Displaced> {
    let n = modes.len();
    if request.index >= n {
        bail!("--mode {}: the model has modes 1 to {n}", request.index + 1);
    }
    let phi = modes.shapes().column(request.index);
    let t = Vec3::new(phi[0], phi[1], phi[2]);
    let theta = Vec3::new(phi[3], phi[4], phi[5]);
    let o = model.reference_m;
    let points = model.geometry.platform_points();
    let size = points.iter().map(|p| (p - o).norm()).fold(0.0, f64::max);
    let largest = points
        .iter()
        .map(|p| (t + theta.cross(&(p - o))).norm())
        .fold(0.0, f64::max);
    let q = match request.modal_coordinate {
        Some(q) => q,
        None if largest > 0.0 => DEFAULT_EXAGGERATION * size / largest,
        None => 0.0,
    };
    let rotation = Rotation3::new(theta * q);
    let platform = points
        .iter()
        .map(|p| o + t * q + rotation * (p - o))
        .collect();
    let mass = to_dynamic(&model.mass_matrix());
    let fractions = ModalMass::new(modes, &mass);
    let mut named: Vec<(usize, f64)> = (0..6)
        .map(|r| (r, fractions.fraction(request.index, r)))
        .filter(|&(_, f)| f >= NAMED_FRACTION)
        .collect();
    named.sort_by(|a, b| b.1.total_cmp(&a.1));
    let dofs = named
        .iter()
        .map(|&(r, f)| format!("{} {:.0}%", DOF_NAMES[r], 100.0 * f))
        .collect::<Vec<_>>()
        .join(", ");
    let caption = format!(
        "Mode {} at {:.2} Hz (effective mass: {}), drawn at modal coordinate q = {:.3} √kg·m, largest point displacement {:.0} mm",
        request.index + 1,
        modes.frequencies_hz()[request.index],
        if dofs.is_empty() { "none" } else { &dofs },
        q,
        1e3 * q * largest
    );
    Ok(Displaced {
        platform,
        reference: o + t * q,
        caption,
    })
}

/// One of the two views: which coordinates go right and up.
struct View {
    title: &'static str,
    axes: (usize, usize),
    labels: (&'static str, &'static str),
    /// The out-of-page axis: its name and whether it points towards the reader.
    normal: (&'static str, bool),
}

const VIEWS: [View; 2] = [
    View {
        title: "Top view (looking down −z)",
        axes: (0, 1),
        labels: ("x (m)", "y (m)"),
        normal: ("z", true),
    },
    View {
        title: "Side view (from −y)",
        axes: (0, 2),
        labels: ("x (m)", "z (m)"),
        normal: ("y", false),
    },
];

/// Series tags of the figure.
struct Styles {
    legs: TagColor,
    base: TagColor,
    platform: TagColor,
    reference: TagColor,
    axes: [TagColor; 3],
    rest: Option<TagColor>,
}

/// The geometry figure of `model`; with `mode`, the platform displaced along that mode of
/// `modes` too.
pub fn figure(model: &Model, mode: Option<(&Modes, ModeRequest)>) -> Result<Figure> {
    super::font::register();
    let displaced = mode
        .map(|(modes, request)| displaced(model, modes, request))
        .transpose()?;
    let mut tags = Tags::new();
    let styles = Styles {
        legs: tags.series("legs", SeriesStyle::solid(RGBColor(0x55, 0x55, 0x55), 2)),
        base: tags.series("base attachment points", SeriesStyle::solid(style::BLUE, 1)),
        platform: tags.series(
            "platform attachment points",
            SeriesStyle::solid(style::VERMILLION, 1),
        ),
        reference: tags.series("reference point", SeriesStyle::solid(style::BLACK, 2)),
        axes: {
            let t = tags.series("platform frame axes", SeriesStyle::solid(style::INK, 2));
            [t, t, t]
        },
        rest: displaced.as_ref().map(|_| {
            tags.series(
                "rest pose",
                SeriesStyle::solid(style::MUTED, 1).dashed("6 4"),
            )
        }),
    };
    let title = match &displaced {
        Some(_) => format!("{}: mode shape", model.name),
        None => format!("{}: geometry", model.name),
    };
    let mut raw = String::new();
    {
        let root = SVGBackend::with_string(&mut raw, SIZE_PX).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err("geometry"))?;
        let (w, h) = (SIZE_PX.0 as i32, SIZE_PX.1 as i32);
        root.draw(&Text::new(
            title.clone(),
            (24, 16),
            style::text(style::TITLE_PX, style::INK).pos(Pos::new(HPos::Left, VPos::Top)),
        ))
        .map_err(draw_err("geometry"))?;
        let subtitle = displaced.as_ref().map_or_else(
            || {
                format!(
                    "Attachment points in the platform frame {{P}} at equilibrium; reference point at ({:.3}, {:.3}, {:.3}) m",
                    model.reference_m.x, model.reference_m.y, model.reference_m.z
                )
            },
            |d| d.caption.clone(),
        );
        root.draw(&Text::new(
            subtitle,
            (24, 46),
            style::text(style::NOTE_PX, style::MUTED).pos(Pos::new(HPos::Left, VPos::Top)),
        ))
        .map_err(draw_err("geometry"))?;
        let body = root.margin(72, 64, 8, 8);
        let (left, right) = body.split_horizontally(body.dim_in_pixel().0 / 2);
        for (view, area) in VIEWS.iter().zip([left, right]) {
            draw_view(model, view, &area, &styles, displaced.as_ref())?;
        }
        let mut items = vec![
            (
                Swatch::Square(styles.base),
                "base attachment point".to_string(),
            ),
            (
                Swatch::Circle(styles.platform),
                "platform attachment point".to_string(),
            ),
            (Swatch::Line(styles.legs), "leg (numbered)".to_string()),
            (
                Swatch::Plus(styles.reference),
                "reference point".to_string(),
            ),
            (
                Swatch::Line(styles.axes[0]),
                "platform frame axes".to_string(),
            ),
        ];
        if let Some(rest) = styles.rest {
            items.push((Swatch::Line(rest), "rest pose".to_string()));
        }
        legend::draw(&root, &items, (32, h - 36), w - 24)?;
        root.present().map_err(draw_err("geometry"))?;
    }
    let svg = svg::finish(&raw, &tags, &title)?;
    Ok(Figure {
        name: match mode {
            Some((_, r)) => format!("mode-shape-{}", r.index + 1),
            None => "geometry".to_string(),
        },
        title,
        svg,
        series: tags.labels(),
    })
}

/// Points in azimuth order about their centroid in the top view, coincident ones merged: the
/// outline of a set of attachment points.
fn outline(points: &[Vec3]) -> Vec<Vec3> {
    let n = points.len() as f64;
    let c = points.iter().fold(Vec3::zeros(), |a, p| a + p) / n;
    let scale = points.iter().map(|p| (p - c).norm()).fold(0.0, f64::max);
    let mut unique: Vec<Vec3> = Vec::new();
    for p in points {
        if !unique
            .iter()
            .any(|q| (q - p).norm() <= 1e-9 * scale.max(1e-300))
        {
            unique.push(*p);
        }
    }
    unique.sort_by(|a, b| {
        let aa = (a.y - c.y).atan2(a.x - c.x);
        let bb = (b.y - c.y).atan2(b.x - c.x);
        aa.total_cmp(&bb)
    });
    if let Some(first) = unique.first().copied() {
        unique.push(first);
    }
    unique
}

/// The chart builder of one view (margins and label areas fixed, so the plotting area's size
/// is known before the ranges are).
fn build<'a, 'b, DB: DrawingBackend>(area: &'a DrawingArea<DB, Shift>) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.margin(12)
        .margin_top(40)
        .x_label_area_size(46)
        .y_label_area_size(70);
    b
}

fn draw_view<DB: DrawingBackend>(
    model: &Model,
    view: &View,
    area: &DrawingArea<DB, Shift>,
    styles: &Styles,
    displaced: Option<&Displaced>,
) -> Result<()> {
    let (ax, ay) = view.axes;
    let base = model.geometry.base_points();
    let rest_platform = model.geometry.platform_points();
    let platform: Vec<Vec3> =
        displaced.map_or_else(|| rest_platform.to_vec(), |d| d.platform.clone());
    let reference = displaced.map_or(model.reference_m, |d| d.reference);
    let all: Vec<Vec3> = base
        .iter()
        .chain(rest_platform.iter())
        .chain(platform.iter())
        .copied()
        .chain([model.reference_m, reference])
        .collect();
    let lo = |k: usize| all.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
    let hi = |k: usize| all.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
    let size = model.geometry.length_scale_m(&model.reference_m);
    let axis_len = 0.3 * size;
    // Data extent with room for the axes arrows and labels.
    let (mut x0, mut x1) = (
        lo(ax).min(reference[ax]),
        hi(ax).max(reference[ax] + axis_len),
    );
    let (mut y0, mut y1) = (
        lo(ay).min(reference[ay]),
        hi(ay).max(reference[ay] + axis_len),
    );
    let pad = 0.08 * size;
    x0 -= pad;
    x1 += pad;
    y0 -= pad;
    y1 += pad;
    // Equal scale: widen the narrower range to the plotting area's aspect ratio.
    let (pw, ph) = build(area)
        .build_cartesian_2d(0f64..1f64, 0f64..1f64)
        .map_err(draw_err("geometry"))?
        .plotting_area()
        .dim_in_pixel();
    let scale = (f64::from(pw) / (x1 - x0)).min(f64::from(ph) / (y1 - y0));
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let (hx, hy) = (f64::from(pw) / scale / 2.0, f64::from(ph) / scale / 2.0);
    let (x0, x1, y0, y1) = (cx - hx, cx + hx, cy - hy, cy + hy);
    area.draw(&Text::new(
        view.title,
        (82, 8),
        style::text(style::LABEL_PX, style::INK).pos(Pos::new(HPos::Left, VPos::Top)),
    ))
    .map_err(draw_err("geometry"))?;
    let mut chart = build(area)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_err("geometry"))?;
    let decimals = if (x1 - x0).max(y1 - y0) < 2.0 { 2 } else { 1 };
    let fmt = move |v: &f64| super::tick(*v, decimals);
    style::mesh(&mut chart.configure_mesh())
        .x_desc(view.labels.0)
        .y_desc(view.labels.1)
        .x_label_formatter(&fmt)
        .y_label_formatter(&fmt)
        .draw()
        .map_err(draw_err("geometry"))?;
    let p2 = |p: &Vec3| (p[ax], p[ay]);
    let outline_style = ShapeStyle::from(RGBColor(0xBB, 0xBB, 0xBB)).stroke_width(1);
    // The platform as a lightly tinted plate, the base as a thin outline.
    let plate: Vec<(f64, f64)> = outline(&platform).iter().map(p2).collect();
    chart
        .draw_series(std::iter::once(Polygon::new(
            plate,
            ShapeStyle::from(PLATE).filled(),
        )))
        .map_err(draw_err("geometry"))?;
    chart
        .draw_series([
            PathElement::new(
                outline(&platform).iter().map(p2).collect::<Vec<_>>(),
                ShapeStyle::from(PLATE_EDGE).stroke_width(1),
            ),
            PathElement::new(
                outline(&base).iter().map(p2).collect::<Vec<_>>(),
                outline_style,
            ),
        ])
        .map_err(draw_err("geometry"))?;
    // The rest pose, when a displaced one is drawn.
    if let (Some(rest), Some(_)) = (styles.rest, displaced) {
        chart
            .draw_series((0..6).map(|i| {
                PathElement::new(vec![p2(&base[i]), p2(&rest_platform[i])], rest.stroke())
            }))
            .map_err(draw_err("geometry"))?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                outline(&rest_platform).iter().map(p2).collect::<Vec<_>>(),
                rest.stroke(),
            )))
            .map_err(draw_err("geometry"))?;
    }
    chart
        .draw_series(
            (0..6).map(|i| {
                PathElement::new(vec![p2(&base[i]), p2(&platform[i])], styles.legs.stroke())
            }),
        )
        .map_err(draw_err("geometry"))?;
    chart
        .draw_series(base.iter().map(|p| {
            EmptyElement::at(p2(p)) + Rectangle::new([(-5, -5), (5, 5)], styles.base.fill())
        }))
        .map_err(draw_err("geometry"))?;
    chart
        .draw_series(
            platform
                .iter()
                .map(|p| Circle::new(p2(p), 6, styles.platform.fill())),
        )
        .map_err(draw_err("geometry"))?;
    // Leg numbers, a third of the way up from the base; legs that coincide in this view share
    // one label ("1, 6").
    let mut groups: Vec<(Vec3, Vec3, Vec<usize>)> = Vec::new();
    for i in 0..6 {
        let (b, p) = (base[i], platform[i]);
        let key = |v: &Vec3| (v[ax], v[ay]);
        match groups.iter_mut().find(|(gb, gp, _)| {
            let d = |a: (f64, f64), c: (f64, f64)| (a.0 - c.0).hypot(a.1 - c.1);
            d(key(gb), key(&b)) < 1e-6 * size && d(key(gp), key(&p)) < 1e-6 * size
        }) {
            Some(g) => g.2.push(i + 1),
            None => groups.push((b, p, vec![i + 1])),
        }
    }
    let number_font =
        style::text(style::NOTE_PX, style::INK).pos(Pos::new(HPos::Center, VPos::Center));
    for (b, p, legs) in &groups {
        let at = b + (p - b) * 0.35;
        let label = legs
            .iter()
            .map(usize::to_string)
            .collect::<Vec<_>>()
            .join(", ");
        // Offset the label sideways from the leg, in pixels, away from the figure's centre.
        let dir = (p[ax] - b[ax], p[ay] - b[ay]);
        let len = dir.0.hypot(dir.1).max(1e-300);
        let mut normal = (-dir.1 / len, dir.0 / len);
        let out = (at[ax] - cx, at[ay] - cy);
        if normal.0 * out.0 + normal.1 * out.1 < 0.0 {
            normal = (-normal.0, -normal.1);
        }
        let offset = 14.0 + 3.0 * label.len() as f64;
        // Keep the label inside the plot: flip it to the other side of the leg if it would
        // fall outside the axes (offset in data units is pixels / scale).
        let inside = |n: (f64, f64)| {
            let (x, y) = (
                at[ax] + n.0 * (offset + 12.0) / scale,
                at[ay] + n.1 * (offset + 12.0) / scale,
            );
            x > x0 && x < x1 && y > y0 && y < y1
        };
        if !inside(normal) {
            normal = (-normal.0, -normal.1);
        }
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((at[ax], at[ay]))
                    + Text::new(
                        label,
                        ((normal.0 * offset) as i32, (-normal.1 * offset) as i32),
                        number_font.clone(),
                    ),
            ))
            .map_err(draw_err("geometry"))?;
    }
    // The reference point and the frame axes (in the displaced pose when there is one: the
    // axes stay parallel to {P}, they show the frame, not the mode's rotation).
    let r = (reference[ax], reference[ay]);
    chart
        .draw_series(std::iter::once(
            EmptyElement::at(r)
                + PathElement::new(vec![(-9, 0), (9, 0)], styles.reference.stroke())
                + PathElement::new(vec![(0, -9), (0, 9)], styles.reference.stroke()),
        ))
        .map_err(draw_err("geometry"))?;
    let axis_font =
        style::text(style::LABEL_PX, style::INK).pos(Pos::new(HPos::Center, VPos::Center));
    for (k, name) in [(ax, DOF_NAMES[ax]), (ay, DOF_NAMES[ay])] {
        let mut tip = reference;
        tip[k] += axis_len;
        let t = (tip[ax], tip[ay]);
        let s = styles.axes[k.min(2)];
        // Arrowhead in pixels, pointing right (x) or up (the other axis).
        let head: Vec<(i32, i32)> = if k == ax {
            vec![(0, 0), (-12, -5), (-12, 5)]
        } else {
            vec![(0, 0), (-5, 12), (5, 12)]
        };
        let label_at = if k == ax { (12, -12) } else { (-14, -10) };
        chart
            .draw_series(std::iter::once(PathElement::new(vec![r, t], s.stroke())))
            .map_err(draw_err("geometry"))?;
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(t)
                    + Polygon::new(head, s.fill())
                    + Text::new(name, label_at, axis_font.clone()),
            ))
            .map_err(draw_err("geometry"))?;
    }
    // The out-of-page axis: a dot (towards the reader) or a cross (away), beside the origin.
    let (name, towards) = view.normal;
    let s = styles.axes[2];
    let mark = if towards {
        EmptyElement::at(r)
            + Circle::new((-22, 22), 7, s.stroke_width(2))
            + Circle::new((-22, 22), 2, s.fill())
            + Text::new(name, (-38, 22), axis_font.clone())
    } else {
        EmptyElement::at(r)
            + Circle::new((-22, 22), 7, s.stroke_width(2))
            + Circle::new((-22, 22), 1, s.fill())
            + Text::new(name, (-38, 22), axis_font.clone())
    };
    chart
        .draw_series(std::iter::once(mark))
        .map_err(draw_err("geometry"))?;
    if !towards {
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(r)
                    + PathElement::new(vec![(-27, 17), (-17, 27)], s.stroke())
                    + PathElement::new(vec![(-27, 27), (-17, 17)], s.stroke()),
            ))
            .map_err(draw_err("geometry"))?;
    }
    Ok(())
}
