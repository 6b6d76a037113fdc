//! `hexaflex check --json`: the model's `[requirements]`, each with its value, limit and
//! margin, and the quasi-static load case.

use serde::Serialize;

use crate::Model;
use crate::requirements::RequirementsReport;

#[derive(Debug, Clone, Serialize)]
pub struct OutcomeReport {
    pub key: &'static str,
    pub value: f64,
    pub limit: f64,
    pub unit: &'static str,
    pub margin: f64,
    pub relative_margin: f64,
    pub passed: bool,
    pub detail: String,
}

#[derive(Debug, Clone, Serialize)]
pub struct LoadReport {
    pub wrench: [f64; 6],
    pub leg_forces_n: [f64; 6],
    pub leg_deflections_m: [f64; 6],
}

/// The JSON shape of `check --json`.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub name: String,
    pub physics: Vec<&'static str>,
    pub passed: bool,
    pub requirements: Vec<OutcomeReport>,
    pub quasi_static_load: Option<LoadReport>,
}

impl Report {
    /// The summary of `r`, the requirements report of `model`.
    pub fn new(model: &Model, r: &RequirementsReport) -> Self {
        Self {
            physics: super::physics_names(model),
            name: model.name.clone(),
            passed: r.failed().next().is_none(),
            requirements: r
                .outcomes
                .iter()
                .map(|o| OutcomeReport {
                    key: o.key,
                    value: o.value,
                    limit: o.limit,
                    unit: o.unit,
                    margin: o.margin,
                    relative_margin: o.relative_margin(),
                    passed: o.passed,
                    detail: o.detail.clone(),
                })
                .collect(),
            quasi_static_load: r.load.map(|l| LoadReport {
                wrench: l.wrench.into(),
                leg_forces_n: l.leg_forces_n,
                leg_deflections_m: l.leg_deflections_m,
            }),
        }
    }
}
