//! Kinematics and the pose-dependent stiffness, against independent computations: inverse then
//! forward kinematics over random poses (seeded), `K` at the home pose bit for bit, `K` at
//! other poses against the finite-difference Hessian of the legs' strain energy (computed here
//! in the home frame, from the points), the Jacobian against finite differences of the leg
//! lengths, and the limits.

use hexaflex::Model;
use hexaflex::geometry::Geometry;
use hexaflex::kinematics::{ForwardOptions, Pose, forward, inverse, log_rotation};
use hexaflex::leg::{AxialStiffness, LegProperties};
use hexaflex::limits::LimitViolation;
use hexaflex::math::{Mat6, Vec3};
use hexaflex::pose::{PoseAnalysis, PoseError};
use nalgebra::Rotation3;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

/// The paper's hexapod with its points perturbed (a general 6-6 hexapod) and leg stiffnesses
/// either beam (`EA/l`) or direct.
fn hexapod() -> impl Strategy<Value = Model> {
    (
        prop::array::uniform6((
            prop::array::uniform3(-0.05..0.05_f64),
            prop::array::uniform3(-0.05..0.05_f64),
        )),
        prop::array::uniform6(1e6..1e8_f64),
        any::<bool>(),
        prop::array::uniform3(-0.3..0.3_f64),
    )
        .prop_map(|(jitter, k, beam, reference)| {
            let mut model = Model::athena();
            let (mut base, mut platform) = (
                model.geometry.base_points(),
                model.geometry.platform_points(),
            );
            for i in 0..6 {
                base[i] += Vec3::from(jitter[i].0);
                platform[i] += Vec3::from(jitter[i].1);
            }
            model.geometry = Geometry::try_from_points(base, platform).unwrap();
            if !beam {
                model.legs = k.map(|k| {
                    LegProperties::new(AxialStiffness::Direct {
                        stiffness_n_per_m: k,
                    })
                });
            }
            model.reference_m = Vec3::from(reference);
            model
        })
}

/// Poses of the workspace: translations up to 30 mm, rotations up to 3 deg per axis.
fn pose() -> impl Strategy<Value = Pose> {
    (
        prop::array::uniform3(-0.03..0.03_f64),
        prop::array::uniform3(-3f64.to_radians()..3f64.to_radians()),
    )
        .prop_map(|(t, r)| Pose::new(Vec3::from(t), Vec3::from(r)))
}

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x4b49_4e45),
        ..Config::default()
    }
}

/// The strain energy `Σ ½ kᵢ (lᵢ - Lᵢ)²` of the hexapod commanded to `(t, R)` (free lengths
/// `Lᵢ`, stiffnesses `kᵢ`) and then displaced by `[δ; θ]` at the displaced reference point in the
/// displaced platform axes, computed in the home frame from the points.
fn strain_energy(
    model: &Model,
    t: &Vec3,
    r: &Rotation3<f64>,
    free_m: &[f64; 6],
    k: &[f64; 6],
    delta: &Vec3,
    theta: &Vec3,
) -> f64 {
    let o = model.reference_m;
    let extra = Rotation3::new(*theta);
    (0..6)
        .map(|i| {
            let p = model.geometry.platform_points()[i];
            let b = model.geometry.base_points()[i];
            let w = o + t + r * (delta + extra * (p - o));
            0.5 * k[i] * ((w - b).norm() - free_m[i]).powi(2)
        })
        .sum()
}

/// The central-difference Hessian of the strain energy at the commanded pose.
fn fd_hessian(model: &Model, pose: &Pose) -> Mat6 {
    let o = model.reference_m;
    let t = pose.translation_m;
    let r = Rotation3::new(pose.rotation_vector_rad());
    let free: [f64; 6] = std::array::from_fn(|i| {
        let p = model.geometry.platform_points()[i];
        (o + t + r * (p - o) - model.geometry.base_points()[i]).norm()
    });
    let k: [f64; 6] = std::array::from_fn(|i| match model.legs[i].axial {
        AxialStiffness::Direct { stiffness_n_per_m } => stiffness_n_per_m,
        AxialStiffness::Beam {
            youngs_modulus_pa,
            cross_section_m2,
        } => youngs_modulus_pa * cross_section_m2 / free[i],
    });
    let h = 1e-5;
    let u = |x: &[f64; 6]| {
        strain_energy(
            model,
            &t,
            &r,
            &free,
            &k,
            &Vec3::new(x[0], x[1], x[2]),
            &Vec3::new(x[3], x[4], x[5]),
        )
    };
    Mat6::from_fn(|i, j| {
        let at = |si: f64, sj: f64| {
            let mut x = [0.0; 6];
            x[i] += si * h;
            x[j] += sj * h;
            u(&x)
        };
        (at(1.0, 1.0) - at(1.0, -1.0) - at(-1.0, 1.0) + at(-1.0, -1.0)) / (4.0 * h * h)
    })
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn inverse_then_forward_returns_the_pose(model in hexapod(), pose in pose()) {
        let lengths = inverse(&model.geometry, &model.reference_m, &pose).unwrap();
        let s = forward(&model.geometry, &model.reference_m, &lengths, &ForwardOptions::default())
            .unwrap();
        let dt = (s.pose.translation_m - pose.translation_m).amax();
        let dr = log_rotation(&(s.pose.rotation.inverse() * pose.rotation)).amax();
        prop_assert!(dt <= 1e-12, "translation error {dt:e} m");
        prop_assert!(dr <= 1e-12, "rotation error {dr:e} rad");
        prop_assert!(s.iterations <= 10, "{} iterations", s.iterations);
    }

    #[test]
    fn home_pose_stiffness_is_the_core_models_bit_for_bit(model in hexapod()) {
        let a = PoseAnalysis::try_new(&model, &Pose::home()).unwrap();
        prop_assert_eq!(a.stiffness.matrix, model.stiffness().matrix);
    }
}

proptest! {
    #![proptest_config(config(32))]

    #[test]
    fn stiffness_at_a_pose_is_the_hessian_of_the_strain_energy(
        model in hexapod(),
        pose in pose(),
    ) {
        let a = PoseAnalysis::try_new(&model, &pose).unwrap();
        let fd = fd_hessian(&model, &pose);
        let rel = (a.stiffness.matrix - fd).amax() / fd.amax();
        prop_assert!(rel <= 1e-6, "relative difference {rel:e}");
    }

    #[test]
    fn jacobian_is_the_derivative_of_the_leg_lengths(model in hexapod(), pose in pose()) {
        let a = PoseAnalysis::try_new(&model, &pose).unwrap();
        let h = 1e-6;
        for k in 0..6 {
            let mut e = hexaflex::math::Vec6::zeros();
            e[k] = h;
            let plus = inverse(&model.geometry, &model.reference_m, &pose.displaced(&e)).unwrap();
            let minus = inverse(&model.geometry, &model.reference_m, &pose.displaced(&-e)).unwrap();
            for i in 0..6 {
                let fd = (plus[i] - minus[i]) / (2.0 * h);
                prop_assert!((a.jacobian[(i, k)] - fd).abs() < 1e-8, "J[{i},{k}]");
            }
        }
    }
}

#[test]
fn the_stiffness_moves_away_from_home_and_the_hessian_follows() {
    // A pose far enough that K differs from the home K by much more than the tolerance.
    let model = Model::athena();
    let pose = Pose::new(Vec3::new(0.02, -0.01, 0.03), Vec3::new(0.03, -0.02, 0.05));
    let a = PoseAnalysis::try_new(&model, &pose).unwrap();
    let home = model.stiffness().matrix;
    let change = (a.stiffness.matrix - home).amax() / home.amax();
    assert!(change > 1e-3, "{change:e}");
    let fd = fd_hessian(&model, &pose);
    assert!((a.stiffness.matrix - fd).amax() / fd.amax() < 1e-6);
}

#[test]
fn a_pose_beyond_the_stroke_is_unreachable() {
    let (model, _) = Model::from_toml_str(&hexaflex::input::ATHENA_TOML.replace(
        "cross_section = 1e-4",
        "cross_section = 1e-4\nstroke = [-0.005, 0.005]",
    ))
    .unwrap();
    let ok = PoseAnalysis::try_new(
        &model,
        &Pose::new(Vec3::new(0.0, 0.0, 0.004), Vec3::zeros()),
    );
    assert!(ok.is_ok());
    let e = PoseAnalysis::try_new(&model, &Pose::new(Vec3::new(0.0, 0.0, 0.02), Vec3::zeros()))
        .unwrap_err();
    assert!(
        matches!(e, PoseError::Limit(LimitViolation::Stroke { leg: 1, .. })),
        "{e}"
    );
}

#[test]
fn joint_angle_limits_are_checked_at_both_ends() {
    let (model, _) = Model::from_toml_str(&hexaflex::input::ATHENA_TOML.replace(
        "cross_section = 1e-4",
        "cross_section = 1e-4\nmax_platform_joint_angle_deg = 1.0",
    ))
    .unwrap();
    // A pure rotation about z of 2 deg turns the legs in the platform frame.
    let e = PoseAnalysis::try_new(
        &model,
        &Pose::new(Vec3::zeros(), Vec3::new(0.0, 0.0, 2f64.to_radians())),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            PoseError::Limit(LimitViolation::JointAngle {
                end: hexaflex::limits::JointEnd::Platform,
                ..
            })
        ),
        "{e}"
    );
}

#[test]
fn a_singular_configuration_is_reported() {
    // Lowering the platform into the base plane lays every leg flat: nothing holds z, rx, ry.
    let model = Model::athena();
    let (_, d) = *model.geometry.six_three().unwrap();
    let flat = Pose::new(Vec3::new(0.0, 0.0, -d.height_m), Vec3::zeros());
    let e = PoseAnalysis::try_new(&model, &flat).unwrap_err();
    assert!(matches!(e, PoseError::Singular(_)), "{e}");
    assert!(e.to_string().contains("translation along z"), "{e}");
    // Forward kinematics started there cannot take a Newton step.
    let lengths = inverse(&model.geometry, &model.reference_m, &flat).unwrap();
    let mut target = lengths;
    target[0] += 1e-3;
    let options = ForwardOptions {
        start: flat,
        ..ForwardOptions::default()
    };
    let e = forward(&model.geometry, &model.reference_m, &target, &options).unwrap_err();
    assert!(
        matches!(e, hexaflex::kinematics::KinematicsError::Singular { .. }),
        "{e}"
    );
}
