//! Dense square matrices (row-major `Vec<f64>`) and the matrix exponential by scaling and
//! squaring of the degree-13 Padé approximant (N. J. Higham, "The scaling and squaring method
//! for the matrix exponential revisited", SIAM J. Matrix Anal. Appl. 26(4), 2005, Algorithm
//! 2.3 with its `θ₁₃ = 5.37`): `exp(A) = r₁₃(A / 2ˢ)^(2ˢ)`, `s` the least with
//! `‖A‖₁ / 2ˢ ≤ θ₁₃`, `r₁₃ = (V - U)⁻¹ (V + U)` solved by LU with partial pivoting (Golub and
//! Van Loan, §3.4). Accurate to a few units of round-off times the condition of the problem.

/// `a · b` for `n x n` row-major matrices.
pub fn mul(a: &[f64], b: &[f64], n: usize) -> Vec<f64> {
    let mut c = vec![0.0; n * n];
    for i in 0..n {
        for k in 0..n {
            let aik = a[i * n + k];
            if aik == 0.0 {
                continue;
            }
            for j in 0..n {
                c[i * n + j] += aik * b[k * n + j];
            }
        }
    }
    c
}

/// The 1-norm (largest absolute column sum).
fn norm1(a: &[f64], n: usize) -> f64 {
    (0..n)
        .map(|j| (0..n).map(|i| a[i * n + j].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Solves `a x = b` for `n x n` `a` and `n x n` `b`, by LU with partial pivoting; `None` when
/// `a` is singular.
fn solve(mut a: Vec<f64>, mut b: Vec<f64>, n: usize) -> Option<Vec<f64>> {
    for k in 0..n {
        let p = (k..n).max_by(|&i, &j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs()))?;
        if a[p * n + k] == 0.0 {
            return None;
        }
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
                b.swap(k * n + j, p * n + j);
            }
        }
        for i in k + 1..n {
            let f = a[i * n + k] / a[k * n + k];
            if f == 0.0 {
                continue;
            }
            for j in k..n {
                a[i * n + j] -= f * a[k * n + j];
            }
            for j in 0..n {
                b[i * n + j] -= f * b[k * n + j];
            }
        }
    }
    for k in (0..n).rev() {
        for j in 0..n {
            let mut v = b[k * n + j];
            for i in k + 1..n {
                v -= a[k * n + i] * b[i * n + j];
            }
            b[k * n + j] = v / a[k * n + k];
        }
    }
    Some(b)
}

/// Padé coefficients `b₀ … b₁₃` of degree 13.
const B: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];

/// `θ₁₃`: the largest `‖A‖₁` for which `r₁₃(A)` is accurate to round-off.
const THETA_13: f64 = 5.371920351148152;

/// `exp(a)` for an `n x n` row-major `a`; `None` when `a` has a non-finite entry.
pub fn expm(a: &[f64], n: usize) -> Option<Vec<f64>> {
    if a.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let norm = norm1(a, n);
    let s = if norm > THETA_13 {
        (norm / THETA_13).log2().ceil() as i32
    } else {
        0
    };
    let scale = 0.5f64.powi(s);
    let a1: Vec<f64> = a.iter().map(|v| v * scale).collect();
    let a2 = mul(&a1, &a1, n);
    let a4 = mul(&a2, &a2, n);
    let a6 = mul(&a4, &a2, n);
    let eye = |c: f64| -> Vec<f64> {
        let mut m = vec![0.0; n * n];
        for i in 0..n {
            m[i * n + i] = c;
        }
        m
    };
    let comb = |c6: f64, c4: f64, c2: f64, id: Vec<f64>| -> Vec<f64> {
        id.iter()
            .enumerate()
            .map(|(k, v)| v + c6 * a6[k] + c4 * a4[k] + c2 * a2[k])
            .collect()
    };
    let inner_u = mul(&a6, &comb(B[13], B[11], B[9], eye(0.0)), n);
    let u_sum: Vec<f64> = comb(B[7], B[5], B[3], eye(B[1]))
        .iter()
        .zip(&inner_u)
        .map(|(x, y)| x + y)
        .collect();
    let u = mul(&a1, &u_sum, n);
    let inner_v = mul(&a6, &comb(B[12], B[10], B[8], eye(0.0)), n);
    let v: Vec<f64> = comb(B[6], B[4], B[2], eye(B[0]))
        .iter()
        .zip(&inner_v)
        .map(|(x, y)| x + y)
        .collect();
    let p: Vec<f64> = v.iter().zip(&u).map(|(v, u)| v + u).collect();
    let q: Vec<f64> = v.iter().zip(&u).map(|(v, u)| v - u).collect();
    let mut r = solve(q, p, n)?;
    for _ in 0..s {
        r = mul(&r, &r, n);
    }
    Some(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn a_rotation_generator_exponentiates_to_a_rotation() {
        for &(w, t) in &[
            (1.0, 0.3),
            (2.0 * std::f64::consts::PI * 120.0, 0.0123),
            (1e4, 1.0),
        ] {
            let e = expm(&[0.0, w * t, -w * t, 0.0], 2).unwrap();
            let (s, c) = (w * t).sin_cos();
            let err = (e[0] - c)
                .abs()
                .max((e[1] - s).abs())
                .max((e[2] + s).abs())
                .max((e[3] - c).abs());
            assert!(err < 1e-11 * (w * t).max(1.0), "{w} {t}: {err:e}");
        }
    }

    #[test]
    fn it_agrees_with_nalgebra_on_a_damped_oscillator_chain() {
        // Three masses in a chain with damping, as a first-order system, at several scales.
        let n = 6;
        let k = [[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]];
        for &(scale, t) in &[(1.0f64, 0.5), (1e6, 1e-3), (4e4, 0.01)] {
            let mut a = vec![0.0; n * n];
            for i in 0..3 {
                a[i * n + 3 + i] = 1.0;
                for j in 0..3 {
                    a[(3 + i) * n + j] = -scale * k[i][j] * t;
                    a[(3 + i) * n + 3 + j] = -1e-3 * scale.sqrt() * k[i][j] * t;
                }
                a[i * n + 3 + i] = t;
            }
            let ours = expm(&a, n).unwrap();
            let theirs = DMatrix::from_row_slice(n, n, &a).exp();
            let err = (0..n * n)
                .map(|i| (ours[i] - theirs[(i / n, i % n)]).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-10 * theirs.amax(), "{scale}: {err:e}");
        }
    }

    #[test]
    fn non_finite_input_is_refused() {
        assert!(expm(&[f64::NAN], 1).is_none());
        assert_eq!(expm(&[0.0], 1), Some(vec![1.0]));
    }
}
