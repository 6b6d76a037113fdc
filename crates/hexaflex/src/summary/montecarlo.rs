//! `hexaflex montecarlo --json`: `{ samples, failed_samples, seed, threads, frequencies: [{
//! mode, mean_hz, std_hz, min_hz, max_hz, percentiles: { "p5": ... } }], worst, failed_example,
//! failures_by_kind, tolerances, nominal_frequencies_hz, physics, path }`. The same for a given
//! seed whatever the number of threads, except `threads` itself.
//!
//! `frequencies` and `nominal_frequencies_hz` have one entry per mode: the six of a fixed base,
//! the whole model's flexible modes on a free base (`physics` names `free base`, and
//! `appendages` when there are any; `path` is then `general`). `worst.mode_shapes` holds one
//! vector per mode: over the platform's six DOFs `x .. rz` on a fixed base, over `worst.dofs`
//! (the whole model's DOFs, present on a free base only, so that a fixed base's object is what
//! it always was) on a free one.

use serde::Serialize;
use serde_json::{Map, Value, json};

use crate::Model;
use crate::fast::SampleParameters;
use crate::model::Base;
use crate::uncertainty::{FAILURE_KINDS, MonteCarlo, Summary};

/// The sampled parameters of one sample, for JSON.
#[derive(Serialize)]
struct Parameters {
    leg_stiffness_n_per_m: [f64; 6],
    leg_lengths_m: [f64; 6],
    base_points_m: [[f64; 3]; 6],
    platform_points_m: [[f64; 3]; 6],
    mass_kg: f64,
    inertia_kg_m2: [[f64; 3]; 3],
    center_of_mass_m: [f64; 3],
}

impl Parameters {
    fn of(p: &SampleParameters) -> Self {
        let [xx, yy, zz, xy, xz, yz] = p.inertia_kg_m2;
        Self {
            leg_stiffness_n_per_m: p.leg_stiffness_n_per_m,
            leg_lengths_m: p.leg_lengths_m,
            base_points_m: p.base_points_m,
            platform_points_m: p.platform_points_m,
            mass_kg: p.mass_kg,
            inertia_kg_m2: [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]],
            center_of_mass_m: p.center_of_mass_m,
        }
    }
}

/// A percentile's JSON key: `p5`, `p99.9`.
fn percentile_key(p: f64) -> String {
    format!("p{p}")
}

/// The `--json` object of a run of `mc` on `model` (see the module doc).
pub fn report(s: &Summary, model: &Model, mc: &MonteCarlo) -> Value {
    let frequencies: Vec<Value> = s
        .frequencies
        .iter()
        .map(|f| {
            let percentiles: Map<String, Value> = f
                .percentiles
                .iter()
                .map(|&(p, v)| (percentile_key(p), json!(v)))
                .collect();
            json!({
                "mode": f.mode,
                "mean_hz": f.mean_hz,
                "std_hz": f.std_hz,
                "min_hz": f.min_hz,
                "max_hz": f.max_hz,
                "percentiles": percentiles,
            })
        })
        .collect();
    let worst = s.worst.as_ref().map(|w| {
        let mut worst = json!({
            "sample": w.index,
            "criterion": "lowest first natural frequency",
            "frequencies_hz": w.result.frequencies_hz,
            "mode_shapes": w.result.shapes,
            "parameters": Parameters::of(&w.parameters),
        });
        if let Base::Free(_) = model.base {
            worst["dofs"] = json!(s.dofs);
        }
        worst
    });
    let failed_example = s.first_failure.as_ref().map(|f| {
        json!({
            "sample": f.index,
            "kind": FAILURE_KINDS[f.result.kind()],
            "reason": f.result.to_string(),
            "parameters": Parameters::of(&f.parameters),
        })
    });
    let by_kind: Map<String, Value> = FAILURE_KINDS
        .iter()
        .zip(s.failures_by_kind)
        .map(|(k, n)| (k.to_string(), json!(n)))
        .collect();
    json!({
        "samples": s.samples,
        "failed_samples": s.failed_samples,
        "seed": s.seed,
        "threads": s.threads,
        "frequencies": frequencies,
        "worst": worst,
        "failed_example": failed_example,
        "failures_by_kind": by_kind,
        "tolerances": s.tolerances,
        "nominal_frequencies_hz": s.nominal_frequencies_hz,
        "physics": super::physics_names(model),
        "path": if mc.is_general() { "general" } else { "fast" },
    })
}
