//! The verification of the paper's Section 4.3, done openly: the linear two-body model (the
//! platform joined to the base by the 6-dof link `K`, optionally `C`; the base fixed or free)
//! is integrated in time under each Table A2 impulse, the oscillations of every output DOF are
//! identified blind from the simulated signal ([`crate::identify`]) and compared with the
//! analytic ones.
//!
//! # What is compared
//!
//! * **Expected terms** come from one function, [`expected_terms`]: the analytic impulse
//!   response ([`crate::response::ImpulseResponse`]), one term per distinct frequency, and for a
//!   free base one drift term (frequency 0, amplitude the rate) per output.
//!   * Undamped (`C = 0`): `A sin(ωt)` with signed `A` (Eqs. 11-18).
//!   * Damped (`C ≠ 0`): `e^{-σt} (A sin(ω_d t) + B cos(ω_d t))` from the complex modes
//!     ([`crate::damping::DampedSystem`], [`crate::response::ImpulseResponse::try_damped`]):
//!     damped frequency `ω_d = Im λ`, decay rate `σ = -Re λ`; `B = 0` for classical damping,
//!     non-zero where the damping couples the undamped modes. An over-damped mode has no such
//!     term and the verification refuses the model ([`VerifyError::Damping`]).
//! * **Drifts** (a free base) are checked when their rate, weighted, reaches the case's floor
//!   ratio of its largest weighted drift rate; a drift that symmetry makes zero (round-off,
//!   1e-16 of the rate) is listed and counted below the floor.
//! * **Outputs and floor**: the terms of every output are judged against the case's floor
//!   ([`crate::matching`]): [`VerifySettings::min_term_ratio`] of the case's largest
//!   oscillation (every output of the impulse, by `√(A² + B²)`), lifted to the analytic
//!   model's round-off. Terms below it are listed and counted, not checked; a DOF with no term
//!   at the floor is a silent output, which must not move by more than its terms' `Σ |A|` plus
//!   the amplitude tolerance of the case's largest term.
//! * **Identification**: blind (no frequencies given), with decay rates when `C ≠ 0`
//!   ([`IdentifyOptions::damped`]), with a trend on a free base; targets are matched by
//!   [`crate::matching::match_output`]. Terms closer than the record resolves form a cluster,
//!   compared by the combined response that a reference identification of the sampled analytic
//!   signal finds (its complex amplitude, frequency and decay rate).
//! * **Record and cost** ([`plan`]): with the default span (20 periods of the slowest mode) the
//!   record is lengthened to resolve the closest pair of checked terms when that takes at most
//!   [`MAX_AUTO_RECORD_STEPS`] steps ([`RecordChoice`] says what was chosen, and the span that
//!   would resolve the pair when it takes more). Where RK4 would need more than
//!   [`EXACT_ABOVE_STEPS`] steps and the integrator was not chosen by the user, the exact
//!   discretisation runs at [`EXACT_SAMPLES_PER_PERIOD`] steps per period of the highest mode.
//!   On a damped model whose fast modes die out early, the exact discretisation runs a
//!   two-rate record ([`TwoRateRecord`]): stepped and sampled at ten samples per period of the
//!   highest mode until every faster term has decayed below [`FADE_FRACTION`] of its floor,
//!   then stepped exactly at ten samples per period of the slower terms: far fewer steps (and
//!   far less round-off carried from step to step), and far fewer samples to identify.
//!   Records are decimated to about [`MAX_IDENTIFY_SAMPLES`] samples for the identification
//!   (never under [`MIN_SAMPLES_PER_PERIOD`] per period of the highest mode), and a run above
//!   [`MAX_CASE_STEPS`] steps per case is refused up front with its estimate.
//! * **Errors** are relative. Frequency: `|f_id - f| / f`. Amplitude, undamped:
//!   `|A_id - A| / |A|` with `A_id` = [`crate::identify::Component::signed_amplitude`]; damped:
//!   the error of the complex amplitude `A + iB`, `|(a_id - A) + i(b_id - B)| / |A + iB|` with
//!   `a_id`, `b_id` the identified sine and cosine coefficients, so that a wrong phase counts as
//!   well as a wrong size. Decay rate (damped models only): `|σ_id - σ| / σ`, or `|σ_id| / ω_d`
//!   (an error in the damping ratio) for a mode the damping leaves undamped (`σ = 0`, to
//!   [`UNDAMPED_DECAY_RATIO`]).
//! * **Pass/fail**: a term passes when its errors are within the tolerances (default the
//!   paper's 1e-5 for amplitude and frequency, [`DECAY_RATE_TOLERANCE`] for the decay rate). An
//!   output also fails when an unexpected component exceeds the amplitude tolerance times the
//!   case's largest expected term, and a case fails when a DOF with no expected response moves by more
//!   than the amplitude tolerance times the case's largest expected term.
//!
//! The convergence study ([`convergence`]) repeats the verification with RK4 at several steps
//! per period and fits the observed order `p` from `error ∝ (steps per period)^-p` by least
//! squares in log-log: from the frequency errors, the global phase error of RK4 (`θ⁴/120`, order
//! 4); the amplitude errors, RK4's numerical dissipation averaged over the record, fall at order
//! 5 (see [`crate::sim::rk4`]) and are fitted separately.

use nalgebra::DVector;
use rayon::prelude::*;

use crate::damping::{DampedSystem, DampingError};
use crate::identify::{Component, IdentifyError, IdentifyOptions, TwoRate, identify_two_rate};
use crate::model::Model;
use crate::modes::Modes;
use crate::response::{ImpulseResponse, TABLE_A2_IMPULSE};
use crate::sim::{
    self, DEFAULT_STEPS_PER_PERIOD, Duration, Excitation, Integrator, SimError, SimSettings,
    StepSize, TimeSeries,
};
use crate::system::LinearSystem;

/// The paper's threshold for amplitude and frequency errors (Section 4.1: "low relative errors
/// (<0.001%) are expected").
pub const PAPER_TOLERANCE: f64 = 1e-5;

/// The default threshold for decay-rate errors: the requirement that the identified
/// decay rates of the simulated impulse response match the complex eigenvalues to 1e-4
/// relative. RK4 at the paper's step is far inside it (its error in `σ` is about `θ⁴/24` plus
/// `θ⁵/(144 ζ)` relative, `θ = ωh`: 1e-6 at `ζ = 0.001`).
pub const DECAY_RATE_TOLERANCE: f64 = 1e-4;

/// A decay rate below this fraction of its mode's damped angular frequency (`ζ < 1e-12`) is
/// the round-off of a damping that leaves the mode undamped (a modal ratio of 0 turned into
/// `C` and back), and is taken as 0.
pub const UNDAMPED_DECAY_RATIO: f64 = 1e-12;

/// The steps per period of the convergence study: a factor 16 in step, from the coarsest step
/// that still resolves the highest mode well (10) upwards by halvings.
pub const CONVERGENCE_STEPS_PER_PERIOD: [f64; 5] = [10.0, 20.0, 40.0, 80.0, 160.0];

use crate::matching::Comparison;
pub use crate::matching::{ExpectedTerm, MATCH_WINDOW, TermKind};

/// Above this many RK4 steps per case, a verification whose integrator was not chosen by the
/// user runs the exact discretisation instead ([`VerifySettings::exact_above_steps`]): its cost
/// per step is one matrix-vector product whatever the highest mode, and its step need only
/// sample the highest mode ([`EXACT_SAMPLES_PER_PERIOD`]), not resolve it for accuracy.
pub const EXACT_ABOVE_STEPS: u64 = 400_000;

/// The exact discretisation's step when it replaces RK4: 20 samples per period of the highest
/// mode (ten times Nyquist), which the identifier resolves as well as a finer record.
pub const EXACT_SAMPLES_PER_PERIOD: f64 = 20.0;

/// The most steps a verification runs per case: above it the run is refused up front with the
/// estimate (a span or a step that is almost certainly not what was meant).
pub const MAX_CASE_STEPS: u64 = 4_000_000;

/// Records are identified from at most about this many samples (every `k`-th step kept, never
/// fewer than [`MIN_SAMPLES_PER_PERIOD`] per period of the highest mode): the least-squares
/// identification costs `O(samples)` per iteration, and more samples of a noise-free signal do
/// not make it more accurate.
pub const MAX_IDENTIFY_SAMPLES: u64 = 8_000;

/// The fewest samples per period of the highest mode that decimation keeps (Nyquist is 2).
pub const MIN_SAMPLES_PER_PERIOD: f64 = 10.0;

/// The longest record chosen automatically to resolve a close pair, in steps of the run: a
/// pair that needs more is not lengthened for (a record that cannot resolve it would only cost
/// time); the cluster check compares its combined response over the default span, and the
/// output says which `--duration` would resolve it.
pub const MAX_AUTO_RECORD_STEPS: u64 = 150_000;

/// What to verify and how.
#[derive(Debug, Clone, PartialEq)]
pub struct VerifySettings {
    /// The integrator and its step and span (default: RK4, 100 steps per period of the highest
    /// mode, 20 periods of the slowest).
    pub sim: SimSettings,
    /// The impulse of each case (N s, N m s). Default: Table A2's 0.01.
    pub impulse: f64,
    /// The input DOFs (indices into the system's DOFs). `None`: the six platform inputs.
    pub inputs: Option<Vec<usize>>,
    /// Relative amplitude tolerance. Default [`PAPER_TOLERANCE`].
    pub amplitude_tolerance: f64,
    /// Relative frequency tolerance. Default [`PAPER_TOLERANCE`].
    pub frequency_tolerance: f64,
    /// Relative decay-rate tolerance (damped models). Default [`DECAY_RATE_TOLERANCE`].
    pub decay_rate_tolerance: f64,
    /// Terms below this fraction of the case's largest oscillation (every output of the
    /// impulse) are not checked (the case's floor, [`crate::matching`]). Default 1e-4: ten times
    /// the identifier's detection floor (1e-5), so that a checked term is always sought.
    pub min_term_ratio: f64,
    /// Run the exact discretisation instead of RK4 when RK4 would need more than this many
    /// steps per case (`None`: never; the CLI's `--integrator` given explicitly). Default
    /// [`EXACT_ABOVE_STEPS`].
    pub exact_above_steps: Option<u64>,
    /// The identifier's options (`damped` and `trend` are set from the system).
    pub identify: IdentifyOptions,
    /// Keep each case's time series in the result (for plotting).
    pub keep_series: bool,
}

impl Default for VerifySettings {
    fn default() -> Self {
        Self {
            sim: SimSettings::default(),
            impulse: TABLE_A2_IMPULSE,
            inputs: None,
            amplitude_tolerance: PAPER_TOLERANCE,
            frequency_tolerance: PAPER_TOLERANCE,
            decay_rate_tolerance: DECAY_RATE_TOLERANCE,
            min_term_ratio: 1e-4,
            exact_above_steps: Some(EXACT_ABOVE_STEPS),
            identify: IdentifyOptions::default(),
            keep_series: false,
        }
    }
}

/// Why a verification cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VerifyError {
    /// The simulation cannot run.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The damped analytic response does not exist (an over-damped mode) or cannot be
    /// computed.
    #[error(transparent)]
    Damping(#[from] DampingError),
    /// A signal cannot be identified.
    #[error("identification of {dof} under {input}: {source}")]
    Identify {
        /// The input case.
        input: String,
        /// The output DOF.
        dof: String,
        /// Why.
        source: IdentifyError,
    },
    /// An input index is not a DOF of the system.
    #[error("input {index} is not a DOF of the {dofs}-DOF system")]
    Input {
        /// The index given.
        index: usize,
        /// The system's DOFs.
        dofs: usize,
    },
    /// The run would be too long: refused up front with the estimate.
    #[error(
        "{steps:.3e} {integrator} steps per case exceed the limit of {limit}: about {seconds:.0} s per case; shorten --duration or use a larger step"
    )]
    TooLarge {
        /// Steps per case the run would take.
        steps: f64,
        /// [`MAX_CASE_STEPS`].
        limit: u64,
        /// The integrator.
        integrator: Integrator,
        /// The estimated time per case (s).
        seconds: f64,
    },
    /// A tolerance or ratio is not a positive finite number.
    #[error("{what} must be a positive finite number (got {value})")]
    NotPositive {
        /// Which setting.
        what: &'static str,
        /// Its value.
        value: f64,
    },
}

/// The analytic response of `system` (with its undamped `modes`) to the impulse `impulse`
/// (N s, N m s, one entry per DOF): [`ImpulseResponse::new`] when `C = 0`, the complex modes'
/// decaying sines ([`ImpulseResponse::try_damped`]) otherwise.
pub fn analytic_response(
    system: &LinearSystem,
    modes: &Modes,
    impulse: &DVector<f64>,
) -> Result<ImpulseResponse, VerifyError> {
    if system.is_undamped() {
        Ok(ImpulseResponse::new(modes, impulse))
    } else {
        let damped = DampedSystem::try_new(modes, system.damping())?;
        Ok(ImpulseResponse::try_damped(&damped, impulse)?)
    }
}

/// The expected response of every output DOF to the impulse `impulse` (see the module doc):
/// undamped sines when `C = 0`, decaying sines from the complex modes otherwise. This is the
/// one source of analytic terms of the verification.
pub fn expected_terms(
    system: &LinearSystem,
    modes: &Modes,
    impulse: &DVector<f64>,
) -> Result<Vec<Vec<ExpectedTerm>>, VerifyError> {
    Ok(analytic_response(system, modes, impulse)?
        .outputs()
        .iter()
        .map(|terms| {
            terms
                .iter()
                .map(|t| ExpectedTerm {
                    frequency_hz: t.frequency_hz,
                    amplitude: t.amplitude,
                    cos_amplitude: t.cos_amplitude,
                    decay_rate_per_s: if t.decay_rate_per_s.abs()
                        <= UNDAMPED_DECAY_RATIO * std::f64::consts::TAU * t.frequency_hz
                    {
                        0.0
                    } else {
                        t.decay_rate_per_s
                    },
                })
                .collect()
        })
        .collect())
}

/// One expected term against its identified counterpart.
#[derive(Debug, Clone, PartialEq)]
pub struct TermCheck {
    /// Its role.
    pub kind: TermKind,
    /// The analytic term (for a cluster, the reference identification's component).
    pub expected: ExpectedTerm,
    /// The matched component (`None` for a drift or when nothing matched).
    pub identified: Option<Component>,
    /// The identified frequency (Hz); 0 for a drift.
    pub identified_frequency_hz: Option<f64>,
    /// The identified amplitude of `sin(ωt)`: undamped, the signed amplitude
    /// ([`Component::signed_amplitude`]); damped or a cluster, the sine coefficient
    /// ([`Component::sine_coefficient`]); for a drift, the fitted rate.
    pub identified_amplitude: Option<f64>,
    /// The identified cosine coefficient ([`Component::cosine_coefficient`]); damped models and
    /// clusters only.
    pub identified_cos_amplitude: Option<f64>,
    /// Its standard deviation.
    pub amplitude_std: Option<f64>,
    /// `|f_id - f| / f` (`None` for a drift).
    pub frequency_rel_error: Option<f64>,
    /// `|A_id - A| / |A|`, or for a damped model or a cluster the complex amplitude's (module
    /// doc).
    pub amplitude_rel_error: Option<f64>,
    /// `|σ_id - σ| / σ` (or `|σ_id| / ω_d` where `σ = 0`); damped oscillations only.
    pub decay_rate_rel_error: Option<f64>,
    /// The analytic terms it stands for: 1, or the size of its cluster.
    pub members: usize,
    /// Whether the term is checked (at or above the case's floor, [`CaseCheck::floor`], and
    /// not [`TermCheck::unresolvable`]).
    pub checked: bool,
    /// A secondary term that was found, but whose amplitude the record determines only to
    /// more than half the amplitude tolerance (the identification's own standard deviation,
    /// from the residual of the simulated signal, over `|A|`): the record cannot verify it to
    /// the tolerance, so it is not checked (and counted, [`Verification::unresolvable`]).
    pub unresolvable: bool,
    /// Whether it is within the tolerances (true when not checked).
    pub pass: bool,
}

/// One output DOF of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputCheck {
    /// The DOF name.
    pub dof: String,
    /// The expected terms and what was identified for each.
    pub terms: Vec<TermCheck>,
    /// Identified components that match no expected term.
    pub unexpected: Vec<Component>,
    /// The identification's residual RMS.
    pub residual_rms: f64,
    /// Terms below the case's floor (listed, not checked).
    pub below_floor: usize,
    /// Clusters of near-degenerate terms (compared by their combined response).
    pub clusters: usize,
    /// Whether every checked term passed and no large unexpected component was found.
    pub pass: bool,
}

/// A DOF with no expected response at or above the case's floor: it must not move by more than
/// its analytic terms allow (`Σ |A|`) plus the amplitude tolerance of the case's largest term.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SilentOutput {
    /// The DOF name.
    pub dof: String,
    /// Its largest simulated `|q|` (m, rad).
    pub peak: f64,
    /// `peak` over the case's largest expected amplitude.
    pub relative_peak: f64,
    /// The most it may move, over the case's largest amplitude: its terms' `Σ |A|` relative,
    /// plus the amplitude tolerance.
    pub relative_bound: f64,
    /// `relative_peak ≤ relative_bound`.
    pub pass: bool,
}

/// One impulse case.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseCheck {
    /// The input's name (`fx`, ..., `tz`, `base_fx`, ...).
    pub input: String,
    /// The input's DOF index.
    pub input_index: usize,
    /// The case's largest expected oscillation, weighted (m; [`crate::matching::dof_weights`]).
    pub largest: f64,
    /// The case's noise floor (m, a platform translation's; a rotation's is this over the radius
    /// of gyration): terms below it are not checked ([`crate::matching`]).
    pub floor: f64,
    /// The outputs with an expected response at or above the floor.
    pub outputs: Vec<OutputCheck>,
    /// The outputs without one.
    pub silent: Vec<SilentOutput>,
    /// The simulated response, when kept.
    pub series: Option<TimeSeries>,
    /// Whether every output and silent DOF passed.
    pub pass: bool,
}

/// How the record length was chosen.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RecordChoice {
    /// The span asked for or the default (s).
    pub requested_s: f64,
    /// The span that resolves the closest pair of checked terms (s), and that pair (Hz), when
    /// some output has two.
    pub resolving_s: Option<f64>,
    /// The closest pair of checked frequencies (Hz).
    pub closest_pair_hz: Option<(f64, f64)>,
    /// Whether the record was lengthened to resolve that pair.
    pub lengthened: bool,
    /// Whether the resolving span exceeds what is run automatically (its close pairs are then
    /// compared as clusters; `--duration` of `resolving_s` would resolve them).
    pub capped: bool,
}

/// A whole verification.
#[derive(Debug, Clone, PartialEq)]
pub struct Verification {
    /// The integrator.
    pub integrator: Integrator,
    /// Whether the integrator was switched from RK4 to the exact discretisation because RK4
    /// would have needed more than [`VerifySettings::exact_above_steps`] steps.
    pub switched_to_exact: bool,
    /// The step (s).
    pub step_s: f64,
    /// Steps per period of the highest mode that this step is.
    pub steps_per_period: f64,
    /// Steps taken per case.
    pub steps: u64,
    /// Every how many steps a sample was kept for the identification.
    pub sample_every: usize,
    /// The two-rate record, when one was run (then `step_s` is its fine step and `steps` its
    /// fine and coarse steps together).
    pub two_rate: Option<TwoRateRecord>,
    /// The simulated span (s).
    pub duration_s: f64,
    /// How the span was chosen.
    pub record: RecordChoice,
    /// Periods of the slowest flexible mode in the span.
    pub slowest_periods: f64,
    /// The highest natural frequency (Hz).
    pub highest_frequency_hz: f64,
    /// The lowest non-zero natural frequency (Hz).
    pub lowest_frequency_hz: f64,
    /// The impulse of each case (N s, N m s).
    pub impulse: f64,
    /// Whether `C ≠ 0` (decaying analytic terms, identification with decay rates).
    pub damped: bool,
    /// The system's DOF names.
    pub dofs: Vec<String>,
    /// The natural frequencies of `(K, M)` (Hz), ascending; zeros are rigid-body modes.
    pub frequencies_hz: Vec<f64>,
    /// The tolerances used.
    pub amplitude_tolerance: f64,
    /// The tolerances used.
    pub frequency_tolerance: f64,
    /// The tolerances used (applied to damped models only).
    pub decay_rate_tolerance: f64,
    /// The floor's fraction of each case's largest term ([`VerifySettings::min_term_ratio`]).
    pub min_term_ratio: f64,
    /// The cases.
    pub cases: Vec<CaseCheck>,
}

impl Verification {
    /// Whether every case passed.
    pub fn pass(&self) -> bool {
        self.cases.iter().all(|c| c.pass)
    }

    fn terms(&self) -> impl Iterator<Item = &TermCheck> {
        self.cases
            .iter()
            .flat_map(|c| &c.outputs)
            .flat_map(|o| &o.terms)
    }

    /// `(passed, total)` checked terms.
    pub fn checks(&self) -> (usize, usize) {
        self.terms()
            .filter(|t| t.checked)
            .fold((0, 0), |(p, n), t| (p + usize::from(t.pass), n + 1))
    }

    /// Found secondary terms that the record cannot verify to the tolerance
    /// ([`TermCheck::unresolvable`]).
    pub fn unresolvable(&self) -> usize {
        self.terms().filter(|t| t.unresolvable).count()
    }

    /// Terms below their case's floor, and clusters, over every output.
    pub fn below_floor_and_clusters(&self) -> (usize, usize) {
        self.cases
            .iter()
            .flat_map(|c| &c.outputs)
            .fold((0, 0), |(b, k), o| (b + o.below_floor, k + o.clusters))
    }

    /// The largest relative `(amplitude, frequency)` errors over the checked oscillation terms
    /// of the given kinds (`None` if some such term was not identified).
    pub fn max_errors(&self, kinds: &[TermKind]) -> Option<(f64, f64)> {
        let mut out = (0.0_f64, 0.0_f64);
        for t in self
            .terms()
            .filter(|t| t.checked && kinds.contains(&t.kind))
        {
            out.0 = out.0.max(t.amplitude_rel_error?);
            if t.kind != TermKind::Drift {
                out.1 = out.1.max(t.frequency_rel_error?);
            }
        }
        Some(out)
    }

    /// The largest relative decay-rate error over the checked oscillation terms of the given
    /// kinds: `Some(0)` for an undamped model, `None` if some such term was not identified.
    pub fn max_decay_rate_error(&self, kinds: &[TermKind]) -> Option<f64> {
        let mut out = 0.0_f64;
        for t in self
            .terms()
            .filter(|t| self.damped && t.checked && t.kind != TermKind::Drift)
            .filter(|t| kinds.contains(&t.kind))
        {
            out = out.max(t.decay_rate_rel_error?);
        }
        Some(out)
    }
}

/// Verifies a model's linear system (see the module doc).
pub fn verify(model: &Model, settings: &VerifySettings) -> Result<Verification, VerifyError> {
    verify_system(&LinearSystem::of_model(model), settings)
}

/// The run a verification will make: integrator, step, steps, decimation and record choice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// The integrator.
    pub integrator: Integrator,
    /// Whether it replaced RK4 (see [`EXACT_ABOVE_STEPS`]).
    pub switched_to_exact: bool,
    /// The step and span.
    pub resolved: sim::Resolved,
    /// Every how many steps a sample is kept.
    pub sample_every: usize,
    /// How the span was chosen.
    pub record: RecordChoice,
    /// The two-rate record, when the exact discretisation steps finely only while the fast
    /// modes live ([`TwoRateRecord`]).
    pub two_rate: Option<TwoRateRecord>,
}

/// A record stepped (exactly) and sampled finely while the modes above `above_hz` live, then
/// at ten samples per period of `above_hz` ([`sim::linear::impulse_two_rate`],
/// [`crate::identify::identify_two_rate`]): chosen where the exact discretisation replaces RK4
/// and every term above `above_hz` decays below [`FADE_FRACTION`] of its output's floor by
/// `until_s`, when it takes at most half the samples of one fine record.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TwoRateRecord {
    /// The fine step (s).
    pub step_s: f64,
    /// Fine steps, from `t = 0` to `until_s`.
    pub dense_steps: u64,
    /// The coarse step in fine steps.
    pub every: usize,
    /// Coarse steps, to the end of the record.
    pub sparse_steps: u64,
    /// When the fine part ends (s).
    pub until_s: f64,
    /// The highest frequency of a term that lives beyond `until_s` (Hz).
    pub above_hz: f64,
}

/// A fast term has died out when it is below this fraction of its output's floor: far below
/// anything checked, so that its alias on the coarse grid biases nothing.
pub const FADE_FRACTION: f64 = 1e-6;

/// The two-rate record of the plan (see [`TwoRateRecord`]), or `None`.
fn two_rate(cases: &[CaseTerms], dt: f64, duration_s: f64) -> Option<TwoRateRecord> {
    let terms: Vec<(ExpectedTerm, f64)> = cases
        .iter()
        .flat_map(|(e, floors)| {
            e.iter()
                .zip(floors)
                .flat_map(|(terms, &floor)| terms.iter().map(move |t| (*t, floor)))
        })
        .filter(|(t, _)| t.frequency_hz > 0.0)
        .collect();
    let fine = (duration_s / dt).ceil();
    let mut best: Option<(f64, TwoRateRecord)> = None;
    for &(slow, _) in &terms {
        let above_hz = slow.frequency_hz;
        let every = (1.0 / (MIN_SAMPLES_PER_PERIOD * above_hz * dt)).floor();
        if every < 4.0 {
            continue;
        }
        let until_s = terms
            .iter()
            .filter(|(t, _)| t.frequency_hz > above_hz)
            .map(|(t, floor)| {
                let fade = FADE_FRACTION * floor;
                if t.magnitude() <= fade {
                    0.0
                } else if t.decay_rate_per_s > 0.0 {
                    (t.magnitude() / fade).ln() / t.decay_rate_per_s
                } else {
                    f64::INFINITY
                }
            })
            .fold(0.0_f64, f64::max);
        let dense = ((until_s / dt / every).ceil() * every).max(every);
        if !(dense.is_finite() && dense < fine) {
            continue;
        }
        let sparse = ((fine - dense) / every).ceil();
        let cost = dense + sparse;
        if best.as_ref().is_none_or(|b| cost < b.0) {
            best = Some((
                cost,
                TwoRateRecord {
                    step_s: dt,
                    dense_steps: dense as u64,
                    every: every as usize,
                    sparse_steps: sparse as u64,
                    until_s: dense * dt,
                    above_hz,
                },
            ));
        }
    }
    best.filter(|b| b.0 <= 0.5 * fine).map(|b| b.1)
}

/// One case's expected terms (`[dof]`) and each output's floor in its own unit.
pub type CaseTerms = (Vec<Vec<ExpectedTerm>>, Vec<f64>);

/// The expected terms of every case (`[case][dof]`), and each case's floors.
fn expectations(
    system: &LinearSystem,
    modes: &Modes,
    settings: &VerifySettings,
    inputs: &[usize],
) -> Result<Vec<CaseTerms>, VerifyError> {
    let spread = crate::matching::spread(modes.frequencies_hz().as_slice());
    let weights = crate::matching::dof_weights(system.mass());
    inputs
        .iter()
        .map(|&input| {
            let mut load = DVector::zeros(system.len());
            load[input] = settings.impulse;
            let expected = expected_terms(system, modes, &load)?;
            let floor =
                crate::matching::case_floor(&expected, &weights, settings.min_term_ratio, spread);
            Ok((expected, crate::matching::output_floors(floor, &weights)))
        })
        .collect()
}

/// Plans the run (module doc): the record lengthened to resolve the closest checked pair
/// (capped at [`MAX_AUTO_RECORD_STEPS`]) when the span is the default, the exact
/// discretisation where RK4 would need more than [`VerifySettings::exact_above_steps`] steps,
/// the samples decimated to about [`MAX_IDENTIFY_SAMPLES`], and a refusal with the estimate
/// above [`MAX_CASE_STEPS`].
pub fn plan(system: &LinearSystem, settings: &VerifySettings) -> Result<Plan, VerifyError> {
    let modes = system.modes().map_err(SimError::from)?;
    let inputs = inputs_of(system, settings)?;
    let cases = expectations(system, &modes, settings, &inputs)?;
    plan_with(system, settings, &cases)
}

fn inputs_of(system: &LinearSystem, settings: &VerifySettings) -> Result<Vec<usize>, VerifyError> {
    let n = system.len();
    let inputs = settings
        .inputs
        .clone()
        .unwrap_or_else(|| (0..n.min(6)).collect());
    if let Some(&index) = inputs.iter().find(|&&i| i >= n) {
        return Err(VerifyError::Input { index, dofs: n });
    }
    Ok(inputs)
}

fn plan_with(
    system: &LinearSystem,
    settings: &VerifySettings,
    cases: &[CaseTerms],
) -> Result<Plan, VerifyError> {
    let mut sim_settings = settings.sim;
    let mut integrator = sim_settings.integrator;
    let mut switched_to_exact = false;
    let probe = sim::resolve_unbounded(system, &sim_settings)?;
    if let (Some(limit), Integrator::Rk4, StepSize::PerPeriod(_)) =
        (settings.exact_above_steps, integrator, sim_settings.step)
        && probe.steps_f > limit as f64
    {
        integrator = Integrator::Exact;
        switched_to_exact = true;
        sim_settings.step = StepSize::PerPeriod(EXACT_SAMPLES_PER_PERIOD);
    }
    let base = sim::resolve_unbounded(system, &sim_settings)?;
    let mut record = RecordChoice {
        requested_s: base.duration_s,
        resolving_s: None,
        closest_pair_hz: None,
        lengthened: false,
        capped: false,
    };
    let need = cases
        .iter()
        .filter_map(|(expected, floors)| crate::matching::required_record_s(expected, floors))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    if let Some((t, f1, f2)) = need {
        record.resolving_s = Some(t);
        record.closest_pair_hz = Some((f1, f2));
        if t > base.duration_s {
            if matches!(sim_settings.duration, Duration::SlowestPeriods(_)) {
                // A record that cannot resolve the pair anyway is not lengthened: the pair is
                // compared as a cluster over the default span.
                let cap = (MAX_AUTO_RECORD_STEPS as f64 * base.step_s).max(base.duration_s);
                record.capped = t > cap;
                if !record.capped {
                    record.lengthened = true;
                    sim_settings.duration = Duration::Seconds(t);
                }
            } else {
                record.capped = true;
            }
        }
    }
    let unbounded = sim::resolve_unbounded(system, &sim_settings)?;
    if unbounded.steps_f > MAX_CASE_STEPS as f64 {
        return Err(VerifyError::TooLarge {
            steps: unbounded.steps_f,
            limit: MAX_CASE_STEPS,
            integrator,
            seconds: unbounded.steps_f * SECONDS_PER_STEP_ESTIMATE * (system.len() as f64 / 6.0),
        });
    }
    let resolved = sim::resolve(system, &sim_settings)?;
    let per_period = 1.0 / (resolved.step_s * resolved.highest_frequency_hz);
    let by_count = (resolved.steps as f64 / MAX_IDENTIFY_SAMPLES as f64).ceil();
    let by_rate = (per_period / MIN_SAMPLES_PER_PERIOD).floor();
    let sample_every = by_count.min(by_rate).max(1.0) as usize;
    let two_rate = if switched_to_exact && !system.is_undamped() {
        two_rate(
            cases,
            resolved.step_s * sample_every as f64,
            resolved.duration_s,
        )
    } else {
        None
    };
    Ok(Plan {
        integrator,
        switched_to_exact,
        resolved,
        sample_every,
        record,
        two_rate,
    })
}

/// A rough cost of one step of a 6-DOF case with identification, for the refusal's estimate
/// (s; measured on the project's machine: about 1 µs of integration and 1 µs of identification
/// per kept step).
pub const SECONDS_PER_STEP_ESTIMATE: f64 = 2e-6;

/// Verifies any linear system (see the module doc).
pub fn verify_system(
    system: &LinearSystem,
    settings: &VerifySettings,
) -> Result<Verification, VerifyError> {
    verify_system_with(system, settings, &mut |_, _| {})
}

/// [`verify_system`], reporting `(cases done, cases)` after each case to `progress`.
pub fn verify_system_with(
    system: &LinearSystem,
    settings: &VerifySettings,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Verification, VerifyError> {
    verify_simulated(system, system, settings, progress)
}

/// The verification of the analytic model of `system` against simulations of `simulated` (a
/// system of the same DOFs): the same system for a verification, a perturbed one to show that
/// a model error fails it.
pub fn verify_simulated(
    system: &LinearSystem,
    simulated: &LinearSystem,
    settings: &VerifySettings,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Verification, VerifyError> {
    if simulated.len() != system.len() {
        return Err(VerifyError::Sim(SimError::LoadSize {
            expected: system.len(),
            got: simulated.len(),
        }));
    }
    for (what, value) in [
        ("impulse", settings.impulse),
        ("amplitude tolerance", settings.amplitude_tolerance),
        ("frequency tolerance", settings.frequency_tolerance),
        ("decay-rate tolerance", settings.decay_rate_tolerance),
        ("minimum term ratio", settings.min_term_ratio),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(VerifyError::NotPositive { what, value });
        }
    }
    let n = system.len();
    let modes = system.modes().map_err(SimError::from)?;
    let inputs = inputs_of(system, settings)?;
    let expected = expectations(system, &modes, settings, &inputs)?;
    let plan = plan_with(system, settings, &expected)?;
    let resolved = plan.resolved;
    let damped = !system.is_undamped();
    let free = modes.eigenvalues().iter().any(|&l| l == 0.0);
    // Room for every distinct flexible frequency (a spacecraft's appendages add modes), plus
    // the default margin: the identifier's capacity, not its answer.
    let flexible = modes.frequencies_hz().iter().filter(|&&f| f > 0.0).count();
    let options = IdentifyOptions {
        damped,
        trend: free,
        max_components: settings.identify.max_components.max(flexible + 2),
        ..settings.identify.clone()
    };
    let case = |(&input, (expected, floors)): (&usize, &CaseTerms)| {
        let mut load = DVector::zeros(n);
        load[input] = settings.impulse;
        let (series, sampling) = match plan.two_rate {
            Some(r) => (
                sim::linear::impulse_two_rate(
                    simulated,
                    &load,
                    r.step_s,
                    (r.dense_steps, r.every, r.sparse_steps),
                )?,
                TwoRate::Sparse {
                    dense: r.dense_steps as usize,
                    every: r.every,
                },
            ),
            None => (
                sim::linear::run(
                    simulated,
                    &Excitation::Impulse { load: load.clone() },
                    plan.integrator,
                    resolved.step_s,
                    resolved.steps,
                    plan.sample_every,
                )?,
                TwoRate::Uniform,
            ),
        };
        check_case(
            system,
            settings,
            &options,
            input,
            (expected, floors),
            (series, sampling),
        )
    };
    // The inputs' cases are independent: simulated and identified in parallel, in order, the
    // progress reported here as each one ends.
    progress(0, inputs.len());
    let (done, finished) = std::sync::mpsc::channel::<()>();
    let results: Vec<Result<CaseCheck, VerifyError>> = std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            inputs
                .par_iter()
                .zip(expected.par_iter())
                .map(|item| {
                    let result = case(item);
                    let _ = done.send(());
                    result
                })
                .collect()
        });
        for k in 0..inputs.len() {
            if finished.recv().is_err() {
                break;
            }
            progress(k + 1, inputs.len());
        }
        worker
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    });
    let cases = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    let (step_s, steps, sample_every) = match plan.two_rate {
        Some(r) => (r.step_s, r.dense_steps + r.sparse_steps, 1),
        None => (resolved.step_s, resolved.steps, plan.sample_every),
    };
    Ok(Verification {
        integrator: plan.integrator,
        switched_to_exact: plan.switched_to_exact,
        step_s,
        steps_per_period: 1.0 / (step_s * resolved.highest_frequency_hz),
        steps,
        sample_every,
        two_rate: plan.two_rate,
        duration_s: resolved.duration_s,
        record: plan.record,
        slowest_periods: resolved.duration_s * resolved.lowest_frequency_hz,
        highest_frequency_hz: resolved.highest_frequency_hz,
        lowest_frequency_hz: resolved.lowest_frequency_hz,
        impulse: settings.impulse,
        damped,
        dofs: system.dofs().to_vec(),
        frequencies_hz: modes.frequencies_hz().iter().copied().collect(),
        amplitude_tolerance: settings.amplitude_tolerance,
        frequency_tolerance: settings.frequency_tolerance,
        decay_rate_tolerance: settings.decay_rate_tolerance,
        min_term_ratio: settings.min_term_ratio,
        cases,
    })
}

/// Identifies and checks every output of one case.
fn check_case(
    system: &LinearSystem,
    settings: &VerifySettings,
    options: &IdentifyOptions,
    input: usize,
    (expected, floors): (&[Vec<ExpectedTerm>], &[f64]),
    (series, sampling): (TimeSeries, TwoRate),
) -> Result<CaseCheck, VerifyError> {
    let name = system.input_name(input);
    let weights = crate::matching::dof_weights(system.mass());
    // The case's largest weighted oscillation (m); output i's in its unit is this over w_i.
    let largest_w = crate::matching::case_largest(expected, &weights);
    // The drifts (a free base) have their own floor, the case's floor ratio times its largest
    // weighted drift rate: a drift that symmetry makes zero is round-off (1e-16 of the rate
    // the impulse gives), and is not checked.
    let ratio = if largest_w > 0.0 {
        floors.first().copied().unwrap_or(0.0) * weights.first().copied().unwrap_or(1.0) / largest_w
    } else {
        settings.min_term_ratio
    };
    let drift_floor_w = ratio
        * expected
            .iter()
            .zip(&weights)
            .flat_map(|(terms, w)| terms.iter().map(move |t| (t, w)))
            .filter(|(t, _)| t.frequency_hz == 0.0)
            .fold(0.0_f64, |a, (t, w)| a.max(w * t.magnitude()));
    let dt = series.sample_interval_s();
    let record_s = series.times_s.last().copied().unwrap_or(0.0);
    let mut outputs = Vec::new();
    let mut silent = Vec::new();
    for (dof, terms) in expected.iter().enumerate() {
        let signal = &series.displacements[dof];
        let dof_name = system.dofs()[dof].clone();
        let floor = floors[dof];
        let largest = largest_w / weights[dof];
        let scale = if largest > 0.0 { largest } else { 1.0 };
        let drift_floor = drift_floor_w / weights[dof];
        let drifts = terms
            .iter()
            .any(|t| t.frequency_hz == 0.0 && t.magnitude() >= drift_floor);
        if !drifts && terms.iter().all(|t| t.magnitude() < floor) {
            let peak = signal.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
            let allowed: f64 = terms.iter().map(ExpectedTerm::magnitude).sum();
            let relative_bound = allowed / scale + settings.amplitude_tolerance;
            silent.push(SilentOutput {
                dof: dof_name,
                peak,
                relative_peak: peak / scale,
                relative_bound,
                pass: peak / scale <= relative_bound,
            });
            continue;
        }
        let identify_error = |source| VerifyError::Identify {
            input: name.clone(),
            dof: dof_name.clone(),
            source,
        };
        let id = identify_two_rate(signal, dt, sampling, options).map_err(identify_error)?;
        let reference = || {
            let analytic = crate::matching::analytic_signal(terms, &series.times_s);
            identify_two_rate(&analytic, dt, sampling, options)
                .map(|r| r.components)
                .map_err(identify_error)
        };
        let matched =
            crate::matching::match_output(terms, &id.components, floor, record_s, reference)?;
        outputs.push(check_output(
            settings,
            options.damped,
            dof_name,
            (largest, drift_floor),
            matched,
            &id,
        ));
    }
    let pass = outputs.iter().all(|o| o.pass) && silent.iter().all(|s| s.pass);
    Ok(CaseCheck {
        input: name,
        input_index: input,
        largest: largest_w,
        floor: floors.first().copied().unwrap_or(0.0),
        outputs,
        silent,
        series: settings.keep_series.then_some(series),
        pass,
    })
}

/// Checks the matched targets of one output against the tolerances; `damped` selects the
/// damped comparison (complex amplitude, decay rate; module doc), `case_largest` scales the
/// unexpected components' bound, and a drift below `drift_floor` is not checked.
fn check_output(
    settings: &VerifySettings,
    damped: bool,
    dof: String,
    (case_largest, drift_floor): (f64, f64),
    matched: crate::matching::OutputMatch,
    id: &crate::identify::Identification,
) -> OutputCheck {
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    let mut terms = Vec::with_capacity(matched.terms.len());
    for m in &matched.terms {
        let e = m.expected;
        let check = if m.kind == TermKind::Drift {
            let slope = id.trend.map(|t| (t.slope_per_s, t.slope_std_per_s));
            let amplitude_rel_error = slope.map(|(s, _)| rel(s, e.amplitude));
            let checked = e.magnitude() >= drift_floor;
            let pass =
                !checked || amplitude_rel_error.is_some_and(|x| x <= settings.amplitude_tolerance);
            TermCheck {
                kind: TermKind::Drift,
                expected: e,
                identified: None,
                identified_frequency_hz: slope.map(|_| 0.0),
                identified_amplitude: slope.map(|(s, _)| s),
                identified_cos_amplitude: None,
                amplitude_std: slope.map(|(_, s)| s),
                frequency_rel_error: None,
                amplitude_rel_error,
                decay_rate_rel_error: None,
                members: 1,
                checked,
                unresolvable: false,
                pass,
            }
        } else {
            let c = m.identified;
            let complex = damped || m.kind == TermKind::Cluster;
            let cmp = c.map(|c| Comparison::new(&e, &c, complex));
            let frequency_rel_error = cmp.map(|x| x.frequency_rel_error);
            let amplitude_rel_error = cmp.map(|x| x.amplitude_rel_error);
            let decay_rate_rel_error = c.filter(|_| damped).map(|c| {
                let scale = if e.decay_rate_per_s.abs()
                    > UNDAMPED_DECAY_RATIO * std::f64::consts::TAU * e.frequency_hz
                {
                    e.decay_rate_per_s.abs()
                } else {
                    std::f64::consts::TAU * e.frequency_hz
                };
                (c.decay_rate_per_s - e.decay_rate_per_s).abs() / scale
            });
            let unresolvable = m.checked
                && m.kind == TermKind::Secondary
                && c.is_some_and(|c| {
                    let bound = 0.5 * settings.amplitude_tolerance * e.magnitude();
                    c.amplitude_std.is_nan() || c.amplitude_std > bound
                });
            let checked = m.checked && !unresolvable;
            let pass = !checked
                || (frequency_rel_error.is_some_and(|x| x <= settings.frequency_tolerance)
                    && amplitude_rel_error.is_some_and(|x| x <= settings.amplitude_tolerance)
                    && (!damped
                        || decay_rate_rel_error
                            .is_some_and(|x| x <= settings.decay_rate_tolerance)));
            TermCheck {
                kind: m.kind,
                expected: e,
                identified: c,
                identified_frequency_hz: c.map(|c| c.frequency_hz),
                identified_amplitude: cmp.map(|x| x.amplitude),
                identified_cos_amplitude: cmp.and_then(|x| x.cos_amplitude),
                amplitude_std: c.map(|c| c.amplitude_std),
                frequency_rel_error,
                amplitude_rel_error,
                decay_rate_rel_error,
                members: m.members,
                checked,
                unresolvable,
                pass,
            }
        };
        terms.push(check);
    }
    let quiet = matched
        .unexpected
        .iter()
        .all(|c| c.amplitude <= settings.amplitude_tolerance * case_largest);
    let pass = quiet && terms.iter().all(|t| t.pass);
    let drifts_below = terms
        .iter()
        .filter(|t| t.kind == TermKind::Drift && !t.checked)
        .count();
    OutputCheck {
        dof,
        terms,
        unexpected: matched.unexpected,
        residual_rms: id.residual_rms,
        below_floor: matched.below_floor + drifts_below,
        clusters: matched.clusters,
        pass,
    }
}

/// One row of the convergence study.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ConvergenceRow {
    /// The integrator.
    pub integrator: &'static str,
    /// Steps per period of the highest mode.
    pub steps_per_period: f64,
    /// The step (s).
    pub step_s: f64,
    /// The largest relative amplitude error of a primary oscillation.
    pub max_amplitude_rel_error: f64,
    /// The largest relative frequency error of a primary oscillation.
    pub max_frequency_rel_error: f64,
}

/// The convergence study.
#[derive(Debug, Clone, PartialEq)]
pub struct Convergence {
    /// RK4 at each steps-per-period, then the exact discretisation at the paper's step.
    pub rows: Vec<ConvergenceRow>,
    /// The order fitted to RK4's frequency errors (about 4).
    pub observed_order: f64,
    /// The order fitted to RK4's amplitude errors (about 5, see the module doc).
    pub observed_amplitude_order: f64,
}

/// Runs the convergence study (see the module doc) over the given steps per period; the
/// duration, impulse, inputs and tolerances come from `settings`.
pub fn convergence(
    system: &LinearSystem,
    settings: &VerifySettings,
    steps_per_period: &[f64],
) -> Result<Convergence, VerifyError> {
    let mut rows = Vec::new();
    let runs = steps_per_period
        .iter()
        .map(|&n| (Integrator::Rk4, n))
        .chain([(Integrator::Exact, DEFAULT_STEPS_PER_PERIOD)]);
    for (integrator, n) in runs {
        let s = VerifySettings {
            sim: SimSettings {
                integrator,
                step: StepSize::PerPeriod(n),
                ..settings.sim
            },
            keep_series: false,
            // The study is of the integrator asked for, at each step: never switched.
            exact_above_steps: None,
            ..settings.clone()
        };
        let v = verify_system(system, &s)?;
        let (a, f) = v
            .max_errors(&[TermKind::Primary])
            .unwrap_or((f64::INFINITY, f64::INFINITY));
        rows.push(ConvergenceRow {
            integrator: integrator.name(),
            steps_per_period: n,
            step_s: v.step_s,
            max_amplitude_rel_error: a,
            max_frequency_rel_error: f,
        });
    }
    let rk4: Vec<&ConvergenceRow> = rows.iter().filter(|r| r.integrator == "rk4").collect();
    let order = |err: &dyn Fn(&ConvergenceRow) -> f64| {
        let pts: Vec<(f64, f64)> = rk4
            .iter()
            .map(|r| (r.steps_per_period.ln(), err(r)))
            .filter(|(_, e)| e.is_finite() && *e > 0.0)
            .map(|(x, e)| (x, e.ln()))
            .collect();
        -slope(&pts)
    };
    Ok(Convergence {
        observed_order: order(&|r| r.max_frequency_rel_error),
        observed_amplitude_order: order(&|r| r.max_amplitude_rel_error),
        rows,
    })
}

/// The least-squares slope of `y` on `x` (NaN with fewer than two points).
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    if points.len() < 2 {
        return f64::NAN;
    }
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let (sxy, sxx) = points.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    sxy / sxx
}
