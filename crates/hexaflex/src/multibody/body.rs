//! Rigid bodies in the multibody model: their inertia, their motion as a linear function of the
//! generalised speeds, and their projected Newton-Euler terms (Kane's method).
//!
//! # Generalised speeds
//!
//! The model's generalised speeds `ν` are the twists of its free bodies (the platform, and the
//! base when it is free), each `[v; ω]`: the world velocity of the body's reference material
//! point and its world angular velocity (m/s, rad/s). Every other body (a strut's two parts)
//! moves as its joints dictate, so each body's velocity at its centre of mass is linear in `ν`
//! and its acceleration affine in `ν̇`:
//!
//! ```text
//! V_b = [v_c; ω_b] = J_b ν,        V̇_b = J_b ν̇ + a_b          (a_b: the velocity-product terms)
//! ```
//!
//! # Equations of motion (Kane; Featherstone, *Rigid Body Dynamics Algorithms*, §2.15, 3.2)
//!
//! Each body obeys Newton-Euler at its centre of mass: `m a_c = F`, `I ω̇ + ω × I ω = τ` (world
//! axes, `I = R I_body Rᵀ`). Projected on the speeds, the constraint forces of ideal joints drop
//! out:
//!
//! ```text
//! M(q) ν̇ = Q(q, ν),    M = Σ_b J_bᵀ diag(m_b, I_b) J_b,
//!                      Q = Σ_b J_bᵀ ([F_b; τ_b] - diag(m_b, I_b) a_b - [0; ω_b × I_b ω_b])
//! ```
//!
//! The kinetic energy is `T = ½ νᵀ M ν = Σ_b ½ (m_b |v_c|² + ω_bᵀ I_b ω_b)`.
//!
//! Sizes are fixed at [`MAX_SPEEDS`] = 12 (two free bodies); a fixed-base model uses the first
//! six and leaves the rest zero. Units: SI.

use nalgebra::{SMatrix, SVector};

use crate::math::{Mat3, Vec3, Vec6, skew};

/// The most generalised speeds a model has: two free bodies (platform and free base).
pub const MAX_SPEEDS: usize = 12;

/// Generalised speeds `ν` (m/s, rad/s), or their rates, or generalised forces.
pub type Speeds = SVector<f64, MAX_SPEEDS>;
/// The velocity Jacobian of a point: `v = J ν` (3 x 12).
pub type PointJacobian = SMatrix<f64, 3, MAX_SPEEDS>;
/// The twist Jacobian of a body at its centre of mass: `[v_c; ω] = J ν` (6 x 12).
pub type BodyJacobian = SMatrix<f64, 6, MAX_SPEEDS>;
/// The generalised mass matrix (12 x 12; the leading `n x n` block is used).
pub type MassMatrix = SMatrix<f64, MAX_SPEEDS, MAX_SPEEDS>;

pub use crate::inertia::BodyInertia;

/// A point's motion: position, velocity `J ν` and acceleration `J ν̇ + bias` (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMotion {
    /// Position (m).
    pub position_m: Vec3,
    /// `∂v/∂ν`.
    pub jacobian: PointJacobian,
    /// Velocity `J ν` (m/s).
    pub velocity_m_per_s: Vec3,
    /// Acceleration at `ν̇ = 0` (m/s²).
    pub bias_m_per_s2: Vec3,
}

impl PointMotion {
    /// A point fixed in the world.
    pub fn fixed(position_m: Vec3) -> Self {
        Self {
            position_m,
            jacobian: PointJacobian::zeros(),
            velocity_m_per_s: Vec3::zeros(),
            bias_m_per_s2: Vec3::zeros(),
        }
    }

    /// The material point at world offset `rho_m` from the reference point (at `origin_m`) of
    /// the free body whose speeds start at column `column`, moving with `speeds`:
    /// `v = v_o + ω × ρ`, bias `ω × (ω × ρ)`.
    pub fn on_free_body(origin_m: Vec3, rho_m: Vec3, column: usize, speeds: &Speeds) -> Self {
        let mut jacobian = PointJacobian::zeros();
        jacobian
            .fixed_view_mut::<3, 3>(0, column)
            .copy_from(&Mat3::identity());
        jacobian
            .fixed_view_mut::<3, 3>(0, column + 3)
            .copy_from(&(-skew(&rho_m)));
        let omega = speeds.fixed_rows::<3>(column + 3).into_owned();
        Self {
            position_m: origin_m + rho_m,
            jacobian,
            velocity_m_per_s: jacobian * speeds,
            bias_m_per_s2: omega.cross(&omega.cross(&rho_m)),
        }
    }
}

/// A body's motion at one instant: its pose, twist at the centre of mass and the
/// velocity-product part of its acceleration (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyMotion {
    /// Rotation from body axes to world axes.
    pub rotation: Mat3,
    /// Centre of mass (m).
    pub center_of_mass_m: Vec3,
    /// `∂[v_c; ω]/∂ν`.
    pub jacobian: BodyJacobian,
    /// `[v_c; ω] = J ν` (m/s, rad/s).
    pub twist: Vec6,
    /// `[a_c; ω̇]` at `ν̇ = 0` (m/s², rad/s²): the velocity-product terms.
    pub bias: Vec6,
}

impl BodyInertia {
    /// The inertia tensor about the centre of mass in world axes, `R I Rᵀ` (kg m²).
    pub fn world_inertia(&self, rotation: &Mat3) -> Mat3 {
        rotation * self.inertia_kg_m2 * rotation.transpose()
    }

    /// The motion of this body when it is a free body whose reference point is at `origin_m`
    /// with rotation `rotation`, its speeds at columns `column..column + 6` of `speeds`.
    pub fn free_motion(
        &self,
        origin_m: Vec3,
        rotation: Mat3,
        column: usize,
        speeds: &Speeds,
    ) -> BodyMotion {
        let rho = rotation * self.center_of_mass_m;
        let point = PointMotion::on_free_body(origin_m, rho, column, speeds);
        let mut jacobian = BodyJacobian::zeros();
        jacobian
            .fixed_view_mut::<3, MAX_SPEEDS>(0, 0)
            .copy_from(&point.jacobian);
        jacobian
            .fixed_view_mut::<3, 3>(3, column + 3)
            .copy_from(&Mat3::identity());
        let mut bias = Vec6::zeros();
        bias.fixed_rows_mut::<3>(0).copy_from(&point.bias_m_per_s2);
        BodyMotion {
            rotation,
            center_of_mass_m: point.position_m,
            jacobian,
            twist: jacobian * speeds,
            bias,
        }
    }

    /// The weight's potential `-m g · x_c` (J, from the world origin).
    pub fn weight_potential_j(&self, motion: &BodyMotion, gravity: &Vec3) -> f64 {
        -self.mass_kg * gravity.dot(&motion.center_of_mass_m)
    }

    /// Kinetic energy `½ m |v_c|² + ½ ωᵀ I ω` (J).
    pub fn kinetic_energy_j(&self, motion: &BodyMotion) -> f64 {
        let v = motion.twist.fixed_rows::<3>(0);
        let w = motion.twist.fixed_rows::<3>(3).into_owned();
        0.5 * self.mass_kg * v.norm_squared()
            + 0.5 * w.dot(&(self.world_inertia(&motion.rotation) * w))
    }

    /// Adds the body's projected Newton-Euler terms (module doc) to `mass` and `forces`, its
    /// weight `m g` at the centre of mass included (`gravity` in m/s², world axes; the other
    /// applied forces enter as generalised forces).
    pub fn accumulate(
        &self,
        motion: &BodyMotion,
        gravity: &Vec3,
        mass: &mut MassMatrix,
        forces: &mut Speeds,
    ) {
        // Jᵀ diag(m, I) J = m J_vᵀ J_v + J_ωᵀ I J_ω, and Jᵀ (diag(m, I) a + [0; ω × I ω]) with
        // J = [J_v; J_ω]: the 6x6 body mass matrix is never formed.
        let inertia = self.world_inertia(&motion.rotation);
        let omega = motion.twist.fixed_rows::<3>(3).into_owned();
        let a_c = motion.bias.fixed_rows::<3>(0).into_owned();
        let alpha = motion.bias.fixed_rows::<3>(3).into_owned();
        let inertial_force = self.mass_kg * (a_c - gravity);
        let inertial_moment = inertia * alpha + omega.cross(&(inertia * omega));
        // A body that moves with the platform alone (a fixed base) has no base columns: the
        // leading 6x6 block is all there is, at a third of the cost.
        if motion
            .jacobian
            .fixed_columns::<6>(6)
            .iter()
            .all(|&v| v == 0.0)
        {
            let jv = motion.jacobian.fixed_view::<3, 6>(0, 0);
            let jw = motion.jacobian.fixed_view::<3, 6>(3, 0);
            let mut block = mass.fixed_view_mut::<6, 6>(0, 0);
            block += jv.transpose() * jv * self.mass_kg + jw.transpose() * (inertia * jw);
            let mut f = forces.fixed_rows_mut::<6>(0);
            f -= jv.transpose() * inertial_force + jw.transpose() * inertial_moment;
        } else {
            let jv = motion.jacobian.fixed_view::<3, MAX_SPEEDS>(0, 0);
            let jw = motion.jacobian.fixed_view::<3, MAX_SPEEDS>(3, 0);
            *mass += jv.transpose() * jv * self.mass_kg + jw.transpose() * (inertia * jw);
            *forces -= jv.transpose() * inertial_force + jw.transpose() * inertial_moment;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn a_free_body_mass_matrix_is_the_transported_one() {
        // At R = I a free body's generalised mass matrix is inertia.rs's T(r)ᵀ diag(m, I) T(r).
        let body = BodyInertia {
            mass_kg: 3.0,
            inertia_kg_m2: Mat3::new(2.0, 0.1, 0.0, 0.1, 1.5, -0.2, 0.0, -0.2, 1.8),
            center_of_mass_m: Vec3::new(0.1, -0.3, 0.25),
        };
        let motion = body.free_motion(Vec3::zeros(), Mat3::identity(), 0, &Speeds::zeros());
        let mut mass = MassMatrix::zeros();
        let mut forces = Speeds::zeros();
        body.accumulate(&motion, &Vec3::zeros(), &mut mass, &mut forces);
        let expected = crate::inertia::RigidBody {
            mass_kg: body.mass_kg,
            inertia_kg_m2: body.inertia_kg_m2,
            center_of_mass_m: body.center_of_mass_m,
        }
        .mass_matrix_at(&Vec3::zeros());
        assert_relative_eq!(
            mass.fixed_view::<6, 6>(0, 0).into_owned(),
            expected,
            epsilon = 1e-13
        );
        assert_eq!(forces, Speeds::zeros());
    }
}
