//! `hexaflex export`: the state-space model `(A, B, C, D)` of a model's linear system with
//! named inputs and outputs, or the hexapod's 12x12 two-port stiffness, as JSON, NumPy `.npy`
//! files, CSV files, a MATLAB script or `.mat` file, a Python script; the two-port with the
//! platform's mass as Nastran bulk data ([`hexaflex::nastran`]); the state space as an FMI 2.0
//! FMU ([`crate::fmu`]). Files are written atomically: a refused or failed export leaves
//! nothing behind.
//!
//! The state space of an undamped model is written in modal coordinates by default
//! (`--realization auto`, [`StateSpace::to_modal`]): the only realisation whose eigenvalues, as
//! MATLAB, python-control or an FMI importer compute them, have no positive real part of
//! round-off size. A damped model's is physical, states `[x; dx/dt]`.

use std::fmt::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::{Args as ClapArgs, ValueEnum};
use hexaflex::Model;
use hexaflex::dof::LOAD_NAMES;
use hexaflex::math::Vec3;
use hexaflex::nastran::{FieldFormat, NastranOptions, Provenance, StiffnessCard, bulk_data};
use hexaflex::state_space::{self, StateSpace, platform_dofs};
use hexaflex::two_port::{TwoPortStiffness, base_centroid_m};
use nalgebra::DMatrix;
use serde::Serialize;

use crate::load::{Loaded, load};
use crate::output::{FileSet, emit, write_atomically};
use crate::report::sha256_hex;
use crate::values::{Names, names, vec3};
use crate::{fmu, matfile, npy};

/// Export formats.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// One JSON object (stdout, or `--out FILE`).
    Json,
    /// One `.npy` file per matrix and `system.json`, in the directory `--out DIR`.
    Npy,
    /// One `.csv` file per matrix (with row and column names) and `system.json`, in `--out DIR`.
    Csv,
    /// A MATLAB script that rebuilds the model with `ss(A, B, C, D)`.
    Matlab,
    /// A Python script whose `system()` rebuilds the model with python-control's `StateSpace`.
    Python,
    /// A MATLAB `.mat` file (level 5): the matrices and the names and units as cell arrays
    /// (`--out FILE`).
    Mat,
    /// Nastran bulk data: two GRIDs, the two-port stiffness, the platform's CONM2 (stdout, or
    /// `--out FILE`).
    Nastran,
    /// An FMI 2.0 Functional Mock-up Unit, Model Exchange and Co-Simulation (`--out FILE`).
    Fmu,
}

/// The states of a state-space export.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Realization {
    /// Modal for an undamped model, physical for a damped one.
    Auto,
    /// `[x; dx/dt]`.
    Physical,
    /// `[ω q; dq/dt]` per undamped mode (undamped models only).
    Modal,
}

/// How the bulk data holds the stiffness.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Stiffness {
    /// DMIG matrix for `K2GG` (needs `K2GG = KHEX` in the case control).
    Dmig,
    /// A GENEL element.
    Genel,
    /// An equivalent CBUSH and PBUSH, where one is exact.
    Cbush,
}

/// Nastran field format.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Field {
    /// 16-character fields (12 or more significant digits).
    Large,
    /// 8-character fields.
    Small,
    /// Comma-separated, 17 significant digits.
    Free,
}

/// Arguments of `hexaflex export`.
#[derive(ClapArgs)]
pub struct Args {
    /// Model file (TOML). Without one, the paper's built-in case study.
    pub model: Option<PathBuf>,
    /// Inputs, comma-separated: fx,fy,fz,tx,ty,tz (platform wrench), base_fx..base_tz (main
    /// body, free base), leg1..leg6 (leg forces). Default: the platform wrench.
    #[arg(long, value_parser = names)]
    pub inputs: Option<Names>,
    /// Outputs, comma-separated: DOF names (x..rz, base_x..base_rz, <appendage>_q<j>), leg1..leg6
    /// (leg length changes), each with `_dot` for its rate. Default: the platform DOFs.
    #[arg(long, value_parser = names)]
    pub outputs: Option<Names>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Json)]
    pub format: Format,
    /// Output file (json, matlab, python; default stdout) or directory (npy, csv; required).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Export the hexapod's 12x12 two-port stiffness instead of a state-space model.
    #[arg(long)]
    pub two_port: bool,
    /// The two-port's base reference point `X,Y,Z` (m, platform frame). Default: the centroid
    /// of the base attachment points.
    #[arg(long, value_parser = vec3, allow_hyphen_values = true)]
    pub base_point: Option<[f64; 3]>,
    /// The states of a state-space export.
    #[arg(long, value_enum, default_value_t = Realization::Auto)]
    pub realization: Realization,
    /// Nastran: how the stiffness is written.
    #[arg(long, value_enum)]
    pub stiffness: Option<Stiffness>,
    /// Nastran: the field format.
    #[arg(long, value_enum)]
    pub field: Option<Field>,
    /// Nastran: add the two-port damping as DMIG for `B2GG`.
    #[arg(long)]
    pub damping: bool,
    /// Nastran: added to every card ID, to merge the deck into a larger one.
    #[arg(long)]
    pub id_offset: Option<u32>,
    /// Print no warnings.
    #[arg(long, short)]
    pub quiet: bool,
}

/// A matrix with its name and the names of its rows and columns.
struct Named {
    name: &'static str,
    matrix: DMatrix<f64>,
    rows: Vec<String>,
    cols: Vec<String>,
}

/// `Named` from its parts.
fn named(name: &'static str, matrix: DMatrix<f64>, rows: Vec<String>, cols: Vec<String>) -> Named {
    Named {
        name,
        matrix,
        rows,
        cols,
    }
}

/// A set of named matrices with their metadata, ready for any format.
struct Export {
    matrices: Vec<Named>,
    /// The metadata as JSON (without the matrices).
    meta: serde_json::Map<String, serde_json::Value>,
    /// Lists of names written as cell arrays in a `.mat` file.
    cells: Vec<(&'static str, Vec<String>)>,
    /// Python / MATLAB code that builds the final object from the matrices.
    python_tail: String,
    matlab_tail: String,
}

#[derive(Serialize)]
struct Units {
    states: Vec<&'static str>,
    inputs: Vec<&'static str>,
    outputs: Vec<&'static str>,
    time: &'static str,
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    check_options(args)?;
    let loaded = load(args.model.as_deref(), args.quiet)?;
    let base = args
        .base_point
        .map_or_else(|| base_centroid_m(&loaded.model.geometry), Vec3::from);
    if args.format == Format::Nastran {
        return nastran(args, &loaded, &base);
    }
    let export = if args.two_port {
        two_port(&loaded, &base)?
    } else {
        let inputs = args.inputs.clone().map_or_else(
            || LOAD_NAMES.iter().map(|s| s.to_string()).collect(),
            |n| n.0,
        );
        let outputs = args.outputs.clone().map_or_else(
            || {
                let dofs = platform_dofs();
                if args.format == Format::Fmu {
                    // The FMU's default outputs: the platform's DOFs and their rates.
                    let rates = dofs.iter().map(|d| format!("{d}_dot")).collect::<Vec<_>>();
                    dofs.into_iter().chain(rates).collect()
                } else {
                    dofs
                }
            },
            |n| n.0,
        );
        let realization = match args.realization {
            Realization::Physical => state_space::Realization::Physical,
            Realization::Modal => state_space::Realization::Modal,
            Realization::Auto => state_space::Realization::Auto,
        };
        let (ss, modal) = StateSpace::try_realized(&loaded.model, &inputs, &outputs, realization)?;
        if args.format == Format::Fmu {
            let Some(out) = args.out.as_deref() else {
                bail!("--format fmu writes a file: give --out FILE.fmu");
            };
            let tool = format!("hexaflex {}", env!("CARGO_PKG_VERSION"));
            let bytes = fmu::pack(&ss, &loaded.model.name, &tool)?;
            return write_atomically(out, &bytes);
        }
        state_space(&loaded, &ss, modal)?
    };
    for m in &export.matrices {
        crate::finite::check(&m.matrix).with_context(|| format!("matrix {}", m.name))?;
    }
    match args.format {
        Format::Json => emit(args.out.as_deref(), &(json(&export)? + "\n")),
        Format::Matlab => emit(args.out.as_deref(), &matlab(&export)),
        Format::Python => emit(args.out.as_deref(), &python(&export)),
        Format::Mat => {
            let Some(out) = args.out.as_deref() else {
                bail!("--format mat writes a binary file: give --out FILE.mat");
            };
            write_atomically(out, &mat(&export))
        }
        Format::Npy | Format::Csv => {
            let Some(dir) = args.out.as_deref() else {
                bail!("--format npy and csv write one file per matrix: give --out DIR");
            };
            directory(dir, &export, args.format == Format::Npy)
        }
        Format::Nastran | Format::Fmu => unreachable!("handled above"),
    }
}

/// Refuses options that do not apply to the chosen export, naming them.
fn check_options(args: &Args) -> Result<()> {
    let nastran = args.format == Format::Nastran;
    if !nastran {
        for (given, name) in [
            (args.stiffness.is_some(), "--stiffness"),
            (args.field.is_some(), "--field"),
            (args.damping, "--damping"),
            (args.id_offset.is_some(), "--id-offset"),
        ] {
            if given {
                bail!("{name} applies to --format nastran only");
            }
        }
    }
    if args.base_point.is_some() && !args.two_port && !nastran {
        bail!("--base-point applies to --two-port and --format nastran only");
    }
    if (args.two_port || nastran) && (args.inputs.is_some() || args.outputs.is_some()) {
        bail!("--inputs and --outputs do not apply to --two-port or --format nastran");
    }
    if args.two_port && args.format == Format::Fmu {
        bail!("--format fmu exports the state space, not --two-port");
    }
    if (args.two_port || nastran) && args.realization != Realization::Auto {
        bail!("--realization applies to state-space exports only");
    }
    Ok(())
}

/// The bulk data (see [`hexaflex::nastran`]).
fn nastran(args: &Args, loaded: &Loaded, base: &Vec3) -> Result<()> {
    let options = NastranOptions {
        id_offset: args.id_offset.unwrap_or(0),
        field: match args.field.unwrap_or(Field::Large) {
            Field::Large => FieldFormat::Large,
            Field::Small => FieldFormat::Small,
            Field::Free => FieldFormat::Free,
        },
        stiffness: match args.stiffness.unwrap_or(Stiffness::Dmig) {
            Stiffness::Dmig => StiffnessCard::Dmig,
            Stiffness::Genel => StiffnessCard::Genel,
            Stiffness::Cbush => StiffnessCard::Cbush,
        },
        damping: args.damping,
        base_reference_m: *base,
    };
    let provenance = Provenance {
        tool: format!("hexaflex {}", env!("CARGO_PKG_VERSION")),
        source: loaded.origin(),
        sha256: sha256_hex(loaded.text.as_bytes()),
    };
    let text = bulk_data(&loaded.model, &options, &provenance)?;
    emit(args.out.as_deref(), &text)
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn state_space(loaded: &Loaded, ss: &StateSpace, modal: bool) -> Result<Export> {
    let model: &Model = &loaded.model;
    let mut meta = serde_json::Map::new();
    meta.insert("name".into(), model.name.clone().into());
    meta.insert("source".into(), loaded.origin().into());
    meta.insert("kind".into(), "state-space".into());
    meta.insert(
        "realization".into(),
        if modal { "modal" } else { "physical" }.into(),
    );
    meta.insert("states".into(), serde_json::to_value(&ss.states)?);
    meta.insert("inputs".into(), serde_json::to_value(&ss.inputs)?);
    meta.insert("outputs".into(), serde_json::to_value(&ss.outputs)?);
    meta.insert(
        "units".into(),
        serde_json::to_value(Units {
            states: ss.state_units.clone(),
            inputs: ss.input_units.clone(),
            outputs: ss.output_units.clone(),
            time: "s",
        })?,
    );
    meta.insert(
        "reference_point".into(),
        serde_json::to_value(<[f64; 3]>::from(ss.reference_m))?,
    );
    meta.insert(
        "frame".into(),
        if modal {
            "twists and wrenches at the reference point, platform frame at equilibrium; states [w_k q_k; dq_k/dt] per undamped mode k (mass-normalised shapes, ascending frequency); leg inputs are forces along the leg (positive extending), leg outputs length changes"
        } else {
            "twists and wrenches at the reference point, platform frame at equilibrium; states [x; dx/dt]; leg inputs are forces along the leg (positive extending), leg outputs length changes"
        }
        .into(),
    );
    let s = &ss.states;
    let names = |v: &[String]| v.to_vec();
    Ok(Export {
        matrices: vec![
            named("A", ss.a.clone(), names(s), names(s)),
            named("B", ss.b.clone(), names(s), names(&ss.inputs)),
            named("C", ss.c.clone(), names(&ss.outputs), names(s)),
            named("D", ss.d.clone(), names(&ss.outputs), names(&ss.inputs)),
        ],
        meta,
        cells: vec![
            ("states", ss.states.clone()),
            ("inputs", ss.inputs.clone()),
            ("outputs", ss.outputs.clone()),
            ("state_units", owned(&ss.state_units)),
            ("input_units", owned(&ss.input_units)),
            ("output_units", owned(&ss.output_units)),
        ],
        python_tail: format!(
            "state_units = [{}]\ninput_units = [{}]\noutput_units = [{}]\n\n\n\
             def system():\n    \"\"\"The model as a python-control StateSpace (SI units).\"\"\"\n    \
             return control.StateSpace(A, B, C, D, states=states, inputs=inputs, outputs=outputs)\n",
            quoted(&ss.state_units, '"'),
            quoted(&ss.input_units, '"'),
            quoted(&ss.output_units, '"'),
        ),
        matlab_tail: format!(
            "state_units = {{{}}};\ninput_units = {{{}}};\noutput_units = {{{}}};\n\
             sys = ss(A, B, C, D);\nsys.StateName = states;\nsys.InputName = inputs;\n\
             sys.OutputName = outputs;\nsys.StateUnit = state_units;\nsys.InputUnit = input_units;\n\
             sys.OutputUnit = output_units;\n",
            quoted(&ss.state_units, '\''),
            quoted(&ss.input_units, '\''),
            quoted(&ss.output_units, '\''),
        ),
    })
}

fn two_port(loaded: &Loaded, base: &Vec3) -> Result<Export> {
    let t = TwoPortStiffness::new(&loaded.model, base);
    let mut meta = serde_json::Map::new();
    meta.insert("name".into(), loaded.model.name.clone().into());
    meta.insert("source".into(), loaded.origin().into());
    meta.insert("kind".into(), "two-port stiffness".into());
    meta.insert("dofs".into(), serde_json::to_value(&t.dofs)?);
    meta.insert(
        "platform_reference_point".into(),
        serde_json::to_value(<[f64; 3]>::from(t.platform_reference_m))?,
    );
    meta.insert(
        "base_reference_point".into(),
        serde_json::to_value(<[f64; 3]>::from(t.base_reference_m))?,
    );
    meta.insert(
        "units".into(),
        "N/m, N/rad, N m/m, N m/rad by block; DOFs [x_P; x_B]: platform twist at its reference point, base twist at its own, both in platform axes at equilibrium".into(),
    );
    let d = t.dofs.clone();
    Ok(Export {
        matrices: vec![named("K", t.matrix, d.clone(), d.clone())],
        meta,
        cells: vec![("dofs", d)],
        python_tail: String::new(),
        matlab_tail: String::new(),
    })
}

fn owned(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// The `.mat` file: each matrix, then the name lists as cell arrays of strings.
fn mat(e: &Export) -> Vec<u8> {
    let mut file = matfile::MatFile::new(&format!(
        "{} exported by hexaflex {}",
        e.meta["kind"].as_str().unwrap_or(""),
        env!("CARGO_PKG_VERSION")
    ));
    for m in &e.matrices {
        file.matrix(m.name, &m.matrix);
    }
    for (name, list) in &e.cells {
        file.strings(name, list);
    }
    file.into_bytes()
}

/// One JSON object: the matrices (row-major, one row per line) then the metadata.
fn json(e: &Export) -> Result<String> {
    let mut entries: Vec<String> = Vec::new();
    for m in &e.matrices {
        let key = if m.name == "K" { "stiffness" } else { m.name };
        let rows = rows(&m.matrix)
            .iter()
            .map(serde_json::to_string)
            .collect::<Result<Vec<_>, _>>()?;
        let value = if rows.is_empty() {
            "[]".to_string()
        } else {
            format!("[\n    {}\n  ]", rows.join(",\n    "))
        };
        entries.push(format!("  {}: {value}", serde_json::to_string(key)?));
    }
    for (k, v) in &e.meta {
        entries.push(format!(
            "  {}: {}",
            serde_json::to_string(k)?,
            serde_json::to_string(v)?
        ));
    }
    Ok(format!("{{\n{}\n}}", entries.join(",\n")))
}

/// A number that MATLAB, Python and CSV readers all parse back to the same `f64`.
fn num(x: f64) -> String {
    format!("{x:e}")
}

fn quoted<S: AsRef<str>>(v: &[S], q: char) -> String {
    v.iter()
        .map(|s| format!("{q}{}{q}", s.as_ref()))
        .collect::<Vec<_>>()
        .join(", ")
}

fn python(e: &Export) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "r\"\"\"{} exported by hexaflex {}.\n\n{}\n\"\"\"\nimport numpy as np",
        e.meta["kind"].as_str().unwrap_or(""),
        env!("CARGO_PKG_VERSION"),
        serde_json::to_string_pretty(&e.meta).unwrap_or_default()
    );
    if !e.python_tail.is_empty() {
        o.push_str("import control\n");
    }
    o.push('\n');
    for Named {
        name,
        matrix: m,
        rows: r,
        cols: c,
    } in &e.matrices
    {
        let _ = writeln!(o, "{name} = np.array([");
        for row in m.row_iter() {
            let v: Vec<String> = row.iter().map(|x| num(*x)).collect();
            let _ = writeln!(o, "    [{}],", v.join(", "));
        }
        let _ = writeln!(o, "]).reshape({}, {})", m.nrows(), m.ncols());
        if *name == "K" {
            let _ = writeln!(o, "dofs = [{}]", quoted(r, '"'));
        } else if *name == "A" {
            let _ = writeln!(o, "states = [{}]", quoted(r, '"'));
        } else if *name == "B" {
            let _ = writeln!(o, "inputs = [{}]", quoted(c, '"'));
        } else if *name == "C" {
            let _ = writeln!(o, "outputs = [{}]", quoted(r, '"'));
        }
        o.push('\n');
    }
    o.push_str(&e.python_tail);
    o
}

fn matlab(e: &Export) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "% {} exported by hexaflex {}.",
        e.meta["kind"].as_str().unwrap_or(""),
        env!("CARGO_PKG_VERSION")
    );
    for line in serde_json::to_string_pretty(&e.meta)
        .unwrap_or_default()
        .lines()
    {
        let _ = writeln!(o, "% {line}");
    }
    for Named {
        name,
        matrix: m,
        rows: r,
        cols: c,
    } in &e.matrices
    {
        let _ = writeln!(o, "{name} = zeros({}, {});", m.nrows(), m.ncols());
        if m.nrows() > 0 && m.ncols() > 0 {
            let _ = writeln!(o, "{name} = [");
            for row in m.row_iter() {
                let v: Vec<String> = row.iter().map(|x| num(*x)).collect();
                let _ = writeln!(o, "  {}", v.join(" "));
            }
            let _ = writeln!(o, "];");
        }
        if *name == "K" {
            let _ = writeln!(o, "dofs = {{{}}};", quoted(r, '\''));
        } else if *name == "A" {
            let _ = writeln!(o, "states = {{{}}};", quoted(r, '\''));
        } else if *name == "B" {
            let _ = writeln!(o, "inputs = {{{}}};", quoted(c, '\''));
        } else if *name == "C" {
            let _ = writeln!(o, "outputs = {{{}}};", quoted(r, '\''));
        }
    }
    o.push_str(&e.matlab_tail);
    o
}

fn directory(dir: &Path, e: &Export, npy_files: bool) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    // All the files or none (a full disk leaves no partial set).
    let mut files = FileSet::default();
    for Named {
        name,
        matrix: m,
        rows: r,
        cols: c,
    } in &e.matrices
    {
        if npy_files {
            files.add(&dir.join(format!("{name}.npy")), &npy::matrix(m))?;
        } else {
            let mut o = String::new();
            let _ = writeln!(o, ",{}", c.join(","));
            for (i, row) in m.row_iter().enumerate() {
                let v: Vec<String> = row.iter().map(|x| num(*x)).collect();
                let _ = writeln!(o, "{},{}", r[i], v.join(","));
            }
            files.add(&dir.join(format!("{name}.csv")), o.as_bytes())?;
        }
    }
    files.add(
        &dir.join("system.json"),
        (serde_json::to_string_pretty(&e.meta)? + "\n").as_bytes(),
    )?;
    files.commit()
}
