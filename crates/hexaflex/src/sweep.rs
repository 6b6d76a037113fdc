//! Parameter sweeps: the model's frequencies (and derived quantities) on a one- or
//! two-parameter grid over any numeric model key.
//!
//! Each grid point is a full model: the key is changed in the file's value tree
//! ([`crate::input::keys::set`]), the file validated again ([`Model::try_from_file`]), and its
//! `LinearSystem` solved ([`crate::modes::Modes`]: 6 frequencies on a fixed base, 12 on a free
//! one, rigid-body modes included as zeros). A point where the model is invalid (a leg too
//! short to reach, say) is kept with its error, not dropped.
//!
//! # Grid
//!
//! An axis `key=start:stop:count` has `count` evenly spaced values from `start` to `stop`,
//! both included (`count = 1`: `start` alone). Two axes make a grid in row-major order: the
//! first axis outer, the second inner.

use rayon::prelude::*;

use crate::geometry::SixThreeDerived;
use crate::input::file::ModelFile;
use crate::input::keys::{self, KeyError};
use crate::mode_tracking::ModeShapes;
use crate::model::Model;
use crate::system::LinearSystem;

/// The most grid points a sweep may have (ten million: a few gigabytes of results).
pub const MAX_POINTS: usize = 10_000_000;

/// Why a sweep cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// An axis is not `key=start:stop:count`.
    #[error(
        "--param {spec}: {problem} (expected key=start:stop:count, e.g. geometry.base_angle_deg=10:60:101)"
    )]
    Syntax {
        /// What was given.
        spec: String,
        /// What is wrong.
        problem: String,
    },
    /// A key is unknown.
    #[error(transparent)]
    Key(#[from] KeyError),
    /// Not one or two axes, or one key twice.
    #[error("a sweep takes one or two different --param axes (got {0})")]
    Axes(String),
    /// Stopped by a cancellation request ([`crate::cancel`]).
    #[error(transparent)]
    Cancelled(#[from] crate::cancel::Cancelled),
    /// Too many points.
    #[error("the grid has {points} points, more than {MAX_POINTS}")]
    TooLarge {
        /// Points asked for.
        points: u128,
    },
}

/// One axis of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The model key.
    pub key: String,
    /// First value.
    pub start: f64,
    /// Last value.
    pub stop: f64,
    /// Number of values (at least 1).
    pub count: usize,
}

impl Axis {
    /// Parses `key=start:stop:count`.
    pub fn parse(spec: &str) -> Result<Self, SweepError> {
        let syntax = |problem: &str| SweepError::Syntax {
            spec: spec.to_string(),
            problem: problem.to_string(),
        };
        let (key, range) = spec.split_once('=').ok_or_else(|| syntax("no `=`"))?;
        let parts: Vec<&str> = range.split(':').collect();
        let [start, stop, count] = parts.as_slice() else {
            return Err(syntax("the range must be start:stop:count"));
        };
        let number = |s: &str, what: &str| -> Result<f64, SweepError> {
            match s.trim().parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(syntax(&format!("{what} `{s}` is not a finite number"))),
            }
        };
        let count = match count.trim().parse::<i64>() {
            Ok(n) if n >= 1 => n as usize,
            _ => {
                return Err(syntax(&format!(
                    "count `{count}` must be a positive integer"
                )));
            }
        };
        Ok(Self {
            key: key.trim().to_string(),
            start: number(start, "start")?,
            stop: number(stop, "stop")?,
            count,
        })
    }

    /// The axis's values.
    pub fn values(&self) -> Vec<f64> {
        if self.count == 1 {
            return vec![self.start];
        }
        let step = (self.stop - self.start) / (self.count - 1) as f64;
        (0..self.count)
            .map(|i| {
                if i + 1 == self.count {
                    self.stop
                } else {
                    self.start + step * i as f64
                }
            })
            .collect()
    }
}

/// What a valid grid point yields.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PointResult {
    /// Natural frequencies (Hz), ascending: 6 on a fixed base, 12 on a free one.
    pub frequencies_hz: Vec<f64>,
    /// The diagonal of `K` at the reference point (N/m, N m/rad).
    pub stiffness_diagonal: [f64; 6],
    /// Each leg's axial stiffness (N/m).
    pub leg_stiffness_n_per_m: [f64; 6],
    /// The 6-3 quantities of Eqs. 1-5 (six-three geometries only).
    pub six_three: Option<SixThreeDerived>,
    /// The mode shapes and mass matrix, kept on one-axis sweeps only (for tracking the modes
    /// along the axis, [`crate::mode_tracking`]; a two-axis grid would hold millions).
    #[serde(skip)]
    pub mode_shapes: Option<ModeShapes>,
}

/// One grid point: the axes' values and the result or why the model is invalid there.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// The value of each axis.
    pub values: Vec<f64>,
    /// The result, or the error (one line naming the key and the problem).
    pub result: Result<PointResult, String>,
}

/// A resolver that threads may share: reads a file the model refers to.
pub type SharedResolver<'a> = dyn Fn(&str) -> Result<String, String> + Sync + 'a;

/// Runs a sweep of `file` over one or two axes, in parallel; points in grid order.
pub fn run(file: &ModelFile, axes: &[Axis]) -> Result<Vec<Point>, SweepError> {
    run_with(file, axes, &crate::input::no_files)
}

/// [`run`] for a model that refers to files (a modal summary), read by `resolve` (paths as
/// written in the file).
pub fn run_with(
    file: &ModelFile,
    axes: &[Axis],
    resolve: &SharedResolver<'_>,
) -> Result<Vec<Point>, SweepError> {
    match axes {
        [_] => {}
        [a, b] if a.key != b.key => {}
        [a, _] => return Err(SweepError::Axes(format!("`{}` twice", a.key))),
        _ => return Err(SweepError::Axes(axes.len().to_string())),
    }
    for a in axes {
        keys::get(file, &a.key)?;
    }
    let points: u128 = axes.iter().map(|a| a.count as u128).product();
    if points > MAX_POINTS as u128 {
        return Err(SweepError::TooLarge { points });
    }
    let values: Vec<Vec<f64>> = axes.iter().map(Axis::values).collect();
    let grid: Vec<Vec<f64>> = match values.as_slice() {
        [x] => x.iter().map(|&v| vec![v]).collect(),
        [x, y] => x
            .iter()
            .flat_map(|&u| y.iter().map(move |&v| vec![u, v]))
            .collect(),
        _ => Vec::new(),
    };
    Ok(grid
        .into_par_iter()
        .map(|point| {
            // A cancelled sweep skips its remaining points.
            crate::cancel::check()?;
            let result = evaluate(file, axes, &point, resolve);
            Ok(Point {
                values: point,
                result,
            })
        })
        .collect::<Result<_, crate::cancel::Cancelled>>()?)
}

/// The model at one grid point.
fn evaluate(
    file: &ModelFile,
    axes: &[Axis],
    values: &[f64],
    resolve: &SharedResolver<'_>,
) -> Result<PointResult, String> {
    let mut edited = file.clone();
    for (a, &v) in axes.iter().zip(values) {
        edited = keys::set(&edited, &a.key, v).map_err(|e| e.to_string())?;
    }
    let (model, _) = Model::try_from_file_with(&edited, resolve).map_err(|e| e.to_string())?;
    let system = LinearSystem::of_model(&model);
    let modes = system.modes().map_err(|e| e.to_string())?;
    let k = model.stiffness().matrix;
    Ok(PointResult {
        frequencies_hz: modes.frequencies_hz().iter().copied().collect(),
        stiffness_diagonal: std::array::from_fn(|i| k[(i, i)]),
        leg_stiffness_n_per_m: model.axial_stiffnesses_n_per_m(),
        six_three: model.geometry.six_three().map(|(_, d)| *d),
        mode_shapes: (axes.len() == 1).then(|| ModeShapes {
            shapes: modes.shapes().clone(),
            mass: system.mass().clone(),
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::ATHENA_TOML;

    #[test]
    fn axes_parse_and_span_their_range() {
        let a = Axis::parse("geometry.base_angle_deg=10:60:101").unwrap();
        let v = a.values();
        assert_eq!(v.len(), 101);
        assert_eq!((v[0], v[100]), (10.0, 60.0));
        assert!((v[1] - 10.5).abs() < 1e-12);
        assert_eq!(
            Axis::parse("platform.mass=5:5:1").unwrap().values(),
            vec![5.0]
        );
        for bad in [
            "mass",
            "platform.mass=1:2",
            "platform.mass=1:2:0",
            "platform.mass=a:2:3",
            "platform.mass=1:inf:3",
        ] {
            assert!(
                matches!(Axis::parse(bad), Err(SweepError::Syntax { .. })),
                "{bad}"
            );
        }
    }

    #[test]
    fn a_sweep_through_the_nominal_value_reproduces_the_nominal_model() {
        let file = ModelFile::from_toml_str(ATHENA_TOML).unwrap();
        let points = run(&file, &[Axis::parse("platform.mass=5:15:3").unwrap()]).unwrap();
        let f = &points[1].result.as_ref().unwrap().frequencies_hz;
        assert!((f[0] - 120.2847).abs() < 1e-3);
        // The z translation is uncoupled: f = sqrt(K_zz / m) / 2π at every mass.
        for (p, m) in points.iter().zip([5.0, 10.0, 15.0]) {
            let r = p.result.as_ref().unwrap();
            let fz = (r.stiffness_diagonal[2] / m).sqrt() / std::f64::consts::TAU;
            assert!(
                r.frequencies_hz
                    .iter()
                    .any(|f| (f / fz - 1.0).abs() < 1e-12),
                "{m} kg"
            );
        }
    }

    #[test]
    fn invalid_points_are_kept_with_their_error() {
        let file = ModelFile::from_toml_str(ATHENA_TOML).unwrap();
        let points = run(
            &file,
            &[Axis::parse("geometry.leg_length=0.2:0.7:2").unwrap()],
        )
        .unwrap();
        let e = points[0].result.as_ref().unwrap_err();
        assert!(
            e.contains("geometry.leg_length") && e.contains("too short"),
            "{e}"
        );
        assert!(points[1].result.is_ok());
    }

    #[test]
    fn unknown_keys_and_bad_axes_are_errors() {
        let file = ModelFile::from_toml_str(ATHENA_TOML).unwrap();
        let e = run(&file, &[Axis::parse("geometry.height=1:2:3").unwrap()]).unwrap_err();
        assert!(e.to_string().contains("geometry.base_angle_deg"), "{e}");
        let a = Axis::parse("platform.mass=1:2:3").unwrap();
        assert!(matches!(
            run(&file, &[a.clone(), a.clone()]),
            Err(SweepError::Axes(_))
        ));
        assert!(matches!(
            run(&file, &[a.clone(), a.clone(), a]),
            Err(SweepError::Axes(_))
        ));
        let big = Axis::parse("platform.mass=1:2:100000").unwrap();
        let big2 = Axis::parse("legs.youngs_modulus=1:2:1000").unwrap();
        assert!(matches!(
            run(&file, &[big, big2]),
            Err(SweepError::TooLarge { .. })
        ));
    }
}
