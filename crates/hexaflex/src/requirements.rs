//! Design requirements (the model file's `[requirements]`) and their check, each with its
//! margin.
//!
//! # Requirements
//!
//! * `min_first_frequency_hz`: the hexapod's first natural frequency with its base hard-mounted
//!   (the usual form of a stiffness requirement for a mount, e.g. a launch requirement), at the
//!   home pose. Margin `f₁ - f_min`.
//! * `max_leg_force_n`, `max_leg_deflection_m`: under the quasi-static load case, the largest
//!   axial leg force `|Tᵢ|` and elastic length change `|Tᵢ / kᵢ|`. Margin `limit - value`.
//! * `min_mode_separation_hz`: in the free-floating spacecraft, the smallest distance between a
//!   hexapod mode and an appendage mode ([`crate::spacecraft::CouplingReport`]). Margin
//!   `separation - limit`.
//!
//! A positive margin passes; zero passes (the limit is allowed).
//!
//! # The quasi-static load case
//!
//! The base accelerates by `a` (m/s², `{P}` axes, e.g. a launch load) and the platform follows
//! it quasi-statically; an external wrench `w_ext` may act on the platform at the reference
//! point `o`. In the base's frame the platform carries `w = w_ext - M [a; 0]` (the inertial
//! load: `M` at `o` includes the moment of an offset centre of mass). A leg with tension `Tᵢ`
//! (N, positive pulling the platform towards the base) exerts `-Tᵢ Jᵢᵀ` on the platform, so
//! equilibrium `Jᵀ T = w` gives the six leg forces exactly for a hexapod (statically
//! determinate):
//!
//! ```text
//! T = J⁻ᵀ w,        Δlᵢ = Tᵢ / kᵢ   (elastic length change: a tension stretches the leg)
//! ```
//!
//! for axial legs. With the whole model (legs that also bend, flexure joints, geometric
//! stiffness; [`crate::assembled`]) the legs share the load by their full stiffness: the platform
//! moves by `x = K⁻¹ w`, leg `i` carries the wrench `Kᵢ x` (its 6x6 at `o`), whose component
//! along the leg is its axial force, and its length changes by `Δlᵢ = Jᵢ x`:
//!
//! ```text
//! Tᵢ = [uᵢ; 0] · (Kᵢ x),        Δlᵢ = Jᵢ x
//! ```
//!
//! which for axial legs is the statics above. `M` includes the struts' mass
//! ([`crate::assembled`]).

use crate::leg::jacobian_row;
use crate::math::{Mat6, Vec3, Vec6, to_dynamic};
use crate::model::Model;
use crate::spacecraft::{CouplingReport, SpacecraftError};

/// Why requirements cannot be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RequirementsError {
    /// The leg Jacobian is singular: the legs cannot carry the load.
    #[error("the leg Jacobian is singular: the legs cannot carry a quasi-static load")]
    SingularJacobian,
    /// The modal analysis failed.
    #[error(transparent)]
    Modes(#[from] crate::modes::ModesError),
    /// The spacecraft analysis failed.
    #[error(transparent)]
    Spacecraft(#[from] SpacecraftError),
}

/// The legs' response to the quasi-static load case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuasiStaticLoad {
    /// The total wrench on the platform at the reference point, `w_ext - M [a; 0]` (N, N m).
    pub wrench: Vec6,
    /// Axial leg forces `Tᵢ` (N, tension positive).
    pub leg_forces_n: [f64; 6],
    /// Elastic leg length changes `Tᵢ / kᵢ` (m, lengthening positive).
    pub leg_deflections_m: [f64; 6],
}

impl QuasiStaticLoad {
    /// The legs' forces under the base acceleration `acceleration` and the external wrench
    /// `wrench` on the platform (see the module doc), at the home pose.
    pub fn try_new(
        model: &Model,
        acceleration_m_per_s2: &Vec3,
        external_wrench: &Vec6,
    ) -> Result<Self, RequirementsError> {
        let a6 = Vec6::new(
            acceleration_m_per_s2.x,
            acceleration_m_per_s2.y,
            acceleration_m_per_s2.z,
            0.0,
            0.0,
            0.0,
        );
        let wrench = external_wrench - model.mass_matrix() * a6;
        if model.is_axial_only() {
            let mut j = Mat6::zeros();
            for (i, leg) in model.geometry.legs().iter().enumerate() {
                j.set_row(i, &jacobian_row(leg, &model.reference_m).transpose());
            }
            let t = j
                .transpose()
                .lu()
                .solve(&wrench)
                .ok_or(RequirementsError::SingularJacobian)?;
            let k = model.axial_stiffnesses_n_per_m();
            return Ok(Self {
                wrench,
                leg_forces_n: std::array::from_fn(|i| t[i]),
                leg_deflections_m: std::array::from_fn(|i| t[i] / k[i]),
            });
        }
        let x = model
            .stiffness()
            .matrix
            .lu()
            .solve(&wrench)
            .ok_or(RequirementsError::SingularJacobian)?;
        let o = model.reference_m;
        let legs = model.geometry.legs();
        Ok(Self {
            wrench,
            leg_forces_n: std::array::from_fn(|i| {
                let w = crate::leg::stiffness_at(&legs[i], &model.legs[i], &o) * x;
                legs[i].unit.dot(&Vec3::new(w[0], w[1], w[2]))
            }),
            leg_deflections_m: std::array::from_fn(|i| jacobian_row(&legs[i], &o).dot(&x)),
        })
    }
}

/// One requirement's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The model-file key.
    pub key: &'static str,
    /// The model's value.
    pub value: f64,
    /// The limit.
    pub limit: f64,
    /// The unit of both.
    pub unit: &'static str,
    /// Signed margin in the unit: positive or zero passes.
    pub margin: f64,
    /// Whether it passes.
    pub passed: bool,
    /// Where the value comes from (which mode, which leg).
    pub detail: String,
}

impl Outcome {
    fn new(
        key: &'static str,
        value: f64,
        limit: f64,
        unit: &'static str,
        at_least: bool,
        detail: String,
    ) -> Self {
        let margin = if at_least {
            value - limit
        } else {
            limit - value
        };
        Self {
            key,
            value,
            limit,
            unit,
            margin,
            passed: margin >= 0.0,
            detail,
        }
    }

    /// The margin relative to the limit.
    pub fn relative_margin(&self) -> f64 {
        self.margin / self.limit
    }
}

/// Every requirement of a model, checked.
#[derive(Debug, Clone)]
pub struct RequirementsReport {
    /// The outcomes, in the order of the keys above.
    pub outcomes: Vec<Outcome>,
    /// The legs under the quasi-static load, when one is given.
    pub load: Option<QuasiStaticLoad>,
}

impl RequirementsReport {
    /// Checks the model's requirements.
    pub fn try_new(model: &Model) -> Result<Self, RequirementsError> {
        let r = &model.requirements;
        let mut outcomes = Vec::new();
        if let Some(limit) = r.min_first_frequency_hz {
            let a = model.assembled();
            let modes =
                crate::modes::Modes::try_new(&to_dynamic(&a.stiffness), &to_dynamic(&a.mass))?;
            let f1 = modes.frequencies_hz()[0];
            outcomes.push(Outcome::new(
                "min_first_frequency_hz",
                f1,
                limit,
                "Hz",
                true,
                "mode 1, base hard-mounted, home pose".into(),
            ));
        }
        let load = if r.has_load() {
            Some(QuasiStaticLoad::try_new(
                model,
                &r.quasi_static_acceleration_m_per_s2,
                &r.quasi_static_wrench,
            )?)
        } else {
            None
        };
        if let Some(load) = &load {
            let worst = |v: &[f64; 6]| {
                v.iter().enumerate().fold((0, 0.0_f64), |a, (i, x)| {
                    if x.abs() > a.1 { (i, x.abs()) } else { a }
                })
            };
            if let Some(limit) = r.max_leg_force_n {
                let (i, f) = worst(&load.leg_forces_n);
                let kind = if load.leg_forces_n[i] >= 0.0 {
                    "tension"
                } else {
                    "compression"
                };
                outcomes.push(Outcome::new(
                    "max_leg_force_n",
                    f,
                    limit,
                    "N",
                    false,
                    format!("leg {} in {kind}", i + 1),
                ));
            }
            if let Some(limit) = r.max_leg_deflection_m {
                let (i, d) = worst(&load.leg_deflections_m);
                outcomes.push(Outcome::new(
                    "max_leg_deflection_m",
                    d,
                    limit,
                    "m",
                    false,
                    format!("leg {}", i + 1),
                ));
            }
        }
        if let Some(limit) = r.min_mode_separation_hz {
            let report = CouplingReport::try_new(model)?;
            if let Some(c) = report.closest {
                outcomes.push(Outcome::new(
                    "min_mode_separation_hz",
                    c.separation_hz,
                    limit,
                    "Hz",
                    true,
                    format!(
                        "hexapod mode at {:.4} Hz, {} mode at {:.4} Hz",
                        report.modes[c.hexapod_mode].frequency_hz,
                        report.subsystem_name(report.modes[c.appendage_mode].subsystem),
                        report.modes[c.appendage_mode].frequency_hz
                    ),
                ));
            }
        }
        Ok(Self { outcomes, load })
    }

    /// The requirements that fail.
    pub fn failed(&self) -> impl Iterator<Item = &Outcome> {
        self.outcomes.iter().filter(|o| !o.passed)
    }
}
