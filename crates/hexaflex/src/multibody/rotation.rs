//! Rotations on SO(3): the exponential map, its inverse, and the inverse of its left-trivialised
//! differential, as the Lie-group integrator needs them.
//!
//! # Conventions
//!
//! A rotation `R` maps body coordinates to world coordinates; it is stored as a unit quaternion
//! (nalgebra's `UnitQuaternion`) and renormalised after every update, so `RᵀR = I` holds to
//! round-off however long the run. Angular velocities `ω` are in world axes ("spatial"):
//! `Ṙ = [ω]× R`.
//!
//! ```text
//! exp(θ)   = I + sin|θ|/|θ| [θ]× + (1 - cos|θ|)/|θ|² [θ]×²                   (Rodrigues)
//! d/dt exp(Θ(t)) = [J(Θ) Θ̇]× exp(Θ)                 J: the left Jacobian of SO(3)
//! J(θ)⁻¹ ω = ω - ½ θ × ω + (1/|θ|²) (1 - (|θ|/2) cot(|θ|/2)) θ × (θ × ω)
//! ```
//!
//! So a rotation written `R(t) = exp(Θ(t)) R₀` follows `Ṙ = [ω]× R` when `Θ̇ = J(Θ)⁻¹ ω`, which is
//! the equation Runge-Kutta-Munthe-Kaas methods integrate in the Lie algebra (Munthe-Kaas,
//! "High order Runge-Kutta methods on manifolds", Appl. Numer. Math. 29, 1999; Iserles,
//! Munthe-Kaas, Nørsett and Zanna, "Lie-group methods", Acta Numerica 2000, §3-4).

use nalgebra::UnitQuaternion;

use crate::math::Vec3;

/// Below this angle (rad) the closed forms are replaced by their Taylor series: at `1e-4` the
/// series' first neglected term is below `1e-17` relative, and the closed form's cancellation
/// error would be near `1e-8`.
const SMALL_ANGLE_RAD: f64 = 1e-4;

/// `exp(θ)`: the rotation by the angle `|θ|` about the axis `θ/|θ|` (rad).
pub fn exp(theta: &Vec3) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(*theta)
}

/// `log(R)`: the rotation vector `θ` with `exp(θ) = R`, `|θ| ≤ π` (rad).
pub fn log(rotation: &UnitQuaternion<f64>) -> Vec3 {
    rotation.scaled_axis()
}

/// `J(θ)⁻¹ ω`: the rate `Θ̇` of the exponential coordinates of `R = exp(Θ) R₀` for the world
/// angular velocity `ω` (see the module doc).
pub fn dexp_inv(theta: &Vec3, omega: &Vec3) -> Vec3 {
    let angle = theta.norm();
    // c(θ) = (1 - (θ/2) cot(θ/2)) / θ² = 1/12 + θ²/720 + θ⁴/30240 + ...
    let c = if angle < SMALL_ANGLE_RAD {
        1.0 / 12.0 + angle * angle / 720.0
    } else {
        let half = 0.5 * angle;
        (1.0 - half * half.cos() / half.sin()) / (angle * angle)
    };
    let t_cross_w = theta.cross(omega);
    omega - 0.5 * t_cross_w + c * theta.cross(&t_cross_w)
}

/// Restores `|q| = 1` exactly (to round-off) after an update.
pub fn renormalized(rotation: UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    let mut q = rotation;
    q.renormalize();
    q
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn log_inverts_exp() {
        for theta in [
            Vec3::new(0.3, -1.2, 0.7),
            Vec3::new(1e-9, 2e-9, -1e-9),
            Vec3::new(0.0, 0.0, 3.0),
        ] {
            assert_relative_eq!(log(&exp(&theta)), theta, epsilon = 1e-14);
        }
    }

    /// `dexp_inv` against a finite difference of `log(exp(hω) exp(Θ))`: `Θ(h) = Θ + h J⁻¹ω`.
    #[test]
    fn dexp_inv_is_the_rate_of_the_exponential_coordinates() {
        for theta in [
            Vec3::new(0.4, -0.9, 0.3),
            Vec3::new(2e-5, -1e-5, 3e-5),
            Vec3::new(0.0, 2.5, 0.1),
        ] {
            let omega = Vec3::new(0.7, 0.2, -1.1);
            let h = 1e-6;
            let plus = log(&(exp(&(h * omega)) * exp(&theta)));
            let minus = log(&(exp(&(-h * omega)) * exp(&theta)));
            let fd = (plus - minus) / (2.0 * h);
            assert_relative_eq!(dexp_inv(&theta, &omega), fd, epsilon = 1e-8);
        }
    }

    #[test]
    fn renormalisation_restores_a_unit_quaternion() {
        let q = exp(&Vec3::new(0.1, 0.2, 0.3));
        let drifted = UnitQuaternion::new_unchecked(q.into_inner() * (1.0 + 1e-9));
        assert_relative_eq!(renormalized(drifted).norm(), 1.0, epsilon = 1e-15);
    }
}
