//! Every Monte Carlo sample as a table: CSV (with a header row) or NPY (numpy's binary format,
//! version 1.0: a little-endian `float64` array of shape `(samples, 66)`, C order).
//!
//! # Columns
//!
//! ```text
//! 0        sample            the sample's index (its random stream, with the seed)
//! 1        status            0 valid; 1 + the index of its kind in FAILURE_KINDS otherwise
//!                            (1 leg_too_short, 2 non_positive_stiffness, 3 non_positive_mass,
//!                            4 inertia, 5 unassembled, 6 singular_stiffness, 7 not_converged)
//! 2..8     f1_hz .. f6_hz    natural frequencies, ascending (NaN for a failed sample)
//! 8..14    k1_n_per_m ..     as-built axial leg stiffnesses
//! 14..20   l1_m .. l6_m      as-built leg lengths
//! 20..38   base1_x_m ..      as-built base points, leg-major, x y z (platform frame)
//! 38..56   platform1_x_m ..  as-built platform points, leg-major, x y z
//! 56       mass_kg
//! 57..63   ixx_kg_m2, iyy, izz, ixy, ixz, iyz   inertia about the centre of mass
//! 63..66   com_x_m, com_y_m, com_z_m            centre of mass
//! ```

use std::io::Write;
use std::path::Path;

use anyhow::{Result, bail};
use hexaflex::uncertainty::SampleRecord;

use crate::output::AtomicFile;

/// The format, from the file's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Comma-separated values with a header row.
    Csv,
    /// numpy's `.npy`.
    Npy,
}

impl Format {
    /// `.csv` or `.npy`.
    pub fn of(path: &Path) -> Result<Self> {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("csv") => Ok(Self::Csv),
            Some(e) if e.eq_ignore_ascii_case("npy") => Ok(Self::Npy),
            _ => bail!(
                "--samples-out {}: the file name must end in .csv or .npy",
                path.display()
            ),
        }
    }
}

/// The column names (see the module doc).
pub fn columns() -> Vec<String> {
    let mut c = vec!["sample".to_string(), "status".to_string()];
    c.extend((1..=6).map(|j| format!("f{j}_hz")));
    c.extend((1..=6).map(|i| format!("k{i}_n_per_m")));
    c.extend((1..=6).map(|i| format!("l{i}_m")));
    for body in ["base", "platform"] {
        for i in 1..=6 {
            c.extend(["x", "y", "z"].map(|a| format!("{body}{i}_{a}_m")));
        }
    }
    c.push("mass_kg".into());
    c.extend(["xx", "yy", "zz", "xy", "xz", "yz"].map(|a| format!("i{a}_kg_m2")));
    c.extend(["x", "y", "z"].map(|a| format!("com_{a}_m")));
    c
}

/// One record as a row of [`columns`].
fn row(r: &SampleRecord) -> Vec<f64> {
    let p = &r.parameters;
    let mut v = Vec::with_capacity(66);
    v.push(r.index as f64);
    match &r.outcome {
        Ok(f) => {
            v.push(0.0);
            v.extend(f);
        }
        Err(e) => {
            v.push((1 + e.kind()) as f64);
            v.extend([f64::NAN; 6]);
        }
    }
    v.extend(p.leg_stiffness_n_per_m);
    v.extend(p.leg_lengths_m);
    v.extend(p.base_points_m.iter().flatten());
    v.extend(p.platform_points_m.iter().flatten());
    v.push(p.mass_kg);
    v.extend(p.inertia_kg_m2);
    v.extend(p.center_of_mass_m);
    v
}

/// A samples file being written.
pub struct SamplesFile {
    file: AtomicFile,
    format: Format,
}

impl SamplesFile {
    /// Starts `path` for `samples` records.
    pub fn create(path: &Path, samples: u64) -> Result<Self> {
        let format = Format::of(path)?;
        let mut file = AtomicFile::create(path)?;
        let w = file.writer();
        match format {
            Format::Csv => writeln!(w, "{}", columns().join(","))?,
            Format::Npy => {
                let dict = format!(
                    "{{'descr': '<f8', 'fortran_order': False, 'shape': ({samples}, {}), }}",
                    columns().len()
                );
                // Magic, version 1.0, header length; the header is padded with spaces and
                // ends in a newline so that the data starts at a multiple of 64 bytes.
                let unpadded = 10 + dict.len() + 1;
                let padding = (64 - unpadded % 64) % 64;
                let header_len = dict.len() + padding + 1;
                if header_len > usize::from(u16::MAX) {
                    bail!("NPY header too long");
                }
                w.write_all(b"\x93NUMPY\x01\x00")?;
                w.write_all(&(header_len as u16).to_le_bytes())?;
                w.write_all(dict.as_bytes())?;
                w.write_all(&vec![b' '; padding])?;
                w.write_all(b"\n")?;
            }
        }
        Ok(Self { file, format })
    }

    /// Appends records.
    pub fn write(&mut self, records: &[SampleRecord]) -> std::io::Result<()> {
        let w = self.file.writer();
        for r in records {
            let values = row(r);
            match self.format {
                Format::Csv => {
                    let mut line = String::with_capacity(values.len() * 20);
                    for (i, v) in values.iter().enumerate() {
                        if i > 0 {
                            line.push(',');
                        }
                        if i < 2 {
                            line.push_str(&format!("{}", *v as u64));
                        } else {
                            line.push_str(&format!("{v}"));
                        }
                    }
                    line.push('\n');
                    w.write_all(line.as_bytes())?;
                }
                Format::Npy => {
                    for v in values {
                        w.write_all(&v.to_le_bytes())?;
                    }
                }
            }
        }
        Ok(())
    }

    /// Moves the complete file into place.
    pub fn commit(self) -> Result<()> {
        self.file.commit()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn there_are_66_columns() {
        assert_eq!(columns().len(), 66);
        assert_eq!(columns()[56], "mass_kg");
        assert_eq!(columns()[20], "base1_x_m");
        assert_eq!(columns()[65], "com_z_m");
    }
}
