//! The report's pass/fail checks. Each compares a result with an independent computation or a
//! published number and passes when the discrepancy is within a stated threshold.
//!
//! # Core-model checks
//!
//! * `K` symmetric: `max |K - Kᵀ| / max |K|` (round-off level, threshold 1e-12).
//! * `K` restrains every motion: the lowest generalised eigenvalue `λ₁ > 0`.
//! * Mass-normalised modes: `max |Φᵀ M Φ - I|`, recomputed from `Φ` and `M`.
//! * Modes diagonalise `K`: `max |Φᵀ K Φ - Λ| / λ_max`.
//! * Effective mass complete: `max_r |Σ_j m_jr / M_rr - 1|` (the identity `Φ Φᵀ = M⁻¹`, see
//!   `hexaflex::modal_mass`).
//!
//!   These three are round-off, and their threshold scales with the model's conditioning:
//!   [`modal_threshold`], `max(1e-10, 1e3 n ε κ)`, `κ = κ(M) · λ_max / λ_min` (the mass
//!   matrix's condition number times the eigenvalue spread), `n` the DOFs: a symmetric-definite
//!   eigensolver loses about `n ε κ(M)` in orthogonality, and the spread amplifies it in `Λ`.
//! * Analytic response meets its initial conditions: for each Table A2 impulse `w`,
//!   `x(0) = 0` and `M ẋ(0⁺) = w` from the sums of sines (relative to `|w|`, threshold 1e-9:
//!   terms below 1e-12 of the largest are dropped by design), plus what the merge of a
//!   repeated frequency's terms changes: the response moves each merged term to its group's
//!   first frequency `ω₁`, which changes `ẋ_i(0⁺)` by `Σ_j Φ_ij u_j (ω₁/ω_j − 1)`, `u = Φᵀ w`,
//!   so the threshold adds `s ‖M‖ ‖a‖ / |w|`, `a_i = Σ_j |Φ_ij u_j|`, `s` the largest
//!   `|ω₁/ω_j − 1|` merged (below 1e-9; zero when no frequency repeats).
//! * The paper's case only (the model file is the built-in one): `K` against Eq. 28's
//!   magnitudes to their four printed digits (relative 5e-4 of the largest entry's scale), and
//!   the frequencies against Eq. 30 to its printed integers (0.5 Hz).
//!
//! Further sections (verification, validation, strut mass) add their own checks with the
//! thresholds of their issues.

use hexaflex::Analysis;
use hexaflex::math::to_dynamic;
use hexaflex::modal_mass::ModalMass;
use hexaflex::modes::repeated;
use nalgebra::{DMatrix, DVector};

/// One check's outcome.
#[derive(Debug, Clone)]
pub struct Check {
    /// The report section it belongs to.
    pub section: &'static str,
    /// What is checked.
    pub name: String,
    /// The measured discrepancy (or quantity).
    pub value: f64,
    /// How it is compared: `≤` or `>`.
    pub relation: Relation,
    /// The threshold.
    pub threshold: f64,
    /// Why the check does not apply to this model (then it neither passes nor fails).
    pub not_applicable: Option<String>,
}

/// How a check's value is compared with its threshold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Relation {
    /// Passes when `value ≤ threshold`.
    AtMost,
    /// Passes when `value > threshold`.
    Above,
}

impl Check {
    /// A check that passes when `value ≤ threshold`.
    pub fn at_most(
        section: &'static str,
        name: impl Into<String>,
        value: f64,
        threshold: f64,
    ) -> Self {
        Self {
            section,
            name: name.into(),
            value,
            relation: Relation::AtMost,
            threshold,
            not_applicable: None,
        }
    }

    /// A check that passes when `value > threshold`.
    pub fn above(
        section: &'static str,
        name: impl Into<String>,
        value: f64,
        threshold: f64,
    ) -> Self {
        Self {
            section,
            name: name.into(),
            value,
            relation: Relation::Above,
            threshold,
            not_applicable: None,
        }
    }

    /// A check that does not apply to this model, and why.
    pub fn not_applicable(
        section: &'static str,
        name: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        Self {
            section,
            name: name.into(),
            value: 0.0,
            relation: Relation::AtMost,
            threshold: 0.0,
            not_applicable: Some(reason.into()),
        }
    }

    /// Whether it failed: it applies and did not pass.
    pub fn failed(&self) -> bool {
        self.not_applicable.is_none() && !self.passed()
    }

    /// Whether it passed (a NaN value fails; a check that does not apply does not pass).
    pub fn passed(&self) -> bool {
        if self.not_applicable.is_some() {
            return false;
        }
        match self.relation {
            Relation::AtMost => self.value <= self.threshold,
            Relation::Above => self.value > self.threshold,
        }
    }
}

/// Eq. 28's printed magnitudes (units of 1e7: N/m, N/rad, N m/rad), for the paper's case.
const EQ28_ABS_1E7: [[f64; 6]; 6] = [
    [0.6246, 0.0, 0.0, 0.0, 0.4130, 0.0],
    [0.0, 0.6246, 0.0, 0.4130, 0.0, 0.0],
    [0.0, 0.0, 4.8822, 0.0, 0.0, 0.0],
    [0.0, 0.4130, 0.0, 3.5152, 0.0, 0.0],
    [0.4130, 0.0, 0.0, 0.0, 3.5152, 0.0],
    [0.0, 0.0, 0.0, 0.0, 0.0, 1.6591],
];

/// Eq. 30's printed frequencies (Hz), sorted.
const EQ30_HZ: [f64; 6] = [120.0, 120.0, 193.0, 352.0, 400.0, 400.0];

/// The round-off threshold of the modal checks (module doc).
pub fn modal_threshold(mass: &DMatrix<f64>, eigenvalues: &[f64]) -> f64 {
    let m = mass.clone().symmetric_eigenvalues();
    let (lo, hi) = m.iter().fold((f64::INFINITY, 0.0_f64), |(a, b), &v| {
        (a.min(v.abs()), b.max(v.abs()))
    });
    let kappa_m = if lo > 0.0 { hi / lo } else { 1.0 };
    let (l_lo, l_hi) = eigenvalues
        .iter()
        .filter(|l| **l > 0.0)
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &v| (a.min(v), b.max(v)));
    let spread = if l_hi > 0.0 { l_hi / l_lo } else { 1.0 };
    let n = mass.nrows() as f64;
    (1e3 * n * f64::EPSILON * kappa_m * spread).max(1e-10)
}

/// The largest `|ω_first / ω_j − 1|` over the modes `j` whose terms the analytic response
/// merges into a repeated frequency's first (`hexaflex::modes::repeated`, consecutive in the
/// sorted frequencies); 0 when no frequency repeats.
fn merged_split(omegas: &[f64]) -> f64 {
    let mut split = 0.0_f64;
    let mut first = None;
    for &w in omegas {
        match first {
            Some(f) if repeated(f, w) => {
                if w > 0.0 {
                    split = split.max((f / w - 1.0).abs());
                }
            }
            _ => first = Some(w),
        }
    }
    split
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0_f64, |a, v| a.max(v.abs()))
}

/// The core-model checks; `paper_case` adds the comparisons with the paper's printed numbers.
pub fn core(analysis: &Analysis, paper_case: bool) -> Vec<Check> {
    const S: &str = "Core model";
    let k = to_dynamic(&analysis.stiffness.matrix);
    let m = to_dynamic(&analysis.mass_matrix);
    let phi = analysis.modes.shapes();
    let lambda = analysis.modes.eigenvalues();
    let lambda_max = lambda.iter().fold(0.0_f64, |a, v| a.max(*v));
    let n = lambda.len();
    let modal = modal_threshold(&m, lambda.as_slice());
    let mut out = vec![
        Check::at_most(
            S,
            "K symmetric: max |K − Kᵀ| / max |K|",
            max_abs(&(&k - k.transpose())) / max_abs(&k),
            1e-12,
        ),
        Check::above(
            S,
            "K restrains every motion: lowest eigenvalue λ₁ of K φ = λ M φ ((rad/s)²)",
            lambda.iter().copied().fold(f64::INFINITY, f64::min),
            0.0,
        ),
        Check::at_most(
            S,
            "Modes mass-normalised: max |Φᵀ M Φ − I|",
            max_abs(&(phi.transpose() * &m * phi - DMatrix::identity(n, n))),
            modal,
        ),
        Check::at_most(
            S,
            "Modes diagonalise K: max |Φᵀ K Φ − Λ| / λ_max",
            max_abs(&(phi.transpose() * &k * phi - DMatrix::from_diagonal(lambda))) / lambda_max,
            modal,
        ),
    ];
    let mass = ModalMass::new(&analysis.modes, &m);
    let completeness = (0..n)
        .map(|r| ((0..n).map(|j| mass.fraction(j, r)).sum::<f64>() - 1.0).abs())
        .fold(0.0, f64::max);
    out.push(Check::at_most(
        S,
        "Effective masses complete: max over DOFs of |Σ fractions − 1|",
        completeness,
        modal,
    ));
    let mut ic_error = 0.0_f64;
    let mut merge_allowance = 0.0_f64;
    let split = merged_split(analysis.modes.angular_frequencies().as_slice());
    let m_norm = m
        .clone()
        .symmetric_eigenvalues()
        .iter()
        .fold(0.0_f64, |a, v| a.max(v.abs()));
    for response in &analysis.table_a2 {
        let w = response.impulse();
        let scale = w.norm().max(f64::MIN_POSITIVE);
        let x0 = response.displacement(0.0);
        let p0 = &m * response.velocity(0.0);
        let mx = x0.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        ic_error = ic_error.max(mx).max((p0 - w).norm() / scale);
        let u = phi.transpose() * w;
        let a = DVector::from_fn(n, |i, _| {
            (0..n).map(|j| (phi[(i, j)] * u[j]).abs()).sum::<f64>()
        });
        merge_allowance = merge_allowance.max(split * m_norm * a.norm() / scale);
    }
    out.push(Check::at_most(
        S,
        "Table A2 responses start from rest with momentum M ẋ(0⁺) = w: max relative error",
        ic_error,
        1e-9 + merge_allowance,
    ));
    if paper_case {
        let scale = 1e7;
        let k_err = (0..6)
            .flat_map(|i| (0..6).map(move |j| (i, j)))
            .map(|(i, j)| (k[(i, j)].abs() / scale - EQ28_ABS_1E7[i][j]).abs())
            .fold(0.0, f64::max);
        // Four printed digits after the point in units of 1e7: half a unit of the last digit.
        out.push(Check::at_most(
            S,
            "Paper's case: |K| against Eq. 28's printed entries (units of 1e7)",
            k_err,
            0.5e-4,
        ));
        let f = analysis.modes.frequencies_hz();
        let f_err = (0..6)
            .map(|j| (f[j] - EQ30_HZ[j]).abs())
            .fold(0.0, f64::max);
        out.push(Check::at_most(
            S,
            "Paper's case: frequencies against Eq. 30's printed values (Hz)",
            f_err,
            0.5,
        ));
    }
    out
}
