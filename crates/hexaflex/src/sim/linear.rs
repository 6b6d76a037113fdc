//! Simulating a [`LinearSystem`] `M q̈ + C q̇ + K q = f(t)` from rest under an [`Excitation`],
//! with any [`Integrator`], sampled into a [`TimeSeries`].
//!
//! The run starts at `t = 0` from `q = 0` (or a given initial displacement, [`run_with`]),
//! `v = M⁻¹ p` (`p` the impulse, zero for the other excitations), takes `n` fixed steps `h` and keeps every `output_every`-th state (the initial
//! one included). Loads are mapped onto the DOFs as [`crate::sim::excitation`] describes. The
//! settings are checked first ([`crate::sim::resolve`]: positive step and span, at most
//! [`crate::sim::MAX_STEPS`] steps), then an RK4 step against its stability limit
//! ([`crate::sim::rk4_stable_step`]).

use nalgebra::DVector;

use crate::sim::exact::Exact;
use crate::sim::newmark::Newmark;
use crate::sim::rk4::Rk4;
use crate::sim::{
    Excitation, Integrator, MAX_STEPS, SimError, SimSettings, Stepper, TimeSeries, resolve,
    rk4_stable_step, state_matrix,
};
use crate::system::LinearSystem;

/// Simulates the system's response (see the module doc).
pub fn simulate(
    system: &LinearSystem,
    excitation: &Excitation,
    settings: &SimSettings,
) -> Result<TimeSeries, SimError> {
    let r = resolve(system, settings)?;
    run(
        system,
        excitation,
        settings.integrator,
        r.step_s,
        r.steps,
        settings.output_every,
    )
}

/// Simulates `steps` steps of `step_s` seconds from rest, keeping every `output_every`-th state.
pub fn run(
    system: &LinearSystem,
    excitation: &Excitation,
    integrator: Integrator,
    step_s: f64,
    steps: u64,
    output_every: usize,
) -> Result<TimeSeries, SimError> {
    run_with(
        system,
        excitation,
        integrator,
        (step_s, steps, output_every),
        None,
        &mut |_, _| {},
    )
}

/// Steps between two calls of a run's progress callback: often enough for a progress bar,
/// rare enough to cost nothing.
pub const PROGRESS_EVERY: u64 = 4096;

/// [`run`] from the initial displacement `initial` (m, rad, one entry per DOF; `None`: zero),
/// with `(step_s, steps, output_every)`; `progress(done, steps)` is called with 0 just before
/// the first step (after every check and set-up), every [`PROGRESS_EVERY`] steps and after the
/// last one.
pub fn run_with(
    system: &LinearSystem,
    excitation: &Excitation,
    integrator: Integrator,
    (step_s, steps, output_every): (f64, u64, usize),
    initial: Option<&DVector<f64>>,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<TimeSeries, SimError> {
    if !(step_s.is_finite() && step_s > 0.0) {
        return Err(SimError::NotPositive {
            what: "step",
            value: step_s,
        });
    }
    if steps > MAX_STEPS {
        return Err(SimError::TooManySteps {
            steps: steps as f64,
            limit: MAX_STEPS as f64,
            min_step_s: step_s * steps as f64 / MAX_STEPS as f64,
        });
    }
    if output_every == 0 {
        return Err(SimError::NotPositive {
            what: "output interval",
            value: 0.0,
        });
    }
    excitation.check()?;
    let n = system.len();
    fit_load(n, &DVector::zeros(excitation.load_len()))?;
    if integrator == Integrator::Rk4
        && let Some((stable_step_s, frequency_hz)) = rk4_stable_step(system)?
        && step_s > stable_step_s
    {
        return Err(SimError::UnstableStep {
            integrator,
            step_s,
            stable_step_s,
            frequency_hz,
        });
    }
    let (a, m_inv) = state_matrix(system)?;
    let mut q = match initial {
        Some(q0) if q0.len() != n => {
            return Err(SimError::InitialSize {
                expected: n,
                got: q0.len(),
            });
        }
        Some(q0) if q0.iter().any(|x| !x.is_finite()) => {
            return Err(SimError::NotFinite {
                what: "initial displacement",
            });
        }
        Some(q0) => q0.clone(),
        None => DVector::zeros(n),
    };
    let mut v = match excitation.impulse() {
        Some(p) => &m_inv * fit_load(n, p)?,
        None => DVector::zeros(n),
    };
    let forcing = |t: f64| pad(n, excitation.force(t));
    let force: Option<&dyn Fn(f64) -> DVector<f64>> =
        (!excitation.is_free()).then_some(&forcing as &dyn Fn(f64) -> DVector<f64>);
    let mut stepper: Box<dyn Stepper + '_> = match integrator {
        Integrator::Rk4 => Box::new(Rk4::new(
            m_inv,
            system.stiffness(),
            system.damping(),
            step_s,
            force,
        )),
        Integrator::Exact => Box::new(Exact::new(&a, &m_inv, step_s, force)),
        Integrator::Newmark => Box::new(Newmark::try_new(
            system.mass(),
            system.damping(),
            system.stiffness(),
            step_s,
            force,
        )?),
    };
    let samples = usize::try_from(steps / output_every as u64)
        .unwrap_or(usize::MAX)
        .saturating_add(1);
    let mut record = Record::reserve(n, samples)?;
    record.push(0.0, &q, &v);
    progress(0, steps);
    for k in 0..steps {
        stepper.step(k as f64 * step_s, &mut q, &mut v);
        if (k + 1) % output_every as u64 == 0 {
            record.push((k + 1) as f64 * step_s, &q, &v);
        }
        if (k + 1).is_multiple_of(PROGRESS_EVERY) {
            crate::cancel::check()?;
            progress(k + 1, steps);
        }
    }
    progress(steps, steps);
    Ok(record.finish(system, integrator, step_s, steps))
}

/// The free response to the impulse `impulse` (N s, N m s) by the exact discretisation on two
/// grids: `dense` steps of `step_s`, then `sparse` steps of `every · step_s`, every state kept.
/// The exact discretisation is exact whatever its step, so a record whose fast modes have died
/// out by `dense · step_s` need not be stepped finely after it: fewer steps, and less round-off
/// carried from step to step.
pub fn impulse_two_rate(
    system: &LinearSystem,
    impulse: &DVector<f64>,
    step_s: f64,
    (dense, every, sparse): (u64, usize, u64),
) -> Result<TimeSeries, SimError> {
    if !(step_s.is_finite() && step_s > 0.0) {
        return Err(SimError::NotPositive {
            what: "step",
            value: step_s,
        });
    }
    if dense.saturating_add(sparse) > MAX_STEPS || every == 0 {
        return Err(SimError::TooManySteps {
            steps: dense as f64 + sparse as f64,
            limit: MAX_STEPS as f64,
            min_step_s: step_s,
        });
    }
    let n = system.len();
    let (a, m_inv) = state_matrix(system)?;
    let mut q = DVector::zeros(n);
    let mut v = &m_inv * fit_load(n, impulse)?;
    let samples = usize::try_from(dense.saturating_add(sparse))
        .unwrap_or(usize::MAX)
        .saturating_add(1);
    let mut record = Record::reserve(n, samples)?;
    record.push(0.0, &q, &v);
    let mut fine = Exact::new(&a, &m_inv, step_s, None);
    march(
        &mut fine,
        dense,
        |k| k as f64 * step_s,
        &mut q,
        &mut v,
        &mut record,
    )?;
    let mut coarse = Exact::new(&a, &m_inv, every as f64 * step_s, None);
    let sparse_time = |j: u64| (dense + j * every as u64) as f64 * step_s;
    march(
        &mut coarse,
        sparse,
        sparse_time,
        &mut q,
        &mut v,
        &mut record,
    )?;
    Ok(record.finish(system, Integrator::Exact, step_s, dense + sparse))
}

/// `steps` steps of `stepper`, the state before step `k` at `time_of(k)` s, each state after
/// a step recorded; the cancellation polled every [`PROGRESS_EVERY`] steps.
fn march(
    stepper: &mut dyn Stepper,
    steps: u64,
    time_of: impl Fn(u64) -> f64,
    q: &mut DVector<f64>,
    v: &mut DVector<f64>,
    record: &mut Record,
) -> Result<(), SimError> {
    for k in 0..steps {
        stepper.step(time_of(k), q, v);
        record.push(time_of(k + 1), q, v);
        if (k + 1).is_multiple_of(PROGRESS_EVERY) {
            crate::cancel::check()?;
        }
    }
    Ok(())
}

/// The kept states of a run, its buffers reserved before the run starts: a size beyond the
/// memory is an error, not an abort.
struct Record {
    times_s: Vec<f64>,
    displacements: Vec<Vec<f64>>,
    velocities: Vec<Vec<f64>>,
}

impl Record {
    /// Room for `samples` states of `n` DOFs.
    fn reserve(n: usize, samples: usize) -> Result<Self, SimError> {
        let buffer = || -> Result<Vec<f64>, SimError> {
            let mut b = Vec::new();
            b.try_reserve_exact(samples)
                .map_err(|_| SimError::OutOfMemory {
                    bytes: (samples as f64) * (1 + 2 * n) as f64 * 8.0,
                })?;
            Ok(b)
        };
        Ok(Self {
            times_s: buffer()?,
            displacements: (0..n).map(|_| buffer()).collect::<Result<_, _>>()?,
            velocities: (0..n).map(|_| buffer()).collect::<Result<_, _>>()?,
        })
    }

    /// Keeps the state `(q, v)` at `t` s.
    fn push(&mut self, t: f64, q: &DVector<f64>, v: &DVector<f64>) {
        self.times_s.push(t);
        for i in 0..q.len() {
            self.displacements[i].push(q[i]);
            self.velocities[i].push(v[i]);
        }
    }

    /// The time series of `steps` steps of `step_s` by `integrator`.
    fn finish(
        self,
        system: &LinearSystem,
        integrator: Integrator,
        step_s: f64,
        steps: u64,
    ) -> TimeSeries {
        TimeSeries {
            times_s: self.times_s,
            displacements: self.displacements,
            velocities: self.velocities,
            dofs: system.dofs().to_vec(),
            integrator,
            step_s,
            steps,
        }
    }
}

/// A load vector on `n` DOFs: as is when it has `n` entries, zero-padded when it is a platform
/// wrench (6 entries) on a larger system, an error otherwise.
pub fn fit_load(n: usize, load: &DVector<f64>) -> Result<DVector<f64>, SimError> {
    if load.len() == n || (load.len() == 6 && n > 6) {
        Ok(pad(n, load.clone()))
    } else {
        Err(SimError::LoadSize {
            expected: n,
            got: load.len(),
        })
    }
}

/// Zero-pads (or keeps) a checked load.
fn pad(n: usize, load: DVector<f64>) -> DVector<f64> {
    if load.len() == n {
        load
    } else {
        let mut out = DVector::zeros(n);
        out.rows_mut(0, load.len()).copy_from(&load);
        out
    }
}
