//! Running the multibody model: fixed steps of [`super::Rkmk4`] from an initial state, the
//! platform's displacement sampled, the energy balance watched, divergence stopped cleanly.
//!
//! # Energy balance
//!
//! With no external load after `t = 0`, `E(t) + W_d(t) = E(0)`, where `E = T + V` and `W_d` is the
//! work the dampers have dissipated (integrated with the state). The run reports the largest
//! relative departure `max_t |E + W_d - E(0)| / E(0)` over the samples (`energy_relative_drift`),
//! and stops with [`super::SimulationFailure::EnergyDeparted`] when it passes
//! [`DIVERGENCE_ENERGY`], or [`super::SimulationFailure::NotFinite`] when the state stops being a
//! number, or the dynamics' own error (a leg through zero length), each with the time and state.

use super::dynamics::{Hexapod, State};
use super::integrator::Rkmk4;
use super::{MultibodyError, SimulationFailure};
use crate::math::Vec6;

/// The most steps one run may take: 1e8 steps is minutes of CPU for the rigid model, hours
/// with massive struts; more means a step or duration chosen by mistake.
pub const MAX_STEPS: usize = 100_000_000;

/// A departure of the energy balance beyond this fraction (1%) is divergence: a stable step
/// keeps it below 1e-6 (module doc of [`super::integrator`]), so 1% is far outside accuracy
/// and well before overflow.
pub const DIVERGENCE_ENERGY: f64 = 1e-2;

/// The default resolution: 200 steps per period of the highest mode. RK4's energy drift is then
/// below 1e-6 over 0.5 s even with all the energy in a 400 Hz mode, and its phase error `8e-9`
/// (see [`super::integrator`]); 100, the paper's choice, would drift `1.7e-5`.
pub const DEFAULT_STEPS_PER_PERIOD: usize = 200;

/// How to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulationOptions {
    /// Step (s).
    pub step_s: f64,
    /// Duration (s).
    pub duration_s: f64,
    /// Record every this many steps (at least 1).
    pub sample_every: usize,
}

/// A run's record.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Sample spacing (s).
    pub sample_interval_s: f64,
    /// Platform displacement at each sample, from `t = 0` (see
    /// [`Hexapod::displacement`]): `[x, y, z, rx, ry, rz]` (m, rad).
    pub displacements: Vec<Vec6>,
    /// `max |E + W_d - E(0)| / E(0)` over the samples (0 when `E(0) = 0`).
    pub energy_relative_drift: f64,
    /// `E(0)` (J).
    pub initial_energy_j: f64,
    /// Steps taken.
    pub steps: usize,
    /// The final state.
    pub final_state: State,
}

impl Trajectory {
    /// The time series of one displacement component (`dof` in `0..6`).
    pub fn series(&self, dof: usize) -> Vec<f64> {
        self.displacements.iter().map(|x| x[dof]).collect()
    }
}

/// Checks a step and duration and returns the number of steps.
pub fn step_count(step_s: f64, duration_s: f64) -> Result<usize, MultibodyError> {
    for (name, value_s) in [("step", step_s), ("duration", duration_s)] {
        if !(value_s.is_finite() && value_s > 0.0) {
            return Err(MultibodyError::NotPositive { name, value_s });
        }
    }
    let steps = (duration_s / step_s).round();
    if steps > MAX_STEPS as f64 {
        return Err(MultibodyError::TooManySteps {
            steps,
            limit: MAX_STEPS,
        });
    }
    Ok((steps as usize).max(1))
}

/// Whether the energy balance `now_j` left `initial_j` by more than [`DIVERGENCE_ENERGY`]
/// (or stopped being a number).
fn departed(now_j: f64, initial_j: f64) -> bool {
    let rel = (now_j - initial_j).abs() / initial_j;
    rel.is_nan() || rel > DIVERGENCE_ENERGY
}

/// Integrates `hexapod` from `initial` (module doc).
pub fn simulate(
    hexapod: &Hexapod,
    initial: &State,
    options: &SimulationOptions,
) -> Result<Trajectory, MultibodyError> {
    let steps = step_count(options.step_s, options.duration_s)?;
    let every = options.sample_every.max(1);
    let integrator = Rkmk4 {
        step_s: options.step_s,
    };
    let stop = |state: &State, step: usize, cause: SimulationFailure| MultibodyError::Simulation {
        time_s: state.time_s,
        step,
        cause,
        state: hexapod.describe(state),
    };
    let initial_energy_j = hexapod
        .energy_j(initial)
        .map_err(|e| stop(initial, 0, e.into()))?;
    let mut state = *initial;
    let mut displacements = Vec::with_capacity(steps / every + 1);
    displacements.push(hexapod.displacement(&state));
    let mut drift = 0.0_f64;
    for step in 1..=steps {
        state = match integrator.step(hexapod, &state) {
            Ok(next) => next,
            Err(e) => {
                // A collapse after the energy has run away is divergence, not mechanics.
                if let Ok(energy) = hexapod.energy_j(&state) {
                    let now_j = energy + state.dissipated_j;
                    if initial_energy_j > 0.0 && departed(now_j, initial_energy_j) {
                        let cause = SimulationFailure::EnergyDeparted {
                            initial_j: initial_energy_j,
                            now_j,
                        };
                        return Err(stop(&state, step - 1, cause));
                    }
                }
                return Err(stop(&state, step - 1, e.into()));
            }
        };
        if !state.speeds.iter().all(|v| v.is_finite())
            || !state.poses.iter().all(|p| {
                p.position_m.iter().all(|v| v.is_finite())
                    && p.rotation.coords.iter().all(|v| v.is_finite())
            })
        {
            return Err(stop(&state, step, SimulationFailure::NotFinite));
        }
        if step % every == 0 {
            displacements.push(hexapod.displacement(&state));
            let energy = hexapod
                .energy_j(&state)
                .map_err(|e| stop(&state, step, e.into()))?;
            let now_j = energy + state.dissipated_j;
            if initial_energy_j > 0.0 {
                let rel = (now_j - initial_energy_j).abs() / initial_energy_j;
                if departed(now_j, initial_energy_j) {
                    return Err(stop(
                        &state,
                        step,
                        SimulationFailure::EnergyDeparted {
                            initial_j: initial_energy_j,
                            now_j,
                        },
                    ));
                }
                drift = drift.max(rel);
            }
        }
    }
    Ok(Trajectory {
        sample_interval_s: options.step_s * every as f64,
        displacements,
        energy_relative_drift: drift,
        initial_energy_j,
        steps,
        final_state: state,
    })
}
