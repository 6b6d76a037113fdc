//! # hexaflex-fmu
//!
//! The binary of the Functional Mock-up Units that `hexaflex export --format fmu` writes: an
//! FMI 2.0 implementation, Model Exchange and Co-Simulation, of the linear time-invariant model
//!
//! ```text
//! ṡ = A s + B u,     y = C s + D u
//! ```
//!
//! read at instantiation from the FMU's `resources/hexaflex.txt` ([`data`]). The binary is the
//! same for every model; the model is data.
//!
//! * Model Exchange: the importer's integrator asks for `ṡ` ([`fmi2`]: `fmi2GetDerivatives`).
//! * Co-Simulation: `fmi2DoStep(t, h)` advances by the exact solution for the input held over
//!   the step (zero-order hold), `s ← Φ(h) s + Γ(h) u` with `[[Φ, Γ], [0, I]] = exp([[A, B],
//!   [0, 0]] h)` (Van Loan 1978), the matrix exponential by scaling and squaring of the
//!   degree-13 Padé approximant (Higham 2005, [`expm`]). It is exact for any step, so the
//!   importer's communication step sets the output rate only, and an undamped model neither
//!   gains nor loses energy over many steps.
//!
//! # Why it is written with std only
//!
//! The command embeds this binary, and its build script compiles this crate's sources with
//! `rustc` directly (no nested cargo, no second target directory, no registry crates on the
//! path), which keeps `cargo build`, `cargo run --release -p hexaflex-cli` and `cargo test
//! --workspace` from a clean checkout one ordinary build. So the small dense linear algebra the
//! FMU needs (products, an LU solve with partial pivoting, the Padé exponential) is written here
//! and checked in the tests against nalgebra's exponential and closed forms; the Rust FMI crates
//! are importers, or generate C, and none is well kept as an exporter for FMI 2.0.

pub mod data;
pub mod description;
pub mod expm;
pub mod fmi2;
