//! `hexaflex analyze`: the core model of a hexapod, as text or JSON.

use std::fmt::Write;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args as ClapArgs;
use hexaflex::math::Mat6;
use hexaflex::response::{INPUT_NAMES, TABLE_A2_IMPULSE, Term};
use hexaflex::stiffness::DOF_NAMES;
use hexaflex::{Analysis, Model};
use serde::Serialize;

use crate::load::{Loaded, load};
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
    let loaded = load(args.model.as_deref(), args.quiet)?;
    let analysis = Analysis::try_new(&loaded.model, args.impulse).context("modal analysis")?;
    let report = Report::new(&loaded, &analysis, args.impulse);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", text(&loaded, &report));
    }
    Ok(())
}

/// The JSON shape of `analyze --json`.
#[derive(Serialize)]
pub struct Report {
    name: String,
    source: String,
    units: Units,
    reference_point: [f64; 3],
    geometry: GeometryReport,
    leg_stiffness_n_per_m: [f64; 6],
    stiffness: [[f64; 6]; 6],
    mass_matrix: [[f64; 6]; 6],
    frequencies_hz: Vec<f64>,
    mode_shapes: Vec<Vec<f64>>,
    impulse_responses: Vec<ImpulseReport>,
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
}

const UNITS: Units = Units {
    length: "m",
    angle: "rad",
    dof_order: DOF_NAMES,
    stiffness: "N/m (translation block), N/rad and N m/m (coupling), N m/rad (rotation block)",
    mass_matrix: "kg, kg m, kg m^2 by block",
    impulse: "N s for forces, N m s for torques",
    mode_shapes: "mass-normalised (Phi^T M Phi = I), one vector per mode in DOF order",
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
    terms: Vec<Term>,
}

fn rows(m: &Mat6) -> [[f64; 6]; 6] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

impl Report {
    fn new(loaded: &Loaded, a: &Analysis, impulse: f64) -> Self {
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
        Self {
            name: model.name.clone(),
            source: loaded.origin(),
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
                            terms: r.terms(d).to_vec(),
                        })
                        .collect(),
                })
                .collect(),
        }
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
    let _ = writeln!(
        o,
        "\nImpulse responses (Table A2): x_i(t) = sum of amplitude * sin(2 pi f t); impulse {} N s or N m s",
        r.impulse_responses.first().map_or(0.0, |i| i.impulse)
    );
    let _ = writeln!(
        o,
        "  input  output  {:>14} {:>14}",
        "frequency Hz", "amplitude"
    );
    for case in &r.impulse_responses {
        for out in case.outputs.iter().filter(|x| !x.terms.is_empty()) {
            let unit = if out.dof.starts_with('r') { "rad" } else { "m" };
            for t in &out.terms {
                let _ = writeln!(
                    o,
                    "  {:<6} {:<6}  {:>14.4} {:>14.6e} {unit}",
                    case.input, out.dof, t.frequency_hz, t.amplitude
                );
            }
        }
    }
    o
}
