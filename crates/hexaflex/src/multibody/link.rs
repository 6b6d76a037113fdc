//! Elements that link the platform to the base directly, beside the struts: a leg's elasticity
//! beyond its axial spring (what the strut's bending, shear and torsion, its flexure joints, or a
//! given leg matrix, a modal summary's included, add to the axial strut), and the modal damping
//! of the equivalent model.
//!
//! # Leg elasticity
//!
//! The equivalent model gives each leg a 6x6 stiffness `K_L` at its platform point in its leg
//! frame `{L}` (columns `F_L` in platform axes at equilibrium), for the twist of the platform end
//! with the base end held ([`crate::leg`]). The multibody strut ([`super::strut`]) already carries
//! the axial term `diag(0, 0, k, 0, 0, 0)` through its exact length, and the string term `T/l`
//! of its tension through the length's curvature. The element carries the rest,
//!
//! ```text
//! K_e = K_L - diag(0, 0, k, 0, 0, 0) + (G_L(T) - (T/l) diag(1, 1, 0, 0, 0, 0))
//! ```
//!
//! with `G_L(T)` the leg's own geometric stiffness ([`crate::preload::leg_geometric_stiffness`]:
//! the beam-column terms of a beam strut, the string term otherwise, so the bracket is zero for
//! a straight strut).
//!
//! Its deformation is the pose of the platform's attachment frame (carried by the platform:
//! `x_P + R_P p`, `R_P F_L`) relative to the base's copy of it (carried by the base: `x_B + R_B
//! p`, `R_B F_L`; the two coincide at equilibrium), in leg axes:
//!
//! ```text
//! Δ = x_P + R_P p - x_B - R_B p,    d = F_Lᵀ R_Bᵀ Δ,    θ = F_Lᵀ log(R_Bᵀ R_P),    e = [d; θ]
//! V = ½ eᵀ K_e e
//! ```
//!
//! For a small twist of the platform with the base held, `e` is the twist of the platform point
//! in leg axes, so the Hessian of `V` at equilibrium is `K_e` rotated and transported to `o`
//! exactly as the equivalent model does it: the element is the leg's matrix, and the nonlinear
//! model checks its rotation, transport and aggregation with the finite kinematics around it.
//! Unloaded at equilibrium (`e = 0`), it adds no force there and no geometric stiffness; the
//! legs' tensions carry the weight as in the equivalent model.
//!
//! # Generalised forces
//!
//! With `σ = K_e e = [f; m]`, `F = R_B F_L f` and `μ = R_B J(θ_B)⁻ᵀ F_L m` (`θ_B = log(R_Bᵀ
//! R_P)`, `J` the left Jacobian of SO(3), [`super::rotation`]: `θ̇_B = J⁻¹ R_Bᵀ (ω_P - ω_B)`),
//! the power `dV/dt = σ · ė` gives
//!
//! ```text
//! Q_P = -[F; R_P p × F + μ],        Q_B = [F; (x_P + R_P p - x_B) × F + μ]
//! ```
//!
//! on the platform's and the base's speeds (world-axis twists at their reference points): the
//! force `F` acts at the platform point, equal and opposite on the two bodies. The tests check
//! `Q · ν = -dV/dt` at finite motions and the Hessian against the equivalent model's `K`.

use nalgebra::Rotation3;

use super::dynamics::Pose;
use super::rotation;
use crate::geometry::LegGeometry;
use crate::leg::{LegProperties, axial_leg_frame_stiffness};
use crate::math::{Mat3, Mat6, Vec3, Vec6};
use crate::preload::leg_geometric_stiffness;

/// The equivalent model's modal damping (given ratios and the legs' loss factors by modal strain
/// energy, [`crate::damping`]) as a linear viscous link: its classical matrix `C_m` acting on
/// the platform's twist relative to the base, in base axes at the platform's reference point,
///
/// ```text
/// ν_r = [R_Bᵀ (v_P - v_B - ω_B × (x_P - x_B)); R_Bᵀ (ω_P - ω_B)],    [f; m] = R₆(R_B) C_m ν_r
/// Q_P = -[f; m],    Q_B = [f; (x_P - x_B) × f + m],    dissipation ν_rᵀ C_m ν_r
/// ```
///
/// so that it linearises to the equivalent model's `C` (with a free base, the same `C` linking
/// the bodies as in [`crate::system`]). The multibody model takes this damping from the
/// equivalent model; it does not check it.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalDamper {
    damping: Mat6,
}

impl ModalDamper {
    /// The damper of `C_m` (N s/m, N s/rad, N m s/rad by block); `None` when it is zero.
    pub fn new(damping: Mat6) -> Option<Self> {
        (damping != Mat6::zeros()).then_some(Self { damping })
    }

    /// The generalised forces and the dissipated power (W) with the platform at `platform`
    /// moving at `platform_twist`, the base at `base` at `base_twist` (zero for a fixed base).
    pub fn terms(
        &self,
        platform: &Pose,
        base: &Pose,
        platform_twist: &Vec6,
        base_twist: &Vec6,
    ) -> (Vec6, Vec6, f64) {
        let r_b = base.rotation.to_rotation_matrix().into_inner();
        let part = |t: &Vec6, k: usize| Vec3::new(t[k], t[k + 1], t[k + 2]);
        let offset = platform.position_m - base.position_m;
        let w_b = part(base_twist, 3);
        let v = r_b.tr_mul(&(part(platform_twist, 0) - part(base_twist, 0) - w_b.cross(&offset)));
        let w = r_b.tr_mul(&(part(platform_twist, 3) - w_b));
        let nu = Vec6::new(v.x, v.y, v.z, w.x, w.y, w.z);
        let sigma = self.damping * nu;
        let f = r_b * part(&sigma, 0);
        let m = r_b * part(&sigma, 3);
        let moment_b = offset.cross(&f) + m;
        (
            -Vec6::new(f.x, f.y, f.z, m.x, m.y, m.z),
            Vec6::new(f.x, f.y, f.z, moment_b.x, moment_b.y, moment_b.z),
            nu.dot(&sigma),
        )
    }
}

/// One leg's elastic element (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct LegElasticity {
    /// The leg frame's axes `F_L` (platform and base axes at equilibrium).
    frame: Mat3,
    /// The platform point from the reference point (m).
    point_m: Vec3,
    /// `K_e` (leg frame, at the platform point).
    stiffness: Mat6,
}

/// The element's generalised forces and energy at a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticTerms {
    /// `Q_P`: on the platform's twist.
    pub platform: Vec6,
    /// `Q_B`: on the base's twist (ignored on a fixed base).
    pub base: Vec6,
    /// `V = ½ eᵀ K_e e` (J).
    pub potential_j: f64,
}

impl LegElasticity {
    /// The element of a leg whose axial strut has the stiffness `k_axial_n_per_m` and the
    /// tension `tension_n` at equilibrium, its platform point from `reference_m`; `None` when
    /// the strut carries the whole leg (`K_e = 0`).
    pub fn new(
        leg: &LegGeometry,
        properties: &LegProperties,
        k_axial_n_per_m: f64,
        tension_n: f64,
        reference_m: &Vec3,
    ) -> Option<Self> {
        let l = leg.length_m;
        Self::of_leg_matrices(
            leg,
            &properties.leg_frame_stiffness(l),
            &leg_geometric_stiffness(properties, l, tension_n),
            k_axial_n_per_m,
            tension_n,
            reference_m,
        )
    }

    /// [`Self::new`] for a leg whose `K_L` and geometric stiffness `G_L(T)` (leg frame, at the
    /// platform point) come from elsewhere (a discretised strut, [`super::segmented`]).
    pub fn of_leg_matrices(
        leg: &LegGeometry,
        stiffness_l: &Mat6,
        geometric_l: &Mat6,
        k_axial_n_per_m: f64,
        tension_n: f64,
        reference_m: &Vec3,
    ) -> Option<Self> {
        let string = tension_n / leg.length_m;
        let stiffness = stiffness_l - axial_leg_frame_stiffness(k_axial_n_per_m) + geometric_l
            - Mat6::from_diagonal(&Vec6::new(string, string, 0.0, 0.0, 0.0, 0.0));
        if stiffness == Mat6::zeros() {
            return None;
        }
        let frame: Rotation3<f64> = leg.frame();
        Some(Self {
            frame: frame.into_inner(),
            point_m: leg.platform_point_m - reference_m,
            stiffness: (stiffness + stiffness.transpose()) * 0.5,
        })
    }

    /// `K_e` (leg frame, at the platform point).
    pub fn stiffness(&self) -> &Mat6 {
        &self.stiffness
    }

    /// The generalised forces and the energy with the platform at `platform` and the base at
    /// `base` (module doc).
    pub fn terms(&self, platform: &Pose, base: &Pose) -> ElasticTerms {
        let r_p = platform.rotation.to_rotation_matrix().into_inner();
        let r_b = base.rotation.to_rotation_matrix().into_inner();
        let rho_p = r_p * self.point_m;
        let offset = platform.position_m - base.position_m;
        let lever_b = offset + rho_p;
        // Grouped so that the equilibrium gives zero exactly.
        let delta = offset + (rho_p - r_b * self.point_m);
        let theta = rotation::log(&(base.rotation.inverse() * platform.rotation));
        let d = self.frame.tr_mul(&r_b.tr_mul(&delta));
        let t = self.frame.tr_mul(&theta);
        let e = Vec6::new(d.x, d.y, d.z, t.x, t.y, t.z);
        let sigma = self.stiffness * e;
        let f = r_b * (self.frame * Vec3::new(sigma[0], sigma[1], sigma[2]));
        // J⁻ᵀ y = dexp_inv(-θ, y): J⁻¹ = 1 - ½[θ]× + c[θ]×², whose transpose flips the odd term.
        let mu = r_b
            * rotation::dexp_inv(
                &(-theta),
                &(self.frame * Vec3::new(sigma[3], sigma[4], sigma[5])),
            );
        let moment_p = rho_p.cross(&f) + mu;
        let moment_b = lever_b.cross(&f) + mu;
        ElasticTerms {
            platform: -Vec6::new(f.x, f.y, f.z, moment_p.x, moment_p.y, moment_p.z),
            base: Vec6::new(f.x, f.y, f.z, moment_b.x, moment_b.y, moment_b.z),
            potential_j: 0.5 * e.dot(&sigma),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::leg::LegMatrix;
    use nalgebra::UnitQuaternion;

    /// A leg with a full, coupled, positive definite leg matrix.
    fn element() -> LegElasticity {
        let model = crate::model::Model::athena();
        let leg = &model.geometry.legs()[2];
        let mut props = model.legs[2];
        let a = Mat6::from_fn(|i, j| ((i * 7 + j * 3) as f64 * 0.37).sin());
        let matrix = a * a.transpose() * 2e5 + Mat6::identity() * 1e5;
        props.elastic = crate::leg::LegElastic::Matrix {
            matrix: LegMatrix::try_new(&matrix, Vec3::zeros()).unwrap(),
            modal: None,
        };
        LegElasticity::new(leg, &props, 1e6, 0.0, &model.reference_m).unwrap()
    }

    fn pose(seed: f64, size: f64) -> Pose {
        let v = |k: f64| {
            Vec3::new(
                (seed + k).sin(),
                (2.0 * seed + k).cos(),
                (3.0 * seed - k).sin(),
            )
        };
        Pose {
            position_m: Vec3::new(0.01, -0.02, 0.3) + size * v(0.1),
            rotation: UnitQuaternion::from_scaled_axis(size * 20.0 * v(1.3)),
        }
    }

    /// The pose moved along the twist `[v; ω]` for the time `h`.
    fn advanced(p: &Pose, twist: &Vec6, h: f64) -> Pose {
        let v = Vec3::new(twist[0], twist[1], twist[2]);
        let w = Vec3::new(twist[3], twist[4], twist[5]);
        Pose {
            position_m: p.position_m + h * v,
            rotation: UnitQuaternion::from_scaled_axis(h * w) * p.rotation,
        }
    }

    #[test]
    fn its_forces_are_the_gradient_of_its_energy_at_finite_motions() {
        let e = element();
        for (seed, size) in [(0.3, 1e-3), (1.1, 1e-2), (2.7, 3e-2)] {
            let (p, b) = (pose(seed, size), pose(seed + 0.5, 0.5 * size));
            let twist = |s: f64| Vec6::from_fn(|i, _| ((i as f64) * 1.3 + s).cos());
            let (vp, vb) = (twist(seed), twist(-seed));
            let q = e.terms(&p, &b);
            let power = q.platform.dot(&vp) + q.base.dot(&vb);
            let h = 1e-6;
            let energy = |s: f64| {
                e.terms(&advanced(&p, &vp, s), &advanced(&b, &vb, s))
                    .potential_j
            };
            let rate = (energy(h) - energy(-h)) / (2.0 * h);
            assert!(
                (power + rate).abs() < 1e-7 * rate.abs().max(power.abs()),
                "power {power}, -dV/dt {}",
                -rate
            );
        }
    }

    #[test]
    fn it_is_unloaded_at_equilibrium_and_moves_with_a_rigid_motion() {
        let e = element();
        let rest = Pose {
            position_m: Vec3::new(0.01, -0.02, 0.3),
            rotation: UnitQuaternion::identity(),
        };
        let q = e.terms(&rest, &rest);
        assert_eq!(q.potential_j, 0.0);
        assert_eq!(q.platform, Vec6::zeros());
        // Base and platform turned and moved together about the base's reference point.
        let turn = UnitQuaternion::from_scaled_axis(Vec3::new(0.3, -0.2, 0.5));
        let moved = |p: &Pose| Pose {
            position_m: Vec3::new(0.2, 0.1, -0.4) + turn * p.position_m,
            rotation: turn * p.rotation,
        };
        let p = pose(0.7, 1e-2);
        let before = e.terms(&p, &rest);
        let after = e.terms(&moved(&p), &moved(&rest));
        assert!(
            (before.potential_j - after.potential_j).abs() < 1e-12 * before.potential_j,
            "{} {}",
            before.potential_j,
            after.potential_j
        );
    }
}
