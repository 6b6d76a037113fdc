//! The model data of an FMU, `resources/hexaflex.txt`: the state space `(A, B, C, D)` with the
//! names and units of its states, inputs and outputs.
//!
//! # Format (version 1)
//!
//! ```text
//! hexaflex-fmu-data 1
//! guid {…}                      the FMU's GUID (as in modelDescription.xml)
//! name <model name>             the rest of the line
//! sizes <states> <inputs> <outputs>
//! state <name> <unit>           one line per state, then per input, then per output
//! input <name> <unit>           (a unit may contain spaces: the rest of the line)
//! output <name> <unit>
//! A                             then the rows of A, B, C and D, one row a line,
//! <a11> <a12> ...               numbers separated by spaces (Rust's shortest
//! B                             round-trip form: each reads back to the same f64)
//! ...
//! ```
//!
//! Matrices are stored row-major in [`FmuData`].

use std::fmt::Write;

/// A named signal with its unit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Signal {
    /// The name.
    pub name: String,
    /// The unit (SI).
    pub unit: String,
}

/// The state space of an FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuData {
    /// The FMU's GUID.
    pub guid: String,
    /// The model's name.
    pub name: String,
    /// The states `s`.
    pub states: Vec<Signal>,
    /// The inputs `u`.
    pub inputs: Vec<Signal>,
    /// The outputs `y`.
    pub outputs: Vec<Signal>,
    /// `A` (states x states), row-major.
    pub a: Vec<f64>,
    /// `B` (states x inputs), row-major.
    pub b: Vec<f64>,
    /// `C` (outputs x states), row-major.
    pub c: Vec<f64>,
    /// `D` (outputs x inputs), row-major.
    pub d: Vec<f64>,
}

const HEADER: &str = "hexaflex-fmu-data 1";

impl FmuData {
    /// The number of states, inputs and outputs.
    pub fn sizes(&self) -> (usize, usize, usize) {
        (self.states.len(), self.inputs.len(), self.outputs.len())
    }

    /// The text of `resources/hexaflex.txt`.
    pub fn to_text(&self) -> String {
        let (n, m, p) = self.sizes();
        let mut o = String::new();
        let _ = writeln!(o, "{HEADER}");
        let _ = writeln!(o, "guid {}", self.guid);
        let _ = writeln!(o, "name {}", self.name.replace('\n', " "));
        let _ = writeln!(o, "sizes {n} {m} {p}");
        for (kind, list) in [
            ("state", &self.states),
            ("input", &self.inputs),
            ("output", &self.outputs),
        ] {
            for s in list {
                let _ = writeln!(o, "{kind} {} {}", s.name, s.unit);
            }
        }
        for (label, values, cols) in [
            ("A", &self.a, n),
            ("B", &self.b, m),
            ("C", &self.c, n),
            ("D", &self.d, m),
        ] {
            let _ = writeln!(o, "{label}");
            if cols > 0 {
                for row in values.chunks(cols) {
                    let v: Vec<String> = row.iter().map(|x| format!("{x:e}")).collect();
                    let _ = writeln!(o, "{}", v.join(" "));
                }
            }
        }
        o
    }

    /// Reads the text of `resources/hexaflex.txt`, or says what is wrong with it.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim_end()));
        let mut next = |what: &str| {
            lines
                .next()
                .ok_or_else(|| format!("hexaflex.txt ends before {what}"))
        };
        let (_, header) = next("the header")?;
        if header != HEADER {
            return Err(format!(
                "hexaflex.txt: expected `{HEADER}` on line 1, found `{header}`"
            ));
        }
        let mut field = |key: &str| -> Result<(usize, String), String> {
            let (line, l) = next(key)?;
            l.strip_prefix(key)
                .and_then(|r| r.strip_prefix(' ').or(Some(r).filter(|r| r.is_empty())))
                .map(|r| (line, r.to_string()))
                .ok_or_else(|| format!("hexaflex.txt line {line}: expected `{key} ...`"))
        };
        let (_, guid) = field("guid")?;
        let (_, name) = field("name")?;
        let (line, sizes) = field("sizes")?;
        let sizes: Vec<usize> = sizes
            .split_whitespace()
            .map(str::parse)
            .collect::<Result<_, _>>()
            .map_err(|e| format!("hexaflex.txt line {line}: sizes: {e}"))?;
        let [n, m, p] = sizes[..] else {
            return Err(format!(
                "hexaflex.txt line {line}: sizes needs three numbers"
            ));
        };
        let mut signals = |kind: &str, count: usize| -> Result<Vec<Signal>, String> {
            (0..count)
                .map(|_| {
                    let (line, rest) = field(kind)?;
                    let (name, unit) = rest.split_once(' ').unwrap_or((&rest, ""));
                    if name.is_empty() {
                        return Err(format!("hexaflex.txt line {line}: {kind} without a name"));
                    }
                    Ok(Signal {
                        name: name.to_string(),
                        unit: unit.to_string(),
                    })
                })
                .collect()
        };
        let states = signals("state", n)?;
        let inputs = signals("input", m)?;
        let outputs = signals("output", p)?;
        let mut matrix = |label: &str, rows: usize, cols: usize| -> Result<Vec<f64>, String> {
            let (line, l) = next(label)?;
            if l != label {
                return Err(format!(
                    "hexaflex.txt line {line}: expected `{label}`, found `{l}`"
                ));
            }
            let mut out = Vec::with_capacity(rows * cols);
            if cols == 0 {
                return Ok(out);
            }
            for _ in 0..rows {
                let (line, l) = next(label)?;
                let row: Vec<f64> = l
                    .split_whitespace()
                    .map(str::parse)
                    .collect::<Result<_, _>>()
                    .map_err(|e| format!("hexaflex.txt line {line}: {label}: {e}"))?;
                if row.len() != cols || row.iter().any(|v| !v.is_finite()) {
                    return Err(format!(
                        "hexaflex.txt line {line}: {label} needs {cols} finite numbers a row"
                    ));
                }
                out.extend(row);
            }
            Ok(out)
        };
        let a = matrix("A", n, n)?;
        let b = matrix("B", n, m)?;
        let c = matrix("C", p, n)?;
        let d = matrix("D", p, m)?;
        Ok(Self {
            guid,
            name,
            states,
            inputs,
            outputs,
            a,
            b,
            c,
            d,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn sample() -> FmuData {
        let s = |n: &str, u: &str| Signal {
            name: n.into(),
            unit: u.into(),
        };
        FmuData {
            guid: "{0}".into(),
            name: "one mass & spring".into(),
            states: vec![s("x", "m"), s("x_dot", "m/s")],
            inputs: vec![s("fx", "N")],
            outputs: vec![s("x", "m"), s("leg1", "m")],
            a: vec![0.0, 1.0, -4.0, -0.1],
            b: vec![0.0, 0.5],
            c: vec![1.0, 0.0, 0.3, 0.0],
            d: vec![0.0, 0.0],
        }
    }

    #[test]
    fn the_text_reads_back_bit_for_bit() {
        let mut d = sample();
        d.a[3] = 1.0 / 3.0;
        d.outputs[1].unit = "N m".into();
        assert_eq!(FmuData::parse(&d.to_text()).unwrap(), d);
    }

    #[test]
    fn a_damaged_file_is_an_error_with_its_line() {
        let text = sample().to_text().replace("-4e0", "oops");
        let e = FmuData::parse(&text).unwrap_err();
        assert!(e.contains("line 12") && e.contains("A:"), "{e}");
        assert!(FmuData::parse("").is_err());
        let cut: String = sample()
            .to_text()
            .lines()
            .take(9)
            .collect::<Vec<_>>()
            .join("\n");
        assert!(FmuData::parse(&cut).unwrap_err().contains("ends before"));
    }
}
