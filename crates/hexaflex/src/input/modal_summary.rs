//! A leg's stiffness from the modal summary of its finite-element model (the paper's
//! Section 3.3.1, Eqs. 19-24).
//!
//! # The file
//!
//! A modal summary is a TOML file in SI units, the output of a finite-element modal analysis
//! of one leg (actuator), written in the leg frame `{L}` (`z_L` along the leg from the base end
//! to the platform end, `x_L`, `y_L` as in [`crate::geometry`]):
//!
//! ```toml
//! name = "beam leg"                      # optional label
//! length = 0.685                         # m, optional: the leg length of the FE model
//! reference_point = [0.0, 0.0, 0.0]      # m, the point h, leg axes, from the platform point
//! mass_matrix = [[...], ...]             # M_h|L, 6x6 (kg, kg m, kg m^2) at h, leg axes
//!
//! [[modes]]                              # one table per mode, e.g. the first 50
//! frequency = 1182.86                    # Hz
//! generalized_mass = 1.0                 # φᵀ M φ of the FE eigenvector (1 if unit-normalised)
//! generalized_stiffness = 5.5238e7       # φᵀ K φ = (2π f)² × generalized_mass
//! effective_mass_fraction = [0, 0, 1, 0, 0, 0]   # per DOF x, y, z, rx, ry, rz, each in [0, 1]
//! shape = [0, 0, 1, 0, 0, 0]             # optional: the mode shape at h (any scale)
//! ```
//!
//! Checks: `M_h|L` symmetric positive definite; at least one mode; frequencies, generalised
//! masses and stiffnesses positive; `generalized_stiffness / generalized_mass` within
//! [`FREQUENCY_TOLERANCE`] of `(2π f)²`; every effective mass fraction in `[0, 1]` and, per
//! DOF, their sum over the modes at most 1.
//!
//! # The reduction (Eqs. 21-22)
//!
//! 1. *Selection.* An *axial* mode is one whose largest effective mass fraction is along
//!    `z_L`. The most significant one (largest `z_L` fraction) is kept, as in the paper, which
//!    keeps the first axial mode with 100%; [`AxialReduction::retained_fraction`] reports its
//!    share of the leg's axial mass, and a warning says when it is below
//!    [`RETAINED_FRACTION_WARNING`] (the paper's "more than 99%").
//! 2. *Shape.* The mode's shape at `h` is `shape` when given; otherwise it follows from the
//!    effective masses: with participation factors `Γ_d = φᵀ M e_d`, the effective mass
//!    fraction along `d` is `Γ_d² / M_dd`, so `M φ ∝ Γ` and `φ ∝ M⁻¹ Γ`, `Γ_z = √(f_z M_zz)`.
//!    (Without `shape`, a mode whose mass is spread over several DOFs has unknown relative
//!    signs and is refused.)
//! 3. *Normalisation, Eq. 22.* `φ = a s` with `a² sᵀ M s = m_gen`.
//! 4. *Stiffness, Eq. 21.* `K_h|L` is the rank-one matrix for which `φ` is a mode of
//!    `(K_h|L, M_h|L)` with eigenvalue `ω² = k_gen / m_gen`:
//!
//!    ```text
//!    K_h|L = k_gen (M φ)(M φ)ᵀ / m_gen²         so that   φᵀ K_h|L φ = k_gen   (Eq. 21)
//!                                                and       K_h|L φ = ω² M φ
//!    ```
//!
//!    For a mode that moves only `z_L` (the paper's case) this is `ω² / (M⁻¹)_zz` on `z_L`:
//!    the axial stiffness `ω² m` of the leg's mass on its spring.
//! 5. *Transport, Eq. 24 (corrected)*: to the platform point, [`crate::leg::matrix::LegMatrix`].

use serde::{Deserialize, Serialize};

use super::{ModelError, Problem, parse_toml};
use crate::dof::LEG_DOF_NAMES;
use crate::leg::ModalProvenance;
use crate::leg::matrix::{LegMatrix, LegMatrixError};
use crate::math::{Mat6, Vec3, Vec6, max_abs};

/// Relative difference tolerated between a mode's `frequency` and `√(k_gen / m_gen) / 2π`
/// (FE outputs print about six digits).
pub const FREQUENCY_TOLERANCE: f64 = 1e-4;

/// A selected mode retaining less than this share of the leg's axial mass gets a warning: the
/// paper's method assumes the single axial mode carries more than 99% of it.
pub const RETAINED_FRACTION_WARNING: f64 = 0.99;

/// Effective mass fractions outside the dominant DOF below this are round-off of the FE
/// output, not participation.
pub const CROSS_FRACTION_TOLERANCE: f64 = 1e-3;

/// Tolerance on each fraction and on their sums above 1 (round-off of printed values).
pub const FRACTION_SLACK: f64 = 1e-6;

/// The modal summary file, exactly as written (see the module doc).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModalSummaryFile {
    /// A label.
    pub name: Option<String>,
    /// The leg length of the FE model (m).
    pub length: Option<f64>,
    /// The point `h` (m, leg axes, relative to the platform point). Default: the platform
    /// point.
    #[serde(default)]
    pub reference_point: [f64; 3],
    /// `M_h|L` (kg, kg m, kg m²).
    pub mass_matrix: [[f64; 6]; 6],
    /// The modes.
    pub modes: Vec<ModeEntry>,
}

/// One `[[modes]]` table.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModeEntry {
    /// Natural frequency (Hz).
    pub frequency: f64,
    /// Generalised mass `φᵀ M φ`.
    pub generalized_mass: f64,
    /// Generalised stiffness `φᵀ K φ`.
    pub generalized_stiffness: f64,
    /// Effective mass fraction per DOF `x, y, z, rx, ry, rz`.
    pub effective_mass_fraction: [f64; 6],
    /// The mode shape at `h` (any scale).
    pub shape: Option<[f64; 6]>,
}

/// A validated modal summary.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalSummary {
    name: Option<String>,
    length_m: Option<f64>,
    reference_point_m: Vec3,
    mass_matrix: Mat6,
    modes: Vec<ModeEntry>,
}

/// The leg stiffness obtained from a modal summary, with what was kept.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxialReduction {
    /// The selected mode, numbered from 1 in file order.
    pub mode: usize,
    /// Its frequency (Hz).
    pub frequency_hz: f64,
    /// Its effective mass fraction along `z_L`: the share of the axial behaviour retained.
    pub retained_fraction: f64,
    /// The sum of the `z_L` fractions of all axial modes in the file.
    pub axial_modes_fraction: f64,
    /// How many modes of the file are axial.
    pub axial_mode_count: usize,
    /// The mode shape at `h`, normalised by Eq. 22.
    pub shape: Vec6,
    /// `K_h|L` (Eq. 21) at the point `h`.
    pub stiffness_at_reference: Mat6,
    /// The stiffness transported to the platform point (Eq. 24).
    pub matrix: LegMatrix,
}

impl AxialReduction {
    /// The axial stiffness `K_p|L[z][z]` (N/m).
    pub fn axial_stiffness_n_per_m(&self) -> f64 {
        self.matrix.axial_stiffness_n_per_m()
    }

    /// What was kept, without the matrices.
    pub fn provenance(&self) -> ModalProvenance {
        ModalProvenance {
            mode: self.mode,
            frequency_hz: self.frequency_hz,
            retained_fraction: self.retained_fraction,
            axial_modes_fraction: self.axial_modes_fraction,
            axial_mode_count: self.axial_mode_count,
        }
    }
}

fn err(key: impl Into<String>, problem: impl Into<Problem>) -> ModelError {
    ModelError::new(key, problem)
}

impl ModalSummary {
    /// Parses and validates a modal summary from TOML text; errors name the key and line.
    pub fn from_toml_str(source: &str) -> Result<Self, ModelError> {
        let file: ModalSummaryFile = parse_toml(source)?;
        Self::try_from_file(&file).map_err(|mut e| {
            e.line = super::line_of_key(source, &e.key);
            e
        })
    }

    /// Validates a parsed modal summary (see the module doc for the checks).
    pub fn try_from_file(file: &ModalSummaryFile) -> Result<Self, ModelError> {
        if let Some(l) = file.length
            && l <= 0.0
        {
            return Err(err("length", Problem::NotPositive(l)));
        }
        let m = Mat6::from_fn(|i, j| file.mass_matrix[i][j]);
        let scale = max_abs(&m);
        if scale == 0.0 || max_abs(&(m - m.transpose())) > 1e-9 * scale {
            return Err(err(
                "mass_matrix",
                Problem::Invalid("mass matrix must be symmetric and non-zero".into()),
            ));
        }
        let m = (m + m.transpose()) * 0.5;
        if m.cholesky().is_none() {
            return Err(err(
                "mass_matrix",
                Problem::Invalid("mass matrix is not positive definite".into()),
            ));
        }
        if file.modes.is_empty() {
            return Err(err("modes", Problem::Missing("at least one mode".into())));
        }
        let mut sums = [0.0; 6];
        for (k, mode) in file.modes.iter().enumerate() {
            let key = |name: &str| format!("modes[{k}].{name}");
            for (name, v) in [
                ("frequency", mode.frequency),
                ("generalized_mass", mode.generalized_mass),
                ("generalized_stiffness", mode.generalized_stiffness),
            ] {
                if v <= 0.0 {
                    return Err(err(key(name), Problem::NotPositive(v)));
                }
            }
            let from_generalised =
                (mode.generalized_stiffness / mode.generalized_mass).sqrt() / std::f64::consts::TAU;
            if (from_generalised / mode.frequency - 1.0).abs() > FREQUENCY_TOLERANCE {
                return Err(err(
                    key("frequency"),
                    Problem::Invalid(format!(
                        "{} Hz disagrees with sqrt(generalized_stiffness / generalized_mass) / 2pi = {from_generalised:.6} Hz",
                        mode.frequency
                    )),
                ));
            }
            for (d, &f) in mode.effective_mass_fraction.iter().enumerate() {
                let key = format!("modes[{k}].effective_mass_fraction[{d}]");
                if f < 0.0 {
                    return Err(err(key, Problem::Negative(f)));
                }
                if f > 1.0 + FRACTION_SLACK {
                    return Err(err(
                        key,
                        Problem::Invalid(format!(
                            "an effective mass fraction cannot exceed 1 (got {f})"
                        )),
                    ));
                }
                sums[d] += f;
            }
            if let Some(s) = mode.shape
                && s.iter().all(|&x| x == 0.0)
            {
                return Err(err(key("shape"), Problem::Invalid("shape is zero".into())));
            }
        }
        for (d, &s) in sums.iter().enumerate() {
            if s > 1.0 + FRACTION_SLACK {
                return Err(err(
                    "modes",
                    Problem::Invalid(format!(
                        "the effective mass fractions along {} sum to {s:.6} over the {} modes; they cannot exceed 1",
                        LEG_DOF_NAMES[d],
                        file.modes.len()
                    )),
                ));
            }
        }
        Ok(Self {
            name: file.name.clone(),
            length_m: file.length,
            reference_point_m: Vec3::from(file.reference_point),
            mass_matrix: m,
            modes: file.modes.clone(),
        })
    }

    /// The label, if the file has one.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The FE model's leg length (m), if the file gives it.
    pub fn length_m(&self) -> Option<f64> {
        self.length_m
    }

    /// The point `h` (m, leg axes, relative to the platform point).
    pub fn reference_point_m(&self) -> Vec3 {
        self.reference_point_m
    }

    /// `M_h|L`.
    pub fn mass_matrix(&self) -> &Mat6 {
        &self.mass_matrix
    }

    /// The modes, in file order.
    pub fn modes(&self) -> &[ModeEntry] {
        &self.modes
    }

    /// Selects the axial mode and builds the leg stiffness (Eqs. 21, 22, 24; module doc).
    /// Returns it with any warnings (a low retained fraction, a shape that disagrees with the
    /// fractions).
    pub fn axial_reduction(&self) -> Result<(AxialReduction, Vec<String>), ModelError> {
        let dominant =
            |f: &[f64; 6]| (0..6).fold(0, |best, d| if f[d] > f[best] { d } else { best });
        let axial: Vec<usize> = (0..self.modes.len())
            .filter(|&k| {
                let f = &self.modes[k].effective_mass_fraction;
                f[2] > 0.0 && dominant(f) == 2
            })
            .collect();
        let Some(&selected) = axial
            .iter()
            .fold(None, |best: Option<&usize>, k| match best {
                Some(b)
                    if self.modes[*b].effective_mass_fraction[2]
                        >= self.modes[*k].effective_mass_fraction[2] =>
                {
                    Some(b)
                }
                _ => Some(k),
            })
        else {
            return Err(err(
                "modes",
                Problem::Invalid(
                    "no axial mode: no mode has its largest effective mass fraction along z_L"
                        .into(),
                ),
            ));
        };
        let mode = &self.modes[selected];
        let fractions = mode.effective_mass_fraction;
        let m = &self.mass_matrix;
        let direction = match mode.shape {
            Some(s) => Vec6::from(s),
            None => {
                if let Some(d) = (0..6)
                    .find(|&d| d != 2 && fractions[d] > CROSS_FRACTION_TOLERANCE * fractions[2])
                {
                    return Err(err(
                        format!("modes[{selected}].shape"),
                        Problem::Missing(format!(
                            "the axial mode also moves {} (fraction {}): give its shape, the signs of its participation are unknown",
                            LEG_DOF_NAMES[d], fractions[d]
                        )),
                    ));
                }
                // φ ∝ M⁻¹ Γ with Γ = √(f_z M_zz) e_z.
                let gamma = Vec6::new(0.0, 0.0, (fractions[2] * m[(2, 2)]).sqrt(), 0.0, 0.0, 0.0);
                m.cholesky()
                    .ok_or_else(|| {
                        err(
                            "mass_matrix",
                            Problem::Invalid("mass matrix is not positive definite".into()),
                        )
                    })?
                    .solve(&gamma)
            }
        };
        // Eq. 22: a² sᵀ M s = m_gen.
        let m_gen = mode.generalized_mass;
        let k_gen = mode.generalized_stiffness;
        let a = (m_gen / direction.dot(&(m * direction))).sqrt();
        let phi = direction * a;
        // Eq. 21: K = k_gen (M φ)(M φ)ᵀ / m_gen².
        let m_phi = m * phi;
        let k_h = m_phi * m_phi.transpose() * (k_gen / (m_gen * m_gen));
        let k_h = (k_h + k_h.transpose()) * 0.5;
        let matrix = LegMatrix::try_new(&k_h, self.reference_point_m).map_err(|e| match e {
            LegMatrixError::Zero => err(
                format!("modes[{selected}].shape"),
                Problem::Invalid("the axial mode gives a zero stiffness".into()),
            ),
            other => err(
                format!("modes[{selected}]"),
                Problem::Invalid(other.to_string()),
            ),
        })?;
        let mut warnings = Vec::new();
        let retained = fractions[2];
        if retained < RETAINED_FRACTION_WARNING {
            warnings.push(format!(
                "the selected axial mode {} retains only {:.1}% of the leg's axial effective mass (the paper's single-mode method assumes more than {:.0}%): its stiffness is approximate",
                selected + 1,
                100.0 * retained,
                100.0 * RETAINED_FRACTION_WARNING
            ));
        }
        // The effective mass fraction the shape implies: Γ_z² / (m_gen M_zz).
        let implied = m_phi[2] * m_phi[2] / (m_gen * m[(2, 2)]);
        if (implied - retained).abs() > 0.01 {
            warnings.push(format!(
                "mode {}'s shape implies an effective mass fraction of {implied:.4} along z_L, the file gives {retained}",
                selected + 1
            ));
        }
        Ok((
            AxialReduction {
                mode: selected + 1,
                frequency_hz: mode.frequency,
                retained_fraction: retained,
                axial_modes_fraction: axial
                    .iter()
                    .map(|&k| self.modes[k].effective_mass_fraction[2])
                    .sum(),
                axial_mode_count: axial.len(),
                shape: phi,
                stiffness_at_reference: k_h,
                matrix,
            },
            warnings,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inertia::RigidBody;
    use approx::assert_relative_eq;

    /// A uniform rod of mass `m` and length `l` along `z_L`, its mass matrix at the platform
    /// end, with one axial mode of stiffness `k`, unit-normalised (m_gen = 1).
    fn rod(m: f64, l: f64, k: f64, fz: f64) -> String {
        let body = RigidBody {
            mass_kg: m,
            inertia_kg_m2: crate::math::Mat3::from_diagonal(&Vec3::new(
                m * l * l / 12.0,
                m * l * l / 12.0,
                1e-7,
            )),
            center_of_mass_m: Vec3::new(0.0, 0.0, -l / 2.0),
        };
        let mm = body.mass_matrix_at(&Vec3::zeros());
        let rows: Vec<String> = (0..6)
            .map(|i| {
                let r: Vec<String> = (0..6).map(|j| format!("{:e}", mm[(i, j)])).collect();
                format!("[{}]", r.join(", "))
            })
            .collect();
        let omega2 = k / m;
        format!(
            "length = {l}\nmass_matrix = [{}]\n[[modes]]\nfrequency = {}\ngeneralized_mass = 1.0\ngeneralized_stiffness = {omega2:e}\neffective_mass_fraction = [0.6, 0, 0, 0, 0.1, 0]\n[[modes]]\nfrequency = {}\ngeneralized_mass = 1.0\ngeneralized_stiffness = {omega2:e}\neffective_mass_fraction = [0, 0, {fz}, 0, 0, 0]\n",
            rows.join(", "),
            omega2.sqrt() / std::f64::consts::TAU,
            omega2.sqrt() / std::f64::consts::TAU,
        )
    }

    #[test]
    fn a_single_axial_mode_gives_omega_squared_times_the_mass() {
        let k = 70e9 * 1e-4 / 0.685;
        let s = ModalSummary::from_toml_str(&rod(0.185, 0.685, k, 1.0)).unwrap();
        let (r, warnings) = s.axial_reduction().unwrap();
        assert!(warnings.is_empty(), "{warnings:?}");
        assert_eq!(r.mode, 2);
        assert_eq!(r.axial_mode_count, 1);
        assert_relative_eq!(r.axial_stiffness_n_per_m(), k, max_relative = 1e-12);
        // Eqs. 21 and 22 hold.
        let m = s.mass_matrix();
        assert_relative_eq!(r.shape.dot(&(m * r.shape)), 1.0, max_relative = 1e-12);
        assert_relative_eq!(
            r.shape.dot(&(r.stiffness_at_reference * r.shape)),
            k / 0.185,
            max_relative = 1e-12
        );
        // Axial only: nothing but the z-z entry.
        let mut rest = *r.matrix.at_platform_point();
        rest[(2, 2)] = 0.0;
        assert!(max_abs(&rest) < 1e-12 * k, "{rest}");
    }

    #[test]
    fn a_low_retained_fraction_warns() {
        let k = 1e7;
        let s = ModalSummary::from_toml_str(&rod(0.2, 0.7, k, 0.81)).unwrap();
        let (_, warnings) = s.axial_reduction().unwrap();
        assert!(warnings.iter().any(|w| w.contains("81.0%")), "{warnings:?}");
    }

    #[test]
    fn bad_summaries_name_the_key() {
        let good = rod(0.185, 0.685, 1e7, 1.0);
        let cases = [
            (
                good.replace("[0, 0, 1, 0, 0, 0]", "[0, 0, 1.2, 0, 0, 0]"),
                "modes[1].effective_mass_fraction[2]",
                "cannot exceed 1",
            ),
            (
                good.replacen("generalized_mass = 1.0", "generalized_mass = 0.0", 1),
                "modes[0].generalized_mass",
                "must be positive",
            ),
            (
                good.replace("[0.6, 0, 0, 0, 0.1, 0]", "[0.6, 0, 0.5, 0, 0.1, 0]"),
                "modes",
                "sum to 1.5",
            ),
            (
                good.replacen("frequency = ", "frequency = 1", 1),
                "modes[0].frequency",
                "disagrees",
            ),
        ];
        for (text, key, needle) in cases {
            let e = ModalSummary::from_toml_str(&text).unwrap_err();
            assert_eq!(e.key, key, "{e}");
            assert!(e.to_string().contains(needle), "{e}");
            assert!(e.line.is_some(), "{e}");
        }
    }
}
