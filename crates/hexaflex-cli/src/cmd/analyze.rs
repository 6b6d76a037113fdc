//! `hexaflex analyze`: the core model of a hexapod, as text or JSON.

use std::fmt::Write;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args as ClapArgs;
use hexaflex::contributions::{FrequencyContributions, frequency_contributions};
use hexaflex::damping::DampedMode;
use hexaflex::leg::beam::BeamTheory;
use hexaflex::leg::joint::{Joint, Rotational};
use hexaflex::leg::{LegElastic, LegProperties, ModalProvenance, Strut};
use hexaflex::math::Mat6;
use hexaflex::preload::{buckling_load_n, gravity_effect};
use hexaflex::response::{INPUT_NAMES, TABLE_A2_IMPULSE, Term};
use hexaflex::stiffness::DOF_NAMES;
use hexaflex::{Analysis, Model};
use serde::Serialize;

use crate::load::{Loaded, load};

use crate::output::emit;
use crate::table::{matrix6, sci};

/// Arguments of `hexaflex analyze`.
#[derive(ClapArgs)]
pub struct Args {
    /// Model file (TOML). Without one, the paper's built-in case study.
    pub model: Option<PathBuf>,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Impulse of each Table A2 case (N s for forces, N m s for torques).
    #[arg(long, default_value_t = TABLE_A2_IMPULSE, value_parser = positive_f64)]
    pub impulse: f64,
    /// Print no warnings.
    #[arg(long, short)]
    pub quiet: bool,
    /// Take the struts massless (the paper's pure equivalent model) even when the model gives
    /// `[legs.strut]` masses.
    #[arg(long)]
    pub massless_legs: bool,
}

/// The model a command analyses: the loaded one, or with massless struts under
/// `--massless-legs`.
pub fn analysed_model(loaded: &mut Loaded, massless_legs: bool) {
    if massless_legs {
        loaded.model = loaded.model.with_massless_legs();
    }
}

/// The physics names of a model, for every command's JSON (`"physics"`).
pub fn physics_names(model: &Model) -> Vec<&'static str> {
    model.physics().iter().map(|p| p.name()).collect()
}

/// A clap value parser for a positive, finite number.
pub fn positive_f64(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("must be a positive finite number (got {s})"))
    }
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    let mut loaded = load(args.model.as_deref(), args.quiet)?;
    analysed_model(&mut loaded, args.massless_legs);
    let analysis = Analysis::try_new(&loaded.model, args.impulse).context("modal analysis")?;
    let report = Report::try_new(&loaded, &analysis, args.impulse)?;
    // Through the one stdout writer: a closed pipe (`| head`) ends the command quietly.
    // No NaN or infinity reaches the output, in either form.
    crate::finite::check(&report)?;
    if args.json {
        emit(None, &crate::output::json(&report)?)
    } else {
        emit(None, &text(&loaded, &report))
    }
}

/// The JSON shape of `analyze --json`.
#[derive(Serialize)]
pub struct Report {
    name: String,
    source: String,
    /// What the linear model includes.
    physics: Vec<&'static str>,
    units: Units,
    reference_point: [f64; 3],
    geometry: GeometryReport,
    leg_stiffness_n_per_m: [f64; 6],
    stiffness: [[f64; 6]; 6],
    mass_matrix: [[f64; 6]; 6],
    frequencies_hz: Vec<f64>,
    /// The frequencies with massless struts (the paper's equivalent model), when the struts
    /// have mass.
    #[serde(skip_serializing_if = "Option::is_none")]
    massless_leg_frequencies_hz: Option<Vec<f64>>,
    mode_shapes: Vec<Vec<f64>>,
    impulse_responses: Vec<ImpulseReport>,
    /// Each leg's model beyond the axial term, its axial force, damper and loss factor.
    leg_physics: Vec<LegReport>,
    /// The frequencies of the axial terms alone and what bending, joints and preload add.
    frequency_contributions: FrequencyContributions,
    /// The 1 g ground test against 0 g flight, with gravity.
    #[serde(skip_serializing_if = "Option::is_none")]
    gravity: Option<GravityReport>,
    /// `C` at the reference point, when the model is damped.
    #[serde(skip_serializing_if = "Option::is_none")]
    damping_matrix: Option<[[f64; 6]; 6]>,
    /// The damped modes in the order of the natural frequencies, when the model is damped.
    #[serde(skip_serializing_if = "Option::is_none")]
    damped_modes: Option<Vec<DampedMode>>,
}

#[derive(Serialize)]
struct LegReport {
    model: String,
    axial_stiffness_n_per_m: f64,
    tension_n: f64,
    damping_n_s_per_m: f64,
    loss_factor: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    buckling_load_n: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    modal_summary: Option<ModalProvenance>,
}

#[derive(Serialize)]
struct GravityReport {
    gravity_m_per_s2: [f64; 3],
    ground_leg_tensions_n: [f64; 6],
    ground_frequencies_hz: Vec<f64>,
    /// The springback to the relaxed 0 g pose: translation (m) of the reference point.
    flight_springback_translation_m: [f64; 3],
    /// ... and rotation vector (rad).
    flight_springback_rotation_rad: [f64; 3],
    /// At the relaxed 0 g pose.
    flight_frequencies_hz: Vec<f64>,
    flight_minus_ground_hz: Vec<f64>,
    /// Had the platform stayed at the 1 g pose.
    flight_at_ground_pose_frequencies_hz: Vec<f64>,
}

#[derive(Serialize)]
struct Units {
    length: &'static str,
    angle: &'static str,
    dof_order: [&'static str; 6],
    stiffness: &'static str,
    mass_matrix: &'static str,
    impulse: &'static str,
    mode_shapes: &'static str,
    damping_matrix: &'static str,
    decay_rate: &'static str,
    tension: &'static str,
}

const UNITS: Units = Units {
    length: "m",
    angle: "rad",
    dof_order: DOF_NAMES,
    stiffness: "N/m (translation block), N/rad and N m/m (coupling), N m/rad (rotation block)",
    mass_matrix: "kg, kg m, kg m^2 by block",
    impulse: "N s for forces, N m s for torques",
    mode_shapes: "mass-normalised (Phi^T M Phi = I), one vector per mode in DOF order",
    damping_matrix: "N s/m (translation block), N s/rad and N m s/m (coupling), N m s/rad (rotation block)",
    decay_rate: "1/s: terms are exp(-decay_rate t) (amplitude sin(2 pi f t) + cos_amplitude cos(2 pi f t))",
    tension: "N, tension positive",
};

#[derive(Serialize)]
struct GeometryReport {
    kind: &'static str,
    /// The 6-3 quantities of Eqs. 1-5, for a six-three geometry.
    derived: Option<Derived>,
    base_points: [[f64; 3]; 6],
    platform_points: [[f64; 3]; 6],
    leg_lengths_m: [f64; 6],
    leg_directions: [[f64; 3]; 6],
}

#[derive(Serialize)]
struct Derived {
    platform_radius_m: f64,
    base_radius_m: f64,
    base_angle_deg: f64,
    leg_length_m: f64,
    bipod_base_length_m: f64,
    bipod_angle_deg: f64,
    offset_m: f64,
    height_m: f64,
    leg_angle_deg: f64,
}

#[derive(Serialize)]
struct ImpulseReport {
    input: &'static str,
    impulse: f64,
    outputs: Vec<OutputReport>,
}

#[derive(Serialize)]
struct OutputReport {
    dof: &'static str,
    terms: Vec<TermReport>,
}

/// One term as JSON: with damping, every term carries its `decay_rate` (1/s).
#[derive(Serialize)]
struct TermReport {
    frequency_hz: f64,
    amplitude: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    decay_rate: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    cos_amplitude: Option<f64>,
}

impl TermReport {
    fn new(t: &Term, damped: bool) -> Self {
        Self {
            frequency_hz: t.frequency_hz,
            amplitude: t.amplitude,
            decay_rate: damped.then_some(t.decay_rate_per_s),
            cos_amplitude: (t.cos_amplitude != 0.0).then_some(t.cos_amplitude),
        }
    }
}

/// A joint in words.
fn describe_joint(j: &Joint) -> String {
    let r = |x: &Rotational| match x {
        Rotational::Rigid => "rigid".to_string(),
        Rotational::Spring { n_m_per_rad } if *n_m_per_rad == 0.0 => "free".to_string(),
        Rotational::Spring { n_m_per_rad } => format!("{n_m_per_rad:.3e}"),
    };
    if *j == Joint::RIGID {
        "clamped".into()
    } else if *j == Joint::SPHERICAL {
        "spherical".into()
    } else {
        format!(
            "flexure {} / {} N m/rad (bending / torsion)",
            r(&j.bending),
            r(&j.torsion)
        )
    }
}

/// A leg's model in words.
fn describe_leg(p: &LegProperties) -> String {
    match &p.elastic {
        LegElastic::AxialOnly => "axial strut, spherical joints".into(),
        LegElastic::Chain(c) => {
            let strut = match c.strut() {
                Strut::Rigid => "rigid strut".to_string(),
                Strut::Beam(b) => match b.theory() {
                    BeamTheory::EulerBernoulli => "Euler-Bernoulli beam".to_string(),
                    BeamTheory::Timoshenko { shear_coefficient } => {
                        format!("Timoshenko beam (kappa {shear_coefficient:.4})")
                    }
                },
            };
            format!(
                "{strut}; base {}; platform {}",
                describe_joint(c.base()),
                describe_joint(c.platform())
            )
        }
        LegElastic::Matrix {
            matrix,
            modal: None,
        } => {
            let h = matrix.point_m();
            format!("6x6 leg matrix given at [{}, {}, {}] m", h.x, h.y, h.z)
        }
        LegElastic::Matrix { modal: Some(m), .. } => format!(
            "modal summary: axial mode {} at {:.2} Hz retains {:.1}% of the axial mass",
            m.mode,
            m.frequency_hz,
            100.0 * m.retained_fraction
        ),
    }
}

fn rows(m: &Mat6) -> [[f64; 6]; 6] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

impl Report {
    fn try_new(loaded: &Loaded, a: &Analysis, impulse: f64) -> Result<Self> {
        let model: &Model = &loaded.model;
        let g = &model.geometry;
        let derived = g.six_three().map(|(p, d)| Derived {
            platform_radius_m: p.platform_radius_m,
            base_radius_m: p.base_radius_m,
            base_angle_deg: p.base_angle_rad.to_degrees(),
            leg_length_m: p.leg_length_m,
            bipod_base_length_m: d.bipod_base_length_m,
            bipod_angle_deg: d.bipod_angle_rad.to_degrees(),
            offset_m: d.offset_m,
            height_m: d.height_m,
            leg_angle_deg: d.leg_angle_rad.to_degrees(),
        });
        let legs = g.legs();
        let damped = a.damped_modes.is_some();
        let tensions = model.leg_tensions_n();
        let leg_physics = (0..6)
            .map(|i| {
                let p = &model.legs[i];
                LegReport {
                    model: describe_leg(p),
                    axial_stiffness_n_per_m: p.axial.stiffness_n_per_m(legs[i].length_m),
                    tension_n: tensions[i],
                    damping_n_s_per_m: p.damping_n_s_per_m,
                    loss_factor: p.loss_factor,
                    buckling_load_n: buckling_load_n(model, i).map(|(p, _)| p),
                    modal_summary: match &p.elastic {
                        LegElastic::Matrix { modal, .. } => *modal,
                        _ => None,
                    },
                }
            })
            .collect();
        let frequency_contributions =
            frequency_contributions(model).context("frequency contributions")?;
        let gravity = gravity_effect(model)
            .context("ground test and flight")?
            .map(|e| GravityReport {
                gravity_m_per_s2: e.gravity_m_per_s2.into(),
                ground_leg_tensions_n: e.ground_tensions_n,
                ground_frequencies_hz: e.ground_hz.iter().copied().collect(),
                flight_springback_translation_m: [
                    e.springback[0],
                    e.springback[1],
                    e.springback[2],
                ],
                flight_springback_rotation_rad: [e.springback[3], e.springback[4], e.springback[5]],
                flight_frequencies_hz: e.flight_hz.iter().copied().collect(),
                flight_minus_ground_hz: e.difference_hz().iter().copied().collect(),
                flight_at_ground_pose_frequencies_hz: e
                    .flight_at_ground_pose_hz
                    .iter()
                    .copied()
                    .collect(),
            });
        let massless_leg_frequencies_hz = if model.has_strut_mass() {
            let m = model.with_massless_legs();
            let a = m.assembled();
            let modes = hexaflex::modes::Modes::try_new(
                &hexaflex::math::to_dynamic(&a.stiffness),
                &hexaflex::math::to_dynamic(&a.mass),
            )
            .context("massless-leg modes")?;
            Some(modes.frequencies_hz().iter().copied().collect())
        } else {
            None
        };
        Ok(Self {
            name: model.name.clone(),
            source: loaded.origin(),
            physics: physics_names(model),
            massless_leg_frequencies_hz,
            units: UNITS,
            reference_point: model.reference_m.into(),
            geometry: GeometryReport {
                kind: if derived.is_some() {
                    "six-three"
                } else {
                    "points"
                },
                derived,
                base_points: legs.map(|l| l.base_point_m.into()),
                platform_points: legs.map(|l| l.platform_point_m.into()),
                leg_lengths_m: legs.map(|l| l.length_m),
                leg_directions: legs.map(|l| l.unit.into()),
            },
            leg_stiffness_n_per_m: model.axial_stiffnesses_n_per_m(),
            stiffness: rows(&a.stiffness.matrix),
            mass_matrix: rows(&a.mass_matrix),
            frequencies_hz: a.modes.frequencies_hz().iter().copied().collect(),
            mode_shapes: a
                .modes
                .shapes()
                .column_iter()
                .map(|c| c.iter().copied().collect())
                .collect(),
            impulse_responses: a
                .table_a2
                .iter()
                .enumerate()
                .map(|(k, r)| ImpulseReport {
                    input: INPUT_NAMES[k],
                    impulse,
                    outputs: (0..6)
                        .map(|d| OutputReport {
                            dof: DOF_NAMES[d],
                            terms: r
                                .terms(d)
                                .iter()
                                .map(|t| TermReport::new(t, damped))
                                .collect(),
                        })
                        .collect(),
                })
                .collect(),
            leg_physics,
            frequency_contributions,
            gravity,
            damping_matrix: damped.then(|| rows(&a.damping_matrix)),
            damped_modes: a.damped_modes.clone(),
        })
    }
}

/// Entries below this fraction of a matrix's largest are round-off and shown as 0 in text.
const SHOW_AS_ZERO: f64 = 1e-12;

fn cleaned(m: &[[f64; 6]; 6]) -> Mat6 {
    let max = m.iter().flatten().fold(0.0_f64, |a, v| a.max(v.abs()));
    Mat6::from_fn(|i, j| {
        if m[i][j].abs() < SHOW_AS_ZERO * max {
            0.0
        } else {
            m[i][j]
        }
    })
}

fn text(loaded: &Loaded, r: &Report) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "{}\n  model: {}\n", r.name, loaded.origin());
    if let Some(d) = &r.geometry.derived {
        let _ = writeln!(o, "Geometry (6-3 hexapod, Eqs. 1-5)");
        let rows = [
            ("r_P", "platform radius", d.platform_radius_m * 1e3, "mm"),
            ("r_B", "base radius", d.base_radius_m * 1e3, "mm"),
            ("beta", "base angle", d.base_angle_deg, "deg"),
            ("l", "leg length", d.leg_length_m * 1e3, "mm"),
            (
                "s",
                "bipod base length (Eq. 1)",
                d.bipod_base_length_m * 1e3,
                "mm",
            ),
            (
                "alpha",
                "bipod angle at the platform (Eq. 2)",
                d.bipod_angle_deg,
                "deg",
            ),
            (
                "d",
                "bipod middle to platform radius (Eq. 3)",
                d.offset_m * 1e3,
                "mm",
            ),
            (
                "h",
                "platform height above the base (Eq. 4)",
                d.height_m * 1e3,
                "mm",
            ),
            (
                "gamma",
                "leg angle from the vertical (Eq. 5)",
                d.leg_angle_deg,
                "deg",
            ),
        ];
        for (sym, what, v, unit) in rows {
            let _ = writeln!(o, "  {sym:<6} {what:<42} {v:>10.4} {unit}");
        }
        o.push('\n');
    }
    let _ = writeln!(o, "Attachment points (m, platform frame) and legs");
    let _ = writeln!(
        o,
        "  leg {:>9} {:>9} {:>9}   {:>9} {:>9} {:>9}   {:>10} {:>13}",
        "base x", "y", "z", "platf. x", "y", "z", "length m", "k_axial N/m"
    );
    for i in 0..6 {
        let (b, p) = (r.geometry.base_points[i], r.geometry.platform_points[i]);
        let _ = writeln!(
            o,
            "  {:>3} {:>9.5} {:>9.5} {:>9.5}   {:>9.5} {:>9.5} {:>9.5}   {:>10.6} {:>13.6e}",
            i + 1,
            b[0],
            b[1],
            b[2],
            p[0],
            p[1],
            p[2],
            r.geometry.leg_lengths_m[i],
            r.leg_stiffness_n_per_m[i]
        );
    }
    leg_physics_text(&mut o, loaded, r);
    let p = r.reference_point;
    let _ = writeln!(
        o,
        "\nStiffness K at the reference point [{}, {}, {}] m, platform frame (N/m, N/rad, N m/rad)",
        p[0], p[1], p[2]
    );
    o.push_str(&matrix6(&cleaned(&r.stiffness), &DOF_NAMES));
    let _ = writeln!(
        o,
        "\nMass matrix M at the reference point (kg, kg m, kg m^2)"
    );
    o.push_str(&matrix6(&cleaned(&r.mass_matrix), &DOF_NAMES));
    let _ = writeln!(
        o,
        "\nNatural modes (mass-normalised shapes, columns in DOF order)"
    );
    let _ = write!(o, "  mode  frequency Hz");
    for d in DOF_NAMES {
        let _ = write!(o, "{d:>12}");
    }
    o.push('\n');
    for (j, f) in r.frequencies_hz.iter().enumerate() {
        let _ = write!(o, "  {:>4} {:>13.4}", j + 1, f);
        let shape = &r.mode_shapes[j];
        let max = shape.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        for v in shape {
            o.push_str(&sci(if v.abs() < SHOW_AS_ZERO * max {
                0.0
            } else {
                *v
            }));
        }
        o.push('\n');
    }
    strut_mass_text(&mut o, r);
    contributions_text(&mut o, r);
    gravity_text(&mut o, r);
    damping_text(&mut o, r);
    let impulse = r.impulse_responses.first().map_or(0.0, |i| i.impulse);
    let with_cos = r
        .impulse_responses
        .iter()
        .flat_map(|c| &c.outputs)
        .flat_map(|x| &x.terms)
        .any(|t| t.cos_amplitude.is_some());
    if r.damped_modes.is_none() {
        let _ = writeln!(
            o,
            "\nImpulse responses (Table A2): x_i(t) = sum of amplitude * sin(2 pi f t); impulse {impulse} N s or N m s"
        );
        let _ = writeln!(
            o,
            "  input  output  {:>14} {:>14}",
            "frequency Hz", "amplitude"
        );
    } else if with_cos {
        let _ = writeln!(
            o,
            "\nImpulse responses (Table A2): x_i(t) = sum of exp(-decay t) (amplitude sin(2 pi f t) + cos amplitude cos(2 pi f t)); impulse {impulse} N s or N m s"
        );
        let _ = writeln!(
            o,
            "  input  output  {:>14} {:>12} {:>14} {:>16}",
            "frequency Hz", "decay 1/s", "amplitude", "cos amplitude"
        );
    } else {
        let _ = writeln!(
            o,
            "\nImpulse responses (Table A2): x_i(t) = sum of amplitude * exp(-decay t) sin(2 pi f t); impulse {impulse} N s or N m s"
        );
        let _ = writeln!(
            o,
            "  input  output  {:>14} {:>12} {:>14}",
            "frequency Hz", "decay 1/s", "amplitude"
        );
    }
    for case in &r.impulse_responses {
        for out in case.outputs.iter().filter(|x| !x.terms.is_empty()) {
            let unit = if out.dof.starts_with('r') { "rad" } else { "m" };
            for t in &out.terms {
                match t.decay_rate {
                    None => {
                        let _ = writeln!(
                            o,
                            "  {:<6} {:<6}  {:>14.4} {:>14.6e} {unit}",
                            case.input, out.dof, t.frequency_hz, t.amplitude
                        );
                    }
                    Some(decay) => {
                        let cos = match (with_cos, t.cos_amplitude) {
                            (false, _) => String::new(),
                            (true, None) => format!(" {:>16}", "0"),
                            (true, Some(b)) => format!(" {b:>16.6e}"),
                        };
                        let _ = writeln!(
                            o,
                            "  {:<6} {:<6}  {:>14.4} {:>12.4} {:>14.6e}{cos} {unit}",
                            case.input, out.dof, t.frequency_hz, decay, t.amplitude
                        );
                    }
                }
            }
        }
    }
    o
}

/// The legs' physics beyond the axial term, when a leg has any (or is loaded or damped).
fn leg_physics_text(o: &mut String, loaded: &Loaded, r: &Report) {
    let model = &loaded.model;
    let plain = model.legs.iter().all(|l| {
        l.elastic == LegElastic::AxialOnly && l.damping_n_s_per_m == 0.0 && l.loss_factor == 0.0
    }) && !model.is_loaded();
    if plain {
        return;
    }
    let _ = writeln!(o, "\nLeg physics (tension positive)");
    let _ = writeln!(
        o,
        "  leg {:>12} {:>12} {:>11} {:>13}  model",
        "tension N", "damper N s/m", "loss factor", "buckling N"
    );
    for (i, l) in r.leg_physics.iter().enumerate() {
        let buckling = l
            .buckling_load_n
            .map_or_else(|| "-".to_string(), |b| format!("{b:.4e}"));
        let _ = writeln!(
            o,
            "  {:>3} {:>12.4e} {:>12.4e} {:>11.4} {:>13}  {}",
            i + 1,
            l.tension_n,
            l.damping_n_s_per_m,
            l.loss_factor,
            buckling,
            l.model
        );
    }
}

/// The massless-leg (paper's) against the with-strut frequencies, when the struts have mass.
fn strut_mass_text(o: &mut String, r: &Report) {
    let Some(f0) = &r.massless_leg_frequencies_hz else {
        return;
    };
    let _ = writeln!(
        o,
        "\nStrut mass: massless legs (the paper's equivalent model) against with struts (--massless-legs drops them)"
    );
    let _ = writeln!(
        o,
        "  mode  {:>16} {:>16} {:>12}",
        "massless Hz", "with struts Hz", "change"
    );
    for (j, (a, b)) in f0.iter().zip(&r.frequencies_hz).enumerate() {
        let _ = writeln!(
            o,
            "  {:>4}  {:>16.4} {:>16.4} {:>+11.4}%",
            j + 1,
            a,
            b,
            100.0 * (b - a) / a
        );
    }
}

/// The 1 g ground test against 0 g flight, when the model has gravity.
fn gravity_text(o: &mut String, r: &Report) {
    if let Some(g) = &r.gravity {
        let v = g.gravity_m_per_s2;
        let _ = writeln!(
            o,
            "\nGround test (gravity [{}, {}, {}] m/s^2) against flight (0 g, at the relaxed pose)",
            v[0], v[1], v[2]
        );
        let (t, r) = (
            g.flight_springback_translation_m,
            g.flight_springback_rotation_rad,
        );
        let _ = writeln!(
            o,
            "  springback to 0 g: translation [{:.4e}, {:.4e}, {:.4e}] m, rotation [{:.4e}, {:.4e}, {:.4e}] rad",
            t[0], t[1], t[2], r[0], r[1], r[2]
        );
        let _ = writeln!(
            o,
            "  mode  {:>13} {:>13} {:>20}",
            "ground Hz", "flight Hz", "flight - ground Hz"
        );
        for j in 0..g.ground_frequencies_hz.len() {
            let _ = writeln!(
                o,
                "  {:>4}  {:>13.6} {:>13.6} {:>+20.4e}",
                j + 1,
                g.ground_frequencies_hz[j],
                g.flight_frequencies_hz[j],
                g.flight_minus_ground_hz[j]
            );
        }
    }
}

/// What bending, joints and preload add to each frequency, when anything does.
fn contributions_text(o: &mut String, r: &Report) {
    let c = &r.frequency_contributions;
    if !c.beyond_axial() {
        return;
    }
    let _ = writeln!(
        o,
        "\nStiffness contributions to the natural frequencies (Hz; parts added in turn)"
    );
    let _ = writeln!(
        o,
        "  mode {:>12} {:>12} {:>12} {:>12} {:>12}",
        "axial", "+bending", "+joints", "+preload", "total"
    );
    for (j, total) in c.total_hz().iter().enumerate() {
        let inc = |x: f64| {
            if x == 0.0 {
                format!("{:>12}", "0")
            } else {
                format!("{x:>+12.4e}")
            }
        };
        let _ = writeln!(
            o,
            "  {:>4} {:>12.4} {} {} {} {:>12.4}",
            j + 1,
            c.axial_hz[j],
            inc(c.bending_hz[j]),
            inc(c.joints_hz[j]),
            inc(c.preload_hz[j]),
            total
        );
    }
}

/// `C` and the damped modes, when the model is damped.
fn damping_text(o: &mut String, r: &Report) {
    let (Some(c), Some(modes)) = (&r.damping_matrix, &r.damped_modes) else {
        return;
    };
    let _ = writeln!(
        o,
        "\nDamping matrix C at the reference point (N s/m, N s/rad, N m s/rad)"
    );
    o.push_str(&matrix6(&cleaned(c), &DOF_NAMES));
    let _ = writeln!(o, "\nDamped modes (in the order of the natural modes)");
    let _ = writeln!(
        o,
        "  mode {:>13} {:>13} {:>14} {:>12}",
        "natural Hz", "damped Hz", "damping ratio", "decay 1/s"
    );
    for (j, m) in modes.iter().enumerate() {
        let _ = writeln!(
            o,
            "  {:>4} {:>13.4} {:>13.4} {:>14.6} {:>12.4}",
            j + 1,
            m.natural_frequency_hz,
            m.frequency_hz,
            m.damping_ratio,
            m.decay_rate_per_s
        );
    }
}
