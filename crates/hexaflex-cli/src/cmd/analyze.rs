//! `hexaflex analyze`: the core model of a hexapod, as text or JSON (the JSON object is
//! [`hexaflex::summary::analyze::Report`], the Python package's `Analysis.to_dict()`).

use std::fmt::Write;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args as ClapArgs;
use hexaflex::Model;
use hexaflex::dof::{DOF_NAMES, coordinate_units};
use hexaflex::leg::LegElastic;
use hexaflex::math::Mat6;
use hexaflex::response::TABLE_A2_IMPULSE;
use hexaflex::summary::analyze::Report;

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
    hexaflex::summary::physics_names(model)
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
    let (_, report) = hexaflex::summary::analyze::analyze(&loaded, args.impulse)?;
    // Through the one stdout writer: a closed pipe (`| head`) ends the command quietly.
    // No NaN or infinity reaches the output, in either form.
    crate::finite::check(&report)?;
    if args.json {
        emit(None, &crate::output::json(&report)?)
    } else {
        emit(None, &text(&loaded, &report))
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
    let (hexapod_hz, hexapod_shapes) = r
        .held_base
        .as_ref()
        .map_or((&r.frequencies_hz, &r.mode_shapes), |h| {
            (&h.frequencies_hz, &h.mode_shapes)
        });
    let _ = writeln!(
        o,
        "\nNatural modes{} (mass-normalised shapes, columns in DOF order)",
        if r.held_base.is_some() {
            " of the hexapod on a held base (the whole model's below)"
        } else {
            ""
        }
    );
    let _ = write!(o, "  mode  frequency Hz");
    for d in DOF_NAMES {
        let _ = write!(o, "{d:>12}");
    }
    o.push('\n');
    for (j, f) in hexapod_hz.iter().enumerate() {
        let _ = write!(o, "  {:>4} {:>13.4}", j + 1, f);
        let shape = &hexapod_shapes[j];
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
    whole_model_text(&mut o, r);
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
            "\nImpulse responses (Table A2{}): x_i(t) = sum of amplitude * sin(2 pi f t); impulse {impulse} N s or N m s",
            held_base(r)
        );
        let _ = writeln!(
            o,
            "  input  output  {:>14} {:>14}",
            "frequency Hz", "amplitude"
        );
    } else if with_cos {
        let _ = writeln!(
            o,
            "\nImpulse responses (Table A2{}): x_i(t) = sum of exp(-decay t) (amplitude sin(2 pi f t) + cos amplitude cos(2 pi f t)); impulse {impulse} N s or N m s",
            held_base(r)
        );
        let _ = writeln!(
            o,
            "  input  output  {:>14} {:>12} {:>14} {:>16}",
            "frequency Hz", "decay 1/s", "amplitude", "cos amplitude"
        );
    } else {
        let _ = writeln!(
            o,
            "\nImpulse responses (Table A2{}): x_i(t) = sum of amplitude * exp(-decay t) sin(2 pi f t); impulse {impulse} N s or N m s",
            held_base(r)
        );
        let _ = writeln!(
            o,
            "  input  output  {:>14} {:>12} {:>14}",
            "frequency Hz", "decay 1/s", "amplitude"
        );
    }
    for case in &r.impulse_responses {
        for out in case.outputs.iter().filter(|x| !x.terms.is_empty()) {
            let unit = coordinate_units(out.dof).0;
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

/// What a section describes with a free base: the hexapod on a held base.
fn held_base(r: &Report) -> &'static str {
    if r.held_base.is_some() {
        ", the hexapod on a held base"
    } else {
        ""
    }
}

/// With a free base, the whole model's flexible modes, each with the DOF of its largest
/// mass-normalised shape entry.
fn whole_model_text(o: &mut String, r: &Report) {
    let Some(rigid) = r.rigid_body_modes else {
        return;
    };
    let _ = writeln!(
        o,
        "\nNatural modes of the whole model ({}): {} DOFs, {rigid} rigid-body modes left out",
        r.physics.join(", "),
        r.dofs.len()
    );
    let _ = writeln!(o, "  mode  frequency Hz  largest DOF");
    for (j, (f, shape)) in r.frequencies_hz.iter().zip(&r.mode_shapes).enumerate() {
        let largest = shape
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .map_or("", |(i, _)| r.dofs[i].as_str());
        let _ = writeln!(o, "  {:>4} {:>13.4}  {largest}", j + 1, f);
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
    let with = r
        .held_base
        .as_ref()
        .map_or(&r.frequencies_hz, |h| &h.frequencies_hz);
    for (j, (a, b)) in f0.iter().zip(with).enumerate() {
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
        "\nStiffness contributions to the natural frequencies{} (Hz; parts added in turn)",
        held_base(r)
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
    let _ = writeln!(
        o,
        "\nDamped modes{} (in the order of the natural modes)",
        held_base(r)
    );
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
