//! Modal effective masses: how much of the platform's mass (or inertia) along each DOF takes
//! part in each mode, the standard measure of a mode's "dominant DOFs".
//!
//! # Definition
//!
//! For mass-normalised mode shapes `Φ` (`Φᵀ M Φ = I`, see [`crate::modes`]) and the rigid-body
//! influence vector `e_r` of DOF `r` (a unit twist along DOF `r` at the reference point), the
//! participation factor of mode `j` in DOF `r` and its effective mass are
//!
//! ```text
//! Γ_jr = φ_jᵀ M e_r                (kg, kg m or kg m² ^ ½ by DOF)
//! m_jr = Γ_jr²                     (kg for translations, kg m² for rotations)
//! ```
//!
//! Because `Φ Φᵀ = M⁻¹`, `Σ_j m_jr = e_rᵀ M Φ Φᵀ M e_r = e_rᵀ M e_r = M_rr`: summed over all
//! modes the effective masses of a DOF give that DOF's total (rigid-body) mass. The *fraction*
//! `m_jr / M_rr` therefore sums to 1 over the modes, and reads as "mode `j` carries this share of
//! the `r`-direction mass" (Craig and Kurdila, *Fundamentals of Structural Dynamics*, 2nd ed.,
//! §10.5; the same table NASTRAN prints as `MEFFMASS`).
//!
//! The DOF order is the system's (`[x, y, z, rx, ry, rz]` for the fixed-base hexapod); masses
//! are in kg (translations) and kg m² (rotations), at the point where `M` is expressed.

use nalgebra::DMatrix;

use crate::modes::Modes;

/// The modal effective masses of a system, mode by mode and DOF by DOF.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalMass {
    /// `m_jr` (kg or kg m²): row `j` is the mode, column `r` the DOF.
    effective: DMatrix<f64>,
    /// `M_rr`, each DOF's total mass (kg or kg m²).
    total: Vec<f64>,
}

impl ModalMass {
    /// The effective masses of `modes` (mass-normalised, as [`Modes`] guarantees) for the mass
    /// matrix `mass` they were computed with.
    ///
    /// # Panics
    ///
    /// If `mass` is not square of the size of `modes` (a programming error).
    pub fn new(modes: &Modes, mass: &DMatrix<f64>) -> Self {
        let n = modes.len();
        assert_eq!(mass.shape(), (n, n), "mass matrix must match the modes");
        // Γ = Φᵀ M: row j, column r is φ_jᵀ M e_r.
        let gamma = modes.shapes().transpose() * mass;
        Self {
            effective: gamma.map(|g| g * g),
            total: (0..n).map(|r| mass[(r, r)]).collect(),
        }
    }

    /// The number of modes (and DOFs).
    pub fn len(&self) -> usize {
        self.total.len()
    }

    /// Whether there are no modes.
    pub fn is_empty(&self) -> bool {
        self.total.is_empty()
    }

    /// The effective mass `m_jr` of mode `j` along DOF `r` (kg or kg m²).
    pub fn effective_mass(&self, mode: usize, dof: usize) -> f64 {
        self.effective[(mode, dof)]
    }

    /// DOF `r`'s total mass `M_rr` (kg or kg m²), the sum of its effective masses.
    pub fn total_mass(&self, dof: usize) -> f64 {
        self.total[dof]
    }

    /// The fraction `m_jr / M_rr` of DOF `r`'s mass carried by mode `j` (0 to 1; 0 for a DOF
    /// without mass).
    pub fn fraction(&self, mode: usize, dof: usize) -> f64 {
        let total = self.total[dof];
        if total > 0.0 {
            self.effective[(mode, dof)] / total
        } else {
            0.0
        }
    }

    /// The fractions as rows of modes, columns of DOFs.
    pub fn fractions(&self) -> Vec<Vec<f64>> {
        (0..self.len())
            .map(|j| (0..self.len()).map(|r| self.fraction(j, r)).collect())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Model;
    use crate::math::to_dynamic;
    use approx::assert_relative_eq;

    #[test]
    fn uncoupled_dofs_put_all_their_mass_in_one_mode() {
        let k = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![9.0, 4.0]));
        let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![2.0, 3.0]));
        let modes = Modes::try_new(&k, &m).unwrap();
        let mm = ModalMass::new(&modes, &m);
        // λ = 4/3 (DOF 1) then 9/2 (DOF 0).
        assert_relative_eq!(mm.effective_mass(0, 1), 3.0, epsilon = 1e-12);
        assert_relative_eq!(mm.effective_mass(1, 0), 2.0, epsilon = 1e-12);
        assert_relative_eq!(mm.fraction(0, 0), 0.0, epsilon = 1e-12);
    }

    #[test]
    fn two_coupled_masses_split_by_the_closed_form() {
        // Two unit masses, springs k from the wall to mass 1 and between the masses: the modes
        // are (1, φ) and (1, -1/φ) with φ the golden ratio; mass 1's fractions are
        // 1 / (1 + φ²) and φ² / (1 + φ²) of the first and second mode, in some order.
        let k = DMatrix::from_row_slice(2, 2, &[2.0, -1.0, -1.0, 1.0]);
        let m = DMatrix::identity(2, 2);
        let modes = Modes::try_new(&k, &m).unwrap();
        let mm = ModalMass::new(&modes, &m);
        let phi: f64 = (1.0 + 5f64.sqrt()) / 2.0;
        // Lowest mode: shape (1, φ) normalised; mass 1's share 1 / (1 + φ²).
        assert_relative_eq!(mm.fraction(0, 0), 1.0 / (1.0 + phi * phi), epsilon = 1e-12);
        assert_relative_eq!(
            mm.fraction(0, 1),
            phi * phi / (1.0 + phi * phi),
            epsilon = 1e-12
        );
    }

    #[test]
    fn each_dof_fractions_sum_to_one_over_the_modes() {
        // The paper's case with the centre of mass moved off the reference point, so M is
        // full and every mode mixes several DOFs.
        let mut model = Model::athena();
        model.platform.center_of_mass_m = crate::math::Vec3::new(0.05, -0.03, 0.12);
        let m = to_dynamic(&model.mass_matrix());
        let k = to_dynamic(&model.stiffness().matrix);
        let modes = Modes::try_new(&k, &m).unwrap();
        let mm = ModalMass::new(&modes, &m);
        for r in 0..6 {
            let sum: f64 = (0..6).map(|j| mm.fraction(j, r)).sum();
            assert_relative_eq!(sum, 1.0, epsilon = 1e-12);
            let mass_sum: f64 = (0..6).map(|j| mm.effective_mass(j, r)).sum();
            assert_relative_eq!(mass_sum, m[(r, r)], max_relative = 1e-12);
        }
    }

    #[test]
    fn the_papers_torsion_mode_is_pure_rz() {
        let model = Model::athena();
        let m = to_dynamic(&model.mass_matrix());
        let modes = Modes::try_new(&to_dynamic(&model.stiffness().matrix), &m).unwrap();
        let mm = ModalMass::new(&modes, &m);
        // Mode 3 (193 Hz) is the rz torsion, mode 4 (352 Hz) the z bounce.
        assert_relative_eq!(mm.fraction(2, 5), 1.0, epsilon = 1e-12);
        assert_relative_eq!(mm.fraction(3, 2), 1.0, epsilon = 1e-12);
    }
}
