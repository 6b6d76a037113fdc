//! Small fixed-size linear algebra: type aliases, the skew matrix, the 6x6 frame
//! rotation and the twist transport matrix.
//!
//! # Conventions
//!
//! * A *twist* (small displacement) of a rigid body at a point `p` is the 6-vector
//!   `x_p = [δ; θ]`: the translation `δ` of the material point at `p` (m) followed by the
//!   small rotation vector `θ` (rad). The DOF order is `[x, y, z, rx, ry, rz]`.
//! * A *wrench* at `p` is `w_p = [f; τ]`: the force (N) and the moment about `p` (N m). It is
//!   work-conjugate to the twist at the same point: the work is `w_p · x_p`.
//! * Transport (the corrected form of the paper's Eq. 23, see `PAPER-NOTES.md` item 3). The
//!   material point at `h` moves by `δ_h = δ_p + θ × r_ph`, so
//!
//!   ```text
//!   x_h = T(r_ph) x_p,     T(r) = [ I  -[r]× ]
//!                                 [ 0    I   ]
//!   ```
//!
//!   with `r_ph` the vector from `p` to `h`. A stiffness or mass matrix known at `h`
//!   (`w_h = K_h x_h`) is seen at `p` as `K_p = T(r_ph)ᵀ K_h T(r_ph)`: the congruence keeps it
//!   symmetric and leaves the generalised eigenvalues of a `(K, M)` pair unchanged.
//! * Frame rotation: a matrix `K_L` expressed in frame `L` is `K_P = R₆ K_L R₆ᵀ` in frame `P`,
//!   where `R₆ = diag(R, R)` and `R` maps `L` coordinates to `P` coordinates (the paper's
//!   Eq. 25).

use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};

/// A 3-vector (position in m, force in N, ...).
pub type Vec3 = Vector3<f64>;
/// A 3x3 matrix.
pub type Mat3 = Matrix3<f64>;
/// A 6-vector: a twist `[δ; θ]` or a wrench `[f; τ]`.
pub type Vec6 = Vector6<f64>;
/// A 6x6 matrix: a Cartesian stiffness, damping or mass matrix.
pub type Mat6 = Matrix6<f64>;

/// The skew-symmetric matrix `[r]×` with `[r]× v = r × v`.
pub fn skew(r: &Vec3) -> Mat3 {
    Mat3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// The twist transport matrix `T(r) = [[I, -[r]×], [0, I]]`, mapping a twist at `p` to the
/// twist of the same body at `h = p + r`.
pub fn transport(r: &Vec3) -> Mat6 {
    let mut t = Mat6::identity();
    t.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(r)));
    t
}

/// Expresses at `p` a symmetric 6x6 matrix known at `h = p + r_ph`: `T(r_ph)ᵀ A_h T(r_ph)`.
pub fn transport_matrix(a_h: &Mat6, r_ph: &Vec3) -> Mat6 {
    let t = transport(r_ph);
    t.transpose() * a_h * t
}

/// The block-diagonal `diag(R, R)` that rotates twists and wrenches.
pub fn rotation6(r: &Rotation3<f64>) -> Mat6 {
    let mut out = Mat6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(r.matrix());
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(r.matrix());
    out
}

/// Rotates a 6x6 matrix from frame `L` into frame `P`: `R₆ A_L R₆ᵀ` (Eq. 25).
pub fn rotate_matrix(a_l: &Mat6, r_pl: &Rotation3<f64>) -> Mat6 {
    let r6 = rotation6(r_pl);
    r6 * a_l * r6.transpose()
}

/// Largest absolute entry of a matrix (0 for an empty one).
pub fn max_abs<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> f64 {
    m.iter().fold(0.0_f64, |acc, v| acc.max(v.abs()))
}

/// Relative asymmetry `max|A - Aᵀ| / max|A|` (0 for the zero matrix).
pub fn relative_asymmetry(a: &nalgebra::DMatrix<f64>) -> f64 {
    let scale = max_abs(a);
    if scale == 0.0 {
        return 0.0;
    }
    max_abs(&(a - a.transpose())) / scale
}

/// The symmetric 3x3 of its six entries `[xx, yy, zz, xy, xz, yz]` (an inertia tensor's).
pub fn symmetric3(v: &[f64; 6]) -> Mat3 {
    Mat3::new(v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2])
}

/// A 6x6 matrix as a dynamically sized one.
pub fn to_dynamic(m: &Mat6) -> nalgebra::DMatrix<f64> {
    nalgebra::DMatrix::from_fn(6, 6, |i, j| m[(i, j)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn skew_is_the_cross_product() {
        let r = Vec3::new(0.3, -1.2, 2.5);
        let v = Vec3::new(-0.7, 0.4, 1.1);
        assert_relative_eq!(skew(&r) * v, r.cross(&v), epsilon = 1e-15);
    }

    #[test]
    fn transport_moves_the_material_point() {
        // A pure rotation θ about p moves the point h = p + r by θ × r.
        let r = Vec3::new(0.5, 0.2, -0.1);
        let theta = Vec3::new(1e-3, -2e-3, 0.5e-3);
        let x_p = Vec6::new(0.0, 0.0, 0.0, theta.x, theta.y, theta.z);
        let x_h = transport(&r) * x_p;
        assert_relative_eq!(
            x_h.fixed_rows::<3>(0).into_owned(),
            theta.cross(&r),
            epsilon = 1e-15
        );
        assert_relative_eq!(x_h.fixed_rows::<3>(3).into_owned(), theta, epsilon = 1e-15);
    }

    #[test]
    fn transports_compose() {
        let a = Vec3::new(0.1, 0.2, 0.3);
        let b = Vec3::new(-0.4, 0.5, 0.05);
        assert_relative_eq!(
            transport(&a) * transport(&b),
            transport(&(a + b)),
            epsilon = 1e-15
        );
    }
}
