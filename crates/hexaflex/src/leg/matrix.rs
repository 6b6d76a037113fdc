//! A leg's whole 6x6 stiffness given directly (from a test, another tool, or the leg's
//! finite-element modal summary) at a stated point of the leg, and its transport to the
//! platform point (the paper's Eq. 24, corrected).
//!
//! # Convention
//!
//! The matrix `K_h|L` relates the twist and the wrench of the leg's platform end at the point
//! `h`, in the leg frame `{L}` (`z_L` from the base point to the platform point, `y_L ∝ e_z ×
//! z_L`, see [`crate::geometry`]), DOF order `[x, y, z, rx, ry, rz]`, SI units. The point `h`
//! is given in leg axes relative to the platform point (so the base point is at `[0, 0, -l]`).
//! At the platform point:
//!
//! ```text
//! K_p|L = T(r_ph)ᵀ K_h|L T(r_ph),     r_ph = h - p
//! ```
//!
//! with the transport `T(r) = [[I, -[r]×], [0, I]]` of [`crate::math::transport`] (Eq. 23 as
//! printed has the off-diagonal block in the wrong place, `PAPER-NOTES.md` item 3).
//!
//! A stiffness matrix must be symmetric (a conservative spring) and positive semi-definite (it
//! stores energy for every motion); both are checked.

use nalgebra::SymmetricEigen;

use crate::math::{Mat6, Vec3, max_abs, transport_matrix};

/// Relative asymmetry `max|K - Kᵀ| / max|K|` tolerated (values printed to about 12 digits).
pub const SYMMETRY_TOLERANCE: f64 = 1e-9;

/// Eigenvalues down to `-PSD_TOLERANCE · max|λ|` count as zero (round-off of a singular matrix,
/// such as an axial-only leg's).
pub const PSD_TOLERANCE: f64 = 1e-12;

/// Why a matrix is not a leg stiffness.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LegMatrixError {
    /// `K ≠ Kᵀ` beyond round-off.
    #[error("leg stiffness matrix is not symmetric (relative asymmetry {asymmetry:.3e})")]
    NotSymmetric {
        /// `max|K - Kᵀ| / max|K|`.
        asymmetry: f64,
    },
    /// `K` has a clearly negative eigenvalue.
    #[error("leg stiffness matrix is not positive semi-definite (eigenvalue {eigenvalue:.6e})")]
    NotPositiveSemiDefinite {
        /// The most negative eigenvalue (SI units of the scaled matrix, see the docs).
        eigenvalue: f64,
    },
    /// `K` is zero: the leg would carry nothing.
    #[error("leg stiffness matrix is zero")]
    Zero,
}

/// A leg's 6x6 stiffness, stored at the platform point in leg axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegMatrix {
    at_platform_point: Mat6,
    point_m: Vec3,
}

/// Checks that `k` is symmetric positive semi-definite; returns it symmetrised.
pub fn check_stiffness_matrix(k: &Mat6) -> Result<Mat6, LegMatrixError> {
    let scale = max_abs(k);
    if scale == 0.0 {
        return Err(LegMatrixError::Zero);
    }
    let asymmetry = max_abs(&(k - k.transpose())) / scale;
    if asymmetry > SYMMETRY_TOLERANCE {
        return Err(LegMatrixError::NotSymmetric { asymmetry });
    }
    let sym = (k + k.transpose()) * 0.5;
    let eigen = SymmetricEigen::new(sym);
    let max = eigen
        .eigenvalues
        .iter()
        .fold(0.0_f64, |a, v| a.max(v.abs()));
    let min = eigen.eigenvalues.min();
    if min < -PSD_TOLERANCE * max {
        return Err(LegMatrixError::NotPositiveSemiDefinite { eigenvalue: min });
    }
    Ok(sym)
}

impl LegMatrix {
    /// A leg matrix `K_h|L` known at the point `point_m` (leg axes, relative to the platform
    /// point), checked and transported to the platform point.
    pub fn try_new(k_h: &Mat6, point_m: Vec3) -> Result<Self, LegMatrixError> {
        let sym = check_stiffness_matrix(k_h)?;
        let k_p = transport_matrix(&sym, &point_m);
        Ok(Self {
            at_platform_point: (k_p + k_p.transpose()) * 0.5,
            point_m,
        })
    }

    /// `K_p|L`: the stiffness at the platform point, leg frame.
    pub fn at_platform_point(&self) -> &Mat6 {
        &self.at_platform_point
    }

    /// The point where the matrix was given (m, leg axes, relative to the platform point).
    pub fn point_m(&self) -> Vec3 {
        self.point_m
    }

    /// The axial term `K_p|L[z][z]` (N/m).
    pub fn axial_stiffness_n_per_m(&self) -> f64 {
        self.at_platform_point[(2, 2)]
    }
}

/// Which mode of a modal summary a leg's stiffness came from, and how much it retained.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ModalProvenance {
    /// The selected mode, numbered from 1 in file order.
    pub mode: usize,
    /// Its frequency (Hz).
    pub frequency_hz: f64,
    /// Its effective mass fraction along `z_L`.
    pub retained_fraction: f64,
    /// The sum of the `z_L` fractions of all axial modes in the file.
    pub axial_modes_fraction: f64,
    /// How many modes of the file are axial.
    pub axial_mode_count: usize,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Vec6, transport};
    use approx::assert_relative_eq;

    #[test]
    fn an_axial_matrix_on_the_leg_axis_is_the_same_at_the_platform_point() {
        let k = Mat6::from_diagonal(&Vec6::new(0.0, 0.0, 1e7, 0.0, 0.0, 0.0));
        let m = LegMatrix::try_new(&k, Vec3::new(0.0, 0.0, -0.3)).unwrap();
        assert_relative_eq!(*m.at_platform_point(), k, epsilon = 1e-6);
    }

    #[test]
    fn transport_keeps_the_energy_of_a_twist() {
        // A twist x_p at the platform point is x_h = T(r) x_p at h: the energies agree.
        let mut k = Mat6::from_diagonal(&Vec6::new(2e5, 3e5, 1e7, 40.0, 50.0, 60.0));
        k[(0, 4)] = 1e3;
        k[(4, 0)] = 1e3;
        let r = Vec3::new(0.01, -0.02, -0.4);
        let m = LegMatrix::try_new(&k, r).unwrap();
        let x_p = Vec6::new(1e-5, -2e-5, 3e-6, 1e-4, -2e-4, 5e-5);
        let x_h = transport(&r) * x_p;
        let e_h = x_h.dot(&(k * x_h));
        let e_p = x_p.dot(&(m.at_platform_point() * x_p));
        assert_relative_eq!(e_h, e_p, max_relative = 1e-12);
    }

    #[test]
    fn asymmetric_or_indefinite_matrices_are_refused() {
        let mut k = Mat6::identity();
        k[(0, 1)] = 0.5;
        assert!(matches!(
            check_stiffness_matrix(&k),
            Err(LegMatrixError::NotSymmetric { .. })
        ));
        let mut k = Mat6::identity();
        k[(3, 3)] = -0.1;
        assert!(matches!(
            check_stiffness_matrix(&k),
            Err(LegMatrixError::NotPositiveSemiDefinite { .. })
        ));
        assert_eq!(
            check_stiffness_matrix(&Mat6::zeros()),
            Err(LegMatrixError::Zero)
        );
    }
}
