//! The workspace map and its worst-case search against a dense scan computed here, pose by
//! pose: the search, started from a coarse grid's worst point, must reach the dense scan's
//! minimum (or go below it, between its points), and stay inside the reachable workspace.

use hexaflex::Model;
use hexaflex::workspace::{Axis, Grid, NelderMead, WorkspaceMap, frequencies_at};

fn model_with_stroke() -> Model {
    Model::from_toml_str(&hexaflex::input::ATHENA_TOML.replace(
        "cross_section = 1e-4",
        "cross_section = 1e-4\nstroke = [-0.012, 0.012]",
    ))
    .unwrap()
    .0
}

fn axis(min: f64, max: f64, count: usize) -> Axis {
    Axis { min, max, count }
}

/// The lowest frequency of `mode` over a dense grid on (z, ry), by direct evaluation.
fn dense_minimum(model: &Model, z: (f64, f64), ry: (f64, f64), mode: usize, n: usize) -> f64 {
    let mut best = f64::INFINITY;
    for i in 0..n {
        for j in 0..n {
            let c = [
                0.0,
                0.0,
                z.0 + (z.1 - z.0) * i as f64 / (n - 1) as f64,
                0.0,
                ry.0 + (ry.1 - ry.0) * j as f64 / (n - 1) as f64,
                0.0,
            ];
            if let Ok(f) = frequencies_at(model, &c) {
                best = best.min(f[mode - 1]);
            }
        }
    }
    best
}

#[test]
fn the_search_reaches_the_dense_scans_minimum() {
    let model = model_with_stroke();
    let z = (-0.02, 0.02);
    let ry = (-2f64.to_radians(), 2f64.to_radians());
    let mut axes = [Axis::fixed(0.0); 6];
    axes[2] = axis(z.0, z.1, 3);
    axes[4] = axis(ry.0, ry.1, 3);
    let grid = Grid::try_new(axes).unwrap();
    for mode in [1, 4] {
        let map = WorkspaceMap::try_new(&model, &grid, mode, &NelderMead::default()).unwrap();
        // The stroke cuts the box's corners: some grid poses are unreachable.
        assert!(map.reachable() < grid.len(), "{}", map.reachable());
        let worst = map.worst_case.unwrap();
        assert!(worst.frequency_hz <= map.grid_worst_hz());
        assert!(frequencies_at(&model, &worst.coordinates).is_ok());
        let dense = dense_minimum(&model, z, ry, mode, 81);
        assert!(
            worst.frequency_hz <= dense * (1.0 + 1e-9),
            "mode {mode}: search {} Hz, dense scan {dense} Hz",
            worst.frequency_hz
        );
        // ...and not absurdly below it: the dense scan's spacing bounds the gap.
        assert!(worst.frequency_hz > dense * (1.0 - 1e-3));
        assert!(worst.converged, "{worst:?}");
    }
}

#[test]
fn a_grid_with_nothing_reachable_is_an_error() {
    let model = model_with_stroke();
    let mut axes = [Axis::fixed(0.0); 6];
    axes[2] = axis(0.05, 0.06, 2);
    let grid = Grid::try_new(axes).unwrap();
    let e = WorkspaceMap::try_new(&model, &grid, 1, &NelderMead::default()).unwrap_err();
    assert!(e.to_string().contains("beyond its stroke"), "{e}");
}
