//! `modelDescription.xml` (FMI 2.0) of a state space, and the value references it assigns.
//!
//! # Variables, in order (value reference = position from 0)
//!
//! | variables | names | causality, variability | |
//! | --- | --- | --- | --- |
//! | `n` states `s` | `state.<name>` | local, continuous, initial exact (start 0) | the continuous states |
//! | `n` derivatives | `der(state.<name>)` | local, continuous | `ṡ = A s + B u` |
//! | `m` inputs `u` | `<name>` | input, continuous (start 0) | |
//! | `p` outputs `y` | `<name>` (`<name>_out` if an input has the name) | output, continuous | `y = C s + D u` |
//! | parameters | `A[i,j]`, `B[i,j]`, `C[i,j]`, `D[i,j]` (1-based) | parameter, fixed | the matrices, row-major |
//!
//! Names follow the structured convention; units are declared in `UnitDefinitions` (SI base
//! units where the unit is a product of them).

use std::fmt::Write;

use crate::data::FmuData;

/// The value references of each group of variables.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// States.
    pub n: usize,
    /// Inputs.
    pub m: usize,
    /// Outputs.
    pub p: usize,
}

/// What a value reference points at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variable {
    /// State `k`.
    State(usize),
    /// The derivative of state `k`.
    Derivative(usize),
    /// Input `k`.
    Input(usize),
    /// Output `k`.
    Output(usize),
    /// Entry `k` (row-major) of A, B, C or D (`0..4`).
    Parameter(usize, usize),
}

impl Layout {
    /// The layout of a model's data.
    pub fn of(data: &FmuData) -> Self {
        let (n, m, p) = data.sizes();
        Self { n, m, p }
    }

    /// The sizes of A, B, C, D.
    pub fn matrix_sizes(&self) -> [(usize, usize); 4] {
        [
            (self.n, self.n),
            (self.n, self.m),
            (self.p, self.n),
            (self.p, self.m),
        ]
    }

    /// The variable at value reference `vr`, or `None` past the last.
    pub fn variable(&self, vr: usize) -> Option<Variable> {
        let Self { n, m, p } = *self;
        let mut at = vr;
        for (len, make) in [
            (n, Variable::State as fn(usize) -> Variable),
            (n, Variable::Derivative),
            (m, Variable::Input),
            (p, Variable::Output),
        ] {
            if at < len {
                return Some(make(at));
            }
            at -= len;
        }
        for (which, (r, c)) in self.matrix_sizes().into_iter().enumerate() {
            if at < r * c {
                return Some(Variable::Parameter(which, at));
            }
            at -= r * c;
        }
        None
    }

    /// The number of variables.
    pub fn len(&self) -> usize {
        2 * self.n
            + self.m
            + self.p
            + self
                .matrix_sizes()
                .iter()
                .map(|(r, c)| r * c)
                .sum::<usize>()
    }

    /// Whether there is no variable.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// `s` escaped for an XML attribute.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// The unit of a rate of a quantity in `unit`.
pub fn rate_unit(unit: &str) -> String {
    if let Some(stem) = unit.strip_suffix("/s") {
        format!("{stem}/s2")
    } else if unit.is_empty() {
        "1/s".into()
    } else {
        format!("{unit}/s")
    }
}

/// The SI base-unit exponents (kg, m, s, rad) of the units hexaflex uses, where known.
fn base_units(unit: &str) -> Option<[i32; 4]> {
    Some(match unit {
        "m" => [0, 1, 0, 0],
        "m/s" => [0, 1, -1, 0],
        "m/s2" => [0, 1, -2, 0],
        "rad" => [0, 0, 0, 1],
        "rad/s" => [0, 0, -1, 1],
        "rad/s2" => [0, 0, -2, 1],
        "N" => [1, 1, -2, 0],
        "N m" => [1, 2, -2, 0],
        _ => return None,
    })
}

/// The output names: an output named like an input gets `_out`.
pub fn output_names(data: &FmuData) -> Vec<String> {
    data.outputs
        .iter()
        .map(|o| {
            if data.inputs.iter().any(|i| i.name == o.name) {
                format!("{}_out", o.name)
            } else {
                o.name.clone()
            }
        })
        .collect()
}

/// The `modelDescription.xml` of `data`, for the binary named `model_identifier`.
pub fn model_description(data: &FmuData, model_identifier: &str, generation_tool: &str) -> String {
    let layout = Layout::of(data);
    let Layout { n, m, p } = layout;
    let derivative_units: Vec<String> = data.states.iter().map(|s| rate_unit(&s.unit)).collect();
    let mut units: Vec<&str> = data
        .states
        .iter()
        .chain(&data.inputs)
        .chain(&data.outputs)
        .map(|s| s.unit.as_str())
        .chain(derivative_units.iter().map(String::as_str))
        .filter(|u| !u.is_empty())
        .collect();
    units.sort_unstable();
    units.dedup();

    let mut o = String::new();
    let _ = writeln!(o, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        o,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="Linear state space of a hexapod model: ds/dt = A s + B u, y = C s + D u (SI units)" generationTool="{}" variableNamingConvention="structured" numberOfEventIndicators="0">"#,
        esc(&data.name),
        esc(&data.guid),
        esc(generation_tool)
    );
    let _ = writeln!(
        o,
        r#"  <ModelExchange modelIdentifier="{}" completedIntegratorStepNotNeeded="true" canNotUseMemoryManagementFunctions="true"/>"#,
        esc(model_identifier)
    );
    let _ = writeln!(
        o,
        r#"  <CoSimulation modelIdentifier="{}" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true"/>"#,
        esc(model_identifier)
    );
    let _ = writeln!(o, "  <UnitDefinitions>");
    for u in &units {
        match base_units(u) {
            Some(e) => {
                let mut attrs = String::new();
                for (name, v) in ["kg", "m", "s", "rad"].iter().zip(e) {
                    if v != 0 {
                        let _ = write!(attrs, r#" {name}="{v}""#);
                    }
                }
                let _ = writeln!(
                    o,
                    r#"    <Unit name="{}"><BaseUnit{attrs}/></Unit>"#,
                    esc(u)
                );
            }
            None => {
                let _ = writeln!(o, r#"    <Unit name="{}"/>"#, esc(u));
            }
        }
    }
    let _ = writeln!(o, "  </UnitDefinitions>");
    let _ = writeln!(
        o,
        r#"  <DefaultExperiment startTime="0" stopTime="0.1" stepSize="0.0001"/>"#
    );
    let _ = writeln!(o, "  <ModelVariables>");
    let unit_attr = |u: &str| {
        if u.is_empty() {
            String::new()
        } else {
            format!(r#" unit="{}""#, esc(u))
        }
    };
    let mut vr = 0usize;
    let mut var = |o: &mut String, name: &str, attrs: &str, description: &str, real: &str| {
        let _ = writeln!(
            o,
            r#"    <ScalarVariable name="{}" valueReference="{vr}" description="{}" {attrs}><Real{real}/></ScalarVariable>"#,
            esc(name),
            esc(description)
        );
        vr += 1;
    };
    for s in &data.states {
        var(
            &mut o,
            &format!("state.{}", s.name),
            r#"causality="local" variability="continuous" initial="exact""#,
            "state",
            &format!(r#" start="0"{}"#, unit_attr(&s.unit)),
        );
    }
    for (k, s) in data.states.iter().enumerate() {
        var(
            &mut o,
            &format!("der(state.{})", s.name),
            r#"causality="local" variability="continuous""#,
            "state derivative",
            &format!(
                r#" derivative="{}"{}"#,
                k + 1,
                unit_attr(&derivative_units[k])
            ),
        );
    }
    for s in &data.inputs {
        var(
            &mut o,
            &s.name,
            r#"causality="input" variability="continuous""#,
            "input",
            &format!(r#" start="0"{}"#, unit_attr(&s.unit)),
        );
    }
    for (s, name) in data.outputs.iter().zip(output_names(data)) {
        var(
            &mut o,
            &name,
            r#"causality="output" variability="continuous""#,
            "output",
            &unit_attr(&s.unit),
        );
    }
    for (label, values, (_, cols)) in [
        ("A", &data.a, layout.matrix_sizes()[0]),
        ("B", &data.b, layout.matrix_sizes()[1]),
        ("C", &data.c, layout.matrix_sizes()[2]),
        ("D", &data.d, layout.matrix_sizes()[3]),
    ] {
        for (k, v) in values.iter().enumerate() {
            var(
                &mut o,
                &format!("{label}[{},{}]", k / cols + 1, k % cols + 1),
                r#"causality="parameter" variability="fixed" initial="exact""#,
                "state-space matrix entry",
                &format!(r#" start="{v:e}""#),
            );
        }
    }
    let _ = writeln!(o, "  </ModelVariables>");
    let _ = writeln!(o, "  <ModelStructure>");
    let index = |vr: usize| vr + 1;
    let _ = writeln!(o, "    <Outputs>");
    for k in 0..p {
        let _ = writeln!(o, r#"      <Unknown index="{}"/>"#, index(2 * n + m + k));
    }
    let _ = writeln!(o, "    </Outputs>");
    let _ = writeln!(o, "    <Derivatives>");
    for k in 0..n {
        let _ = writeln!(o, r#"      <Unknown index="{}"/>"#, index(n + k));
    }
    let _ = writeln!(o, "    </Derivatives>");
    let _ = writeln!(o, "    <InitialUnknowns>");
    for k in (n..2 * n).chain(2 * n + m..2 * n + m + p) {
        let _ = writeln!(o, r#"      <Unknown index="{}"/>"#, index(k));
    }
    let _ = writeln!(o, "    </InitialUnknowns>");
    let _ = writeln!(o, "  </ModelStructure>");
    let _ = writeln!(o, "</fmiModelDescription>");
    o
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::Signal;

    #[test]
    fn value_references_walk_the_groups_in_order() {
        let l = Layout { n: 2, m: 1, p: 2 };
        assert_eq!(l.variable(0), Some(Variable::State(0)));
        assert_eq!(l.variable(3), Some(Variable::Derivative(1)));
        assert_eq!(l.variable(4), Some(Variable::Input(0)));
        assert_eq!(l.variable(6), Some(Variable::Output(1)));
        assert_eq!(l.variable(7), Some(Variable::Parameter(0, 0)));
        assert_eq!(
            l.variable(7 + 4 + 2 + 4 + 1),
            Some(Variable::Parameter(3, 1))
        );
        assert_eq!(l.len(), 7 + 4 + 2 + 4 + 2);
        assert_eq!(l.variable(l.len()), None);
    }

    #[test]
    fn names_are_escaped_and_clashing_outputs_renamed() {
        let s = |n: &str, u: &str| Signal {
            name: n.into(),
            unit: u.into(),
        };
        let data = FmuData {
            guid: "{g}".into(),
            name: "a \"quoted\" <model> & co".into(),
            states: vec![s("x", "m"), s("x_dot", "m/s")],
            inputs: vec![s("leg1", "N")],
            outputs: vec![s("leg1", "m")],
            a: vec![0.0; 4],
            b: vec![0.0; 2],
            c: vec![0.0; 2],
            d: vec![0.0],
        };
        let xml = model_description(&data, "hexaflex_fmu", "test");
        assert!(xml.contains("a &quot;quoted&quot; &lt;model&gt; &amp; co"));
        assert!(xml.contains(r#"name="leg1_out""#));
        assert!(xml.contains(r#"<Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>"#));
        assert!(xml.contains(r#"name="der(state.x_dot)" valueReference="3""#));
    }
}
