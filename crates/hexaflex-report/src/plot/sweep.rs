//! The figure of `hexaflex sweep --plot`: every natural frequency along a one-parameter sweep
//! ([`super::lines`]), or one mode's frequency over a two-parameter grid ([`super::heatmap`]).
//! Axes carry the swept key and its unit (`hexaflex::input::keys::unit`).
//!
//! Along one axis the modes are tracked by their shapes (`hexaflex::mode_tracking`: the
//! mass-weighted MAC between neighbouring points, assigned one to one), so a line follows one
//! mode family through a crossing instead of jumping at it; "mode j" is the j-th mode at the
//! first point, and the intervals where the tracking is ambiguous are shaded. Over two axes
//! (where a path-independent tracking does not exist) the map shows the j-th frequency in
//! ascending order, and says so.

use anyhow::{Result, bail};
use hexaflex::input::keys;
use hexaflex::mode_tracking::{self, MIN_MAC, RIVAL_MAC};
use hexaflex::sweep::{Axis, Point};

use super::Figure;
use super::heatmap::{self, HeatMap};
use super::lines::{self, LineChart};

/// Frequencies below this (Hz) are rigid-body modes of a free base: their shapes span a
/// degenerate space, so their tracking is not judged.
const RIGID_HZ: f64 = 1e-6;

/// A key's axis label: the key and its unit.
pub fn key_label(key: &str) -> String {
    match keys::unit(key) {
        "" => format!("{key} (dimensionless)"),
        u => format!("{key} ({u})"),
    }
}

/// A point's frequency of mode `m` (0-based), NaN where the model failed there.
fn frequency(point: &Point, m: usize) -> f64 {
    point
        .result
        .as_ref()
        .ok()
        .and_then(|r| r.frequencies_hz.get(m).copied())
        .unwrap_or(f64::NAN)
}

/// The sweep's figure: a line chart of every mode along one axis, or a heat map of `mode`
/// (1-based) over two; axes in the user's order, each drawn ascending.
pub fn figure(model_name: &str, axes: &[Axis], points: &[Point], mode: usize) -> Result<Figure> {
    let modes = points
        .iter()
        .find_map(|p| p.result.as_ref().ok())
        .map_or(0, |r| r.frequencies_hz.len());
    if modes == 0 {
        bail!("--plot: the model failed at every point of the sweep; nothing to draw");
    }
    let failed = points.iter().filter(|p| p.result.is_err()).count();
    // Grid values ascending, with the order in which to read the points.
    let ascending = |a: &Axis| {
        let values = a.values();
        let mut order: Vec<usize> = (0..values.len()).collect();
        order.sort_by(|&i, &j| values[i].total_cmp(&values[j]));
        (order.iter().map(|&i| values[i]).collect::<Vec<_>>(), order)
    };
    match axes {
        [x] => {
            let (xs, order) = ascending(x);
            let shapes: Vec<_> = order
                .iter()
                .map(|&i| {
                    points[i]
                        .result
                        .as_ref()
                        .ok()
                        .and_then(|r| r.mode_shapes.as_ref())
                })
                .collect();
            let steps = mode_tracking::follow(&shapes);
            let series: Vec<(String, Vec<f64>)> = (0..modes)
                .map(|t| {
                    let f = order
                        .iter()
                        .zip(&steps)
                        .map(|(&i, s)| match s {
                            Some((tracks, _)) => frequency(&points[i], tracks[t]),
                            None => f64::NAN,
                        })
                        .collect();
                    (format!("mode {}", t + 1), f)
                })
                .collect();
            // An interval is ambiguous where a flexible mode's step into it was.
            let mut ambiguous = Vec::new();
            let mut previous: Option<usize> = None;
            for (k, s) in steps.iter().enumerate() {
                if let Some((_, flags)) = s {
                    let flexible_flag = flags
                        .iter()
                        .enumerate()
                        .any(|(t, &a)| a && series[t].1[k].abs() > RIGID_HZ);
                    if let (true, Some(p)) = (flexible_flag, previous) {
                        ambiguous.push((xs[p], xs[k]));
                    }
                    previous = Some(k);
                }
            }
            lines::figure(&LineChart {
                title: format!("{model_name}: natural frequencies against {}", x.key),
                subtitle: format!(
                    "{} grid points, {failed} where the model failed (left blank); modes followed by their shapes (mass-weighted MAC between neighbours), numbered at the first point",
                    points.len()
                ),
                x_label: key_label(&x.key),
                y_label: "Natural frequency (Hz)".to_string(),
                series,
                xs,
                ambiguous,
                ambiguous_label: format!(
                    "mode tracking ambiguous (MAC < {MIN_MAC} or a rival > {RIVAL_MAC})"
                ),
                name: "sweep".to_string(),
            })
        }
        [x, y] => {
            if mode > modes {
                bail!("--plot-mode {mode}: the model has {modes} modes");
            }
            let ((xs, xo), (ys, yo)) = (ascending(x), ascending(y));
            heatmap::figure(&HeatMap {
                title: format!(
                    "{model_name}: mode {mode} frequency over {} and {}",
                    x.key, y.key
                ),
                subtitle: format!(
                    "{} grid points, {failed} where the model failed (gray); mode {mode} in ascending order of frequency at each point",
                    points.len()
                ),
                x_label: key_label(&x.key),
                y_label: key_label(&y.key),
                value_label: format!("f{mode} (Hz)"),
                // Row-major, the first axis outer: point (i, j) is `i * ny + j`.
                values: yo
                    .iter()
                    .map(|&j| {
                        xo.iter()
                            .map(|&i| frequency(&points[i * ys.len() + j], mode - 1))
                            .collect()
                    })
                    .collect(),
                xs,
                ys,
                marker: None,
                name: "sweep".to_string(),
            })
        }
        _ => bail!("--plot draws a sweep over one or two parameters"),
    }
}
