//! Every leg model of the equivalent model through the nonlinear multibody model: beam struts
//! (Timoshenko, clamped), flexure joints, a full coupled leg matrix, a modal summary, under
//! gravity (the beam-column terms), on a free base, on a 6-6 mount, with modal damping. The
//! linearisation must give the equivalent model's `K` and `C`; the closed-form fixed-base
//! assembly must equal the generic one; an undamped run at a large amplitude must keep its
//! energy.

use hexaflex::inertia::RigidBody;
use hexaflex::leg::{LegElastic, LegMatrix};
use hexaflex::math::{Mat3, Mat6, Vec3, max_abs};
use hexaflex::model::{Base, Model};
use hexaflex::multibody::{Hexapod, linearize};
use hexaflex::system::LinearSystem;

use crate::multibody::{off_equilibrium_by, run_athena};

fn example(name: &str) -> String {
    let path = format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(path).unwrap()
}

fn parse(text: &str) -> Model {
    let resolve = |path: &str| {
        std::fs::read_to_string(format!(
            "{}/../../examples/{path}",
            env!("CARGO_MANIFEST_DIR")
        ))
        .map_err(|e| e.to_string())
    };
    Model::from_toml_str_with(text, &resolve).unwrap().0
}

/// A free base (a spacecraft bus) under the model's hexapod.
fn on_a_free_base(mut model: Model) -> Model {
    model.base = Base::Free(RigidBody {
        mass_kg: 80.0,
        inertia_kg_m2: Mat3::new(40.0, 1.0, -2.0, 1.0, 50.0, 0.5, -2.0, 0.5, 60.0),
        center_of_mass_m: Vec3::new(0.05, -0.02, -1.1),
    });
    model
}

/// Every leg model, named.
fn models() -> Vec<(&'static str, Model)> {
    let beams = example("athena_clamped_beams.toml");
    // Soft beams under a tilted field: the weight's tensions, and the beam-column terms that
    // replace the string term, are visible in `K` (3e-6 of it) far above round-off.
    let loaded_beams = format!(
        "{}\n[environment]\ngravity = [1.5, -2.0, -9.81]\n",
        beams.replace("youngs_modulus = 70e9", "youngs_modulus = 7e9")
    );
    let flexures_66 = example("gough66.toml").replace(
        "kind = \"axial\"\nstiffness = 2.0e7           # N/m, each leg",
        "kind = \"axial\"\nstiffness = 2.0e7\nend_conditions = \"pinned\"\n[legs.joints]\nbase_bending_stiffness = 3000.0\nbase_torsion_stiffness = 800.0\nplatform_bending_stiffness = 1500.0\nplatform_torsion_stiffness = 400.0",
    );
    let mut matrix = Model::athena();
    matrix.platform.center_of_mass_m = Vec3::new(0.03, -0.02, 0.05);
    for (i, leg) in matrix.legs.iter_mut().enumerate() {
        let a = Mat6::from_fn(|r, c| ((r * 7 + c * 3 + i) as f64 * 0.37).sin());
        let k = a * a.transpose() * 2e5
            + Mat6::from_diagonal(&[1e5, 1e5, 1e7, 50.0, 50.0, 20.0].into());
        leg.elastic = LegElastic::Matrix {
            matrix: LegMatrix::try_new(&k, Vec3::new(0.0, 0.0, -0.1)).unwrap(),
            modal: None,
        };
    }
    let beams = parse(&beams);
    let flexures_66 = parse(&flexures_66);
    assert!(
        flexures_66
            .legs
            .iter()
            .all(|l| l.elastic != LegElastic::AxialOnly)
    );
    vec![
        ("clamped Timoshenko beams, modal damping", beams.clone()),
        (
            "flexures, dampers, 1 g",
            parse(&example("athena_ground_test.toml")),
        ),
        (
            "modal summary",
            parse(&example("athena_modal_summary.toml")),
        ),
        ("soft beams under a tilted field", parse(&loaded_beams)),
        ("6-6 with flexures", flexures_66),
        ("coupled leg matrices, off-centre mass", matrix),
        ("beams on a free base", on_a_free_base(beams)),
    ]
}

#[test]
fn every_leg_model_linearises_to_the_equivalent_k_and_c() {
    for (name, model) in models() {
        let hexapod = Hexapod::try_new(&model).unwrap_or_else(|e| panic!("{name}: {e}"));
        let lin = linearize(&hexapod).unwrap();
        let expected = LinearSystem::of_model(&model);
        let relative = |a: &nalgebra::DMatrix<f64>, b: &nalgebra::DMatrix<f64>| {
            max_abs(&(a - b)) / max_abs(b).max(f64::MIN_POSITIVE)
        };
        let k_err = relative(lin.system().stiffness(), expected.stiffness());
        // What the legs add beyond their axial struts, for scale: the check must see it.
        let mut axial = model.clone();
        for leg in &mut axial.legs {
            leg.elastic = LegElastic::AxialOnly;
        }
        let beyond = relative(
            LinearSystem::of_model(&axial).stiffness(),
            expected.stiffness(),
        );
        let c_err = relative(lin.system().damping(), expected.damping());
        eprintln!("{name}: K {k_err:e} (legs beyond axial: {beyond:e}), C {c_err:e}");
        assert!(k_err < 1e-8, "{name}: K relative error {k_err:e}");
        // A modal summary gives the leg's axial stiffness alone (its axial mode).
        assert!(
            beyond > 1e-5 || name == "modal summary",
            "{name}: the legs add only {beyond:e}"
        );
        if !expected.is_undamped() {
            assert!(c_err < 1e-8, "{name}: C relative error {c_err:e}");
        }
        let f = lin.modes().unwrap().frequencies_hz();
        let f0 = expected.modes().unwrap().frequencies_hz();
        for (a, b) in f.iter().zip(f0.iter()) {
            assert!((a - b).abs() <= 1e-8 * b.max(1.0), "{name}: {a} vs {b}");
        }
    }
}

#[test]
fn the_closed_form_assembly_carries_the_leg_elements_as_the_generic_one_does() {
    for (name, model) in models() {
        let hexapod = Hexapod::try_new(&model).unwrap();
        if hexapod.is_free_base() {
            continue;
        }
        let state = off_equilibrium_by(&hexapod, 2e-3);
        let fast = hexapod.assemble(&state).unwrap();
        let generic = hexapod.assemble_generic(&state).unwrap();
        let scale = generic.forces.amax();
        assert!(
            (fast.forces - generic.forces).amax() < 1e-11 * scale,
            "{name}: {} of {scale}",
            (fast.forces - generic.forces).amax()
        );
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(f64::MIN_POSITIVE);
        assert!(rel(fast.potential_j, generic.potential_j) < 1e-11, "{name}");
        assert!(
            rel(fast.dissipation_w, generic.dissipation_w) < 1e-12,
            "{name}"
        );
    }
}

/// Undamped, at a millimetre-scale amplitude (the elements' finite-rotation terms at work), the
/// energy of the legs' elements and struts with the platform's kinetic energy is kept to the
/// integrator's accuracy, on a fixed and on a free base.
#[test]
fn undamped_leg_elements_keep_the_energy_at_large_amplitude() {
    for (name, mut model) in models() {
        model.modal_damping = None;
        for leg in &mut model.legs {
            leg.damping_n_s_per_m = 0.0;
        }
        let impulse = [30.0, -20.0, 40.0, 6.0, -5.0, 4.0];
        let (hexapod, t, _) = run_athena(&model, impulse, 0.03, 200);
        assert!(!hexapod.is_damped());
        let peak = t.displacements.iter().map(|x| x.amax()).fold(0.0, f64::max);
        eprintln!(
            "{name}: peak {peak:e}, energy drift {:e}",
            t.energy_relative_drift
        );
        assert!(peak > 5e-4, "{name}: amplitude {peak:e}");
        assert!(
            t.energy_relative_drift < 1e-7,
            "{name}: drift {:e}",
            t.energy_relative_drift
        );
    }
}
