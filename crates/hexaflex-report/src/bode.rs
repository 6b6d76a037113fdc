//! The frequency-response comparison behind `hexaflex bode`, `hexaflex plot bode` and the
//! report's Bode diagrams: the transfer from one input wrench component to one output DOF of the
//! equivalent model (always) and of the linearised multibody model at each leg-mass ratio (where
//! the multibody model applies; otherwise a note says why), on a log grid that steps around
//! undamped poles; and its figure, with a zoomed panel around one mode.

use anyhow::{Context, Result, anyhow};
use hexaflex::dof::{DOF_NAMES, Dof, LOAD_NAMES, Load, response_unit};
use hexaflex::freqresp::{
    FreqRespError, FrequencyResponse, avoiding_poles, log_grid, transfer_dofs, with_modal_damping,
};
use hexaflex::multibody::strut::with_leg_mass_ratio;
use hexaflex::multibody::{Hexapod, MultibodyError, linearize};
use hexaflex::system::LinearSystem;
use hexaflex::validation::strut_mass_ratios;
use serde::Serialize;

use crate::plot::{self, Figure};

/// The JSON shape of `bode --json`; also what `hexaflex plot bode` draws.
#[derive(Serialize)]
pub struct Report {
    /// The input's name.
    pub input: String,
    /// The output's name.
    pub output: String,
    /// The grid (Hz), undamped poles stepped around.
    pub frequencies_hz: Vec<f64>,
    /// The equivalent model's curve first, then the multibody models'.
    pub curves: Vec<Curve>,
    /// Why curves are missing: the multibody curves of a model the multibody model cannot
    /// carry are left out and this says why (the equivalent model's curve is always drawn).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// One model's frequency response on the grid.
#[derive(Serialize)]
pub struct Curve {
    /// The model (`equivalent model`, `multibody (leg mass ratio 0.01)`).
    pub label: String,
    /// Each strut's mass over the platform's (`None` for the equivalent model).
    pub leg_mass_ratio: Option<f64>,
    /// `|H|` (SI output per input).
    pub magnitude: Vec<f64>,
    /// `20 log10 |H|`.
    pub magnitude_db: Vec<f64>,
    /// `arg H` (deg).
    pub phase_deg: Vec<f64>,
}

/// What to compute: the transfer from `input` to `output` of the equivalent model and of the
/// linearised multibody model at each leg-mass ratio, on a log grid.
pub struct Request<'a> {
    /// A wrench component on the platform (`fx` ... `tz`) or a free base (`base_fx` ...).
    pub input: &'a str,
    /// An output DOF (`x` ... `rz`, `base_x` ...).
    pub output: &'a str,
    /// The leg-mass ratios.
    pub leg_mass_ratios: &'a [f64],
    /// Lowest frequency (Hz).
    pub from_hz: f64,
    /// Highest frequency (Hz).
    pub to_hz: f64,
    /// Log-grid points.
    pub points: usize,
    /// Modal damping added to every mode of every curve (`None`: the model's own).
    pub damping_ratio: Option<f64>,
}

/// The frequency responses of `request` (the one implementation behind `hexaflex bode` and the
/// Bode figures).
pub fn compute(model: &hexaflex::Model, request: &Request<'_>) -> Result<Report> {
    let equivalent = LinearSystem::of_model(model);
    let (input, output) =
        transfer_dofs(&equivalent, request.input, request.output).map_err(|e| match e {
            FreqRespError::UnknownInput(_) => anyhow!("--input: {e}"),
            _ => anyhow!("--output: {e}"),
        })?;
    let grid = log_grid(request.from_hz, request.to_hz, request.points)
        .context("--from-hz/--to-hz/--points")?;
    // The curves' systems: the equivalent model, the model's own struts when they weigh
    // something, then each ratio.
    let mut systems: Vec<(String, Option<f64>, LinearSystem)> =
        vec![("equivalent model".into(), None, equivalent.clone())];
    // Each ratio is checked first, so that a bad --leg-mass-ratio is refused on any model.
    let massive = request
        .leg_mass_ratios
        .iter()
        .map(|&r| with_leg_mass_ratio(model, r).map(|m| (r, m)))
        .collect::<Result<Vec<_>, _>>()
        .context("--leg-mass-ratio")?;
    let mut notes = Vec::new();
    match Hexapod::try_new(model) {
        // The multibody curves where the multibody model applies; the equivalent one always.
        Err(e @ MultibodyError::Unsupported(_)) => {
            notes.push(format!("multibody curves not drawn: {e}"));
        }
        Err(e) => return Err(e).context("multibody model"),
        Ok(hexapod) => {
            let own = strut_mass_ratios(model);
            if own.iter().any(|&r| r > 0.0) {
                let lin = linearize(&hexapod).context("linearisation")?;
                let mean = own.iter().sum::<f64>() / own.len() as f64;
                systems.push((
                    "multibody (model-file struts)".into(),
                    Some(mean),
                    lin.system().clone(),
                ));
            }
            for (r, massive) in &massive {
                let hexapod = Hexapod::try_new(massive).context("multibody model")?;
                let lin = linearize(&hexapod).context("linearisation")?;
                systems.push((
                    format!("multibody (leg mass ratio {r})"),
                    Some(*r),
                    lin.system().clone(),
                ));
            }
        }
    }
    if let Some(z) = request.damping_ratio {
        for s in &mut systems {
            s.2 = with_modal_damping(&s.2, z).context("--damping-ratio")?;
        }
    }
    let mut poles = Vec::new();
    for (label, _, s) in &systems {
        if s.is_undamped() {
            let f = s.modes().with_context(|| format!("{label}: modes"))?;
            poles.extend(f.frequencies_hz().iter().copied());
        }
    }
    let frequencies_hz = avoiding_poles(&grid, &poles);
    let mut curves = Vec::new();
    for (label, ratio, s) in &systems {
        let h = FrequencyResponse::try_new(s, input, output, &frequencies_hz)
            .with_context(|| label.clone())?;
        curves.push(Curve {
            label: label.clone(),
            leg_mass_ratio: *ratio,
            magnitude: h.magnitude(),
            magnitude_db: h.magnitude_db(),
            phase_deg: h.phase_deg(),
        });
    }
    Ok(Report {
        input: request.input.to_string(),
        output: request.output.to_string(),
        frequencies_hz,
        curves,
        notes,
    })
}

/// The unit of `|H|` for this input and output (rigid bodies' names; `SI` for a modal
/// coordinate's).
pub fn unit(input: &str, output: &str) -> &'static str {
    match (input.parse::<Load>(), output.parse::<Dof>()) {
        (Ok(input), Ok(output)) => response_unit(input, output),
        _ => "SI",
    }
}

/// Half-width of the Bode zoom window, as a fraction of the mode's frequency: ±5%, wide enough
/// for the few-percent shifts of strut mass, narrow enough to separate them.
const ZOOM_HALF_WIDTH: f64 = 0.05;

/// Points of the zoom window's own log grid: 2001 over ±5%, a step of 5e-5 relative, half the
/// frequency shift of the smallest strut mass studied (1e-4), so every curve's peak is resolved.
pub const ZOOM_POINTS: usize = 2001;

/// What a Bode figure shows.
pub struct BodeRequest<'a> {
    /// Input index (`fx` ... `tz`).
    pub input: usize,
    /// Output DOF index.
    pub output: usize,
    /// Lowest frequency (Hz).
    pub from_hz: f64,
    /// Highest frequency (Hz).
    pub to_hz: f64,
    /// Points of the log grid.
    pub points: usize,
    /// The frequency (Hz) of the mode to zoom on, if any.
    pub zoom_hz: Option<f64>,
    /// The leg-mass ratios of the multibody curves.
    pub leg_mass_ratios: &'a [f64],
    /// Modal damping added to every curve (`None`: the model's own).
    pub damping_ratio: Option<f64>,
}

/// The zoom window around `centre_hz`: `centre (1 ∓ ZOOM_HALF_WIDTH)` (Hz).
pub fn zoom_window(centre_hz: f64) -> (f64, f64) {
    (
        centre_hz * (1.0 - ZOOM_HALF_WIDTH),
        centre_hz * (1.0 + ZOOM_HALF_WIDTH),
    )
}

/// The Bode figure from `--input` to `--output`: the curves of `hexaflex bode` (the same
/// computation, [`compute`]) on the log grid, and on the zoom window's own
/// grid beside them.
pub fn bode_figure(model: &hexaflex::Model, args: &BodeRequest<'_>) -> Result<Figure> {
    let input = LOAD_NAMES[args.input];
    let output = DOF_NAMES[args.output];
    let request = |from_hz: f64, to_hz: f64, points: usize| Request {
        input,
        output,
        leg_mass_ratios: args.leg_mass_ratios,
        from_hz,
        to_hz,
        points,
        damping_ratio: args.damping_ratio,
    };
    let main = compute(model, &request(args.from_hz, args.to_hz, args.points))?;
    let zoom = match args
        .zoom_hz
        .filter(|f| *f > args.from_hz && *f < args.to_hz)
    {
        Some(centre_hz) => {
            let (lo, hi) = zoom_window(centre_hz);
            let z = compute(model, &request(lo, hi, ZOOM_POINTS))?;
            Some(plot::bode::BodeZoom {
                centre_hz,
                frequencies_hz: z.frequencies_hz,
                magnitudes: z.curves.into_iter().map(|c| c.magnitude).collect(),
            })
        }
        None => None,
    };
    let damping = match args.damping_ratio {
        Some(z) => format!("modal damping {z} on every mode"),
        None if LinearSystem::of_model(model).is_undamped() => {
            "undamped (poles stepped around by 1e-6 relative)".to_string()
        }
        None => "the model's damping".to_string(),
    };
    plot::bode::figure(&plot::bode::BodePlot {
        title: format!("{}: {input} → {output} frequency response", model.name),
        subtitle: if main.notes.is_empty() {
            format!(
                "H(jω) = e_outᵀ (K − ω²M + jωC)⁻¹ e_in of the equivalent model and the linearised multibody model per strut-mass ratio; {damping}; {} log-spaced frequencies",
                args.points
            )
        } else {
            format!(
                "H(jω) = e_outᵀ (K − ω²M + jωC)⁻¹ e_in of the equivalent model; {damping}; {} log-spaced frequencies; {}",
                args.points,
                main.notes.join("; ")
            )
        },
        frequencies_hz: main.frequencies_hz,
        curves: main
            .curves
            .into_iter()
            .map(|c| plot::bode::BodeCurve {
                label: c.label,
                magnitude: c.magnitude,
                phase_deg: c.phase_deg,
            })
            .collect(),
        unit: unit(input, output).to_string(),
        zoom,
        name: format!("bode-{input}-{output}"),
    })
}
