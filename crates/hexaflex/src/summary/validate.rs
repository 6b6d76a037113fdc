//! `hexaflex validate --json`: the equivalent-stiffness model against the nonlinear multibody
//! hexapod (the paper's Section 4.4) as the command and the Python package report it.
//! [`Options`] holds the command's options (the same names, defaults and refusals, each naming
//! its option); [`run`] validates and [`Report`] is the JSON shape. Units: s, Hz, N s or N m s
//! (impulses), m or rad (amplitudes); tolerances and mass ratios are relative.

use serde::Serialize;

use super::SummaryError;
use crate::dof::LOAD_NAMES;
use crate::load::Loaded;
use crate::multibody::simulation::DEFAULT_STEPS_PER_PERIOD;
use crate::response::TABLE_A2_IMPULSE;
use crate::validation::{
    DEFAULT_LEG_MASS_RATIOS, DEFAULT_SWEEP_TOLERANCE, PAPER_CRITERION, Step, SweepSettings,
    ValidateSettings, Validation, validate,
};

/// The options of `hexaflex validate` (see its `--help`).
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The impulse of each Table A2 case (N s for forces, N m s for torques).
    pub impulse: f64,
    /// One case only: `fx` .. `tz`; `None`: all six.
    pub input: Option<String>,
    /// The pass tolerance on relative frequency and amplitude errors (the paper's 10%).
    pub tolerance: f64,
    /// The strut-mass study's leg-mass ratios (each strut's mass over the platform's, in (0, 1]).
    pub leg_mass_ratio: Vec<f64>,
    /// Steps per period of the highest linearised mode.
    pub steps_per_period: f64,
    /// The step (s), instead of `steps_per_period`.
    pub dt: Option<f64>,
    /// The simulated span (s) [default: 20 periods of the slowest mode].
    pub duration: Option<f64>,
    /// Also scale the impulse over six decades and report where linearity ends.
    pub amplitude_sweep: bool,
    /// The sweep's threshold on the relative frequency drift.
    pub sweep_tolerance: f64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            impulse: TABLE_A2_IMPULSE,
            input: None,
            tolerance: PAPER_CRITERION,
            leg_mass_ratio: DEFAULT_LEG_MASS_RATIOS.to_vec(),
            steps_per_period: DEFAULT_STEPS_PER_PERIOD as f64,
            dt: None,
            duration: None,
            amplitude_sweep: false,
            sweep_tolerance: DEFAULT_SWEEP_TOLERANCE,
        }
    }
}

impl Options {
    /// The library's settings; refuses a value that is not positive, an unknown input or a
    /// leg-mass ratio outside (0, 1], naming the option.
    pub fn settings(&self) -> Result<ValidateSettings, SummaryError> {
        for (option, value) in [
            ("--impulse", Some(self.impulse)),
            ("--tolerance", Some(self.tolerance)),
            ("--steps-per-period", Some(self.steps_per_period)),
            ("--dt", self.dt),
            ("--duration", self.duration),
            ("--sweep-tolerance", Some(self.sweep_tolerance)),
        ] {
            if let Some(v) = value
                && !(v.is_finite() && v > 0.0)
            {
                return Err(SummaryError(format!(
                    "{option}: must be a positive finite number (got {v})"
                )));
            }
        }
        let inputs = match &self.input {
            None => None,
            Some(name) => Some(vec![LOAD_NAMES.iter().position(|n| n == name).ok_or_else(
                || {
                    SummaryError(format!(
                        "--input: unknown input `{name}` (expected one of {})",
                        LOAD_NAMES.join(", ")
                    ))
                },
            )?]),
        };
        for &r in &self.leg_mass_ratio {
            if !(r > 0.0 && r <= 1.0) {
                return Err(SummaryError(format!(
                    "--leg-mass-ratio: {r} must lie in (0, 1] (each strut weighs the ratio times the platform)"
                )));
            }
        }
        Ok(ValidateSettings {
            impulse: self.impulse,
            inputs,
            step: match self.dt {
                Some(h) => Step::Seconds(h),
                None => Step::PerPeriod(self.steps_per_period),
            },
            duration_s: self.duration,
            tolerance: self.tolerance,
            leg_mass_ratios: self.leg_mass_ratio.clone(),
            sweep: self.amplitude_sweep.then(|| SweepSettings {
                tolerance: self.sweep_tolerance,
                ..SweepSettings::default()
            }),
            keep_series: false,
        })
    }
}

/// The validation of `loaded` with `options`.
pub fn run(loaded: &Loaded, options: &Options) -> Result<Validation, SummaryError> {
    let settings = options.settings()?;
    validate(&loaded.model, &settings)
        .map_err(|e| SummaryError::context(&format!("validate {}", loaded.origin()), &e))
}

/// `(passed, total)` terms over the impulse cases.
pub fn checks(v: &Validation) -> (usize, usize) {
    let terms = v
        .impulse_cases
        .iter()
        .flat_map(|c| &c.outputs)
        .flat_map(|o| &o.terms)
        .filter(|t| t.checked);
    terms.fold((0, 0), |(p, n), t| (p + usize::from(t.pass), n + 1))
}

/// The JSON shape of `validate --json`.
#[derive(Serialize)]
pub struct Report<'a> {
    pub name: String,
    pub source: String,
    pub base: &'static str,
    #[serde(flatten)]
    pub validation: &'a Validation,
    pub checks: usize,
    pub passed: usize,
    pub pass: bool,
}

impl<'a> Report<'a> {
    /// The report of the validation `v` of `loaded`.
    pub fn new(loaded: &Loaded, v: &'a Validation) -> Self {
        let (passed, checks) = checks(v);
        Self {
            name: loaded.model.name.clone(),
            source: loaded.origin(),
            base: if v.free_base {
                "free (outputs relative to the base)"
            } else {
                "fixed"
            },
            validation: v,
            checks,
            passed,
            pass: v.pass(),
        }
    }
}
