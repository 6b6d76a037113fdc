//! The identifier on synthetic signals of known parameters: two and three sinusoids (close
//! frequencies, a 1e-3 amplitude ratio), with and without seeded noise; uncertainties that
//! grow with the noise and cover the actual errors; decay rates, trends and user seeds.

use std::f64::consts::TAU;

use hexaflex::identify::{Identification, IdentifyOptions, identify};

/// `(frequency Hz, amplitude, phase rad, decay 1/s)`.
type Truth = (f64, f64, f64, f64);

fn signal(truth: &[Truth], dt: f64, m: usize) -> Vec<f64> {
    (0..m)
        .map(|k| {
            let t = k as f64 * dt;
            truth
                .iter()
                .map(|&(f, a, p, s)| a * (-s * t).exp() * (TAU * f * t + p).sin())
                .sum()
        })
        .collect()
}

/// A seeded normal generator (SplitMix64 and Box-Muller), so every run sees the same noise.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(f64::MIN_POSITIVE);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
    }
    fn add(&mut self, y: &mut [f64], std: f64) {
        for v in y {
            *v += std * self.normal();
        }
    }
}

/// Asserts that the identification found exactly `truth` (in frequency order) within the
/// relative tolerances, or within `sigmas` standard deviations when that is larger.
fn assert_recovers(id: &Identification, truth: &[Truth], rel: f64, sigmas: f64) {
    let mut truth = truth.to_vec();
    truth.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert_eq!(id.components.len(), truth.len(), "{:#?}", id.components);
    for (c, &(f, a, p, s)) in id.components.iter().zip(&truth) {
        let ok = |got: f64, want: f64, std: f64, scale: f64| {
            (got - want).abs() <= (rel * scale).max(sigmas * std)
        };
        assert!(
            ok(c.frequency_hz, f, c.frequency_std_hz, f),
            "frequency {c:?} vs {f}"
        );
        assert!(
            ok(c.amplitude, a, c.amplitude_std, a),
            "amplitude {c:?} vs {a}"
        );
        assert!(
            ok(c.phase_rad, p, c.phase_std_rad, 1.0),
            "phase {c:?} vs {p}"
        );
        assert!(
            ok(c.decay_rate_per_s, s, c.decay_rate_std_per_s, f),
            "decay {c:?} vs {s}"
        );
    }
}

const DT: f64 = 1e-3;
const M: usize = 2000; // T = 2 s: a resolution of 0.5 Hz

const TWO: [Truth; 2] = [(47.3, 1.0, 0.3, 0.0), (131.9, 0.25, -1.1, 0.0)];
/// Close frequencies (1.2 Hz = 2.4 resolutions apart) and a 1e-3 amplitude ratio.
const THREE: [Truth; 3] = [
    (50.0, 1.0, 0.2, 0.0),
    (51.2, 0.6, 2.5, 0.0),
    (173.4, 1e-3, -0.7, 0.0),
];

#[test]
fn two_sinusoids_are_recovered_to_round_off() {
    let id = identify(&signal(&TWO, DT, M), DT, &IdentifyOptions::default()).unwrap();
    assert!(id.converged);
    assert_recovers(&id, &TWO, 1e-11, 0.0);
}

#[test]
fn three_sinusoids_with_close_frequencies_and_a_small_one_are_recovered() {
    let id = identify(&signal(&THREE, DT, M), DT, &IdentifyOptions::default()).unwrap();
    assert_recovers(&id, &THREE, 1e-9, 0.0);
}

#[test]
fn a_1e_3_component_next_to_a_large_one_is_recovered() {
    let truth = [(80.0, 1.0, 0.0, 0.0), (84.0, 1e-3, 1.0, 0.0)];
    let id = identify(&signal(&truth, DT, M), DT, &IdentifyOptions::default()).unwrap();
    assert_recovers(&id, &truth, 1e-9, 0.0);
}

#[test]
fn noisy_signals_are_recovered_within_their_uncertainty() {
    for (truth, seed) in [(&TWO[..], 1_u64), (&THREE[..], 2)] {
        let mut y = signal(truth, DT, M);
        Noise(seed).add(&mut y, 1e-4);
        let id = identify(&y, DT, &IdentifyOptions::default()).unwrap();
        assert_recovers(&id, truth, 0.0, 5.0);
        // The residual is the noise.
        assert!(
            (id.residual_rms / 1e-4 - 1.0).abs() < 0.1,
            "{}",
            id.residual_rms
        );
    }
}

#[test]
fn noisier_data_gives_larger_uncertainty() {
    let stds: Vec<(f64, f64)> = [1e-4, 1e-2]
        .iter()
        .map(|&noise| {
            let mut y = signal(&TWO, DT, M);
            Noise(7).add(&mut y, noise);
            let id = identify(&y, DT, &IdentifyOptions::default()).unwrap();
            assert_recovers(&id, &TWO, 0.0, 5.0);
            (
                id.components[0].frequency_std_hz,
                id.components[1].amplitude_std,
            )
        })
        .collect();
    // The standard deviations scale with the noise: 100 times the noise, 100 times the std.
    for (lo, hi) in [(stds[0].0, stds[1].0), (stds[0].1, stds[1].1)] {
        assert!(
            lo > 0.0 && (hi / lo / 100.0 - 1.0).abs() < 0.2,
            "{lo:e} -> {hi:e}"
        );
    }
}

#[test]
fn the_reported_uncertainty_matches_the_scatter_over_noise_realisations() {
    // 40 realisations of one signal: the errors divided by the reported standard deviations
    // have unit variance if the uncertainty is right.
    let truth = [(31.0, 1.0, 0.5, 0.0), (77.7, 0.3, -0.4, 0.0)];
    let (dt, m) = (2e-3, 500);
    let mut z2 = [0.0; 3];
    let runs = 40;
    for seed in 0..runs {
        let mut y = signal(&truth, dt, m);
        Noise(100 + seed).add(&mut y, 0.05);
        let id = identify(&y, dt, &IdentifyOptions::default()).unwrap();
        assert_eq!(id.components.len(), 2);
        let c = id.components[1];
        z2[0] += ((c.frequency_hz - 77.7) / c.frequency_std_hz).powi(2);
        z2[1] += ((c.amplitude - 0.3) / c.amplitude_std).powi(2);
        z2[2] += ((c.phase_rad + 0.4) / c.phase_std_rad).powi(2);
    }
    for s in z2 {
        let rms = (s / runs as f64).sqrt();
        assert!((0.7..1.4).contains(&rms), "z-score rms {rms}");
    }
}

#[test]
fn decay_rates_are_recovered_when_damped() {
    let truth = [(20.0, 1.0, 0.4, 1.5), (63.0, 0.2, -2.0, 0.3)];
    let options = IdentifyOptions {
        damped: true,
        ..IdentifyOptions::default()
    };
    let id = identify(&signal(&truth, DT, M), DT, &options).unwrap();
    assert_recovers(&id, &truth, 1e-9, 0.0);
    // Fitted undamped, a decaying signal is not a sum of sines: the amplitude is wrong.
    let undamped = identify(&signal(&truth, DT, M), DT, &IdentifyOptions::default()).unwrap();
    let c = undamped.components[0];
    assert!((c.amplitude - 1.0).abs() > 0.1, "{c:?}");
}

#[test]
fn a_trend_is_fitted_with_the_oscillations() {
    let truth = [(45.0, 1e-3, 0.0, 0.0)];
    let mut y = signal(&truth, DT, M);
    for (k, v) in y.iter_mut().enumerate() {
        *v += 0.02 + 0.5 * k as f64 * DT;
    }
    let options = IdentifyOptions {
        trend: true,
        ..IdentifyOptions::default()
    };
    let id = identify(&y, DT, &options).unwrap();
    assert_recovers(&id, &truth, 1e-9, 0.0);
    let t = id.trend.unwrap();
    assert!(
        (t.offset - 0.02).abs() < 1e-12 && (t.slope_per_s - 0.5).abs() < 1e-12,
        "{t:?}"
    );
}

#[test]
fn user_seeds_fix_the_components_sought() {
    let seeded = |seeds: Vec<f64>| IdentifyOptions {
        seed_frequencies_hz: Some(seeds),
        ..IdentifyOptions::default()
    };
    let y = signal(&THREE, DT, M);
    // Seeds near the truth: the same answer as the blind search.
    let id = identify(&y, DT, &seeded(vec![50.1, 51.1, 173.0])).unwrap();
    assert_recovers(&id, &THREE, 1e-9, 0.0);
    // One seed: one component, the largest, absorbing part of its neighbour.
    let one = identify(&y, DT, &seeded(vec![50.0])).unwrap();
    assert_eq!(one.components.len(), 1);
    // max_components caps the blind search.
    let capped = IdentifyOptions {
        max_components: 2,
        ..IdentifyOptions::default()
    };
    assert_eq!(identify(&y, DT, &capped).unwrap().components.len(), 2);
}

#[test]
fn signed_amplitudes_follow_the_sine_convention() {
    let truth = [(40.0, 2.0, std::f64::consts::PI, 0.0)];
    let id = identify(&signal(&truth, DT, M), DT, &IdentifyOptions::default()).unwrap();
    let c = id.components[0];
    assert!((c.signed_amplitude() + 2.0).abs() < 1e-10, "{c:?}");
    assert!((c.sine_coefficient() + 2.0).abs() < 1e-10);
    assert!(c.phase_from_sine_rad().abs() < 1e-10);
}
