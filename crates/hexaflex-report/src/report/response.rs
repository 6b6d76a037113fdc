//! The time-response figure of one Table A2 case, like the paper's Figs. 4-7: the analytic
//! response of the equivalent model (`hexaflex::verification::analytic_response`, the sums of
//! (decaying) sines of Eqs. 11-18), the verification simulation (the linear two-body model
//! integrated in time, `hexaflex::verification`) and the validation simulation (the nonlinear
//! multibody model integrated by RKMK4, `hexaflex::validation`) overlaid on one output DOF; each
//! simulation's residual, simulation minus analytic at its own samples, below on its own scale.
//!
//! With a free base every curve is the platform's motion relative to the base (the validation's
//! output; for the analytic response and the verification, platform DOF minus base DOF), which
//! carries no rigid-body drift.

use anyhow::{Context, Result, bail};
use hexaflex::Model;
use hexaflex::dof::{DOF_NAMES, Dof, LOAD_NAMES};
use hexaflex::response::ImpulseResponse;
use hexaflex::system::LinearSystem;
use hexaflex::validation::Validation;
use hexaflex::verification::{Verification, analytic_response};
use nalgebra::DVector;

use super::html::fixed;
use crate::plot::response::{Curve, ResponsePlot, Simulated};
use crate::plot::{self, Figure};

/// The simulations available to draw (either may be missing: not run, or unable to run).
pub struct Simulations<'a> {
    /// The verification, with its time series kept.
    pub verification: Option<&'a Verification>,
    /// The validation, with its trajectories kept.
    pub validation: Option<&'a Validation>,
}

/// Fails with the outputs that do respond when `input`'s impulse does not move `output`;
/// `moves(dof)` says whether it moves DOF `dof`.
pub fn require_response(input: usize, output: usize, moves: impl Fn(usize) -> bool) -> Result<()> {
    if moves(output) {
        return Ok(());
    }
    let name = DOF_NAMES[output];
    bail!(
        "--output {name}: the {} impulse does not move {name} (outputs with a response: {})",
        LOAD_NAMES[input],
        (0..6)
            .filter(|&d| moves(d))
            .map(|d| DOF_NAMES[d])
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// The analytic value of platform DOF `dof` at `t` (relative to the base when it is free).
fn analytic_value(response: &ImpulseResponse, dof: usize, free: bool, t: f64) -> f64 {
    let sum = |d: usize| response.terms(d).iter().map(|x| x.value(t)).sum::<f64>();
    if free {
        sum(dof) - sum(dof + 6)
    } else {
        sum(dof)
    }
}

/// The figure of `input`'s impulse (`impulse` N s or N m s) on output `dof`, with whichever of
/// `sims` ran for that input.
pub fn figure(
    model: &Model,
    impulse: f64,
    sims: &Simulations<'_>,
    (input, dof): (usize, usize),
) -> Result<Figure> {
    let system = LinearSystem::of_model(model);
    let free = system.len() == 12;
    let modes = system.modes().context("modal analysis")?;
    let mut w = DVector::zeros(system.len());
    w[input] = impulse;
    let response = analytic_response(&system, &modes, &w).context("analytic response")?;
    require_response(input, dof, |d| {
        !response.terms(d).is_empty() || (free && !response.terms(d + 6).is_empty())
    })?;
    let out = DOF_NAMES[dof];
    let input_name = LOAD_NAMES[input];
    let mut simulations = Vec::new();
    let mut notes = Vec::new();
    if let Some(v) = sims.verification
        && let Some(series) = v
            .cases
            .iter()
            .find(|c| c.input_index == input)
            .and_then(|c| c.series.as_ref())
    {
        let index = |name: &str| series.dofs.iter().position(|d| d == name);
        let platform = index(out).context("the verification series has no such DOF")?;
        let base = if free {
            index(&Dof::BASE[dof].name())
        } else {
            None
        };
        let points: Vec<(f64, f64)> = series
            .times_s
            .iter()
            .enumerate()
            .map(|(k, &t)| {
                let x = series.displacements[platform][k];
                (t, base.map_or(x, |b| x - series.displacements[b][k]))
            })
            .collect();
        notes.push(format!(
            "verification: linear two-body model, {} at {} µs",
            v.integrator,
            fixed(1e6 * v.step_s, 3)
        ));
        simulations.push(simulated(
            format!("verification: linear two-body model ({})", v.integrator),
            points,
            |t| analytic_value(&response, dof, free, t),
        ));
    }
    if let Some(v) = sims.validation
        && let Some(t) = v
            .impulse_cases
            .iter()
            .find(|c| c.input == input_name)
            .and_then(|c| c.trajectory.as_ref())
    {
        let points: Vec<(f64, f64)> = t
            .displacements
            .iter()
            .enumerate()
            .map(|(k, x)| (k as f64 * t.sample_interval_s, x[dof]))
            .collect();
        notes.push(format!(
            "validation: nonlinear multibody model, {} at {} µs",
            v.run.integrator.to_uppercase(),
            fixed(1e6 * v.run.step_s, 3)
        ));
        simulations.push(simulated(
            format!(
                "validation: nonlinear multibody model ({})",
                v.run.integrator
            ),
            points,
            |t| analytic_value(&response, dof, free, t),
        ));
    }
    if simulations.is_empty() {
        bail!("no simulation of the {input_name} impulse to draw");
    }
    // The analytic curve at the densest simulation's samples.
    let times: Vec<f64> = simulations
        .iter()
        .max_by_key(|s| s.curve.points.len())
        .map(|s| s.curve.points.iter().map(|p| p.0).collect())
        .unwrap_or_default();
    let analytic = times
        .iter()
        .map(|&t| (t, analytic_value(&response, dof, free, t)))
        .collect();
    let unit_in = if input < 3 { "N s" } else { "N m s" };
    let fig = plot::response::figure(&ResponsePlot {
        title: format!(
            "{}: {out} response to an {input_name} impulse{}",
            model.name,
            if free { ", relative to the base" } else { "" }
        ),
        subtitle: format!("Impulse {impulse} {unit_in} at t = 0; {}", notes.join("; ")),
        output: out,
        rotation: dof >= 3,
        analytic: Curve {
            label: "analytic (equivalent stiffness model)".into(),
            points: analytic,
        },
        simulations,
    })?;
    Ok(Figure {
        name: format!("response-{input_name}-{out}"),
        ..fig
    })
}

/// A simulated curve and its residual against `analytic(t)`.
fn simulated(label: String, points: Vec<(f64, f64)>, analytic: impl Fn(f64) -> f64) -> Simulated {
    let residual = points.iter().map(|&(t, x)| (t, x - analytic(t))).collect();
    Simulated {
        curve: Curve { label, points },
        residual,
    }
}
