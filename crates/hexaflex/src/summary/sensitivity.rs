//! `hexaflex sensitivity --json`: the analytic derivatives of every frequency with respect to
//! every numeric key ([`crate::sensitivity`]), their units, and on request their check against
//! central differences of the re-solved model.

use serde_json::{Value, json};

use super::SummaryError;
use crate::load::{Loaded, resolver_in};
use crate::sensitivity::{
    Sensitivities, finite_differences_with, relative_deviation, step_for_with,
};

/// The relative deviation of each key's analytic derivatives from central differences, in the
/// order of `s.parameters`.
pub fn deviations(loaded: &Loaded, s: &Sensitivities) -> Result<Vec<f64>, SummaryError> {
    let resolve = resolver_in(loaded.directory.clone());
    let mut out = Vec::new();
    for p in &s.parameters {
        let h = step_for_with(&loaded.file, &p.key, &resolve).map_err(|e| SummaryError::of(&e))?;
        let fd = finite_differences_with(&loaded.file, &p.key, h, &resolve)
            .map_err(|e| SummaryError::context(&format!("finite differences of {}", p.key), &e))?;
        out.push(relative_deviation(
            &s.frequencies_hz,
            &p.eigenvalue_derivatives,
            &fd,
            h,
        ));
    }
    Ok(out)
}

/// The largest deviation (NaN counts as failing).
pub fn largest(d: &[f64]) -> f64 {
    d.iter().fold(0.0_f64, |a, &v| {
        if a.is_nan() || v.is_nan() {
            f64::NAN
        } else {
            a.max(v)
        }
    })
}

/// The `--json` object; with `check`, the deviations and the tolerance of `--check`.
pub fn report(
    loaded: &Loaded,
    s: &Sensitivities,
    check: Option<(&[f64], f64)>,
) -> Result<Value, SummaryError> {
    let mut v = serde_json::to_value(s).map_err(|e| SummaryError::of(&e))?;
    v["model"] = json!(loaded.model.name);
    v["physics"] = json!(super::physics_names(&loaded.model));
    v["units"] = json!({
        "eigenvalue_derivatives": "(rad/s)^2 per unit of the key",
        "frequency_derivatives_hz": "Hz per unit of the key",
        "normalised": "(p / f) df/dp, dimensionless",
    });
    if let Some((d, tolerance)) = check {
        v["finite_difference_relative_deviation"] = json!(d);
        v["check"] = json!({
            "tolerance": tolerance,
            "largest_deviation": largest(d),
            "passed": largest(d) <= tolerance,
        });
    }
    Ok(v)
}
