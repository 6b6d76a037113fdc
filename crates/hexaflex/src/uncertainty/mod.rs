//! Monte Carlo over manufacturing tolerances: the spread of the natural frequencies of a
//! hexapod built from toleranced parts: the six of the platform on a fixed base, or on a free
//! base the whole model's `n` flexible modes (platform, base and appendages, the six rigid-body
//! modes left out), the frequencies every other command gives for the model.
//!
//! # Pipeline
//!
//! ```text
//! sample i ──sampler──▶ as-built parts (or why they are impossible)
//!          ──fast path──▶ assembled pose, K, M, six frequencies, mass-normalised shapes
//!            (free base: general path, the whole model's n flexible frequencies and shapes)
//!          ──statistics──▶ per-mode mean, std, min, max, percentiles; the worst sample
//! ```
//!
//! `n`, the number of modes, is the nominal model's: 6 on a fixed base, the whole model's
//! flexible-mode count on a free one (6 plus the appendages' modes). Every per-mode quantity
//! below (statistics, histograms, columns, the worst sample's frequencies) has `n` entries.
//!
//! Each sample solves the full model: no quantity is linearised about the nominal design. Every
//! fixed-base model runs on the fast path ([`crate::fast`]): the paper's axial legs on its
//! axial kernel, any other (beam legs, flexure joints, leg matrices, preload, gravity, strut
//! masses) on its full kernel ([`crate::fast::full`]). A sample the fast path cannot carry (its
//! eigen-solver did not converge) goes through the general path ([`general`]), which assembles
//! the whole as-built model ([`crate::assembled`]) and solves it with `modes.rs`; never through
//! a simpler model. [`MonteCarlo::with_general_path`] runs every sample there (the reference
//! the tests hold the fast path to).
//!
//! A free base (`base.kind = "free"`, with or without `[[appendages]]`) runs every sample on
//! the general path's whole model ([`general`]): the as-built hexapod (assembled by the fast
//! path's kinematics, [`crate::fast::Assembler`]; no fast kernel) between the nominal base body
//! and appendages, solved by the same assembly as `analyze`
//! ([`crate::system::LinearSystem::of_model_with`]) and [`crate::modes::Modes::flexible`]. The
//! tolerances are the hexapod's (the `[tolerances]` table has no key for the base or the
//! appendages, which keep their nominal values). A sample is valid when it has the nominal
//! model's number of flexible modes.
//!
//! # Determinism
//!
//! Sample `i` has its own random stream ([`sampler`]). Samples are processed in blocks of
//! [`BLOCK_SAMPLES`] (a fixed number, independent of the threads), each block by one thread
//! in index order, and the blocks' results are merged in block order; percentiles are exact.
//! So a run's statistics are identical bit for bit whatever `threads` is, on a free base too
//! (each sample is assembled in its own lane and solved alone). (They may differ in
//! the last bits between CPUs with and without FMA, see [`crate::fast::lanes`].)
//!
//! # Memory
//!
//! The exact percentiles read every valid frequency twice ([`statistics`]). Up to
//! [`RunOptions::max_table_samples`] the run keeps them in a table (`8 n` bytes a sample, 48 on
//! a fixed base); beyond it, it keeps one wave's (2 MB a mode) and makes three passes over the
//! samples: the moments (and the sink), then the percentile search's two passes, each computing
//! the samples again from their streams. Each sample's frequencies are the same in every pass
//! (its stream is its own, a lane's result does not depend on its batch), so the statistics are
//! those of the table, bit for bit, in bounded memory whatever the number of samples, at three
//! times the cost.
//!
//! # Failed samples
//!
//! A sample whose parts are physically impossible (see [`sampler::SampleFailure`]) is counted
//! by kind, the first one (lowest index) is kept as an example, and it is left out of the
//! statistics, which are over the `samples - failed_samples` valid ones.
//!
//! # The worst sample
//!
//! The valid sample with the lowest first natural frequency (the lowest index among ties):
//! the design driver for a stiffness requirement.

pub mod general;
pub mod sampler;
pub mod statistics;
pub mod streams;
mod ziggurat_table;

use rayon::prelude::*;

use crate::dof::DOF_NAMES;
use crate::fast::{
    Assembler, FastModel, FastModelError, LANES, SampleLanes, SampleParameters, SampleSolution,
    SolveFailure,
};
use crate::model::{Base, Model, Tolerances};
pub use general::SampleModes;
pub use sampler::{FAILURE_KINDS, SampleFailure, Sampler};
pub use statistics::Histogram;
use statistics::{BUCKETS, Moments, RankSearch, ShiftedSums};

/// Samples per block: the unit of work of a thread and of the reduction (a multiple of
/// [`LANES`], large enough to make scheduling overhead negligible, small enough for a smooth
/// progress bar).
pub const BLOCK_SAMPLES: usize = 4096;

/// Blocks run in parallel between two in-order hand-overs to the caller's sink (64 blocks:
/// enough to keep every core busy, few enough to bound the samples held for the sink).
const WAVE_BLOCKS: usize = 64;

/// Samples per wave.
const WAVE_SAMPLES: usize = WAVE_BLOCKS * BLOCK_SAMPLES;

/// The default [`RunOptions::max_table_samples`]: 2²⁴ samples, a table of 0.8 GB.
pub const DEFAULT_MAX_TABLE_SAMPLES: usize = 1 << 24;

/// The default percentiles: the median and the 1, 5, 95 and 99 % tails.
pub const DEFAULT_PERCENTILES: [f64; 5] = [1.0, 5.0, 50.0, 95.0, 99.0];

/// Why a Monte Carlo run cannot start or finish.
#[derive(Debug, thiserror::Error)]
pub enum UncertaintyError {
    /// Stopped by a cancellation request ([`crate::cancel`]).
    #[error(transparent)]
    Cancelled(#[from] crate::cancel::Cancelled),
    /// The model cannot be prepared (a degenerate leg Jacobian or mass matrix).
    #[error(transparent)]
    Model(#[from] FastModelError),
    /// The nominal free-base model's whole modes cannot be solved.
    #[error("the nominal model's whole modes: {0}")]
    Modes(#[from] crate::modes::ModesError),
    /// The nominal free-base model's parts, as a sample, fail on the general path.
    #[error("the nominal model as a sample: {0}")]
    Nominal(SampleFailure),
    /// Zero samples asked for.
    #[error("the number of samples must be at least 1")]
    NoSamples,
    /// A percentile outside `[0, 100]`.
    #[error("percentile {0} is outside [0, 100]")]
    Percentile(f64),
    /// The thread pool could not be built.
    #[error("cannot start {threads} threads: {message}")]
    Threads {
        /// Threads asked for.
        threads: usize,
        /// Why not.
        message: String,
    },
    /// The caller's sink failed (writing the samples).
    #[error("writing the samples: {0}")]
    Sink(#[from] std::io::Error),
}

/// How to run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Number of samples (at least 1).
    pub samples: u64,
    /// Worker threads; `None` for rayon's default (one per core).
    pub threads: Option<usize>,
    /// Percentiles to report, each in `[0, 100]`.
    pub percentiles: Vec<f64>,
    /// Whether to hand every sample to the sink (otherwise it is called with none).
    pub keep_samples: bool,
    /// Whether to return every sample's frequencies in [`Summary::frequency_samples_hz`]
    /// (`8 n` bytes a sample; only a run within `max_table_samples` keeps them).
    pub keep_frequencies: bool,
    /// The most samples whose frequencies the run keeps in its table (`8 n` bytes a sample;
    /// [`DEFAULT_MAX_TABLE_SAMPLES`]). Beyond it the run keeps one wave's and computes the
    /// samples three times (module doc): bounded memory whatever `samples`, the same
    /// statistics bit for bit.
    pub max_table_samples: usize,
}

/// One sample as handed to the sink.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleRecord {
    /// Its index.
    pub index: u64,
    /// Its as-built parts.
    pub parameters: SampleParameters,
    /// Its `n` frequencies (Hz, ascending), or why it failed.
    pub outcome: Result<Vec<f64>, SampleFailure>,
}

/// The statistics of one mode's frequency.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FrequencyStatistics {
    /// Mode number, from 1.
    pub mode: usize,
    /// Mean (Hz).
    pub mean_hz: f64,
    /// Sample standard deviation (Hz).
    pub std_hz: f64,
    /// Smallest (Hz).
    pub min_hz: f64,
    /// Largest (Hz).
    pub max_hz: f64,
    /// `(percent, Hz)` pairs, in the order asked for.
    pub percentiles: Vec<(f64, f64)>,
}

/// A sample kept as an example: the worst one, or the first failure.
#[derive(Debug, Clone, PartialEq)]
pub struct KeptSample<T> {
    /// Its index.
    pub index: u64,
    /// Its as-built parts.
    pub parameters: SampleParameters,
    /// Its solution, or why it failed.
    pub result: T,
}

/// The outcome of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Samples drawn.
    pub samples: u64,
    /// Samples whose parts were physically impossible.
    pub failed_samples: u64,
    /// Failed samples by kind, in the order of [`FAILURE_KINDS`].
    pub failures_by_kind: [u64; FAILURE_KINDS.len()],
    /// The seed.
    pub seed: u64,
    /// Threads used.
    pub threads: usize,
    /// The tolerances sampled.
    pub tolerances: Tolerances,
    /// The nominal model's `n` frequencies (Hz).
    pub nominal_frequencies_hz: Vec<f64>,
    /// The DOFs of the worst sample's mode shapes ([`MonteCarlo::dofs`]).
    pub dofs: Vec<String>,
    /// Statistics per mode, modes 1 to `n` (empty when every sample failed).
    pub frequencies: Vec<FrequencyStatistics>,
    /// The valid sample with the lowest first frequency.
    pub worst: Option<KeptSample<SampleModes>>,
    /// The failed sample with the lowest index.
    pub first_failure: Option<KeptSample<SampleFailure>>,
    /// Every sample's `n` frequencies, one column per mode in sample order, NaN where the
    /// sample failed; only with [`RunOptions::keep_frequencies`] within the table's limit.
    pub frequency_samples_hz: Option<Vec<Vec<f64>>>,
    /// A histogram of each mode's frequency over the valid samples (empty when every sample
    /// failed).
    pub histograms: Vec<Histogram>,
}

/// A model and its tolerances, ready to sample.
#[derive(Debug, Clone)]
pub struct MonteCarlo {
    path: SamplePath,
    sampler: Sampler,
    /// The general path: every sample of a free base, or with [`Self::with_general_path`];
    /// else only the samples the fast path cannot carry.
    general: general::GeneralPath,
    force_general: bool,
    /// The nominal model's `n` frequencies (Hz).
    nominal_hz: Vec<f64>,
    /// The DOFs of the mode shapes.
    dofs: Vec<String>,
}

/// How a model's samples are solved. One per run, read by every batch: kept inline.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
enum SamplePath {
    /// A fixed base: the fast path (the general path for what it cannot carry).
    Fixed(FastModel),
    /// A free base: the fast path's kinematics, then the whole model on the general path, with
    /// the nominal model's number of flexible modes.
    Free { assembler: Assembler, modes: usize },
}

/// What [`MonteCarlo::waves`] hands over after each wave: its blocks and its frequencies.
type WaveConsumer<'a> = dyn FnMut(Vec<Block>, &[&[f64]]) -> Result<(), UncertaintyError> + 'a;

/// What one block of samples yields (its frequencies go straight into the run's table).
struct Block {
    sums: Vec<ShiftedSums>,
    failures_by_kind: [u64; FAILURE_KINDS.len()],
    worst: Option<(u64, f64)>,
    first_failure: Option<(u64, SampleFailure)>,
    records: Vec<SampleRecord>,
}

impl Block {
    /// Counts sample `index` (its frequencies written at `at` of `out`, one slice per mode).
    fn record(
        &mut self,
        index: u64,
        parameters: impl FnOnce() -> SampleParameters,
        outcome: Result<&[f64], SampleFailure>,
        out: &mut [&mut [f64]],
        at: usize,
        keep: bool,
    ) {
        match &outcome {
            Ok(f) => {
                for ((sums, column), &v) in self.sums.iter_mut().zip(out.iter_mut()).zip(*f) {
                    sums.push(v);
                    column[at] = v;
                }
                if self.worst.is_none_or(|(_, best)| f[0] < best) {
                    self.worst = Some((index, f[0]));
                }
            }
            Err(failure) => {
                self.failures_by_kind[failure.kind()] += 1;
                if self.first_failure.is_none() {
                    self.first_failure = Some((index, failure.clone()));
                }
            }
        }
        if keep {
            self.records.push(SampleRecord {
                index,
                parameters: parameters(),
                outcome: outcome.map(<[f64]>::to_vec),
            });
        }
    }
}

impl MonteCarlo {
    /// Prepares a model (fixed or free base) with its tolerances and a seed.
    pub fn try_new(
        model: &Model,
        tolerances: Tolerances,
        seed: u64,
    ) -> Result<Self, UncertaintyError> {
        let general = general::GeneralPath::new(model);
        let (path, nominal_hz, dofs) = match model.base {
            Base::Fixed => {
                let mut fast = FastModel::try_new(model)?;
                if tolerances.preload_n != 0.0 {
                    // Sampled preloads load legs that the nominal model leaves unloaded.
                    fast = fast.with_full_kernel(model)?;
                }
                let nominal = fast.solve(fast.nominal()).frequencies_hz.to_vec();
                let dofs = DOF_NAMES.iter().map(|d| d.to_string()).collect();
                (SamplePath::Fixed(fast), nominal, dofs)
            }
            Base::Free(_) => {
                let assembler = Assembler::try_new(model)?;
                let system = crate::system::LinearSystem::of_model(model);
                let modes = system.modes()?.flexible().len();
                let nominal = assembler.nominal();
                let nominal_failure = |e| UncertaintyError::Nominal(failure_of(e));
                let [assembled, ..] = assembler.assemble_lanes([Some(nominal); LANES]);
                let solved = general
                    .solve_whole(nominal, &assembled.map_err(nominal_failure)?, modes)
                    .map_err(nominal_failure)?;
                if modes == 0 {
                    return Err(nominal_failure(SolveFailure::Singular { ratio: 0.0 }));
                }
                let path = SamplePath::Free { assembler, modes };
                (path, solved.frequencies_hz, system.dofs().to_vec())
            }
        };
        let sampler = Sampler::new(model, path.assembler().nominal(), tolerances, seed);
        Ok(Self {
            path,
            sampler,
            general,
            force_general: false,
            nominal_hz,
            dofs,
        })
    }

    /// The fast model (nominal parameters, backend) of a fixed base; `None` on a free base,
    /// whose samples are all solved on the general path.
    pub fn fast_model(&self) -> Option<&FastModel> {
        match &self.path {
            SamplePath::Fixed(fast) => Some(fast),
            SamplePath::Free { .. } => None,
        }
    }

    /// The kernels that solve the samples, for the timing line: the fast path's instruction
    /// set, or `whole-model` on a free base.
    pub fn kernels(&self) -> &'static str {
        match &self.path {
            SamplePath::Fixed(fast) => fast.backend().name(),
            SamplePath::Free { .. } => "whole-model",
        }
    }

    /// The number of modes `n` of every sample (module doc).
    pub fn modes(&self) -> usize {
        self.nominal_hz.len()
    }

    /// The nominal model's `n` frequencies (Hz).
    pub fn nominal_frequencies_hz(&self) -> &[f64] {
        &self.nominal_hz
    }

    /// The DOFs of the mode shapes: the platform's six on a fixed base, the whole model's on a
    /// free one ([`crate::system::LinearSystem::dofs`]).
    pub fn dofs(&self) -> &[String] {
        &self.dofs
    }

    /// Whether the samples run on the general path (module doc): on a free base, or when asked
    /// for ([`Self::with_general_path`]).
    pub fn is_general(&self) -> bool {
        self.force_general || matches!(self.path, SamplePath::Free { .. })
    }

    /// The same run with every sample on the general path (the reference the fast path is
    /// checked against; far slower). A free base's samples are there already.
    pub fn with_general_path(mut self) -> Self {
        self.force_general = true;
        self
    }

    /// Solves up to [`LANES`] samples of a fixed base on the model's path, lane `l` of `x`
    /// where `active[l]` (an inactive lane should hold the nominal parts), with their mode
    /// shapes when `shapes` (else the fast path's are NaN). A sample the fast path cannot
    /// carry (its eigen-solver did not converge) goes through the general path.
    fn solve_lanes(
        &self,
        fast: &FastModel,
        x: &SampleLanes,
        active: [bool; LANES],
        shapes: bool,
    ) -> LaneResults {
        let general = |on: &dyn Fn(usize) -> bool| {
            let parts: [SampleParameters; LANES] = std::array::from_fn(|l| x.lane(l));
            self.general.solve_lanes(
                fast.assembler(),
                std::array::from_fn(|l| on(l).then_some(&parts[l])),
            )
        };
        if self.force_general {
            return LaneResults::General(general(&|l| active[l]));
        }
        let batch = if shapes {
            fast.solve_of(x)
        } else {
            fast.frequencies_of(x)
        };
        let retry = |l: usize| active[l] && batch.status(l) == Err(SolveFailure::NotConverged);
        if !(0..LANES).any(retry) {
            return LaneResults::Fast(batch);
        }
        let again = general(&retry);
        LaneResults::General(std::array::from_fn(|l| {
            if retry(l) {
                again[l]
            } else {
                batch.solution(l)
            }
        }))
    }

    /// The sampler (tolerances, seed, streams).
    pub fn sampler(&self) -> &Sampler {
        &self.sampler
    }

    /// Sample `index` alone: its parts and its modes or why it failed.
    pub fn sample(&self, index: u64) -> (SampleParameters, Result<SampleModes, SampleFailure>) {
        let (parameters, check) = self.sampler.draw(index);
        let result = check.and_then(|()| {
            let mut lanes = [None; LANES];
            lanes[0] = Some(&parameters);
            match &self.path {
                SamplePath::Fixed(fast) => {
                    let x = SampleLanes::from_lanes(lanes, fast.nominal());
                    let mut active = [false; LANES];
                    active[0] = true;
                    let solution = self.solve_lanes(fast, &x, active, true).solution(0);
                    solution
                        .status
                        .map(|()| SampleModes::from(&solution))
                        .map_err(failure_of)
                }
                SamplePath::Free { assembler, modes } => {
                    let [solved, ..] = self.general.solve_whole_lanes(assembler, lanes, *modes);
                    solved.map_err(failure_of)
                }
            }
        });
        (parameters, result)
    }

    /// Runs the Monte Carlo. `progress` is called (from worker threads) with the number of
    /// samples each finished block held; `sink` is called in index order with consecutive
    /// runs of samples when `options.keep_samples`, never otherwise.
    pub fn run(
        &self,
        options: &RunOptions,
        progress: &(dyn Fn(u64) + Sync),
        sink: &mut (dyn FnMut(&[SampleRecord]) -> std::io::Result<()> + Send),
    ) -> Result<Summary, UncertaintyError> {
        if options.samples == 0 {
            return Err(UncertaintyError::NoSamples);
        }
        if let Some(&p) = options
            .percentiles
            .iter()
            .find(|p| !(0.0..=100.0).contains(*p))
        {
            return Err(UncertaintyError::Percentile(p));
        }
        match options.threads {
            None => self.run_in_pool(options, progress, sink, rayon::current_num_threads()),
            Some(threads) => {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|e| UncertaintyError::Threads {
                        threads,
                        message: e.to_string(),
                    })?;
                pool.install(|| self.run_in_pool(options, progress, sink, threads))
            }
        }
    }

    /// The passes over the samples a run makes: 1 when it keeps its table, 3 beyond
    /// [`RunOptions::max_table_samples`] (the samples computed again twice, module doc).
    pub fn passes(options: &RunOptions) -> u64 {
        if options.samples > options.max_table_samples as u64 {
            3
        } else {
            1
        }
    }

    fn run_in_pool(
        &self,
        options: &RunOptions,
        progress: &(dyn Fn(u64) + Sync),
        sink: &mut (dyn FnMut(&[SampleRecord]) -> std::io::Result<()> + Send),
        threads: usize,
    ) -> Result<Summary, UncertaintyError> {
        let n = options.samples;
        let len = usize::try_from(n).map_err(|_| UncertaintyError::NoSamples)?;
        let nominal = &self.nominal_hz;
        let modes = nominal.len();
        // Every sample's frequencies, one column per mode, NaN for failed samples (the
        // percentiles' two passes read them); beyond the table's limit, one wave's, and the
        // passes compute the samples again.
        let streaming = Self::passes(options) > 1;
        let table_len = if streaming {
            len.min(WAVE_SAMPLES)
        } else {
            len
        };
        let mut columns: Vec<Vec<f64>> = (0..modes).map(|_| vec![f64::NAN; table_len]).collect();
        let mut moments = vec![Moments::default(); modes];
        let mut failures_by_kind = [0u64; FAILURE_KINDS.len()];
        let mut worst: Option<(u64, f64)> = None;
        let mut first_failure: Option<(u64, SampleFailure)> = None;
        let mut first_pass = |blocks: Vec<Block>, _: &[&[f64]]| {
            for block in blocks {
                for (total, sums) in moments.iter_mut().zip(&block.sums) {
                    total.merge(&sums.moments());
                }
                for (total, k) in failures_by_kind.iter_mut().zip(block.failures_by_kind) {
                    *total += k;
                }
                if let Some((i, f1)) = block.worst
                    && worst.is_none_or(|(_, best)| f1 < best)
                {
                    worst = Some((i, f1));
                }
                if first_failure.is_none() {
                    first_failure = block.first_failure;
                }
                if options.keep_samples {
                    sink(&block.records)?;
                }
            }
            Ok(())
        };
        let keep = options.keep_samples;
        self.waves(
            len,
            &mut columns,
            streaming,
            keep,
            progress,
            &mut first_pass,
        )?;
        let valid = moments[0].count as usize;
        let ps = &options.percentiles;
        let mut histograms: Vec<Histogram> = Vec::new();
        let frequencies = if valid == 0 {
            Vec::new()
        } else {
            histograms = moments.iter().map(Histogram::for_moments).collect();
            let mut searches: Vec<RankSearch> = moments
                .iter()
                .map(|m| RankSearch::new(valid, m.min, m.max, ps, BUCKETS))
                .collect::<Option<_>>()
                .ok_or(UncertaintyError::NoSamples)?;
            if streaming {
                let mut counting = |_: Vec<Block>, wave: &[&[f64]]| {
                    each_valid(wave, |m, v| {
                        searches[m].count(v);
                        histograms[m].push(v);
                    });
                    Ok(())
                };
                self.waves(len, &mut columns, true, false, progress, &mut counting)?;
                searches.iter_mut().for_each(RankSearch::locate);
                let mut collecting = |_: Vec<Block>, wave: &[&[f64]]| {
                    each_valid(wave, |m, v| searches[m].collect(v));
                    Ok(())
                };
                self.waves(len, &mut columns, true, false, progress, &mut collecting)?;
            } else {
                searches
                    .par_iter_mut()
                    .zip(histograms.par_iter_mut())
                    .zip(columns.par_iter())
                    .for_each(|((search, histogram), column)| {
                        let values = || column.iter().copied().filter(|v| !v.is_nan());
                        values().for_each(|v| {
                            search.count(v);
                            histogram.push(v);
                        });
                        search.locate();
                        values().for_each(|v| search.collect(v));
                    });
            }
            searches
                .into_iter()
                .enumerate()
                .map(|(m, search)| FrequencyStatistics {
                    mode: m + 1,
                    mean_hz: moments[m].mean,
                    std_hz: moments[m].std(),
                    min_hz: moments[m].min,
                    max_hz: moments[m].max,
                    percentiles: ps.iter().copied().zip(search.percentiles()).collect(),
                })
                .collect()
        };
        Ok(Summary {
            samples: n,
            failed_samples: failures_by_kind.iter().sum(),
            failures_by_kind,
            seed: self.sampler.seed(),
            threads,
            tolerances: *self.sampler.tolerances(),
            nominal_frequencies_hz: nominal.clone(),
            dofs: self.dofs.clone(),
            frequencies,
            histograms,
            // Solved again alone: a lane's result does not depend on its batch.
            worst: worst.and_then(|(index, _)| match self.sample(index) {
                (parameters, Ok(result)) => Some(KeptSample {
                    index,
                    parameters,
                    result,
                }),
                (_, Err(_)) => None,
            }),
            first_failure: first_failure.map(|(index, result)| KeptSample {
                index,
                parameters: self.sampler.draw(index).0,
                result,
            }),
            frequency_samples_hz: (options.keep_frequencies && !streaming).then_some(columns),
        })
    }

    /// Runs samples `0 .. len` wave by wave, blocks in parallel, and hands each wave's blocks
    /// (in block order) and its slice of `columns` to `consume`. `reuse`: every wave is
    /// written at the start of `columns` (one wave long), else at its own place.
    fn waves(
        &self,
        len: usize,
        columns: &mut [Vec<f64>],
        reuse: bool,
        keep: bool,
        progress: &(dyn Fn(u64) + Sync),
        consume: &mut WaveConsumer<'_>,
    ) -> Result<(), UncertaintyError> {
        let mut wave_start = 0;
        while wave_start < len {
            let wave_end = (wave_start + WAVE_SAMPLES).min(len);
            let at = if reuse { 0 } else { wave_start };
            let range = at..at + (wave_end - wave_start);
            if reuse {
                for c in columns.iter_mut() {
                    c[range.clone()].fill(f64::NAN);
                }
            }
            // Each block's slice of each column.
            let mut pieces: Vec<_> = columns
                .iter_mut()
                .map(|c| c[range.clone()].chunks_mut(BLOCK_SAMPLES))
                .collect();
            let outputs: Vec<Vec<&mut [f64]>> = (0..range.len().div_ceil(BLOCK_SAMPLES))
                .map(|_| pieces.iter_mut().filter_map(Iterator::next).collect())
                .collect();
            let first = wave_start as u64;
            let blocks: Vec<Block> = outputs
                .into_par_iter()
                .enumerate()
                .map(|(b, mut out)| {
                    // A cancelled run skips its remaining blocks.
                    crate::cancel::check()?;
                    let start = first + (b * BLOCK_SAMPLES) as u64;
                    let count = BLOCK_SAMPLES.min(wave_end - wave_start - b * BLOCK_SAMPLES);
                    let block = self.run_block(start, count, &mut out, keep);
                    progress(count as u64);
                    Ok(block)
                })
                .collect::<Result<_, crate::cancel::Cancelled>>()?;
            let wave: Vec<&[f64]> = columns.iter().map(|c| &c[range.clone()]).collect();
            consume(blocks, &wave)?;
            wave_start = wave_end;
        }
        Ok(())
    }

    /// Samples `start .. start + count`, in batches of [`LANES`], writing mode `m`'s
    /// frequencies into `out[m]` (failed samples are left as they are, NaN).
    fn run_block(&self, start: u64, count: usize, out: &mut [&mut [f64]], keep: bool) -> Block {
        let mut block = Block {
            sums: self
                .nominal_hz
                .iter()
                .map(|&f| ShiftedSums::new(f))
                .collect(),
            failures_by_kind: [0; FAILURE_KINDS.len()],
            worst: None,
            first_failure: None,
            records: Vec::with_capacity(if keep { count } else { 0 }),
        };
        let nominal_parts = *self.path.assembler().nominal();
        let mut x = SampleLanes::splat(&nominal_parts);
        let mut checks: [Result<(), SampleFailure>; LANES] = std::array::from_fn(|_| Ok(()));
        let mut offset = 0;
        while offset < count {
            let width = (count - offset).min(LANES);
            let first = start + offset as u64;
            // Impossible parts hold the nominal ones, and so do the lanes past `width` (the
            // block's last batch, drawn and not used), so they cannot slow the batch down.
            self.sampler.draw_lanes(first, &mut x, &mut checks);
            for l in width..LANES {
                x.set_lane(l, &nominal_parts);
            }
            let active: [bool; LANES] = std::array::from_fn(|l| l < width && checks[l].is_ok());
            // A sample's parts as drawn, for the samples file: an impossible one's drawn again
            // (its lane holds the nominal parts).
            let drawn = |l: usize| {
                if checks[l].is_ok() {
                    x.lane(l)
                } else {
                    self.sampler.draw(first + l as u64).0
                }
            };
            let mut record = |l: usize, outcome: Result<&[f64], SampleFailure>| {
                block.record(
                    first + l as u64,
                    || drawn(l),
                    outcome,
                    out,
                    offset + l,
                    keep,
                );
            };
            match &self.path {
                SamplePath::Fixed(fast) => {
                    let batch = self.solve_lanes(fast, &x, active, false);
                    for (l, check) in checks.iter().enumerate().take(width) {
                        let f = batch.frequencies_hz(l);
                        record(l, checked(check, batch.status(l).map(|()| &f[..])));
                    }
                }
                SamplePath::Free { assembler, modes } => {
                    let parts: [SampleParameters; LANES] = std::array::from_fn(|l| x.lane(l));
                    let lanes = std::array::from_fn(|l| active[l].then_some(&parts[l]));
                    let solved = self.general.solve_whole_lanes(assembler, lanes, *modes);
                    for (l, (check, solved)) in checks.iter().zip(&solved).enumerate().take(width) {
                        let f = solved.as_ref().map(|s| &s.frequencies_hz[..]);
                        record(l, checked(check, f.map_err(|e| *e)));
                    }
                }
            }
            offset += width;
        }
        block
    }
}

impl SamplePath {
    fn assembler(&self) -> &Assembler {
        match self {
            Self::Fixed(fast) => fast.assembler(),
            Self::Free { assembler, .. } => assembler,
        }
    }
}

/// A sample's outcome: its parts' check, then its solution.
fn checked<'a>(
    check: &Result<(), SampleFailure>,
    solved: Result<&'a [f64], SolveFailure>,
) -> Result<&'a [f64], SampleFailure> {
    match check {
        Err(f) => Err(f.clone()),
        Ok(()) => solved.map_err(failure_of),
    }
}

/// Calls `f(mode, frequency)` for every valid sample of a wave's columns (failed ones are NaN).
fn each_valid(wave: &[&[f64]], mut f: impl FnMut(usize, f64)) {
    for (m, column) in wave.iter().enumerate() {
        column.iter().filter(|v| !v.is_nan()).for_each(|&v| f(m, v));
    }
}

/// One batch's results from either path of a fixed base. It lives on the stack for one batch;
/// boxing the large variant would put an allocation in the hot loop.
#[allow(clippy::large_enum_variant)]
enum LaneResults {
    Fast(crate::fast::Batch),
    General([SampleSolution; LANES]),
}

impl LaneResults {
    fn status(&self, l: usize) -> Result<(), SolveFailure> {
        match self {
            Self::Fast(b) => b.status(l),
            Self::General(s) => s[l].status,
        }
    }

    fn frequencies_hz(&self, l: usize) -> [f64; 6] {
        match self {
            Self::Fast(b) => b.frequencies_hz(l),
            Self::General(s) => s[l].frequencies_hz,
        }
    }

    fn solution(&self, l: usize) -> SampleSolution {
        match self {
            Self::Fast(b) => b.solution(l),
            Self::General(s) => s[l],
        }
    }
}

/// The sample-level reason for a fast-path failure.
fn failure_of(f: SolveFailure) -> SampleFailure {
    match f {
        SolveFailure::Unassembled { residual_m } => SampleFailure::Unassembled { residual_m },
        SolveFailure::Singular { ratio } => SampleFailure::SingularStiffness { ratio },
        SolveFailure::NotConverged => SampleFailure::NotConverged,
    }
}
