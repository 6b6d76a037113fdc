//! Packing an FMI 2.0 Functional Mock-up Unit of a state space: a zip archive with
//!
//! ```text
//! modelDescription.xml                      hexaflex_fmu::description
//! binaries/<platform>/hexaflex_fmu.<ext>    the FMU binary (crates/hexaflex-fmu), embedded
//! resources/hexaflex.txt                    the model data: A, B, C, D, names, units
//! ```
//!
//! The binary is built with the command by its build script (`build.rs`: the `hexaflex-fmu`
//! sources compiled by the same `rustc` for the same target) and embedded here, so an FMU can be
//! written by the executable alone, wherever it was installed. Its platform folder is the
//! target's FMI 2.0 name (`linux64`, `darwin64`, `win64`, ...). The GUID is a digest of the
//! model data, so the same model gives the same FMU.

use std::io::Write;

use anyhow::{Context, Result, bail};
use hexaflex::state_space::StateSpace;
use hexaflex_fmu::data::{FmuData, Signal};
use hexaflex_fmu::description::model_description;
use nalgebra::DMatrix;
use zip::write::SimpleFileOptions;

use crate::report::sha256_hex;

/// The FMU binary for this executable's platform (empty when it could not be built).
const BINARY: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/hexaflex_fmu.bin"));
/// The FMI 2.0 platform folder of [`BINARY`].
const PLATFORM: &str = env!("HEXAFLEX_FMU_PLATFORM");
/// The shared library's file extension on that platform.
const EXTENSION: &str = env!("HEXAFLEX_FMU_EXTENSION");
/// The FMU's model identifier: the binary's file name without extension.
pub const MODEL_IDENTIFIER: &str = "hexaflex_fmu";

fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    m.transpose().iter().copied().collect()
}

fn signals(names: &[String], units: &[&str]) -> Vec<Signal> {
    names
        .iter()
        .zip(units)
        .map(|(n, u)| Signal {
            name: n.clone(),
            unit: u.to_string(),
        })
        .collect()
}

/// The FMU of `ss`, as the bytes of its zip archive.
pub fn pack(ss: &StateSpace, model_name: &str, tool: &str) -> Result<Vec<u8>> {
    if BINARY.is_empty() {
        bail!(
            "this hexaflex was built without the FMU binary (its build printed why); --format fmu is not available"
        );
    }
    let mut data = FmuData {
        guid: String::new(),
        name: model_name.to_string(),
        states: signals(&ss.states, &ss.state_units),
        inputs: signals(&ss.inputs, &ss.input_units),
        outputs: signals(&ss.outputs, &ss.output_units),
        a: row_major(&ss.a),
        b: row_major(&ss.b),
        c: row_major(&ss.c),
        d: row_major(&ss.d),
    };
    let h = sha256_hex(data.to_text().as_bytes());
    data.guid = format!(
        "{{{}-{}-{}-{}-{}}}",
        &h[0..8],
        &h[8..12],
        &h[12..16],
        &h[16..20],
        &h[20..32]
    );
    let xml = model_description(&data, MODEL_IDENTIFIER, tool);
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let options = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let binary_path = format!("binaries/{PLATFORM}/{MODEL_IDENTIFIER}.{EXTENSION}");
    for (path, bytes) in [
        ("modelDescription.xml", xml.as_bytes()),
        (binary_path.as_str(), BINARY),
        ("resources/hexaflex.txt", data.to_text().as_bytes()),
    ] {
        zip.start_file(path, options)
            .and_then(|()| zip.write_all(bytes).map_err(Into::into))
            .with_context(|| format!("cannot pack {path} into the FMU"))?;
    }
    let cursor = zip.finish().context("cannot finish the FMU archive")?;
    Ok(cursor.into_inner())
}
