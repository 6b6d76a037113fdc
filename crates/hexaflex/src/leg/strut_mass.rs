//! A strut's mass: how much it weighs, how its mass is distributed over its two bodies, and
//! its exact mass matrix for small motions about equilibrium.
//!
//! # The two bodies
//!
//! A strut (a Simscape or Adams Stewart-platform leg, "UPS") is a lower body on a universal
//! joint at the base point and an upper body on a spherical joint at the platform point, a
//! prismatic joint between them ([`crate::multibody::strut`] moves them). Each body's inertia
//! is given in the leg frame `{L}` at equilibrium (`z_L` along the leg), its centre of mass `c`
//! from its own joint ([`StrutBody`]).
//!
//! # Default mass model
//!
//! A strut of mass `m` and equilibrium length `l`: two uniform slender rods of mass `m/2` and
//! length `l/2`, the lower one from the base joint (centre of mass `l/4` up the leg), the upper
//! one hanging from the platform joint (centre of mass `l/4` below it), each with inertia
//! `(m/2)(l/2)²/12 = m l²/96` about its centre across the leg and none about the leg
//! ([`slender_rods`]).
//!
//! # Small motions
//!
//! About equilibrium (leg unit vector `u`, length `l`, platform point `p` and base point `b`
//! relative to the reference point `o`), with the platform's and the base's twists `ν_P`, `ν_B`
//! at `o`, the joints move with `v_P = [1, -[p]×] ν_P` and `v_B = [1, -[b]×] ν_B`, and both
//! bodies turn with the strut,
//!
//! ```text
//! u̇ = (1 - u uᵀ)(v_P - v_B) / l,     ω_s = u × u̇ + (u · ω_B) u
//! ```
//!
//! (the universal joint's axis is fixed in the base, so the strut's spin about its axis is the
//! base's). A body with centre of mass `ρ = R_L c` from its joint moves with `v_c = v_joint -
//! [ρ]× ω_s`, so the strut's kinetic energy `Σ ½ (m v_cᵀ v_c + ω_sᵀ R_L I R_Lᵀ ω_s)` is
//! quadratic in `[ν_P; ν_B]` with the matrix of [`small_motion_mass_matrix`]: exact for small
//! motions, and written from the kinetic energy alone (no multibody term), so it checks the
//! linearised multibody model as well as entering the equivalent model's `M`
//! ([`crate::assembled`]).

use nalgebra::SMatrix;

use crate::geometry::leg_frame;
use crate::inertia::BodyInertia;
use crate::math::{Mat3, Vec3, skew};

/// How much a strut weighs and how its mass is distributed (the multibody model's struts: a
/// lower body on a universal joint at the base, an upper body on a spherical joint at the
/// platform, a prismatic joint between them; see [`crate::multibody::strut`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub enum StrutMass {
    /// No mass: the paper's assumption, and the default.
    #[default]
    Massless,
    /// The default mass model: the strut's mass `mass_kg` split equally between its two
    /// bodies, each a uniform slender rod of half the leg length, the lower one hinged at the
    /// base joint, the upper one hanging from the platform joint, their inertia about their own
    /// axis neglected.
    SlenderRods {
        /// The whole strut's mass (kg), both bodies together.
        mass_kg: f64,
    },
    /// Two general bodies.
    Bodies {
        /// The lower body (cylinder), on the universal joint at the base point.
        lower: StrutBody,
        /// The upper body (rod), on the spherical joint at the platform point.
        upper: StrutBody,
    },
}

impl StrutMass {
    /// The lower and the upper body of a strut of length `length_m`, `None` where massless.
    pub fn bodies(&self, length_m: f64) -> [Option<StrutBody>; 2] {
        match *self {
            Self::Massless | Self::SlenderRods { mass_kg: 0.0 } => [None, None],
            Self::SlenderRods { mass_kg } => slender_rods(mass_kg, length_m).map(Some),
            Self::Bodies { lower, upper } => [Some(lower), Some(upper)],
        }
    }

    /// The strut's whole mass (kg).
    pub fn mass_kg(&self) -> f64 {
        match self {
            Self::Massless => 0.0,
            Self::SlenderRods { mass_kg } => *mass_kg,
            Self::Bodies { lower, upper } => lower.mass_kg + upper.mass_kg,
        }
    }

    /// The same distribution with every mass and inertia multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Self {
        if factor == 1.0 {
            return *self;
        }
        let body = |b: &StrutBody| StrutBody {
            mass_kg: b.mass_kg * factor,
            inertia_kg_m2: b.inertia_kg_m2 * factor,
            center_of_mass_m: b.center_of_mass_m,
        };
        match self {
            Self::Massless => Self::Massless,
            Self::SlenderRods { mass_kg } => Self::SlenderRods {
                mass_kg: mass_kg * factor,
            },
            Self::Bodies { lower, upper } => Self::Bodies {
                lower: body(lower),
                upper: body(upper),
            },
        }
    }
}

/// One body of a strut: its inertia in the leg frame `{L_i}` at equilibrium (`z` along the leg,
/// from the base point towards the platform point; see [`crate::geometry`]), about its centre
/// of mass, and its centre of mass from its joint (the base point for the lower body, the
/// platform point for the upper one), leg-frame axes.
pub type StrutBody = BodyInertia;

/// The default mass model (module doc): the lower and upper rods of a strut of mass `mass_kg`
/// and length `length_m`.
pub fn slender_rods(mass_kg: f64, length_m: f64) -> [StrutBody; 2] {
    let transverse = mass_kg * length_m * length_m / 96.0;
    let inertia = Mat3::from_diagonal(&Vec3::new(transverse, transverse, 0.0));
    let rod = |sign: f64| BodyInertia {
        mass_kg: 0.5 * mass_kg,
        inertia_kg_m2: inertia,
        center_of_mass_m: Vec3::new(0.0, 0.0, sign * 0.25 * length_m),
    };
    [rod(1.0), rod(-1.0)]
}

/// A strut's exact mass matrix for small motions about equilibrium (module doc), in the speeds
/// `[ν_P; ν_B]` of the platform and the base at the reference point `o` (the base block zero
/// for a fixed base): `platform_point_m` and `base_point_m` relative to `o`, `bodies` the lower
/// and the upper one.
pub fn small_motion_mass_matrix(
    platform_point_m: &Vec3,
    base_point_m: &Vec3,
    [lower, upper]: [Option<StrutBody>; 2],
    free_base: bool,
) -> SMatrix<f64, 12, 12> {
    type PointJacobian = SMatrix<f64, 3, 12>;
    let mut out = SMatrix::<f64, 12, 12>::zeros();
    if lower.is_none() && upper.is_none() {
        return out;
    }
    let leg = platform_point_m - base_point_m;
    let length = leg.norm();
    let u = leg / length;
    let frame = leg_frame(&u);
    // v_P = G_P ν, v_B = G_B ν, ω_B = E_B ν.
    let mut g_p = PointJacobian::zeros();
    g_p.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&Mat3::identity());
    g_p.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-skew(platform_point_m)));
    let mut g_b = PointJacobian::zeros();
    let mut e_b = PointJacobian::zeros();
    if free_base {
        g_b.fixed_view_mut::<3, 3>(0, 6)
            .copy_from(&Mat3::identity());
        g_b.fixed_view_mut::<3, 3>(0, 9)
            .copy_from(&(-skew(base_point_m)));
        e_b.fixed_view_mut::<3, 3>(0, 9)
            .copy_from(&Mat3::identity());
    }
    let projector = Mat3::identity() - u * u.transpose();
    let u_dot = projector * (g_p - g_b) / length;
    // ω_s = u × u̇ + (u·ω_B) u.
    let omega = skew(&u) * u_dot + u * (u.transpose() * e_b);
    for (body, joint) in [(lower, g_b), (upper, g_p)] {
        let Some(body) = body else { continue };
        let rho = frame * body.center_of_mass_m;
        let v_c = joint - skew(&rho) * omega;
        let inertia = frame.matrix() * body.inertia_kg_m2 * frame.matrix().transpose();
        out += body.mass_kg * v_c.transpose() * v_c + omega.transpose() * inertia * omega;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn slender_rods_have_the_documented_inertia() {
        let [lower, upper] = slender_rods(0.2, 0.8);
        assert_relative_eq!(lower.mass_kg + upper.mass_kg, 0.2);
        // Each rod about its joint: (m/2)(l/2)²/3.
        let about_joint =
            lower.inertia_kg_m2[(0, 0)] + lower.mass_kg * lower.center_of_mass_m.norm_squared();
        assert_relative_eq!(about_joint, 0.1 * 0.4 * 0.4 / 3.0, epsilon = 1e-15);
        assert_relative_eq!(upper.center_of_mass_m.z, -0.2);
    }
}
