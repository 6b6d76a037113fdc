//! The free-floating spacecraft against independent models: a point-mass appendage assembled
//! here by hand from its kinetic and strain energy, the two-body closed forms of the z and rz
//! modes, the convergence to the fixed-base frequencies as the main body grows (over three
//! decades, at the rate 1/mass), and the coupling report on a tuned appendage.

use hexaflex::Model;
use hexaflex::inertia::RigidBody;
use hexaflex::math::{Mat3, Vec3, to_dynamic, transport};
use hexaflex::model::Base;
use hexaflex::modes::Modes;
use hexaflex::spacecraft::{CouplingReport, Subsystem};
use hexaflex::system::LinearSystem;
use nalgebra::DMatrix;

const SPACECRAFT: &str = include_str!("../../../../examples/spacecraft.toml");

fn fmt3(v: &Vec3) -> String {
    format!("[{:e}, {:e}, {:e}]", v.x, v.y, v.z)
}

fn fmt33(m: &Mat3) -> String {
    let row = |i: usize| format!("[{:e}, {:e}, {:e}]", m[(i, 0)], m[(i, 1)], m[(i, 2)]);
    format!("[{}, {}, {}]", row(0), row(1), row(2))
}

/// A main body `m0` (mass, inertia about its centre `c0`) carrying a point mass `ma` at `pm` on
/// a spring `ks` along `x`, clamped at `a`: the TOML of the hybrid-coordinate model, whose
/// `[base]` is the whole body with the point mass rigid, and whose appendage has one mode.
struct PointMassCase {
    m0: f64,
    i0: Mat3,
    c0: Vec3,
    ma: f64,
    pm: Vec3,
    ks: f64,
    a: Vec3,
}

impl PointMassCase {
    fn total(&self) -> RigidBody {
        let mass = self.m0 + self.ma;
        let c = (self.c0 * self.m0 + self.pm * self.ma) / mass;
        let steiner =
            |m: f64, r: Vec3| m * (r.norm_squared() * Mat3::identity() - r * r.transpose());
        RigidBody {
            mass_kg: mass,
            inertia_kg_m2: self.i0 + steiner(self.m0, self.c0 - c) + steiner(self.ma, self.pm - c),
            center_of_mass_m: c,
        }
    }

    fn toml(&self) -> String {
        let body = self.total();
        let s = self.ma.sqrt();
        let moment = (self.pm - self.a).cross(&Vec3::x()) * s;
        let f_hz = (self.ks / self.ma).sqrt() / std::f64::consts::TAU;
        let athena = hexaflex::input::ATHENA_TOML;
        format!(
            "{athena}\n[base]\nkind = \"free\"\nmass = {:e}\ninertia = {}\ncenter_of_mass = {}\n\n\
             [[appendages]]\nname = \"spring\"\nattachment_point = {}\nfrequencies_hz = [{:e}]\n\
             participation = [[{:e}], [0.0], [0.0], [{:e}], [{:e}], [{:e}]]\n",
            body.mass_kg,
            fmt33(&body.inertia_kg_m2),
            fmt3(&body.center_of_mass_m),
            fmt3(&self.a),
            f_hz,
            s,
            moment.x,
            moment.y,
            moment.z
        )
    }

    /// The same spacecraft assembled directly: DOFs `[x_P; x_B; s]`, `s` the point mass's
    /// stretch of its spring along `x`. Its velocity is `v_B(pm) + ṡ e_x`, with `v_B(pm)` the
    /// top rows of `T(pm - o) ẋ_B`.
    fn direct(&self, model: &Model) -> (DMatrix<f64>, DMatrix<f64>) {
        let o = model.reference_m;
        let mut m = DMatrix::zeros(13, 13);
        let mut k = DMatrix::zeros(13, 13);
        m.view_mut((0, 0), (6, 6))
            .copy_from(&to_dynamic(&model.mass_matrix()));
        let body0 = RigidBody {
            mass_kg: self.m0,
            inertia_kg_m2: self.i0,
            center_of_mass_m: self.c0,
        };
        let tp = transport(&(self.pm - o));
        // The point mass's velocity: G ẋ_B + e_x ṡ with G = top rows of T.
        let g = DMatrix::from_fn(3, 6, |r, c| tp[(r, c)]);
        let mut jv = DMatrix::zeros(3, 13);
        jv.view_mut((0, 6), (3, 6)).copy_from(&g);
        jv[(0, 12)] = 1.0;
        m += self.ma * jv.transpose() * &jv;
        let mut mb = m.view_mut((6, 6), (6, 6));
        mb += to_dynamic(&body0.mass_matrix_at(&o));
        let kh = to_dynamic(&model.stiffness().matrix);
        k.view_mut((0, 0), (6, 6)).copy_from(&kh);
        k.view_mut((6, 6), (6, 6)).copy_from(&kh);
        k.view_mut((0, 6), (6, 6)).copy_from(&(-&kh));
        k.view_mut((6, 0), (6, 6)).copy_from(&(-&kh));
        k[(12, 12)] = self.ks;
        (m, k)
    }
}

#[test]
fn a_point_mass_appendage_matches_the_directly_assembled_model() {
    let case = PointMassCase {
        m0: 80.0,
        i0: Mat3::new(30.0, 1.0, -2.0, 1.0, 25.0, 0.5, -2.0, 0.5, 40.0),
        c0: Vec3::new(0.1, -0.05, -1.3),
        ma: 4.0,
        pm: Vec3::new(0.3, 1.6, -1.1),
        ks: 4.0 * (std::f64::consts::TAU * 45.0_f64).powi(2),
        a: Vec3::new(0.0, 0.9, -1.2),
    };
    let (model, _) = Model::from_toml_str(&case.toml()).unwrap();
    let sys = LinearSystem::of_model(&model);
    assert_eq!(sys.len(), 13);
    assert_eq!(sys.dofs()[12], "spring_q1");
    let hybrid = sys.modes().unwrap().frequencies_hz();
    let (m, k) = case.direct(&model);
    let direct = Modes::try_new(&k, &m).unwrap().frequencies_hz();
    for j in 0..6 {
        assert_eq!(hybrid[j], 0.0);
    }
    for j in 6..13 {
        let rel = (hybrid[j] - direct[j]).abs() / direct[j];
        assert!(rel < 1e-9, "mode {j}: {} vs {} Hz", hybrid[j], direct[j]);
    }
}

/// The paper's hexapod on a free base whose centre of mass is the reference point, with the
/// given mass and diagonal inertia.
fn on_free_base(mass_kg: f64, inertia: Vec3) -> Model {
    let mut model = Model::athena();
    model.base = Base::Free(RigidBody {
        mass_kg,
        inertia_kg_m2: Mat3::from_diagonal(&inertia),
        center_of_mass_m: Vec3::zeros(),
    });
    model
}

#[test]
fn the_z_and_rz_modes_are_the_two_body_closed_forms() {
    // With both centres of mass at o, z and rz decouple: ω² = k (1/m_P + 1/m_B).
    let (mb, ib) = (37.0, Vec3::new(20.0, 22.0, 31.0));
    let model = on_free_base(mb, ib);
    let f = LinearSystem::of_model(&model)
        .modes()
        .unwrap()
        .frequencies_hz();
    let k = model.stiffness().matrix;
    let two_body =
        |k: f64, a: f64, b: f64| (k * (1.0 / a + 1.0 / b)).sqrt() / std::f64::consts::TAU;
    let fz = two_body(k[(2, 2)], model.platform.mass_kg, mb);
    let frz = two_body(k[(5, 5)], model.platform.inertia_kg_m2[(2, 2)], ib.z);
    for target in [fz, frz] {
        let nearest = f
            .iter()
            .map(|x| (x - target).abs() / target)
            .fold(f64::MAX, f64::min);
        assert!(nearest < 1e-12, "{target} Hz not among {f}");
    }
}

#[test]
fn free_floating_frequencies_tend_to_the_fixed_base_ones_as_one_over_the_mass() {
    let model = Model::athena();
    let fixed = Modes::try_new(
        &to_dynamic(&model.stiffness().matrix),
        &to_dynamic(&model.mass_matrix()),
    )
    .unwrap()
    .frequencies_hz();
    let platform = model.platform;
    let scales = [1e1, 1e2, 1e3, 1e4];
    let errors: Vec<Vec<f64>> = scales
        .iter()
        .map(|&s| {
            let m = on_free_base(s * platform.mass_kg, s * platform.inertia_kg_m2.diagonal());
            let f = LinearSystem::of_model(&m).modes().unwrap().frequencies_hz();
            (0..6).map(|j| f[6 + j] / fixed[j] - 1.0).collect()
        })
        .collect();
    for j in 0..6 {
        for w in errors.windows(2) {
            // The shift is positive (the base recoils) and falls tenfold per decade of mass.
            assert!(w[0][j] > 0.0 && w[1][j] > 0.0);
            let rate = (w[0][j] / w[1][j]).log10();
            assert!((rate - 1.0).abs() < 0.02, "mode {}: rate {rate}", j + 1);
        }
        // At s = 10 the shift is about half the mass ratio (ω ∝ sqrt(1 + 1/s)).
        assert!(
            errors[0][j] > 0.03 && errors[0][j] < 0.06,
            "{}",
            errors[0][j]
        );
        assert!(errors[3][j] < 1e-4);
    }
}

#[test]
fn the_example_spacecraft_has_rigid_hexapod_and_appendage_modes() {
    let (model, warnings) = Model::from_toml_str(SPACECRAFT).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    let report = CouplingReport::try_new(&model).unwrap();
    let count = |s: Subsystem| report.modes.iter().filter(|m| m.subsystem == s).count();
    assert_eq!(report.modes.len(), 12 + 6);
    assert_eq!(count(Subsystem::RigidBody), 6);
    assert_eq!(count(Subsystem::Hexapod), 6);
    assert_eq!(
        count(Subsystem::Appendage(0)) + count(Subsystem::Appendage(1)),
        6
    );
    for m in &report.modes {
        if m.subsystem == Subsystem::RigidBody {
            continue;
        }
        let total: f64 = m.strain_energy_fractions.iter().sum();
        assert!((total - 1.0).abs() < 1e-12);
        let shift = m.relative_shift().unwrap();
        let e = &m.strain_energy_fractions;
        if m.subsystem == Subsystem::Hexapod {
            // Above the fixed-base mode (the main body recoils), by less than the paper's 20%.
            assert!(shift > 0.0 && shift < 0.2, "{m:?}");
            assert!(e[0] > 0.99, "{m:?}");
        } else {
            // Not below the cantilevered mode (free-free), and, the arrays being mirror images,
            // shared evenly by both: a symmetric or an antisymmetric pair (an antisymmetric
            // pair that does not move the main body keeps the cantilevered frequency).
            assert!(shift > -1e-9, "{m:?}");
            assert!((e[1] - e[2]).abs() < 1e-6 && e[0] < 1e-3, "{m:?}");
            assert!(m.interacts);
        }
    }
    let closest = report.closest.unwrap();
    assert!(closest.separation_hz > 100.0);
}

#[test]
fn an_appendage_tuned_to_a_hexapod_mode_interacts_with_it() {
    // A stiff antenna mode at the hexapod's 120 Hz, along x, with a large modal mass.
    let text = format!(
        "{}\n[base]\nkind = \"free\"\nmass = 40.0\ninertia = [[30, 0, 0], [0, 30, 0], [0, 0, 30]]\n\
         center_of_mass = [0.0, 0.0, -1.0]\n\n[[appendages]]\nname = \"antenna\"\n\
         attachment_point = [0.0, 0.0, -1.2]\nfrequencies_hz = [121.0, 900.0]\n\
         participation = [[2.0, 0.0], [0.0, 0.0], [0.0, 1.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]]\n",
        hexaflex::input::ATHENA_TOML
    );
    let (model, _) = Model::from_toml_str(&text).unwrap();
    let report = CouplingReport::try_new(&model).unwrap();
    let interacting: Vec<_> = report.modes.iter().filter(|m| m.interacts).collect();
    assert!(!interacting.is_empty(), "{:#?}", report.modes);
    for m in &interacting {
        assert!((m.frequency_hz - 120.0).abs() < 40.0, "{m:?}");
    }
    // The 900 Hz mode stays the antenna's alone.
    let top = report.modes.last().unwrap();
    assert_eq!(top.subsystem, Subsystem::Appendage(0));
    assert!(!top.interacts);
    assert!(report.closest.unwrap().separation_hz < 40.0);
}

#[test]
fn a_fixed_base_has_no_spacecraft() {
    assert!(CouplingReport::try_new(&Model::athena()).is_err());
}
