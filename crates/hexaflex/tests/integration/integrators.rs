//! Each integrator on a single-DOF oscillator with a known solution: the observed order of
//! accuracy (from halving the step), energy over 1e5 steps, RK4's known energy decay, and the
//! bad settings that must be refused.

use std::f64::consts::{PI, TAU};

use hexaflex::LinearSystem;
use hexaflex::sim::excitation::History;
use hexaflex::sim::{
    Duration, Excitation, Integrator, SimError, SimSettings, StepSize, TimeSeries,
    rk4_amplification, rk4_stable_step, simulate,
};
use nalgebra::{Complex, DMatrix, DVector};

/// `m = 2 kg`, `k = 800 N/m` (`ω = 20 rad/s`), damper `c` (N s/m).
const MASS: f64 = 2.0;
const STIFFNESS: f64 = 800.0;
const OMEGA: f64 = 20.0;

fn oscillator(c: f64) -> LinearSystem {
    let one = |x| DMatrix::from_element(1, 1, x);
    LinearSystem::try_new(one(MASS), one(c), one(STIFFNESS), vec!["x".into()]).unwrap()
}

fn run(
    system: &LinearSystem,
    e: &Excitation,
    integrator: Integrator,
    steps: u32,
    span_s: f64,
) -> TimeSeries {
    let settings = SimSettings {
        integrator,
        step: StepSize::Seconds(span_s / f64::from(steps)),
        duration: Duration::Seconds(span_s),
        output_every: 1,
    };
    simulate(system, e, &settings).unwrap()
}

/// The largest error against `exact(t)` over every sample, relative to `scale`.
fn max_error(s: &TimeSeries, exact: &dyn Fn(f64) -> f64, scale: f64) -> f64 {
    s.times_s
        .iter()
        .zip(&s.displacements[0])
        .fold(0.0_f64, |a, (&t, &x)| a.max((x - exact(t)).abs() / scale))
}

/// Observed orders `log2(e(h) / e(h/2))` over three halvings from `steps` steps.
fn orders(
    system: &LinearSystem,
    e: &Excitation,
    integrator: Integrator,
    steps: u32,
    span_s: f64,
    exact: &dyn Fn(f64) -> f64,
    scale: f64,
) -> Vec<f64> {
    let errors: Vec<f64> = (0..4)
        .map(|i| {
            max_error(
                &run(system, e, integrator, steps << i, span_s),
                exact,
                scale,
            )
        })
        .collect();
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

fn assert_order(orders: &[f64], expected: f64, tol: f64) {
    for o in orders {
        assert!(
            (o - expected).abs() < tol,
            "orders {orders:?}, expected {expected}"
        );
    }
}

fn impulse(p: f64) -> Excitation {
    Excitation::Impulse {
        load: DVector::from_element(1, p),
    }
}

#[test]
fn free_vibration_converges_at_each_method_s_order() {
    let sys = oscillator(0.0);
    let p = 3.0;
    let a = p / MASS / OMEGA;
    let exact = move |t: f64| a * (OMEGA * t).sin();
    let e = impulse(p);
    // 2 s = 6.4 periods, from 100 steps (θ = ωh = 0.4) up to 800.
    assert_order(
        &orders(&sys, &e, Integrator::Rk4, 100, 2.0, &exact, a),
        4.0,
        0.1,
    );
    assert_order(
        &orders(&sys, &e, Integrator::Newmark, 100, 2.0, &exact, a),
        2.0,
        0.05,
    );
    for steps in [10, 100, 1000] {
        let err = max_error(&run(&sys, &e, Integrator::Exact, steps, 2.0), &exact, a);
        assert!(err < 1e-13, "exact method error {err:e} at {steps} steps");
    }
}

#[test]
fn damped_vibration_converges_at_each_method_s_order() {
    let c = 4.0; // ζ = c / (2 m ω) = 0.05
    let sys = oscillator(c);
    let (zeta, p) = (c / (2.0 * MASS * OMEGA), 3.0);
    let wd = OMEGA * (1.0 - zeta * zeta).sqrt();
    let a = p / MASS / wd;
    let exact = move |t: f64| a * (-zeta * OMEGA * t).exp() * (wd * t).sin();
    let e = impulse(p);
    assert_order(
        &orders(&sys, &e, Integrator::Rk4, 100, 2.0, &exact, a),
        4.0,
        0.15,
    );
    assert_order(
        &orders(&sys, &e, Integrator::Newmark, 100, 2.0, &exact, a),
        2.0,
        0.05,
    );
    let err = max_error(&run(&sys, &e, Integrator::Exact, 50, 2.0), &exact, a);
    assert!(err < 1e-13, "exact method error {err:e}");
}

#[test]
fn a_step_load_converges_and_is_exact_under_the_first_order_hold() {
    let sys = oscillator(0.0);
    let f = 5.0;
    let exact = move |t: f64| f / STIFFNESS * (1.0 - (OMEGA * t).cos());
    let e = Excitation::Step {
        load: DVector::from_element(1, f),
    };
    let scale = f / STIFFNESS;
    assert_order(
        &orders(&sys, &e, Integrator::Rk4, 100, 2.0, &exact, scale),
        4.0,
        0.1,
    );
    assert_order(
        &orders(&sys, &e, Integrator::Newmark, 100, 2.0, &exact, scale),
        2.0,
        0.05,
    );
    let err = max_error(&run(&sys, &e, Integrator::Exact, 37, 2.0), &exact, scale);
    assert!(err < 1e-13, "exact method error {err:e}");
}

#[test]
fn a_half_sine_pulse_converges_at_each_method_s_order() {
    let sys = oscillator(0.0);
    let (f, pulse) = (5.0, 0.5);
    let big = PI / pulse;
    let r = big / OMEGA;
    let forced =
        move |t: f64| f / STIFFNESS / (1.0 - r * r) * ((big * t).sin() - r * (OMEGA * t).sin());
    let forced_rate = move |t: f64| {
        f / STIFFNESS / (1.0 - r * r) * (big * (big * t).cos() - r * OMEGA * (OMEGA * t).cos())
    };
    let exact = move |t: f64| {
        if t <= pulse {
            forced(t)
        } else {
            let (x, v, s) = (forced(pulse), forced_rate(pulse), t - pulse);
            x * (OMEGA * s).cos() + v / OMEGA * (OMEGA * s).sin()
        }
    };
    let e = Excitation::HalfSine {
        load: DVector::from_element(1, f),
        duration_s: pulse,
    };
    let scale = f / STIFFNESS;
    // 100 steps over 2 s put a step boundary on the pulse's end (t = 0.5 s).
    assert_order(
        &orders(&sys, &e, Integrator::Rk4, 100, 2.0, &exact, scale),
        4.0,
        0.15,
    );
    assert_order(
        &orders(&sys, &e, Integrator::Newmark, 200, 2.0, &exact, scale),
        2.0,
        0.1,
    );
    // The first-order hold interpolates the sine linearly: second order on a smooth force.
    assert_order(
        &orders(&sys, &e, Integrator::Exact, 200, 2.0, &exact, scale),
        2.0,
        0.1,
    );
}

#[test]
fn a_piecewise_linear_history_is_integrated_exactly() {
    // A ramp to F over 0.3 s, then held: x = F/(k T) (t - sin(ωt)/ω) until T, then a free
    // vibration about F/k.
    let sys = oscillator(0.0);
    let (f, ramp) = (5.0, 0.3);
    let one = |x| DVector::from_element(1, x);
    let h = History::try_new(vec![0.0, ramp, 10.0], vec![one(0.0), one(f), one(f)]).unwrap();
    let e = Excitation::History(h);
    let exact = move |t: f64| {
        let c = f / (STIFFNESS * ramp);
        if t <= ramp {
            c * (t - (OMEGA * t).sin() / OMEGA)
        } else {
            let x = c * (ramp - (OMEGA * ramp).sin() / OMEGA) - f / STIFFNESS;
            let v = c * (1.0 - (OMEGA * ramp).cos());
            let s = t - ramp;
            f / STIFFNESS + x * (OMEGA * s).cos() + v / OMEGA * (OMEGA * s).sin()
        }
    };
    let scale = f / STIFFNESS;
    let err = max_error(&run(&sys, &e, Integrator::Exact, 200, 2.0), &exact, scale);
    assert!(err < 1e-12, "exact method error {err:e}");
    let rk4 = orders(&sys, &e, Integrator::Rk4, 200, 2.0, &exact, scale);
    assert_order(&rk4, 4.0, 0.2);
}

fn energy(s: &TimeSeries, k: usize) -> f64 {
    let (x, v) = (s.displacements[0][k], s.velocities[0][k]);
    0.5 * MASS * v * v + 0.5 * STIFFNESS * x * x
}

fn long_run(integrator: Integrator, theta: f64, steps: u64) -> TimeSeries {
    let settings = SimSettings {
        integrator,
        step: StepSize::Seconds(theta / OMEGA),
        duration: Duration::Seconds(steps as f64 * theta / OMEGA),
        output_every: 1000,
    };
    simulate(&oscillator(0.0), &impulse(1.0), &settings).unwrap()
}

#[test]
fn exact_and_newmark_keep_the_energy_over_1e5_steps() {
    for integrator in [Integrator::Exact, Integrator::Newmark] {
        let s = long_run(integrator, 0.2, 100_000);
        assert_eq!(s.steps, 100_000);
        let e0 = energy(&s, 0);
        let worst = (0..s.len()).fold(0.0_f64, |a, k| a.max((energy(&s, k) / e0 - 1.0).abs()));
        // Round-off: a few ulps per step, N ε = 2.2e-11 for N = 1e5.
        let round_off = 4.0 * s.steps as f64 * f64::EPSILON;
        assert!(
            worst < round_off,
            "{integrator}: relative energy error {worst:e}"
        );
    }
}

#[test]
fn rk4_loses_energy_at_its_known_rate() {
    let (theta, steps) = (0.1, 100_000_u64);
    let s = long_run(Integrator::Rk4, theta, steps);
    let measured = energy(&s, s.len() - 1) / energy(&s, 0);
    // One step multiplies the energy by |R(iθ)|² exactly (the discrete solution is a power of
    // R), and |R(iθ)|² = 1 - θ⁶/72 + O(θ⁸).
    let r2 = rk4_amplification(Complex::new(0.0, theta)).norm_sqr();
    let predicted = r2.powf(steps as f64);
    assert!(
        (measured / predicted - 1.0).abs() < 1e-9,
        "{measured} vs {predicted}"
    );
    let leading = (-(steps as f64) * theta.powi(6) / 72.0).exp();
    let loss = 1.0 - measured;
    assert!(loss > 1e-3, "the drift must be measurable: {loss:e}");
    assert!(
        ((1.0 - leading) / loss - 1.0).abs() < 0.01,
        "{loss:e} vs {:e}",
        1.0 - leading
    );
}

#[test]
fn the_rk4_stability_limit_is_two_root_two_over_omega() {
    let sys = oscillator(0.0);
    let (stable, f) = rk4_stable_step(&sys).unwrap().unwrap();
    assert!(
        (stable * OMEGA / 8.0_f64.sqrt() - 1.0).abs() < 1e-9,
        "{stable}"
    );
    assert!((f - OMEGA / TAU).abs() < 1e-12);
    let settings = |h| SimSettings {
        step: StepSize::Seconds(h),
        duration: Duration::Seconds(1.0),
        ..SimSettings::default()
    };
    assert!(simulate(&sys, &impulse(1.0), &settings(0.99 * stable)).is_ok());
    match simulate(&sys, &impulse(1.0), &settings(1.01 * stable)) {
        Err(e @ SimError::UnstableStep { stable_step_s, .. }) => {
            assert_eq!(stable_step_s, stable);
            assert!(
                e.to_string().contains("use a step below 1.4142e-1 s"),
                "{e}"
            );
        }
        other => panic!("{other:?}"),
    }
    // The implicit and exact methods accept any step.
    for integrator in [Integrator::Exact, Integrator::Newmark] {
        let s = SimSettings {
            integrator,
            ..settings(10.0 * stable)
        };
        assert!(simulate(&sys, &impulse(1.0), &s).is_ok());
    }
}

#[test]
fn bad_settings_are_refused() {
    let sys = oscillator(0.0);
    let e = impulse(1.0);
    let with = |step, duration| SimSettings {
        step,
        duration,
        ..SimSettings::default()
    };
    for (step, duration, needle) in [
        (
            StepSize::Seconds(0.0),
            Duration::Seconds(1.0),
            "step must be a positive",
        ),
        (
            StepSize::Seconds(-1e-3),
            Duration::Seconds(1.0),
            "step must be a positive",
        ),
        (
            StepSize::Seconds(f64::NAN),
            Duration::Seconds(1.0),
            "step must be a positive",
        ),
        (
            StepSize::PerPeriod(0.0),
            Duration::Seconds(1.0),
            "steps per period must be",
        ),
        (
            StepSize::Seconds(1e-3),
            Duration::Seconds(0.0),
            "duration must be a positive",
        ),
        (
            StepSize::Seconds(1e-3),
            Duration::Seconds(-2.0),
            "duration must be a positive",
        ),
        (
            StepSize::Seconds(1e-3),
            Duration::SlowestPeriods(0.0),
            "periods must be",
        ),
        (
            StepSize::Seconds(1e-9),
            Duration::Seconds(1.0),
            "1.000e9 steps exceed the limit of 1e8: use a step of at least 1.000e-8 s",
        ),
    ] {
        let err = simulate(&sys, &e, &with(step, duration))
            .unwrap_err()
            .to_string();
        assert!(err.contains(needle), "`{needle}` not in `{err}`");
    }
    let wrong = Excitation::Impulse {
        load: DVector::from_element(3, 1.0),
    };
    let err = simulate(&sys, &wrong, &SimSettings::default()).unwrap_err();
    assert_eq!(
        err,
        SimError::LoadSize {
            expected: 1,
            got: 3
        }
    );
    let nan = Excitation::Step {
        load: DVector::from_element(1, f64::NAN),
    };
    assert!(simulate(&sys, &nan, &SimSettings::default()).is_err());
    let pulse = Excitation::HalfSine {
        load: DVector::from_element(1, 1.0),
        duration_s: 0.0,
    };
    assert!(
        simulate(&sys, &pulse, &SimSettings::default())
            .unwrap_err()
            .to_string()
            .contains("pulse duration")
    );
}

#[test]
fn malformed_csv_histories_name_the_line_and_column() {
    let header = "time,fx,fy,fz,tx,ty,tz\n";
    for (text, needle) in [
        (
            format!("{header}0,0,0,0,0,0,0\n0.1,0,0,abc,0,0,0\n"),
            "line 3, column 4 (fz): `abc` is not a number",
        ),
        (
            format!("{header}0,0,0,0,0,0,0\n0.1,0,0,0,0,0\n"),
            "line 3, column 0: expected 7 fields, found 6",
        ),
        (
            format!("{header}0.2,0,0,0,0,0,0\n# c\n0.1,0,0,0,0,0,0\n"),
            "line 4, column 1 (time): time 0.1 s does not increase (previous 0.2 s)",
        ),
        (
            format!("{header}-1,0,0,0,0,0,0\n0.1,0,0,0,0,0,0\n"),
            "line 2, column 1 (time): time -1 s is negative",
        ),
        (
            format!("{header}0,0,0,0,0,0,0\n1,0,0,0,0,0,inf\n"),
            "line 3, column 7 (tz): `inf` is not finite",
        ),
        (
            "time,fx,fy,fq,tx,ty,tz\n0,0,0,0,0,0,0\n".to_string(),
            "line 1, column 4: header column `fq` should be `fz`",
        ),
        (
            format!("{header}0,0,0,0,0,0,0\n"),
            "at least two samples, found 1",
        ),
        (
            "0,1,2\n1,2,3\n".to_string(),
            "line 1, column 0: a sample has 7 fields",
        ),
    ] {
        let err = History::from_csv_str(&text).unwrap_err().to_string();
        assert!(err.contains(needle), "`{needle}` not in `{err}`");
    }
}
