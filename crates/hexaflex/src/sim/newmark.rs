//! Newmark's average-acceleration method (Newmark, ASCE J. Eng. Mech. 85 (1959); Hughes, *The
//! Finite Element Method*, §9.1), `β = 1/4`, `γ = 1/2`, for `M a + C v + K q = f(t)`:
//!
//! ```text
//! q̃ = q_k + h v_k + (½ - β) h² a_k,        ṽ = v_k + (1 - γ) h a_k            (predictors)
//! (M + γ h C + β h² K) a_{k+1} = f(t_{k+1}) - C ṽ - K q̃
//! q_{k+1} = q̃ + β h² a_{k+1},              v_{k+1} = ṽ + γ h a_{k+1}
//! ```
//!
//! with `a_0 = M⁻¹ (f(0) - C v_0 - K q_0)`. Implicit, unconditionally stable and second-order;
//! on an undamped linear system it is the trapezoidal rule, which keeps the energy
//! `½ vᵀ M v + ½ qᵀ K q` exactly (no amplitude error) and lengthens each period: the discrete
//! frequency is `ω_h = (2/h) atan(ωh/2)`, a relative error of `-(ωh)²/12 + O(h⁴)`.

use nalgebra::{DMatrix, DVector, LU};

use crate::sim::{SimError, Stepper};

/// The average-acceleration parameters.
const BETA: f64 = 0.25;
const GAMMA: f64 = 0.5;

/// Newmark on a linear system, fixed step `h`.
pub(crate) struct Newmark<'a> {
    h: f64,
    c: DMatrix<f64>,
    k: DMatrix<f64>,
    effective: LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    m_lu: LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    acceleration: Option<DVector<f64>>,
    force: Option<&'a dyn Fn(f64) -> DVector<f64>>,
}

impl<'a> Newmark<'a> {
    /// The method for `(M, C, K)`, step `h` (s), force per DOF (`None`: unforced).
    pub(crate) fn try_new(
        m: &DMatrix<f64>,
        c: &DMatrix<f64>,
        k: &DMatrix<f64>,
        h: f64,
        force: Option<&'a dyn Fn(f64) -> DVector<f64>>,
    ) -> Result<Self, SimError> {
        let s = m + c * (GAMMA * h) + k * (BETA * h * h);
        let effective = s.lu();
        if !effective.is_invertible() {
            return Err(SimError::Singular(
                "the Newmark matrix M + h/2 C + h²/4 K is singular",
            ));
        }
        Ok(Self {
            h,
            c: c.clone(),
            k: k.clone(),
            effective,
            m_lu: m.clone().lu(),
            acceleration: None,
            force,
        })
    }

    fn load(&self, t: f64, n: usize) -> DVector<f64> {
        self.force.map_or_else(|| DVector::zeros(n), |f| f(t))
    }
}

impl Stepper for Newmark<'_> {
    fn step(&mut self, t: f64, q: &mut DVector<f64>, v: &mut DVector<f64>) {
        let (h, n) = (self.h, q.len());
        let a = match self.acceleration.take() {
            Some(a) => a,
            None => {
                let rhs = self.load(t, n) - &self.c * &*v - &self.k * &*q;
                self.m_lu.solve(&rhs).unwrap_or_else(|| DVector::zeros(n))
            }
        };
        let q_pred = &*q + &*v * h + &a * ((0.5 - BETA) * h * h);
        let v_pred = &*v + &a * ((1.0 - GAMMA) * h);
        let rhs = self.load(t + h, n) - &self.c * &v_pred - &self.k * &q_pred;
        let a1 = self
            .effective
            .solve(&rhs)
            .unwrap_or_else(|| DVector::zeros(n));
        *q = q_pred + &a1 * (BETA * h * h);
        *v = v_pred + &a1 * (GAMMA * h);
        self.acceleration = Some(a1);
    }
}
