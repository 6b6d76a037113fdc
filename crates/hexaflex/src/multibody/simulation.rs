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
//!
//! # External loads
//!
//! [`simulate_with`] also takes a load: the generalised force `Q_ext(t)` on the speeds, i.e.
//! the wrench `[F; M]` on the platform at its reference material point (force, and moment about
//! that point, in world axes; world = `{P}` at equilibrium), then on a free base the base's.
//! The equations become `M ν̇ = Q + Q_ext(t)`, and the balance `E + W_d - W_ext = E(0)` with
//! `W_ext = ∫ Q_extᵀ ν dt` the load's work (integrated with the state, in `dissipated_j`). A run
//! that starts with no energy (from rest, at equilibrium) measures the balance relative to the
//! largest energy `T + V` seen so far.

use super::body::Speeds;
use super::dynamics::{Assembly, DynamicsError, Hexapod, State};
use super::integrator::{LieDynamics, Rkmk4};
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

/// Whether the energy balance `now_j` left `initial_j` by more than [`DIVERGENCE_ENERGY`] of
/// `scale_j` (or stopped being a number).
fn departed(now_j: f64, initial_j: f64, scale_j: f64) -> bool {
    let rel = (now_j - initial_j).abs() / scale_j;
    rel.is_nan() || rel > DIVERGENCE_ENERGY
}

/// Integrates `hexapod` from `initial` (module doc).
pub fn simulate(
    hexapod: &Hexapod,
    initial: &State,
    options: &SimulationOptions,
) -> Result<Trajectory, MultibodyError> {
    let mut displacements = Vec::with_capacity(
        step_count(options.step_s, options.duration_s)? / options.sample_every.max(1) + 1,
    );
    let run = simulate_with(
        hexapod,
        initial,
        None,
        options,
        &mut |state, _| displacements.push(hexapod.displacement(state)),
        &mut |_, _| {},
    )?;
    Ok(Trajectory {
        sample_interval_s: options.step_s * options.sample_every.max(1) as f64,
        displacements,
        energy_relative_drift: run.energy_relative_drift,
        initial_energy_j: run.initial_energy_j,
        steps: run.steps,
        final_state: run.final_state,
    })
}

/// The generalised external force at a time (module doc): `[F; M]` on the platform at `o`,
/// world axes, then the base's (N, N m).
pub type Load<'a> = &'a dyn Fn(f64) -> Speeds;

/// What a run with [`simulate_with`] returns beside what its observer saw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSummary {
    /// `max |E + W_d - W_ext - E(0)| / E_ref` over the samples (module doc).
    pub energy_relative_drift: f64,
    /// `E(0)` (J).
    pub initial_energy_j: f64,
    /// Steps taken.
    pub steps: usize,
    /// The final state.
    pub final_state: State,
}

/// The hexapod under a load: `ν̇ = M⁻¹ (Q + Q_ext)`, and as "dissipated" power the dampers'
/// less the load's, so that `dissipated_j` integrates `W_d - W_ext`.
struct UnderLoad<'a> {
    hexapod: &'a Hexapod,
    load: Load<'a>,
}

impl LieDynamics for UnderLoad<'_> {
    fn free_bodies(&self) -> usize {
        self.hexapod.free_bodies()
    }

    fn rates(&self, state: &State) -> Result<(Speeds, f64), DynamicsError> {
        let load = (self.load)(state.time_s);
        let (rates, dissipation_w) = self.hexapod.accelerations_under(state, &load)?;
        Ok((rates, dissipation_w - load.dot(&state.speeds)))
    }
}

/// Integrates `hexapod` from `initial` under `load` (none: free; module doc), calling
/// `on_sample(state, assembly)` at `t = 0` and every `sample_every` steps, and `progress(done,
/// steps)` every [`crate::sim::linear::PROGRESS_EVERY`] steps and after the last.
pub fn simulate_with(
    hexapod: &Hexapod,
    initial: &State,
    load: Option<Load<'_>>,
    options: &SimulationOptions,
    on_sample: &mut dyn FnMut(&State, &Assembly),
    progress: &mut dyn FnMut(usize, usize),
) -> Result<RunSummary, MultibodyError> {
    match load {
        None => run(hexapod, hexapod, initial, options, on_sample, progress),
        Some(load) => run(
            hexapod,
            &UnderLoad { hexapod, load },
            initial,
            options,
            on_sample,
            progress,
        ),
    }
}

/// The loop of [`simulate_with`], monomorphised for the free and the loaded dynamics.
fn run<D: LieDynamics>(
    hexapod: &Hexapod,
    dynamics: &D,
    initial: &State,
    options: &SimulationOptions,
    on_sample: &mut dyn FnMut(&State, &Assembly),
    progress: &mut dyn FnMut(usize, usize),
) -> Result<RunSummary, MultibodyError> {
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
    let first = hexapod
        .assemble(initial)
        .map_err(|e| stop(initial, 0, e.into()))?;
    let initial_energy_j = first.kinetic_j + first.potential_j;
    on_sample(initial, &first);
    // The balance's scale: E(0), or the largest energy seen in a run from rest, and never less
    // than the energy of round-off motions (a run that stays at rest has nothing to balance).
    let mut scale_j = initial_energy_j.max(hexapod.round_off_energy_j());
    let mut state = *initial;
    let mut drift = 0.0_f64;
    progress(0, steps);
    for step in 1..=steps {
        state = match integrator.step(dynamics, &state) {
            Ok(next) => next,
            Err(e) => {
                // A collapse after the energy has run away is divergence, not mechanics.
                if let Ok(energy) = hexapod.energy_j(&state) {
                    let now_j = energy + state.dissipated_j;
                    if scale_j > 0.0 && departed(now_j, initial_energy_j, scale_j) {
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
            let assembly = hexapod
                .assemble(&state)
                .map_err(|e| stop(&state, step, e.into()))?;
            on_sample(&state, &assembly);
            let energy = assembly.kinetic_j + assembly.potential_j;
            if initial_energy_j <= 0.0 {
                scale_j = scale_j.max(energy);
            }
            let now_j = energy + state.dissipated_j;
            if scale_j > 0.0 {
                if departed(now_j, initial_energy_j, scale_j) {
                    return Err(stop(
                        &state,
                        step,
                        SimulationFailure::EnergyDeparted {
                            initial_j: initial_energy_j,
                            now_j,
                        },
                    ));
                }
                drift = drift.max((now_j - initial_energy_j).abs() / scale_j);
            }
        }
        if (step as u64).is_multiple_of(crate::sim::linear::PROGRESS_EVERY) {
            crate::cancel::check()?;
            progress(step, steps);
        }
    }
    progress(steps, steps);
    Ok(RunSummary {
        energy_relative_drift: drift,
        initial_energy_j,
        steps,
        final_state: state,
    })
}
