//! The validation's numbers on the paper's case, against independent references: the strut-mass
//! study's frequencies against the exact small-motion mass matrix (and its shifts in proportion
//! to the mass), and, for a free base, the linearised 12-DOF model against the two-body link.

use hexaflex::Model;
use hexaflex::inertia::RigidBody;
use hexaflex::math::{Mat3, Vec3};
use hexaflex::model::Base;
use hexaflex::validation::{DEFAULT_LEG_MASS_RATIOS, mass_study_linear};

#[test]
fn strut_mass_shifts_match_the_exact_mass_matrix_and_scale_with_the_ratio() {
    let model = Model::athena();
    let rows: Vec<_> = DEFAULT_LEG_MASS_RATIOS
        .iter()
        .map(|&r| mass_study_linear(&model, r).unwrap().1)
        .collect();
    for row in &rows {
        assert!(
            row.linearized_rel_error < 1e-8,
            "{}",
            row.linearized_rel_error
        );
        assert_eq!(row.frequencies_hz.len(), 6);
        assert!(
            row.relative_shift.iter().all(|&s| s < 0.0),
            "mass lowers every mode"
        );
    }
    // 1% per strut lowers the modes by roughly 1% to 2% (the expectation).
    let one_percent = &rows[2];
    for s in &one_percent.relative_shift {
        assert!((-0.02..-0.01).contains(s), "{s}");
    }
    // Shifts fall in proportion: shift / r agrees across the decades to first order in r
    // (the relative spread is itself O(r)).
    for j in 0..6 {
        let per_ratio: Vec<f64> = rows
            .iter()
            .map(|r| r.relative_shift[j] / r.leg_mass_ratio)
            .collect();
        assert!(
            (per_ratio[0] / per_ratio[1] - 1.0).abs() < 3e-3,
            "{per_ratio:?}"
        );
        assert!(
            (per_ratio[1] / per_ratio[2] - 1.0).abs() < 3e-2,
            "{per_ratio:?}"
        );
    }
}

#[test]
fn a_free_base_mass_study_has_six_flexible_modes_matching_the_exact_mass_matrix() {
    let mut model = Model::athena();
    model.base = Base::Free(RigidBody {
        mass_kg: 200.0,
        inertia_kg_m2: Mat3::from_diagonal(&Vec3::new(80.0, 80.0, 120.0)),
        center_of_mass_m: Vec3::new(0.0, 0.0, -1.0),
    });
    let (_, row) = mass_study_linear(&model, 1e-2).unwrap();
    assert_eq!(row.frequencies_hz.len(), 6);
    assert!(
        row.linearized_rel_error < 1e-8,
        "{}",
        row.linearized_rel_error
    );
}

/// The linearised multibody model's state space (first-order form) against the second-order
/// frequency response of `freqresp`, and its poles against the linearised frequencies.
#[test]
fn the_linearised_state_space_agrees_with_the_second_order_response() {
    use hexaflex::freqresp::FrequencyResponse;
    use hexaflex::multibody::strut::with_leg_mass_ratio;
    use hexaflex::multibody::{Hexapod, linearize};
    let model = with_leg_mass_ratio(&Model::athena(), 1e-2).unwrap();
    let lin = linearize(&Hexapod::try_new(&model).unwrap()).unwrap();
    let ss = lin
        .state_space(&model, &["fx".to_string()], &["ry".to_string()])
        .unwrap();
    let f_hz = [33.0, 150.0, 420.0];
    let h2 = FrequencyResponse::try_new(lin.system(), 0, 4, &f_hz).unwrap();
    for (k, f) in f_hz.iter().enumerate() {
        let h1 = ss.frequency_response(std::f64::consts::TAU * f).unwrap()[(0, 0)];
        let h = h2.values()[k];
        assert!((h1 - h).norm() <= 1e-9 * h.norm(), "{f} Hz: {h1} vs {h}");
    }
    let mut poles: Vec<f64> =
        ss.a.complex_eigenvalues()
            .iter()
            .filter(|l| l.im > 0.0)
            .map(|l| l.im / std::f64::consts::TAU)
            .collect();
    poles.sort_by(f64::total_cmp);
    let f = lin.modes().unwrap().frequencies_hz();
    for (p, q) in poles.iter().zip(f.iter()) {
        assert!((p / q - 1.0).abs() < 1e-9, "{p} vs {q}");
    }
}

/// The numbers on the paper's case: massless struts identified within 1e-5 in frequency
/// and 1e-4 in primary amplitude, the energy within 1e-6, `K` to 1e-8; with strut mass, the
/// linearised and identified frequencies within 1e-4 of the exact small-motion ones.
#[test]
fn the_papers_case_validates_to_the_required_numbers() {
    use hexaflex::validation::{ValidateSettings, validate};
    let v = validate(&Model::athena(), &ValidateSettings::default()).unwrap();
    assert!(v.pass());
    assert!(v.linearization.stiffness_rel_error < 1e-8);
    assert!(v.linearization.max_frequency_rel_error < 1e-8);
    assert_eq!(v.impulse_cases.len(), 6);
    let mut terms = 0;
    for c in &v.impulse_cases {
        assert!(
            c.energy_relative_drift < 1e-6,
            "{}: {}",
            c.input,
            c.energy_relative_drift
        );
        for o in &c.outputs {
            for t in &o.terms {
                terms += 1;
                let f = t.frequency_rel_error.expect("identified");
                let a = t.amplitude_rel_error.expect("identified");
                assert!(f < 1e-5, "{} {} {f:e}", c.input, o.dof);
                if t.kind == "primary" {
                    assert!(a < 1e-4, "{} {} {a:e}", c.input, o.dof);
                }
            }
        }
    }
    // Table A2: 18 oscillations (the analytic response's terms).
    assert_eq!(terms, 18);
    assert_eq!(v.mass_study.len(), 3);
    for row in &v.mass_study {
        assert!(row.linearized_rel_error < 1e-4);
        let id = row.identified_rel_error.expect("every mode identified");
        assert!(id < 1e-4, "r = {}: {id:e}", row.leg_mass_ratio);
    }
}

#[test]
fn a_free_base_validates_on_the_motion_relative_to_the_base() {
    use hexaflex::validation::{ValidateSettings, validate};
    let mut model = Model::athena();
    model.base = Base::Free(RigidBody {
        mass_kg: 200.0,
        inertia_kg_m2: Mat3::from_diagonal(&Vec3::new(80.0, 80.0, 120.0)),
        center_of_mass_m: Vec3::new(0.0, 0.0, -1.0),
    });
    let settings = ValidateSettings {
        inputs: Some(vec![0, 5]),
        leg_mass_ratios: vec![1e-2],
        ..ValidateSettings::default()
    };
    let v = validate(&model, &settings).unwrap();
    assert!(v.free_base && v.pass());
    for t in v
        .impulse_cases
        .iter()
        .flat_map(|c| &c.outputs)
        .flat_map(|o| &o.terms)
    {
        assert!(t.frequency_rel_error.unwrap() < 1e-5);
        if t.kind == "primary" {
            assert!(t.amplitude_rel_error.unwrap() < 1e-4);
        }
    }
    assert!(v.mass_study[0].identified_rel_error.unwrap() < 1e-4);
}

#[test]
fn the_amplitude_sweep_drifts_quadratically_and_finds_where_linearity_ends() {
    use hexaflex::validation::{SweepSettings, ValidateSettings, validate};
    let settings = ValidateSettings {
        inputs: Some(vec![0]),
        leg_mass_ratios: vec![],
        sweep: Some(SweepSettings {
            multipliers: vec![1e2, 1e3, 1e4, 1e5],
            tolerance: 1e-3,
        }),
        ..ValidateSettings::default()
    };
    let v = validate(&Model::athena(), &settings).unwrap();
    let sweep = v.amplitude_sweep.unwrap();
    let d: Vec<f64> = sweep
        .levels
        .iter()
        .map(|l| l.max_frequency_drift.unwrap())
        .collect();
    // Geometric nonlinearity shifts frequencies by O(amplitude²): a decade in impulse, a
    // factor 100 in drift (to within 10%) while the drift is small.
    assert!((d[1] / d[0] / 100.0 - 1.0).abs() < 0.1, "{d:?}");
    assert!((d[2] / d[1] / 100.0 - 1.0).abs() < 0.1, "{d:?}");
    assert!(d[2] < 1e-3 && d[3] > 1e-3, "{d:?}");
    // 100 N s: 1.3 cm of platform motion.
    assert_eq!(sweep.linear_up_to_impulse, Some(100.0));
    assert!((0.01..0.02).contains(&sweep.levels[2].peak_translation_m));
}
