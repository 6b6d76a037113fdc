//! One physical strut: a lower body (cylinder) on a universal joint at the base point, an upper
//! body (rod) on a spherical joint at the platform point, and a prismatic joint between them
//! carrying the axial spring and damper (a Simscape or Adams Stewart-platform leg, "UPS").
//!
//! # Kinematics (exact inverse kinematics from the two attachment points)
//!
//! With `B`, `P` the world positions of the base and platform points and `a` the universal
//! joint's first axis (fixed in the base body, perpendicular to the leg at equilibrium):
//!
//! ```text
//! d = P - B,  L = |d|,  u = d / L                        leg vector, length, unit vector
//! x = (a × u) / |a × u|,  y = u × x,  z = u              strut frame R_s = [x y z]
//! ```
//!
//! `x` is the joint's cross axis (fixed in the strut, perpendicular to `a` and `u`), so `R_s` is
//! exactly the orientation the universal joint allows; the prismatic joint gives both bodies this
//! orientation. At equilibrium, with `a = y_L`, `R_s` is the leg frame `{L_i}`. Rates:
//!
//! ```text
//! L̇ = u·ḋ,   u̇ = (ḋ - u L̇) / L,   ṅ = ȧ × u + a × u̇    (n = a × u)
//! s = y·ṅ / |n|                      spin about the leg (ẋ·y), zero to first order at equilibrium
//! ω = u × u̇ + s u                    the struts' angular velocity
//! L̈ = u̇·ḋ + u·d̈,   ü = (d̈ - 2 u̇ L̇ - u L̈) / L,   n̈ = ä × u + 2 ȧ × u̇ + a × ü
//! ṡ = (ẏ·ṅ + y·n̈) / |n| - s (x·ṅ) / |n|,   ẏ = ω × y
//! ω̇ = u × ü + ṡ u + s u̇
//! ```
//!
//! A body whose centre of mass sits at `ρ = R_s c` from its joint (`c` in the leg frame) moves
//! with `v = v_joint + ω × ρ`, `a = a_joint + ω̇ × ρ + ω × (ω × ρ)`.
//!
//! # Force law
//!
//! The prismatic joint carries `f = T + k (L - L_eq) + c L̇` (tension positive, N): preload `T`,
//! stiffness `k` (N/m, the leg's axial stiffness at its equilibrium length `L_eq`, held constant),
//! damper `c` (N s/m). Its power is `-f L̇`, so its generalised force is `-f ∂L̇/∂ν` whatever the
//! struts weigh; its potential `V = T (L - L_eq) + ½ k (L - L_eq)²` is zero at equilibrium.
//!
//! # Mass
//!
//! The two bodies and the default mass model are the leg's ([`crate::leg::strut_mass`]).
//!
//! # On a fixed base: the strut seen from its platform point
//!
//! With the base fixed, `B` and `a` are constant and the strut's whole motion is a function of
//! its platform point `P` alone. In the strut frame (primes: `v' = R_sᵀ v`) `u = e_z` and
//! `a' = (0, |n|, a·u)` (`x ⊥ a`), and the rates above reduce to
//!
//! ```text
//! ω' = W v'_P,   W = (1/L) [0 -1 0; 1 0 0; κ 0 0],   κ = (a·u) / |a × u|     (s = κ ω'_y)
//! α' = ( -(v̇'_y - v'_y L̇/L)/L,  (v̇'_x - v'_x L̇/L)/L,  κ̇ v'_x/L + κ α'_y )
//! v̇' = a'_P - ω' × v'_P,   L̇ = v'_z,   κ̇ = (1 + κ²) v'_y / L
//! ```
//!
//! (`α = R_s α'`: the frame turns at `ω`; `a_P` is the point's velocity-product acceleration).
//! The lower body turns about the fixed base joint, the upper one moves with `P` and turns about
//! it, so with `m_u` and `c` the upper body's mass and centre of mass from `P`, and
//! `I_j = Σ_b (I_b - m_b [c_b]×²)` both bodies' inertia about their joints (constant in the
//! strut frame, computed once: [`JointInertia`]), the two bodies' kinetic energy and Kane terms
//! (see [`super::body`]) collapse onto the point's three speeds:
//!
//! ```text
//! T_s = ½ m_u |v'|² + m_u v'·(ω' × c) + ½ ω'ᵀ I_j ω' = ½ v'ᵀ M' v'
//! M'  = m_u 1 - m_u ([c]× W + ([c]× W)ᵀ) + Wᵀ I_j W
//! F'  = -f - Wᵀ n,   f = m_u (a'_P + α' × c + ω' × (ω' × c)),   n = I_j α' + ω' × I_j ω' + m_u c × a'_P
//! M_s = R_s M' R_sᵀ,   F_s = R_s F'
//! ```
//!
//! (`f` is the upper body's inertial force, `n` both bodies' inertial moment about their joints).
//! They enter the platform's equations through `G = ∂v_P/∂ν = [1, -[ρ_P]×]` as `Gᵀ M_s G` and
//! `Gᵀ F_s` ([`super::dynamics`]): the terms the generic assembly forms from 12-column
//! Jacobians, at 3x3 cost.
//!
//! # Small motions
//!
//! [`Strut::small_motion_mass_matrix`] is the strut's exact contribution to the mass matrix for
//! small motions about equilibrium, from its kinetic energy alone
//! ([`crate::leg::strut_mass::small_motion_mass_matrix`]): an independent check of the
//! linearised multibody model.

use nalgebra::SMatrix;

use super::body::{BodyInertia, BodyJacobian, MassMatrix, PointJacobian, PointMotion, Speeds};
use crate::geometry::{LegGeometry, leg_frame};
use crate::leg::strut_mass::small_motion_mass_matrix;
use crate::leg::{LegProperties, StrutMass};
use crate::math::{Mat3, Vec3, Vec6, skew};

/// `|a × u|` below this means the leg has swung onto the universal joint's axis (gimbal lock):
/// the joint cannot follow. `1e-6` is a swing within 0.06 mrad of 90 degrees.
pub const JOINT_SINGULARITY: f64 = 1e-6;

/// A leg shorter than this fraction of its equilibrium length has collapsed (its direction is
/// lost as it passes through zero length). `1e-3` is far outside any elastic motion.
pub const COLLAPSE_FRACTION: f64 = 1e-3;

/// One strut of the multibody model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Strut {
    /// Base point relative to the reference point, base-body axes at equilibrium (m).
    pub base_point_m: Vec3,
    /// Platform point relative to the reference point, platform axes (m).
    pub platform_point_m: Vec3,
    /// The universal joint's first axis (unit, base-body axes): `y` of the leg frame.
    pub joint_axis: Vec3,
    /// The leg's unit vector at equilibrium.
    pub equilibrium_unit: Vec3,
    /// Length at equilibrium `L_eq` (m).
    pub equilibrium_length_m: f64,
    /// Axial stiffness `k` (N/m).
    pub stiffness_n_per_m: f64,
    /// Axial damper `c` (N s/m).
    pub damping_n_s_per_m: f64,
    /// Tension at equilibrium `T` (N).
    pub preload_n: f64,
    /// The lower body in the leg frame, its centre of mass from the base joint; `None` if
    /// massless.
    pub lower: Option<BodyInertia>,
    /// The upper body in the leg frame, its centre of mass from the platform joint.
    pub upper: Option<BodyInertia>,
}

/// The model with every strut of the default mass model, each weighing `ratio` times the
/// platform (the paper's "actuator-to-mirror mass ratio"; the six together weigh `6 ratio`).
/// `ratio` must lie in `(0, 1]`.
pub fn with_leg_mass_ratio(
    model: &crate::model::Model,
    ratio: f64,
) -> Result<crate::model::Model, super::MultibodyError> {
    if !(ratio > 0.0 && ratio <= 1.0) {
        return Err(super::MultibodyError::MassRatio { ratio });
    }
    let mut out = model.clone();
    let mass_kg = ratio * model.platform.mass_kg;
    for leg in &mut out.legs {
        leg.strut = StrutMass::SlenderRods { mass_kg };
    }
    Ok(out)
}

impl Strut {
    /// The strut of a leg (geometry at equilibrium, properties) about the reference point.
    pub fn new(leg: &LegGeometry, properties: &LegProperties, reference_m: &Vec3) -> Self {
        let frame = leg_frame(&leg.unit);
        let [lower, upper] = properties.strut.bodies(leg.length_m);
        Self {
            base_point_m: leg.base_point_m - reference_m,
            platform_point_m: leg.platform_point_m - reference_m,
            joint_axis: frame.matrix().column(1).into_owned(),
            equilibrium_unit: leg.unit,
            equilibrium_length_m: leg.length_m,
            stiffness_n_per_m: properties.axial.stiffness_n_per_m(leg.length_m),
            damping_n_s_per_m: properties.damping_n_s_per_m,
            preload_n: properties.preload_n,
            lower,
            upper,
        }
    }

    /// Whether either body has mass.
    pub fn is_massive(&self) -> bool {
        self.lower.is_some() || self.upper.is_some()
    }

    /// The tension `f = T + k (L - L_eq) + c L̇` (N).
    pub fn tension_n(&self, length_m: f64, length_rate_m_per_s: f64) -> f64 {
        self.preload_n
            + self.stiffness_n_per_m * (length_m - self.equilibrium_length_m)
            + self.damping_n_s_per_m * length_rate_m_per_s
    }

    /// The spring's potential `T (L - L_eq) + ½ k (L - L_eq)²` (J), zero at equilibrium.
    pub fn potential_j(&self, length_m: f64) -> f64 {
        let e = length_m - self.equilibrium_length_m;
        self.preload_n * e + 0.5 * self.stiffness_n_per_m * e * e
    }

    /// The strut's exact mass matrix for small motions about equilibrium, in the speeds
    /// `[ν_P; ν_B]` (the base block zero for a fixed base), from its kinetic energy
    /// ([`crate::leg::strut_mass::small_motion_mass_matrix`]).
    pub fn small_motion_mass_matrix(&self, free_base: bool) -> MassMatrix {
        small_motion_mass_matrix(
            &self.platform_point_m,
            &self.base_point_m,
            [self.lower, self.upper],
            free_base,
        )
    }
}

/// The strut's configuration from its two end points and the joint axis (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrutPose {
    /// `L` (m).
    pub length_m: f64,
    /// `u`.
    pub unit: Vec3,
    /// `a` (world).
    pub axis: Vec3,
    /// `|a × u|`.
    pub cross_norm: f64,
    /// `R_s = [x y z]`, strut (leg-frame) axes to world axes.
    pub frame: Mat3,
}

/// Why a strut's configuration does not exist.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StrutPoseError {
    /// The leg is shorter than [`COLLAPSE_FRACTION`] of its equilibrium length, or has turned
    /// more than 90 degrees from its equilibrium direction: it passed through zero length.
    Collapsed {
        /// Its length (m).
        length_m: f64,
        /// Whether it turned past 90 degrees (rather than shrinking below the fraction).
        turned: bool,
    },
    /// The leg lies along the universal joint's first axis.
    JointSingular,
}

impl StrutPose {
    /// The configuration for base point `base_m`, platform point `platform_m` and joint axis
    /// `axis` (world), or why there is none.
    pub fn try_new(
        strut: &Strut,
        base_m: &Vec3,
        platform_m: &Vec3,
        axis: &Vec3,
        base_rotation: &Mat3,
    ) -> Result<Self, StrutPoseError> {
        let d = platform_m - base_m;
        let length_m = d.norm();
        let turned = d.dot(&(base_rotation * strut.equilibrium_unit)) <= 0.0;
        let short = length_m.partial_cmp(&(COLLAPSE_FRACTION * strut.equilibrium_length_m))
            != Some(std::cmp::Ordering::Greater);
        if short || turned {
            return Err(StrutPoseError::Collapsed { length_m, turned });
        }
        let unit = d / length_m;
        let n = axis.cross(&unit);
        let cross_norm = n.norm();
        if cross_norm < JOINT_SINGULARITY {
            return Err(StrutPoseError::JointSingular);
        }
        let x = n / cross_norm;
        let y = unit.cross(&x);
        Ok(Self {
            length_m,
            unit,
            axis: *axis,
            cross_norm,
            frame: Mat3::from_columns(&[x, y, unit]),
        })
    }

    /// The rates (module doc) for end-point velocities and axis rates given as `C` columns
    /// (one column: a motion; twelve: the Jacobians with respect to the speeds). All are linear.
    pub fn rates<const C: usize>(
        &self,
        base_rate: &SMatrix<f64, 3, C>,
        platform_rate: &SMatrix<f64, 3, C>,
        axis_rate: &SMatrix<f64, 3, C>,
    ) -> StrutRates<C> {
        let u = self.unit;
        let d_rate = platform_rate - base_rate;
        let length_rate = u.transpose() * d_rate;
        let unit_rate = (d_rate - u * length_rate) / self.length_m;
        let cross_rate = -skew(&u) * axis_rate + skew(&self.axis) * unit_rate;
        let y = self.frame.column(1).into_owned();
        let spin = y.transpose() * cross_rate / self.cross_norm;
        let angular_velocity = skew(&u) * unit_rate + u * spin;
        StrutRates {
            d_rate,
            axis_rate: *axis_rate,
            length_rate,
            unit_rate,
            cross_rate,
            spin,
            angular_velocity,
        }
    }

    /// The angular acceleration `ω̇` of the strut for the end-point relative acceleration
    /// `d_acc` (`P̈ - B̈`) and axis acceleration `axis_acc` (module doc).
    pub fn angular_acceleration(
        &self,
        rates: &StrutRates<1>,
        d_acc: &Vec3,
        axis_acc: &Vec3,
    ) -> Vec3 {
        let u = self.unit;
        let x = self.frame.column(0).into_owned();
        let y = self.frame.column(1).into_owned();
        let d_rate = rates.d_rate.column(0).into_owned();
        let a_rate = rates.axis_rate.column(0).into_owned();
        let l_rate = rates.length_rate[0];
        let u_rate = rates.unit_rate.column(0).into_owned();
        let n_rate = rates.cross_rate.column(0).into_owned();
        let spin = rates.spin[0];
        let omega = rates.angular_velocity.column(0).into_owned();
        let l_acc = u_rate.dot(&d_rate) + u.dot(d_acc);
        let u_acc = (d_acc - 2.0 * l_rate * u_rate - l_acc * u) / self.length_m;
        let n_acc = axis_acc.cross(&u) + 2.0 * a_rate.cross(&u_rate) + self.axis.cross(&u_acc);
        let y_rate = omega.cross(&y);
        let spin_rate = (y_rate.dot(&n_rate) + y.dot(&n_acc)) / self.cross_norm
            - spin * x.dot(&n_rate) / self.cross_norm;
        u.cross(&u_acc) + spin_rate * u + spin * u_rate
    }
}

/// A strut's rates for `C` motions (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrutRates<const C: usize> {
    /// `ḋ` (m/s).
    pub d_rate: SMatrix<f64, 3, C>,
    /// `ȧ` (1/s).
    pub axis_rate: SMatrix<f64, 3, C>,
    /// `L̇` (m/s).
    pub length_rate: SMatrix<f64, 1, C>,
    /// `u̇` (1/s).
    pub unit_rate: SMatrix<f64, 3, C>,
    /// `ṅ` (1/s).
    pub cross_rate: SMatrix<f64, 3, C>,
    /// `s` (rad/s).
    pub spin: SMatrix<f64, 1, C>,
    /// `ω` (rad/s).
    pub angular_velocity: SMatrix<f64, 3, C>,
}

/// The motion of one strut: its pose, length rate and its two bodies' motions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrutMotion {
    /// The configuration.
    pub pose: StrutPose,
    /// `∂L̇/∂ν`.
    pub length_jacobian: SMatrix<f64, 1, { super::body::MAX_SPEEDS }>,
    /// `L̇` (m/s).
    pub length_rate_m_per_s: f64,
    /// The lower body's motion (when it has mass).
    pub lower: Option<super::body::BodyMotion>,
    /// The upper body's motion (when it has mass).
    pub upper: Option<super::body::BodyMotion>,
}

impl Strut {
    /// The strut's motion from its end points' and joint axis's motions (each a
    /// [`PointMotion`]; for the axis, position is the axis direction).
    pub fn motion(
        &self,
        base: &PointMotion,
        platform: &PointMotion,
        axis: &PointMotion,
        base_rotation: &Mat3,
        speeds: &Speeds,
    ) -> Result<StrutMotion, StrutPoseError> {
        let pose = StrutPose::try_new(
            self,
            &base.position_m,
            &platform.position_m,
            &axis.position_m,
            base_rotation,
        )?;
        let length_jacobian = pose.unit.transpose() * (platform.jacobian - base.jacobian);
        let length_rate_m_per_s = (length_jacobian * speeds)[0];
        let (mut lower, mut upper) = (None, None);
        if self.is_massive() {
            let jac = pose.rates(&base.jacobian, &platform.jacobian, &axis.jacobian);
            let now = pose.rates(
                &base.velocity_m_per_s,
                &platform.velocity_m_per_s,
                &axis.velocity_m_per_s,
            );
            let alpha = pose.angular_acceleration(
                &now,
                &(platform.bias_m_per_s2 - base.bias_m_per_s2),
                &axis.bias_m_per_s2,
            );
            let omega = now.angular_velocity.column(0).into_owned();
            let body_motion = |body: &BodyInertia, joint: &PointMotion| {
                let rho = pose.frame * body.center_of_mass_m;
                let mut jacobian = BodyJacobian::zeros();
                jacobian
                    .fixed_view_mut::<3, { super::body::MAX_SPEEDS }>(0, 0)
                    .copy_from(&(joint.jacobian - skew(&rho) * jac.angular_velocity));
                jacobian
                    .fixed_view_mut::<3, { super::body::MAX_SPEEDS }>(3, 0)
                    .copy_from(&jac.angular_velocity);
                let a_c = joint.bias_m_per_s2 + alpha.cross(&rho) + omega.cross(&omega.cross(&rho));
                let bias = Vec6::new(a_c.x, a_c.y, a_c.z, alpha.x, alpha.y, alpha.z);
                super::body::BodyMotion {
                    rotation: pose.frame,
                    center_of_mass_m: joint.position_m + rho,
                    jacobian,
                    twist: jacobian * speeds,
                    bias,
                }
            };
            lower = self.lower.as_ref().map(|b| body_motion(b, base));
            upper = self.upper.as_ref().map(|b| body_motion(b, platform));
        }
        Ok(StrutMotion {
            pose,
            length_jacobian,
            length_rate_m_per_s,
            lower,
            upper,
        })
    }
}

/// A strut's bodies' Kane terms on a fixed base, reduced to its platform point's velocity
/// (module doc, "On a fixed base").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointTerms {
    /// `M_s` (kg): the bodies' kinetic energy is `½ v_Pᵀ M_s v_P`.
    pub mass_kg: Mat3,
    /// `F_s` (N): the bodies' velocity-product forces, conjugate to `v_P`.
    pub force_n: Vec3,
    /// The bodies' kinetic energy (J).
    pub kinetic_j: f64,
}

/// A strut's two bodies as one inertia about their joints, constant in the strut frame (module
/// doc, "On a fixed base").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointInertia {
    /// The upper body's mass `m_u` (kg).
    pub upper_mass_kg: f64,
    /// The upper body's centre of mass from the platform joint `c`, strut frame (m).
    pub upper_center_m: Vec3,
    /// `I_j = Σ_b (I_b - m_b [c_b]×²)`: both bodies' inertia about their joints, strut frame
    /// (kg m²).
    pub inertia_kg_m2: Mat3,
}

impl Strut {
    /// The strut's bodies as one inertia about their joints; `None` for a massless strut.
    pub fn joint_inertia(&self) -> Option<JointInertia> {
        if !self.is_massive() {
            return None;
        }
        let about_joint = |b: &BodyInertia| {
            let c = skew(&b.center_of_mass_m);
            b.inertia_kg_m2 - b.mass_kg * c * c
        };
        Some(JointInertia {
            upper_mass_kg: self.upper.map_or(0.0, |b| b.mass_kg),
            upper_center_m: self.upper.map_or(Vec3::zeros(), |b| b.center_of_mass_m),
            inertia_kg_m2: self.lower.as_ref().map_or(Mat3::zeros(), about_joint)
                + self.upper.as_ref().map_or(Mat3::zeros(), about_joint),
        })
    }
}

impl JointInertia {
    /// The Kane terms of the strut's bodies on a fixed base (module doc), at the configuration
    /// `pose`, with the platform point moving at `velocity` (m/s) with the velocity-product
    /// acceleration `bias` (m/s²), world axes.
    pub fn platform_point_terms(
        &self,
        pose: &StrutPose,
        velocity: &Vec3,
        bias: &Vec3,
    ) -> PointTerms {
        let r = &pose.frame;
        let l = pose.length_m;
        let kappa = pose.axis.dot(&pose.unit) / pose.cross_norm;
        let v = r.tr_mul(velocity);
        let a_p = r.tr_mul(bias);
        let w = Mat3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, kappa, 0.0, 0.0) / l;
        let omega = w * v;
        let v_rate = a_p - omega.cross(&v);
        let l_rate = v.z;
        let kappa_rate = (1.0 + kappa * kappa) * v.y / l;
        let alpha_y = (v_rate.x - v.x * l_rate / l) / l;
        let alpha = Vec3::new(
            -(v_rate.y - v.y * l_rate / l) / l,
            alpha_y,
            kappa_rate * v.x / l + kappa * alpha_y,
        );
        let m = self.upper_mass_kg;
        let c = self.upper_center_m;
        let inertia = &self.inertia_kg_m2;
        let cw = m * skew(&c) * w;
        let mass = Mat3::from_diagonal_element(m) - cw - cw.transpose() + w.tr_mul(&(inertia * w));
        let f = m * (a_p + alpha.cross(&c) + omega.cross(&omega.cross(&c)));
        let i_omega = inertia * omega;
        let n = inertia * alpha + omega.cross(&i_omega) + m * c.cross(&a_p);
        let force = -(f + w.tr_mul(&n));
        PointTerms {
            mass_kg: r * mass * r.transpose(),
            force_n: r * force,
            kinetic_j: 0.5 * m * v.norm_squared()
                + m * v.dot(&omega.cross(&c))
                + 0.5 * omega.dot(&i_omega),
        }
    }
}

/// The motion of a direction `a` fixed in a free body whose speeds start at `column`: `ȧ = ω × a`,
/// bias `ω × (ω × a)` (a [`PointMotion`] whose position is the direction).
pub fn direction_on_free_body(direction: Vec3, column: usize, speeds: &Speeds) -> PointMotion {
    let mut jacobian = PointJacobian::zeros();
    jacobian
        .fixed_view_mut::<3, 3>(0, column + 3)
        .copy_from(&(-skew(&direction)));
    let omega = speeds.fixed_rows::<3>(column + 3).into_owned();
    PointMotion {
        position_m: direction,
        jacobian,
        velocity_m_per_s: jacobian * speeds,
        bias_m_per_s2: omega.cross(&omega.cross(&direction)),
    }
}
