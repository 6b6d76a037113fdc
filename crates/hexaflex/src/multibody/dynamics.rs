//! The hexapod's equations of motion `M(q) ν̇ = Q(q, ν)`, assembled generically from its bodies
//! by Kane's method (projected Newton-Euler; see [`super::body`]).
//!
//! # Coordinates
//!
//! The configuration `q` is the pose of each free body: the platform's `(x_P, R_P)` and, with a
//! free base, the base's `(x_B, R_B)` (module doc of [`super`]). The speeds `ν = [v_P; ω_P]` (and
//! `[v_B; ω_B]`) are world-axis twists at the reference point `o`: `ẋ = v`, `Ṙ = [ω]× R`.
//!
//! # Assembly
//!
//! For each free body, its motion; for each strut, the motions of its two end points and of its
//! universal joint's axis (all rigidly carried by a free body, or fixed), then the strut's
//! configuration, length rate and body motions by exact inverse kinematics
//! ([`super::strut`]). Then
//!
//! ```text
//! M = Σ_b J_bᵀ diag(m_b, I_b) J_b
//! Q = Σ_b J_bᵀ (diag(m_b, I_b) ([g; 0] - a_b) - [0; ω_b × I_b ω_b])  -  Σ_i f_i ∂L̇_i/∂ν
//! ```
//!
//! (`g` the gravity field, zero unless the model has one), plus the links' generalised forces
//! ([`super::link`]: the legs' elastic elements and the modal damping, on the platform and, with
//! a free base, on the base).
//!
//! Nothing here is specific to one geometry: the same code runs any six attachment points, any
//! strut bodies, a fixed or a free base. Energy: `E = ½ νᵀ M ν + Σ_i V_i(L_i) + Σ_i ½ e_iᵀ K_e,i e_i
//! - Σ_b m_b g · x_b` (the links' strain energy, then the weights' from the nominal pose); the
//! dampers dissipate `Σ_i c_i L̇_i²` and the modal damping `ν_rᵀ C_m ν_r` (W).
//!
//! # The rigid platform in closed form
//!
//! With massless struts on a fixed base (the paper's model: a rigid platform on six
//! spring-dampers) the assembly reduces to one body, and [`Hexapod::assemble`] evaluates it in
//! closed form on 6x6 arrays instead of the generic 12-column Jacobians (the same equations;
//! [`Hexapod::assemble_generic`] agrees to round-off, which the tests check). With `ρ = R c`
//! the centre of mass from `o`, `I_w = R I Rᵀ`, `v`, `ω` the speeds:
//!
//! ```text
//! M = [ m 1      -m [ρ]×         ]      Q = [W - a ; ρ × (W - a) - ω × I_w ω] - Σ_i f_i [u_i ; ρ_i × u_i]
//!     [ m [ρ]×   I_w - m [ρ]×²   ]      a = m ω × (ω × ρ),   ρ_i = R (p_i - o),   L̇_i = u_i·v + (ρ_i × u_i)·ω
//! ```
//!
//! (`W = m g`, the weight). Strut bodies under gravity take the generic assembly.
//!
//! and `M = Jᵀ diag(m, I_w) J` with `J = [[1, -[ρ]×], [0, 1]]`, so the rates need no
//! factorisation: `ν̇ = M⁻¹ Q` is Newton-Euler at the centre of mass,
//!
//! ```text
//! ω̇ = R I⁻¹ Rᵀ (Q_m - ρ × Q_f),     v̇ = Q_f / m + ρ × ω̇          (I⁻¹ computed once)
//! ```
//!
//! # Strut bodies on a fixed base
//!
//! A strut on a fixed base moves with its platform point alone, so its bodies' terms reduce to
//! the point's three speeds, `M_s` and `F_s` ([`super::strut`], "On a fixed base"), and enter
//! through `G_i = ∂v_P,i/∂ν = [1, -[ρ_i]×]`:
//!
//! ```text
//! M = M_platform + Σ_i G_iᵀ M_s,i G_i,    G_iᵀ M_s G_i = [ M_s       -M_s [ρ_i]×        ]
//!                                                       [ [ρ_i]× M_s  -[ρ_i]× M_s [ρ_i]× ]
//! Q = Q_platform + Σ_i [F_i; ρ_i × F_i],   F_i = F_s,i - f_i u_i
//! ```
//!
//! with `M_platform`, `Q_platform` the closed form above; `ν̇` then takes a Cholesky solve of
//! the 6x6 `M`. All on fixed-size arrays, nothing allocated; [`Hexapod::assemble_generic`]
//! agrees to round-off (tested). A free base takes the generic assembly.

use nalgebra::{Cholesky, SMatrix, SVector, UnitQuaternion};

use super::MultibodyError;
use super::body::{BodyInertia, MassMatrix, PointMotion, Speeds};
use super::link::{LegElasticity, ModalDamper};
use super::rotation;
use super::segmented::segmented_leg_stiffness;
use super::strut::{JointInertia, Strut, StrutPose, StrutPoseError, direction_on_free_body};
use crate::geometry::LEG_COUNT;
use crate::math::{Mat3, Mat6, Vec3, Vec6, skew};
use crate::model::{Base, Model};

/// Relative size of the net preload wrench (to `Σ|T_i|`, moments over the length scale)
/// accepted as balanced: round-off of the attachment points' coordinates.
pub const PRELOAD_BALANCE_TOLERANCE: f64 = 1e-9;

/// Why the dynamics have no value at a state.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// A leg passed through zero length.
    #[error(
        "leg {leg} passes through zero length ({})",
        if *turned {
            format!("its platform point went past its base point: length {length_m:.3e} m, axis turned more than 90 degrees")
        } else {
            format!("length {length_m:.3e} m, under {} of its equilibrium length", super::strut::COLLAPSE_FRACTION)
        }
    )]
    LegCollapsed {
        /// The leg, from 1.
        leg: usize,
        /// Its length (m).
        length_m: f64,
        /// Whether its axis turned past 90 degrees from its equilibrium direction.
        turned: bool,
    },
    /// A leg lies along its universal joint's first axis.
    #[error("leg {leg} has swung onto its universal joint's axis (gimbal lock)")]
    JointSingular {
        /// The leg, from 1.
        leg: usize,
    },
    /// The assembled mass matrix has no Cholesky factor.
    #[error("the assembled mass matrix is not positive definite")]
    MassNotPositiveDefinite,
}

/// A free body's pose: the world position of its reference material point and its rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position (m).
    pub position_m: Vec3,
    /// Rotation, body axes to world axes.
    pub rotation: UnitQuaternion<f64>,
}

/// The multibody state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Time (s).
    pub time_s: f64,
    /// The platform's pose, then the base's (the identity at `o` when the base is fixed).
    pub poses: [Pose; 2],
    /// Generalised speeds `ν` (only the first [`Hexapod::speeds_len`] are used).
    pub speeds: Speeds,
    /// Energy dissipated by the dampers since `t = 0` (J).
    pub dissipated_j: f64,
}

/// The assembled equations at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assembly {
    /// `M(q)` (leading `n x n` block).
    pub mass: MassMatrix,
    /// `Q(q, ν)`: leg forces and velocity-product terms.
    pub forces: Speeds,
    /// Kinetic energy (J).
    pub kinetic_j: f64,
    /// Strain energy of the legs (J).
    pub potential_j: f64,
    /// Power dissipated by the dampers (W).
    pub dissipation_w: f64,
    /// Each leg's length (m).
    pub lengths_m: [f64; LEG_COUNT],
    /// Each leg's length rate `L̇` (m/s).
    pub length_rates_m_per_s: [f64; LEG_COUNT],
}

/// The nonlinear multibody hexapod.
#[derive(Debug, Clone, PartialEq)]
pub struct Hexapod {
    platform: BodyInertia,
    base: Option<BodyInertia>,
    struts: [Strut; LEG_COUNT],
    reference_m: Vec3,
    /// Massless struts on a fixed base: the closed form applies (module doc).
    rigid: bool,
    /// Struts with bodies on a fixed base: their terms reduce to their platform points (module
    /// doc).
    fixed_base_struts: bool,
    /// Each strut's bodies about their joints (`None`: massless), for the fixed-base reduction.
    joint_inertias: [Option<JointInertia>; LEG_COUNT],
    /// The platform's inverse inertia in body axes, when it is positive definite (constant:
    /// `I_w⁻¹ = R I⁻¹ Rᵀ`).
    platform_inverse_inertia: Option<Mat3>,
    /// The uniform gravity field `g` (m/s², world axes; zero without gravity).
    gravity: Vec3,
    /// The strut bodies' weight potential `-Σ m_b g · x_b` at the nominal pose (J), subtracted so
    /// that the potential is zero there.
    potential_offset_j: f64,
    /// Each leg's elasticity beyond its axial strut (`None`: the strut is the whole leg).
    elastic: [Option<LegElasticity>; LEG_COUNT],
    /// The given modal damping, as a viscous link between base and platform.
    modal_damper: Option<ModalDamper>,
}

/// The links' generalised forces on the platform and the base, their strain energy (J) and the
/// power they dissipate (W).
#[derive(Debug, Default)]
struct LinkTerms {
    platform: Vec6,
    base: Vec6,
    potential_j: f64,
    power_w: f64,
}

/// The closed-form terms of a platform on a fixed base (module doc).
struct PlatformTerms {
    rotation: Mat3,
    /// `ρ = R c` (m).
    rho: Vec3,
    forces: Vec6,
    /// `Σ_i G_iᵀ M_s,i G_i`: the strut bodies' mass matrix (zero for massless struts).
    strut_mass: Mat6,
    kinetic_j: f64,
    potential_j: f64,
    dissipation_w: f64,
    lengths_m: [f64; LEG_COUNT],
    length_rates_m_per_s: [f64; LEG_COUNT],
}

impl Hexapod {
    /// The multibody model of a validated [`Model`]: its geometry, legs (with their strut
    /// masses), platform and base.
    pub fn try_new(model: &Model) -> Result<Self, MultibodyError> {
        Self::build(model, None)
    }

    /// [`Self::try_new`] with each beam strut's stiffness from its discretisation into
    /// `segments` rigid segments ([`super::segmented`]) instead of the beam's closed form: its
    /// linearisation converges to the equivalent model's `K` as `segments` grows.
    pub fn try_new_segmented(model: &Model, segments: usize) -> Result<Self, MultibodyError> {
        Self::build(model, Some(segments.max(1)))
    }

    fn build(model: &Model, segments: Option<usize>) -> Result<Self, MultibodyError> {
        let unsupported = |what: String| Err(MultibodyError::Unsupported(what));
        if !model.appendages.is_empty() {
            return unsupported("flexible appendages ([[appendages]])".into());
        }
        let gravity = model.gravity_m_per_s2;
        if gravity != Vec3::zeros() && matches!(model.base, Base::Free(_)) {
            return unsupported("gravity on a free base ([environment] gravity)".into());
        }
        for (i, leg) in model.legs.iter().enumerate() {
            if leg.loss_factor != 0.0 {
                return unsupported(format!("leg {}'s hysteretic loss factor", i + 1));
            }
        }
        let o = model.reference_m;
        let body = |b: &crate::inertia::RigidBody| BodyInertia {
            mass_kg: b.mass_kg,
            inertia_kg_m2: b.inertia_kg_m2,
            center_of_mass_m: b.center_of_mass_m - o,
        };
        let struts: [Strut; LEG_COUNT] =
            std::array::from_fn(|i| Strut::new(&model.geometry.legs()[i], &model.legs[i], &o));
        let mut force = Vec3::zeros();
        let mut moment = Vec3::zeros();
        let mut scale = 0.0;
        for s in &struts {
            let f = s.preload_n * s.equilibrium_unit;
            force += f;
            moment += s.platform_point_m.cross(&f);
            scale += s.preload_n.abs();
        }
        let length = model.geometry.length_scale_m(&o);
        if force.norm() > PRELOAD_BALANCE_TOLERANCE * scale
            || moment.norm() > PRELOAD_BALANCE_TOLERANCE * scale * length
        {
            return Err(MultibodyError::PreloadNotBalanced {
                force_n: force.norm(),
                moment_n_m: moment.norm(),
            });
        }
        let base = match &model.base {
            Base::Fixed => None,
            Base::Free(b) => Some(body(b)),
        };
        let massive = struts.iter().any(Strut::is_massive);
        let mut hexapod = Self {
            platform: body(&model.platform),
            platform_inverse_inertia: Cholesky::new(model.platform.inertia_kg_m2)
                .map(|c| c.inverse()),
            rigid: base.is_none() && !massive,
            // The closed form of strut bodies carries no weight: with gravity they take the
            // generic assembly.
            fixed_base_struts: base.is_none() && massive && gravity == Vec3::zeros(),
            joint_inertias: struts.map(|s| s.joint_inertia()),
            base,
            struts,
            reference_m: o,
            gravity,
            potential_offset_j: 0.0,
            elastic: Default::default(),
            modal_damper: model.modal_damping_matrix().and_then(ModalDamper::new),
        };
        if gravity != Vec3::zeros() {
            hexapod.carry_the_weight()?;
        }
        // Unloaded at the nominal pose, the elements leave the statics above as they are; their
        // beam-column part takes the tensions found there.
        hexapod.elastic = std::array::from_fn(|i| {
            let (s, leg, props) = (
                &hexapod.struts[i],
                &model.geometry.legs()[i],
                &model.legs[i],
            );
            let (k, t) = (s.stiffness_n_per_m, s.preload_n);
            match segments.and_then(|n| segmented_leg_stiffness(props, leg.length_m, t, n)) {
                Some((stiffness, geometric)) => {
                    LegElasticity::of_leg_matrices(leg, &stiffness, &geometric, k, t, &o)
                }
                None => LegElasticity::new(leg, props, k, t, &o),
            }
        });
        Ok(hexapod)
    }

    /// Adds to each leg's tension at the nominal pose its share of the bodies' weight, so that
    /// the nominal pose is the loaded equilibrium (module doc of [`super`]): with the tensions
    /// of the given preloads taken out, the generalised force at rest is the weights' `Q_w`
    /// alone, and the tensions `t` with `Σ_i t_i J_i = Q_w` (`J_i = ∂L̇_i/∂ν = [u_i; ρ_i × u_i]`,
    /// six legs, statically determinate) balance it. The potential is then measured from the
    /// nominal pose.
    fn carry_the_weight(&mut self) -> Result<(), MultibodyError> {
        let given = self.struts.each_ref().map(|s| s.preload_n);
        for s in &mut self.struts {
            s.preload_n = 0.0;
        }
        let rest = self.assemble_generic(&self.equilibrium())?;
        let q_w: Vec6 = rest.forces.fixed_rows::<6>(0).into_owned();
        let j = Mat6::from_fn(|r, i| {
            let s = &self.struts[i];
            let u = s.equilibrium_unit;
            if r < 3 {
                u[r]
            } else {
                s.platform_point_m.cross(&u)[r - 3]
            }
        });
        let t = j.lu().solve(&q_w).ok_or_else(|| {
            MultibodyError::Unsupported(
                "gravity on legs whose axes cannot carry the weight (singular statics)".into(),
            )
        })?;
        for (i, s) in self.struts.iter_mut().enumerate() {
            s.preload_n = given[i] + t[i];
        }
        self.potential_offset_j = self.assemble_generic(&self.equilibrium())?.potential_j;
        Ok(())
    }

    /// The elastic energy of a round-off motion, `½ Σ_i k_i (10⁻⁹ L_i)²` (J): energies below it
    /// are not resolved.
    pub fn round_off_energy_j(&self) -> f64 {
        self.struts
            .iter()
            .map(|s| 0.5 * s.stiffness_n_per_m * (1e-9 * s.equilibrium_length_m).powi(2))
            .sum()
    }

    /// The number of generalised speeds: 6 (fixed base) or 12 (free base).
    pub fn speeds_len(&self) -> usize {
        if self.base.is_some() { 12 } else { 6 }
    }

    /// Whether anything dissipates: a leg's damper or the modal damping.
    pub fn is_damped(&self) -> bool {
        self.modal_damper.is_some() || self.struts.iter().any(|s| s.damping_n_s_per_m != 0.0)
    }

    /// Whether the base is a free body.
    pub fn is_free_base(&self) -> bool {
        self.base.is_some()
    }

    /// The struts.
    pub fn struts(&self) -> &[Strut; LEG_COUNT] {
        &self.struts
    }

    /// The reference point `o` (m, platform frame).
    pub fn reference_m(&self) -> Vec3 {
        self.reference_m
    }

    /// The platform's inertia (its centre of mass from `o`).
    pub fn platform(&self) -> &BodyInertia {
        &self.platform
    }

    /// What the links beside the struts ([`super::link`]: the legs' elastic elements and the
    /// modal damper) exert with the platform at `platform` moving at `platform_twist` and the
    /// base at `base` moving at `base_twist`.
    fn link_terms(
        &self,
        platform: &Pose,
        base: &Pose,
        platform_twist: &Vec6,
        base_twist: &Vec6,
    ) -> LinkTerms {
        let mut out = LinkTerms::default();
        for e in self.elastic.iter().flatten() {
            let terms = e.terms(platform, base);
            out.platform += terms.platform;
            out.base += terms.base;
            out.potential_j += terms.potential_j;
        }
        if let Some(damper) = &self.modal_damper {
            let (on_platform, on_base, power) =
                damper.terms(platform, base, platform_twist, base_twist);
            out.platform += on_platform;
            out.base += on_base;
            out.power_w += power;
        }
        out
    }

    /// A free body's pose at equilibrium, and the fixed base's: at `o`, unrotated.
    fn rest_pose(&self) -> Pose {
        Pose {
            position_m: self.reference_m,
            rotation: UnitQuaternion::identity(),
        }
    }

    /// The equilibrium state at rest.
    pub fn equilibrium(&self) -> State {
        let pose = self.rest_pose();
        State {
            time_s: 0.0,
            poses: [pose; 2],
            speeds: Speeds::zeros(),
            dissipated_j: 0.0,
        }
    }

    /// Assembles `M`, `Q`, the energies and the leg lengths at `state` (module doc): in closed
    /// form on a fixed base, else by [`Self::assemble_generic`].
    pub fn assemble(&self, state: &State) -> Result<Assembly, DynamicsError> {
        if !(self.rigid || self.fixed_base_struts) {
            return self.assemble_generic(state);
        }
        let t = self.platform_terms(state)?;
        let mut mass = MassMatrix::zeros();
        mass.fixed_view_mut::<6, 6>(0, 0)
            .copy_from(&(self.platform_mass(&t) + t.strut_mass));
        let mut forces = Speeds::zeros();
        forces.fixed_rows_mut::<6>(0).copy_from(&t.forces);
        Ok(Assembly {
            mass,
            forces,
            kinetic_j: t.kinetic_j,
            potential_j: t.potential_j,
            dissipation_w: t.dissipation_w,
            lengths_m: t.lengths_m,
            length_rates_m_per_s: t.length_rates_m_per_s,
        })
    }

    /// The platform weight's potential from the nominal pose, `-W · (δ + (R - 1) c)` (J, `c`
    /// the centre of mass from `o`), with `(R - 1) c = 2 (w (q × c) + q × (q × c))` from the
    /// quaternion `(w, q)`: accurate to round-off relative to the motion, where `-W · x_c`
    /// less its nominal value would lose the digits of an oscillation's energy to those of the
    /// weight's.
    fn platform_weight_potential_j(&self, pose: &Pose) -> f64 {
        if self.gravity == Vec3::zeros() {
            return 0.0;
        }
        let c = &self.platform.center_of_mass_m;
        let (w, q) = (pose.rotation.w, pose.rotation.imag());
        let qc = q.cross(c);
        let turn = 2.0 * (w * qc + q.cross(&qc));
        let delta = pose.position_m - self.reference_m;
        -self.platform.mass_kg * self.gravity.dot(&(delta + turn))
    }

    /// The platform's own mass matrix `[[m 1, -m [ρ]×], [m [ρ]×, I_w - m [ρ]×²]]` (module doc).
    fn platform_mass(&self, t: &PlatformTerms) -> Mat6 {
        let m = self.platform.mass_kg;
        let inertia = self.platform.world_inertia(&t.rotation);
        let s = skew(&t.rho);
        let mut mass = Mat6::zeros();
        mass.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Mat3::identity() * m));
        mass.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-m * s));
        mass.fixed_view_mut::<3, 3>(3, 0).copy_from(&(m * s));
        mass.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(inertia - m * s * s));
        mass
    }

    /// The closed form of a platform on a fixed base, its struts' bodies reduced to their
    /// platform points (module doc).
    fn platform_terms(&self, state: &State) -> Result<PlatformTerms, DynamicsError> {
        let nu = &state.speeds;
        let pose = &state.poses[0];
        let r: Mat3 = pose.rotation.to_rotation_matrix().into_inner();
        let v = Vec3::new(nu[0], nu[1], nu[2]);
        let w = Vec3::new(nu[3], nu[4], nu[5]);
        let body = &self.platform;
        let m = body.mass_kg;
        let rho = r * body.center_of_mass_m;
        let a = m * w.cross(&w.cross(&rho));
        // I_w ω = R I Rᵀ ω.
        let iw = r * (body.inertia_kg_m2 * r.tr_mul(&w));
        let moment = rho.cross(&a) + w.cross(&iw);
        let weight = m * self.gravity;
        let weight_moment = rho.cross(&weight);
        let mut forces = Vec6::new(
            weight.x - a.x,
            weight.y - a.y,
            weight.z - a.z,
            weight_moment.x - moment.x,
            weight_moment.y - moment.y,
            weight_moment.z - moment.z,
        );
        let v_c = v + w.cross(&rho);
        let mut kinetic_j = 0.5 * m * v_c.norm_squared() + 0.5 * w.dot(&iw);
        let mut strut_mass = Mat6::zeros();
        let mut potential_j = self.platform_weight_potential_j(pose);
        let mut dissipation_w = 0.0;
        let mut lengths_m = [0.0; LEG_COUNT];
        let mut length_rates_m_per_s = [0.0; LEG_COUNT];
        for (i, strut) in self.struts.iter().enumerate() {
            let rho_i = r * strut.platform_point_m;
            let d = pose.position_m + rho_i - (self.reference_m + strut.base_point_m);
            let length = d.norm();
            // The checks of `StrutPose::try_new`, with the base's rotation the identity.
            let turned = d.dot(&strut.equilibrium_unit) <= 0.0;
            let short = length
                .partial_cmp(&(super::strut::COLLAPSE_FRACTION * strut.equilibrium_length_m))
                != Some(std::cmp::Ordering::Greater);
            if short || turned {
                return Err(DynamicsError::LegCollapsed {
                    leg: i + 1,
                    length_m: length,
                    turned,
                });
            }
            let u = d / length;
            if strut.joint_axis.cross(&u).norm_squared()
                < super::strut::JOINT_SINGULARITY * super::strut::JOINT_SINGULARITY
            {
                return Err(DynamicsError::JointSingular { leg: i + 1 });
            }
            let ru = rho_i.cross(&u);
            let rate = u.dot(&v) + ru.dot(&w);
            let f = strut.tension_n(length, rate);
            if let Some(inertia) = &self.joint_inertias[i] {
                let base = self.reference_m + strut.base_point_m;
                let pose = StrutPose::try_new(
                    strut,
                    &base,
                    &(base + d),
                    &strut.joint_axis,
                    &Mat3::identity(),
                )
                .map_err(|e| leg_error(i, e))?;
                let terms = inertia.platform_point_terms(
                    &pose,
                    &(v + w.cross(&rho_i)),
                    &w.cross(&w.cross(&rho_i)),
                );
                // Gᵀ M_s G and Gᵀ F with G = [1, -S], S = [ρ_i]× (module doc).
                let s = skew(&rho_i);
                let ms = terms.mass_kg * s;
                let mut block = strut_mass.fixed_view_mut::<3, 3>(0, 0);
                block += terms.mass_kg;
                let mut block = strut_mass.fixed_view_mut::<3, 3>(0, 3);
                block -= ms;
                let mut block = strut_mass.fixed_view_mut::<3, 3>(3, 0);
                block -= ms.transpose();
                let mut block = strut_mass.fixed_view_mut::<3, 3>(3, 3);
                block -= s * ms;
                let force = terms.force_n - f * u;
                let moment = rho_i.cross(&force);
                forces += Vec6::new(force.x, force.y, force.z, moment.x, moment.y, moment.z);
                kinetic_j += terms.kinetic_j;
            } else {
                forces -= Vec6::new(u.x, u.y, u.z, ru.x, ru.y, ru.z) * f;
            }
            potential_j += strut.potential_j(length);
            dissipation_w += strut.damping_n_s_per_m * rate * rate;
            lengths_m[i] = length;
            length_rates_m_per_s[i] = rate;
        }
        let twist = Vec6::new(v.x, v.y, v.z, w.x, w.y, w.z);
        let links = self.link_terms(pose, &self.rest_pose(), &twist, &Vec6::zeros());
        forces += links.platform;
        potential_j += links.potential_j;
        dissipation_w += links.power_w;
        Ok(PlatformTerms {
            rotation: r,
            rho,
            forces,
            strut_mass,
            kinetic_j,
            potential_j,
            dissipation_w,
            lengths_m,
            length_rates_m_per_s,
        })
    }

    /// The generic Kane assembly (module doc) for every model; [`Self::assemble`] gives the
    /// same terms, in closed form where it can.
    pub fn assemble_generic(&self, state: &State) -> Result<Assembly, DynamicsError> {
        self.assemble_terms(state, true)
    }

    /// The generic assembly, the kinetic energy only when `energy` (the rates do not need it).
    fn assemble_terms(&self, state: &State, energy: bool) -> Result<Assembly, DynamicsError> {
        let nu = &state.speeds;
        let [p_pose, b_pose] = &state.poses;
        let r_p: Mat3 = p_pose.rotation.to_rotation_matrix().into_inner();
        let mut mass = MassMatrix::zeros();
        let mut forces = Speeds::zeros();
        let mut kinetic_j = 0.0;
        let platform = self.platform.free_motion(p_pose.position_m, r_p, 0, nu);
        let g = &self.gravity;
        self.platform
            .accumulate(&platform, g, &mut mass, &mut forces);
        let mut potential_j = self.platform_weight_potential_j(p_pose) - self.potential_offset_j;
        if energy {
            kinetic_j += self.platform.kinetic_energy_j(&platform);
        }
        let r_b: Mat3 = match &self.base {
            Some(base) => {
                let r_b = b_pose.rotation.to_rotation_matrix().into_inner();
                let motion = base.free_motion(b_pose.position_m, r_b, 6, nu);
                base.accumulate(&motion, g, &mut mass, &mut forces);
                if energy {
                    kinetic_j += base.kinetic_energy_j(&motion);
                }
                r_b
            }
            None => Mat3::identity(),
        };
        let mut dissipation_w = 0.0;
        let mut lengths_m = [0.0; LEG_COUNT];
        let mut length_rates_m_per_s = [0.0; LEG_COUNT];
        for (i, strut) in self.struts.iter().enumerate() {
            let platform_point =
                PointMotion::on_free_body(p_pose.position_m, r_p * strut.platform_point_m, 0, nu);
            let (base_point, axis) = if self.base.is_some() {
                (
                    PointMotion::on_free_body(b_pose.position_m, r_b * strut.base_point_m, 6, nu),
                    direction_on_free_body(r_b * strut.joint_axis, 6, nu),
                )
            } else {
                (
                    PointMotion::fixed(self.reference_m + strut.base_point_m),
                    PointMotion::fixed(strut.joint_axis),
                )
            };
            let motion = strut
                .motion(&base_point, &platform_point, &axis, &r_b, nu)
                .map_err(|e| leg_error(i, e))?;
            let length = motion.pose.length_m;
            let rate = motion.length_rate_m_per_s;
            lengths_m[i] = length;
            length_rates_m_per_s[i] = rate;
            forces -= strut.tension_n(length, rate) * motion.length_jacobian.transpose();
            potential_j += strut.potential_j(length);
            dissipation_w += strut.damping_n_s_per_m * rate * rate;
            for (body, body_motion) in
                [(&strut.lower, &motion.lower), (&strut.upper, &motion.upper)]
            {
                if let (Some(body), Some(body_motion)) = (body, body_motion) {
                    body.accumulate(body_motion, g, &mut mass, &mut forces);
                    potential_j += body.weight_potential_j(body_motion, g);
                    if energy {
                        kinetic_j += body.kinetic_energy_j(body_motion);
                    }
                }
            }
        }
        // The links act on the platform and, with a free base, on the base.
        let free = self.base.is_some();
        let twist = |k: usize| Vec6::from_fn(|r, _| nu[6 * k + r]);
        let base_twist = if free { twist(1) } else { Vec6::zeros() };
        let links = self.link_terms(p_pose, b_pose, &twist(0), &base_twist);
        let mut platform = forces.fixed_rows_mut::<6>(0);
        platform += links.platform;
        if free {
            let mut base = forces.fixed_rows_mut::<6>(6);
            base += links.base;
        }
        potential_j += links.potential_j;
        dissipation_w += links.power_w;
        Ok(Assembly {
            mass,
            forces,
            kinetic_j,
            potential_j,
            dissipation_w,
            lengths_m,
            length_rates_m_per_s,
        })
    }

    /// `ν̇ = M⁻¹ Q` and the dissipated power at `state`.
    pub fn accelerations(&self, state: &State) -> Result<(Speeds, f64), DynamicsError> {
        self.accelerations_under(state, &Speeds::zeros())
    }

    /// `ν̇ = M⁻¹ (Q + load)` and the dampers' dissipated power at `state`, for the generalised
    /// external force `load` (the wrenches at `o`, world axes: [`super::simulation`]).
    pub fn accelerations_under(
        &self,
        state: &State,
        load: &Speeds,
    ) -> Result<(Speeds, f64), DynamicsError> {
        if self.fixed_base_struts {
            let t = self.platform_terms(state)?;
            let mass = self.platform_mass(&t) + t.strut_mass;
            let chol = Cholesky::new(mass).ok_or(DynamicsError::MassNotPositiveDefinite)?;
            let mut out = Speeds::zeros();
            out.fixed_rows_mut::<6>(0)
                .copy_from(&chol.solve(&(t.forces + load.fixed_rows::<6>(0))));
            return Ok((out, t.dissipation_w));
        }
        if self.rigid {
            // M⁻¹ = J⁻¹ diag(1/m, I_w⁻¹) J⁻ᵀ with J = [[1, -[ρ]×], [0, 1]], J⁻¹ = [[1, [ρ]×],
            // [0, 1]]: Newton-Euler at the centre of mass, no factorisation.
            let t = self.platform_terms(state)?;
            let inverse = self
                .platform_inverse_inertia
                .ok_or(DynamicsError::MassNotPositiveDefinite)?;
            let q = t.forces + load.fixed_rows::<6>(0);
            let q_f = Vec3::new(q[0], q[1], q[2]);
            let y_m = Vec3::new(q[3], q[4], q[5]) - t.rho.cross(&q_f);
            let z_m = t.rotation * (inverse * t.rotation.tr_mul(&y_m));
            let z_f = q_f / self.platform.mass_kg + t.rho.cross(&z_m);
            let mut out = Speeds::zeros();
            out.fixed_rows_mut::<3>(0).copy_from(&z_f);
            out.fixed_rows_mut::<3>(3).copy_from(&z_m);
            return Ok((out, t.dissipation_w));
        }
        let a = self.assemble_terms(state, false)?;
        Ok((self.solve(&a.mass, &(a.forces + load))?, a.dissipation_w))
    }

    /// Solves `M x = b` on the model's `n x n` block.
    pub fn solve(&self, mass: &MassMatrix, rhs: &Speeds) -> Result<Speeds, DynamicsError> {
        let mut out = Speeds::zeros();
        if self.base.is_some() {
            let chol = Cholesky::new(*mass).ok_or(DynamicsError::MassNotPositiveDefinite)?;
            out = chol.solve(rhs);
        } else {
            let m6: SMatrix<f64, 6, 6> = mass.fixed_view::<6, 6>(0, 0).into_owned();
            let b6: SVector<f64, 6> = rhs.fixed_rows::<6>(0).into_owned();
            let chol = Cholesky::new(m6).ok_or(DynamicsError::MassNotPositiveDefinite)?;
            out.fixed_rows_mut::<6>(0).copy_from(&chol.solve(&b6));
        }
        Ok(out)
    }

    /// The state just after the impulse `impulse` (generalised: `[platform wrench; base
    /// wrench]` at `o`, N s and N m s) from rest at equilibrium: `ν = M⁻¹ impulse`.
    pub fn impulse_state(&self, impulse: &Speeds) -> Result<State, DynamicsError> {
        let mut state = self.equilibrium();
        let a = self.assemble(&state)?;
        state.speeds = self.solve(&a.mass, impulse)?;
        Ok(state)
    }

    /// Total energy `T + V` at `state` (J), without the dampers' work.
    pub fn energy_j(&self, state: &State) -> Result<f64, DynamicsError> {
        let a = self.assemble(state)?;
        Ok(a.kinetic_j + a.potential_j)
    }

    /// The platform's displacement from equilibrium at `o`: `[x_P - o; log R_P]` for a fixed
    /// base; for a free base, relative to the base in base axes, `[R_Bᵀ (x_P - x_B); log(R_Bᵀ
    /// R_P)]` (m, rad).
    pub fn displacement(&self, state: &State) -> Vec6 {
        let [p, b] = &state.poses;
        let (translation, rotation) = if self.base.is_some() {
            let inv = b.rotation.inverse();
            (
                inv * (p.position_m - b.position_m),
                rotation::log(&(inv * p.rotation)),
            )
        } else {
            (p.position_m - self.reference_m, rotation::log(&p.rotation))
        };
        Vec6::new(
            translation.x,
            translation.y,
            translation.z,
            rotation.x,
            rotation.y,
            rotation.z,
        )
    }

    /// Each leg's axial force `f_i = T_i + k_i (L_i - L_i,eq) + c_i L̇_i` (N, tension positive)
    /// at an assembled state.
    pub fn leg_forces_n(&self, assembly: &Assembly) -> [f64; LEG_COUNT] {
        std::array::from_fn(|i| {
            self.struts[i].tension_n(assembly.lengths_m[i], assembly.length_rates_m_per_s[i])
        })
    }

    /// The configuration `q = [δ_P; θ_P; δ_B; θ_B]` of a state (`x = o + δ`, `θ = log R`; the
    /// base's entries zero on a fixed base): the inverse of [`Self::state_at`].
    pub fn coordinates(&self, state: &State) -> Speeds {
        let mut q = Speeds::zeros();
        for k in 0..self.speeds_len() / 6 {
            let pose = &state.poses[k];
            q.fixed_rows_mut::<3>(6 * k)
                .copy_from(&(pose.position_m - self.reference_m));
            q.fixed_rows_mut::<3>(6 * k + 3)
                .copy_from(&rotation::log(&pose.rotation));
        }
        q
    }

    /// The state at the configuration `q = [δ_P; θ_P; δ_B; θ_B]` (`x = o + δ`, `R = exp(θ)`),
    /// with speeds `speeds`: the coordinates of the linearisation.
    pub fn state_at(&self, q: &Speeds, speeds: &Speeds) -> State {
        let mut state = self.equilibrium();
        let bodies = self.speeds_len() / 6;
        for k in 0..bodies {
            let delta = q.fixed_rows::<3>(6 * k).into_owned();
            let theta = q.fixed_rows::<3>(6 * k + 3).into_owned();
            state.poses[k] = Pose {
                position_m: self.reference_m + delta,
                rotation: rotation::exp(&theta),
            };
        }
        state.speeds = *speeds;
        state
    }

    /// A one-line description of a state (for error messages).
    pub fn describe(&self, state: &State) -> String {
        let x = self.displacement(state);
        let n = self.speeds_len();
        let speeds: Vec<String> = state
            .speeds
            .iter()
            .take(n)
            .map(|v| format!("{v:.3e}"))
            .collect();
        format!(
            "displacement [{:.3e}, {:.3e}, {:.3e}] m, rotation [{:.3e}, {:.3e}, {:.3e}] rad, speeds [{}]",
            x[0],
            x[1],
            x[2],
            x[3],
            x[4],
            x[5],
            speeds.join(", ")
        )
    }
}

/// The dynamics' error for leg `i` (from 0) whose configuration does not exist.
fn leg_error(i: usize, e: StrutPoseError) -> DynamicsError {
    match e {
        StrutPoseError::Collapsed { length_m, turned } => DynamicsError::LegCollapsed {
            leg: i + 1,
            length_m,
            turned,
        },
        StrutPoseError::JointSingular => DynamicsError::JointSingular { leg: i + 1 },
    }
}

impl Default for Pose {
    fn default() -> Self {
        Self {
            position_m: Vec3::zeros(),
            rotation: UnitQuaternion::identity(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::leg::{StrutBody, StrutMass};
    use approx::assert_relative_eq;

    /// Fixed-base hexapods with strut bodies under an off-centre platform with dampers: the
    /// default rods, and unequal general bodies (off-axis centres of mass, full inertia tensors).
    fn models() -> Vec<Model> {
        let mut model = Model::athena();
        model.platform.center_of_mass_m += Vec3::new(0.03, -0.02, 0.05);
        for leg in &mut model.legs {
            leg.damping_n_s_per_m = 150.0;
        }
        let rods = super::super::strut::with_leg_mass_ratio(&model, 0.05).unwrap();
        let mut general = model;
        for (i, leg) in general.legs.iter_mut().enumerate() {
            let k = i as f64;
            let inertia =
                |a: f64| Mat3::new(a, 1e-4, 2e-4, 1e-4, 1.2 * a, -1e-4, 2e-4, -1e-4, 0.3 * a);
            leg.strut = StrutMass::Bodies {
                lower: StrutBody {
                    mass_kg: 0.08 + 0.01 * k,
                    inertia_kg_m2: inertia(2e-3),
                    center_of_mass_m: Vec3::new(0.01, -0.005, 0.15),
                },
                upper: StrutBody {
                    mass_kg: 0.05 + 0.02 * k,
                    inertia_kg_m2: inertia(1e-3 * (1.0 + k)),
                    center_of_mass_m: Vec3::new(-0.004, 0.006, -0.2),
                },
            };
        }
        vec![rods, general]
    }

    #[test]
    fn strut_bodies_on_a_fixed_base_reduce_to_the_generic_assembly() {
        // Near equilibrium, and swung far enough that the universal joints' spin (κ = a·u /
        // |a × u|) is not small.
        for (model, scale) in models()
            .into_iter()
            .flat_map(|m| [(m.clone(), 0.02), (m, 0.2)])
        {
            let hexapod = Hexapod::try_new(&model).unwrap();
            assert!(hexapod.fixed_base_struts && !hexapod.rigid);
            let q = Speeds::from_fn(|i, _| {
                if i < 6 {
                    scale * ((i as f64) * 1.7 + 0.3).sin()
                } else {
                    0.0
                }
            });
            let nu = Speeds::from_fn(|i, _| {
                if i < 6 {
                    0.9 * ((i as f64) * 2.3 + 1.1).cos()
                } else {
                    0.0
                }
            });
            let state = hexapod.state_at(&q, &nu);
            let fast = hexapod.assemble(&state).unwrap();
            let generic = hexapod.assemble_generic(&state).unwrap();
            assert!((fast.mass - generic.mass).amax() < 1e-13 * generic.mass.amax());
            assert!((fast.forces - generic.forces).amax() < 1e-11 * generic.forces.amax());
            // The velocity products alone, the legs' forces (which dominate Q) removed.
            let mut springless = hexapod.clone();
            for strut in &mut springless.struts {
                strut.stiffness_n_per_m = 0.0;
                strut.preload_n = 0.0;
                strut.damping_n_s_per_m = 0.0;
            }
            let fast_vp = springless.assemble(&state).unwrap().forces;
            let generic_vp = springless.assemble_generic(&state).unwrap().forces;
            assert!(generic_vp.amax() > 1.0, "velocity products {generic_vp}");
            assert!((fast_vp - generic_vp).amax() < 1e-13 * generic_vp.amax());
            assert_relative_eq!(fast.kinetic_j, generic.kinetic_j, max_relative = 1e-13);
            assert_relative_eq!(fast.potential_j, generic.potential_j, max_relative = 1e-11);
            assert_relative_eq!(
                fast.dissipation_w,
                generic.dissipation_w,
                max_relative = 1e-12
            );
            for i in 0..LEG_COUNT {
                assert_relative_eq!(
                    fast.lengths_m[i],
                    generic.lengths_m[i],
                    max_relative = 1e-15
                );
                assert_relative_eq!(
                    fast.length_rates_m_per_s[i],
                    generic.length_rates_m_per_s[i],
                    max_relative = 1e-12
                );
            }
            let load = Speeds::from_fn(|i, _| if i < 6 { 3.0 - i as f64 } else { 0.0 });
            let (a, p) = hexapod.accelerations_under(&state, &load).unwrap();
            let expected = hexapod
                .solve(&generic.mass, &(generic.forces + load))
                .unwrap();
            assert!((a - expected).amax() < 1e-11 * expected.amax());
            assert_relative_eq!(p, generic.dissipation_w, max_relative = 1e-12);
        }
    }
}
