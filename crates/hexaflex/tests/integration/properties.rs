//! Property tests over random valid hexapods (seeded): `K` symmetric positive definite, the
//! frequencies positive and invariant under a change of reference point or of frame.

use hexaflex::geometry::{Geometry, SixThree};
use hexaflex::inertia::RigidBody;
use hexaflex::leg::{AxialStiffness, LegProperties};
use hexaflex::math::{Mat3, Vec3, rotation6};
use hexaflex::model::Base;
use hexaflex::{Analysis, Model};
use nalgebra::{Rotation3, SymmetricEigen};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

/// A random 6-3 hexapod whose points are then perturbed (making it a general 6-6 one), with
/// random leg stiffnesses and a random rigid platform.
fn hexapod() -> impl Strategy<Value = Model> {
    (
        (0.3..2.0_f64, 0.3..2.0_f64, 5.0..100.0_f64, 0.2..1.5_f64),
        prop::array::uniform6((
            prop::array::uniform3(-0.05..0.05_f64),
            prop::array::uniform3(-0.05..0.05_f64),
        )),
        prop::array::uniform6(1e6..1e8_f64),
        (
            1.0..100.0_f64,
            prop::array::uniform3(0.5..5.0_f64),
            prop::array::uniform3(-0.2..0.2_f64),
        ),
        prop::array::uniform3(-0.5..0.5_f64),
    )
        .prop_map(
            |((rp, rb, beta, height), jitter, k, (mass, moments, com), reference)| {
                // Choose the leg length from the height so that the 6-3 layout always exists.
                let s = 2.0 * rb * (beta.to_radians() / 2.0).sin();
                let d = (rb * rb - s * s / 4.0).sqrt() - rp;
                let leg = (height * height + d * d + s * s / 4.0).sqrt();
                let params = SixThree {
                    platform_radius_m: rp,
                    base_radius_m: rb,
                    base_angle_rad: beta.to_radians(),
                    leg_length_m: leg,
                };
                let (mut base, mut platform) = params.try_points().unwrap();
                for i in 0..6 {
                    base[i] += Vec3::from(jitter[i].0) * rb;
                    platform[i] += Vec3::from(jitter[i].1) * rp;
                }
                // Principal moments that satisfy the triangle inequality, in random axes.
                let mut m = moments;
                m.sort_by(f64::total_cmp);
                m[2] = m[2].min(m[0] + m[1]);
                let axes = Rotation3::from_euler_angles(com[0] * 7.0, com[1] * 5.0, com[2] * 3.0);
                let inertia =
                    axes.matrix() * Mat3::from_diagonal(&Vec3::from(m)) * axes.matrix().transpose();
                Model {
                    name: "random".into(),
                    geometry: Geometry::try_from_points(base, platform).unwrap(),
                    legs: k.map(|k| {
                        LegProperties::new(AxialStiffness::Direct {
                            stiffness_n_per_m: k,
                        })
                    }),
                    platform: RigidBody {
                        mass_kg: mass,
                        inertia_kg_m2: inertia,
                        center_of_mass_m: Vec3::from(com),
                    },
                    reference_m: Vec3::from(reference),
                    base: Base::Fixed,
                    ..Model::athena()
                }
            },
        )
}

fn config() -> Config {
    Config {
        cases: 128,
        rng_seed: RngSeed::Fixed(0x4845_5841),
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn stiffness_is_symmetric_positive_definite(model in hexapod()) {
        let k = model.stiffness().matrix;
        let scale = k.abs().max();
        prop_assert!((k - k.transpose()).abs().max() <= 1e-14 * scale);
        let eig = SymmetricEigen::new(k).eigenvalues;
        prop_assert!(eig.min() > 0.0, "eigenvalues {eig}");
    }

    #[test]
    fn frequencies_are_positive_and_independent_of_the_reference_point(model in hexapod(), shift in prop::array::uniform3(-1.0..1.0_f64)) {
        let f0 = Analysis::try_new(&model, 0.01).unwrap().modes.frequencies_hz();
        prop_assert!(f0.min() > 0.0);
        let mut moved = model.clone();
        moved.reference_m += Vec3::from(shift);
        let f1 = Analysis::try_new(&moved, 0.01).unwrap().modes.frequencies_hz();
        for (a, b) in f0.iter().zip(f1.iter()) {
            prop_assert!((a - b).abs() <= 1e-8 * a, "{a} vs {b}");
        }
    }

    #[test]
    fn rotating_everything_rotates_k(model in hexapod(), angles in prop::array::uniform3(-3.0..3.0_f64)) {
        let q = Rotation3::from_euler_angles(angles[0], angles[1], angles[2]);
        let mut rotated = model.clone();
        rotated.geometry = Geometry::try_from_points(
            model.geometry.base_points().map(|p| q * p),
            model.geometry.platform_points().map(|p| q * p),
        ).unwrap();
        rotated.reference_m = q * model.reference_m;
        rotated.platform.center_of_mass_m = q * model.platform.center_of_mass_m;
        rotated.platform.inertia_kg_m2 = q.matrix() * model.platform.inertia_kg_m2 * q.matrix().transpose();
        let q6 = rotation6(&q);
        let expected = q6 * model.stiffness().matrix * q6.transpose();
        let got = rotated.stiffness().matrix;
        prop_assert!((got - expected).abs().max() <= 1e-9 * expected.abs().max());
        let f0 = Analysis::try_new(&model, 0.01).unwrap().modes.frequencies_hz();
        let f1 = Analysis::try_new(&rotated, 0.01).unwrap().modes.frequencies_hz();
        for (a, b) in f0.iter().zip(f1.iter()) {
            prop_assert!((a - b).abs() <= 1e-8 * a, "{a} vs {b}");
        }
    }
}
