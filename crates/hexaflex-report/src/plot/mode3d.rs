//! The interactive 3D view of the natural modes: the hexapod with its legs, rotatable with the
//! mouse, the chosen mode animated, its frequency and effective masses shown. It is a block of
//! HTML (a `<canvas>`, the mode buttons, the data as JSON and the script, `mode3d.js`,
//! inlined): the report embeds it ([`section`]), and `hexaflex plot modes --out FILE.html`
//! writes it as a page of its own ([`page`]). Nothing is fetched: no library, no font, no
//! network request.
//!
//! Plain canvas 2D rather than WebGL or a 3D library: six legs and two hexagons need an
//! orthographic projection and a dozen lines, which the script draws in a hundred lines with
//! no dependency to inline.
//!
//! # What is drawn
//!
//! Coordinates are the platform frame `{P}` (m). Each mode `φ = [t; θ]` (mass-normalised, at
//! the reference point `o`) moves platform point `p` to `o + s q t + R(s q θ)(p − o)` with
//! `s = sin(2π τ / 2 s)`: the exact rotation, and the modal coordinate `q` of the static
//! mode-shape figures (`super::geometry`: the largest point displacement 15% of the platform's
//! size). The caption lists each DOF's modal effective mass (kg, or kg m² for rotations) and its
//! share of the DOF's total, for the DOFs that carry at least 1%.

use anyhow::Result;
use hexaflex::Model;
use hexaflex::dof::DOF_NAMES;
use hexaflex::math::Vec3;
use hexaflex::modal_mass::ModalMass;
use hexaflex::modes::Modes;
use serde_json::json;

use super::geometry::DEFAULT_EXAGGERATION;
use crate::report::html::esc;

/// The script, inlined into every page that shows the view.
const SCRIPT: &str = include_str!("mode3d.js");

/// Effective mass fractions below this are not listed (1%, as in the static figures).
const LISTED_FRACTION: f64 = 0.01;

/// Canvas size (px): wide enough for the hexapod at a readable scale beside nothing else.
const CANVAS_PX: (u32, u32) = (760, 520);

/// The indices of `points` in azimuth order about their centroid (top view), coincident
/// points once: the outline of a set of attachment points.
fn outline(points: &[Vec3]) -> Vec<usize> {
    let c = points.iter().fold(Vec3::zeros(), |a, p| a + p) / points.len().max(1) as f64;
    let scale = points.iter().map(|p| (p - c).norm()).fold(0.0, f64::max);
    let mut unique: Vec<usize> = Vec::new();
    for (i, p) in points.iter().enumerate() {
        if !unique
            .iter()
            .any(|&j| (points[j] - p).norm() <= 1e-9 * scale.max(1e-300))
        {
            unique.push(i);
        }
    }
    let angle = |i: usize| (points[i].y - c.y).atan2(points[i].x - c.x);
    unique.sort_by(|&a, &b| angle(a).total_cmp(&angle(b)));
    unique
}

/// The view's data: geometry, and each mode's frequency, shape, modal coordinate and
/// effective masses.
fn data(model: &Model, modes: &Modes, mass: &ModalMass) -> serde_json::Value {
    let base = model.geometry.base_points();
    let platform = model.geometry.platform_points();
    let o = model.reference_m;
    let all: Vec<Vec3> = base.iter().chain(platform.iter()).copied().collect();
    let centre = all.iter().fold(Vec3::zeros(), |a, p| a + p) / all.len() as f64;
    let size = all.iter().map(|p| (p - centre).norm()).fold(0.0, f64::max);
    let platform_size = platform.iter().map(|p| (p - o).norm()).fold(0.0, f64::max);
    let v = |p: &Vec3| [p.x, p.y, p.z];
    let f = modes.frequencies_hz();
    let list: Vec<serde_json::Value> = (0..modes.len())
        .map(|j| {
            let phi = modes.shapes().column(j);
            let t = Vec3::new(phi[0], phi[1], phi[2]);
            let theta = Vec3::new(phi[3], phi[4], phi[5]);
            let largest = platform
                .iter()
                .map(|p| (t + theta.cross(&(p - o))).norm())
                .fold(0.0, f64::max);
            let q = if largest > 0.0 {
                DEFAULT_EXAGGERATION * platform_size / largest
            } else {
                0.0
            };
            let mut named: Vec<usize> = (0..6)
                .filter(|&r| mass.fraction(j, r) >= LISTED_FRACTION)
                .collect();
            named.sort_by(|&a, &b| mass.fraction(j, b).total_cmp(&mass.fraction(j, a)));
            let effective: Vec<String> = named
                .iter()
                .map(|&r| {
                    format!(
                        "{} {:.4} {} ({:.0}%)",
                        DOF_NAMES[r],
                        mass.effective_mass(j, r),
                        if r < 3 { "kg" } else { "kg m²" },
                        100.0 * mass.fraction(j, r)
                    )
                })
                .collect();
            json!({
                "frequency_hz": f[j],
                "shape": [phi[0], phi[1], phi[2], phi[3], phi[4], phi[5]],
                "q": q,
                "effective": effective,
            })
        })
        .collect();
    json!({
        "name": model.name,
        "base": base.iter().map(v).collect::<Vec<_>>(),
        "platform": platform.iter().map(v).collect::<Vec<_>>(),
        "base_outline": outline(&base),
        "platform_outline": outline(&platform),
        "reference": v(&o),
        "centre": v(&centre),
        "size": size.max(1e-9),
        "axis_length": 0.3 * platform_size,
        "modes": list,
    })
}

/// The view as a block of HTML (see the module doc).
pub fn section(model: &Model, modes: &Modes, mass: &ModalMass) -> Result<String> {
    let json = serde_json::to_string(&data(model, modes, mass))?
        // Inside <script>, "</" could close the element.
        .replace("</", "<\\/");
    let buttons: String = (0..modes.len())
        .map(|j| {
            format!(
                "<button type=\"button\" data-mode=\"{j}\" aria-pressed=\"{}\">mode {} ({:.1} Hz)</button>",
                j == 0,
                j + 1,
                modes.frequencies_hz()[j]
            )
        })
        .collect();
    Ok(format!(
        "<div class=\"hexaflex-mode-view\">\n<div class=\"mv-buttons\">{buttons}</div>\n\
         <canvas width=\"{w}\" height=\"{h}\" aria-label=\"{label}\"></canvas>\n\
         <p class=\"mv-caption\"></p>\n\
         <script type=\"application/json\">{json}</script>\n<script>{SCRIPT}</script>\n</div>\n",
        w = CANVAS_PX.0,
        h = CANVAS_PX.1,
        label = esc(&format!(
            "{}: the hexapod in 3D, the chosen mode animated; drag to rotate",
            model.name
        )),
    ))
}

/// The view's style (in the page's `<style>`): buttons that show which mode is chosen.
pub const STYLE: &str = ".hexaflex-mode-view canvas{border:1px solid #ddd;cursor:grab;touch-action:none;max-width:100%}\
.mv-buttons button{margin:0 0.3rem 0.4rem 0;font:inherit;padding:0.2rem 0.6rem;border:1px solid #0072B2;background:#fff;color:#0072B2;border-radius:3px}\
.mv-buttons button[aria-pressed=true]{background:#0072B2;color:#fff}\
.mv-caption{font-size:0.95rem}";

/// The view as a page of its own (`hexaflex plot modes --out FILE.html`).
pub fn page(model: &Model, modes: &Modes, mass: &ModalMass) -> Result<String> {
    let title = format!("{}: natural modes in 3D", model.name);
    Ok(format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{t}</title>\n\
         <style>body{{font-family:'DejaVu Sans',Arial,sans-serif;color:#222;margin:1.5rem}}{STYLE}</style>\n\
         </head>\n<body>\n<h1>{t}</h1>\n{view}</body>\n</html>\n",
        t = esc(&title),
        view = section(model, modes, mass)?
    ))
}
