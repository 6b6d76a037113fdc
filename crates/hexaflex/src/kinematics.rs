//! Kinematics at any pose: the platform pose, inverse kinematics (leg lengths of a pose),
//! forward kinematics (the pose of six leg lengths, by Newton's method) and the Jacobian.
//!
//! # Pose
//!
//! A pose `(t, R)` moves the platform rigidly about the reference point `o`: the material
//! point at `p` (coordinates in the platform frame `{P}` at equilibrium) goes to
//!
//! ```text
//! w(p) = o + t + R (p - o) = p + t + (R - I)(p - o)
//! ```
//!
//! so `t` (m) is the displacement of the reference point and `R` a rotation about it, given as
//! the rotation vector `φ` (rad; `R = exp([φ]×)`, axis `φ/|φ|`, angle `|φ|`). To first order
//! `[t; φ]` is the twist `[δ; θ]` of the DOF order `[x, y, z, rx, ry, rz]`. The displaced
//! platform frame `{P'}` moves with the platform: a point `w` in `{P}` has the coordinates
//! `o + Rᵀ (w - o - t)` in `{P'}`. Platform points keep their coordinates in `{P'}`; the base
//! points there are
//!
//! ```text
//! b'ᵢ = bᵢ - t + (Rᵀ - I)(bᵢ - o - t)
//! ```
//!
//! written so that at the home pose (`t = 0`, `R = I` exactly) every bit of `bᵢ` is kept.
//!
//! # Inverse kinematics
//!
//! `lᵢ = |pᵢ - b'ᵢ|`, closed form.
//!
//! # Jacobian
//!
//! For a small displacement of the posed platform, `[δ; θ]` at the displaced reference point in
//! `{P'}` axes (`w(p) = o + t + R (δ + exp([θ]×)(p - o))`), the leg lengths change by
//! `δl = J [δ; θ]` with rows `Jᵢ = [u'ᵢᵀ, ((pᵢ - o) × u'ᵢ)ᵀ]`, `u'ᵢ` the leg's unit vector in
//! `{P'}`: the core model's Jacobian row ([`crate::leg::jacobian_row`]) on the posed geometry.
//!
//! # Forward kinematics
//!
//! Newton's method on `r(q) = l(q) - l*` with the update on the pose's group: solve
//! `J Δ = -r`, then `t ← t + R δ`, `R ← R exp([θ]×)`, with backtracking (the step is halved
//! while it does not reduce `max|r|`; Dennis and Schnabel, *Numerical Methods for
//! Unconstrained Optimization and Nonlinear Equations*, §6.3). It stops when
//! `max|rᵢ| ≤ tolerance`, and fails with the count of iterations and the residual when the
//! iteration cap is reached or no step reduces the residual, or when `J` is singular. A
//! hexapod has several assembly modes for one set of lengths; Newton's method finds the one
//! nearest its start (by default the home pose).
//!
//! Rotation vectors are read from the unit quaternion `q = [w; v]` as `φ = 2 atan2(|v|, w)
//! v/|v|` (with `w ≥ 0`), which keeps full relative accuracy at small angles.

use nalgebra::{Quaternion, SVD, UnitQuaternion};

use crate::geometry::{Geometry, GeometryError, LEG_COUNT};
use crate::leg::jacobian_row;
use crate::math::{Mat3, Mat6, Vec3, Vec6};

/// Default iteration cap of forward kinematics: Newton's method converges quadratically, in 3
/// to 6 iterations from the home pose over a typical workspace; 50 leaves room for damped
/// steps far from home, and bounds the time spent on lengths no pose reaches.
pub const FORWARD_MAX_ITERATIONS: usize = 50;

/// Default residual tolerance of forward kinematics, relative to the larger of the longest leg
/// and the mechanism's size: 1e-14 is about 50 rounding units of a coordinate, so the pose it gives is within about 1e-14 m and
/// 1e-14 rad of the exact one (the leg lengths' own round-off is a few units).
pub const FORWARD_TOLERANCE_REL: f64 = 1e-14;

/// A Jacobian whose scaled reciprocal condition number falls below this is singular: the legs
/// no longer fix the platform (1e-12 leaves four digits above double-precision round-off).
pub const SINGULAR_RCOND: f64 = 1e-12;

/// Most halvings of one Newton step before the iteration is declared stalled (2⁻³⁰ ≈ 1e-9).
const MAX_HALVINGS: usize = 30;

/// Why a kinematic problem has no answer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// The pose puts a leg's two ends on top of each other.
    #[error("pose is unreachable: {0}")]
    Degenerate(GeometryError),
    /// The Jacobian is singular: a singular configuration.
    #[error(
        "singular configuration: the leg Jacobian's reciprocal condition number is {rcond:.3e} (below {SINGULAR_RCOND:e})"
    )]
    Singular {
        /// The scaled Jacobian's smallest over largest singular value.
        rcond: f64,
    },
    /// Newton's method did not reach the tolerance.
    #[error(
        "forward kinematics did not converge after {iterations} iteration(s): largest leg length residual {residual_m:.3e} m (tolerance {tolerance_m:.3e} m){}",
        if *stalled { "; no step reduces it (the lengths may be unreachable)" } else { "" }
    )]
    NotConverged {
        /// Iterations made.
        iterations: usize,
        /// `max|lᵢ(q) - lᵢ*|` at the last iterate (m).
        residual_m: f64,
        /// The tolerance (m).
        tolerance_m: f64,
        /// Whether it stopped because no step reduced the residual.
        stalled: bool,
    },
}

impl From<GeometryError> for KinematicsError {
    fn from(e: GeometryError) -> Self {
        Self::Degenerate(e)
    }
}

/// A platform pose: the reference point's displacement and a rotation about it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Displacement `t` of the reference point (m, `{P}` axes).
    pub translation_m: Vec3,
    /// The rotation `R` about the reference point.
    pub rotation: UnitQuaternion<f64>,
}

impl Default for Pose {
    fn default() -> Self {
        Self::home()
    }
}

impl Pose {
    /// The home pose (equilibrium): no translation, no rotation.
    pub fn home() -> Self {
        Self {
            translation_m: Vec3::zeros(),
            rotation: UnitQuaternion::identity(),
        }
    }

    /// A pose from a translation (m) and a rotation vector (rad).
    pub fn new(translation_m: Vec3, rotation_vector_rad: Vec3) -> Self {
        Self {
            translation_m,
            rotation: exp_rotation(&rotation_vector_rad),
        }
    }

    /// The rotation vector `φ` (rad), `|φ| ≤ π`.
    pub fn rotation_vector_rad(&self) -> Vec3 {
        log_rotation(&self.rotation)
    }

    /// The rotation matrix `R` (maps `{P'}` axes to `{P}` axes).
    pub fn rotation_matrix(&self) -> Mat3 {
        self.rotation.to_rotation_matrix().into_inner()
    }

    /// `[t; φ]` (m, rad).
    pub fn coordinates(&self) -> Vec6 {
        let p = self.rotation_vector_rad();
        let t = self.translation_m;
        Vec6::new(t.x, t.y, t.z, p.x, p.y, p.z)
    }

    /// Where the material point at `p` (`{P}` at equilibrium) is at this pose, about the
    /// reference point `reference_m` (m, `{P}`).
    pub fn transform_point(&self, p: &Vec3, reference_m: &Vec3) -> Vec3 {
        p + self.translation_m + (self.rotation_matrix() - Mat3::identity()) * (p - reference_m)
    }

    /// The same pose displaced by a small twist `[δ; θ]` at the displaced reference point, in
    /// `{P'}` axes: `t ← t + R δ`, `R ← R exp([θ]×)`.
    pub fn displaced(&self, twist: &Vec6) -> Self {
        let delta = Vec3::new(twist[0], twist[1], twist[2]);
        let theta = Vec3::new(twist[3], twist[4], twist[5]);
        Self {
            translation_m: self.translation_m + self.rotation * delta,
            rotation: self.rotation * exp_rotation(&theta),
        }
    }
}

/// `exp([φ]×)` as a unit quaternion `[cos(|φ|/2); sin(|φ|/2) φ/|φ|]`, exact at `φ = 0`.
pub fn exp_rotation(phi: &Vec3) -> UnitQuaternion<f64> {
    let angle = phi.norm();
    // sin(a/2)/a, by its Taylor series below 1e-4 rad where the quotient loses digits
    // (the next term, a⁴/3840, is below 1e-19).
    let half_sinc = if angle < 1e-4 {
        0.5 - angle * angle / 48.0
    } else {
        (angle / 2.0).sin() / angle
    };
    let v = phi * half_sinc;
    UnitQuaternion::new_unchecked(Quaternion::new((angle / 2.0).cos(), v.x, v.y, v.z))
}

/// The rotation vector of a unit quaternion, `|φ| ≤ π` (see the module doc).
pub fn log_rotation(q: &UnitQuaternion<f64>) -> Vec3 {
    let (mut w, mut v) = (q.w, q.imag());
    if w < 0.0 {
        w = -w;
        v = -v;
    }
    let n = v.norm();
    if n == 0.0 {
        return Vec3::zeros();
    }
    v * (2.0 * n.atan2(w) / n)
}

/// The hexapod's legs at a pose, in the displaced platform frame `{P'}` (see the module doc).
pub fn posed_geometry(
    home: &Geometry,
    reference_m: &Vec3,
    pose: &Pose,
) -> Result<Geometry, KinematicsError> {
    let t = pose.translation_m;
    let rt_minus_i = pose.rotation_matrix().transpose() - Mat3::identity();
    let base = home
        .base_points()
        .map(|b| b - t + rt_minus_i * (b - reference_m - t));
    Ok(Geometry::try_from_points(base, home.platform_points())?)
}

/// Inverse kinematics: the six leg lengths (m) at a pose.
pub fn inverse(
    home: &Geometry,
    reference_m: &Vec3,
    pose: &Pose,
) -> Result<[f64; LEG_COUNT], KinematicsError> {
    Ok(posed_geometry(home, reference_m, pose)?
        .legs()
        .map(|l| l.length_m))
}

/// The leg Jacobian of a posed geometry (rows `Jᵢ`, at `reference_m`, in `{P'}` axes).
pub fn jacobian(posed: &Geometry, reference_m: &Vec3) -> Mat6 {
    let mut j = Mat6::zeros();
    for (i, leg) in posed.legs().iter().enumerate() {
        j.set_row(i, &jacobian_row(leg, reference_m).transpose());
    }
    j
}

/// The reciprocal condition number of `J S`, `S = diag(1, 1, 1, L, L, L)`, so that rotations
/// weigh like translations over the length scale `L` (m).
pub fn scaled_rcond(j: &Mat6, length_scale_m: f64) -> f64 {
    let l = if length_scale_m > 0.0 {
        length_scale_m
    } else {
        1.0
    };
    let s = Vec6::new(1.0, 1.0, 1.0, 1.0 / l, 1.0 / l, 1.0 / l);
    let scaled = Mat6::from_fn(|r, c| j[(r, c)] * s[c]);
    let sv = SVD::new(scaled, false, false).singular_values;
    let max = sv.max();
    if max > 0.0 && max.is_finite() {
        sv.min() / max
    } else {
        0.0
    }
}

/// Options of [`forward`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForwardOptions {
    /// Where Newton's method starts.
    pub start: Pose,
    /// Iteration cap.
    pub max_iterations: usize,
    /// Residual tolerance relative to the larger of the longest target length and the
    /// mechanism's size ([`Geometry::length_scale_m`]).
    pub tolerance_rel: f64,
}

impl Default for ForwardOptions {
    fn default() -> Self {
        Self {
            start: Pose::home(),
            max_iterations: FORWARD_MAX_ITERATIONS,
            tolerance_rel: FORWARD_TOLERANCE_REL,
        }
    }
}

/// A forward-kinematics solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForwardSolution {
    /// The pose.
    pub pose: Pose,
    /// Newton iterations made (0 when the start already solves it).
    pub iterations: usize,
    /// `max|lᵢ(q) - lᵢ*|` at the solution (m).
    pub residual_m: f64,
}

/// Forward kinematics: the pose whose leg lengths are `lengths_m` (see the module doc).
pub fn forward(
    home: &Geometry,
    reference_m: &Vec3,
    lengths_m: &[f64; LEG_COUNT],
    options: &ForwardOptions,
) -> Result<ForwardSolution, KinematicsError> {
    // Lengths are differences of coordinates: their round-off scales with the larger of the
    // legs and the mechanism.
    let length_scale = home.length_scale_m(reference_m);
    let scale = lengths_m.iter().fold(length_scale, |a, l| a.max(l.abs()));
    let tolerance_m = options.tolerance_rel * scale;
    let residual = |pose: &Pose| -> Result<(Geometry, Vec6, f64), KinematicsError> {
        let g = posed_geometry(home, reference_m, pose)?;
        let r = Vec6::from_fn(|i, _| g.legs()[i].length_m - lengths_m[i]);
        let max = r.amax();
        Ok((g, r, max))
    };
    let mut pose = options.start;
    let (mut geometry, mut r, mut max) = residual(&pose)?;
    let mut iterations = 0;
    loop {
        if max <= tolerance_m {
            return Ok(ForwardSolution {
                pose,
                iterations,
                residual_m: max,
            });
        }
        if iterations >= options.max_iterations {
            return Err(KinematicsError::NotConverged {
                iterations,
                residual_m: max,
                tolerance_m,
                stalled: false,
            });
        }
        let j = jacobian(&geometry, reference_m);
        let rcond = scaled_rcond(&j, length_scale);
        if rcond < SINGULAR_RCOND {
            return Err(KinematicsError::Singular { rcond });
        }
        let step = j
            .lu()
            .solve(&(-r))
            .ok_or(KinematicsError::Singular { rcond: 0.0 })?;
        iterations += 1;
        let mut factor = 1.0;
        let mut accepted = None;
        for _ in 0..=MAX_HALVINGS {
            let trial = pose.displaced(&(step * factor));
            // A trial that makes a leg degenerate is no improvement: halve the step.
            if let Ok((g, r_trial, max_trial)) = residual(&trial)
                && max_trial < max
            {
                accepted = Some((trial, g, r_trial, max_trial));
                break;
            }
            factor *= 0.5;
        }
        let Some((p, g, r_new, max_new)) = accepted else {
            return Err(KinematicsError::NotConverged {
                iterations,
                residual_m: max,
                tolerance_m,
                stalled: true,
            });
        };
        (pose, geometry, r, max) = (p, g, r_new, max_new);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;
    use approx::assert_relative_eq;

    #[test]
    fn exp_and_log_are_inverse_and_match_nalgebra() {
        for phi in [
            Vec3::new(0.3, -0.2, 0.1),
            Vec3::new(1e-9, 2e-9, -3e-9),
            Vec3::new(0.0, 0.0, 3.0),
        ] {
            let q = exp_rotation(&phi);
            assert_relative_eq!(log_rotation(&q), phi, max_relative = 1e-14);
            let reference = nalgebra::Rotation3::new(phi);
            assert_relative_eq!(
                q.to_rotation_matrix().matrix(),
                reference.matrix(),
                epsilon = 1e-15
            );
        }
        assert_eq!(exp_rotation(&Vec3::zeros()), UnitQuaternion::identity());
    }

    #[test]
    fn the_home_pose_keeps_every_bit_of_the_geometry() {
        let m = Model::athena();
        let g = posed_geometry(&m.geometry, &Vec3::new(0.1, 0.2, -0.3), &Pose::home()).unwrap();
        assert_eq!(g.legs(), m.geometry.legs());
    }

    #[test]
    fn a_pure_z_translation_lengthens_every_leg_by_the_closed_form() {
        let m = Model::athena();
        let (_, d) = *m.geometry.six_three().unwrap();
        let dz = 0.01;
        let l = inverse(
            &m.geometry,
            &m.reference_m,
            &Pose::new(Vec3::new(0.0, 0.0, dz), Vec3::zeros()),
        )
        .unwrap();
        let horizontal2 = 0.685_f64.powi(2) - d.height_m.powi(2);
        let expected = (horizontal2 + (d.height_m + dz).powi(2)).sqrt();
        for li in l {
            assert_relative_eq!(li, expected, max_relative = 1e-14);
        }
    }

    #[test]
    fn forward_finds_a_translated_pose() {
        let m = Model::athena();
        let pose = Pose::new(Vec3::new(0.01, -0.005, 0.02), Vec3::new(0.01, 0.02, -0.03));
        let l = inverse(&m.geometry, &m.reference_m, &pose).unwrap();
        let s = forward(&m.geometry, &m.reference_m, &l, &ForwardOptions::default()).unwrap();
        assert!(s.iterations > 1 && s.iterations < 10, "{}", s.iterations);
        assert_relative_eq!(s.pose.translation_m, pose.translation_m, epsilon = 1e-13);
        assert_relative_eq!(
            s.pose.rotation_vector_rad(),
            pose.rotation_vector_rad(),
            epsilon = 1e-13
        );
    }

    #[test]
    fn unreachable_lengths_fail_with_a_count() {
        let m = Model::athena();
        let e = forward(
            &m.geometry,
            &m.reference_m,
            &[0.1; 6],
            &ForwardOptions::default(),
        )
        .unwrap_err();
        assert!(
            matches!(
                e,
                KinematicsError::NotConverged { .. } | KinematicsError::Singular { .. }
            ),
            "{e}"
        );
    }
}
