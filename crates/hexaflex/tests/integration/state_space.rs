//! The state-space model against the second-order model it came from: its frequency response
//! `C (jωI - A)⁻¹ B` equals `e_outᵀ (K - ω² M + jω C)⁻¹ f_in` computed here from `M`, `C`, `K`
//! with the input and output vectors built from the attachment points; the quasi-static leg
//! forces against the force and moment balance of the platform.

use hexaflex::Model;
use hexaflex::requirements::{QuasiStaticLoad, RequirementsReport};
use hexaflex::state_space::StateSpace;
use hexaflex::system::LinearSystem;
use nalgebra::{Complex, DMatrix, DVector};

const SPACECRAFT: &str = include_str!("../../../../examples/spacecraft.toml");

/// The generalised-force vector of an input, built from the points.
fn input_vector(model: &Model, n: usize, name: &str) -> DVector<f64> {
    let mut f = DVector::zeros(n);
    let axes = ["fx", "fy", "fz", "tx", "ty", "tz"];
    if let Some(leg) = name.strip_prefix("leg") {
        let i: usize = leg.parse::<usize>().unwrap() - 1;
        let l = &model.geometry.legs()[i];
        let u = (l.platform_point_m - l.base_point_m).normalize();
        let m = (l.platform_point_m - model.reference_m).cross(&u);
        let j = [u.x, u.y, u.z, m.x, m.y, m.z];
        for k in 0..6 {
            f[k] = j[k];
            if n > 6 {
                f[6 + k] = -j[k];
            }
        }
    } else if let Some(axis) = name.strip_prefix("base_") {
        f[6 + axes.iter().position(|a| *a == axis).unwrap()] = 1.0;
    } else {
        f[axes.iter().position(|a| *a == name).unwrap()] = 1.0;
    }
    f
}

/// `(K - ω² M + jω C)⁻¹ f` for every input, then the displacement or velocity of each output.
fn direct_response(
    model: &Model,
    inputs: &[&str],
    outputs: &[&str],
    omega: f64,
) -> DMatrix<Complex<f64>> {
    let sys = LinearSystem::of_model(model);
    let n = sys.len();
    let z = DMatrix::from_fn(n, n, |i, j| {
        Complex::new(
            sys.stiffness()[(i, j)] - omega * omega * sys.mass()[(i, j)],
            omega * sys.damping()[(i, j)],
        )
    });
    let lu = z.lu();
    let mut h = DMatrix::zeros(outputs.len(), inputs.len());
    for (c, name) in inputs.iter().enumerate() {
        let f = input_vector(model, n, name).map(|v| Complex::new(v, 0.0));
        let x = lu.solve(&f).unwrap();
        for (r, out) in outputs.iter().enumerate() {
            let (stem, factor) = match out.strip_suffix("_dot") {
                Some(s) => (s, Complex::new(0.0, omega)),
                None => (*out, Complex::new(1.0, 0.0)),
            };
            h[(r, c)] = factor * x[sys.dof_index(stem).unwrap()];
        }
    }
    h
}

/// The worst difference between two sets of frequency responses (one matrix per frequency),
/// relative to each channel's peak over the sweep. A channel whose peak is below 1e-12 of its
/// column's largest (zero by symmetry, round-off on both sides) is compared against that
/// column's largest peak instead.
fn channel_relative_error(a: &[DMatrix<Complex<f64>>], b: &[DMatrix<Complex<f64>>]) -> f64 {
    let (rows, cols) = b[0].shape();
    let mut worst = 0.0_f64;
    for c in 0..cols {
        let peak = |r: usize| b.iter().map(|h| h[(r, c)].norm()).fold(0.0, f64::max);
        let column_peak = (0..rows).map(peak).fold(0.0, f64::max);
        for r in 0..rows {
            let scale = if peak(r) < 1e-12 * column_peak {
                column_peak
            } else {
                peak(r)
            };
            let err = a
                .iter()
                .zip(b)
                .map(|(x, y)| (x[(r, c)] - y[(r, c)]).norm())
                .fold(0.0, f64::max);
            worst = worst.max(err / scale);
        }
    }
    worst
}

fn compare(model: &Model, inputs: &[&str], outputs: &[&str]) -> f64 {
    let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let ss = StateSpace::try_new(model, &names(inputs), &names(outputs)).unwrap();
    // 0.1 Hz to 2 kHz, through the appendage and hexapod resonances.
    let omegas: Vec<f64> = (0..200)
        .map(|k| std::f64::consts::TAU * 0.1 * 20000f64.powf(k as f64 / 199.0))
        .collect();
    let a: Vec<_> = omegas
        .iter()
        .map(|&w| ss.frequency_response(w).unwrap())
        .collect();
    let b: Vec<_> = omegas
        .iter()
        .map(|&w| direct_response(model, inputs, outputs, w))
        .collect();
    channel_relative_error(&a, &b)
}

#[test]
fn fixed_base_response_matches_the_second_order_model() {
    let (model, _) = Model::from_toml_str(&hexaflex::input::ATHENA_TOML.replace(
        "cross_section = 1e-4",
        "cross_section = 1e-4\ndamping = 300.0",
    ))
    .unwrap();
    let rel = compare(&model, &["fx", "ty", "leg3"], &["x", "ry", "z_dot"]);
    eprintln!("fixed base: channel-relative difference {rel:e}");
    assert!(rel < 1e-9, "{rel:e}");
}

#[test]
fn spacecraft_response_matches_the_second_order_model() {
    let (model, _) = Model::from_toml_str(SPACECRAFT).unwrap();
    let rel = compare(
        &model,
        &["base_tx", "base_tz", "leg1", "leg4", "fz"],
        &["rx", "base_rz", "array_plus_y_q1", "x_dot", "base_ry"],
    );
    eprintln!("spacecraft: channel-relative difference {rel:e}");
    assert!(rel < 1e-9, "{rel:e}");
}

#[test]
fn leg_extension_outputs_are_the_jacobian_of_the_relative_motion() {
    let (model, _) = Model::from_toml_str(SPACECRAFT).unwrap();
    let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let ss =
        StateSpace::try_new(&model, &names(&["leg2"]), &names(&["leg2", "x", "base_x"])).unwrap();
    let u = input_vector(&model, 12, "leg2");
    // leg2 = J₂ (x_P - x_B) = (the leg2 input vector restricted to the 12 hexapod DOFs) · x.
    let omega = 700.0;
    let h = ss.frequency_response(omega).unwrap();
    let sys = LinearSystem::of_model(&model);
    let n = sys.len();
    let full = direct_response(
        &model,
        &["leg2"],
        &sys.dofs().iter().map(|s| s.as_str()).collect::<Vec<_>>(),
        omega,
    );
    let mut ext = Complex::new(0.0, 0.0);
    for k in 0..12 {
        ext += full[(k, 0)] * u[k];
    }
    assert!(n > 12);
    assert!((h[(0, 0)] - ext).norm() < 1e-9 * ext.norm());
}

#[test]
fn quasi_static_leg_forces_balance_the_inertial_load() {
    let (mut model, _) = Model::from_toml_str(SPACECRAFT).unwrap();
    model.platform.center_of_mass_m = nalgebra::Vector3::new(0.05, -0.02, 0.3);
    let a = nalgebra::Vector3::new(30.0, -10.0, 75.0);
    let w_ext = hexaflex::math::Vec6::new(5.0, 0.0, -3.0, 1.0, 2.0, -0.5);
    let load = QuasiStaticLoad::try_new(&model, &a, &w_ext).unwrap();
    // Forces and moments about o on the platform: legs, external wrench, inertia (-m a at c).
    let m = model.platform.mass_kg;
    let c = model.platform.center_of_mass_m - model.reference_m;
    let mut force = nalgebra::Vector3::new(w_ext[0], w_ext[1], w_ext[2]) - m * a;
    let mut moment = nalgebra::Vector3::new(w_ext[3], w_ext[4], w_ext[5]) + c.cross(&(-m * a));
    for (i, l) in model.geometry.legs().iter().enumerate() {
        let u = (l.platform_point_m - l.base_point_m).normalize();
        let pull = -load.leg_forces_n[i] * u; // a tension pulls the platform towards the base
        force += pull;
        moment += (l.platform_point_m - model.reference_m).cross(&pull);
    }
    let scale = m * a.norm();
    assert!(force.norm() < 1e-12 * scale, "{force}");
    assert!(moment.norm() < 1e-12 * scale, "{moment}");
    // The platform is pushed down by an upward launch acceleration: legs in compression.
    let up = QuasiStaticLoad::try_new(
        &model,
        &nalgebra::Vector3::new(0.0, 0.0, 50.0),
        &hexaflex::math::Vec6::zeros(),
    )
    .unwrap();
    assert!(up.leg_forces_n.iter().all(|&t| t < 0.0));
}

#[test]
fn the_example_requirements_are_met_with_their_margins() {
    let (model, _) = Model::from_toml_str(SPACECRAFT).unwrap();
    let report = RequirementsReport::try_new(&model).unwrap();
    let keys: Vec<_> = report.outcomes.iter().map(|o| o.key).collect();
    assert_eq!(
        keys,
        [
            "min_first_frequency_hz",
            "max_leg_force_n",
            "max_leg_deflection_m",
            "min_mode_separation_hz"
        ]
    );
    let f1 = &report.outcomes[0];
    assert!((f1.value - 120.28).abs() < 0.1 && (f1.margin - (f1.value - 100.0)).abs() < 1e-12);
    assert!(report.failed().next().is_none(), "{:?}", report.outcomes);
}
