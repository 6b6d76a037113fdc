//! The verification simulator with damping (issues 3 and 6): the simulated impulse response of
//! a damped model (the ODE integrated in time), identified blind with decay rates, against
//! quantities computed here without the verification's own route:
//!
//! * the eigenvalues of the physical first-order state matrix `[[0, I], [-M⁻¹K, -M⁻¹C]]`,
//!   built in this file from the model's `M`, `K`, `C` (issue 6: "the identified decay rates
//!   of the simulated impulse response match the complex eigenvalues to 1e-4 relative"), for
//!   the shipped ground-test example (leg dampers, flexure joints, 1 g: non-classical damping)
//!   and the modal-damping example, with the exact integrator and with RK4 at the default step;
//! * the analytic damped impulse response ([`ImpulseResponse::try_damped`], complex modes) for
//!   the amplitudes `A`, `B` of `e^{-σt} (A sin ωt + B cos ωt)`;
//! * closed forms: `σ = ζ ω_n` for modal ratios, `σ = (c/k) ω² / 2` for equal axial dampers on
//!   axial legs (`C = (c/k) K`), the heave amplitude `p / (m ω_d)`;
//! * RK4's own discrete eigenvalue `ln R(λh) / h`, which is what RK4 turns `λ` into;
//! * the simulation's initial state: the identified components must sum to `q(0) = 0` and
//!   `q̇(0) = M⁻¹ p`.

use std::f64::consts::TAU;

use hexaflex::damping::{DampedSystem, DampingError};
use hexaflex::input::ATHENA_TOML;
use hexaflex::response::ImpulseResponse;
use hexaflex::sim::{Integrator, SimSettings, rk4_amplification};
use hexaflex::verification::{
    DECAY_RATE_TOLERANCE, TermCheck, TermKind, Verification, VerifyError, VerifySettings, verify,
};
use hexaflex::{LinearSystem, Model};
use nalgebra::{Complex, DMatrix, DVector};

const GROUND_TEST: &str = include_str!("../../../../examples/athena_ground_test.toml");
const MODAL_DAMPING: &str = include_str!("../../../../examples/athena_modal_damping.toml");

/// Issue 6's number.
const ISSUE_DECAY_TOLERANCE: f64 = 1e-4;

fn model(text: &str) -> Model {
    Model::from_toml_str(text).unwrap().0
}

fn with(integrator: Integrator) -> VerifySettings {
    VerifySettings {
        sim: SimSettings {
            integrator,
            ..SimSettings::default()
        },
        ..VerifySettings::default()
    }
}

fn oscillations(v: &Verification) -> impl Iterator<Item = &TermCheck> {
    v.cases
        .iter()
        .flat_map(|c| &c.outputs)
        .flat_map(|o| &o.terms)
        .filter(|t| t.checked && t.kind != TermKind::Drift)
}

/// The oscillating eigenvalues (`Im λ > 0`) of `[[0, I], [-M⁻¹K, -M⁻¹C]]` (fixed base: 12x12).
fn state_poles(model: &Model) -> Vec<Complex<f64>> {
    let m_inv = model.mass_matrix().try_inverse().unwrap();
    let k = model.stiffness().matrix;
    let c = model.damping_matrix();
    let mut a = DMatrix::<f64>::zeros(12, 12);
    a.view_mut((0, 6), (6, 6)).fill_with_identity();
    a.view_mut((6, 0), (6, 6)).copy_from(&(-m_inv * k));
    a.view_mut((6, 6), (6, 6)).copy_from(&(-m_inv * c));
    a.complex_eigenvalues()
        .iter()
        .copied()
        .filter(|l| l.im > 0.0)
        .collect()
}

/// The largest complex-amplitude error `|(a_id - A) + i(b_id - B)| / |A + iB|` of the checked
/// oscillations against the analytic damped impulse response of each case.
fn amplitude_error(v: &Verification, model: &Model) -> f64 {
    let system = LinearSystem::of_model(model);
    let damped = DampedSystem::try_new(&system.modes().unwrap(), system.damping()).unwrap();
    let mut worst = 0.0_f64;
    for c in &v.cases {
        let mut impulse = DVector::zeros(6);
        impulse[c.input_index] = v.impulse;
        let analytic = ImpulseResponse::try_damped(&damped, &impulse).unwrap();
        for o in &c.outputs {
            let dof = v.dofs.iter().position(|d| *d == o.dof).unwrap();
            for t in o.terms.iter().filter(|t| t.checked) {
                let id = t.identified.unwrap();
                let a = analytic
                    .terms(dof)
                    .iter()
                    .min_by(|a, b| {
                        (a.frequency_hz - id.frequency_hz)
                            .abs()
                            .total_cmp(&(b.frequency_hz - id.frequency_hz).abs())
                    })
                    .unwrap();
                let e = (id.sine_coefficient() - a.amplitude)
                    .hypot(id.cosine_coefficient() - a.cos_amplitude)
                    / a.magnitude();
                worst = worst.max(e);
            }
        }
    }
    worst
}

/// The pole whose damped frequency is nearest `f_hz`.
fn nearest(poles: &[Complex<f64>], f_hz: f64) -> Complex<f64> {
    *poles
        .iter()
        .min_by(|a, b| {
            (a.im / TAU - f_hz)
                .abs()
                .total_cmp(&(b.im / TAU - f_hz).abs())
        })
        .unwrap()
}

/// Every identified oscillation against the state matrix's eigenvalues: decay rate to `decay`
/// and damped frequency to `frequency` relative; every pole is found. Returns the largest
/// decay-rate and frequency errors.
fn check_against_poles(
    v: &Verification,
    poles: &[Complex<f64>],
    decay: f64,
    frequency: f64,
) -> (f64, f64) {
    let mut worst = (0.0_f64, 0.0_f64);
    let mut found = vec![false; poles.len()];
    for t in oscillations(v) {
        let c = t.identified.unwrap();
        let l = nearest(poles, c.frequency_hz);
        let sigma = -l.re;
        let e = ((c.decay_rate_per_s - sigma) / sigma).abs();
        assert!(e < decay, "{c:?}: decay {e:e} from λ = {l}");
        let f = l.im / TAU;
        let ef = ((c.frequency_hz - f) / f).abs();
        assert!(ef < frequency, "{c:?}: frequency {ef:e} from λ = {l}");
        worst = (worst.0.max(e), worst.1.max(ef));
        for (k, p) in poles.iter().enumerate() {
            if ((p.im / TAU - c.frequency_hz) / c.frequency_hz).abs() < 1e-6 {
                found[k] = true;
            }
        }
    }
    assert!(found.iter().all(|&x| x), "poles not identified: {poles:?}");
    worst
}

#[test]
fn ground_test_decay_rates_match_the_complex_eigenvalues_exact_and_rk4() {
    let m = model(GROUND_TEST);
    let poles = state_poles(&m);
    // Leg dampers with joints and preload: C is not proportional to K, so the pairs of complex
    // modes are coupled (non-classical damping).
    assert_eq!(poles.len(), 6);
    let exact = verify(&m, &with(Integrator::Exact)).unwrap();
    assert!(exact.damped && exact.pass(), "{:?}", exact.checks());
    assert_eq!(exact.checks(), (18, 18));
    check_against_poles(&exact, &poles, 1e-9, 1e-9);
    let e = amplitude_error(&exact, &m);
    assert!(e < 1e-9, "{e:e}");

    let rk4 = verify(&m, &with(Integrator::Rk4)).unwrap();
    assert!(rk4.pass());
    assert!((rk4.steps_per_period - 100.0).abs() < 1e-9);
    check_against_poles(&rk4, &poles, ISSUE_DECAY_TOLERANCE, 1e-6);
    let e = amplitude_error(&rk4, &m);
    assert!(e < rk4.amplitude_tolerance, "{e:e}");
    // What RK4 does to each pole: one step multiplies e^{λt} by R(λh), so the signal it leaves
    // rings at μ = ln R(λh) / h. The fit of a decaying sine is exact for that signal, so the
    // identified decay rate and frequency are μ's, not λ's: to 1e-9 of the frequency (the
    // eigenvalue solver's accuracy on a repeated pair, 1e-10), a hundredth of RK4's own
    // frequency error at 400 Hz (θ⁴/120 = 1.3e-7, θ = 2π/100).
    let h = rk4.step_s;
    for t in oscillations(&rk4) {
        let c = t.identified.unwrap();
        let l = nearest(&poles, c.frequency_hz);
        let mu = rk4_amplification(l * h).ln() / h;
        assert!(
            ((c.decay_rate_per_s + mu.re) / l.re).abs() < 1e-8,
            "{c:?}: RK4 predicts σ = {}",
            -mu.re
        );
        assert!(
            ((c.frequency_hz - mu.im / TAU) / c.frequency_hz).abs() < 1e-9,
            "{c:?}: RK4 predicts f = {}",
            mu.im / TAU
        );
    }
}

#[test]
fn modal_damping_decays_at_zeta_omega_n_exact_and_rk4() {
    let m = model(MODAL_DAMPING);
    let ratios = [0.005, 0.005, 0.01, 0.01, 0.02, 0.02];
    assert_eq!(m.modal_damping, Some(ratios));
    let undamped = LinearSystem::of_model(&m).modes().unwrap();
    let omegas = undamped.angular_frequencies();
    // The closed form of classical damping: λ = -ζ ω ± i ω √(1 - ζ²).
    let poles: Vec<Complex<f64>> = (0..6)
        .map(|j| {
            let (z, w) = (ratios[j], omegas[j]);
            Complex::new(-z * w, w * (1.0 - z * z).sqrt())
        })
        .collect();
    // ... which the state matrix agrees with.
    let state = state_poles(&m);
    assert_eq!(state.len(), 6);
    for p in state {
        let q = nearest(&poles, p.im / TAU);
        assert!((p - q).norm() < 1e-9 * q.norm(), "{p} vs {q}");
    }
    for (integrator, decay, frequency, amplitude) in [
        (Integrator::Exact, 1e-9, 1e-9, 1e-9),
        (Integrator::Rk4, ISSUE_DECAY_TOLERANCE, 1e-6, 1e-5),
    ] {
        let v = verify(&m, &with(integrator)).unwrap();
        assert!(v.damped && v.pass(), "{integrator}");
        assert_eq!(v.checks(), (18, 18));
        check_against_poles(&v, &poles, decay, frequency);
        let e = amplitude_error(&v, &m);
        assert!(e < amplitude, "{integrator}: {e:e}");
    }
}

#[test]
fn equal_axial_dampers_decay_at_c_over_k_omega_squared_and_the_heave_amplitude_is_exact() {
    // Axial legs with equal dampers: C = (c/k) K, so every mode decays at σ = (c/k) ω² / 2.
    let c_n_s_per_m = 100.0;
    let text = ATHENA_TOML.replace(
        "cross_section = 1e-4",
        &format!("cross_section = 1e-4\ndamping = {c_n_s_per_m}"),
    );
    let m = model(&text);
    let k_n_per_m = 70e9 * 1e-4 / 0.685;
    let ratio_s = c_n_s_per_m / k_n_per_m;
    let v = verify(&m, &with(Integrator::Exact)).unwrap();
    assert!(v.damped && v.pass());
    for t in oscillations(&v) {
        let c = t.identified.unwrap();
        let natural = v
            .frequencies_hz
            .iter()
            .copied()
            .min_by(|a, b| {
                (a - c.frequency_hz)
                    .abs()
                    .total_cmp(&(b - c.frequency_hz).abs())
            })
            .unwrap();
        let w = TAU * natural;
        let sigma = ratio_s * w * w / 2.0;
        assert!(
            ((c.decay_rate_per_s - sigma) / sigma).abs() < 1e-9,
            "{c:?}: σ = {sigma}"
        );
        let wd = (w * w - sigma * sigma).sqrt();
        assert!(((TAU * c.frequency_hz - wd) / wd).abs() < 1e-9, "{c:?}");
    }
    // fz excites heave alone (K33 = 4.8822e7 N/m, m = 10 kg): z = p / (m ω_d) e^{-σt} sin(ω_d t).
    let fz = &v.cases[2];
    assert_eq!(fz.outputs.len(), 1);
    let t = &fz.outputs[0].terms[0];
    let w = TAU * v.frequencies_hz[3];
    let sigma = ratio_s * w * w / 2.0;
    let wd = (w * w - sigma * sigma).sqrt();
    let amplitude = 0.01 / (10.0 * wd);
    let got = t.identified.unwrap();
    assert!(
        (got.sine_coefficient() / amplitude - 1.0).abs() < 1e-9,
        "{got:?} vs {amplitude}"
    );
    assert!(got.cosine_coefficient().abs() < 1e-9 * amplitude, "{got:?}");
}

#[test]
fn identified_components_sum_to_the_simulated_initial_state() {
    // Independently of the analytic response: the impulse p leaves q(0) = 0 and q̇(0) = M⁻¹ p,
    // so Σ b_k = 0 and Σ (ω_k a_k - σ_k b_k) = (M⁻¹ p)_i over an output's components
    // e^{-σt} (a sin ωt + b cos ωt).
    let m = model(GROUND_TEST);
    let v = verify(&m, &with(Integrator::Exact)).unwrap();
    let mass = m.mass_matrix();
    for (case, c) in v.cases.iter().enumerate() {
        for o in &c.outputs {
            let dof = v.dofs.iter().position(|d| *d == o.dof).unwrap();
            let v0 = mass.try_inverse().unwrap()[(dof, case)] * v.impulse;
            let components: Vec<_> = o
                .terms
                .iter()
                .filter_map(|t| t.identified)
                .chain(o.unexpected.iter().copied())
                .collect();
            let scale: f64 = components
                .iter()
                .map(|x| TAU * x.frequency_hz * x.amplitude)
                .sum();
            let q0: f64 = components.iter().map(|x| x.cosine_coefficient()).sum();
            let rate: f64 = components
                .iter()
                .map(|x| {
                    TAU * x.frequency_hz * x.sine_coefficient()
                        - x.decay_rate_per_s * x.cosine_coefficient()
                })
                .sum();
            let size: f64 = components.iter().map(|x| x.amplitude).sum();
            assert!(
                q0.abs() < 1e-9 * size,
                "{} {}: q(0) = {q0:e}",
                c.input,
                o.dof
            );
            assert!(
                (rate - v0).abs() < 1e-9 * scale,
                "{} {}: q̇(0) = {rate:e}, M⁻¹p = {v0:e}",
                c.input,
                o.dof
            );
        }
    }
}

#[test]
fn the_undamped_amplitudes_would_fail_where_the_damped_ones_pass() {
    // The check can fail: the ground test's damping changes the amplitudes by up to 3e-4 from
    // the undamped modal ones (the old approximation), thirty times the amplitude tolerance.
    let m = model(GROUND_TEST);
    let v = verify(&m, &with(Integrator::Exact)).unwrap();
    let undamped = hexaflex::Analysis::try_new(
        &model(&GROUND_TEST.replace("damping = 200.0", "damping = 0.0")),
        v.impulse,
    )
    .unwrap();
    let mut largest = 0.0_f64;
    for (k, c) in v.cases.iter().enumerate() {
        for o in &c.outputs {
            let dof = v.dofs.iter().position(|d| *d == o.dof).unwrap();
            for t in o.terms.iter().filter(|t| t.checked) {
                assert!(t.amplitude_rel_error.unwrap() < 1e-11, "{t:?}");
                let a = undamped.table_a2[k]
                    .terms(dof)
                    .iter()
                    .min_by(|a, b| {
                        (a.frequency_hz - t.expected.frequency_hz)
                            .abs()
                            .total_cmp(&(b.frequency_hz - t.expected.frequency_hz).abs())
                    })
                    .unwrap()
                    .amplitude;
                let id = t.identified.unwrap();
                largest = largest
                    .max((id.sine_coefficient() - a).hypot(id.cosine_coefficient()) / a.abs());
            }
        }
    }
    assert!(largest > 30.0 * v.amplitude_tolerance, "{largest:e}");
}

#[test]
fn a_mode_left_undamped_is_checked_by_its_damping_ratio() {
    // Modal ratios of zero on the 120 Hz pair: those terms have σ = 0, and their decay-rate
    // error is |σ_id| / ω (an error in ζ).
    let text = MODAL_DAMPING.replace("modal_ratios = [0.005, 0.005,", "modal_ratios = [0.0, 0.0,");
    let v = verify(&model(&text), &with(Integrator::Exact)).unwrap();
    assert!(v.pass());
    let mut undamped = 0;
    for t in oscillations(&v) {
        let c = t.identified.unwrap();
        if t.expected.decay_rate_per_s == 0.0 {
            // Exactly 0: the round-off of the zero ratio is not taken for a decay rate.
            assert!((t.expected.frequency_hz - 120.2847).abs() < 1e-3, "{t:?}");
            undamped += 1;
            let e = c.decay_rate_per_s.abs() / (TAU * t.expected.frequency_hz);
            assert_eq!(t.decay_rate_rel_error, Some(e));
            assert!(e < 1e-12, "{t:?}");
        }
    }
    assert_eq!(undamped, 8);
}

#[test]
fn the_decay_rate_tolerance_decides_pass_and_fail() {
    assert_eq!(
        VerifySettings::default().decay_rate_tolerance,
        DECAY_RATE_TOLERANCE
    );
    // RK4's decay-rate error at 100 steps per period is about 3e-7 on the 400 Hz modes.
    let m = model(MODAL_DAMPING);
    let tight = VerifySettings {
        decay_rate_tolerance: 1e-8,
        inputs: Some(vec![0]),
        ..VerifySettings::default()
    };
    let v = verify(&m, &tight).unwrap();
    assert!(!v.pass());
    let failed: Vec<_> = oscillations(&v).filter(|t| !t.pass).collect();
    assert!(!failed.is_empty());
    for t in failed {
        assert!(t.decay_rate_rel_error.unwrap() > 1e-8, "{t:?}");
        assert!(t.frequency_rel_error.unwrap() <= v.frequency_tolerance);
        assert!(t.amplitude_rel_error.unwrap() <= v.amplitude_tolerance);
    }
    let bad = VerifySettings {
        decay_rate_tolerance: 0.0,
        ..VerifySettings::default()
    };
    assert!(matches!(
        verify(&m, &bad),
        Err(VerifyError::NotPositive {
            what: "decay-rate tolerance",
            ..
        })
    ));
}

#[test]
fn an_over_damped_model_is_refused() {
    let text = ATHENA_TOML.replace(
        "cross_section = 1e-4",
        "cross_section = 1e-4\ndamping = 1e6",
    );
    let err = verify(&model(&text), &VerifySettings::default()).unwrap_err();
    assert!(
        matches!(
            err,
            VerifyError::Damping(DampingError::Overdamped { mode: 1, .. })
        ),
        "{err:?}"
    );
}
