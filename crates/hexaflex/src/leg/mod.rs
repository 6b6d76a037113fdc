//! One leg's Cartesian stiffness: its 6x6 matrix in the leg frame (the paper's Eq. 19), rotated
//! into the platform frame (Eq. 25) and transported to the reference point (corrected Eqs. 23,
//! 24 and 26).
//!
//! # Model
//!
//! A leg is an elastic element between its base and platform attachment points. Its stiffness
//! is written, as in Eq. 19, as a 6x6 matrix `K_L` in the leg frame `{L_i}` (`z_L` along the leg,
//! see [`crate::geometry`]) for the twist of its platform end, the base end held fixed. With
//! only the axial term (the paper's assumption, Section 3.3):
//!
//! ```text
//! K_L = diag(0, 0, k, 0, 0, 0),        k = E A / l   for a uniform beam leg   (N/m)
//! ```
//!
//! Seen from the platform's reference point `o` in `{P}`:
//!
//! ```text
//! K_i = T(r_i)ᵀ (R₆ K_L R₆ᵀ) T(r_i),   r_i = p_i - o,   R₆ = diag(R, R),  R = ᴾR_Lᵢ
//! ```
//!
//! which, for the axial term, equals `k_i J_iᵀ J_i` with `J_i = [u_iᵀ, (r_i × u_i)ᵀ]` (checked
//! by the tests). Eq. 23 as printed puts `-[r]×` in the lower-left block, which produces no
//! coupling at all for an axial leg; [`crate::math::transport`] uses the consistent form
//! (`PAPER-NOTES.md` item 3).
//!
//! # Beyond the axial term
//!
//! [`LegElastic`] says what else the leg's `K_L` holds:
//!
//! * [`LegElastic::AxialOnly`]: the paper's leg, an axial strut between spherical joints. This
//!   path is the core model's, bit for bit.
//! * [`LegElastic::Chain`]: base joint, strut and platform joint in series ([`chain`]): a rigid
//!   strut or a beam ([`beam`], Euler-Bernoulli or Timoshenko) between rigid, spherical or
//!   flexure joints ([`joint`]).
//! * [`LegElastic::Matrix`]: the whole leg's 6x6 given directly at a stated point of the leg, or
//!   built from the leg's finite-element modal summary ([`crate::input::modal_summary`], Eqs. 21-22, reduced once as the model is read), and
//!   transported to the platform point ([`matrix`], Eq. 24).
//!
//! Preload (geometric stiffness) and damping are not part of `K_L`: see [`crate::preload`] and
//! [`crate::damping`].

pub mod beam;
pub mod chain;
pub mod joint;
pub mod matrix;
pub mod strut_mass;

use nalgebra::Rotation3;

use crate::geometry::LegGeometry;
use crate::math::{Mat6, Vec3, Vec6, rotate_matrix, transport_matrix};

pub use chain::{ChainError, LegChain, Strut};
pub use matrix::{LegMatrix, ModalProvenance};
pub use strut_mass::{StrutBody, StrutMass};

/// How a leg's axial stiffness is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AxialStiffness {
    /// The axial stiffness itself (N/m).
    Direct {
        /// Axial stiffness `k` (N/m).
        stiffness_n_per_m: f64,
    },
    /// A uniform beam: `k = E A / l`, with `l` the leg's length between attachment points.
    Beam {
        /// Young's modulus `E` (Pa).
        youngs_modulus_pa: f64,
        /// Cross-section area `A` (m²).
        cross_section_m2: f64,
    },
}

impl AxialStiffness {
    /// The axial stiffness (N/m) of a leg of the given length (m).
    pub fn stiffness_n_per_m(&self, length_m: f64) -> f64 {
        match *self {
            Self::Direct { stiffness_n_per_m } => stiffness_n_per_m,
            Self::Beam {
                youngs_modulus_pa,
                cross_section_m2,
            } => youngs_modulus_pa * cross_section_m2 / length_m,
        }
    }
}

/// A leg's physical properties, independent of where it is mounted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegProperties {
    /// The axial stiffness model (for a [`LegElastic::Matrix`] leg, the matrix's axial term).
    pub axial: AxialStiffness,
    /// Axial damper coefficient `c` (N s/m), 0 for none.
    pub damping_n_s_per_m: f64,
    /// Axial preload `T` at equilibrium (N, tension positive), 0 for none.
    pub preload_n: f64,
    /// What the leg's stiffness holds beyond the axial term (default: nothing, the paper's
    /// leg).
    pub elastic: LegElastic,
    /// The leg's hysteretic loss factor `η` (0 for none), turned into modal damping by the
    /// modal strain energy method ([`crate::damping`]).
    pub loss_factor: f64,
    /// The strut's mass: its small-motion mass matrix joins the platform's in `M`
    /// ([`crate::assembled`]); the paper's equivalent model takes the legs massless
    /// (`--massless-legs`).
    pub strut: StrutMass,
}

/// What a leg's 6x6 stiffness holds beyond its axial term (see the module doc).
// The variants are small fixed-size values (a 6x6 matrix at most): boxing them would cost
// `LegProperties` its `Copy`, which the model's `[LegProperties; 6]` relies on.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LegElastic {
    /// The paper's leg: an axial strut between spherical joints, `K_L = diag(0, 0, k, 0, 0, 0)`.
    AxialOnly,
    /// Base joint, strut and platform joint in series.
    Chain(LegChain),
    /// The whole leg's 6x6, given directly or from a modal summary.
    Matrix {
        /// The matrix, at the platform point in leg axes.
        matrix: LegMatrix,
        /// The modal summary's mode it came from, if any.
        modal: Option<ModalProvenance>,
    },
}

impl LegProperties {
    /// An undamped, unloaded leg with the given axial stiffness model.
    pub fn new(axial: AxialStiffness) -> Self {
        Self {
            axial,
            damping_n_s_per_m: 0.0,
            preload_n: 0.0,
            elastic: LegElastic::AxialOnly,
            loss_factor: 0.0,
            strut: StrutMass::Massless,
        }
    }

    /// The leg's 6x6 stiffness `K_L` at its platform point, leg frame, for a leg of length
    /// `length_m` (Eq. 19 with every term the leg has).
    pub fn leg_frame_stiffness(&self, length_m: f64) -> Mat6 {
        let k = self.axial.stiffness_n_per_m(length_m);
        match &self.elastic {
            LegElastic::AxialOnly => axial_leg_frame_stiffness(k),
            LegElastic::Chain(chain) => chain.stiffness_at_platform_point(k, length_m),
            LegElastic::Matrix { matrix, .. } => *matrix.at_platform_point(),
        }
    }

    /// The leg-frame stiffness split into `[axial, bending, joints]`, which sum to
    /// [`Self::leg_frame_stiffness`]: the axial term `diag(0, 0, k, 0, 0, 0)`; what the strut's
    /// bending, shear and torsion add (a beam's, or the non-axial part of a given matrix); and
    /// what the flexure joints add (the chain minus the same chain with its flexures freed).
    pub fn leg_frame_parts(&self, length_m: f64) -> [Mat6; 3] {
        let k = self.axial.stiffness_n_per_m(length_m);
        let axial = axial_leg_frame_stiffness(k);
        match &self.elastic {
            LegElastic::AxialOnly => [axial, Mat6::zeros(), Mat6::zeros()],
            LegElastic::Chain(chain) => {
                let full = chain.stiffness_at_platform_point(k, length_m);
                if !chain.base().has_flexure() && !chain.platform().has_flexure() {
                    return [axial, full - axial, Mat6::zeros()];
                }
                if *chain.strut() == Strut::Rigid {
                    // Freed of its flexures a rigid strut is the axial leg exactly (a rigid
                    // joint would leave it rigid, which `LegChain` refuses).
                    return [axial, Mat6::zeros(), full - axial];
                }
                let freed = chain
                    .without_flexures()
                    .stiffness_at_platform_point(k, length_m);
                [axial, freed - axial, full - freed]
            }
            LegElastic::Matrix { matrix, .. } => {
                let full = *matrix.at_platform_point();
                let axial = axial_leg_frame_stiffness(full[(2, 2)]);
                [axial, full - axial, Mat6::zeros()]
            }
        }
    }
}

/// The leg-frame stiffness of Eq. 19 with only the axial term: `diag(0, 0, k, 0, 0, 0)`.
pub fn axial_leg_frame_stiffness(k_axial_n_per_m: f64) -> Mat6 {
    Mat6::from_diagonal(&Vec6::new(0.0, 0.0, k_axial_n_per_m, 0.0, 0.0, 0.0))
}

/// Expresses a leg-frame matrix `K_L` (at the leg's platform point, in `{L_i}`) at the
/// reference point `reference_m` in `{P}`: Eq. 25, then the corrected Eq. 26.
pub fn leg_frame_to_platform(
    k_leg_frame: &Mat6,
    frame: &Rotation3<f64>,
    platform_point_m: &Vec3,
    reference_m: &Vec3,
) -> Mat6 {
    let k_at_leg_point = rotate_matrix(k_leg_frame, frame);
    transport_matrix(&k_at_leg_point, &(platform_point_m - reference_m))
}

/// The leg's Jacobian row `J_i = [u_iᵀ, (r_i × u_i)ᵀ]` at the reference point: the rate of
/// change of the leg length per unit platform twist.
pub fn jacobian_row(leg: &LegGeometry, reference_m: &Vec3) -> Vec6 {
    let r = leg.platform_point_m - reference_m;
    let m = r.cross(&leg.unit);
    Vec6::new(leg.unit.x, leg.unit.y, leg.unit.z, m.x, m.y, m.z)
}

/// One leg's axial stiffness seen at the reference point in `{P}`, by the paper's route
/// (leg frame, rotation, transport).
pub fn axial_stiffness_at(leg: &LegGeometry, k_axial_n_per_m: f64, reference_m: &Vec3) -> Mat6 {
    leg_frame_to_platform(
        &axial_leg_frame_stiffness(k_axial_n_per_m),
        &leg.frame(),
        &leg.platform_point_m,
        reference_m,
    )
}

/// One leg's full stiffness (Eq. 19 with every term) seen at the reference point in `{P}`.
/// For an [`LegElastic::AxialOnly`] leg this is [`axial_stiffness_at`], bit for bit.
pub fn stiffness_at(leg: &LegGeometry, props: &LegProperties, reference_m: &Vec3) -> Mat6 {
    match props.elastic {
        LegElastic::AxialOnly => axial_stiffness_at(
            leg,
            props.axial.stiffness_n_per_m(leg.length_m),
            reference_m,
        ),
        _ => leg_frame_to_platform(
            &props.leg_frame_stiffness(leg.length_m),
            &leg.frame(),
            &leg.platform_point_m,
            reference_m,
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn beam_stiffness_is_ea_over_l() {
        let beam = AxialStiffness::Beam {
            youngs_modulus_pa: 70e9,
            cross_section_m2: 1e-4,
        };
        assert_relative_eq!(
            beam.stiffness_n_per_m(0.685),
            1.021898e7,
            max_relative = 1e-6
        );
    }

    #[test]
    fn rotate_and_transport_equals_k_jt_j() {
        let leg =
            LegGeometry::try_new(Vec3::new(1.1, -0.4, -0.6), Vec3::new(0.7, 0.2, 0.05)).unwrap();
        let reference = Vec3::new(0.1, -0.05, 0.2);
        let k = 3.3e6;
        let j = jacobian_row(&leg, &reference);
        let expected = k * j * j.transpose();
        let got = axial_stiffness_at(&leg, k, &reference);
        assert_relative_eq!(got, expected, epsilon = 1e-9 * k);
    }
}
