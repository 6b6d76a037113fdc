//! The assembled linear model: every term of `K` and `M` of the platform on its legs, built in
//! one place from a geometry, the legs' properties, the platform and the loads. Every analysis
//! (`analyze`, the state space, `spacecraft`, `check`, Monte Carlo, sweeps, sensitivities,
//! poses and the workspace) takes its matrices from here.
//!
//! # Terms
//!
//! At the reference point `o`, platform frame, DOF order `[x, y, z, rx, ry, rz]`:
//!
//! ```text
//! K = K_axial + K_bending + K_joints + K_G
//! M = M_platform + Σᵢ M_strut,i
//! ```
//!
//! * `K_axial`, `K_bending`, `K_joints`: each leg's leg-frame stiffness
//!   ([`crate::leg::LegProperties::leg_frame_parts`]) rotated into `{P}` and transported to `o`
//!   (Eqs. 25-26, corrected). Their sum is computed leg by leg as
//!   [`crate::leg::stiffness_at`], so that an axial-only model's `K` is the core model's bit for
//!   bit.
//! * `K_G`: the geometric stiffness of the legs' axial forces (preload plus their share of the
//!   platform's weight) and of the weight itself ([`crate::preload`]).
//! * `M_platform`: the platform's rigid-body mass matrix at `o` ([`crate::inertia`]).
//! * `M_strut,i`: strut `i`'s exact small-motion mass matrix, from its kinetic energy, reduced
//!   to the platform's twist (the base held fixed): the platform block of
//!   [`crate::leg::strut_mass::small_motion_mass_matrix`]. This is the mass matrix of
//!   the nonlinear multibody model linearised about equilibrium, so the equivalent model's
//!   frequencies with strut mass are the multibody model's exact small-motion frequencies. A
//!   massless strut (the paper's assumption) adds nothing, exactly.
//!
//! The strut's own weight is not a load on the legs here (the platform's weight is): the
//! multibody model carries no strut weight either.
//!
//! # Posed and as-built models
//!
//! [`assemble`] takes the geometry and loads as arguments, so a pose ([`crate::pose`]: the legs
//! at the posed geometry, gravity in the displaced platform's axes) and a Monte Carlo sample
//! ([`crate::uncertainty`]: the as-built points, stiffnesses and masses) are assembled by the
//! same code as the nominal model. [`LegScales`] multiply each leg's bending and joint terms
//! (the Monte Carlo tolerances on them).

use crate::geometry::{Geometry, LEG_COUNT, LegGeometry};
use crate::inertia::RigidBody;
use crate::leg::{LegElastic, LegProperties, StrutMass, leg_frame_to_platform, stiffness_at};
use crate::math::{Mat6, Vec3};
use crate::model::{Base, Model};

/// The hexapod's stiffness at the reference point, split by origin (they sum to `K`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StiffnessParts {
    /// The legs' axial terms `Σ kᵢ Jᵢᵀ Jᵢ`.
    pub axial: Mat6,
    /// What the struts' bending, shear and torsion add (beams; the non-axial part of a given
    /// leg matrix).
    pub bending: Mat6,
    /// What the flexure joints add.
    pub joints: Mat6,
    /// The geometric stiffness of the preloads and the weight.
    pub preload: Mat6,
}

/// Factors on each leg's axial, bending and joint terms (1 for the nominal model).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegScales {
    /// Factor on leg `i`'s axial term.
    pub axial: [f64; LEG_COUNT],
    /// Factor on leg `i`'s bending term.
    pub bending: [f64; LEG_COUNT],
    /// Factor on leg `i`'s joint term.
    pub joints: [f64; LEG_COUNT],
}

impl Default for LegScales {
    fn default() -> Self {
        Self {
            axial: [1.0; LEG_COUNT],
            bending: [1.0; LEG_COUNT],
            joints: [1.0; LEG_COUNT],
        }
    }
}

impl LegScales {
    fn is_unit(&self) -> bool {
        self.axial
            .iter()
            .chain(&self.bending)
            .chain(&self.joints)
            .all(|&s| s == 1.0)
    }
}

/// What [`assemble`] needs: the geometry, the legs, the platform, the loads.
#[derive(Debug, Clone, Copy)]
pub struct AssemblyInput<'a> {
    /// The legs' attachment points.
    pub geometry: &'a Geometry,
    /// Each leg's properties.
    pub legs: &'a [LegProperties; LEG_COUNT],
    /// The platform.
    pub platform: &'a RigidBody,
    /// Where `K` and `M` are expressed (m).
    pub reference_m: Vec3,
    /// Gravity in the platform's axes (m/s²).
    pub gravity_m_per_s2: Vec3,
    /// Factors on the legs' bending and joint terms.
    pub scales: LegScales,
}

/// Every term of the linear model of the platform on its legs (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AssembledModel {
    /// The reference point (m).
    pub reference_m: Vec3,
    /// `K` by origin.
    pub parts: StiffnessParts,
    /// The legs' elastic stiffness `K_axial + K_bending + K_joints`, summed leg by leg.
    pub elastic: Mat6,
    /// `K = elastic + K_G`.
    pub stiffness: Mat6,
    /// Each leg's axial force at equilibrium (N, tension positive).
    pub tensions_n: [f64; LEG_COUNT],
    /// The platform's mass matrix.
    pub platform_mass: Mat6,
    /// The struts' small-motion mass matrix, reduced to the platform's twist.
    pub strut_mass: Mat6,
    /// `M = platform_mass + strut_mass`.
    pub mass: Mat6,
}

/// Assembles `K` and `M` (module doc).
pub fn assemble(input: &AssemblyInput<'_>) -> AssembledModel {
    let o = input.reference_m;
    let legs = input.geometry.legs();
    let unit = input.scales.is_unit();
    let mut parts = [Mat6::zeros(); 3];
    let mut elastic = Mat6::zeros();
    for (i, (leg, props)) in legs.iter().zip(input.legs).enumerate() {
        let mut leg_parts = props.leg_frame_parts(leg.length_m);
        leg_parts[0] *= input.scales.axial[i];
        leg_parts[1] *= input.scales.bending[i];
        leg_parts[2] *= input.scales.joints[i];
        let mut sum = Mat6::zeros();
        for (total, part) in parts.iter_mut().zip(&leg_parts) {
            if *part != Mat6::zeros() {
                let k = leg_frame_to_platform(part, &leg.frame(), &leg.platform_point_m, &o);
                *total += k;
                sum += k;
            }
        }
        elastic += if unit {
            stiffness_at(leg, props, &o)
        } else {
            sum
        };
    }
    let (geometric, tensions_n) = geometric_stiffness_of(input);
    let loaded = geometric != Mat6::zeros();
    let stiffness = if loaded { elastic + geometric } else { elastic };
    let platform_mass = input.platform.mass_matrix_at(&o);
    let strut_mass = strut_mass_matrix(input.geometry, input.legs, &o);
    let mass = if strut_mass == Mat6::zeros() {
        platform_mass
    } else {
        platform_mass + strut_mass
    };
    AssembledModel {
        reference_m: o,
        parts: StiffnessParts {
            axial: parts[0],
            bending: parts[1],
            joints: parts[2],
            preload: geometric,
        },
        elastic,
        stiffness,
        tensions_n,
        platform_mass,
        strut_mass,
        mass,
    }
}

/// The geometric stiffness `K_G` of the legs' axial forces and of the weight (zero, exactly,
/// when nothing loads the model), and the legs' axial forces (N, tension positive): each leg's
/// preload plus its share of the platform's weight ([`crate::preload`]).
pub fn geometric_stiffness_of(input: &AssemblyInput<'_>) -> (Mat6, [f64; LEG_COUNT]) {
    let o = input.reference_m;
    let weight = input.gravity_m_per_s2 * input.platform.mass_kg;
    let loaded = weight != Vec3::zeros() || input.legs.iter().any(|l| l.preload_n != 0.0);
    let weight_tensions = crate::preload::weight_tensions_n(
        input.geometry,
        &weight,
        &input.platform.center_of_mass_m,
        &o,
    )
    .unwrap_or([0.0; LEG_COUNT]);
    let tensions_n = std::array::from_fn(|i| input.legs[i].preload_n + weight_tensions[i]);
    let geometric = if loaded {
        crate::preload::geometric_stiffness(
            input.geometry,
            input.legs,
            &tensions_n,
            &weight,
            &input.platform.center_of_mass_m,
            &o,
        )
    } else {
        Mat6::zeros()
    };
    (geometric, tensions_n)
}

/// The struts' small-motion mass matrix at `reference_m`, reduced to the platform's twist with
/// the base fixed (module doc); zero, exactly, for massless struts.
pub fn strut_mass_matrix(
    geometry: &Geometry,
    legs: &[LegProperties; LEG_COUNT],
    reference_m: &Vec3,
) -> Mat6 {
    let mut m = Mat6::zeros();
    for (leg, props) in geometry.legs().iter().zip(legs) {
        if props.strut.mass_kg() == 0.0 {
            continue;
        }
        let full = strut_matrix(leg, props, reference_m, false);
        m += full.fixed_view::<6, 6>(0, 0).into_owned();
    }
    (m + m.transpose()) * 0.5
}

/// One strut's small-motion mass matrix in `[x_P; x_B]` at `reference_m`
/// ([`crate::leg::strut_mass`]).
fn strut_matrix(
    leg: &LegGeometry,
    props: &LegProperties,
    reference_m: &Vec3,
    free_base: bool,
) -> nalgebra::SMatrix<f64, 12, 12> {
    crate::leg::strut_mass::small_motion_mass_matrix(
        &(leg.platform_point_m - reference_m),
        &(leg.base_point_m - reference_m),
        props.strut.bodies(leg.length_m),
        free_base,
    )
}

/// The struts' small-motion mass matrix at `reference_m` in the speeds `[x_P; x_B]` of a
/// platform and a free base (12x12): the base's motion moves the strut's lower end.
pub fn strut_mass_matrix_two_body(
    geometry: &Geometry,
    legs: &[LegProperties; LEG_COUNT],
    reference_m: &Vec3,
) -> nalgebra::DMatrix<f64> {
    let mut m = nalgebra::DMatrix::zeros(12, 12);
    for (leg, props) in geometry.legs().iter().zip(legs) {
        if props.strut.mass_kg() == 0.0 {
            continue;
        }
        let full = strut_matrix(leg, props, reference_m, true);
        m += nalgebra::DMatrix::from_fn(12, 12, |i, j| full[(i, j)]);
    }
    (&m + m.transpose()) * 0.5
}

/// What a model's linear model includes, by name (the `"physics"` of every JSON output).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Physics {
    /// The legs' axial stiffness (every model).
    AxialLegs,
    /// Beam legs' bending, shear and torsion.
    LegBending,
    /// Flexure joints.
    FlexureJoints,
    /// A given 6x6 leg matrix or a modal summary.
    LegMatrix,
    /// Leg preloads (geometric stiffness).
    Preload,
    /// Gravity (the weight's geometric stiffness).
    Gravity,
    /// Strut masses (`[legs.strut]`).
    StrutMass,
    /// Axial leg dampers.
    LegDampers,
    /// Hysteretic loss factors.
    LossFactors,
    /// Given modal damping ratios.
    ModalDamping,
    /// A free base (the spacecraft).
    FreeBase,
    /// Flexible appendages on the free base.
    Appendages,
}

impl Physics {
    /// The name in JSON and messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::AxialLegs => "axial legs",
            Self::LegBending => "leg bending",
            Self::FlexureJoints => "flexure joints",
            Self::LegMatrix => "leg stiffness matrix",
            Self::Preload => "leg preload",
            Self::Gravity => "gravity",
            Self::StrutMass => "strut mass",
            Self::LegDampers => "leg dampers",
            Self::LossFactors => "loss factors",
            Self::ModalDamping => "modal damping",
            Self::FreeBase => "free base",
            Self::Appendages => "appendages",
        }
    }

    /// The model-file key that brings it in.
    pub fn key(self) -> &'static str {
        match self {
            Self::AxialLegs => "legs",
            Self::LegBending => "legs.second_moment_x / legs.end_conditions",
            Self::FlexureJoints => "legs.joints",
            Self::LegMatrix => "legs.matrix / legs.modal_summary",
            Self::Preload => "legs.preload",
            Self::Gravity => "environment.gravity",
            Self::StrutMass => "legs.strut",
            Self::LegDampers => "legs.damping",
            Self::LossFactors => "legs.loss_factor",
            Self::ModalDamping => "damping.modal_ratios",
            Self::FreeBase => "base.kind = \"free\"",
            Self::Appendages => "appendages",
        }
    }
}

impl serde::Serialize for Physics {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// A model feature that a command cannot carry.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "hexaflex {command} cannot carry the model's {} ({}); it would analyse a simpler model than the file describes",
    feature.name(),
    feature.key()
)]
pub struct Unsupported {
    /// The command.
    pub command: &'static str,
    /// The feature.
    pub feature: Physics,
}

impl Model {
    /// Every term of the model's linear model (module doc), strut masses included.
    pub fn assembled(&self) -> AssembledModel {
        assemble(&AssemblyInput {
            geometry: &self.geometry,
            legs: &self.legs,
            platform: &self.platform,
            reference_m: self.reference_m,
            gravity_m_per_s2: self.gravity_m_per_s2,
            scales: LegScales::default(),
        })
    }

    /// The same model with massless struts: the paper's pure equivalent model
    /// (`--massless-legs`).
    pub fn with_massless_legs(&self) -> Self {
        let mut out = self.clone();
        for leg in &mut out.legs {
            leg.strut = StrutMass::Massless;
        }
        out
    }

    /// Whether the fast path of Monte Carlo ([`crate::fast`]) carries every term of the model:
    /// axial legs, unloaded, massless struts, fixed base.
    pub fn is_axial_only(&self) -> bool {
        self.legs.iter().all(|l| l.elastic == LegElastic::AxialOnly)
            && !self.is_loaded()
            && !self.has_strut_mass()
            && matches!(self.base, Base::Fixed)
    }

    /// Whether any strut has mass.
    pub fn has_strut_mass(&self) -> bool {
        self.legs.iter().any(|l| l.strut.mass_kg() != 0.0)
    }

    /// The physics the model's linear model includes (module doc), in a fixed order.
    pub fn physics(&self) -> Vec<Physics> {
        let mut out = vec![Physics::AxialLegs];
        for leg in &self.legs {
            let [_, bending, joints] = leg.leg_frame_parts(1.0);
            match &leg.elastic {
                LegElastic::AxialOnly => {}
                LegElastic::Matrix { .. } => out.push(Physics::LegMatrix),
                LegElastic::Chain(_) => {
                    if bending != Mat6::zeros() {
                        out.push(Physics::LegBending);
                    }
                    if joints != Mat6::zeros() {
                        out.push(Physics::FlexureJoints);
                    }
                }
            }
            if leg.preload_n != 0.0 {
                out.push(Physics::Preload);
            }
            if leg.strut.mass_kg() != 0.0 {
                out.push(Physics::StrutMass);
            }
            if leg.damping_n_s_per_m != 0.0 {
                out.push(Physics::LegDampers);
            }
            if leg.loss_factor != 0.0 {
                out.push(Physics::LossFactors);
            }
        }
        if self.gravity_m_per_s2 != Vec3::zeros() {
            out.push(Physics::Gravity);
        }
        if self.modal_damping.is_some() {
            out.push(Physics::ModalDamping);
        }
        if let Base::Free(_) = self.base {
            out.push(Physics::FreeBase);
        }
        if !self.appendages.is_empty() {
            out.push(Physics::Appendages);
        }
        out.sort();
        out.dedup();
        out
    }

    /// `Ok` when `command` can carry every feature of the model, else the first one in
    /// `cannot` that the model has.
    pub fn refuse(&self, command: &'static str, cannot: &[Physics]) -> Result<(), Unsupported> {
        match self.physics().into_iter().find(|p| cannot.contains(p)) {
            Some(feature) => Err(Unsupported { command, feature }),
            None => Ok(()),
        }
    }
}
