//! `hexaflex plot KIND [MODEL] --out FILE`: one figure, as SVG or PNG (from the extension).

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args as ClapArgs, ValueEnum};
use hexaflex::Analysis;
use hexaflex::analysis::to_dynamic;
use hexaflex::modal_mass::ModalMass;
use hexaflex::response::TABLE_A2_IMPULSE;
use hexaflex::stiffness::DOF_NAMES;

use crate::load::load;
use crate::plot::{self, Figure, Format};

/// The figures `hexaflex plot` draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Kind {
    /// Top and side views: attachment points, numbered legs, reference point, frame axes
    /// (with --mode N, the platform displaced along mode N beside the rest pose).
    Geometry,
    /// The natural frequencies and each mode's modal effective mass fractions per DOF.
    Modes,
}

/// Arguments of `hexaflex plot`.
#[derive(ClapArgs)]
pub struct Args {
    /// Which figure.
    #[arg(value_enum)]
    pub kind: Kind,
    /// Model file (TOML). Without one, the paper's built-in case study.
    pub model: Option<PathBuf>,
    /// Output file; `.svg` or `.png` (the format follows the extension).
    #[arg(long, short)]
    pub out: PathBuf,
    /// geometry: draw the platform displaced along this mode (1 = lowest frequency).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub mode: Option<u32>,
    /// geometry --mode: the modal coordinate q (kg^½ m) to displace by; default: the largest
    /// attachment-point displacement drawn at 15% of the platform's size.
    #[arg(long, requires = "mode", value_parser = finite_f64)]
    pub modal_coordinate: Option<f64>,
    /// Print no warnings.
    #[arg(long, short)]
    pub quiet: bool,
}

/// A clap value parser for a finite number.
pub fn finite_f64(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("must be a finite number (got {s})"))
    }
}

/// A clap value parser for an output DOF name (`x`, `y`, `z`, `rx`, `ry`, `rz`), as its index.
pub fn dof_name(s: &str) -> Result<usize, String> {
    DOF_NAMES
        .iter()
        .position(|d| *d == s)
        .ok_or_else(|| format!("unknown DOF `{s}` (use one of {})", DOF_NAMES.join(", ")))
}

/// A clap value parser for an input wrench component (`fx` ... `tz`), as its index.
pub fn input_name(s: &str) -> Result<usize, String> {
    hexaflex::response::INPUT_NAMES
        .iter()
        .position(|d| *d == s)
        .ok_or_else(|| {
            format!(
                "unknown input `{s}` (use one of {})",
                hexaflex::response::INPUT_NAMES.join(", ")
            )
        })
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    // Check the file name before any work, so a bad extension fails fast.
    Format::of_path(&args.out)?;
    if args.mode.is_some() && args.kind != Kind::Geometry {
        anyhow::bail!("--mode applies to `plot geometry` only");
    }
    let loaded = load(args.model.as_deref(), args.quiet)?;
    let model = &loaded.model;
    let figure: Figure = match args.kind {
        Kind::Geometry => match args.mode {
            Some(m) => {
                let analysis =
                    Analysis::try_new(model, TABLE_A2_IMPULSE).context("modal analysis")?;
                plot::geometry::figure(
                    model,
                    Some((
                        &analysis.modes,
                        plot::geometry::ModeRequest {
                            index: m as usize - 1,
                            modal_coordinate: args.modal_coordinate,
                        },
                    )),
                )?
            }
            None => plot::geometry::figure(model, None)?,
        },
        Kind::Modes => {
            let analysis = Analysis::try_new(model, TABLE_A2_IMPULSE).context("modal analysis")?;
            let mass = ModalMass::new(&analysis.modes, &to_dynamic(&analysis.mass_matrix));
            plot::modes::figure(&model.name, &analysis.modes, &mass, &DOF_NAMES)?
        }
    };
    figure.save(&args.out)
}
