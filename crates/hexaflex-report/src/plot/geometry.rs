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
use hexaflex::dof::DOF_NAMES;
use hexaflex::math::{Vec3, to_dynamic};
use hexaflex::modal_mass::ModalMass;
use hexaflex::modes::Modes;
use nalgebra::Rotation3;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{Axis, nice_step};
use super::fine::{self, Layer, Map};
use super::legend::{self, Swatch};
use super::style::{self, SeriesStyle, TagColor, Tags};
use super::{Figure, draw_err, font, svg};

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
    let mut layer = Layer::new();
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
            draw_view(
                model,
                view,
                &area,
                (&tags, &mut layer),
                &styles,
                displaced.as_ref(),
            )?;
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
        legend::draw(&root, (&tags, &mut layer), &items, (32, h - 36), w - 24)?;
        root.present().map_err(draw_err("geometry"))?;
    }
    let svg = svg::finish(&raw, &layer, &tags, &title)?;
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
    pen: (&Tags, &mut Layer),
    styles: &Styles,
    displaced: Option<&Displaced>,
) -> Result<()> {
    let (tags, layer) = pen;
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
        .build_cartesian_2d(Axis::linear(0.0, 1.0, 1), Axis::linear(0.0, 1.0, 1))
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
    // One tick per ~90 px, the same step on both axes.
    let step = nice_step(
        f64::from(pw.max(ph)) / scale,
        (pw.max(ph) / 90).max(2) as usize,
    );
    let (xa, ya) = (Axis::stepped(x0, x1, step), Axis::stepped(y0, y1, step));
    let (xf, yf) = (xa.clone(), ya.clone());
    let mut chart = build(area)
        .build_cartesian_2d(xa, ya)
        .map_err(draw_err("geometry"))?;
    style::mesh(&mut chart.configure_mesh())
        .x_desc(view.labels.0)
        .y_desc(view.labels.1)
        .x_label_formatter(&|v| xf.label(*v))
        .y_label_formatter(&|v| yf.label(*v))
        .draw()
        .map_err(draw_err("geometry"))?;
    let map = Map::of(&chart);
    let px = |p: &Vec3| map.px((p[ax], p[ay]));
    let mut svg = String::new();
    // The platform as a lightly tinted plate, the base as a thin outline.
    let plate: Vec<(f64, f64)> = outline(&platform).iter().map(px).collect();
    svg += &fine::polygon(
        &plate,
        &format!(
            "fill=\"{}\" stroke=\"{}\" stroke-width=\"1\"",
            style::svg_hex(PLATE),
            style::svg_hex(PLATE_EDGE)
        ),
    );
    let base_outline: Vec<(f64, f64)> = outline(&base).iter().map(px).collect();
    svg += &format!(
        "<path d=\"{}\" fill=\"none\" stroke=\"#BBBBBB\" stroke-width=\"1\"/>",
        fine::path_data(base_outline)
    );
    // The rest pose, when a displaced one is drawn.
    if let (Some(rest), Some(_)) = (styles.rest, displaced) {
        for i in 0..6 {
            svg += &fine::segment(tags, rest, px(&base[i]), px(&rest_platform[i]), 1.0);
        }
        let outline_px: Vec<(f64, f64)> = outline(&rest_platform).iter().map(px).collect();
        svg += &format!(
            "<path d=\"{}\" fill=\"none\" {} stroke-width=\"1\"/>",
            fine::path_data(outline_px),
            tags.stroke_attrs(rest)
        );
    }
    for i in 0..6 {
        svg += &fine::segment(tags, styles.legs, px(&base[i]), px(&platform[i]), 2.0);
    }
    // Markers, and the boxes labels must keep clear of.
    let mut obstacles: Vec<Box2> = Vec::new();
    for p in base.iter() {
        let (x, y) = px(p);
        svg += &fine::rect(
            (x - 5.0, y - 5.0),
            (x + 5.0, y + 5.0),
            &tags.fill_attrs(styles.base),
        );
        obstacles.push((x - 5.0, y - 5.0, x + 5.0, y + 5.0));
    }
    for p in &platform {
        let at = px(p);
        svg += &fine::dot(tags, styles.platform, at, 6.0);
        obstacles.push((at.0 - 6.0, at.1 - 6.0, at.0 + 6.0, at.1 + 6.0));
    }
    // The reference point and the frame axes (in the displaced pose when there is one: the
    // axes stay parallel to {P}, they show the frame, not the mode's rotation).
    let r = px(&reference);
    for (a, b) in [((-9.0, 0.0), (9.0, 0.0)), ((0.0, -9.0), (0.0, 9.0))] {
        svg += &fine::segment(
            tags,
            styles.reference,
            (r.0 + a.0, r.1 + a.1),
            (r.0 + b.0, r.1 + b.1),
            2.0,
        );
    }
    obstacles.push((r.0 - 9.0, r.1 - 9.0, r.0 + 9.0, r.1 + 9.0));
    // (text, centre) of the axis names, drawn after the group.
    let mut names: Vec<(&str, (f64, f64))> = Vec::new();
    for (k, name) in [(ax, DOF_NAMES[ax]), (ay, DOF_NAMES[ay])] {
        let mut tip = reference;
        tip[k] += axis_len;
        let t = px(&tip);
        let s = styles.axes[k.min(2)];
        // Arrowhead in pixels, pointing right (x) or up (the other axis).
        let head: Vec<(f64, f64)> = if k == ax {
            vec![t, (t.0 - 12.0, t.1 - 5.0), (t.0 - 12.0, t.1 + 5.0)]
        } else {
            vec![t, (t.0 - 5.0, t.1 + 12.0), (t.0 + 5.0, t.1 + 12.0)]
        };
        let shaft_end = if k == ax {
            (t.0 - 10.0, t.1)
        } else {
            (t.0, t.1 + 10.0)
        };
        svg += &fine::segment(tags, s, r, shaft_end, 2.0);
        svg += &fine::polygon(&head, &tags.fill_attrs(s));
        let at = if k == ax {
            (t.0 + 12.0, t.1 - 12.0)
        } else {
            (t.0 - 14.0, t.1 - 10.0)
        };
        names.push((name, at));
        obstacles.push((t.0 - 12.0, t.1 - 12.0, t.0 + 12.0, t.1 + 12.0));
    }
    // The out-of-page axis: a dot (towards the reader) or a cross (away), beside the origin.
    let (normal_name, towards) = view.normal;
    let s = styles.axes[2];
    let m = (r.0 - 22.0, r.1 + 22.0);
    svg += &format!(
        "<circle cx=\"{}\" cy=\"{}\" r=\"7\" fill=\"none\" {} stroke-width=\"2\"/>",
        fine::c(m.0),
        fine::c(m.1),
        tags.stroke_attrs(s)
    );
    if towards {
        svg += &fine::dot(tags, s, m, 2.0);
    } else {
        svg += &fine::segment(tags, s, (m.0 - 5.0, m.1 - 5.0), (m.0 + 5.0, m.1 + 5.0), 2.0);
        svg += &fine::segment(tags, s, (m.0 - 5.0, m.1 + 5.0), (m.0 + 5.0, m.1 - 5.0), 2.0);
    }
    obstacles.push((m.0 - 8.0, m.1 - 8.0, m.0 + 8.0, m.1 + 8.0));
    names.push((normal_name, (m.0 - 16.0, m.1)));
    layer.place(area, svg)?;
    let axis_font =
        style::text(style::LABEL_PX, style::INK).pos(Pos::new(HPos::Center, VPos::Center));
    for &(name, at) in &names {
        obstacles.push(centred_box(name, at, style::LABEL_PX));
        area.draw(&Text::new(name, absolute(area, at), axis_font.clone()))
            .map_err(draw_err("geometry"))?;
    }
    // Leg numbers: legs that coincide in this view share one label ("1, 6"); each label goes
    // where it overlaps no marker, axis name or other label (see `place_labels`).
    let segments: Vec<Segment> = (0..6).map(|i| (px(&base[i]), px(&platform[i]))).collect();
    let number_font =
        style::text(style::NOTE_PX, style::INK).pos(Pos::new(HPos::Center, VPos::Center));
    for (label, at) in place_labels(&segments, &obstacles, map.area(), (cx, cy), &map) {
        area.draw(&Text::new(label, absolute(area, at), number_font.clone()))
            .map_err(draw_err("geometry"))?;
    }
    Ok(())
}

/// A box `(x0, y0, x1, y1)` in pixels.
type Box2 = (f64, f64, f64, f64);

/// A leg in a view: its base and platform ends in pixels.
type Segment = ((f64, f64), (f64, f64));

/// A pixel of the whole figure as a coordinate of `area` (plotters' text positions are
/// relative to the area they are drawn on), rounded.
fn absolute<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, at: (f64, f64)) -> (i32, i32) {
    let (xr, yr) = area.get_pixel_range();
    (
        at.0.round() as i32 - xr.start,
        at.1.round() as i32 - yr.start,
    )
}

/// The box of a text centred at `at` (plotters size `plot_px`), as drawn at whole pixels.
fn centred_box(text: &str, at: (f64, f64), plot_px: f64) -> Box2 {
    font::text_box(
        text,
        (at.0.round(), at.1.round()),
        font::svg_size(plot_px),
        HPos::Center,
        VPos::Center,
    )
}

/// Pixels by which two boxes overlap in each direction (positive in both: they overlap).
fn overlap(a: &Box2, b: &Box2) -> f64 {
    let w = a.2.min(b.2) - a.0.max(b.0);
    let h = a.3.min(b.3) - a.1.max(b.1);
    if w > 0.0 && h > 0.0 { w * h } else { 0.0 }
}

/// Whether the segment `a`-`b` passes through the box (tested at 20 points along it).
fn crosses(a: (f64, f64), b: (f64, f64), bx: &Box2) -> bool {
    (0..=20).any(|k| {
        let t = f64::from(k) / 20.0;
        let (x, y) = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
        x > bx.0 && x < bx.2 && y > bx.1 && y < bx.3
    })
}

/// Legs closer than this (px, at both ends) in a view share one label.
const COINCIDENT_PX: f64 = 4.0;

/// Where each leg's number goes: legs whose segments coincide in the view (both ends within
/// [`COINCIDENT_PX`]) are merged into one label ("1, 6"); each label is tried beside its leg
/// at several points along it, on the side away from the view's centre first, then the other,
/// and takes the first place that overlaps no obstacle or earlier label and stays inside the
/// plotting area, preferring places no leg crosses; failing that, the least overlapping one.
fn place_labels(
    segments: &[Segment],
    obstacles: &[Box2],
    (ax, ay, aw, ah): (f64, f64, f64, f64),
    centre: (f64, f64),
    map: &Map,
) -> Vec<(String, (f64, f64))> {
    let mut groups: Vec<(usize, Vec<usize>)> = Vec::new();
    for (i, s) in segments.iter().enumerate() {
        let near = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1) < COINCIDENT_PX;
        match groups
            .iter_mut()
            .find(|(g, _)| near(segments[*g].0, s.0) && near(segments[*g].1, s.1))
        {
            Some(g) => g.1.push(i + 1),
            None => groups.push((i, vec![i + 1])),
        }
    }
    let centre = map.px(centre);
    let mut placed: Vec<Box2> = Vec::new();
    let mut out = Vec::new();
    for (first, legs) in groups {
        let label = legs
            .iter()
            .map(usize::to_string)
            .collect::<Vec<_>>()
            .join(", ");
        let (b, p) = segments[first];
        let (dx, dy) = (p.0 - b.0, p.1 - b.1);
        let len = dx.hypot(dy).max(1e-9);
        let mut normal = (-dy / len, dx / len);
        let mid = ((b.0 + p.0) / 2.0, (b.1 + p.1) / 2.0);
        if normal.0 * (mid.0 - centre.0) + normal.1 * (mid.1 - centre.1) < 0.0 {
            normal = (-normal.0, -normal.1);
        }
        let size = centred_box(&label, (0.0, 0.0), style::NOTE_PX);
        let (hw, hh) = ((size.2 - size.0) / 2.0, (size.3 - size.1) / 2.0);
        let mut best: Option<(f64, (f64, f64), Box2)> = None;
        let mut rank = 0.0;
        for t in [0.35, 0.5, 0.22, 0.65, 0.8, 0.12] {
            for side in [1.0, -1.0] {
                for extra in [5.0, 14.0] {
                    rank += 1.0;
                    let n = (normal.0 * side, normal.1 * side);
                    let d = n.0.abs() * hw + n.1.abs() * hh + extra;
                    let at = (b.0 + dx * t + n.0 * d, b.1 + dy * t + n.1 * d);
                    let bx = centred_box(&label, at, style::NOTE_PX);
                    let outside = bx.0 < ax || bx.1 < ay || bx.2 > ax + aw || bx.3 > ay + ah;
                    let hard: f64 = obstacles
                        .iter()
                        .chain(&placed)
                        .map(|o| overlap(&bx, o))
                        .sum();
                    let crossings = segments
                        .iter()
                        .filter(|(sa, sb)| crosses(*sa, *sb, &bx))
                        .count() as f64;
                    let cost =
                        1e6 * hard + if outside { 1e5 } else { 0.0 } + 100.0 * crossings + rank;
                    if best.as_ref().is_none_or(|(c, _, _)| cost < *c) {
                        best = Some((cost, at, bx));
                    }
                }
            }
        }
        if let Some((_, at, bx)) = best {
            placed.push(bx);
            out.push((label, at));
        }
    }
    out
}
