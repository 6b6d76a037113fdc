//! External loads on the two-body model: an impulse, a step, a half-sine pulse, or a sampled
//! time history read from CSV.
//!
//! # Loads
//!
//! A load vector has one entry per DOF of the system: for the hexapod, the wrench
//! `[fx, fy, fz, tx, ty, tz]` on the platform at the reference point (force in N, moment about
//! the reference point in N m, platform axes), followed on a free base by the wrench on the base
//! body at the same point (`base_fx, ..., base_tz`). A 6-entry load on a 12-DOF system acts on
//! the platform alone (the base entries are zero).
//!
//! | excitation | force `f(t)` | effect |
//! | --- | --- | --- |
//! | `Impulse { load: p }` | `p δ(t)` (N s, N m s) | a jump in momentum: `v(0⁺) = M⁻¹ p` |
//! | `Step { load: F }` | `F` for `t ≥ 0` | |
//! | `HalfSine { load: F, duration_s: T }` | `F sin(π t / T)` for `0 ≤ t ≤ T`, then 0 | |
//! | `Sweep { load: F, start_hz: f₀, end_hz: f₁, duration_s: T }` | `F sin(2π (f₀ t + (f₁ - f₀) t² / 2T))` for `0 ≤ t ≤ T`, then 0 | a linear chirp: instantaneous frequency `f₀ + (f₁ - f₀) t / T` |
//! | `History(h)` | linear between samples, 0 outside `[t_first, t_last]` | |
//!
//! # CSV time histories
//!
//! Comma-separated, one sample per line: `time,fx,fy,fz,tx,ty,tz` (s, N, N m), optionally
//! followed by `base_fx,base_fy,base_fz,base_tx,base_ty,base_tz`. An optional first line names
//! exactly these columns. Blank lines and lines starting with `#` are skipped. Times are
//! non-negative and strictly increasing; at least two samples. Every error names the 1-based
//! line and column.

use nalgebra::DVector;

use crate::dof::Load;
use crate::sim::SimError;

/// A load history of the system.
#[derive(Debug, Clone, PartialEq)]
pub enum Excitation {
    /// A momentum jump `p` at `t = 0` (N s, N m s).
    Impulse {
        /// The impulse per DOF.
        load: DVector<f64>,
    },
    /// A constant load from `t = 0` (N, N m).
    Step {
        /// The load per DOF.
        load: DVector<f64>,
    },
    /// A half-sine pulse `F sin(π t / T)` over `0 ≤ t ≤ T`.
    HalfSine {
        /// The peak load per DOF (N, N m).
        load: DVector<f64>,
        /// The pulse length `T` (s).
        duration_s: f64,
    },
    /// A linear sine sweep (chirp) `F sin(2π (f₀ t + (f₁ - f₀) t² / 2T))` over `0 ≤ t ≤ T`.
    Sweep {
        /// The amplitude per DOF (N, N m).
        load: DVector<f64>,
        /// The frequency at `t = 0`, `f₀` (Hz).
        start_hz: f64,
        /// The frequency at `t = T`, `f₁` (Hz).
        end_hz: f64,
        /// The sweep's length `T` (s).
        duration_s: f64,
    },
    /// A sampled load, linear between samples.
    History(History),
}

impl Excitation {
    /// The number of load entries (DOFs it addresses).
    pub fn load_len(&self) -> usize {
        match self {
            Excitation::Impulse { load }
            | Excitation::Step { load }
            | Excitation::HalfSine { load, .. }
            | Excitation::Sweep { load, .. } => load.len(),
            Excitation::History(h) => h.columns(),
        }
    }

    /// The momentum jump at `t = 0`, if any.
    pub fn impulse(&self) -> Option<&DVector<f64>> {
        match self {
            Excitation::Impulse { load } => Some(load),
            _ => None,
        }
    }

    /// Whether the force is zero for `t > 0` (an impulse: the response is free).
    pub fn is_free(&self) -> bool {
        matches!(self, Excitation::Impulse { .. })
    }

    /// The force at `t` (s), one entry per load entry.
    pub fn force(&self, t_s: f64) -> DVector<f64> {
        match self {
            Excitation::Impulse { load } => DVector::zeros(load.len()),
            Excitation::Step { load } => {
                if t_s >= 0.0 {
                    load.clone()
                } else {
                    DVector::zeros(load.len())
                }
            }
            Excitation::HalfSine { load, duration_s } => {
                if (0.0..=*duration_s).contains(&t_s) {
                    load * (std::f64::consts::PI * t_s / duration_s).sin()
                } else {
                    DVector::zeros(load.len())
                }
            }
            Excitation::Sweep {
                load,
                start_hz,
                end_hz,
                duration_s,
            } => {
                if (0.0..=*duration_s).contains(&t_s) {
                    let cycles =
                        start_hz * t_s + (end_hz - start_hz) * t_s * t_s / (2.0 * duration_s);
                    load * (std::f64::consts::TAU * cycles).sin()
                } else {
                    DVector::zeros(load.len())
                }
            }
            Excitation::History(h) => h.at(t_s),
        }
    }

    /// Checks the numbers: every load finite, a pulse length positive.
    pub fn check(&self) -> Result<(), SimError> {
        let finite = |load: &DVector<f64>| {
            if load.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(SimError::NotFinite { what: "load" })
            }
        };
        match self {
            Excitation::Impulse { load } | Excitation::Step { load } => finite(load),
            Excitation::HalfSine { load, duration_s } => {
                finite(load)?;
                if duration_s.is_finite() && *duration_s > 0.0 {
                    Ok(())
                } else {
                    Err(SimError::NotPositive {
                        what: "pulse duration",
                        value: *duration_s,
                    })
                }
            }
            Excitation::Sweep {
                load,
                start_hz,
                end_hz,
                duration_s,
            } => {
                finite(load)?;
                for (what, value) in [
                    ("sweep start frequency", *start_hz),
                    ("sweep end frequency", *end_hz),
                    ("sweep duration", *duration_s),
                ] {
                    if !(value.is_finite() && value > 0.0) {
                        return Err(SimError::NotPositive { what, value });
                    }
                }
                Ok(())
            }
            Excitation::History(_) => Ok(()),
        }
    }
}

/// A sampled load history: times (s) strictly increasing, one load vector per time.
#[derive(Debug, Clone, PartialEq)]
pub struct History {
    times_s: Vec<f64>,
    loads: Vec<DVector<f64>>,
}

/// What is wrong at one place of a CSV history.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HistoryProblem {
    /// The header does not name the expected columns.
    #[error(
        "header column `{got}` should be `{expected}` (columns: time,fx,fy,fz,tx,ty,tz[,base_fx,...,base_tz])"
    )]
    Header {
        /// The expected name.
        expected: String,
        /// The name found.
        got: String,
    },
    /// A row has the wrong number of fields.
    #[error("expected {expected} fields, found {got}")]
    FieldCount {
        /// Fields of the first row (7 or 13).
        expected: usize,
        /// Fields found.
        got: usize,
    },
    /// The first row has neither 7 nor 13 fields.
    #[error(
        "a sample has 7 fields (time and the platform wrench) or 13 (and the base wrench), found {0}"
    )]
    Width(usize),
    /// A field is not a number.
    #[error("`{0}` is not a number")]
    NotANumber(String),
    /// A field is NaN or infinite.
    #[error("`{0}` is not finite")]
    NotFinite(String),
    /// A time is negative.
    #[error("time {0} s is negative")]
    NegativeTime(f64),
    /// Times do not increase.
    #[error("time {time} s does not increase (previous {previous} s)")]
    NotIncreasing {
        /// The time on this line.
        time: f64,
        /// The time on the previous sample line.
        previous: f64,
    },
    /// Fewer than two samples.
    #[error("a history needs at least two samples, found {0}")]
    TooShort(usize),
}

/// A CSV history error at a line and column (1-based; column 0 when the whole line is wrong).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line}, column {column}{}: {problem}", name.as_ref().map(|n| format!(" ({n})")).unwrap_or_default())]
pub struct HistoryError {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (field), 0 for the whole line.
    pub column: usize,
    /// The column's name, when known.
    pub name: Option<String>,
    /// What is wrong.
    pub problem: HistoryProblem,
}

/// The column names of a history with `width` fields (7 or 13).
fn column_name(column: usize) -> Option<String> {
    match column {
        1 => Some("time".to_string()),
        _ => Load::of_index(column.checked_sub(2)?).map(Load::name),
    }
}

impl History {
    /// A history from its samples; `times_s` strictly increasing and non-negative, every load of
    /// one length and finite, at least two samples. Errors use line = sample index + 1.
    pub fn try_new(times_s: Vec<f64>, loads: Vec<DVector<f64>>) -> Result<Self, HistoryError> {
        let err = |line, column, problem| HistoryError {
            line,
            column,
            name: None,
            problem,
        };
        if times_s.len() < 2 || loads.len() != times_s.len() {
            return Err(err(
                0,
                0,
                HistoryProblem::TooShort(times_s.len().min(loads.len())),
            ));
        }
        let width = loads[0].len();
        for (k, (&t, load)) in times_s.iter().zip(&loads).enumerate() {
            if load.len() != width {
                return Err(err(
                    k + 1,
                    0,
                    HistoryProblem::FieldCount {
                        expected: width + 1,
                        got: load.len() + 1,
                    },
                ));
            }
            if !t.is_finite() || load.iter().any(|x| !x.is_finite()) {
                return Err(err(k + 1, 0, HistoryProblem::NotFinite(format!("{t}"))));
            }
            if t < 0.0 {
                return Err(err(k + 1, 1, HistoryProblem::NegativeTime(t)));
            }
            if k > 0 && t <= times_s[k - 1] {
                return Err(err(
                    k + 1,
                    1,
                    HistoryProblem::NotIncreasing {
                        time: t,
                        previous: times_s[k - 1],
                    },
                ));
            }
        }
        Ok(Self { times_s, loads })
    }

    /// Parses a CSV history (see the module doc).
    pub fn from_csv_str(text: &str) -> Result<Self, HistoryError> {
        let mut times = Vec::new();
        let mut loads: Vec<DVector<f64>> = Vec::new();
        let mut width: Option<usize> = None;
        let mut previous: Option<f64> = None;
        let mut first = true;
        for (index, raw) in text.lines().enumerate() {
            let line = index + 1;
            let trimmed = raw.trim();
            if trimmed.is_empty() || trimmed.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = trimmed.split(',').map(str::trim).collect();
            let at = |column: usize, problem| HistoryError {
                line,
                column,
                name: column_name(column),
                problem,
            };
            if first {
                first = false;
                if fields[0].parse::<f64>().is_err() {
                    // A header line.
                    let expected: Vec<String> = std::iter::once("time".to_string())
                        .chain((0..12).filter_map(|i| Load::of_index(i).map(Load::name)))
                        .collect();
                    for (c, got) in fields.iter().enumerate() {
                        match expected.get(c) {
                            Some(e) if e == got => {}
                            _ => {
                                return Err(HistoryError {
                                    line,
                                    column: c + 1,
                                    name: None,
                                    problem: HistoryProblem::Header {
                                        expected: expected
                                            .get(c)
                                            .map_or("(nothing)".to_string(), |e| e.to_string()),
                                        got: got.to_string(),
                                    },
                                });
                            }
                        }
                    }
                    if fields.len() != 7 && fields.len() != 13 {
                        return Err(at(0, HistoryProblem::Width(fields.len())));
                    }
                    width = Some(fields.len());
                    continue;
                }
            }
            let w = *width.get_or_insert(fields.len());
            if w != 7 && w != 13 {
                return Err(at(0, HistoryProblem::Width(fields.len())));
            }
            if fields.len() != w {
                return Err(at(
                    0,
                    HistoryProblem::FieldCount {
                        expected: w,
                        got: fields.len(),
                    },
                ));
            }
            let mut values = Vec::with_capacity(w);
            for (c, f) in fields.iter().enumerate() {
                let v: f64 = f
                    .parse()
                    .map_err(|_| at(c + 1, HistoryProblem::NotANumber(f.to_string())))?;
                if !v.is_finite() {
                    return Err(at(c + 1, HistoryProblem::NotFinite(f.to_string())));
                }
                values.push(v);
            }
            let t = values[0];
            if t < 0.0 {
                return Err(at(1, HistoryProblem::NegativeTime(t)));
            }
            if let Some(p) = previous
                && t <= p
            {
                return Err(at(
                    1,
                    HistoryProblem::NotIncreasing {
                        time: t,
                        previous: p,
                    },
                ));
            }
            previous = Some(t);
            times.push(t);
            loads.push(DVector::from_column_slice(&values[1..]));
        }
        if times.len() < 2 {
            return Err(HistoryError {
                line: text.lines().count().max(1),
                column: 0,
                name: None,
                problem: HistoryProblem::TooShort(times.len()),
            });
        }
        Ok(Self {
            times_s: times,
            loads,
        })
    }

    /// The sample times (s).
    pub fn times_s(&self) -> &[f64] {
        &self.times_s
    }

    /// The load entries per sample (6 or 12 from CSV).
    pub fn columns(&self) -> usize {
        self.loads[0].len()
    }

    /// The load at `t` (s): linear between samples, zero outside the sampled span.
    pub fn at(&self, t_s: f64) -> DVector<f64> {
        let times = &self.times_s;
        let last = times.len() - 1;
        if t_s < times[0] || t_s > times[last] {
            return DVector::zeros(self.columns());
        }
        // First sample strictly after t (binary search), clamped to the last interval.
        let upper = times.partition_point(|&x| x <= t_s).clamp(1, last);
        let (t0, t1) = (times[upper - 1], times[upper]);
        let w = (t_s - t0) / (t1 - t0);
        &self.loads[upper - 1] * (1.0 - w) + &self.loads[upper] * w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_history_interpolates_linearly_and_is_zero_outside() {
        let h = History::from_csv_str(
            "time,fx,fy,fz,tx,ty,tz\n# a comment\n0.1,0,0,0,0,0,0\n\n0.3,2,0,0,0,0,-4\n",
        )
        .unwrap();
        assert_eq!(h.columns(), 6);
        assert!((h.at(0.2)[0] - 1.0).abs() < 1e-15);
        assert!((h.at(0.2)[5] + 2.0).abs() < 1e-15);
        assert_eq!(h.at(0.3)[0], 2.0);
        assert_eq!(h.at(0.05)[0], 0.0);
        assert_eq!(h.at(0.31)[0], 0.0);
    }

    #[test]
    fn a_sweep_passes_through_its_instantaneous_frequencies() {
        // Zero crossings of sin(2π φ(t)) fall where the phase φ(t) = f₀ t + (f₁ - f₀) t²/2T
        // is a half-integer: φ(T) = T (f₀ + f₁)/2 cycles in all.
        let sweep = Excitation::Sweep {
            load: DVector::from_element(1, 2.0),
            start_hz: 10.0,
            end_hz: 30.0,
            duration_s: 1.0,
        };
        assert!(sweep.check().is_ok());
        // φ(t) = 10 t + 10 t²; φ = 0.25 (a crest) at t = (-10 + sqrt(100 + 10)) / 20.
        let crest = (-10.0 + 110.0_f64.sqrt()) / 20.0;
        assert!((sweep.force(crest)[0] - 2.0).abs() < 1e-12);
        // 20 cycles end exactly at T: the force returns to zero there and stays zero after.
        assert!(sweep.force(1.0)[0].abs() < 1e-12);
        assert_eq!(sweep.force(1.2)[0], 0.0);
        let bad = Excitation::Sweep {
            load: DVector::from_element(1, 2.0),
            start_hz: 0.0,
            end_hz: 30.0,
            duration_s: 1.0,
        };
        assert!(bad.check().is_err());
    }

    #[test]
    fn a_header_is_optional_and_base_columns_allowed() {
        let row = "0,1,2,3,4,5,6,7,8,9,10,11,12\n1,1,2,3,4,5,6,7,8,9,10,11,12\n";
        let h = History::from_csv_str(row).unwrap();
        assert_eq!(h.columns(), 12);
        assert_eq!(h.at(0.5)[11], 12.0);
    }
}
