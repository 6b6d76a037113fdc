//! The exact discretisation of `M q̈ + C q̇ + K q = f(t)`: the matrix exponential of the state
//! matrix, with a first-order hold on the force (Van Loan, "Computing integrals involving the
//! matrix exponential", IEEE Trans. Autom. Control 23 (1978); Franklin, Powell and Workman,
//! *Digital Control of Dynamic Systems*, §6.3).
//!
//! # Method
//!
//! With `y = [q; v]`, `ẏ = A y + B f`, `A = [[0, I], [-M⁻¹K, -M⁻¹C]]`, `B = [0; M⁻¹]`, and the
//! force linear over a step, `f(t_k + τh) = f_k + τ (f_{k+1} - f_k)`, the block exponential
//!
//! ```text
//! exp [ hA  hB  0 ]   [ Φ  Γ₀  Γ₁ ]
//!     [ 0   0   I ] = [ 0  I   I  ]        y_{k+1} = Φ y_k + Γ₀ f_k + Γ₁ (f_{k+1} - f_k)
//!     [ 0   0   0 ]   [ 0  0   I  ]
//! ```
//!
//! is exact for any force linear between steps (an impulse's free response, a step, a
//! piecewise-linear history sampled at the steps); a smooth force is interpolated with error
//! `O(h²)`. The exponential is nalgebra's scaling-and-squaring Padé approximant (Higham, SIAM J.
//! Matrix Anal. Appl. 26 (2005)). To keep its blocks of one scale, it is evaluated on the
//! balanced state `[q; v/s]`, `s² = ‖M⁻¹K‖∞` (the highest angular frequency's order), with the
//! force scaled so that `‖hB‖ = ‖hA‖`; the result is scaled back exactly (powers of the
//! scalars).

use nalgebra::{DMatrix, DVector};

use crate::sim::Stepper;

/// One exact step of a linear system.
pub(crate) struct Exact<'a> {
    n: usize,
    phi: DMatrix<f64>,
    /// `(Γ₀, Γ₁)` in unbalanced units, `None` when unforced.
    gamma: Option<(DMatrix<f64>, DMatrix<f64>)>,
    h: f64,
    force: Option<&'a dyn Fn(f64) -> DVector<f64>>,
}

impl<'a> Exact<'a> {
    /// The discretisation of the state matrix `a` (2n x 2n) with input matrix `M⁻¹`, step `h`.
    pub(crate) fn new(
        a: &DMatrix<f64>,
        m_inv: &DMatrix<f64>,
        h: f64,
        force: Option<&'a dyn Fn(f64) -> DVector<f64>>,
    ) -> Self {
        let n = m_inv.nrows();
        let kt_norm = inf_norm(&a.view((n, 0), (n, n)).into_owned());
        let s = if kt_norm > 0.0 { kt_norm.sqrt() } else { 1.0 };
        // Balanced A_z = D A D⁻¹, D = diag(I, I/s).
        let mut az = a.clone();
        az.view_mut((0, n), (n, n)).scale_mut(s);
        az.view_mut((n, 0), (n, n)).scale_mut(1.0 / s);
        let a_norm = inf_norm(&az).max(f64::MIN_POSITIVE);
        let phi_z;
        let gamma = if force.is_some() {
            // B_z = D B = [0; M⁻¹/s], scaled by β so that ‖β B_z‖ = ‖A_z‖.
            let bz = m_inv / s;
            let beta = a_norm / inf_norm(&bz).max(f64::MIN_POSITIVE);
            let size = 2 * n + 2 * n;
            let mut g = DMatrix::zeros(size, size);
            g.view_mut((0, 0), (2 * n, 2 * n)).copy_from(&(&az * h));
            g.view_mut((n, 2 * n), (n, n))
                .copy_from(&(&bz * (h * beta)));
            g.view_mut((2 * n, 3 * n), (n, n))
                .copy_from(&DMatrix::identity(n, n));
            let e = g.exp();
            phi_z = e.view((0, 0), (2 * n, 2 * n)).into_owned();
            let unbalance = |block: DMatrix<f64>| {
                let mut b = block / beta;
                b.view_mut((n, 0), (n, n)).scale_mut(s);
                b
            };
            Some((
                unbalance(e.view((0, 2 * n), (2 * n, n)).into_owned()),
                unbalance(e.view((0, 3 * n), (2 * n, n)).into_owned()),
            ))
        } else {
            phi_z = (&az * h).exp();
            None
        };
        // Φ = D⁻¹ Φ_z D.
        let mut phi = phi_z;
        phi.view_mut((0, n), (2 * n, n)).scale_mut(1.0 / s);
        phi.view_mut((n, 0), (n, 2 * n)).scale_mut(s);
        Self {
            n,
            phi,
            gamma,
            h,
            force,
        }
    }
}

/// `max_i Σ_j |a_ij|`.
fn inf_norm(a: &DMatrix<f64>) -> f64 {
    a.row_iter()
        .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

impl Stepper for Exact<'_> {
    fn step(&mut self, t: f64, q: &mut DVector<f64>, v: &mut DVector<f64>) {
        let n = self.n;
        let mut y = DVector::zeros(2 * n);
        y.rows_mut(0, n).copy_from(q);
        y.rows_mut(n, n).copy_from(v);
        let mut next = &self.phi * &y;
        if let (Some((g0, g1)), Some(f)) = (&self.gamma, self.force) {
            let f0 = f(t);
            let f1 = f(t + self.h);
            next += g0 * &f0 + g1 * (f1 - f0);
        }
        q.copy_from(&next.rows(0, n));
        v.copy_from(&next.rows(n, n));
    }
}
