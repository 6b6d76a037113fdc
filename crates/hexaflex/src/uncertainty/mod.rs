//! Monte Carlo over manufacturing tolerances: the spread of the six natural frequencies of a
//! fixed-base hexapod built from toleranced parts.
//!
//! # Pipeline
//!
//! ```text
//! sample i ──sampler──▶ as-built parts (or why they are impossible)
//!          ──fast path──▶ assembled pose, K, M, six frequencies, mass-normalised shapes
//!          ──statistics──▶ per-mode mean, std, min, max, percentiles; the worst sample
//! ```
//!
//! Each sample solves the full model: no quantity is linearised about the nominal design. Every
//! fixed-base model runs on the fast path ([`crate::fast`]): the paper's axial legs on its
//! axial kernel, any other (beam legs, flexure joints, leg matrices, preload, gravity, strut
//! masses) on its full kernel ([`crate::fast::full`]). A sample the fast path cannot carry (its
//! eigen-solver did not converge) goes through the general path ([`general`]), which assembles
//! the whole as-built model ([`crate::assembled`]) and solves it with `modes.rs`; never through
//! a simpler model. [`MonteCarlo::with_general_path`] runs every sample there (the reference
//! the tests hold the fast path to). A free base is refused (the fast path's kinematics hold
//! the base; the coupled spacecraft is `hexaflex spacecraft`'s).
//!
//! # Determinism
//!
//! Sample `i` has its own random stream ([`sampler`]). Samples are processed in blocks of
//! [`BLOCK_SAMPLES`] (a fixed number, independent of the threads), each block by one thread
//! in index order, and the blocks' results are merged in block order; percentiles are exact.
//! So a run's statistics are identical bit for bit whatever `threads` is. (They may differ in
//! the last bits between CPUs with and without FMA, see [`crate::fast::lanes`].)
//!
//! # Memory
//!
//! The exact percentiles read every valid frequency twice ([`statistics`]). Up to
//! [`RunOptions::max_table_samples`] the run keeps them in a table (48 bytes a sample); beyond
//! it, it keeps one wave's (1.5 MB) and makes three passes over the samples: the moments (and
//! the sink), then the percentile search's two passes, each computing the samples again from
//! their streams. Each sample's frequencies are the same in every pass (its stream is its own,
//! a lane's result does not depend on its batch), so the statistics are those of the table, bit
//! for bit, in bounded memory whatever the number of samples, at three times the cost.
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
pub mod tolerances;
mod ziggurat_table;

use rayon::prelude::*;

use crate::fast::{
    FastModel, FastModelError, LANES, SampleParameters, SampleSolution, SolveFailure,
};
use crate::model::Model;
pub use sampler::{FAILURE_KINDS, SampleFailure, Sampler};
pub use statistics::Histogram;
use statistics::{BUCKETS, Moments, RankSearch, ShiftedSums};
pub use tolerances::Tolerances;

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
    /// The model has no fast path.
    #[error(transparent)]
    Model(#[from] FastModelError),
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
    /// (48 bytes a sample; only a run within `max_table_samples` keeps them).
    pub keep_frequencies: bool,
    /// The most samples whose frequencies the run keeps in its table (48 bytes a sample;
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
    /// Its frequencies (Hz, ascending), or why it failed.
    pub outcome: Result<[f64; 6], SampleFailure>,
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
    /// The nominal model's frequencies (Hz).
    pub nominal_frequencies_hz: [f64; 6],
    /// Statistics per mode, modes 1 to 6 (empty when every sample failed).
    pub frequencies: Vec<FrequencyStatistics>,
    /// The valid sample with the lowest first frequency.
    pub worst: Option<KeptSample<SampleSolution>>,
    /// The failed sample with the lowest index.
    pub first_failure: Option<KeptSample<SampleFailure>>,
    /// Every sample's six frequencies, one column per mode in sample order, NaN where the
    /// sample failed; only with [`RunOptions::keep_frequencies`] within the table's limit.
    pub frequency_samples_hz: Option<[Vec<f64>; 6]>,
    /// A histogram of each mode's frequency over the valid samples (empty when every sample
    /// failed).
    pub histograms: Vec<Histogram>,
}

/// A model and its tolerances, ready to sample.
#[derive(Debug, Clone)]
pub struct MonteCarlo {
    fast: FastModel,
    sampler: Sampler,
    /// The general path: every sample with [`Self::with_general_path`], else only the samples
    /// the fast path cannot carry.
    general: general::GeneralPath,
    force_general: bool,
}

/// What [`MonteCarlo::waves`] hands over after each wave: its blocks and its frequencies.
type WaveConsumer<'a> = dyn FnMut(Vec<Block>, [&[f64]; 6]) -> Result<(), UncertaintyError> + 'a;

/// What one block of samples yields (its frequencies go straight into the run's table).
struct Block {
    sums: [ShiftedSums; 6],
    failures_by_kind: [u64; FAILURE_KINDS.len()],
    worst: Option<(u64, f64)>,
    first_failure: Option<(u64, SampleFailure)>,
    records: Vec<SampleRecord>,
}

impl MonteCarlo {
    /// Prepares a fixed-base model with its tolerances and a seed.
    pub fn try_new(
        model: &Model,
        tolerances: Tolerances,
        seed: u64,
    ) -> Result<Self, UncertaintyError> {
        let mut fast = FastModel::try_new(model)?;
        if tolerances.preload_n != 0.0 {
            // Sampled preloads load legs that the nominal model leaves unloaded.
            fast = fast.with_full_kernel(model)?;
        }
        let sampler = Sampler::new(model, fast.nominal(), tolerances, seed);
        let general = general::GeneralPath::new(model);
        Ok(Self {
            fast,
            sampler,
            general,
            force_general: false,
        })
    }

    /// The fast model (nominal parameters, backend).
    pub fn fast_model(&self) -> &FastModel {
        &self.fast
    }

    /// Whether the samples run on the general path (module doc): only when asked for
    /// ([`Self::with_general_path`]).
    pub fn is_general(&self) -> bool {
        self.force_general
    }

    /// The same run with every sample on the general path (the reference the fast path is
    /// checked against; far slower).
    pub fn with_general_path(mut self) -> Self {
        self.force_general = true;
        self
    }

    /// Solves up to [`LANES`] samples on the model's path (`None`: an idle lane), with their
    /// mode shapes when `shapes` (else the fast path's are NaN). A sample the fast path
    /// cannot carry (its eigen-solver did not converge) goes through the general path.
    fn solve_lanes(&self, lanes: [Option<&SampleParameters>; LANES], shapes: bool) -> LaneResults {
        if self.force_general {
            return LaneResults::General(self.general.solve_lanes(&self.fast, lanes));
        }
        let batch = if shapes {
            self.fast.solve_lanes(lanes)
        } else {
            self.fast.frequencies_lanes(lanes)
        };
        let retry =
            |l: usize| lanes[l].is_some() && batch.status(l) == Err(SolveFailure::NotConverged);
        if !(0..LANES).any(retry) {
            return LaneResults::Fast(batch);
        }
        let again = self.general.solve_lanes(
            &self.fast,
            std::array::from_fn(|l| lanes[l].filter(|_| retry(l))),
        );
        LaneResults::General(std::array::from_fn(|l| {
            if retry(l) {
                again[l]
            } else {
                batch.solution(l)
            }
        }))
    }

    /// One sample on the model's path.
    fn solve(&self, parameters: &SampleParameters) -> SampleSolution {
        let mut lanes = [None; LANES];
        lanes[0] = Some(parameters);
        self.solve_lanes(lanes, true).solution(0)
    }

    /// The sampler (tolerances, seed, streams).
    pub fn sampler(&self) -> &Sampler {
        &self.sampler
    }

    /// Sample `index` alone: its parts and its solution or why it failed.
    pub fn sample(&self, index: u64) -> (SampleParameters, Result<SampleSolution, SampleFailure>) {
        let (parameters, check) = self.sampler.draw(index);
        let result = check.and_then(|()| {
            let solution = self.solve(&parameters);
            solution.status.map(|()| solution).map_err(failure_of)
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
        let nominal = self.solve(self.fast.nominal()).frequencies_hz;
        // Every sample's frequencies, one column per mode, NaN for failed samples (the
        // percentiles' two passes read them); beyond the table's limit, one wave's, and the
        // passes compute the samples again.
        let streaming = Self::passes(options) > 1;
        let table_len = if streaming {
            len.min(WAVE_SAMPLES)
        } else {
            len
        };
        let mut columns: [Vec<f64>; 6] = std::array::from_fn(|_| vec![f64::NAN; table_len]);
        let mut moments = [Moments::default(); 6];
        let mut failures_by_kind = [0u64; FAILURE_KINDS.len()];
        let mut worst: Option<(u64, f64)> = None;
        let mut first_failure: Option<(u64, SampleFailure)> = None;
        let mut first_pass = |blocks: Vec<Block>, _: [&[f64]; 6]| {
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
            &nominal,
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
                let mut counting = |_: Vec<Block>, wave: [&[f64]; 6]| {
                    each_valid(wave, |m, v| {
                        searches[m].count(v);
                        histograms[m].push(v);
                    });
                    Ok(())
                };
                self.waves(
                    len,
                    &mut columns,
                    true,
                    false,
                    &nominal,
                    progress,
                    &mut counting,
                )?;
                searches.iter_mut().for_each(RankSearch::locate);
                let mut collecting = |_: Vec<Block>, wave: [&[f64]; 6]| {
                    each_valid(wave, |m, v| searches[m].collect(v));
                    Ok(())
                };
                self.waves(
                    len,
                    &mut columns,
                    true,
                    false,
                    &nominal,
                    progress,
                    &mut collecting,
                )?;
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
            nominal_frequencies_hz: nominal,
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
    #[allow(clippy::too_many_arguments)]
    fn waves(
        &self,
        len: usize,
        columns: &mut [Vec<f64>; 6],
        reuse: bool,
        keep: bool,
        nominal: &[f64; 6],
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
            let mut pieces = columns
                .each_mut()
                .map(|c| c[range.clone()].chunks_mut(BLOCK_SAMPLES));
            let mut outputs: Vec<[&mut [f64]; 6]> = Vec::new();
            while let [Some(a), Some(b), Some(c), Some(d), Some(e), Some(f)] =
                pieces.each_mut().map(Iterator::next)
            {
                outputs.push([a, b, c, d, e, f]);
            }
            let first = wave_start as u64;
            let blocks: Vec<Block> = outputs
                .into_par_iter()
                .enumerate()
                .map(|(b, mut out)| {
                    // A cancelled run skips its remaining blocks.
                    crate::cancel::check()?;
                    let start = first + (b * BLOCK_SAMPLES) as u64;
                    let count = out[0].len();
                    let block = self.run_block(start, &mut out, nominal, keep);
                    progress(count as u64);
                    Ok(block)
                })
                .collect::<Result<_, crate::cancel::Cancelled>>()?;
            consume(blocks, columns.each_ref().map(|c| &c[range.clone()]))?;
            wave_start = wave_end;
        }
        Ok(())
    }

    /// Samples `start .. start + out[m].len()`, in batches of [`LANES`], writing mode `m`'s
    /// frequencies into `out[m]` (failed samples are left as they are, NaN).
    fn run_block(
        &self,
        start: u64,
        out: &mut [&mut [f64]; 6],
        nominal: &[f64; 6],
        keep: bool,
    ) -> Block {
        let mut block = Block {
            sums: nominal.map(ShiftedSums::new),
            failures_by_kind: [0; FAILURE_KINDS.len()],
            worst: None,
            first_failure: None,
            records: Vec::with_capacity(if keep { out[0].len() } else { 0 }),
        };
        let nominal_parts = *self.fast.nominal();
        let mut parts = [nominal_parts; LANES];
        let mut checks: [Result<(), SampleFailure>; LANES] = std::array::from_fn(|_| Ok(()));
        let count = out[0].len();
        let mut offset = 0;
        while offset < count {
            let width = (count - offset).min(LANES);
            let first = start + offset as u64;
            // Lanes past `width` (the block's last batch) are drawn and not used.
            self.sampler.draw_batch(first, &mut parts, &mut checks);
            // Impossible parts (and idle lanes) run as the nominal model, so they cannot slow
            // the batch down.
            let lanes: [Option<&SampleParameters>; LANES] =
                std::array::from_fn(|l| (l < width && checks[l].is_ok()).then_some(&parts[l]));
            let batch = self.solve_lanes(lanes, false);
            for l in 0..width {
                let index = first + l as u64;
                let outcome = match &checks[l] {
                    Err(f) => Err(f.clone()),
                    Ok(()) => batch.status(l).map_err(failure_of),
                };
                let f = batch.frequencies_hz(l);
                match &outcome {
                    Ok(()) => {
                        for m in 0..6 {
                            block.sums[m].push(f[m]);
                            out[m][offset + l] = f[m];
                        }
                        if block.worst.is_none_or(|(_, best)| f[0] < best) {
                            block.worst = Some((index, f[0]));
                        }
                    }
                    Err(failure) => {
                        block.failures_by_kind[failure.kind()] += 1;
                        if block.first_failure.is_none() {
                            block.first_failure = Some((index, failure.clone()));
                        }
                    }
                }
                if keep {
                    block.records.push(SampleRecord {
                        index,
                        parameters: parts[l],
                        outcome: outcome.map(|()| f),
                    });
                }
            }
            offset += width;
        }
        block
    }
}

/// Calls `f(mode, frequency)` for every valid sample of a wave's columns (failed ones are NaN).
fn each_valid(wave: [&[f64]; 6], mut f: impl FnMut(usize, f64)) {
    for (m, column) in wave.iter().enumerate() {
        column.iter().filter(|v| !v.is_nan()).for_each(|&v| f(m, v));
    }
}

/// One batch's results from either path. It lives on the stack for one batch; boxing the large
/// variant would put an allocation in the hot loop.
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
