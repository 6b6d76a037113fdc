//! Every Monte Carlo sample as a table: CSV (with a header row) or NPY (numpy's binary format,
//! version 1.0: a little-endian `float64` array of shape `(samples, 60 + n)`, C order), with
//! `n` the run's number of modes (6 on a fixed base, the whole model's flexible modes on a free
//! one: 66 columns on a fixed base).
//!
//! # Columns
//!
//! With `c = 2 + n`:
//!
//! ```text
//! 0          sample            the sample's index (its random stream, with the seed)
//! 1          status            0 valid; 1 + the index of its kind in FAILURE_KINDS otherwise
//!                              (1 leg_too_short, 2 non_positive_stiffness, 3 non_positive_mass,
//!                              4 inertia, 5 unassembled, 6 singular_stiffness, 7 not_converged)
//! 2..c       f1_hz .. fn_hz    natural frequencies, ascending (NaN for a failed sample)
//! c..c+6     k1_n_per_m ..     as-built axial leg stiffnesses
//! c+6..c+12  l1_m .. l6_m      as-built leg lengths
//! c+12..c+30 base1_x_m ..      as-built base points, leg-major, x y z (platform frame)
//! c+30..c+48 platform1_x_m ..  as-built platform points, leg-major, x y z
//! c+48       mass_kg
//! c+49..c+55 ixx_kg_m2, iyy, izz, ixy, ixz, iyz   inertia about the centre of mass
//! c+55..c+58 com_x_m, com_y_m, com_z_m            centre of mass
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

/// The column names of a run with `modes` modes (see the module doc).
pub fn columns(modes: usize) -> Vec<String> {
    let mut c = vec!["sample".to_string(), "status".to_string()];
    c.extend((1..=modes).map(|j| format!("f{j}_hz")));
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

/// One record of a run with `modes` modes as a row of [`columns`].
fn row(r: &SampleRecord, modes: usize) -> Vec<f64> {
    let p = &r.parameters;
    let mut v = Vec::with_capacity(60 + modes);
    v.push(r.index as f64);
    match &r.outcome {
        Ok(f) => {
            v.push(0.0);
            v.extend(f);
        }
        Err(e) => {
            v.push((1 + e.kind()) as f64);
            v.extend(std::iter::repeat_n(f64::NAN, modes));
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
    modes: usize,
}

impl SamplesFile {
    /// Starts `path` for `samples` records of `modes` frequencies each.
    pub fn create(path: &Path, samples: u64, modes: usize) -> Result<Self> {
        let format = Format::of(path)?;
        let mut file = AtomicFile::create(path)?;
        let w = file.writer();
        match format {
            Format::Csv => writeln!(w, "{}", columns(modes).join(","))?,
            Format::Npy => {
                let dict = format!(
                    "{{'descr': '<f8', 'fortran_order': False, 'shape': ({samples}, {}), }}",
                    columns(modes).len()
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
        Ok(Self {
            file,
            format,
            modes,
        })
    }

    /// Appends records.
    pub fn write(&mut self, records: &[SampleRecord]) -> std::io::Result<()> {
        let w = self.file.writer();
        for r in records {
            let values = row(r, self.modes);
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
    fn there_are_60_columns_and_one_per_mode() {
        assert_eq!(columns(6).len(), 66);
        assert_eq!(columns(6)[56], "mass_kg");
        assert_eq!(columns(6)[20], "base1_x_m");
        assert_eq!(columns(6)[65], "com_z_m");
        let c = columns(9);
        assert_eq!(c.len(), 69);
        assert_eq!(c[10], "f9_hz");
        assert_eq!(c[11], "k1_n_per_m");
    }
}
