//! The classical fourth-order Runge-Kutta method (Hairer, Nørsett and Wanner, *Solving Ordinary
//! Differential Equations I*, §II.1, Table 1.2) on the first-order form of
//! `M q̈ + C q̇ + K q = f(t)`:
//!
//! ```text
//! y = [q; v],   ẏ = F(t, y) = [v; M⁻¹ (f(t) - C v - K q)]
//! k₁ = F(t, y),  k₂ = F(t + h/2, y + h/2 k₁),  k₃ = F(t + h/2, y + h/2 k₂),  k₄ = F(t + h, y + h k₃)
//! y ← y + h/6 (k₁ + 2 k₂ + 2 k₃ + k₄)
//! ```
//!
//! On a linear system one step multiplies each eigen-component `e^{λt}` by the stability
//! function `R(λh) = 1 + z + z²/2 + z³/6 + z⁴/24` ([`crate::sim::rk4_amplification`]). For an
//! undamped mode (`z = iθ`, `θ = ωh`) this is a frequency error `arg R(iθ)/θ - 1 = -θ⁴/120 +
//! O(θ⁶)` (order 4) and an amplitude loss `1 - |R(iθ)| = θ⁶/144 + O(θ⁸)` per step (order 5 over
//! a fixed span); the energy decays by `|R(iθ)|²` per step. Stable while `θ ≤ 2√2`.

use nalgebra::{DMatrix, DVector};

use crate::sim::Stepper;

/// RK4 on a linear system, fixed step `h`.
pub(crate) struct Rk4<'a> {
    h: f64,
    /// `M⁻¹ K`.
    kt: DMatrix<f64>,
    /// `M⁻¹ C`, or `None` when `C = 0`.
    ct: Option<DMatrix<f64>>,
    m_inv: DMatrix<f64>,
    force: Option<&'a dyn Fn(f64) -> DVector<f64>>,
}

impl<'a> Rk4<'a> {
    /// The method for `(M⁻¹, K, C)`, step `h` (s), force per DOF (`None`: unforced).
    pub(crate) fn new(
        m_inv: DMatrix<f64>,
        k: &DMatrix<f64>,
        c: &DMatrix<f64>,
        h: f64,
        force: Option<&'a dyn Fn(f64) -> DVector<f64>>,
    ) -> Self {
        let kt = &m_inv * k;
        let ct = c.iter().any(|&x| x != 0.0).then(|| &m_inv * c);
        Self {
            h,
            kt,
            ct,
            m_inv,
            force,
        }
    }

    /// `v̇ = M⁻¹ (f(t) - C v - K q)`.
    fn acceleration(&self, t: f64, q: &DVector<f64>, v: &DVector<f64>) -> DVector<f64> {
        let mut a = -(&self.kt * q);
        if let Some(ct) = &self.ct {
            a -= ct * v;
        }
        if let Some(f) = self.force {
            a += &self.m_inv * f(t);
        }
        a
    }
}

impl Stepper for Rk4<'_> {
    fn step(&mut self, t: f64, q: &mut DVector<f64>, v: &mut DVector<f64>) {
        let h = self.h;
        let half = 0.5 * h;
        let k1q = v.clone();
        let k1v = self.acceleration(t, q, v);
        let q2 = &*q + &k1q * half;
        let v2 = &*v + &k1v * half;
        let k2v = self.acceleration(t + half, &q2, &v2);
        let k2q = v2;
        let q3 = &*q + &k2q * half;
        let v3 = &*v + &k2v * half;
        let k3v = self.acceleration(t + half, &q3, &v3);
        let k3q = v3;
        let q4 = &*q + &k3q * h;
        let v4 = &*v + &k3v * h;
        let k4v = self.acceleration(t + h, &q4, &v4);
        let k4q = v4;
        let sixth = h / 6.0;
        *q += (k1q + (k2q + k3q) * 2.0 + k4q) * sixth;
        *v += (k1v + (k2v + k3v) * 2.0 + k4v) * sixth;
    }
}
