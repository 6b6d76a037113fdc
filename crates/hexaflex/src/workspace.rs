//! Workspace maps: the natural frequencies over a grid of poses, the lowest one found, and a
//! local search for the worst-case pose started from the grid's worst point.
//!
//! # Grid
//!
//! Each of the six pose coordinates `[t; φ]` (translation of the reference point in m, rotation
//! vector in rad; see [`crate::kinematics`]) is either fixed or swept over `count` equally
//! spaced values from `min` to `max`; the grid is their Cartesian product, in row-major order
//! (the last coordinate, `rz`, varies fastest). Each pose is analysed by
//! [`crate::pose::PoseAnalysis`]: a pose beyond a stroke or joint limit, or singular, is
//! unreachable and recorded with its reason.
//!
//! # Worst-case search
//!
//! The chosen mode's frequency is minimised over the grid's box by the Nelder-Mead simplex
//! method (Nelder and Mead, *Comput. J.* 7, 1965; coefficients and the convergence test as in
//! Lagarias, Reeds, Wright and Wright, *SIAM J. Optim.* 9, 1998: reflection 1, expansion 2,
//! contraction ½, shrink ½) in coordinates normalised to `[0, 1]` over each swept axis. A
//! point outside the box or unreachable counts as `+∞`, so the search stays inside both. It
//! starts from the grid's worst point, with a first simplex one grid step along each swept
//! axis (towards the inside of the box), and stops when the simplex is smaller than
//! [`NelderMead::x_tolerance`] and its values agree within [`NelderMead::f_tolerance`], or at
//! the iteration cap. The result is never worse than the grid's worst point (the simplex
//! keeps its best vertex). It finds a *local* minimum near that point: the grid is the global
//! part of the search.

use crate::geometry::LEG_COUNT;
use crate::kinematics::Pose;
use crate::math::Vec3;
use crate::model::Model;
use crate::pose::{POSED_CANNOT_CARRY, PoseAnalysis, PoseError};

/// The largest grid the map accepts: a million poses (each a kinematic solution and a 6x6
/// eigenproblem, about 0.6 ms in a debug build) is already a long run, and a typo in a count
/// should not start one of hours.
pub const MAX_GRID_POINTS: usize = 1_000_000;

/// The pose coordinate names, in grid order, with their units.
pub const COORDINATES: [(&str, &str); 6] = [
    ("x", "m"),
    ("y", "m"),
    ("z", "m"),
    ("rx", "rad"),
    ("ry", "rad"),
    ("rz", "rad"),
];

/// Why a workspace map cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WorkspaceError {
    /// An axis is malformed.
    #[error("grid axis {axis}: {detail}")]
    BadAxis {
        /// The coordinate's name.
        axis: &'static str,
        /// What is wrong.
        detail: String,
    },
    /// The grid has too many points.
    #[error("the grid has {points} poses, more than the {MAX_GRID_POINTS} allowed")]
    TooLarge {
        /// How many.
        points: u128,
    },
    /// The mode number is not one of the six.
    #[error("mode {mode} does not exist: the hexapod has modes 1 to {LEG_COUNT}")]
    NoSuchMode {
        /// The mode, from 1.
        mode: usize,
    },
    /// No grid pose is reachable.
    #[error("no pose of the grid is reachable (first reason: {reason})")]
    NothingReachable {
        /// Why the first pose is not.
        reason: String,
    },
    /// The model holds what the posed hexapod cannot carry (a free base, appendages).
    #[error(transparent)]
    Unsupported(#[from] crate::assembled::Unsupported),
}

/// One grid axis: `count` values from `min` to `max` (`count = 1`: the single value `min`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// First value (m or rad).
    pub min: f64,
    /// Last value (m or rad).
    pub max: f64,
    /// Number of values, at least 1.
    pub count: usize,
}

impl Axis {
    /// A fixed coordinate.
    pub fn fixed(value: f64) -> Self {
        Self {
            min: value,
            max: value,
            count: 1,
        }
    }

    /// Value `i` of the axis.
    pub fn value(&self, i: usize) -> f64 {
        if self.count <= 1 {
            self.min
        } else {
            self.min + (self.max - self.min) * i as f64 / (self.count - 1) as f64
        }
    }

    /// Whether the axis is swept (more than one value over a non-empty range).
    pub fn is_swept(&self) -> bool {
        self.count > 1 && self.max > self.min
    }
}

/// A grid of poses over the six coordinates `[x, y, z, rx, ry, rz]` (m, rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// The axes, in coordinate order.
    pub axes: [Axis; 6],
}

impl Grid {
    /// Checks the axes and the size.
    pub fn try_new(axes: [Axis; 6]) -> Result<Self, WorkspaceError> {
        let mut points: u128 = 1;
        for (a, (name, _)) in axes.iter().zip(COORDINATES) {
            let bad = |detail: String| WorkspaceError::BadAxis { axis: name, detail };
            if !(a.min.is_finite() && a.max.is_finite()) {
                return Err(bad("bounds must be finite numbers".into()));
            }
            if a.count == 0 {
                return Err(bad("needs at least one value".into()));
            }
            if a.count > 1 && a.max <= a.min {
                return Err(bad(format!(
                    "max {} must exceed min {} for {} values",
                    a.max, a.min, a.count
                )));
            }
            points = points.saturating_mul(a.count as u128);
        }
        if points > MAX_GRID_POINTS as u128 {
            return Err(WorkspaceError::TooLarge { points });
        }
        Ok(Self { axes })
    }

    /// Number of poses.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.count).product()
    }

    /// Whether the grid is empty (never, once checked).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The coordinates of pose `index` (row-major, `rz` fastest).
    pub fn coordinates(&self, mut index: usize) -> [f64; 6] {
        let mut out = [0.0; 6];
        for k in (0..6).rev() {
            let a = &self.axes[k];
            out[k] = a.value(index % a.count);
            index /= a.count;
        }
        out
    }
}

/// The pose with coordinates `[t; φ]` (m, rad).
pub fn pose_of(c: &[f64; 6]) -> Pose {
    Pose::new(Vec3::new(c[0], c[1], c[2]), Vec3::new(c[3], c[4], c[5]))
}

/// The natural frequencies (Hz, ascending) of the hexapod commanded to the pose `c`.
pub fn frequencies_at(model: &Model, c: &[f64; 6]) -> Result<[f64; 6], PoseError> {
    let a = PoseAnalysis::try_new(model, &pose_of(c))?;
    let f = a.modes.frequencies_hz();
    Ok(std::array::from_fn(|i| f[i]))
}

/// One grid pose's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct GridPoint {
    /// `[x, y, z, rx, ry, rz]` (m, rad).
    pub coordinates: [f64; 6],
    /// The six frequencies (Hz, ascending), or why the pose is unreachable.
    pub frequencies_hz: Result<[f64; 6], String>,
}

/// Options of the Nelder-Mead search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NelderMead {
    /// Iteration cap.
    pub max_iterations: usize,
    /// Simplex size at convergence, as a fraction of each swept axis's range.
    pub x_tolerance: f64,
    /// Relative spread of the simplex's values at convergence.
    pub f_tolerance: f64,
}

impl Default for NelderMead {
    /// 500 iterations: Nelder-Mead needs some tens of iterations per dimension to shrink a
    /// simplex by six orders of magnitude, so six swept axes fit with room to spare; `1e-6` of
    /// the range is far below any positioning tolerance; `1e-10` is well above the
    /// eigensolver's round-off on a frequency.
    fn default() -> Self {
        Self {
            max_iterations: 500,
            x_tolerance: 1e-6,
            f_tolerance: 1e-10,
        }
    }
}

/// The worst-case pose found by the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorstCase {
    /// `[x, y, z, rx, ry, rz]` (m, rad).
    pub coordinates: [f64; 6],
    /// The chosen mode's frequency there (Hz).
    pub frequency_hz: f64,
    /// Nelder-Mead iterations made.
    pub iterations: usize,
    /// Frequency evaluations made.
    pub evaluations: usize,
    /// Whether the tolerances were met before the iteration cap.
    pub converged: bool,
}

/// A workspace map.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkspaceMap {
    /// The mode mapped and minimised, from 1.
    pub mode: usize,
    /// The grid.
    pub grid: Grid,
    /// Every grid pose, in grid order.
    pub points: Vec<GridPoint>,
    /// The index of the grid pose with the lowest frequency of the mode.
    pub grid_worst: usize,
    /// The search from the grid's worst pose (`None` when no axis is swept).
    pub worst_case: Option<WorstCase>,
}

impl WorkspaceMap {
    /// Maps mode `mode` (from 1) over the grid and searches for its minimum.
    pub fn try_new(
        model: &Model,
        grid: &Grid,
        mode: usize,
        search: &NelderMead,
    ) -> Result<Self, WorkspaceError> {
        model.refuse("workspace", POSED_CANNOT_CARRY)?;
        if !(1..=LEG_COUNT).contains(&mode) {
            return Err(WorkspaceError::NoSuchMode { mode });
        }
        let points: Vec<GridPoint> = (0..grid.len())
            .map(|i| {
                let coordinates = grid.coordinates(i);
                GridPoint {
                    coordinates,
                    frequencies_hz: frequencies_at(model, &coordinates).map_err(|e| e.to_string()),
                }
            })
            .collect();
        let grid_worst = points
            .iter()
            .enumerate()
            .filter_map(|(i, p)| p.frequencies_hz.as_ref().ok().map(|f| (i, f[mode - 1])))
            .fold(None, |acc: Option<(usize, f64)>, (i, f)| match acc {
                Some((_, best)) if best <= f => acc,
                _ => Some((i, f)),
            })
            .map(|(i, _)| i)
            .ok_or_else(|| WorkspaceError::NothingReachable {
                reason: points
                    .first()
                    .and_then(|p| p.frequencies_hz.clone().err())
                    .unwrap_or_default(),
            })?;
        let worst_case = worst_case_search(model, grid, mode, &points[grid_worst], search);
        Ok(Self {
            mode,
            grid: *grid,
            points,
            grid_worst,
            worst_case,
        })
    }

    /// The chosen mode's frequency at the grid's worst pose (Hz).
    pub fn grid_worst_hz(&self) -> f64 {
        self.points[self.grid_worst]
            .frequencies_hz
            .as_ref()
            .map_or(f64::NAN, |f| f[self.mode - 1])
    }

    /// How many grid poses are reachable.
    pub fn reachable(&self) -> usize {
        self.points
            .iter()
            .filter(|p| p.frequencies_hz.is_ok())
            .count()
    }
}

/// Nelder-Mead over the swept axes, from a grid point (see the module doc).
fn worst_case_search(
    model: &Model,
    grid: &Grid,
    mode: usize,
    start: &GridPoint,
    opts: &NelderMead,
) -> Option<WorstCase> {
    let swept: Vec<usize> = (0..6).filter(|&k| grid.axes[k].is_swept()).collect();
    let d = swept.len();
    if d == 0 {
        return None;
    }
    let mut evaluations = 0;
    let coords_of = |u: &[f64]| {
        let mut c = start.coordinates;
        for (j, &k) in swept.iter().enumerate() {
            let a = &grid.axes[k];
            c[k] = a.min + u[j] * (a.max - a.min);
        }
        c
    };
    let mut objective = |u: &[f64]| -> f64 {
        if u.iter().any(|v| !(0.0..=1.0).contains(v)) {
            return f64::INFINITY;
        }
        evaluations += 1;
        frequencies_at(model, &coords_of(u)).map_or(f64::INFINITY, |f| f[mode - 1])
    };
    let u0: Vec<f64> = swept
        .iter()
        .map(|&k| {
            let a = &grid.axes[k];
            (start.coordinates[k] - a.min) / (a.max - a.min)
        })
        .collect();
    let mut simplex: Vec<(Vec<f64>, f64)> = Vec::with_capacity(d + 1);
    let f0 = objective(&u0);
    simplex.push((u0.clone(), f0));
    for j in 0..d {
        let h = 1.0 / (grid.axes[swept[j]].count - 1) as f64;
        let mut u = u0.clone();
        u[j] += if u[j] + h <= 1.0 { h } else { -h };
        let f = objective(&u);
        simplex.push((u, f));
    }
    let mut iterations = 0;
    let mut converged = false;
    let lerp = |a: &[f64], b: &[f64], t: f64| -> Vec<f64> {
        a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect()
    };
    while iterations < opts.max_iterations {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let (best, worst) = (simplex[0].1, simplex[d].1);
        let size = simplex[1..]
            .iter()
            .flat_map(|(u, _)| u.iter().zip(&simplex[0].0).map(|(a, b)| (a - b).abs()))
            .fold(0.0_f64, f64::max);
        if size <= opts.x_tolerance && worst - best <= opts.f_tolerance * best.abs() {
            converged = true;
            break;
        }
        iterations += 1;
        let centroid: Vec<f64> = (0..d)
            .map(|k| simplex[..d].iter().map(|(u, _)| u[k]).sum::<f64>() / d as f64)
            .collect();
        let xw = simplex[d].0.clone();
        // Reflection: c + (c - x_w).
        let xr = lerp(&centroid, &xw, -1.0);
        let fr = objective(&xr);
        if fr < best {
            let xe = lerp(&centroid, &xw, -2.0);
            let fe = objective(&xe);
            simplex[d] = if fe < fr { (xe, fe) } else { (xr, fr) };
            continue;
        }
        if fr < simplex[d - 1].1 {
            simplex[d] = (xr, fr);
            continue;
        }
        // Contraction: outside (towards x_r) or inside (towards x_w).
        let (xc, fc, accept) = if fr < worst {
            let xc = lerp(&centroid, &xr, 0.5);
            let fc = objective(&xc);
            (xc, fc, fc <= fr)
        } else {
            let xc = lerp(&centroid, &xw, 0.5);
            let fc = objective(&xc);
            (xc, fc, fc < worst)
        };
        if accept {
            simplex[d] = (xc, fc);
            continue;
        }
        // Shrink towards the best vertex.
        let x0 = simplex[0].0.clone();
        for v in simplex.iter_mut().skip(1) {
            v.0 = lerp(&x0, &v.0, 0.5);
            v.1 = objective(&v.0);
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    let (u, f) = &simplex[0];
    Some(WorstCase {
        coordinates: coords_of(u),
        frequency_hz: *f,
        iterations,
        evaluations,
        converged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_order_is_row_major() {
        let mut axes = [Axis::fixed(0.0); 6];
        axes[0] = Axis {
            min: 0.0,
            max: 1.0,
            count: 2,
        };
        axes[5] = Axis {
            min: -1.0,
            max: 1.0,
            count: 3,
        };
        let g = Grid::try_new(axes).unwrap();
        assert_eq!(g.len(), 6);
        assert_eq!(g.coordinates(1), [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(g.coordinates(2), [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        assert_eq!(g.coordinates(3), [1.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
    }

    #[test]
    fn bad_grids_are_rejected() {
        let mut axes = [Axis::fixed(0.0); 6];
        axes[2].count = 0;
        assert!(matches!(
            Grid::try_new(axes),
            Err(WorkspaceError::BadAxis { axis: "z", .. })
        ));
        let axes = [Axis {
            min: 0.0,
            max: 1.0,
            count: 100,
        }; 6];
        assert!(matches!(
            Grid::try_new(axes),
            Err(WorkspaceError::TooLarge { .. })
        ));
    }
}
