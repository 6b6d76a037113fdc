//! The validation of the paper's Section 4.4, done openly: the equivalent-stiffness model
//! checked against the nonlinear multibody hexapod ([`crate::multibody`]) with six physical
//! struts, as the paper checked it against Simscape Multibody.
//!
//! # What is compared
//!
//! 1. **Linearisation.** The multibody model linearised about equilibrium
//!    ([`crate::multibody::linearize()`]) against the equivalent model: its `K` (relative to
//!    `max|K|`), its `C` when the model is damped, and its natural frequencies.
//! 2. **Impulse cases.** Each Table A2 impulse (a jump of the platform's momentum at the
//!    reference point) through the nonlinear model, integrated by RKMK4; each output DOF's
//!    oscillations identified blind (the verification's identifier, `crate::identify`) and
//!    compared with the analytic response of the equivalent model ([`expected_outputs`]),
//!    matched by the verification's matcher ([`check_output`], [`crate::matching`]: terms below
//!    the case's floor, [`MIN_TERM_RATIO`] of its largest, are listed and not checked;
//!    near-degenerate terms are compared as a cluster); a checked term passes when its frequency
//!    and amplitude are within the tolerance (default the paper's 10% criterion,
//!    [`PAPER_CRITERION`]). With the default span, the record is lengthened to resolve the
//!    closest pair of checked terms when that takes at most [`MAX_AUTO_RECORD_STEPS`] steps
//!    ([`Validation::record`]). Each case reports its energy balance
//!    ([`crate::multibody::simulation`]). With a free base the outputs are the platform's
//!    motion relative to the base, in base axes, which carries no rigid-body drift; the expected
//!    terms are the 12-DOF response's platform terms less its base terms.
//! 3. **Strut mass.** At each leg-mass ratio `r` (each strut weighs `r` times the platform, in
//!    the default mass model of [`crate::multibody::strut`]): every flexible mode's frequency
//!    from the linearised multibody model, from the identified nonlinear simulation (one run
//!    with all six impulse components at once, so that every mode rings), and from the exact
//!    small-motion mass matrix of the strut model, `M + Σ M_strut`, computed independently from
//!    the struts' kinetic energy ([`crate::multibody::strut::Strut::small_motion_mass_matrix`]);
//!    and the relative shift `(f_r - f_0) / f_0` of the linearised frequency from the equivalent
//!    model's.
//! 4. **Discretised beam struts**, when a leg is a beam strut: the multibody model with each
//!    beam as [`SEGMENT_COUNTS`] rigid segments joined by the section's springs
//!    ([`crate::multibody::segmented`], no beam formula), linearised against the equivalent `K`;
//!    the error and its observed order ([`segmented_study`]).
//! 5. **Amplitude sweep** (on request). The impulse scaled over several decades; at each level
//!    the largest relative drift of the identified primary frequencies from the linear ones, so a
//!    user learns up to which amplitude the equivalent model holds.
//!
//! # Defaults
//!
//! The step is 200 per period of the highest linearised mode and the span 20 periods of the
//! slowest flexible mode, as in the verification (`crate::verification`): enough for the
//! identifier to resolve every frequency to far below 1e-5, with an energy drift below 1e-7.

use nalgebra::DVector;
use rayon::prelude::*;

use crate::dof::{DOF_NAMES, LOAD_NAMES};
use crate::geometry::LEG_COUNT;
use crate::identify::{Component, IdentifyError, IdentifyOptions, identify};
use crate::matching::{Comparison, ExpectedTerm, TermKind};
use crate::math::max_abs;
use crate::model::Model;
use crate::modes::{Modes, ModesError};
use crate::multibody::body::{MassMatrix, Speeds};
use crate::multibody::simulation::{DEFAULT_STEPS_PER_PERIOD, step_count};
use crate::multibody::strut::with_leg_mass_ratio;
use crate::multibody::{
    Hexapod, MultibodyError, SimulationOptions, Trajectory, linearize, simulate,
};
use crate::response::TABLE_A2_IMPULSE;
use crate::system::LinearSystem;
use crate::verification::RecordChoice;

/// The paper's pass criterion: 10% relative on frequencies and amplitudes.
pub const PAPER_CRITERION: f64 = 0.1;

/// The paper's leg-mass ratios: 0.01%, 0.1% and 1% of the platform per strut.
pub const DEFAULT_LEG_MASS_RATIOS: [f64; 3] = [1e-4, 1e-3, 1e-2];

/// Default span: 20 periods of the slowest flexible mode, the verification's choice.
pub const DEFAULT_PERIODS: f64 = 20.0;

/// Samples kept for identification: every 10th step, 20 per period of the highest mode at the
/// default step (Nyquist at 10 per period), which the identifier resolves as well as every step
/// at a tenth of the cost.
pub const SAMPLE_EVERY: usize = 10;

/// The amplitude sweep's default impulse multipliers: six decades, from Table A2's impulse
/// (micrometres) to 1e5 times it (a fifth of the leg length).
pub const DEFAULT_SWEEP_MULTIPLIERS: [f64; 6] = [1.0, 1e1, 1e2, 1e3, 1e4, 1e5];

/// The sweep's default linearity threshold: a relative frequency drift of 1e-3, a hundredth of
/// the paper's criterion and ten times the shift of the smallest strut mass studied.
pub const DEFAULT_SWEEP_TOLERANCE: f64 = 1e-3;

/// How the step is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    /// Steps per period of the highest linearised mode.
    PerPeriod(f64),
    /// Seconds.
    Seconds(f64),
}

/// What to validate and how.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidateSettings {
    /// The impulse of each case (N s, N m s). Default Table A2's 0.01.
    pub impulse: f64,
    /// The input DOFs (0..6: `fx`..`tz` on the platform). `None`: all six.
    pub inputs: Option<Vec<usize>>,
    /// The step. Default [`DEFAULT_STEPS_PER_PERIOD`] per period.
    pub step: Step,
    /// The span (s). `None`: [`DEFAULT_PERIODS`] periods of the slowest flexible mode.
    pub duration_s: Option<f64>,
    /// The pass tolerance, relative. Default [`PAPER_CRITERION`].
    pub tolerance: f64,
    /// The leg-mass ratios of the strut-mass study (each in `(0, 1]`).
    pub leg_mass_ratios: Vec<f64>,
    /// The amplitude sweep, when asked for.
    pub sweep: Option<SweepSettings>,
    /// Keep each impulse case's trajectory ([`ImpulseCase::trajectory`]), for figures.
    pub keep_series: bool,
}

impl Default for ValidateSettings {
    fn default() -> Self {
        Self {
            impulse: TABLE_A2_IMPULSE,
            inputs: None,
            step: Step::PerPeriod(DEFAULT_STEPS_PER_PERIOD as f64),
            duration_s: None,
            tolerance: PAPER_CRITERION,
            leg_mass_ratios: DEFAULT_LEG_MASS_RATIOS.to_vec(),
            sweep: None,
            keep_series: false,
        }
    }
}

/// The amplitude sweep's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSettings {
    /// Multipliers of the impulse. Default [`DEFAULT_SWEEP_MULTIPLIERS`].
    pub multipliers: Vec<f64>,
    /// The linearity threshold on the frequency drift. Default [`DEFAULT_SWEEP_TOLERANCE`].
    pub tolerance: f64,
}

impl Default for SweepSettings {
    fn default() -> Self {
        Self {
            multipliers: DEFAULT_SWEEP_MULTIPLIERS.to_vec(),
            tolerance: DEFAULT_SWEEP_TOLERANCE,
        }
    }
}

/// Why a validation cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ValidateError {
    /// The multibody model failed (bad strut mass ratio, leg collapse, divergence...).
    #[error("{context}: {error}")]
    Multibody {
        /// Which run.
        context: String,
        /// What failed.
        error: MultibodyError,
    },
    /// A modal analysis failed.
    #[error("{context}: {error}")]
    Modes {
        /// Which model.
        context: String,
        /// What failed.
        error: ModesError,
    },
    /// The identification of a signal failed.
    #[error("{context}: identification: {error}")]
    Identify {
        /// Which signal.
        context: String,
        /// What failed.
        error: IdentifyError,
    },
    /// A bad setting.
    #[error("{0}")]
    Setting(String),
}

/// The linearisation against the equivalent model.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LinearizationCheck {
    /// `max|K_lin - K| / max|K|`.
    pub stiffness_rel_error: f64,
    /// `max|C_lin - C| / max|C|` (`None` for an undamped model): the legs' dampers and the
    /// modal damping taken over as a viscous link.
    pub damping_rel_error: Option<f64>,
    /// The finite differences' own error estimate.
    pub fd_error_estimate: f64,
    /// The finite-difference steps (m, rad).
    pub fd_steps: [f64; 2],
    /// The equivalent model's natural frequencies (Hz), ascending.
    pub equivalent_frequencies_hz: Vec<f64>,
    /// The linearised multibody model's (Hz), ascending (with the model's own struts).
    pub frequencies_hz: Vec<f64>,
    /// The largest relative difference between the two (over the flexible modes).
    pub max_frequency_rel_error: f64,
}

/// One strut-mass study row.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MassStudyRow {
    /// Each strut's mass over the platform's.
    pub leg_mass_ratio: f64,
    /// The linearised multibody model's flexible frequencies (Hz), ascending.
    pub frequencies_hz: Vec<f64>,
    /// Those identified from the nonlinear simulation, mode by mode (Hz).
    pub identified_frequencies_hz: Vec<Option<f64>>,
    /// Those of the exact small-motion mass matrix of the strut model (Hz).
    pub exact_frequencies_hz: Vec<f64>,
    /// `(f_r - f_0) / f_0` of the linearised frequencies against the equivalent model's.
    pub relative_shift: Vec<f64>,
    /// The largest `|f_lin - f_exact| / f_exact`.
    pub linearized_rel_error: f64,
    /// The largest `|f_id - f_exact| / f_exact` (`None` if a mode was not identified), with
    /// `f_exact` the exact model's damped frequency when the legs have dampers; for a mode in a
    /// cluster, against the same identification of the exact model's analytic response.
    pub identified_rel_error: Option<f64>,
    /// Modes whose exact frequencies are distinct but closer than the record resolves
    /// ([`crate::matching::RESOLUTION_FACTOR`] resolutions `1/T`, after the record is
    /// lengthened within [`MAX_AUTO_RECORD_STEPS`]): each such cluster rings as one component.
    pub clustered_modes: usize,
    /// The simulation's energy balance.
    pub energy_relative_drift: f64,
}

/// The run parameters shared by every simulation.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RunParameters {
    /// The integrator's name.
    pub integrator: &'static str,
    /// The step (s).
    pub step_s: f64,
    /// Steps per period of the highest linearised mode that this is.
    pub steps_per_period: f64,
    /// The span (s).
    pub duration_s: f64,
    /// Steps per run.
    pub steps: usize,
    /// Sample interval for identification (s).
    pub sample_interval_s: f64,
}

/// The flexible frequencies (Hz) of `(K, M)`, ascending (rigid-body zeros dropped).
pub fn flexible_frequencies_hz(modes: &Modes) -> Vec<f64> {
    modes
        .frequencies_hz()
        .iter()
        .copied()
        .filter(|&f| f > 0.0)
        .collect()
}

fn modes_of(system: &LinearSystem, context: &str) -> Result<Modes, ValidateError> {
    system.modes().map_err(|error| ValidateError::Modes {
        context: context.to_string(),
        error,
    })
}

fn multibody(context: impl Into<String>) -> impl FnOnce(MultibodyError) -> ValidateError {
    let context = context.into();
    move |error| ValidateError::Multibody { context, error }
}

/// The run parameters for a model whose highest and lowest flexible frequencies are given.
pub fn run_parameters(
    settings: &ValidateSettings,
    highest_hz: f64,
    lowest_hz: f64,
) -> Result<RunParameters, ValidateError> {
    let step_s = match settings.step {
        Step::PerPeriod(n) => {
            if !(n.is_finite() && n > 0.0) {
                return Err(ValidateError::Setting(format!(
                    "steps per period must be a positive number (got {n})"
                )));
            }
            1.0 / (highest_hz * n)
        }
        Step::Seconds(h) => h,
    };
    let duration_s = settings.duration_s.unwrap_or(DEFAULT_PERIODS / lowest_hz);
    let steps = step_count(step_s, duration_s).map_err(multibody("settings"))?;
    Ok(RunParameters {
        integrator: "rkmk4",
        step_s,
        steps_per_period: 1.0 / (step_s * highest_hz),
        duration_s,
        steps,
        sample_interval_s: step_s * SAMPLE_EVERY as f64,
    })
}

/// Simulates `hexapod` after the platform impulse `impulse` (N s, N m s at the reference point).
pub fn run_impulse(
    hexapod: &Hexapod,
    impulse: &[f64; 6],
    run: &RunParameters,
) -> Result<Trajectory, MultibodyError> {
    let mut w = Speeds::zeros();
    for (i, v) in impulse.iter().enumerate() {
        w[i] = *v;
    }
    let initial = hexapod.impulse_state(&w)?;
    simulate(
        hexapod,
        &initial,
        &SimulationOptions {
            step_s: run.step_s,
            duration_s: run.duration_s,
            sample_every: SAMPLE_EVERY,
        },
    )
}

/// The exact small-motion model of `model`'s strut bodies: the equivalent `K` with
/// `M + Σ M_strut` (each strut's from its kinetic energy), and the model's `C` (its modal
/// damping on the modes with the struts' mass, as the multibody model takes it).
pub fn exact_small_motion_system(model: &Model, hexapod: &Hexapod) -> LinearSystem {
    let equivalent = LinearSystem::of_model(&model.with_massless_legs());
    let damping = LinearSystem::of_model(model).damping().clone();
    let n = equivalent.len();
    let struts: MassMatrix = hexapod
        .struts()
        .iter()
        .map(|s| s.small_motion_mass_matrix(hexapod.is_free_base()))
        .sum();
    let mass = equivalent.mass() + nalgebra::DMatrix::from_fn(n, n, |i, j| struts[(i, j)]);
    match LinearSystem::try_new(
        mass,
        damping,
        equivalent.stiffness().clone(),
        equivalent.dofs().to_vec(),
    ) {
        Ok(s) => s,
        Err(e) => unreachable!("same sizes as the equivalent system: {e}"),
    }
}

/// Checks the linearisation of `hexapod` (the model's own struts) against the equivalent model.
pub fn check_linearization(
    model: &Model,
    hexapod: &Hexapod,
) -> Result<LinearizationCheck, ValidateError> {
    let equivalent = LinearSystem::of_model(model);
    let lin = linearize(hexapod).map_err(multibody("linearisation"))?;
    let stiffness_rel_error = max_abs(&(lin.system().stiffness() - equivalent.stiffness()))
        / max_abs(equivalent.stiffness());
    let damping_rel_error = (!equivalent.is_undamped()).then(|| {
        max_abs(&(lin.system().damping() - equivalent.damping())) / max_abs(equivalent.damping())
    });
    let f0 = flexible_frequencies_hz(&modes_of(&equivalent, "equivalent model")?);
    let f = flexible_frequencies_hz(&modes_of(lin.system(), "linearised multibody model")?);
    let max_frequency_rel_error = f
        .iter()
        .zip(&f0)
        .map(|(a, b)| (a - b).abs() / b)
        .fold(0.0, f64::max);
    let (h_t, h_r) = lin.steps();
    Ok(LinearizationCheck {
        stiffness_rel_error,
        damping_rel_error,
        fd_error_estimate: lin.stiffness_fd_error(),
        fd_steps: [h_t, h_r],
        equivalent_frequencies_hz: f0,
        frequencies_hz: f,
        max_frequency_rel_error,
    })
}

/// The strut-mass study's linear part at one ratio: the linearised and exact frequencies and
/// the shifts (the identified frequencies are filled by [`mass_study`]).
pub fn mass_study_linear(
    model: &Model,
    ratio: f64,
) -> Result<(Hexapod, MassStudyRow), ValidateError> {
    mass_study_parts(model, ratio).map(|(hexapod, row, _)| (hexapod, row))
}

/// [`mass_study_linear`], with the exact small-motion model and its modes.
fn mass_study_parts(
    model: &Model,
    ratio: f64,
) -> Result<(Hexapod, MassStudyRow, (LinearSystem, Modes)), ValidateError> {
    let context = format!("leg mass ratio {ratio}");
    let massive = with_leg_mass_ratio(model, ratio).map_err(multibody(context.clone()))?;
    let hexapod = Hexapod::try_new(&massive).map_err(multibody(context.clone()))?;
    let lin = linearize(&hexapod).map_err(multibody(context.clone()))?;
    let f = flexible_frequencies_hz(&modes_of(lin.system(), &context)?);
    let exact_system = exact_small_motion_system(&massive, &hexapod);
    let exact_modes = modes_of(&exact_system, &context)?;
    let exact = flexible_frequencies_hz(&exact_modes);
    let f0 = flexible_frequencies_hz(&modes_of(
        &LinearSystem::of_model(&model.with_massless_legs()),
        "equivalent model",
    )?);
    let relative_shift = f.iter().zip(&f0).map(|(a, b)| (a - b) / b).collect();
    let linearized_rel_error = f
        .iter()
        .zip(&exact)
        .map(|(a, b)| (a - b).abs() / b)
        .fold(0.0, f64::max);
    Ok((
        hexapod,
        MassStudyRow {
            leg_mass_ratio: ratio,
            frequencies_hz: f,
            identified_frequencies_hz: Vec::new(),
            exact_frequencies_hz: exact,
            relative_shift,
            linearized_rel_error,
            identified_rel_error: None,
            clustered_modes: 0,
            energy_relative_drift: 0.0,
        },
        (exact_system, exact_modes),
    ))
}

/// Expected oscillations of the validated outputs for the platform impulse `impulse`: the
/// equivalent model's analytic response (the complex modes' decaying sines when it is damped,
/// [`crate::verification::analytic_response`]), for a free base the platform's terms less the
/// base's (module doc), by ascending frequency.
pub fn expected_outputs(
    system: &LinearSystem,
    modes: &Modes,
    impulse: &[f64; 6],
) -> Result<Vec<Vec<ExpectedTerm>>, ValidateError> {
    let n = system.len();
    let mut w = DVector::zeros(n);
    for (i, v) in impulse.iter().enumerate() {
        w[i] = *v;
    }
    let response = crate::verification::analytic_response(system, modes, &w).map_err(|e| {
        ValidateError::Setting(format!("the equivalent model's analytic response: {e}"))
    })?;
    let terms = |dof: usize| -> Vec<ExpectedTerm> {
        response
            .terms(dof)
            .iter()
            .filter(|t| t.frequency_hz > 0.0)
            .map(|t| ExpectedTerm {
                frequency_hz: t.frequency_hz,
                amplitude: t.amplitude,
                cos_amplitude: t.cos_amplitude,
                decay_rate_per_s: t.decay_rate_per_s,
            })
            .collect()
    };
    let mut out: Vec<Vec<ExpectedTerm>> = (0..6).map(terms).collect();
    if n == 12 {
        for (dof, list) in out.iter_mut().enumerate() {
            for t in terms(dof + 6) {
                match list
                    .iter_mut()
                    .find(|g| crate::modes::repeated(g.frequency_hz, t.frequency_hz))
                {
                    Some(g) => {
                        g.amplitude -= t.amplitude;
                        g.cos_amplitude -= t.cos_amplitude;
                    }
                    None => list.push(ExpectedTerm {
                        amplitude: -t.amplitude,
                        cos_amplitude: -t.cos_amplitude,
                        ..t
                    }),
                }
            }
            list.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        }
    }
    Ok(out)
}

/// Each leg's strut mass over the platform's (for reports).
pub fn strut_mass_ratios(model: &Model) -> [f64; LEG_COUNT] {
    std::array::from_fn(|i| model.legs[i].strut.mass_kg() / model.platform.mass_kg)
}

/// Runs `f` over `items` in parallel, results in order (rayon's indexed collect).
pub fn in_order<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    items.par_iter().map(f).collect()
}

/// One expected oscillation against what was identified.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TermReport {
    /// `primary` (the output's largest), `secondary` or `cluster` (the combined response of
    /// near-degenerate terms, [`crate::matching`]).
    pub kind: &'static str,
    /// The equivalent model's frequency (Hz).
    pub expected_frequency_hz: f64,
    /// The identified frequency (Hz).
    pub identified_frequency_hz: Option<f64>,
    /// The equivalent model's signed amplitude of `sin(ωt)` (m, rad).
    pub expected_amplitude: f64,
    /// The identified signed amplitude (m, rad).
    pub identified_amplitude: Option<f64>,
    /// `|f_id - f| / f`.
    pub frequency_rel_error: Option<f64>,
    /// `|A_id - A| / |A|` (for a cluster, of the complex amplitude).
    pub amplitude_rel_error: Option<f64>,
    /// Whether it reaches the case's floor ([`ImpulseCase::floor`]); a term below it is
    /// listed, not checked.
    pub checked: bool,
    /// Within the tolerance (true when not checked).
    pub pass: bool,
}

/// One output DOF of one impulse case.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct OutputReport {
    /// The DOF.
    pub dof: String,
    /// Its oscillations.
    pub terms: Vec<TermReport>,
}

/// One impulse case through the nonlinear model.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ImpulseCase {
    /// `fx`, ..., `tz`.
    pub input: String,
    /// The case's floor (m, a platform translation's; a rotation's is this over the radius of
    /// gyration): terms below it are not checked ([`crate::matching`]).
    pub floor: f64,
    /// Terms below the floor, over the outputs.
    pub below_floor: usize,
    /// Clusters of near-degenerate terms, over the outputs.
    pub clusters: usize,
    /// The outputs with an expected response at or above the floor.
    pub outputs: Vec<OutputReport>,
    /// `max |E + W_d - E(0)| / E(0)` over the run.
    pub energy_relative_drift: f64,
    /// Every term within the tolerance.
    pub pass: bool,
    /// The sampled run, when [`ValidateSettings::keep_series`] asked for it (not serialised).
    #[serde(skip)]
    pub trajectory: Option<Trajectory>,
}

/// A whole validation.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Validation {
    /// The run parameters of the impulse cases.
    pub run: RunParameters,
    /// How the span was chosen (lengthened to resolve the closest checked pair, or capped).
    pub record: RecordChoice,
    /// The impulse (N s, N m s).
    pub impulse: f64,
    /// The pass tolerance.
    pub tolerance: f64,
    /// Whether the base is free (outputs relative to it).
    pub free_base: bool,
    /// Each strut's mass over the platform's in the model as given.
    pub strut_mass_ratios: [f64; LEG_COUNT],
    /// The linearisation against the equivalent model.
    pub linearization: LinearizationCheck,
    /// The Table A2 cases.
    pub impulse_cases: Vec<ImpulseCase>,
    /// The strut-mass study.
    pub mass_study: Vec<MassStudyRow>,
    /// The amplitude sweep, when asked for.
    pub amplitude_sweep: Option<AmplitudeSweep>,
    /// The discretised-strut study, when a leg is a beam strut.
    pub segmented_struts: Option<Vec<SegmentedRow>>,
}

/// The segment counts of the discretised-strut study: doubling, to an error below
/// [`SEGMENTED_TOLERANCE`] on the corpus' beam legs.
pub const SEGMENT_COUNTS: [usize; 7] = [8, 16, 32, 64, 128, 256, 512];

/// What the finest discretisation must reach: the linearised `K` within this of the
/// equivalent model's, relative to its largest entry.
pub const SEGMENTED_TOLERANCE: f64 = 1e-8;

/// One discretisation of the beam struts (module doc of [`crate::multibody::segmented`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SegmentedRow {
    /// Rigid segments per strut.
    pub segments: usize,
    /// `max|K_lin - K| / max|K|` of the multibody model with these struts, linearised.
    pub stiffness_rel_error: f64,
    /// `log2(e(n/2) / e(n))` against the previous row.
    pub observed_order: Option<f64>,
}

/// The multibody model with each beam strut discretised into [`SEGMENT_COUNTS`] rigid
/// segments, linearised against the equivalent model's `K` (the beam's closed form): the error
/// and its observed order. `None` when no leg is a beam strut.
pub fn segmented_study(model: &Model) -> Result<Option<Vec<SegmentedRow>>, ValidateError> {
    if !model
        .legs
        .iter()
        .any(|l| crate::multibody::segmented::beam_strut(l).is_some())
    {
        return Ok(None);
    }
    let equivalent = LinearSystem::of_model(model);
    let scale = max_abs(equivalent.stiffness());
    let mut rows: Vec<SegmentedRow> = Vec::with_capacity(SEGMENT_COUNTS.len());
    for segments in SEGMENT_COUNTS {
        let context = format!("{segments} segments per strut");
        crate::cancel::check().map_err(|e| multibody(context.clone())(MultibodyError::from(e)))?;
        let hexapod =
            Hexapod::try_new_segmented(model, segments).map_err(multibody(context.clone()))?;
        let lin = linearize(&hexapod).map_err(multibody(context))?;
        let error = max_abs(&(lin.system().stiffness() - equivalent.stiffness())) / scale;
        let observed_order = rows
            .last()
            .map(|r| (r.stiffness_rel_error / error).log2())
            .filter(|o| o.is_finite());
        rows.push(SegmentedRow {
            segments,
            stiffness_rel_error: error,
            observed_order,
        });
    }
    Ok(Some(rows))
}

/// One level of the amplitude sweep.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SweepLevel {
    /// The impulse (N s, N m s).
    pub impulse: f64,
    /// The largest translation of the platform over the cases (m).
    pub peak_translation_m: f64,
    /// The largest rotation (rad).
    pub peak_rotation_rad: f64,
    /// The largest `|f_id - f| / f` of a primary oscillation over the cases.
    pub max_frequency_drift: Option<f64>,
    /// The largest energy drift over the cases.
    pub energy_relative_drift: f64,
    /// Why the level could not run (a leg collapsed, divergence), if it could not.
    pub failure: Option<String>,
}

/// The amplitude sweep.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AmplitudeSweep {
    /// The levels, by ascending impulse.
    pub levels: Vec<SweepLevel>,
    /// The linearity threshold on the frequency drift.
    pub tolerance: f64,
    /// The largest impulse whose drift stays within it (every smaller one too), if any.
    pub linear_up_to_impulse: Option<f64>,
}

impl Validation {
    /// Whether every impulse case passed.
    pub fn pass(&self) -> bool {
        self.impulse_cases.iter().all(|c| c.pass)
    }
}

pub use crate::matching::MATCH_WINDOW;

/// Terms below this fraction of the case's largest oscillation are not checked: the
/// verification's default ([`crate::verification::VerifySettings::min_term_ratio`]).
pub const MIN_TERM_RATIO: f64 = 1e-4;

/// The longest record chosen automatically to resolve a close pair, in steps: a pair that needs
/// more is compared as a cluster over the default span, and the output says which `--duration`
/// would resolve it.
pub const MAX_AUTO_RECORD_STEPS: usize = 300_000;

/// Frequencies within this fraction of each other are one repeated frequency (a symmetric
/// hexapod's pairs, split by round-off only), which rings as one: no pair to resolve.
pub const DEGENERATE_RELATIVE: f64 = 1e-9;

/// Identifies the oscillations of one sampled output blind ([`crate::identify`], default
/// options: up to eight components, a trend only when asked for, decay rates when the model is
/// damped).
fn identify_signal(
    signal: &[f64],
    dt_s: f64,
    trend: bool,
    damped: bool,
    context: &str,
) -> Result<Vec<Component>, ValidateError> {
    let options = IdentifyOptions {
        trend,
        damped,
        ..IdentifyOptions::default()
    };
    let id = identify(signal, dt_s, &options).map_err(|error| ValidateError::Identify {
        context: context.to_string(),
        error,
    })?;
    Ok(id.components)
}

/// Checks one output: its targets ([`crate::matching::match_output`], the reference
/// identification of the analytic signal sampled every `dt_s` for clusters) against
/// `tolerance` (the amplitudes only when `amplitudes_exact`: an undamped model's).
#[allow(clippy::too_many_arguments)]
pub fn check_output(
    expected: &[ExpectedTerm],
    identified: &[Component],
    floor: f64,
    samples: usize,
    dt_s: f64,
    damped: bool,
    tolerance: f64,
    context: &str,
) -> Result<(Vec<TermReport>, usize, usize), ValidateError> {
    let record_s = (samples.max(1) - 1) as f64 * dt_s;
    let reference = || {
        let times: Vec<f64> = (0..samples).map(|k| k as f64 * dt_s).collect();
        let analytic = crate::matching::analytic_signal(expected, &times);
        identify_signal(
            &analytic,
            dt_s,
            false,
            damped,
            &format!("{context}, analytic reference"),
        )
    };
    let m = crate::matching::match_output(expected, identified, floor, record_s, reference)?;
    let amplitudes_exact = !damped;
    let terms = m
        .terms
        .iter()
        .filter(|t| t.kind != TermKind::Drift)
        .map(|t| {
            let cluster = t.kind == TermKind::Cluster;
            let e = t.expected;
            let c = t.identified;
            let cmp = c.map(|c| Comparison::new(&e, &c, cluster));
            let frequency_rel_error = cmp.map(|x| x.frequency_rel_error);
            let amplitude_rel_error = cmp.map(|x| x.amplitude_rel_error);
            TermReport {
                kind: match t.kind {
                    TermKind::Primary => "primary",
                    TermKind::Cluster => "cluster",
                    _ => "secondary",
                },
                expected_frequency_hz: e.frequency_hz,
                identified_frequency_hz: c.map(|c| c.frequency_hz),
                expected_amplitude: e.amplitude,
                identified_amplitude: cmp.map(|x| x.amplitude),
                frequency_rel_error,
                amplitude_rel_error,
                checked: t.checked,
                pass: !t.checked
                    || (frequency_rel_error.is_some_and(|e| e <= tolerance)
                        && (!amplitudes_exact
                            || amplitude_rel_error.is_some_and(|e| e <= tolerance))),
            }
        })
        .collect();
    Ok((terms, m.below_floor, m.clusters))
}

/// Runs the whole validation of `model` (module doc).
pub fn validate(model: &Model, settings: &ValidateSettings) -> Result<Validation, ValidateError> {
    let hexapod = Hexapod::try_new(model).map_err(multibody("multibody model"))?;
    let linearization = check_linearization(model, &hexapod)?;
    let lin_f = &linearization.frequencies_hz;
    let (Some(&lowest), Some(&highest)) = (lin_f.first(), lin_f.last()) else {
        return Err(ValidateError::Setting(
            "the model has no flexible mode".into(),
        ));
    };
    let mut run = run_parameters(settings, highest, lowest)?;
    let equivalent = LinearSystem::of_model(model);
    let damped = !equivalent.is_undamped();
    let modes = modes_of(&equivalent, "equivalent model")?;
    let inputs: Vec<usize> = settings.inputs.clone().unwrap_or_else(|| (0..6).collect());
    if let Some(&bad) = inputs.iter().find(|&&i| i >= 6) {
        return Err(ValidateError::Setting(format!(
            "input index {bad} is not a platform input (0..6)"
        )));
    }
    for &r in &settings.leg_mass_ratios {
        with_leg_mass_ratio(model, r).map_err(multibody("leg mass ratio"))?;
    }
    let impulse_of = |i: usize, scale: f64| {
        let mut w = [0.0; 6];
        w[i] = scale;
        w
    };
    let weights = crate::matching::dof_weights(equivalent.mass());
    let expected: Vec<crate::verification::CaseTerms> = inputs
        .iter()
        .map(|&i| {
            let e = expected_outputs(&equivalent, &modes, &impulse_of(i, settings.impulse))?;
            let floor = crate::matching::case_floor(
                &e,
                &weights,
                MIN_TERM_RATIO,
                crate::matching::spread(&linearization.equivalent_frequencies_hz),
            );
            Ok((e, crate::matching::output_floors(floor, &weights)))
        })
        .collect::<Result<_, ValidateError>>()?;
    let record = choose_record(settings, &mut run, &expected)?;
    // Impulse cases and strut-mass runs are independent: run them in parallel, in order.
    let cases = in_order(&inputs, |&i| -> Result<ImpulseCase, ValidateError> {
        let name = LOAD_NAMES[i];
        let w = impulse_of(i, settings.impulse);
        let t = run_impulse(&hexapod, &w, &run).map_err(multibody(format!("case {name}")))?;
        let k = inputs.iter().position(|&j| j == i).unwrap_or(0);
        let (expected, floors) = &expected[k];
        let mut outputs = Vec::new();
        let (mut below_floor, mut clusters) = (0, 0);
        for (dof, terms) in expected.iter().enumerate() {
            let floor = &floors[dof];
            if terms.iter().all(|t| t.magnitude() < *floor) {
                below_floor += terms.len();
                continue;
            }
            let dof_name = DOF_NAMES[dof];
            let context = format!("case {name}, {dof_name}");
            let series = t.series(dof);
            let found = identify_signal(&series, t.sample_interval_s, false, damped, &context)?;
            let (terms, below, cl) = check_output(
                terms,
                &found,
                *floor,
                series.len(),
                t.sample_interval_s,
                damped,
                settings.tolerance,
                &context,
            )?;
            below_floor += below;
            clusters += cl;
            outputs.push(OutputReport {
                dof: dof_name.to_string(),
                terms,
            });
        }
        let pass = outputs.iter().flat_map(|o| &o.terms).all(|t| t.pass);
        Ok(ImpulseCase {
            input: name.to_string(),
            floor: floors[0],
            below_floor,
            clusters,
            outputs,
            energy_relative_drift: t.energy_relative_drift,
            pass,
            trajectory: settings.keep_series.then_some(t),
        })
    });
    let impulse_cases = cases.into_iter().collect::<Result<Vec<_>, _>>()?;
    let rows = in_order(&settings.leg_mass_ratios, |&r| {
        mass_study(model, r, settings)
    });
    let mass_study = rows.into_iter().collect::<Result<Vec<_>, _>>()?;
    let amplitude_sweep = match &settings.sweep {
        Some(sweep) => Some(amplitude_sweep(
            &hexapod,
            &equivalent,
            &modes,
            &inputs,
            &run,
            settings,
            sweep,
        )?),
        None => None,
    };
    Ok(Validation {
        run,
        record,
        impulse: settings.impulse,
        tolerance: settings.tolerance,
        free_base: hexapod.is_free_base(),
        strut_mass_ratios: strut_mass_ratios(model),
        linearization,
        impulse_cases,
        mass_study,
        amplitude_sweep,
        segmented_struts: segmented_study(model)?,
    })
}

/// The longest record the defaults lengthen to: [`MAX_AUTO_RECORD_STEPS`] steps, or the span
/// already chosen if longer (s).
fn auto_record_cap_s(run: &RunParameters) -> f64 {
    (MAX_AUTO_RECORD_STEPS as f64 * run.step_s).max(run.duration_s)
}

/// Lengthens the default span to resolve the closest pair of checked terms when that takes at
/// most [`MAX_AUTO_RECORD_STEPS`] steps; says what was chosen.
fn choose_record(
    settings: &ValidateSettings,
    run: &mut RunParameters,
    expected: &[crate::verification::CaseTerms],
) -> Result<RecordChoice, ValidateError> {
    let mut record = RecordChoice {
        requested_s: run.duration_s,
        resolving_s: None,
        closest_pair_hz: None,
        lengthened: false,
        capped: false,
    };
    let need = expected
        .iter()
        .filter_map(|(e, floors)| crate::matching::required_record_s(e, floors))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    if let Some((t, f1, f2)) = need {
        record.resolving_s = Some(t);
        record.closest_pair_hz = Some((f1, f2));
        if t > run.duration_s {
            if settings.duration_s.is_none() {
                // A record that cannot resolve the pair anyway is not lengthened: the pair is
                // compared as a cluster over the default span.
                let cap = auto_record_cap_s(run);
                record.capped = t > cap;
                if !record.capped {
                    record.lengthened = true;
                    run.duration_s = t;
                    run.steps =
                        step_count(run.step_s, run.duration_s).map_err(multibody("settings"))?;
                }
            } else {
                record.capped = true;
            }
        }
    }
    Ok(record)
}

/// One row of the strut-mass study (module doc).
pub fn mass_study(
    model: &Model,
    ratio: f64,
    settings: &ValidateSettings,
) -> Result<MassStudyRow, ValidateError> {
    let (hexapod, mut row, (exact_system, modes)) = mass_study_parts(model, ratio)?;
    let (Some(&lowest), Some(&highest)) = (row.frequencies_hz.first(), row.frequencies_hz.last())
    else {
        return Err(ValidateError::Setting(
            "the model has no flexible mode".into(),
        ));
    };
    let mut run = run_parameters(settings, highest, lowest)?;
    let exact = row.exact_frequencies_hz.clone();
    let distinct = |lo: f64, hi: f64| hi - lo > DEGENERATE_RELATIVE * hi;
    if settings.duration_s.is_none() {
        // Lengthened to resolve every distinct pair that the record cap allows (as the impulse
        // cases' record); the pairs beyond it stay clusters.
        let cap = auto_record_cap_s(&run);
        let need = exact
            .windows(2)
            .filter(|w| distinct(w[0], w[1]))
            .map(|w| crate::matching::resolving_record_s(w[1] - w[0]))
            .filter(|&t| t <= cap)
            .fold(run.duration_s, f64::max);
        if need > run.duration_s {
            run.duration_s = need;
            run.steps = step_count(run.step_s, need).map_err(multibody("settings"))?;
        }
    }
    let w = [settings.impulse; 6];
    let damped = hexapod.is_damped();
    let t =
        run_impulse(&hexapod, &w, &run).map_err(multibody(format!("leg mass ratio {ratio}")))?;
    let mut found: Vec<Component> = Vec::new();
    for (dof, name) in DOF_NAMES.iter().enumerate() {
        found.extend(identify_signal(
            &t.series(dof),
            t.sample_interval_s,
            false,
            damped,
            &format!("leg mass ratio {ratio}, {name}"),
        )?);
    }
    // Each mode's cluster span: adjacent exact frequencies closer than the record resolves
    // are chained into one (an exactly repeated frequency rings as one, and is no cluster).
    let resolution_hz = crate::matching::RESOLUTION_FACTOR / run.duration_s;
    let mut spans: Vec<(f64, f64)> = Vec::with_capacity(exact.len());
    let mut first = 0;
    for j in 0..exact.len() {
        if j + 1 == exact.len() || exact[j + 1] - exact[j] >= resolution_hz {
            spans.extend((first..=j).map(|_| (exact[first], exact[j])));
            first = j + 1;
        }
    }
    row.clustered_modes = spans.iter().filter(|(lo, hi)| distinct(*lo, *hi)).count();
    let distance = |f: f64, (lo, hi): (f64, f64)| (lo - f).max(f - hi).max(0.0);
    // The component of a mode (or of its cluster) with the largest amplitude over the outputs.
    let strongest = |components: &[Component], span: (f64, f64), f: f64| {
        components
            .iter()
            .filter(|c| distance(c.frequency_hz, span) <= MATCH_WINDOW * f)
            .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
            .map(|c| c.frequency_hz)
    };
    // The exact small-motion model's damped frequencies (what a damped simulation rings at)
    // and, for the clusters, which ring as one component whose fitted frequency depends on the
    // record, the same identification of its analytic response sampled as the simulation was
    // (as the impulse cases compare their clusters).
    let mut reference = Vec::new();
    let mut damped_hz: Vec<(f64, f64)> = Vec::new();
    if damped || row.clustered_modes > 0 {
        let context = format!("leg mass ratio {ratio}, exact small-motion model");
        let setting = |e: &dyn std::fmt::Display| ValidateError::Setting(format!("{context}: {e}"));
        if damped {
            let system = crate::damping::DampedSystem::try_new(&modes, exact_system.damping())
                .map_err(|e| setting(&e))?;
            damped_hz = system
                .modes()
                .iter()
                .map(|m| (m.natural_frequency_hz, m.frequency_hz))
                .collect();
        }
        if row.clustered_modes > 0 {
            let impulse =
                DVector::from_fn(exact_system.len(), |i, _| if i < 6 { w[i] } else { 0.0 });
            let response = crate::verification::analytic_response(&exact_system, &modes, &impulse)
                .map_err(|e| setting(&e))?;
            let samples: Vec<DVector<f64>> = (0..t.displacements.len())
                .map(|k| response.displacement(k as f64 * t.sample_interval_s))
                .collect();
            for dof in 0..6 {
                // With a free base the outputs are the platform's motion relative to the base.
                let signal: Vec<f64> = samples
                    .iter()
                    .map(|x| {
                        if x.len() > 6 {
                            x[dof] - x[6 + dof]
                        } else {
                            x[dof]
                        }
                    })
                    .collect();
                reference.extend(identify_signal(
                    &signal,
                    t.sample_interval_s,
                    false,
                    damped,
                    &context,
                )?);
            }
        }
    }
    // The frequency a mode of natural frequency `f` rings at.
    let ringing = |f: f64| {
        damped_hz
            .iter()
            .min_by(|a, b| (a.0 - f).abs().total_cmp(&(b.0 - f).abs()))
            .map_or(f, |&(_, d)| d)
    };
    row.identified_frequencies_hz = spans
        .iter()
        .zip(&exact)
        .map(|(&span, &f)| strongest(&found, span, f))
        .collect();
    row.identified_rel_error = row
        .identified_frequencies_hz
        .iter()
        .zip(spans.iter().zip(&exact))
        .map(|(id, (&span, &f))| {
            let want = if distinct(span.0, span.1) {
                strongest(&reference, span, f)?
            } else {
                ringing(f)
            };
            id.map(|id| (id - want).abs() / f)
        })
        .try_fold(0.0_f64, |m, e| e.map(|e| m.max(e)));
    row.energy_relative_drift = t.energy_relative_drift;
    Ok(row)
}

/// The amplitude sweep (module doc): each level runs every input; a level where the model
/// fails (a leg collapses) is reported as such and ends the sweep.
fn amplitude_sweep(
    hexapod: &Hexapod,
    equivalent: &LinearSystem,
    modes: &Modes,
    inputs: &[usize],
    run: &RunParameters,
    settings: &ValidateSettings,
    sweep: &SweepSettings,
) -> Result<AmplitudeSweep, ValidateError> {
    let damped = !equivalent.is_undamped();
    let mut levels = Vec::new();
    let mut multipliers = sweep.multipliers.clone();
    multipliers.sort_by(f64::total_cmp);
    for m in multipliers {
        let impulse = settings.impulse * m;
        let results = in_order(
            inputs,
            |&i| -> Result<(f64, f64, Option<f64>, f64), MultibodyError> {
                let mut w = [0.0; 6];
                w[i] = impulse;
                let t = run_impulse(hexapod, &w, run)?;
                let peak_t = t
                    .displacements
                    .iter()
                    .map(|x| x.fixed_rows::<3>(0).norm())
                    .fold(0.0, f64::max);
                let peak_r = t
                    .displacements
                    .iter()
                    .map(|x| x.fixed_rows::<3>(3).norm())
                    .fold(0.0, f64::max);
                let expected = expected_outputs(equivalent, modes, &w).unwrap_or_default();
                let weights = crate::matching::dof_weights(equivalent.mass());
                let floor = crate::matching::case_floor(&expected, &weights, MIN_TERM_RATIO, 1.0);
                let mut drift = Some(0.0_f64);
                for (dof, terms) in expected.iter().enumerate() {
                    let floor = floor / weights[dof];
                    let Some(primary) = terms
                        .iter()
                        .max_by(|a, b| a.magnitude().total_cmp(&b.magnitude()))
                        .filter(|p| p.magnitude() >= floor)
                    else {
                        continue;
                    };
                    let found = identify_signal(
                        &t.series(dof),
                        t.sample_interval_s,
                        true,
                        damped,
                        "amplitude sweep",
                    )
                    .unwrap_or_default();
                    let best = found
                        .iter()
                        .map(|c| {
                            (c.frequency_hz - primary.frequency_hz).abs() / primary.frequency_hz
                        })
                        .fold(None, |m: Option<f64>, e| Some(m.map_or(e, |m| m.min(e))));
                    drift = match (drift, best) {
                        (Some(d), Some(b)) => Some(d.max(b)),
                        _ => None,
                    };
                }
                Ok((peak_t, peak_r, drift, t.energy_relative_drift))
            },
        );
        let mut level = SweepLevel {
            impulse,
            peak_translation_m: 0.0,
            peak_rotation_rad: 0.0,
            max_frequency_drift: Some(0.0),
            energy_relative_drift: 0.0,
            failure: None,
        };
        for (i, r) in inputs.iter().zip(results) {
            match r {
                Ok((pt, pr, d, e)) => {
                    level.peak_translation_m = level.peak_translation_m.max(pt);
                    level.peak_rotation_rad = level.peak_rotation_rad.max(pr);
                    level.max_frequency_drift = match (level.max_frequency_drift, d) {
                        (Some(a), Some(b)) => Some(a.max(b)),
                        _ => None,
                    };
                    level.energy_relative_drift = level.energy_relative_drift.max(e);
                }
                Err(e) => {
                    level
                        .failure
                        .get_or_insert(format!("case {}: {e}", LOAD_NAMES[*i]));
                    level.max_frequency_drift = None;
                }
            }
        }
        let failed = level.failure.is_some();
        levels.push(level);
        if failed {
            break;
        }
    }
    let linear_up_to_impulse = levels
        .iter()
        .take_while(|l| l.max_frequency_drift.is_some_and(|d| d <= sweep.tolerance))
        .last()
        .map(|l| l.impulse);
    Ok(AmplitudeSweep {
        levels,
        tolerance: sweep.tolerance,
        linear_up_to_impulse,
    })
}
