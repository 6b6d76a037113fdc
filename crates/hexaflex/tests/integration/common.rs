//! Independent reference computations shared by the tests: the general path (nalgebra) on the
//! parts of one sample.

#![allow(dead_code)]

use hexaflex::fast::{Batch, SampleParameters};
use hexaflex::geometry::Geometry;
use hexaflex::inertia::RigidBody;
use hexaflex::math::{Mat3, Mat6, Vec3, Vec6, to_dynamic};
use hexaflex::modes::Modes;
use hexaflex::stiffness::hexapod_stiffness;
use nalgebra::Rotation3;

/// A cubic hexapod (legs along the edges of a cube, corner up), coordinates rounded.
pub const CUBIC_GEOMETRY: &str = r#"
[geometry]
kind = "points"
base_points = [[0.5774, 0.0, -0.4082], [0.5774, 0.0, -0.4082], [-0.2887, 0.5, -0.4082],
               [-0.2887, 0.5, -0.4082], [-0.2887, -0.5, -0.4082], [-0.2887, -0.5, -0.4082]]
platform_points = [[0.2887, -0.5, 0.4082], [0.2887, 0.5, 0.4082], [0.2887, 0.5, 0.4082],
                   [-0.5774, 0.0, 0.4082], [-0.5774, 0.0, 0.4082], [0.2887, -0.5, 0.4082]]
"#;

/// The assembled platform-frame base points, by full Newton on the platform pose in the base
/// frame (exact exponential map, exact Jacobian, LU).
pub fn assemble_reference(s: &SampleParameters) -> [Vec3; 6] {
    let p: [Vec3; 6] = s.platform_points_m.map(Vec3::from);
    let b: [Vec3; 6] = s.base_points_m.map(Vec3::from);
    let mut rot = Rotation3::identity();
    let mut t = Vec3::zeros();
    for _ in 0..30 {
        let mut jac = Mat6::zeros();
        let mut res = Vec6::zeros();
        for i in 0..6 {
            let rp = rot * p[i];
            let leg = rp + t - b[i];
            let len = leg.norm();
            let u = leg / len;
            res[i] = len - s.leg_lengths_m[i];
            let m = rp.cross(&u);
            for c in 0..3 {
                jac[(i, c)] = u[c];
                jac[(i, 3 + c)] = m[c];
            }
        }
        let step = jac.lu().solve(&(-res)).unwrap();
        t += step.fixed_rows::<3>(0);
        rot = Rotation3::new(step.fixed_rows::<3>(3).into_owned()) * rot;
        if res.amax() < 1e-15 {
            break;
        }
    }
    // The base points seen from the platform: Rᵀ (b - t).
    b.map(|bi| rot.inverse() * (bi - t))
}

/// K and M at the reference point by the general path.
pub fn reference_matrices(s: &SampleParameters, reference: Vec3) -> (Mat6, Mat6) {
    let base = assemble_reference(s);
    let geometry = Geometry::try_from_points(base, s.platform_points_m.map(Vec3::from)).unwrap();
    let k = hexapod_stiffness(&geometry, &s.leg_stiffness_n_per_m, &reference).matrix;
    let [xx, yy, zz, xy, xz, yz] = s.inertia_kg_m2;
    let body = RigidBody {
        mass_kg: s.mass_kg,
        inertia_kg_m2: Mat3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
        center_of_mass_m: Vec3::from(s.center_of_mass_m),
    };
    (k, body.mass_matrix_at(&reference))
}

/// The frequencies (Hz, ascending) of one sample by the general path.
pub fn reference_frequencies(s: &SampleParameters, reference: Vec3) -> [f64; 6] {
    let (k, m) = reference_matrices(s, reference);
    let modes = Modes::try_new(&to_dynamic(&k), &to_dynamic(&m)).unwrap();
    let f = modes.frequencies_hz();
    std::array::from_fn(|j| f[j])
}

/// Lane `l` of a frequencies-only solve (`quick`) against the full solve of the same batch: the
/// same status and frequencies bit for bit, and NaN shapes.
pub fn assert_same_frequencies_without_shapes(
    quick: &Batch,
    full: &Batch,
    l: usize,
    context: &str,
) {
    assert_eq!(quick.status(l), full.status(l), "{context}");
    let (q, f) = (quick.frequencies_hz(l), full.frequencies_hz(l));
    assert_eq!(q.map(f64::to_bits), f.map(f64::to_bits), "{context}");
    let shapes = quick.solution(l).shapes;
    assert!(shapes.iter().flatten().all(|x| x.is_nan()), "{context}");
}
