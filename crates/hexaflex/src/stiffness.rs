//! The hexapod's 6x6 Cartesian stiffness: aggregation of the legs' stiffness at one reference
//! point (the paper's Eqs. 25-27, corrected) and the check that it restrains every motion.
//!
//! # Convention
//!
//! `w = K x`, with `x = [δ; θ]` the platform's twist at the reference point `o` and `w = [f;
//! τ]` the external wrench at `o`, both in `{P}` axes, DOF order `[x, y, z, rx, ry, rz]`, SI
//! units (N/m, N/rad, N m/m, N m/rad). With axial legs
//!
//! ```text
//! K = Σᵢ kᵢ Jᵢᵀ Jᵢ,      Jᵢ = [uᵢᵀ, (rᵢ × uᵢ)ᵀ],      rᵢ = pᵢ - o
//! ```
//!
//! `uᵢ` from base point to platform point; the sum runs over the six legs (Eq. 27 prints
//! `i = 0`; `PAPER-NOTES.md` item 4). For the paper's case this reproduces every magnitude of
//! Eq. 28; the two coupling pairs have the opposite sign, because Eq. 28 is the same hexapod
//! seen with `z` pointing from the platform towards the base (item 3 of the notes).
//!
//! # Singularity
//!
//! `K` is positive semi-definite by construction. It is singular when the legs leave a motion
//! unrestrained (six parallel legs leave `x`, `y` and `rz` free). The check compares the
//! eigenvalues of the scaled matrix `S K S`, `S = diag(1, 1, 1, 1/L, 1/L, 1/L)` with `L` the
//! mechanism's length scale, so that translations and rotations weigh alike.

use nalgebra::{DMatrix, SymmetricEigen};

use crate::dof::DOF_NAMES;
use crate::geometry::{Geometry, LEG_COUNT};
use crate::leg::axial_stiffness_at;
use crate::math::{Mat6, Vec3, Vec6};
use crate::modes::aligned_basis;

/// Eigenvalues of the scaled stiffness below this fraction of the largest mean a motion the
/// legs do not restrain.
pub const SINGULAR_TOLERANCE: f64 = 1e-9;

/// Why a stiffness matrix cannot carry the platform.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StiffnessError {
    /// The legs leave some motions unrestrained.
    #[error("singular stiffness: the legs leave {} motion(s) unrestrained: {}", unrestrained.len(), unrestrained.join("; "))]
    Singular {
        /// Each unrestrained motion, described in DOF terms (e.g. `rz`, or `0.707 x + 0.707 ry`).
        unrestrained: Vec<String>,
    },
}

/// The hexapod's stiffness, with where and in which frame it is expressed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stiffness {
    /// `K` (SI units, DOF order `[x, y, z, rx, ry, rz]`).
    pub matrix: Mat6,
    /// The reference point `o` (m, platform frame `{P}` at equilibrium).
    pub reference_m: Vec3,
}

/// Aggregates axial legs (`k_axial[i]` in N/m) into `K` at `reference_m` by the paper's route:
/// leg frame, rotation into `{P}`, transport, sum (Eqs. 25-27).
pub fn hexapod_stiffness(
    geometry: &Geometry,
    k_axial_n_per_m: &[f64; LEG_COUNT],
    reference_m: &Vec3,
) -> Stiffness {
    let matrix = geometry
        .legs()
        .iter()
        .zip(k_axial_n_per_m)
        .map(|(leg, &k)| axial_stiffness_at(leg, k, reference_m))
        .sum();
    Stiffness {
        matrix,
        reference_m: *reference_m,
    }
}

/// Checks that `K` restrains every motion; `length_scale_m` weighs rotations against
/// translations (see the module doc).
pub fn check_restrains_all_motions(k: &Mat6, length_scale_m: f64) -> Result<(), StiffnessError> {
    let l = if length_scale_m > 0.0 {
        length_scale_m
    } else {
        1.0
    };
    let s = Vec6::new(1.0, 1.0, 1.0, 1.0 / l, 1.0 / l, 1.0 / l);
    let scaled = Mat6::from_fn(|i, j| s[i] * k[(i, j)] * s[j]);
    let scaled = (scaled + scaled.transpose()) * 0.5;
    let eigen = SymmetricEigen::new(scaled);
    let max = eigen
        .eigenvalues
        .iter()
        .fold(0.0_f64, |a, v| a.max(v.abs()));
    let null: Vec<usize> = (0..6)
        .filter(|&i| eigen.eigenvalues[i] <= SINGULAR_TOLERANCE * max)
        .collect();
    if null.is_empty() {
        return Ok(());
    }
    let basis = DMatrix::from_fn(6, null.len(), |r, c| eigen.eigenvectors[(r, null[c])]);
    let aligned = aligned_basis(&basis, &DMatrix::identity(6, 6));
    let unrestrained = aligned
        .column_iter()
        .map(|v| describe_motion(v.as_slice()))
        .collect();
    Err(StiffnessError::Singular { unrestrained })
}

/// Describes a (scaled) motion by its significant DOF components, e.g. `rz` or
/// `0.707 x + 0.707 ry`.
fn describe_motion(v: &[f64]) -> String {
    let max = v.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    let parts: Vec<(usize, f64)> = v
        .iter()
        .enumerate()
        .filter(|(_, x)| x.abs() > 1e-6 * max)
        .map(|(i, &x)| (i, x / max))
        .collect();
    if let [(i, _)] = parts.as_slice() {
        let name = DOF_NAMES[*i];
        return if *i < 3 {
            format!("translation along {name}")
        } else {
            format!("rotation about {}", &name[1..])
        };
    }
    parts
        .iter()
        .map(|(i, x)| format!("{x:+.3} {}", DOF_NAMES[*i]))
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn six_parallel_legs_leave_x_y_and_rz_free() {
        let base: [Vec3; 6] = std::array::from_fn(|i| {
            let a = (i as f64) * std::f64::consts::TAU / 6.0;
            Vec3::new(a.cos(), a.sin(), -1.0)
        });
        let platform = base.map(|b| b + Vec3::new(0.0, 0.0, 1.0));
        let geometry = Geometry::try_from_points(base, platform).unwrap();
        let k = hexapod_stiffness(&geometry, &[1e7; 6], &Vec3::zeros());
        let err = check_restrains_all_motions(&k.matrix, 1.0).unwrap_err();
        let StiffnessError::Singular { unrestrained } = err;
        assert_eq!(
            unrestrained,
            vec![
                "translation along x",
                "translation along y",
                "rotation about z"
            ]
        );
    }
}
