//! A uniform straight beam as a leg's strut: its 6x6 end stiffness (Euler-Bernoulli or
//! Timoshenko) in the leg frame, and its Euler buckling load.
//!
//! # Model
//!
//! The beam runs along `z_L` from the base point `A` to the platform point `B` (length `l`),
//! clamped at `A`. Its *cantilever compliance* `C_b` maps a wrench `[f; m]` applied at `B` to
//! the twist `[δ; θ]` of `B` (leg frame `{L}`, DOF order `[x, y, z, rx, ry, rz]`, SI units). For
//! a beam of Young's modulus `E`, shear modulus `G`, area `A`, second moments `I_x` (about
//! `x_L`), `I_y` (about `y_L`) and torsion constant `J`:
//!
//! ```text
//! δx/fx = l³/(3 E I_y) + l/(κ G A)     δx/my = θy/fx =  l²/(2 E I_y)     θy/my = l/(E I_y)
//! δy/fy = l³/(3 E I_x) + l/(κ G A)     δy/mx = θx/fy = -l²/(2 E I_x)     θx/mx = l/(E I_x)
//! δz/fz = l/(E A)                      θz/mz = l/(G J)
//! ```
//!
//! (Gere and Timoshenko, *Mechanics of Materials*, cantilever tables; the shear terms
//! `l/(κ G A)` are Timoshenko's and vanish for Euler-Bernoulli.) The signs follow from the
//! right-hand rule: a rotation `+θy` tilts `z_L` towards `+x_L`, a rotation `+θx` tilts it
//! towards `-y_L`. The clamped-clamped end stiffness is `K_b = C_b⁻¹`; in the `x`-`ry` plane it
//! is the textbook
//!
//! ```text
//! K = E I_y / (l³ (1 + Φ)) [ 12     -6 l          ]      Φ = 12 E I_y / (κ G A l²)
//!                          [ -6 l   (4 + Φ) l²    ]
//! ```
//!
//! (Przemieniecki, *Theory of Matrix Structural Analysis*, §5.6), which the tests check.
//! Other end conditions are made by joints in series with this beam ([`super::chain`]).
//!
//! # Shear coefficient
//!
//! `κ` depends on the section. The default for a solid circular section is Cowper's
//! `κ = 6 (1 + ν) / (7 + 6 ν)` (G. R. Cowper, *J. Appl. Mech.* 33, 1966), 0.886 for ν = 0.33.
//!
//! # Buckling
//!
//! The Euler load of a column with both ends held in translation is `P = π² E I_min / (K l)²`,
//! with the effective-length factor `K = 1` (pinned-pinned), `0.5` (clamped-clamped) or
//! `0.6992` (clamped-pinned, root of `tan(kl) = kl`; Timoshenko and Gere, *Theory of Elastic
//! Stability*, §2.4).

use std::f64::consts::PI;

use crate::math::{Mat6, Vec6};

/// The effective-length factor of a clamped-pinned column: `π / (K l)` is the first root of
/// `tan(x) = x`, 4.493409, so `K = π / 4.493409 = 0.6992`.
pub const CLAMPED_PINNED_LENGTH_FACTOR: f64 = 0.699_155_659_642_841_2;

/// Which beam theory gives the cantilever compliance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BeamTheory {
    /// Bending without shear deformation (slender beams).
    EulerBernoulli,
    /// Bending with shear deformation, with the section's shear coefficient `κ` in (0, 1].
    Timoshenko {
        /// Shear coefficient `κ` (dimensionless).
        shear_coefficient: f64,
    },
}

/// How the ends of a column are held against rotation, for its Euler load.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnEnds {
    /// Both ends free to rotate.
    PinnedPinned,
    /// One end clamped, the other free to rotate.
    ClampedPinned,
    /// Both ends clamped.
    ClampedClamped,
}

impl ColumnEnds {
    /// The effective-length factor `K` of the Euler load `π² E I / (K l)²`.
    pub fn length_factor(self) -> f64 {
        match self {
            Self::PinnedPinned => 1.0,
            Self::ClampedPinned => CLAMPED_PINNED_LENGTH_FACTOR,
            Self::ClampedClamped => 0.5,
        }
    }

    /// A short name (`pinned-pinned`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Self::PinnedPinned => "pinned-pinned",
            Self::ClampedPinned => "clamped-pinned",
            Self::ClampedClamped => "clamped-clamped",
        }
    }
}

/// Why a beam section is not physical.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BeamError {
    /// A modulus, area, second moment or torsion constant is not positive (or not finite).
    #[error("{quantity} must be positive (got {value})")]
    NotPositive {
        /// Which quantity.
        quantity: &'static str,
        /// Its value.
        value: f64,
    },
    /// The shear coefficient lies outside (0, 1].
    #[error("shear coefficient must lie in (0, 1] (got {0})")]
    ShearCoefficient(f64),
    /// Poisson's ratio lies outside (-1, 0.5).
    #[error("Poisson's ratio must lie in (-1, 0.5) (got {0})")]
    PoissonsRatio(f64),
}

/// A uniform beam's section and material (SI units, leg frame axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamSection {
    youngs_modulus_pa: f64,
    shear_modulus_pa: f64,
    area_m2: f64,
    second_moment_x_m4: f64,
    second_moment_y_m4: f64,
    torsion_constant_m4: f64,
    theory: BeamTheory,
}

/// The shear modulus `G = E / (2 (1 + ν))` of an isotropic material (Pa).
pub fn shear_modulus_from_poisson(youngs_modulus_pa: f64, poissons_ratio: f64) -> f64 {
    youngs_modulus_pa / (2.0 * (1.0 + poissons_ratio))
}

/// Poisson's ratio `ν = E / (2 G) - 1` of an isotropic material.
pub fn poisson_from_shear_modulus(youngs_modulus_pa: f64, shear_modulus_pa: f64) -> f64 {
    youngs_modulus_pa / (2.0 * shear_modulus_pa) - 1.0
}

/// Cowper's shear coefficient of a solid circular section, `6 (1 + ν) / (7 + 6 ν)`.
pub fn cowper_solid_circle(poissons_ratio: f64) -> f64 {
    6.0 * (1.0 + poissons_ratio) / (7.0 + 6.0 * poissons_ratio)
}

/// Checks that Poisson's ratio is physical for an isotropic material: `-1 < ν < 0.5`.
pub fn check_poissons_ratio(poissons_ratio: f64) -> Result<f64, BeamError> {
    if poissons_ratio > -1.0 && poissons_ratio < 0.5 {
        Ok(poissons_ratio)
    } else {
        Err(BeamError::PoissonsRatio(poissons_ratio))
    }
}

impl BeamSection {
    /// A section from its properties: `E`, `G` (Pa), `A` (m²), `I_x`, `I_y`, `J` (m⁴, about
    /// the leg frame's `x_L`, `y_L` and `z_L`), and the beam theory.
    pub fn try_new(
        youngs_modulus_pa: f64,
        shear_modulus_pa: f64,
        area_m2: f64,
        second_moments_m4: [f64; 2],
        torsion_constant_m4: f64,
        theory: BeamTheory,
    ) -> Result<Self, BeamError> {
        let positive = |quantity: &'static str, value: f64| {
            if value > 0.0 && value.is_finite() {
                Ok(value)
            } else {
                Err(BeamError::NotPositive { quantity, value })
            }
        };
        if let BeamTheory::Timoshenko { shear_coefficient } = theory
            && !(shear_coefficient > 0.0 && shear_coefficient <= 1.0)
        {
            return Err(BeamError::ShearCoefficient(shear_coefficient));
        }
        Ok(Self {
            youngs_modulus_pa: positive("Young's modulus", youngs_modulus_pa)?,
            shear_modulus_pa: positive("shear modulus", shear_modulus_pa)?,
            area_m2: positive("cross-section area", area_m2)?,
            second_moment_x_m4: positive("second moment of area about x_L", second_moments_m4[0])?,
            second_moment_y_m4: positive("second moment of area about y_L", second_moments_m4[1])?,
            torsion_constant_m4: positive("torsion constant", torsion_constant_m4)?,
            theory,
        })
    }

    /// A solid circular section of area `A`: `I_x = I_y = A² / (4π)`, `J = A² / (2π)`.
    pub fn try_solid_circle(
        youngs_modulus_pa: f64,
        shear_modulus_pa: f64,
        area_m2: f64,
        theory: BeamTheory,
    ) -> Result<Self, BeamError> {
        let i = area_m2 * area_m2 / (4.0 * PI);
        Self::try_new(
            youngs_modulus_pa,
            shear_modulus_pa,
            area_m2,
            [i, i],
            2.0 * i,
            theory,
        )
    }

    /// Young's modulus `E` (Pa).
    pub fn youngs_modulus_pa(&self) -> f64 {
        self.youngs_modulus_pa
    }

    /// Shear modulus `G` (Pa).
    pub fn shear_modulus_pa(&self) -> f64 {
        self.shear_modulus_pa
    }

    /// Cross-section area `A` (m²).
    pub fn area_m2(&self) -> f64 {
        self.area_m2
    }

    /// Second moments of area `[I_x, I_y]` about `x_L` and `y_L` (m⁴).
    pub fn second_moments_m4(&self) -> [f64; 2] {
        [self.second_moment_x_m4, self.second_moment_y_m4]
    }

    /// Torsion constant `J` (m⁴).
    pub fn torsion_constant_m4(&self) -> f64 {
        self.torsion_constant_m4
    }

    /// The beam theory.
    pub fn theory(&self) -> BeamTheory {
        self.theory
    }

    /// The axial stiffness `E A / l` (N/m).
    pub fn axial_stiffness_n_per_m(&self, length_m: f64) -> f64 {
        self.youngs_modulus_pa * self.area_m2 / length_m
    }

    /// The shear flexibility `l / (κ G A)` of the Timoshenko beam (m/N), 0 for Euler-Bernoulli.
    fn shear_flexibility(&self, length_m: f64) -> f64 {
        match self.theory {
            BeamTheory::EulerBernoulli => 0.0,
            BeamTheory::Timoshenko { shear_coefficient } => {
                length_m / (shear_coefficient * self.shear_modulus_pa * self.area_m2)
            }
        }
    }

    /// The cantilever compliance `C_b` at the free end `B` (see the module doc), leg frame.
    pub fn cantilever_compliance(&self, length_m: f64) -> Mat6 {
        let l = length_m;
        let e = self.youngs_modulus_pa;
        let (ix, iy) = (self.second_moment_x_m4, self.second_moment_y_m4);
        let shear = self.shear_flexibility(l);
        let mut c = Mat6::from_diagonal(&Vec6::new(
            l.powi(3) / (3.0 * e * iy) + shear,
            l.powi(3) / (3.0 * e * ix) + shear,
            l / (e * self.area_m2),
            l / (e * ix),
            l / (e * iy),
            l / (self.shear_modulus_pa * self.torsion_constant_m4),
        ));
        // x-z plane: δx and θy.
        c[(0, 4)] = l * l / (2.0 * e * iy);
        c[(4, 0)] = c[(0, 4)];
        // y-z plane: δy and θx.
        c[(1, 3)] = -l * l / (2.0 * e * ix);
        c[(3, 1)] = c[(1, 3)];
        c
    }

    /// The Euler buckling load `π² E I_min / (K l)²` (N) of the beam as a column of length
    /// `l` with the given end conditions.
    pub fn euler_buckling_load_n(&self, length_m: f64, ends: ColumnEnds) -> f64 {
        let i_min = self.second_moment_x_m4.min(self.second_moment_y_m4);
        let kl = ends.length_factor() * length_m;
        PI * PI * self.youngs_modulus_pa * i_min / (kl * kl)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn paper_leg(theory: BeamTheory) -> BeamSection {
        let g = shear_modulus_from_poisson(70e9, 0.33);
        BeamSection::try_solid_circle(70e9, g, 1e-4, theory).unwrap()
    }

    #[test]
    fn euler_bernoulli_end_stiffness_is_the_textbook_matrix() {
        let b = paper_leg(BeamTheory::EulerBernoulli);
        let l = 0.685;
        let k = b.cantilever_compliance(l).try_inverse().unwrap();
        let ei = 70e9 * b.second_moments_m4()[1];
        assert_relative_eq!(k[(0, 0)], 12.0 * ei / l.powi(3), max_relative = 1e-10);
        assert_relative_eq!(k[(0, 4)], -6.0 * ei / (l * l), max_relative = 1e-10);
        assert_relative_eq!(k[(4, 4)], 4.0 * ei / l, max_relative = 1e-10);
        assert_relative_eq!(k[(1, 3)], 6.0 * ei / (l * l), max_relative = 1e-10);
        assert_relative_eq!(k[(2, 2)], 1.021898e7, max_relative = 1e-6);
        let gj = b.shear_modulus_pa() * b.torsion_constant_m4();
        assert_relative_eq!(k[(5, 5)], gj / l, max_relative = 1e-10);
    }

    #[test]
    fn timoshenko_end_stiffness_has_the_shear_parameter() {
        let kappa = cowper_solid_circle(0.33);
        let b = paper_leg(BeamTheory::Timoshenko {
            shear_coefficient: kappa,
        });
        // A short beam, where shear matters.
        let l = 0.02;
        let k = b.cantilever_compliance(l).try_inverse().unwrap();
        let ei = 70e9 * b.second_moments_m4()[1];
        let phi = 12.0 * ei / (kappa * b.shear_modulus_pa() * 1e-4 * l * l);
        assert!(phi > 0.1, "shear should matter: Φ = {phi}");
        let s = ei / (l.powi(3) * (1.0 + phi));
        assert_relative_eq!(k[(0, 0)], 12.0 * s, max_relative = 1e-9);
        assert_relative_eq!(k[(0, 4)], -6.0 * l * s, max_relative = 1e-9);
        assert_relative_eq!(k[(4, 4)], (4.0 + phi) * l * l * s, max_relative = 1e-9);
    }

    #[test]
    fn a_moment_at_the_tip_tilts_z_towards_x_about_plus_y() {
        // Pure bending by a tip moment my: curvature my / EI, tip slope dx/dz = my l / EI,
        // deflection my l² / (2 EI); a tilt of z towards +x is a rotation +θy.
        let b = paper_leg(BeamTheory::EulerBernoulli);
        let l = 0.5;
        let c = b.cantilever_compliance(l);
        let twist = c * Vec6::new(0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        let ei = 70e9 * b.second_moments_m4()[1];
        assert_relative_eq!(twist[4], l / ei, max_relative = 1e-12);
        assert_relative_eq!(twist[0], l * l / (2.0 * ei), max_relative = 1e-12);
    }

    #[test]
    fn euler_loads_scale_with_the_effective_length() {
        let b = paper_leg(BeamTheory::EulerBernoulli);
        let pp = b.euler_buckling_load_n(0.685, ColumnEnds::PinnedPinned);
        let ei = 70e9 * b.second_moments_m4()[0];
        assert_relative_eq!(pp, PI * PI * ei / 0.685f64.powi(2), max_relative = 1e-12);
        assert_relative_eq!(
            b.euler_buckling_load_n(0.685, ColumnEnds::ClampedClamped),
            4.0 * pp,
            max_relative = 1e-12
        );
        // tan(x) = x at x = 4.493409: the clamped-pinned load is 2.0457 times pinned-pinned.
        let x = PI / CLAMPED_PINNED_LENGTH_FACTOR;
        assert!((x.tan() - x).abs() < 1e-9, "{}", x.tan() - x);
    }

    #[test]
    fn bad_sections_are_rejected() {
        assert!(matches!(
            BeamSection::try_new(
                70e9,
                26e9,
                1e-4,
                [0.0, 1e-9],
                1e-9,
                BeamTheory::EulerBernoulli
            ),
            Err(BeamError::NotPositive { .. })
        ));
        assert!(matches!(
            BeamSection::try_new(
                70e9,
                26e9,
                1e-4,
                [1e-9, 1e-9],
                1e-9,
                BeamTheory::Timoshenko {
                    shear_coefficient: 1.5
                }
            ),
            Err(BeamError::ShearCoefficient(_))
        ));
        assert!(check_poissons_ratio(0.5).is_err());
    }
}
