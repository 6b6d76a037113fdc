//! The free-floating spacecraft: a main body (the free base), the hexapod and its mirror
//! platform, and flexible appendages on the main body in hybrid coordinates; its coupled modes
//! and the report of which subsystems interact.
//!
//! # Flexible appendages (hybrid coordinates)
//!
//! An appendage (solar array, antenna) is given by its *cantilevered* modes: clamped at its
//! attachment point `a` on the main body, mode `j` has the natural frequency `ω_j`, the damping
//! ratio `ζ_j` and a unit modal mass, so its modal coordinate `η_j` is in kg^0.5 m. Its
//! participation matrix `L_a` (6xN, rows `x, y, z, rx, ry, rz` at `a`, `{P}` axes) holds
//! `∫ φ_j dm` in its translational rows (kg^0.5) and `∫ (r - a) × φ_j dm` in its rotational
//! rows (kg^0.5 m). The main body's twist at the reference point `o` moves the root by
//! `x_a = T(a - o) x_B` ([`crate::math::transport`]), so at `o` the participation is
//! `L = T(a - o)ᵀ L_a`, and the hybrid-coordinate equations (Likins, "Dynamics and control of
//! flexible space vehicles", JPL TR 32-1329, 1970; Hughes, *Spacecraft Attitude Dynamics*,
//! §11) are
//!
//! ```text
//! M_B ẍ_B + L η̈           = w_B + (hexapod forces)
//! Lᵀ ẍ_B + η̈ + 2 ζ ω η̇ + ω² η = 0
//! ```
//!
//! `M_B` is the mass matrix of the whole main body *with its appendages taken as rigid*
//! (`[base]` `mass`, `inertia`, `center_of_mass`); the coupled mass matrix is positive definite
//! exactly when the residual `M_B - L Lᵀ` is, which the model file's validation checks.
//!
//! # The coupled system
//!
//! DOFs `[x_P (6); x_B (6); η (Σ N)]`, both twists at `o` (see [`crate::system`]):
//!
//! ```text
//! M = [ M_P   0    0 ]    K = [  K  -K   0  ]    C = [  C  -C   0      ]
//!     [ 0    M_B   L ]        [ -K   K   0  ]        [ -C   C   0      ]
//!     [ 0    Lᵀ    I ]        [  0   0   ω² ]        [  0   0   2 ζ ω  ]
//! ```
//!
//! It has six rigid-body modes (`λ = 0` exactly), the hexapod's six modes shifted by the
//! mirror-to-spacecraft mass ratio, and one mode per appendage mode, shifted up by the
//! free-free effect (one appendage mode on a body of mass `m`: `ω_ff² = ω² / (1 - L²/m)`).
//!
//! # Coupling report
//!
//! For each coupled mode `φ` (mass-normalised, `φᵀ K φ = λ`) the strain energy splits into
//! the hexapod's `φ_12ᵀ K₁₂ φ_12` and each appendage's `Σ_j ω_j² η_j²`; the fractions of `λ` sum
//! to one. A mode belongs to the subsystem holding most of its strain energy, and *interacts*
//! when another subsystem holds at least [`INTERACTION_FRACTION`] of it. Each flexible mode is
//! matched to its uncoupled counterpart: a hexapod mode to the fixed-base mode whose shape best
//! matches the platform's motion relative to the base (modal assurance criterion in the `M_P`
//! metric), an appendage mode to the cantilevered mode with the largest modal coordinate.

use nalgebra::DMatrix;

use crate::math::to_dynamic;
use crate::model::{Base, Model};
use crate::modes::{Modes, ModesError};
use crate::system::LinearSystem;

/// A mode interacts with a second subsystem when that subsystem holds at least this fraction
/// of its strain energy: a tenth is a conventional threshold for "not one subsystem's mode"
/// (the fractions themselves are reported).
pub const INTERACTION_FRACTION: f64 = 0.1;

/// Why the spacecraft cannot be analysed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpacecraftError {
    /// The base is fixed: there is no free-floating spacecraft.
    #[error("the base is fixed: set base.kind = \"free\" with its mass and inertia")]
    FixedBase,
    /// The eigenproblem failed.
    #[error(transparent)]
    Modes(#[from] ModesError),
}

/// Which subsystem a coupled mode belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Subsystem {
    /// A rigid-body mode of the whole spacecraft (`λ = 0`).
    RigidBody,
    /// The hexapod (its legs hold most of the strain energy).
    Hexapod,
    /// Appendage `k` (index into the model's appendages).
    Appendage(usize),
}

/// One mode of the coupled spacecraft.
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledMode {
    /// Natural frequency (Hz).
    pub frequency_hz: f64,
    /// The subsystem holding most of its strain energy.
    pub subsystem: Subsystem,
    /// Strain-energy fractions: the hexapod's first, then each appendage's (empty for a
    /// rigid-body mode).
    pub strain_energy_fractions: Vec<f64>,
    /// The uncoupled counterpart's frequency (Hz): the fixed-base hexapod mode or the
    /// cantilevered appendage mode it continues.
    pub uncoupled_hz: Option<f64>,
    /// Whether another subsystem holds at least [`INTERACTION_FRACTION`] of its strain energy.
    pub interacts: bool,
}

impl CoupledMode {
    /// `f / f_uncoupled - 1`, the shift from the uncoupled counterpart.
    pub fn relative_shift(&self) -> Option<f64> {
        self.uncoupled_hz.map(|u| self.frequency_hz / u - 1.0)
    }
}

/// The closest pair of a hexapod mode and an appendage mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Separation {
    /// Index of the hexapod mode among the coupled modes.
    pub hexapod_mode: usize,
    /// Index of the appendage mode among the coupled modes.
    pub appendage_mode: usize,
    /// `|f_hexapod - f_appendage|` (Hz).
    pub separation_hz: f64,
}

/// The coupled modes of the free-floating spacecraft and how its subsystems interact.
#[derive(Debug, Clone)]
pub struct CouplingReport {
    /// Every mode of the coupled system, ascending.
    pub modes: Vec<CoupledMode>,
    /// The hexapod's modes on a fixed (hard-mounted) base (Hz).
    pub fixed_base_hz: Vec<f64>,
    /// The appendages' names and cantilevered frequencies (Hz).
    pub cantilevered_hz: Vec<(String, Vec<f64>)>,
    /// The closest hexapod-appendage pair, when there are appendages.
    pub closest: Option<Separation>,
    /// The coupled system's mode shapes (columns), in the order of `modes`.
    pub shapes: DMatrix<f64>,
}

impl CouplingReport {
    /// Solves the coupled system of a model with a free base and reports its modes.
    pub fn try_new(model: &Model) -> Result<Self, SpacecraftError> {
        if matches!(model.base, Base::Fixed) {
            return Err(SpacecraftError::FixedBase);
        }
        let system = LinearSystem::of_model(model);
        let modes = system.modes()?;
        let k = to_dynamic(&model.stiffness().matrix);
        let m_p = to_dynamic(&model.mass_matrix());
        let fixed = Modes::try_new(&k, &m_p)?;
        let fixed_hz: Vec<f64> = fixed.frequencies_hz().iter().copied().collect();
        let k12 = system.stiffness().view((0, 0), (12, 12)).into_owned();
        let frequencies = modes.frequencies_hz();
        let mut out = Vec::with_capacity(modes.len());
        for (j, phi) in modes.shapes().column_iter().enumerate() {
            let lambda = modes.eigenvalues()[j];
            if lambda == 0.0 {
                out.push(CoupledMode {
                    frequency_hz: 0.0,
                    subsystem: Subsystem::RigidBody,
                    strain_energy_fractions: Vec::new(),
                    uncoupled_hz: None,
                    interacts: false,
                });
                continue;
            }
            let phi12 = phi.rows(0, 12).into_owned();
            let mut fractions = vec![(phi12.transpose() * &k12 * &phi12)[(0, 0)]];
            let mut row = 12;
            let mut largest_eta = Vec::with_capacity(model.appendages.len());
            for app in &model.appendages {
                let mut energy = 0.0;
                let mut best = (0, 0.0_f64);
                for (q, omega) in app.angular_frequencies().enumerate() {
                    let eta = phi[row + q];
                    energy += omega * omega * eta * eta;
                    if eta.abs() > best.1 {
                        best = (q, eta.abs());
                    }
                }
                fractions.push(energy);
                largest_eta.push(best.0);
                row += app.mode_count();
            }
            let total: f64 = fractions.iter().sum();
            for f in &mut fractions {
                *f /= total;
            }
            let (dominant, largest) =
                fractions
                    .iter()
                    .enumerate()
                    .fold(
                        (0, f64::MIN),
                        |acc, (i, &f)| if f > acc.1 { (i, f) } else { acc },
                    );
            let (subsystem, uncoupled_hz) = if dominant == 0 {
                // The platform's motion relative to the base, matched to a fixed-base mode.
                let rel = phi.rows(0, 6) - phi.rows(6, 6);
                let best = fixed
                    .shapes()
                    .column_iter()
                    .enumerate()
                    .map(|(i, s)| {
                        let num = (rel.transpose() * &m_p * s)[(0, 0)].powi(2);
                        let den = (rel.transpose() * &m_p * &rel)[(0, 0)]
                            * (s.transpose() * &m_p * s)[(0, 0)];
                        (i, if den > 0.0 { num / den } else { 0.0 })
                    })
                    .fold((0, -1.0), |acc, x| if x.1 > acc.1 { x } else { acc });
                (Subsystem::Hexapod, Some(fixed_hz[best.0]))
            } else {
                let a = dominant - 1;
                (
                    Subsystem::Appendage(a),
                    Some(model.appendages[a].frequencies_hz[largest_eta[a]]),
                )
            };
            out.push(CoupledMode {
                frequency_hz: frequencies[j],
                subsystem,
                strain_energy_fractions: fractions,
                uncoupled_hz,
                interacts: 1.0 - largest >= INTERACTION_FRACTION,
            });
        }
        let mut closest: Option<Separation> = None;
        for (h, mh) in out.iter().enumerate() {
            if mh.subsystem != Subsystem::Hexapod {
                continue;
            }
            for (a, ma) in out.iter().enumerate() {
                if !matches!(ma.subsystem, Subsystem::Appendage(_)) {
                    continue;
                }
                let separation_hz = (mh.frequency_hz - ma.frequency_hz).abs();
                if closest.is_none_or(|c| separation_hz < c.separation_hz) {
                    closest = Some(Separation {
                        hexapod_mode: h,
                        appendage_mode: a,
                        separation_hz,
                    });
                }
            }
        }
        Ok(Self {
            modes: out,
            fixed_base_hz: fixed_hz,
            cantilevered_hz: model
                .appendages
                .iter()
                .map(|a| (a.name.clone(), a.frequencies_hz.clone()))
                .collect(),
            closest,
            shapes: modes.shapes().clone(),
        })
    }

    /// The name of a subsystem in this model.
    pub fn subsystem_name(&self, s: Subsystem) -> String {
        match s {
            Subsystem::RigidBody => "rigid body".into(),
            Subsystem::Hexapod => "hexapod".into(),
            Subsystem::Appendage(a) => self
                .cantilevered_hz
                .get(a)
                .map_or_else(|| format!("appendage{}", a + 1), |(n, _)| n.clone()),
        }
    }
}
