//! Monte Carlo: reproducible bit for bit whatever the number of threads, statistically right
//! (checked sample by sample against the general path and plain sorting), and honest about
//! impossible samples.

use crate::common;

use common::reference_frequencies;
use hexaflex::Model;
use hexaflex::math::Vec3;
use hexaflex::model::{Distribution, Tolerances};
use hexaflex::uncertainty::{
    DEFAULT_MAX_TABLE_SAMPLES, DEFAULT_PERCENTILES, FAILURE_KINDS, MonteCarlo, RunOptions,
    SampleFailure, Summary, UncertaintyError,
};

/// The tolerances of `examples/athena.toml`.
fn athena_tolerances() -> Tolerances {
    Tolerances::from_values([0.02, 1e-4, 1e-4, 0.01, 0.002, 1e-3], Distribution::Normal)
}

fn run(mc: &MonteCarlo, samples: u64, threads: usize) -> Summary {
    run_with_table(mc, samples, threads, DEFAULT_MAX_TABLE_SAMPLES)
}

fn run_with_table(mc: &MonteCarlo, samples: u64, threads: usize, table: usize) -> Summary {
    let options = RunOptions {
        samples,
        threads: Some(threads),
        percentiles: DEFAULT_PERCENTILES.to_vec(),
        keep_samples: false,
        keep_frequencies: false,
        max_table_samples: table,
    };
    mc.run(&options, &|_| {}, &mut |_| Ok(())).unwrap()
}

#[test]
fn a_run_beyond_its_table_streams_to_the_same_statistics_bit_for_bit() {
    // Two waves of samples (the second partial), with failed samples among them: the three
    // passes give the table's moments, percentiles, worst sample and histograms exactly.
    let mc = MonteCarlo::try_new(&Model::athena(), athena_tolerances(), 7).unwrap();
    let samples = 300_000;
    let table = run(&mc, samples, 2);
    let streamed = run_with_table(&mc, samples, 2, 1000);
    assert_eq!(
        MonteCarlo::passes(&RunOptions {
            samples,
            threads: None,
            percentiles: vec![],
            keep_samples: false,
            keep_frequencies: false,
            max_table_samples: 1000
        }),
        3
    );
    assert!(table.failed_samples > 0);
    assert_eq!(table, streamed);
    // The histograms hold every valid sample, and their bins span the extremes.
    let valid = samples - table.failed_samples;
    for (h, f) in table.histograms.iter().zip(&table.frequencies) {
        assert_eq!(h.counts.iter().sum::<u64>(), valid);
        assert_eq!((h.edges[0], *h.edges.last().unwrap()), (f.min_hz, f.max_hz));
        assert!(h.counts.len() >= 10, "{} bins", h.counts.len());
    }
    // A model on the full kernel (clamped beam legs) streams in one partial wave.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/athena_clamped_beams.toml"
    ))
    .unwrap();
    let beams = Model::from_toml_str(&text).unwrap().0;
    let mc = MonteCarlo::try_new(&beams, athena_tolerances(), 7).unwrap();
    assert!(mc.fast_model().unwrap().is_full() && !mc.is_general());
    assert_eq!(run(&mc, 3000, 2), run_with_table(&mc, 3000, 2, 100));
}

#[test]
fn a_million_samples_give_the_same_statistics_on_one_thread_and_on_three() {
    let mc = MonteCarlo::try_new(&Model::athena(), athena_tolerances(), 2026).unwrap();
    let one = run(&mc, 1_000_000, 1);
    let three = run(&mc, 1_000_000, 3);
    assert_eq!(one.threads, 1);
    assert_eq!(three.threads, 3);
    // Bit for bit: everything but the thread count.
    assert_eq!(
        Summary {
            threads: 0,
            ..one.clone()
        },
        Summary {
            threads: 0,
            ..three
        }
    );
    assert_eq!(one.samples, 1_000_000);
    // The paper's inertia sits at the triangle inequality's edge: a few samples break it.
    assert!(
        one.failed_samples > 0 && one.failed_samples < 1000,
        "{}",
        one.failed_samples
    );
    assert_eq!(one.failed_samples, one.failures_by_kind[3]);
}

/// numpy's linear percentile of sorted values.
fn percentile(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p / 100.0;
    let k = h.floor() as usize;
    let f = h - k as f64;
    if k + 1 < sorted.len() {
        sorted[k] + f * (sorted[k + 1] - sorted[k])
    } else {
        sorted[k]
    }
}

#[test]
fn the_statistics_are_those_of_the_general_path_on_the_same_parts() {
    // An offset centre of mass and reference point, uniform errors: every code path.
    let mut model = Model::athena();
    model.platform.center_of_mass_m = Vec3::new(0.02, -0.01, 0.1);
    model.reference_m = Vec3::new(0.0, 0.05, 0.2);
    let mut t = athena_tolerances();
    t.distribution = Distribution::Uniform;
    let mc = MonteCarlo::try_new(&model, t, 11).unwrap();
    let n = 3000;
    let summary = run(&mc, n, 2);
    let mut columns: [Vec<f64>; 6] = Default::default();
    for i in 0..n {
        let (parts, check) = mc.sampler().draw(i);
        if check.is_err() {
            continue;
        }
        let f = reference_frequencies(&parts, model.reference_m);
        for m in 0..6 {
            columns[m].push(f[m]);
        }
    }
    assert_eq!(columns[0].len() as u64, n - summary.failed_samples);
    for (m, stats) in summary.frequencies.iter().enumerate() {
        let v = &mut columns[m];
        let count = v.len() as f64;
        let mean = v.iter().sum::<f64>() / count;
        let std = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (count - 1.0)).sqrt();
        v.sort_by(f64::total_cmp);
        let close = |a: f64, b: f64, what: &str| {
            assert!(
                (a - b).abs() <= 1e-10 * b.abs(),
                "mode {}: {what} {a} vs {b}",
                m + 1
            )
        };
        close(stats.mean_hz, mean, "mean");
        close(stats.std_hz, std, "std");
        close(stats.min_hz, v[0], "min");
        close(stats.max_hz, v[v.len() - 1], "max");
        for &(p, value) in &stats.percentiles {
            close(value, percentile(v, p), "percentile");
        }
    }
    // The worst sample is the one with the lowest first frequency.
    let worst = summary.worst.as_ref().unwrap();
    assert!((worst.result.frequencies_hz[0] - columns[0][0]).abs() < 1e-10 * columns[0][0]);
}

#[test]
fn uniform_errors_stay_within_their_bounds() {
    // Uniform on ±√3 σ: with only the mass toleranced, f ∝ 1 / sqrt(m) for the translations
    // bounds every frequency's spread.
    let t = Tolerances {
        mass_rel: 0.01,
        distribution: Distribution::Uniform,
        ..Default::default()
    };
    let mc = MonteCarlo::try_new(&Model::athena(), t, 5).unwrap();
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for i in 0..2000 {
        let (parts, check) = mc.sampler().draw(i);
        assert!(check.is_ok());
        let rel = parts.mass_kg / 10.0 - 1.0;
        lo = lo.min(rel);
        hi = hi.max(rel);
    }
    let bound = 0.01 * 3f64.sqrt();
    assert!(lo >= -bound && hi <= bound && lo < -0.9 * bound && hi > 0.9 * bound);
}

#[test]
fn impossible_samples_are_counted_and_kept_as_an_example() {
    // σ = 60% on the mass: P(m ≤ 0) = P(z ≤ -1/0.6) ≈ 4.8%. σ = 5 cm on the leg lengths: some
    // legs cannot reach their points.
    let t = Tolerances {
        mass_rel: 0.6,
        leg_length_m: 0.05,
        ..Default::default()
    };
    let mc = MonteCarlo::try_new(&Model::athena(), t, 3).unwrap();
    let summary = run(&mc, 20_000, 2);
    let by_kind = |name: &str| {
        summary.failures_by_kind[FAILURE_KINDS.iter().position(|k| *k == name).unwrap()]
    };
    assert!(
        by_kind("non_positive_mass") > 500,
        "{:?}",
        summary.failures_by_kind
    );
    assert!(by_kind("unassembled") + by_kind("leg_too_short") > 0);
    assert_eq!(
        summary.failed_samples,
        summary.failures_by_kind.iter().sum::<u64>()
    );
    let example = summary.first_failure.as_ref().unwrap();
    // It is the first failed sample, and drawing it again fails the same way.
    let (_, again) = mc.sample(example.index);
    assert_eq!(again.unwrap_err(), example.result);
    for i in 0..example.index {
        assert!(mc.sample(i).1.is_ok());
    }
    match &example.result {
        SampleFailure::NonPositiveMass { mass_kg } => assert!(*mass_kg <= 0.0),
        SampleFailure::Unassembled { residual_m } => assert!(*residual_m > 0.0),
        other => panic!("unexpected first failure {other}"),
    }
}

#[test]
fn zero_samples_and_bad_percentiles_are_errors() {
    let mc = MonteCarlo::try_new(&Model::athena(), athena_tolerances(), 1).unwrap();
    let mut options = RunOptions {
        samples: 0,
        threads: None,
        percentiles: vec![50.0],
        keep_samples: false,
        keep_frequencies: false,
        max_table_samples: DEFAULT_MAX_TABLE_SAMPLES,
    };
    assert!(matches!(
        mc.run(&options, &|_| {}, &mut |_| Ok(())),
        Err(UncertaintyError::NoSamples)
    ));
    options.samples = 10;
    options.percentiles = vec![101.0];
    assert!(matches!(
        mc.run(&options, &|_| {}, &mut |_| Ok(())),
        Err(UncertaintyError::Percentile(_))
    ));
}

#[test]
fn the_sink_and_the_kept_frequencies_receive_every_sample_in_order() {
    let mc = MonteCarlo::try_new(&Model::athena(), athena_tolerances(), 4).unwrap();
    let options = RunOptions {
        samples: 10_000,
        threads: Some(2),
        percentiles: vec![50.0],
        keep_samples: true,
        keep_frequencies: true,
        max_table_samples: DEFAULT_MAX_TABLE_SAMPLES,
    };
    let mut seen = Vec::new();
    let mut outcomes = Vec::new();
    let summary = mc
        .run(&options, &|_| {}, &mut |records| {
            seen.extend(records.iter().map(|r| (r.index, r.outcome.is_ok())));
            outcomes.extend(records.iter().map(|r| r.outcome.clone().ok()));
            Ok(())
        })
        .unwrap();
    // The kept columns hold each sample's frequencies bit for bit, NaN where it failed.
    let columns = summary.frequency_samples_hz.as_ref().unwrap();
    for (i, outcome) in outcomes.iter().enumerate() {
        for m in 0..6 {
            match outcome {
                Some(f) => assert_eq!(columns[m][i].to_bits(), f[m].to_bits()),
                None => assert!(columns[m][i].is_nan()),
            }
        }
    }
    assert!(run(&mc, 10, 1).frequency_samples_hz.is_none());
    assert_eq!(seen.len(), 10_000);
    assert!(
        seen.iter()
            .enumerate()
            .all(|(i, (index, _))| *index == i as u64)
    );
    let failed = seen.iter().filter(|(_, ok)| !ok).count() as u64;
    assert_eq!(failed, summary.failed_samples);
}
