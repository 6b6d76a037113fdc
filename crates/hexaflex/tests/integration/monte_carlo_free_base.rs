//! Monte Carlo on a free base: the whole model's flexible frequencies (platform, base,
//! appendages), those of `analyze`, under the hexapod's tolerances. Checked against the
//! nominal whole model, against an as-built model file re-validated and re-solved from a
//! sample's parameters (its assembly solved here independently), and for determinism.

use crate::common;
use hexaflex::Model;
use hexaflex::fast::SampleParameters;
use hexaflex::math::{Mat3, Vec3};
use hexaflex::model::{Distribution, Tolerances};
use hexaflex::system::LinearSystem;
use hexaflex::uncertainty::{
    DEFAULT_MAX_TABLE_SAMPLES, DEFAULT_PERCENTILES, MonteCarlo, RunOptions, Summary,
};
use nalgebra::{Rotation3, SMatrix, SVector};

/// The spacecraft example: the paper's hexapod (beam legs) on a free main body with two solar
/// arrays.
fn spacecraft_text() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/spacecraft.toml"
    ))
    .unwrap()
}

/// A cubic hexapod (axial legs) on a free base, no appendage.
fn cubic_free() -> String {
    format!(
        "{}{}",
        common::CUBIC_GEOMETRY,
        r#"[legs]
kind = "axial"
stiffness = 2.0e7
[platform]
mass = 12.0
inertia = [[1.5, 0.1, 0], [0.1, 1.7, 0], [0, 0, 2.4]]
center_of_mass = [0.02, -0.01, 0.15]
[base]
kind = "free"
mass = 400.0
inertia = [[60, 0, 0], [0, 60, 0], [0, 0, 90]]
center_of_mass = [0.0, 0.0, -1.2]
"#
    )
}

/// The spacecraft with axial legs (their as-built stiffness is then a file key,
/// `legs.per_leg`): everything from `[platform]` on is the example's.
fn spacecraft_axial_text() -> String {
    let text = spacecraft_text();
    let legs = text.find("[legs]").unwrap();
    let platform = text.find("[platform]").unwrap();
    format!(
        "{}[legs]\nkind = \"axial\"\nstiffness = 1.0e7\n\n{}",
        &text[..legs],
        &text[platform..]
    )
}

fn model(text: &str) -> Model {
    Model::from_toml_str(text).unwrap().0
}

/// The whole model's flexible frequencies, as `analyze` gives them.
fn whole_flexible_hz(model: &Model) -> Vec<f64> {
    let modes = LinearSystem::of_model(model).modes().unwrap();
    modes.flexible().frequencies_hz().iter().copied().collect()
}

fn deviation(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "{a:?} vs {b:?}");
    a.iter()
        .zip(b)
        .map(|(x, y)| (x / y - 1.0).abs())
        .fold(0.0, f64::max)
}

/// The tolerances of `examples/athena.toml`.
fn tolerances() -> Tolerances {
    Tolerances::from_values([0.02, 1e-4, 1e-4, 0.01, 0.002, 1e-3], Distribution::Normal)
}

fn run(mc: &MonteCarlo, samples: u64, threads: usize, table: usize) -> Summary {
    let options = RunOptions {
        samples,
        threads: Some(threads),
        percentiles: DEFAULT_PERCENTILES.to_vec(),
        keep_samples: false,
        keep_frequencies: true,
        max_table_samples: table,
    };
    mc.run(&options, &|_| {}, &mut |_| Ok(())).unwrap()
}

#[test]
fn without_tolerances_every_sample_is_the_whole_models_flexible_modes() {
    let zero = Tolerances::from_values([0.0; 6], Distribution::Normal);
    for (name, text) in [
        ("spacecraft", spacecraft_text()),
        ("cubic free base", cubic_free()),
    ] {
        let model = model(&text);
        let want = whole_flexible_hz(&model);
        let mc = MonteCarlo::try_new(&model, zero, 3).unwrap();
        assert!(mc.is_general() && mc.fast_model().is_none(), "{name}");
        assert_eq!(mc.modes(), want.len(), "{name}");
        let dev = deviation(mc.nominal_frequencies_hz(), &want);
        assert!(dev < 1e-10, "{name}: nominal differs by {dev:e}");
        let summary = run(&mc, 100, 2, DEFAULT_MAX_TABLE_SAMPLES);
        assert_eq!(summary.failed_samples, 0, "{name}");
        assert_eq!(summary.frequencies.len(), want.len(), "{name}");
        let columns = summary.frequency_samples_hz.as_ref().unwrap();
        for i in 0..100 {
            let f: Vec<f64> = columns.iter().map(|c| c[i]).collect();
            let dev = deviation(&f, &want);
            assert!(dev < 1e-10, "{name}: sample {i} differs by {dev:e}");
        }
        // The worst sample's shapes: one per mode over the whole model's DOFs.
        let worst = summary.worst.as_ref().unwrap();
        let dofs = LinearSystem::of_model(&model).dofs().to_vec();
        assert_eq!(summary.dofs, dofs, "{name}");
        assert_eq!(worst.result.shapes.len(), want.len(), "{name}");
        assert!(worst.result.shapes.iter().all(|s| s.len() == dofs.len()));
    }
    assert!(mc_modes(&spacecraft_text()) > 6);
    assert_eq!(mc_modes(&cubic_free()), 6);
}

fn mc_modes(text: &str) -> usize {
    MonteCarlo::try_new(&model(text), tolerances(), 0)
        .unwrap()
        .modes()
}

/// The base's placement `b ↦ R b + s` in `{P}` where every as-built leg spans its points,
/// solved here by Newton's method with a central-difference Jacobian (independent of the
/// library's kinematics).
fn assemble(p: &SampleParameters) -> (Mat3, Vec3) {
    let residual = |x: &SVector<f64, 6>| -> SVector<f64, 6> {
        let r = Rotation3::new(Vec3::new(x[3], x[4], x[5]));
        let s = Vec3::new(x[0], x[1], x[2]);
        SVector::from_fn(|i, _| {
            let b = r * Vec3::from(p.base_points_m[i]) + s;
            (Vec3::from(p.platform_points_m[i]) - b).norm() - p.leg_lengths_m[i]
        })
    };
    let mut x = SVector::<f64, 6>::zeros();
    for _ in 0..30 {
        let r0 = residual(&x);
        if r0.amax() < 1e-15 {
            break;
        }
        let h = 1e-6;
        let j = SMatrix::<f64, 6, 6>::from_fn(|i, k| {
            let mut e = SVector::<f64, 6>::zeros();
            e[k] = h;
            (residual(&(x + e))[i] - residual(&(x - e))[i]) / (2.0 * h)
        });
        x -= j.lu().solve(&r0).unwrap();
    }
    assert!(residual(&x).amax() < 1e-13, "no assembly");
    let r = Rotation3::new(Vec3::new(x[3], x[4], x[5]));
    (*r.matrix(), Vec3::new(x[0], x[1], x[2]))
}

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", items.join(", "))
}

/// The as-built model file of a sample of an axial-leg model whose file is `text` (its
/// `[geometry]`, `[legs]` and `[platform]` first, in that order): written in the base's frame,
/// where the base and appendages keep their places; the platform's points, centre of mass and
/// inertia moved by the inverse of the base's placement; each leg's stiffness its sample's.
fn as_built_text(text: &str, p: &SampleParameters) -> String {
    let (r, s) = assemble(p);
    let back = |v: Vec3| r.transpose() * (v - s);
    let points = |v: Vec<Vec3>| {
        let rows: Vec<String> = v.iter().map(|x| list(x.as_slice())).collect();
        format!("[{}]", rows.join(", "))
    };
    let base = points(p.base_points_m.iter().map(|&b| Vec3::from(b)).collect());
    let platform = points(
        p.platform_points_m
            .iter()
            .map(|&x| back(Vec3::from(x)))
            .collect(),
    );
    let [xx, yy, zz, xy, xz, yz] = p.inertia_kg_m2;
    let inertia = r.transpose() * Mat3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz) * r;
    let inertia = (inertia + inertia.transpose()) * 0.5;
    let rows: Vec<String> = (0..3)
        .map(|i| list(&[inertia[(i, 0)], inertia[(i, 1)], inertia[(i, 2)]]))
        .collect();
    let com = back(Vec3::from(p.center_of_mass_m));
    let per_leg: Vec<String> = p
        .leg_stiffness_n_per_m
        .iter()
        .map(|k| format!("{{stiffness = {k:?}}}"))
        .collect();
    let rest = text.find("[platform]").unwrap();
    let after_platform = text[rest + 1..]
        .find("\n[")
        .map_or(text.len(), |i| rest + 1 + i + 1);
    format!(
        "[geometry]\nkind = \"points\"\nbase_points = {base}\nplatform_points = {platform}\n\
         [legs]\nkind = \"axial\"\nstiffness = 1.0\nper_leg = [{}]\n\
         [platform]\nmass = {:?}\ninertia = [{}]\ncenter_of_mass = {}\n{}",
        per_leg.join(", "),
        p.mass_kg,
        rows.join(", "),
        list(com.as_slice()),
        &text[after_platform..]
    )
}

#[test]
fn a_sample_is_its_as_built_model_file_re_solved() {
    for (name, text) in [
        ("spacecraft, axial legs", spacecraft_axial_text()),
        ("cubic free base", cubic_free()),
    ] {
        let nominal = model(&text);
        let mc = MonteCarlo::try_new(&nominal, tolerances(), 17).unwrap();
        let f0 = whole_flexible_hz(&nominal);
        let mut checked = 0;
        for i in 0..6 {
            let (parameters, result) = mc.sample(i);
            let Ok(modes) = result else { continue };
            let file = as_built_text(&text, &parameters);
            let as_built = Model::from_toml_str(&file)
                .unwrap_or_else(|e| panic!("{name}: sample {i}: {e}\n{file}"))
                .0;
            let want = whole_flexible_hz(&as_built);
            let dev = deviation(&modes.frequencies_hz, &want);
            assert!(dev < 1e-9, "{name}: sample {i} differs by {dev:e}");
            // The tolerances move the frequencies far beyond the agreement asked for.
            assert!(deviation(&modes.frequencies_hz, &f0) > 1e-6, "{name}");
            checked += 1;
        }
        assert!(checked >= 5, "{name}: {checked} samples");
    }
}

#[test]
fn a_free_base_run_is_the_same_on_one_thread_and_on_two_and_when_streamed() {
    let model = model(&spacecraft_text());
    // The beam legs' bending terms toleranced too.
    let t = tolerances().with_leg_terms([0.05, 0.0, 0.0, 0.0]);
    let mc = MonteCarlo::try_new(&model, t, 2026).unwrap();
    let one = run(&mc, 3000, 1, DEFAULT_MAX_TABLE_SAMPLES);
    let mut two = run(&mc, 3000, 2, DEFAULT_MAX_TABLE_SAMPLES);
    assert_eq!(one.failed_samples, 0);
    assert!(one.frequencies.iter().all(|f| f.std_hz > 0.0));
    two.threads = one.threads;
    assert_eq!(one, two);
    // Beyond the table: three passes, the same statistics bit for bit.
    let mut streamed = run(&mc, 3000, 2, 1000);
    streamed.threads = one.threads;
    assert!(streamed.frequency_samples_hz.is_none());
    streamed.frequency_samples_hz = one.frequency_samples_hz.clone();
    assert_eq!(one, streamed);
}
