//! The platform's rigid-body inertia and its 6x6 mass matrix at the reference point (the
//! paper's Eq. 8, generalised to a centre of mass away from the reference point).
//!
//! # Model
//!
//! A rigid body of mass `m` (kg), inertia tensor `I_c` (kg m², about its centre of mass, in
//! `{P}` axes) and centre of mass `c` (m, `{P}`). For the twist `x_o = [δ; θ]` at the reference
//! point `o`, the centre of mass moves by `T(c - o) x_o`, so the kinetic energy
//! `½ ẋ_cᵀ diag(m I, I_c) ẋ_c` gives
//!
//! ```text
//! M_o = T(r)ᵀ diag(m I, I_c) T(r) = [ m I       -m [r]×          ]     r = c - o
//!                                   [ m [r]×    I_c - m [r]× [r]× ]
//! ```
//!
//! It is block-diagonal only when `c = o`, as the paper assumes (`PAPER-NOTES.md` item 7).
//!
//! # Physical admissibility
//!
//! `I_c` must be symmetric positive definite, and its principal moments must satisfy the
//! triangle inequality `I_a ≤ I_b + I_c` (a mass distribution has `I_a + I_b - I_c = 2∫z² dm ≥
//! 0`). The paper's `diag(5.62, 5.62, 11.25)` breaks it by 0.01 kg m² (a thin disc's 5.625
//! rounded down, item 6): violations up to [`TRIANGLE_TOLERANCE`] are accepted with a warning.

use nalgebra::SymmetricEigen;

use crate::math::{Mat3, Mat6, Vec3, transport_matrix};

/// Largest accepted relative violation of the triangle inequality, `(I_a - I_b - I_c) / (I_b +
/// I_c)`: 1%, enough for rounded data such as the paper's, far below a physical error.
pub const TRIANGLE_TOLERANCE: f64 = 0.01;

/// Relative asymmetry `max|I - Iᵀ| / max|I|` tolerated in an inertia tensor (round-off of
/// values printed to about 12 digits).
pub const SYMMETRY_TOLERANCE: f64 = 1e-9;

/// Why an inertia tensor is not physical.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InertiaError {
    /// `I ≠ Iᵀ` beyond round-off.
    #[error("inertia tensor is not symmetric (relative asymmetry {asymmetry:.3e})")]
    NotSymmetric {
        /// `max|I - Iᵀ| / max|I|`.
        asymmetry: f64,
    },
    /// A principal moment is zero or negative.
    #[error(
        "inertia tensor is not positive definite (smallest principal moment {min_moment_kg_m2} kg m^2)"
    )]
    NotPositiveDefinite {
        /// The smallest eigenvalue (kg m²).
        min_moment_kg_m2: f64,
    },
    /// The largest principal moment exceeds the sum of the other two by more than the tolerance.
    #[error(
        "inertia tensor violates the triangle inequality of principal moments: {largest_kg_m2} > {others_sum_kg_m2} kg m^2 by {:.2}% (more than {:.0}% allowed)",
        100.0 * excess_rel,
        100.0 * TRIANGLE_TOLERANCE
    )]
    TriangleInequality {
        /// The largest principal moment (kg m²).
        largest_kg_m2: f64,
        /// The sum of the other two (kg m²).
        others_sum_kg_m2: f64,
        /// `(largest - others) / others`.
        excess_rel: f64,
    },
}

/// The outcome of checking an inertia tensor that passed: possibly with a warning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleWarning {
    /// The largest principal moment (kg m²).
    pub largest_kg_m2: f64,
    /// The sum of the other two (kg m²).
    pub others_sum_kg_m2: f64,
}

impl std::fmt::Display for TriangleWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "inertia tensor breaks the triangle inequality of principal moments by {:.3} kg m^2 ({} > {}); accepted as rounding (within {:.0}%)",
            self.largest_kg_m2 - self.others_sum_kg_m2,
            self.largest_kg_m2,
            self.others_sum_kg_m2,
            100.0 * TRIANGLE_TOLERANCE
        )
    }
}

/// Checks an inertia tensor: symmetric, positive definite, triangle inequality (within
/// [`TRIANGLE_TOLERANCE`], with a warning).
pub fn check_inertia(inertia: &Mat3) -> Result<Option<TriangleWarning>, InertiaError> {
    let scale = inertia.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let asymmetry = if scale > 0.0 {
        (inertia - inertia.transpose())
            .iter()
            .fold(0.0_f64, |a, v| a.max(v.abs()))
            / scale
    } else {
        0.0
    };
    if asymmetry > SYMMETRY_TOLERANCE {
        return Err(InertiaError::NotSymmetric { asymmetry });
    }
    let sym = (inertia + inertia.transpose()) * 0.5;
    let mut moments: Vec<f64> = SymmetricEigen::new(sym)
        .eigenvalues
        .iter()
        .copied()
        .collect();
    moments.sort_by(f64::total_cmp);
    if moments[0].partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return Err(InertiaError::NotPositiveDefinite {
            min_moment_kg_m2: moments[0],
        });
    }
    let largest = moments[2];
    let others = moments[0] + moments[1];
    let excess_rel = (largest - others) / others;
    // Round-off on a tensor that meets the inequality exactly (a thin disc) is no violation.
    if excess_rel <= 1e-12 {
        Ok(None)
    } else if excess_rel <= TRIANGLE_TOLERANCE {
        Ok(Some(TriangleWarning {
            largest_kg_m2: largest,
            others_sum_kg_m2: others,
        }))
    } else {
        Err(InertiaError::TriangleInequality {
            largest_kg_m2: largest,
            others_sum_kg_m2: others,
            excess_rel,
        })
    }
}

/// A rigid body's inertia properties, already checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    /// Mass `m` (kg).
    pub mass_kg: f64,
    /// Inertia tensor `I_c` about the centre of mass, in `{P}` axes (kg m²).
    pub inertia_kg_m2: Mat3,
    /// Centre of mass `c` (m, `{P}`).
    pub center_of_mass_m: Vec3,
}

impl RigidBody {
    /// The 6x6 mass matrix at the centre of mass: `diag(m I, I_c)`.
    pub fn mass_matrix_at_center_of_mass(&self) -> Mat6 {
        let mut m = Mat6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Mat3::identity() * self.mass_kg));
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&self.inertia_kg_m2);
        m
    }

    /// The 6x6 mass matrix for the twist at `reference_m` (see the module doc).
    pub fn mass_matrix_at(&self, reference_m: &Vec3) -> Mat6 {
        transport_matrix(
            &self.mass_matrix_at_center_of_mass(),
            &(self.center_of_mass_m - reference_m),
        )
    }
}

/// A rigid body's inertia in its own frame (a strut body's: [`crate::leg::StrutBody`]); its
/// motion terms are the multibody model's ([`crate::multibody::body`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyInertia {
    /// Mass `m` (kg).
    pub mass_kg: f64,
    /// Inertia tensor about the centre of mass, in body axes (kg m²).
    pub inertia_kg_m2: Mat3,
    /// Centre of mass from the body frame's origin, in body axes (m).
    pub center_of_mass_m: Vec3,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::skew;
    use approx::assert_relative_eq;

    #[test]
    fn the_papers_inertia_is_accepted_with_a_warning() {
        let w = check_inertia(&Mat3::from_diagonal(&Vec3::new(5.62, 5.62, 11.25))).unwrap();
        let w = w.expect("a warning");
        assert_relative_eq!(w.largest_kg_m2 - w.others_sum_kg_m2, 0.01, epsilon = 1e-12);
    }

    #[test]
    fn a_thin_disc_needs_no_warning() {
        assert_eq!(
            check_inertia(&Mat3::from_diagonal(&Vec3::new(5.625, 5.625, 11.25))),
            Ok(None)
        );
    }

    #[test]
    fn clearly_unphysical_inertia_is_rejected() {
        let e = check_inertia(&Mat3::from_diagonal(&Vec3::new(1.0, 1.0, 3.0))).unwrap_err();
        assert!(matches!(e, InertiaError::TriangleInequality { .. }));
        let e = check_inertia(&Mat3::from_diagonal(&Vec3::new(1.0, -1.0, 1.0))).unwrap_err();
        assert!(matches!(e, InertiaError::NotPositiveDefinite { .. }));
        let mut a = Mat3::identity();
        a[(0, 1)] = 0.1;
        assert!(matches!(
            check_inertia(&a),
            Err(InertiaError::NotSymmetric { .. })
        ));
    }

    #[test]
    fn offset_mass_matrix_is_the_parallel_axis_theorem() {
        let body = RigidBody {
            mass_kg: 3.0,
            inertia_kg_m2: Mat3::new(2.0, 0.1, 0.0, 0.1, 1.5, -0.2, 0.0, -0.2, 1.8),
            center_of_mass_m: Vec3::new(0.1, -0.3, 0.25),
        };
        let m = body.mass_matrix_at(&Vec3::zeros());
        let r = body.center_of_mass_m;
        let steiner = body.inertia_kg_m2
            + body.mass_kg * (r.norm_squared() * Mat3::identity() - r * r.transpose());
        assert_relative_eq!(
            m.fixed_view::<3, 3>(3, 3).into_owned(),
            steiner,
            epsilon = 1e-13
        );
        assert_relative_eq!(
            m.fixed_view::<3, 3>(3, 0).into_owned(),
            body.mass_kg * skew(&r),
            epsilon = 1e-13
        );
    }
}
