//! The workspace map figure: a mode's natural frequency over a grid of platform poses
//! (`hexaflex::workspace`). Two swept pose coordinates give a heat map ([`super::heatmap`])
//! with the worst pose marked (the Nelder-Mead search's result, or the grid's lowest point);
//! one swept coordinate gives a line chart of all six frequencies ([`super::lines`]).
//! Translations are shown in mm and rotations (rotation-vector components) in degrees.

use anyhow::{Result, bail};
use hexaflex::workspace::{COORDINATES, WorkspaceMap};

use super::Figure;
use super::heatmap::{self, HeatMap};
use super::lines::{self, LineChart};

/// A pose coordinate's display factor and unit: mm for translations, deg for rotations.
fn display(k: usize) -> (f64, &'static str) {
    if k < 3 {
        (1e3, "mm")
    } else {
        (1f64.to_degrees(), "deg")
    }
}

fn label(k: usize) -> String {
    let (_, unit) = display(k);
    let what = if k < 3 { "translation" } else { "rotation" };
    format!("{} {what} ({unit})", COORDINATES[k].0)
}

/// The figure of `map` for the model `name`.
pub fn figure(name: &str, map: &WorkspaceMap) -> Result<Figure> {
    let swept: Vec<usize> = (0..6).filter(|&k| map.grid.axes[k].is_swept()).collect();
    let values_of = |k: usize| -> Vec<f64> {
        let (f, _) = display(k);
        (0..map.grid.axes[k].count)
            .map(|i| map.grid.axes[k].value(i) * f)
            .collect()
    };
    let mode = map.mode;
    let reachable = map.reachable();
    let subtitle = format!(
        "{} poses, {} reachable; other coordinates fixed; legs at their commanded lengths, k = EA/l recomputed",
        map.points.len(),
        reachable
    );
    match swept.as_slice() {
        [a, b] => {
            let (na, nb) = (map.grid.axes[*a].count, map.grid.axes[*b].count);
            // Row-major grid with rz fastest and every other axis of count 1:
            // index = i_a * n_b + i_b.
            let values: Vec<Vec<f64>> = (0..nb)
                .map(|ib| {
                    (0..na)
                        .map(|ia| {
                            map.points[ia * nb + ib]
                                .frequencies_hz
                                .as_ref()
                                .map_or(f64::NAN, |f| f[mode - 1])
                        })
                        .collect()
                })
                .collect();
            let (worst, what) = match &map.worst_case {
                Some(w) => (
                    w.coordinates,
                    format!("worst case found: {:.3} Hz", w.frequency_hz),
                ),
                None => (
                    map.points[map.grid_worst].coordinates,
                    format!("lowest on the grid: {:.3} Hz", map.grid_worst_hz()),
                ),
            };
            heatmap::figure(&HeatMap {
                title: format!("{name}: mode {mode} frequency over the workspace"),
                subtitle,
                x_label: label(*a),
                y_label: label(*b),
                value_label: format!("mode {mode} frequency (Hz)"),
                xs: values_of(*a),
                ys: values_of(*b),
                values,
                marker: Some(((worst[*a] * display(*a).0, worst[*b] * display(*b).0), what)),
                name: "workspace".to_string(),
            })
        }
        [a] => {
            let series = (0..6)
                .map(|j| {
                    let v = map
                        .points
                        .iter()
                        .map(|p| p.frequencies_hz.as_ref().map_or(f64::NAN, |f| f[j]))
                        .collect();
                    (format!("mode {}", j + 1), v)
                })
                .collect();
            lines::figure(&LineChart {
                title: format!("{name}: natural frequencies along the workspace"),
                subtitle,
                x_label: label(*a),
                y_label: "Natural frequency (Hz)".to_string(),
                xs: values_of(*a),
                series,
                ambiguous: Vec::new(),
                ambiguous_label: String::new(),
                name: "workspace".to_string(),
            })
        }
        _ => bail!(
            "plot workspace: sweep one or two pose coordinates with MIN:MAX:COUNT (got {})",
            swept.len()
        ),
    }
}
