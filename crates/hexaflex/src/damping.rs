//! Damping: the hexapod's 6x6 damping matrix `C` from per-leg dampers, per-leg loss factors and
//! modal damping ratios, and the damped (complex) modes of `M ẍ + C ẋ + K x = f`.
//!
//! # The damping matrix
//!
//! * **Leg dampers** (`c_i`, N s/m, along the leg) aggregate like the axial stiffness:
//!   `C_legs = Σᵢ cᵢ Jᵢᵀ Jᵢ` at the reference point.
//! * **Loss factors** (`η_i`, hysteretic damping of leg `i`) act on the leg's strain energy. In
//!   the time domain they become modal damping by the modal strain energy method (Johnson and
//!   Kienholz, *AIAA J.* 20, 1982): with mass-normalised modes `φ_j` of `(K, M)`,
//!   `ζ_j = ½ Σᵢ ηᵢ φ_jᵀ Kᵢ φ_j / ω_j²`, with `Kᵢ` leg `i`'s elastic stiffness at the reference
//!   point. A uniform `η` gives `ζ = η / 2` on every mode (exact at each resonance).
//! * **Modal damping ratios** `ζ_j` (one per mode of the platform on its legs, fixed base,
//!   ascending undamped frequency) are added to those of the loss factors, and become the
//!   classical damping matrix (Chopra, *Dynamics of Structures*, §11.5)
//!
//!   ```text
//!   C_modal = M Φ diag(2 ζ_j ω_j) Φᵀ M          so that  Φᵀ C_modal Φ = diag(2 ζ_j ω_j)
//!   ```
//!
//! `C = C_legs + C_modal`, in N s/m, N s/rad, N m s/rad by block, like `K`. For a free base the
//! same `C` links the two bodies ([`crate::system`]).
//!
//! # Damped modes
//!
//! In the undamped modal coordinates `x = Φ q` the system is `q̈ + C̃ q̇ + Λ q = Φᵀ f`,
//! `C̃ = Φᵀ C Φ`. Inside a group of repeated frequencies the basis is turned to diagonalise
//! `C̃` (any orthonormal turn keeps `Λ` diagonal there). When `C̃` is then diagonal (classical
//! damping: modal ratios, loss factors, dampers proportional to the stiffness) every mode
//! decays on its own: `λ = -ζ ω ± i ω √(1 - ζ²)`. Otherwise the eigenvalues of the state
//! matrix `[[0, I], [-Λ, -C̃]]` (real Schur form, Golub and Van Loan §7.5) give the damped
//! modes: damped frequency `Im λ / 2π`, natural frequency `|λ| / 2π`, damping ratio
//! `-Re λ / |λ|`, decay rate `-Re λ` (1/s). They are listed in the order of the undamped
//! frequencies (by ascending `|λ|`, which is that order for any damping light enough to leave
//! the modes apart). Eigenvectors come from block inverse iteration on each cluster of equal
//! eigenvalues (Golub and Van Loan §7.6.1), with an iteration cap.
//!
//! Rigid-body modes (a free base) must stay undamped: `C` may not resist a rigid motion.

use nalgebra::{Complex, DMatrix, DVector, SymmetricEigen, linalg::Schur};

use crate::leg::stiffness_at;
use crate::math::{Mat6, to_dynamic};
use crate::model::Model;
use crate::modes::{Modes, repeated};
use crate::stiffness::hexapod_stiffness;

/// Off-diagonal entries of `C̃` below this fraction of its largest entry are round-off: the
/// damping is classical.
pub const CLASSICAL_TOLERANCE: f64 = 1e-9;

/// Inverse iterations per eigenvalue cluster: each gains a factor `gap / shift ≥ 1e6`.
pub const INVERSE_ITERATIONS: usize = 4;

/// Iteration cap of the real Schur decomposition.
pub const SCHUR_MAX_ITERATIONS: usize = 10_000;

/// Why damped modes or a damped response cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DampingError {
    /// `C` resists a rigid-body motion of a free system.
    #[error(
        "the damping resists a rigid-body motion (mode {mode}): dampers must act between bodies"
    )]
    RigidModeDamped {
        /// The mode, numbered from 1.
        mode: usize,
    },
    /// A mode is critically or over-damped: its impulse response is not a decaying sine.
    #[error(
        "mode {mode} is over-damped (damping ratio {damping_ratio:.4}): its impulse response is not a decaying oscillation"
    )]
    Overdamped {
        /// The mode, numbered from 1.
        mode: usize,
        /// Its damping ratio (≥ 1).
        damping_ratio: f64,
    },
    /// The eigenvalue iteration did not converge.
    #[error("the damped eigenvalue problem did not converge in {SCHUR_MAX_ITERATIONS} iterations")]
    NoConvergence,
    /// The state matrix has no complete set of eigenvectors.
    #[error("the damped system has no complete set of modes (defective state matrix)")]
    Defective,
}

/// One damped mode.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DampedMode {
    /// Damped frequency `Im λ / 2π` (Hz); 0 for an over-damped mode.
    pub frequency_hz: f64,
    /// Damping ratio `ζ = -Re λ / |λ|` (dimensionless).
    pub damping_ratio: f64,
    /// Natural frequency `|λ| / 2π` (Hz).
    pub natural_frequency_hz: f64,
    /// Decay rate `ζ ω_n` of the envelope `exp(-decay t)` (1/s).
    #[serde(rename = "decay_rate")]
    pub decay_rate_per_s: f64,
}

/// One oscillation of a response: `exp(-decay t) (s sin(2π f t) + c cos(2π f t))` per DOF. A
/// drift (rigid-body mode) has `f = 0`, `decay = 0` and the rates in `sin_amplitude`.
#[derive(Debug, Clone, PartialEq)]
pub struct Pole {
    /// Damped frequency (Hz).
    pub frequency_hz: f64,
    /// Decay rate (1/s).
    pub decay_rate_per_s: f64,
    /// Sine amplitudes per DOF (m, rad).
    pub sin_amplitude: DVector<f64>,
    /// Cosine amplitudes per DOF (m, rad).
    pub cos_amplitude: DVector<f64>,
}

/// The state-space eigen-decomposition of a non-classically damped system (elastic modes).
#[derive(Debug, Clone)]
struct General {
    /// Eigenvalues with positive imaginary part, one per column of `vectors` (first half).
    eigenvalues: Vec<Complex<f64>>,
    /// `Φ_e V_top[:, k]` for each of those eigenvalues (n-vectors).
    shapes: Vec<DVector<Complex<f64>>>,
    /// LU of the full eigenvector matrix `[V, conj(V)]`.
    lu: nalgebra::linalg::LU<Complex<f64>, nalgebra::Dyn, nalgebra::Dyn>,
}

/// A damped system in undamped modal coordinates (see the module doc).
#[derive(Debug, Clone)]
pub struct DampedSystem {
    /// Mass-normalised undamped shapes, turned inside repeated groups to diagonalise `C̃`.
    shapes: DMatrix<f64>,
    omegas: DVector<f64>,
    /// Diagonal of `C̃` (classical case) (1/s).
    modal_damping: DVector<f64>,
    classical: bool,
    /// The state-space decomposition (non-classical damping, every mode oscillating).
    general: Option<General>,
    modes: Vec<DampedMode>,
}

impl DampedSystem {
    /// The damped system of the undamped `modes` of `(K, M)` and the damping matrix `c`.
    pub fn try_new(modes: &Modes, c: &DMatrix<f64>) -> Result<Self, DampingError> {
        let n = modes.len();
        let omegas = modes.angular_frequencies();
        let mut shapes = modes.shapes().clone();
        let mut ct = shapes.transpose() * c * &shapes;
        ct = (&ct + ct.transpose()) * 0.5;
        let scale = ct.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        // Rigid-body modes must be undamped and uncoupled.
        for r in (0..n).filter(|&r| omegas[r] == 0.0) {
            if (0..n).any(|k| ct[(r, k)].abs() > CLASSICAL_TOLERANCE * scale) {
                return Err(DampingError::RigidModeDamped { mode: r + 1 });
            }
        }
        // Diagonalise C̃ inside each group of repeated elastic frequencies.
        let mut start = 0;
        while start < n {
            let mut end = start + 1;
            while end < n && repeated(omegas[start], omegas[end]) {
                end += 1;
            }
            if end - start > 1 && omegas[start] > 0.0 {
                let size = end - start;
                let block = ct.view((start, start), (size, size)).into_owned();
                let eigen = SymmetricEigen::new(block);
                let turned = shapes.columns(start, size) * &eigen.eigenvectors;
                shapes.columns_mut(start, size).copy_from(&turned);
            }
            start = end;
        }
        ct = shapes.transpose() * c * &shapes;
        ct = (&ct + ct.transpose()) * 0.5;
        let elastic: Vec<usize> = (0..n).filter(|&j| omegas[j] > 0.0).collect();
        let classical = elastic.iter().all(|&a| {
            elastic
                .iter()
                .all(|&b| a == b || ct[(a, b)].abs() <= CLASSICAL_TOLERANCE * scale)
        });
        let modal_damping = DVector::from_fn(n, |j, _| ct[(j, j)]);
        let mut system = Self {
            shapes,
            omegas: omegas.clone(),
            modal_damping,
            classical,
            general: None,
            modes: Vec::new(),
        };
        if classical {
            system.modes = (0..n)
                .map(|j| {
                    let w = omegas[j];
                    if w == 0.0 {
                        return DampedMode {
                            frequency_hz: 0.0,
                            damping_ratio: 0.0,
                            natural_frequency_hz: 0.0,
                            decay_rate_per_s: 0.0,
                        };
                    }
                    let decay = system.modal_damping[j] / 2.0;
                    let zeta = decay / w;
                    DampedMode {
                        frequency_hz: w * (1.0 - zeta * zeta).max(0.0).sqrt()
                            / std::f64::consts::TAU,
                        damping_ratio: zeta,
                        natural_frequency_hz: w / std::f64::consts::TAU,
                        decay_rate_per_s: decay,
                    }
                })
                .collect();
        } else {
            let (modes, general) = general_modes(&system.shapes, &omegas, &ct, &elastic)?;
            system.modes = modes;
            system.general = general;
        }
        Ok(system)
    }

    /// The damped modes, one per undamped mode, in the undamped frequencies' order (a
    /// rigid-body mode appears with zero frequency and damping).
    pub fn modes(&self) -> &[DampedMode] {
        &self.modes
    }

    /// Whether the damping is classical (the undamped modes decouple it).
    pub fn is_classical(&self) -> bool {
        self.classical
    }

    /// Number of DOFs.
    pub fn len(&self) -> usize {
        self.omegas.len()
    }

    /// Whether the system has no DOF.
    pub fn is_empty(&self) -> bool {
        self.omegas.is_empty()
    }

    /// The response to the impulse `w` (N s, N m s) from rest, as poles (see [`Pole`]).
    pub fn impulse_poles(&self, w: &DVector<f64>) -> Result<Vec<Pole>, DampingError> {
        let n = self.len();
        let u = self.shapes.transpose() * w;
        let mut poles = Vec::new();
        for j in (0..n).filter(|&j| self.omegas[j] == 0.0) {
            poles.push(Pole {
                frequency_hz: 0.0,
                decay_rate_per_s: 0.0,
                sin_amplitude: self.shapes.column(j) * u[j],
                cos_amplitude: DVector::zeros(n),
            });
        }
        let overdamped = |modes: &[DampedMode]| {
            modes
                .iter()
                .enumerate()
                .find(|(_, m)| m.damping_ratio >= 1.0)
                .map(|(j, m)| DampingError::Overdamped {
                    mode: j + 1,
                    damping_ratio: m.damping_ratio,
                })
        };
        match (&self.general, self.classical) {
            (_, true) => {
                for j in (0..n).filter(|&j| self.omegas[j] > 0.0) {
                    let mode = self.modes[j];
                    if mode.damping_ratio >= 1.0 {
                        return Err(DampingError::Overdamped {
                            mode: j + 1,
                            damping_ratio: mode.damping_ratio,
                        });
                    }
                    let omega_d = std::f64::consts::TAU * mode.frequency_hz;
                    poles.push(Pole {
                        frequency_hz: mode.frequency_hz,
                        decay_rate_per_s: mode.decay_rate_per_s,
                        sin_amplitude: self.shapes.column(j) * (u[j] / omega_d),
                        cos_amplitude: DVector::zeros(n),
                    });
                }
            }
            (None, false) => {
                return Err(overdamped(&self.modes).unwrap_or(DampingError::Defective));
            }
            (Some(g), false) => {
                if let Some(e) = overdamped(&self.modes) {
                    return Err(e);
                }
                let elastic: Vec<usize> = (0..n).filter(|&j| self.omegas[j] > 0.0).collect();
                let ne = elastic.len();
                // z0 = [q(0); q̇(0)] = [0; u_e].
                let mut z0 = DVector::<Complex<f64>>::zeros(2 * ne);
                for (a, &j) in elastic.iter().enumerate() {
                    z0[ne + a] = Complex::new(u[j], 0.0);
                }
                let coefficients = g.lu.solve(&z0).ok_or(DampingError::Defective)?;
                for (k, lambda) in g.eigenvalues.iter().enumerate() {
                    // x(t) ⊃ 2 Re(r e^{λ t}), r = Φ_e v_k c_k.
                    let r = &g.shapes[k] * coefficients[k];
                    poles.push(Pole {
                        frequency_hz: lambda.im / std::f64::consts::TAU,
                        decay_rate_per_s: -lambda.re,
                        sin_amplitude: r.map(|x| -2.0 * x.im),
                        cos_amplitude: r.map(|x| 2.0 * x.re),
                    });
                }
            }
        }
        poles.sort_by(|a, b| {
            a.frequency_hz
                .total_cmp(&b.frequency_hz)
                .then(a.decay_rate_per_s.total_cmp(&b.decay_rate_per_s))
        });
        Ok(poles)
    }
}

/// The damped modes of a non-classically damped system from the state matrix in modal
/// coordinates, and (when every mode oscillates) its eigenvectors for the response.
fn general_modes(
    shapes: &DMatrix<f64>,
    omegas: &DVector<f64>,
    ct: &DMatrix<f64>,
    elastic: &[usize],
) -> Result<(Vec<DampedMode>, Option<General>), DampingError> {
    let n = omegas.len();
    let ne = elastic.len();
    let mut a = DMatrix::<f64>::zeros(2 * ne, 2 * ne);
    for (i, &ji) in elastic.iter().enumerate() {
        a[(i, ne + i)] = 1.0;
        a[(ne + i, i)] = -omegas[ji] * omegas[ji];
        for (k, &jk) in elastic.iter().enumerate() {
            a[(ne + i, ne + k)] = -ct[(ji, jk)];
        }
    }
    let schur = Schur::try_new(a.clone(), f64::EPSILON, SCHUR_MAX_ITERATIONS)
        .ok_or(DampingError::NoConvergence)?;
    let eigenvalues = schur.complex_eigenvalues();
    let size = eigenvalues.iter().fold(0.0_f64, |m, l| m.max(l.norm()));
    let oscillating_tolerance = 1e-12 * size;
    let mut oscillating: Vec<Complex<f64>> = eigenvalues
        .iter()
        .copied()
        .filter(|l| l.im > oscillating_tolerance)
        .collect();
    oscillating.sort_by(|x, y| x.norm().total_cmp(&y.norm()));
    let mut real: Vec<f64> = eigenvalues
        .iter()
        .filter(|l| l.im.abs() <= oscillating_tolerance)
        .map(|l| l.re)
        .collect();
    real.sort_by(|x, y| y.total_cmp(x));
    // Each oscillating eigenvalue is one mode; real ones pair up into over-damped modes.
    let mut list: Vec<DampedMode> = oscillating
        .iter()
        .map(|l| DampedMode {
            frequency_hz: l.im / std::f64::consts::TAU,
            damping_ratio: -l.re / l.norm(),
            natural_frequency_hz: l.norm() / std::f64::consts::TAU,
            decay_rate_per_s: -l.re,
        })
        .collect();
    for pair in real.chunks(2) {
        let (r1, r2) = (pair[0], *pair.get(1).unwrap_or(&pair[0]));
        let wn = (r1 * r2).abs().sqrt();
        list.push(DampedMode {
            frequency_hz: 0.0,
            damping_ratio: if wn > 0.0 {
                -(r1 + r2) / (2.0 * wn)
            } else {
                1.0
            },
            natural_frequency_hz: wn / std::f64::consts::TAU,
            decay_rate_per_s: -(r1 + r2) / 2.0,
        });
    }
    list.sort_by(|x, y| x.natural_frequency_hz.total_cmp(&y.natural_frequency_hz));
    let zero = DampedMode {
        frequency_hz: 0.0,
        damping_ratio: 0.0,
        natural_frequency_hz: 0.0,
        decay_rate_per_s: 0.0,
    };
    let mut next = list.into_iter();
    let modes: Vec<DampedMode> = (0..n)
        .map(|j| {
            if omegas[j] == 0.0 {
                zero
            } else {
                next.next().unwrap_or(zero)
            }
        })
        .collect();
    if oscillating.len() != ne {
        return Ok((modes, None));
    }
    // Eigenvectors, cluster by cluster.
    let ac = a.map(|x| Complex::new(x, 0.0));
    let mut vectors: Vec<DVector<Complex<f64>>> = Vec::with_capacity(2 * ne);
    let mut values: Vec<Complex<f64>> = Vec::with_capacity(ne);
    let mut start = 0;
    let mut seed = 0x6865_7861_666c_6578_u64;
    while start < ne {
        let mut end = start + 1;
        while end < ne
            && (oscillating[end] - oscillating[start]).norm()
                <= crate::modes::REPEATED_TOLERANCE * oscillating[start].norm()
        {
            end += 1;
        }
        let m = end - start;
        let mean = oscillating[start..end].iter().sum::<Complex<f64>>() / m as f64;
        let basis = invariant_subspace(&ac, mean, m, &mut seed).ok_or(DampingError::Defective)?;
        for col in basis.column_iter() {
            let v = col.into_owned();
            let residual = (&ac * &v - &v * mean).norm();
            if residual > 1e-7 * size * v.norm() {
                return Err(DampingError::Defective);
            }
            vectors.push(v);
            values.push(mean);
        }
        start = end;
    }
    let mut full = DMatrix::<Complex<f64>>::zeros(2 * ne, 2 * ne);
    for (k, v) in vectors.iter().enumerate() {
        full.set_column(k, v);
        full.set_column(ne + k, &v.map(|x| x.conj()));
    }
    let phi_e = DMatrix::from_fn(n, ne, |r, c| Complex::new(shapes[(r, elastic[c])], 0.0));
    let shapes_out = vectors.iter().map(|v| &phi_e * v.rows(0, ne)).collect();
    Ok((
        modes,
        Some(General {
            eigenvalues: values,
            shapes: shapes_out,
            lu: full.lu(),
        }),
    ))
}

/// An orthonormal basis of the invariant subspace of `a` for the `m` eigenvalues near `mu`, by
/// block inverse iteration from a deterministic start.
fn invariant_subspace(
    a: &DMatrix<Complex<f64>>,
    mu: Complex<f64>,
    m: usize,
    seed: &mut u64,
) -> Option<DMatrix<Complex<f64>>> {
    let n = a.nrows();
    // A shift just off the eigenvalue keeps the factorisation regular.
    let eps = 1e-10 * mu.norm().max(f64::MIN_POSITIVE);
    let shifted = a - DMatrix::<Complex<f64>>::identity(n, n) * (mu + Complex::new(eps, eps));
    let lu = shifted.lu();
    let mut next = || {
        // A 64-bit linear congruential generator (Knuth's MMIX constants).
        *seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((*seed >> 11) as f64) / ((1_u64 << 53) as f64) - 0.5
    };
    let mut x = DMatrix::<Complex<f64>>::from_fn(n, m, |_, _| Complex::new(next(), next()));
    for _ in 0..INVERSE_ITERATIONS {
        x = lu.solve(&x)?;
        x = x.qr().q();
    }
    Some(x)
}

impl Model {
    /// The total modal damping ratio of each mode of the platform on its legs (fixed base,
    /// ascending undamped frequency): the given `modal_damping` plus the legs' loss factors by
    /// modal strain energy (module doc). `None` when neither is given, or when the model has no
    /// modes (an unstable `K`, which validation refuses).
    pub fn modal_damping_ratios(&self) -> Option<Vec<f64>> {
        let any_loss = self.legs.iter().any(|l| l.loss_factor != 0.0);
        if self.modal_damping.is_none() && !any_loss {
            return None;
        }
        let modes = Modes::try_new(
            &to_dynamic(&self.stiffness().matrix),
            &to_dynamic(&self.mass_matrix()),
        )
        .ok()?;
        let leg_stiffness: Vec<DMatrix<f64>> = self
            .geometry
            .legs()
            .iter()
            .zip(&self.legs)
            .map(|(g, p)| to_dynamic(&stiffness_at(g, p, &self.reference_m)))
            .collect();
        let lambdas = modes.eigenvalues();
        Some(
            (0..modes.len())
                .map(|j| {
                    let given = self.modal_damping.map_or(0.0, |z| z[j]);
                    if lambdas[j] == 0.0 {
                        return given;
                    }
                    let phi = modes.shapes().column(j);
                    let strain: f64 = self
                        .legs
                        .iter()
                        .zip(&leg_stiffness)
                        .map(|(p, k)| p.loss_factor * phi.dot(&(k * phi)))
                        .sum();
                    given + 0.5 * strain / lambdas[j]
                })
                .collect(),
        )
    }

    /// The damping matrix `C` at the reference point (module doc): the legs' dampers plus the
    /// classical matrix of the modal damping ratios. Zero for an undamped model.
    pub fn damping_matrix(&self) -> Mat6 {
        let c = std::array::from_fn(|i| self.legs[i].damping_n_s_per_m);
        let legs = hexapod_stiffness(&self.geometry, &c, &self.reference_m).matrix;
        legs + self.modal_damping_matrix().unwrap_or_else(Mat6::zeros)
    }

    /// The classical damping matrix of [`Self::modal_damping_ratios`] at the reference point
    /// (module doc); `None` without modal damping or loss factors.
    pub fn modal_damping_matrix(&self) -> Option<Mat6> {
        let ratios = self.modal_damping_ratios()?;
        let m = to_dynamic(&self.mass_matrix());
        let modes = Modes::try_new(&to_dynamic(&self.stiffness().matrix), &m).ok()?;
        let modal = modal_damping_matrix(&m, &modes, &ratios);
        Some(Mat6::from_fn(|i, j| modal[(i, j)]))
    }
}

/// The classical damping matrix `M Φ diag(2 ζ_j ω_j) Φᵀ M` of the modes and ratios.
pub fn modal_damping_matrix(m: &DMatrix<f64>, modes: &Modes, ratios: &[f64]) -> DMatrix<f64> {
    let omegas = modes.angular_frequencies();
    let d = DVector::from_fn(modes.len(), |j, _| 2.0 * ratios[j] * omegas[j]);
    let m_phi = m * modes.shapes();
    let c = &m_phi * DMatrix::from_diagonal(&d) * m_phi.transpose();
    (&c + c.transpose()) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn a_single_oscillator_has_the_textbook_damped_frequency() {
        // m = 2 kg, k = 800 N/m, c = 8 N s/m: ω = 20, ζ = c / (2 √(k m)) = 0.1.
        let k = DMatrix::from_element(1, 1, 800.0);
        let m = DMatrix::from_element(1, 1, 2.0);
        let c = DMatrix::from_element(1, 1, 8.0);
        let modes = Modes::try_new(&k, &m).unwrap();
        let sys = DampedSystem::try_new(&modes, &c).unwrap();
        let mode = sys.modes()[0];
        assert_relative_eq!(mode.damping_ratio, 0.1, max_relative = 1e-14);
        assert_relative_eq!(mode.decay_rate_per_s, 2.0, max_relative = 1e-14);
        assert_relative_eq!(
            mode.frequency_hz,
            20.0 * (0.99f64).sqrt() / std::f64::consts::TAU,
            max_relative = 1e-14
        );
    }

    #[test]
    fn modal_ratios_come_back_from_the_modal_damping_matrix() {
        let k = DMatrix::from_row_slice(2, 2, &[3.0, -1.0, -1.0, 2.0]);
        let m = DMatrix::from_row_slice(2, 2, &[2.0, 0.3, 0.3, 1.0]);
        let modes = Modes::try_new(&k, &m).unwrap();
        let c = modal_damping_matrix(&m, &modes, &[0.02, 0.3]);
        let sys = DampedSystem::try_new(&modes, &c).unwrap();
        assert!(sys.is_classical());
        assert_relative_eq!(sys.modes()[0].damping_ratio, 0.02, max_relative = 1e-12);
        assert_relative_eq!(sys.modes()[1].damping_ratio, 0.3, max_relative = 1e-12);
    }

    #[test]
    fn the_general_route_agrees_with_the_classical_one() {
        // Force the state-space route on a classical system by a tiny non-classical part, and
        // compare with the modal closed form.
        let k = DMatrix::from_row_slice(2, 2, &[3.0, -1.0, -1.0, 2.0]);
        let m = DMatrix::identity(2, 2);
        let modes = Modes::try_new(&k, &m).unwrap();
        let classical = modal_damping_matrix(&m, &modes, &[0.05, 0.08]);
        let mut c = classical.clone();
        c[(0, 0)] += 1e-6;
        let general = DampedSystem::try_new(&modes, &c).unwrap();
        assert!(!general.is_classical());
        let reference = DampedSystem::try_new(&modes, &classical).unwrap();
        for (g, r) in general.modes().iter().zip(reference.modes()) {
            assert_relative_eq!(g.damping_ratio, r.damping_ratio, max_relative = 1e-4);
            assert_relative_eq!(g.frequency_hz, r.frequency_hz, max_relative = 1e-6);
        }
    }

    #[test]
    fn a_damper_on_a_free_body_is_refused() {
        let k = DMatrix::zeros(1, 1);
        let m = DMatrix::from_element(1, 1, 1.0);
        let c = DMatrix::from_element(1, 1, 1.0);
        let modes = Modes::try_new(&k, &m).unwrap();
        assert_eq!(
            DampedSystem::try_new(&modes, &c).unwrap_err(),
            DampingError::RigidModeDamped { mode: 1 }
        );
    }
}
