//! Natural modes: the generalised symmetric eigenproblem `K v = λ M v` (the paper's Eq. 10).
//!
//! # Method
//!
//! With the Cholesky factor `M = L Lᵀ`, the problem becomes the standard symmetric one
//! `(L⁻¹ K L⁻ᵀ) y = λ y`, `v = L⁻ᵀ y`, solved by nalgebra's `SymmetricEigen` (Householder
//! tridiagonalisation and implicit QR, Golub and Van Loan, *Matrix Computations*, §8.3). It
//! works for any size: 6 for the hexapod, 12 for a free base, more with appendages.
//!
//! # Scaling
//!
//! The problem is non-dimensionalised before it is solved, so that very light, heavy, small or
//! large models (masses of 1e-9 kg or 1e9 kg, stiffnesses near the float limits, coordinates of
//! kilometres) give the frequencies they have, or a refusal naming what is out of range:
//!
//! ```text
//! κ = max |K_ij|,  μ = max |M_ij|,  D = diag(1 / √(M_ii / μ))
//! K̃ = D (K/κ) D,   M̃ = D (M/μ) D     (unit diagonal: the units of each coordinate drop out)
//! K̃ ṽ = λ̃ M̃ ṽ   ⇒   λ = (κ/μ) λ̃,  v = D ṽ / √μ
//! ```
//!
//! Multiplying `K` and `M` by one factor, or changing the unit of any coordinate, leaves `K̃`
//! and `M̃` unchanged up to round-off. The eigenvalues' absolute precision is `ε · λ_max`
//! (a backward-stable solver), so an eigenvalue below [`RIGID_BODY_TOLERANCE`] `· λ_max` is
//! not resolved: for a positive semi-definite `K` (a free base) it is a rigid-body mode, but a
//! positive definite `K` (a fixed base, `E K E` with `E = diag(1/√K_ii)` definite) has none,
//! and such a problem is refused ([`ModesError::Unresolvable`]) rather than given a 0 Hz mode.
//!
//! # Guarantees
//!
//! * Eigenvalues `λ_j = ω_j²` ascending; frequencies `f_j = ω_j / 2π` in Hz.
//! * `K` may be positive semi-definite (a free base): eigenvalues below
//!   [`RIGID_BODY_TOLERANCE`] `· λ_max` are then set to exactly zero (rigid-body modes). A
//!   positive definite `K` has none: every eigenvalue is positive, or the problem is refused.
//! * Mode shapes are the columns of `Φ`, mass-normalised: `Φᵀ M Φ = I`, `Φᵀ K Φ = diag(λ)`.
//! * Within a group of repeated frequencies (relative difference below
//!   [`REPEATED_TOLERANCE`]) the basis is not unique; it is made deterministic and aligned with
//!   the DOF axes by [`aligned_basis`] (for the paper's case, the 120 Hz pair becomes one
//!   `x`-`ry` mode and one `y`-`rx` mode, as in Eq. 34).
//! * Sign: each mode's largest-magnitude component is positive (the first such when several tie).

use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// Eigenvalues below this fraction of the largest are rigid-body modes (λ = 0).
pub const RIGID_BODY_TOLERANCE: f64 = 1e-10;

/// Frequencies whose relative difference is below this are one repeated frequency.
pub const REPEATED_TOLERANCE: f64 = 1e-9;

/// Why the eigenproblem has no physical solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModesError {
    /// `K` and `M` differ in size or are not square.
    #[error("stiffness ({stiffness}) and mass ({mass}) matrices must be square and of one size")]
    Shape {
        /// `rows x cols` of `K`.
        stiffness: String,
        /// `rows x cols` of `M`.
        mass: String,
    },
    /// `M` has no Cholesky factor.
    #[error("mass matrix is not positive definite")]
    MassNotPositiveDefinite,
    /// `K` or `M` has a NaN or infinite entry: a model value beyond the floating-point range.
    #[error(
        "the {matrix} matrix has a non-finite entry: a model value is beyond the floating-point range (about 1e308) once assembled"
    )]
    NotFinite {
        /// `stiffness` or `mass`.
        matrix: &'static str,
    },
    /// The eigenvalues `ω² = (κ/μ) λ̃` or the mode shapes lie beyond the floating-point range.
    #[error(
        "the natural frequencies are beyond the floating-point range: largest stiffness entry {largest_stiffness:e} against largest mass entry {largest_mass:e}"
    )]
    OutOfRange {
        /// The largest `|K_ij|`.
        largest_stiffness: f64,
        /// The largest `|M_ij|`.
        largest_mass: f64,
    },
    /// A definite `K` whose frequencies span more than the solution resolves.
    #[error(
        "the natural frequencies span more than can be resolved: ω² from about {lowest:.3e} to {highest:.3e} (rad/s)², a ratio beyond 1e10 (is a mass or stiffness in the wrong unit, or the centre of mass or the reference point far from the hexapod?)"
    )]
    Unresolvable {
        /// The lowest eigenvalue as computed ((rad/s)², at round-off level).
        lowest: f64,
        /// The highest ((rad/s)²).
        highest: f64,
    },
    /// `K` has a clearly negative eigenvalue: the equilibrium is unstable.
    #[error(
        "stiffness matrix has a negative eigenvalue {eigenvalue:.6e} (rad/s)^2: unstable equilibrium"
    )]
    NegativeStiffness {
        /// The offending generalised eigenvalue.
        eigenvalue: f64,
    },
}

/// The natural modes of a `(K, M)` pair.
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    eigenvalues: DVector<f64>,
    shapes: DMatrix<f64>,
}

impl Modes {
    /// Solves `K v = λ M v` for symmetric `K` (positive semi-definite) and `M` (positive definite).
    pub fn try_new(k: &DMatrix<f64>, m: &DMatrix<f64>) -> Result<Self, ModesError> {
        let n = k.nrows();
        if !k.is_square() || m.shape() != k.shape() {
            return Err(ModesError::Shape {
                stiffness: format!("{}x{}", k.nrows(), k.ncols()),
                mass: format!("{}x{}", m.nrows(), m.ncols()),
            });
        }
        for (matrix, a) in [("stiffness", k), ("mass", m)] {
            if a.iter().any(|v| !v.is_finite()) {
                return Err(ModesError::NotFinite { matrix });
            }
        }
        // Non-dimensionalise (see the module doc): K̃ = D (K / κ) D, M̃ = D (M / μ) D.
        let largest = |a: &DMatrix<f64>| a.iter().fold(0.0_f64, |x, v| x.max(v.abs()));
        let kappa = match largest(k) {
            0.0 => 1.0,
            v => v,
        };
        let mu = largest(m);
        let m_sym = (m + m.transpose()) * 0.5;
        let m_scaled = &m_sym / mu;
        if mu == 0.0 || (0..n).any(|i| m_scaled[(i, i)] <= 0.0) {
            return Err(ModesError::MassNotPositiveDefinite);
        }
        let d = DVector::from_iterator(n, (0..n).map(|i| m_scaled[(i, i)].sqrt().recip()));
        // Symmetrised against round-off.
        let equilibrate = |a: &DMatrix<f64>| {
            DMatrix::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]) * d[i] * d[j])
        };
        let m_t = equilibrate(&m_scaled);
        let k_t = equilibrate(&(k / kappa));
        // ω² = (κ / μ) λ̃: beyond the floating-point range, no answer is right.
        let ratio = kappa / mu;
        if !ratio.is_finite()
            || ratio == 0.0
            || k_t.iter().chain(m_t.iter()).any(|v| !v.is_finite())
        {
            return Err(ModesError::OutOfRange {
                largest_stiffness: kappa,
                largest_mass: mu,
            });
        }
        let definite = is_definite(&k_t);
        let chol = m_t
            .clone()
            .cholesky()
            .ok_or(ModesError::MassNotPositiveDefinite)?;
        let l = chol.l();
        // A = L⁻¹ K̃ L⁻ᵀ, symmetrised against round-off.
        let linv_k = l
            .solve_lower_triangular(&k_t)
            .ok_or(ModesError::MassNotPositiveDefinite)?;
        let a = l
            .solve_lower_triangular(&linv_k.transpose())
            .ok_or(ModesError::MassNotPositiveDefinite)?;
        let a = (&a + a.transpose()) * 0.5;
        let eigen = SymmetricEigen::new(a);
        let lambda_max = eigen
            .eigenvalues
            .iter()
            .fold(0.0_f64, |a, v| a.max(v.abs()));
        // ṽ = L⁻ᵀ y, M̃-normalised.
        let shapes_t = l
            .transpose()
            .solve_upper_triangular(&eigen.eigenvectors)
            .ok_or(ModesError::MassNotPositiveDefinite)?;
        let mut pairs: Vec<(f64, usize)> = Vec::with_capacity(n);
        for i in 0..n {
            let lambda = eigen.eigenvalues[i];
            if lambda < -RIGID_BODY_TOLERANCE * lambda_max {
                return Err(ModesError::NegativeStiffness {
                    eigenvalue: lambda * ratio,
                });
            }
            let value = if lambda.abs() > RIGID_BODY_TOLERANCE * lambda_max {
                lambda
            } else if definite {
                // A definite K has no rigid-body mode: this one is below what the solution
                // resolves (its absolute precision is ε·λ_max), so no answer would be right.
                let lowest = eigen
                    .eigenvalues
                    .iter()
                    .fold(f64::INFINITY, |a, v| a.min(*v));
                return Err(ModesError::Unresolvable {
                    lowest: lowest.max(0.0) * ratio,
                    highest: lambda_max * ratio,
                });
            } else {
                0.0
            };
            pairs.push((value, i));
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut eigenvalues = DVector::zeros(n);
        let mut shapes = DMatrix::zeros(n, n);
        // Back to physical units: λ = (κ / μ) λ̃, v = D ṽ / √μ (so that vᵀ M v = ṽᵀ M̃ ṽ = 1).
        let back = mu.sqrt().recip();
        for (col, &(value, i)) in pairs.iter().enumerate() {
            let lambda = value * ratio;
            if !lambda.is_finite() {
                return Err(ModesError::OutOfRange {
                    largest_stiffness: kappa,
                    largest_mass: mu,
                });
            }
            eigenvalues[col] = lambda;
            for r in 0..n {
                shapes[(r, col)] = shapes_t[(r, i)] * d[r] * back;
            }
        }
        if shapes.iter().any(|v| !v.is_finite()) {
            return Err(ModesError::OutOfRange {
                largest_stiffness: kappa,
                largest_mass: mu,
            });
        }
        // Deterministic basis inside each group of repeated frequencies.
        let mut start = 0;
        while start < n {
            let mut end = start + 1;
            while end < n && repeated(eigenvalues[start].sqrt(), eigenvalues[end].sqrt()) {
                end += 1;
            }
            if end - start > 1 {
                let group = shapes.columns(start, end - start).into_owned();
                shapes
                    .columns_mut(start, end - start)
                    .copy_from(&aligned_basis(&group, &m_sym));
            }
            start = end;
        }
        for mut col in shapes.column_iter_mut() {
            fix_sign(&mut col);
        }
        Ok(Self {
            eigenvalues,
            shapes,
        })
    }

    /// Number of modes (the problem's size).
    pub fn len(&self) -> usize {
        self.eigenvalues.len()
    }

    /// Whether there are no modes.
    pub fn is_empty(&self) -> bool {
        self.eigenvalues.is_empty()
    }

    /// Eigenvalues `λ_j = ω_j²` ((rad/s)²), ascending.
    pub fn eigenvalues(&self) -> &DVector<f64> {
        &self.eigenvalues
    }

    /// Angular frequencies `ω_j` (rad/s), ascending.
    pub fn angular_frequencies(&self) -> DVector<f64> {
        self.eigenvalues.map(f64::sqrt)
    }

    /// Natural frequencies `f_j` (Hz), ascending.
    pub fn frequencies_hz(&self) -> DVector<f64> {
        self.eigenvalues.map(|l| l.sqrt() / std::f64::consts::TAU)
    }

    /// Mass-normalised mode shapes as columns, in the order of the frequencies.
    pub fn shapes(&self) -> &DMatrix<f64> {
        &self.shapes
    }

    /// The flexible modes, ascending: every mode but the rigid-body ones, whose eigenvalue is
    /// exactly zero (module doc).
    pub fn flexible(&self) -> Modes {
        let keep: Vec<usize> = (0..self.len())
            .filter(|&j| self.eigenvalues[j] != 0.0)
            .collect();
        Modes {
            eigenvalues: DVector::from_iterator(
                keep.len(),
                keep.iter().map(|&j| self.eigenvalues[j]),
            ),
            shapes: self.shapes.select_columns(&keep),
        }
    }

    /// The mode shapes as one vector per mode, in the order of the frequencies.
    pub fn shape_vectors(&self) -> Vec<Vec<f64>> {
        self.shapes
            .column_iter()
            .map(|c| c.iter().copied().collect())
            .collect()
    }
}

/// Whether the (equilibrated) stiffness is positive definite: the unit-diagonal form
/// `E K E`, `E = diag(1/√K_ii)`, has its smallest eigenvalue above [`RIGID_BODY_TOLERANCE`]
/// (scale-free: it does not depend on the units of each coordinate).
fn is_definite(k: &DMatrix<f64>) -> bool {
    let n = k.nrows();
    if (0..n).any(|i| k[(i, i)] <= 0.0) {
        return false;
    }
    let e: Vec<f64> = (0..n).map(|i| k[(i, i)].sqrt().recip()).collect();
    let unit = DMatrix::from_fn(n, n, |i, j| k[(i, j)] * e[i] * e[j]);
    SymmetricEigen::new(unit)
        .eigenvalues
        .iter()
        .all(|&v| v > RIGID_BODY_TOLERANCE)
}

/// Whether two frequencies are one repeated frequency (relative difference below
/// [`REPEATED_TOLERANCE`]; two zeros are).
pub fn repeated(a: f64, b: f64) -> bool {
    (a - b).abs() <= REPEATED_TOLERANCE * a.abs().max(b.abs())
}

/// Makes the largest-magnitude entry positive (the first of those within 1e-9 of the maximum).
fn fix_sign(col: &mut nalgebra::DVectorViewMut<'_, f64>) {
    let max = col.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    if let Some(v) = col.iter().find(|v| v.abs() >= max * (1.0 - 1e-9))
        && *v < 0.0
    {
        col.neg_mut();
    }
}

/// A basis of the subspace spanned by the columns of `basis`, aligned with the coordinate axes.
///
/// `basis` (n x k) is orthonormal in the metric `W` (`basisᵀ W basis = I`). Greedily, each new
/// vector is the `W`-projection of the unit coordinate vector `e_j` that lies closest to the
/// part of the subspace not yet covered (largest cosine `|Π e_j|_W / |e_j|_W`, which does not
/// depend on the units of each coordinate; the lowest `j` among those within 1e-9 of the best),
/// normalised: Gram-Schmidt on the coordinate axes. The vectors are returned in the order of
/// their axes `j`. The result is `W`-orthonormal and does not depend on which basis of the
/// subspace was given.
pub fn aligned_basis(basis: &DMatrix<f64>, metric: &DMatrix<f64>) -> DMatrix<f64> {
    let (n, k) = basis.shape();
    let w_basis = metric * basis;
    // c_j = basisᵀ W e_j: the coordinates of the projection of e_j in the given basis.
    let coords: Vec<DVector<f64>> = (0..n).map(|j| w_basis.row(j).transpose()).collect();
    let mut chosen: Vec<(usize, DVector<f64>)> = Vec::with_capacity(k);
    for _ in 0..k {
        let residuals: Vec<DVector<f64>> = coords
            .iter()
            .map(|c| {
                let mut r = c.clone();
                for (_, q) in &chosen {
                    r -= q * q.dot(c);
                }
                r
            })
            .collect();
        let score =
            |j: usize| residuals[j].norm() / metric[(j, j)].abs().sqrt().max(f64::MIN_POSITIVE);
        let best = (0..n).map(score).fold(0.0_f64, f64::max);
        if best == 0.0 {
            break;
        }
        let Some(pick) = (0..n).find(|&j| score(j) >= best * (1.0 - 1e-9)) else {
            break;
        };
        chosen.push((pick, &residuals[pick] / residuals[pick].norm()));
    }
    chosen.sort_by_key(|(j, _)| *j);
    let mut out = basis.clone();
    for (col, (_, q)) in chosen.iter().enumerate() {
        out.set_column(col, &(basis * q));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn a_diagonal_problem_has_the_obvious_modes() {
        let k = DMatrix::from_diagonal(&DVector::from_vec(vec![9.0, 4.0, 16.0]));
        let m = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 1.0, 4.0]));
        let modes = Modes::try_new(&k, &m).unwrap();
        assert_relative_eq!(
            modes.eigenvalues().as_slice(),
            [4.0, 4.0, 9.0].as_slice(),
            epsilon = 1e-12
        );
        // The repeated pair is aligned with the axes: e_y, then e_z / 2.
        assert_relative_eq!(modes.shapes()[(1, 0)], 1.0, epsilon = 1e-12);
        assert_relative_eq!(modes.shapes()[(2, 1)], 0.5, epsilon = 1e-12);
        assert_relative_eq!(modes.shapes()[(0, 2)], 1.0, epsilon = 1e-12);
    }

    #[test]
    fn free_body_modes_are_exactly_zero() {
        // Two unit masses joined by a unit spring.
        let k = DMatrix::from_row_slice(2, 2, &[1.0, -1.0, -1.0, 1.0]);
        let m = DMatrix::identity(2, 2);
        let modes = Modes::try_new(&k, &m).unwrap();
        assert_eq!(modes.eigenvalues()[0], 0.0);
        assert_relative_eq!(modes.eigenvalues()[1], 2.0, epsilon = 1e-12);
    }

    #[test]
    fn an_unstable_stiffness_is_an_error() {
        let k = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        let m = DMatrix::identity(2, 2);
        assert!(matches!(
            Modes::try_new(&k, &m),
            Err(ModesError::NegativeStiffness { .. })
        ));
    }
}
