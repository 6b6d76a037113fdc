//! The paper's verification (Section 4.3) with the numbers: RK4 at 100 steps per period
//! (amplitude errors < 1e-5, frequency errors < 1e-6), the exact discretisation (< 1e-9), the
//! observed RK4 order, a free base (six rigid-body modes, six flexible ones). Damped models:
//! `damped_verification.rs`.

use std::f64::consts::TAU;

use hexaflex::input::ATHENA_TOML;
use hexaflex::sim::{Integrator, SimSettings, StepSize, rk4_amplification};
use hexaflex::verification::{
    CONVERGENCE_STEPS_PER_PERIOD, TermKind, Verification, VerifyError, VerifySettings, convergence,
    verify,
};
use hexaflex::{LinearSystem, Model};
use nalgebra::Complex;

fn with(integrator: Integrator) -> VerifySettings {
    VerifySettings {
        sim: SimSettings {
            integrator,
            ..SimSettings::default()
        },
        ..VerifySettings::default()
    }
}

fn all_terms(v: &Verification) -> impl Iterator<Item = &hexaflex::verification::TermCheck> {
    v.cases
        .iter()
        .flat_map(|c| &c.outputs)
        .flat_map(|o| &o.terms)
}

#[test]
fn rk4_at_100_steps_per_period_meets_the_paper_s_numbers() {
    let v = verify(&Model::athena(), &VerifySettings::default()).unwrap();
    assert_eq!(v.integrator, Integrator::Rk4);
    assert!((v.steps_per_period - 100.0).abs() < 1e-9);
    assert!(v.slowest_periods >= 20.0, "{}", v.slowest_periods);
    assert_eq!(v.cases.len(), 6);
    assert!(v.pass());
    // Table A2: 18 oscillations over the six cases, all checked and all passing.
    assert_eq!(v.checks(), (18, 18));
    let (amplitude, frequency) = v.max_errors(&[TermKind::Primary]).unwrap();
    assert!(amplitude < 1e-5, "primary amplitude error {amplitude:e}");
    assert!(frequency < 1e-6, "primary frequency error {frequency:e}");
    // Independently of the analytic frequencies: RK4 turns ω into arg R(iωh)/h, so the
    // identified frequency must be f · arg R(iθ)/θ with θ = 2π f h. The undamped fit of RK4's
    // slightly decaying signal biases a primary frequency by a few 1e-10, and a secondary one,
    // next to a larger decaying neighbour, by up to a few 1e-8.
    for t in all_terms(&v) {
        let f = t.expected.frequency_hz;
        let theta = TAU * f * v.step_s;
        let predicted = f * rk4_amplification(Complex::new(0.0, theta)).arg() / theta;
        let got = t.identified_frequency_hz.unwrap();
        let tolerance = if t.kind == TermKind::Primary {
            5e-10
        } else {
            1e-7
        };
        assert!(
            ((got - predicted) / f).abs() < tolerance,
            "{f} Hz: identified {got}, RK4 predicts {predicted}"
        );
    }
    // DOFs that the analytic model says stay still do.
    for c in &v.cases {
        assert!(
            c.silent.iter().all(|s| s.relative_peak < 1e-12),
            "{:?}",
            c.silent
        );
    }
}

#[test]
fn the_exact_discretisation_is_at_round_off() {
    let v = verify(&Model::athena(), &with(Integrator::Exact)).unwrap();
    assert!(v.pass());
    for t in all_terms(&v) {
        let (a, f) = (
            t.amplitude_rel_error.unwrap(),
            t.frequency_rel_error.unwrap(),
        );
        assert!(a < 1e-9 && f < 1e-9, "{t:?}");
    }
}

#[test]
fn newmark_shows_its_period_error_and_fails_the_paper_s_tolerance() {
    // Average acceleration keeps amplitudes exactly but lengthens periods: the identified
    // frequency is (2/h) atan(ωh/2) / 2π, a relative error of about (ωh)²/12 = 3.3e-4 for the
    // highest mode at 100 steps per period. The report must say so.
    let v = verify(&Model::athena(), &with(Integrator::Newmark)).unwrap();
    assert!(!v.pass());
    for t in all_terms(&v) {
        let w = TAU * t.expected.frequency_hz;
        let predicted = (2.0 / v.step_s) * (w * v.step_s / 2.0).atan() / TAU;
        let got = t.identified_frequency_hz.unwrap();
        assert!(
            ((got - predicted) / predicted).abs() < 1e-10,
            "{got} vs {predicted}"
        );
        assert!(t.amplitude_rel_error.unwrap() < 1e-9);
    }
}

#[test]
fn rk4_converges_at_fourth_order() {
    let sys = LinearSystem::of_model(&Model::athena());
    let c = convergence(
        &sys,
        &VerifySettings::default(),
        &CONVERGENCE_STEPS_PER_PERIOD,
    )
    .unwrap();
    assert!((3.5..=4.5).contains(&c.observed_order), "{c:?}");
    // The amplitude error is RK4's dissipation, θ⁶/144 per step over a fixed span: order 5.
    assert!((4.5..=5.5).contains(&c.observed_amplitude_order), "{c:?}");
    let rk4: Vec<_> = c.rows.iter().filter(|r| r.integrator == "rk4").collect();
    assert_eq!(rk4.len(), 5);
    assert!(
        rk4.windows(2)
            .all(|w| w[1].max_frequency_rel_error < w[0].max_frequency_rel_error)
    );
    let exact = c.rows.iter().find(|r| r.integrator == "exact").unwrap();
    assert!(exact.max_amplitude_rel_error < 1e-9 && exact.max_frequency_rel_error < 1e-9);
}

fn free_base_model() -> Model {
    let text = format!(
        "{ATHENA_TOML}\n[base]\nkind = \"free\"\nmass = 50.0\n\
         inertia = [[20, 0, 0], [0, 20, 0], [0, 0, 40]]\ncenter_of_mass = [0.0, 0.0, -0.8]\n"
    );
    Model::from_toml_str(&text).unwrap().0
}

#[test]
fn a_free_base_has_six_rigid_modes_and_six_flexible_ones_that_the_simulation_finds() {
    let model = free_base_model();
    let sys = LinearSystem::of_model(&model);
    assert_eq!(sys.len(), 12);
    let v = verify(&model, &with(Integrator::Exact)).unwrap();
    assert!(v.pass());
    assert_eq!(v.frequencies_hz.iter().filter(|&&f| f == 0.0).count(), 6);
    let flexible: Vec<f64> = v
        .frequencies_hz
        .iter()
        .copied()
        .filter(|&f| f > 0.0)
        .collect();
    assert_eq!(flexible.len(), 6);
    // Every identified oscillation is one of the 12-DOF eigenfrequencies, and every
    // eigenfrequency is found.
    let found: Vec<f64> = v
        .cases
        .iter()
        .flat_map(|c| &c.outputs)
        .flat_map(|o| {
            o.terms
                .iter()
                .filter_map(|t| t.identified)
                .chain(o.unexpected.iter().copied())
        })
        .map(|c| c.frequency_hz)
        .collect();
    for f in &found {
        assert!(
            flexible.iter().any(|g| ((f - g) / g).abs() < 1e-9),
            "{f} Hz not a mode"
        );
    }
    for g in &flexible {
        assert!(
            found.iter().any(|f| ((f - g) / g).abs() < 1e-9),
            "mode {g} Hz not found"
        );
    }
    // The rigid drift, fitted as a trend, conserves momentum: under the fx impulse p the
    // platform (centre of mass at the reference point) and the base (centre of mass at
    // c = [0, 0, -0.8] m) carry m_P ẋ + m_B (ẋ_B + (ω_B × c)_x) = p.
    let fx = &v.cases[0];
    let slope = |dof: &str| {
        fx.outputs
            .iter()
            .find(|o| o.dof == dof)
            .and_then(|o| o.terms.iter().find(|t| t.kind == TermKind::Drift))
            .and_then(|t| t.identified_amplitude)
            .unwrap()
    };
    let momentum = 10.0 * slope("x") + 50.0 * (slope("base_x") + slope("base_ry") * -0.8);
    assert!((momentum / 0.01 - 1.0).abs() < 1e-9, "{momentum}");
}

#[test]
fn one_input_can_be_run_alone_and_a_bad_one_is_refused() {
    let model = Model::athena();
    let one = VerifySettings {
        inputs: Some(vec![5]),
        sim: SimSettings {
            step: StepSize::PerPeriod(50.0),
            ..SimSettings::default()
        },
        ..VerifySettings::default()
    };
    let v = verify(&model, &one).unwrap();
    assert_eq!(v.cases.len(), 1);
    assert_eq!(v.cases[0].input, "tz");
    assert_eq!(v.cases[0].outputs.len(), 1);
    assert_eq!(v.cases[0].outputs[0].dof, "rz");
    let bad = VerifySettings {
        inputs: Some(vec![6]),
        ..VerifySettings::default()
    };
    assert_eq!(
        verify(&model, &bad).unwrap_err(),
        VerifyError::Input { index: 6, dofs: 6 }
    );
}

const SPACECRAFT: &str = include_str!("../../../../examples/spacecraft.toml");

/// The example spacecraft (a free-floating base with damped solar arrays: rigid-body drift,
/// modes from 0.9 Hz to 408 Hz, the stiff ones dying out within a second) passes: round-off
/// drifts are below the case's floor, the fast damped terms are found, and the two-rate record
/// keeps the run short.
#[test]
fn the_spacecraft_example_passes() {
    let model = Model::from_toml_str(SPACECRAFT).unwrap().0;
    let v = verify(&model, &VerifySettings::default()).unwrap();
    let (passed, total) = v.checks();
    assert!(v.pass(), "{passed} of {total}");
    assert!(v.switched_to_exact && v.two_rate.is_some());
    // Every flexible term of the fx case at the floor or above is checked, the 408 Hz one
    // (decay rate 64 1/s) included.
    let fx = &v.cases[0];
    assert!(
        fx.outputs
            .iter()
            .flat_map(|o| &o.terms)
            .any(|t| t.checked && t.expected.frequency_hz > 400.0)
    );
    let (below, _) = v.below_floor_and_clusters();
    assert!(
        below > 0,
        "the round-off drifts are counted below the floor"
    );
}

/// An error in the model (the simulated stiffness 1e-4 stiffer than the analytic model's)
/// fails the verification: the frequencies move by 5e-5, five times the tolerance.
#[test]
fn a_stiffness_error_fails_the_verification() {
    for text in [ATHENA_TOML, SPACECRAFT] {
        let model = Model::from_toml_str(text).unwrap().0;
        let sys = LinearSystem::of_model(&model);
        let wrong = LinearSystem::try_new(
            sys.mass().clone(),
            sys.damping().clone(),
            sys.stiffness() * (1.0 + 1e-4),
            sys.dofs().to_vec(),
        )
        .unwrap();
        let settings = VerifySettings {
            inputs: Some(vec![0]),
            ..VerifySettings::default()
        };
        let right = hexaflex::verification::verify_simulated(&sys, &sys, &settings, &mut |_, _| {})
            .unwrap();
        assert!(right.pass());
        let v = hexaflex::verification::verify_simulated(&sys, &wrong, &settings, &mut |_, _| {})
            .unwrap();
        assert!(!v.pass());
        let (_, f) = v.max_errors(&[TermKind::Primary]).unwrap();
        assert!(f > 4e-5 && f < 6e-5, "{f}");
    }
}
