//! The fixed-size fast path: the whole fixed-base model of one sample (as-built parts → `K`,
//! `M` → six frequencies and mass-normalised mode shapes) for millions of samples per second.
//!
//! The general path (`geometry` → `stiffness` → `inertia` → `modes`) is written for clarity
//! and any size (6 or 12 DOF), with dynamically sized nalgebra matrices; one evaluation takes
//! a few microseconds. Monte Carlo needs well under one microsecond per sample, so this module
//! solves [`LANES`] samples side by side in SIMD lanes:
//!
//! * [`kinematics`]: where a hexapod built from toleranced parts settles (chord iteration);
//!   [`Assembler`] runs it alone for a free base, whose samples the general path solves
//!   ([`crate::uncertainty::general`]);
//! * [`batch_model`]: `K` assembled directly at the centre of mass, `M`'s Cholesky factor in
//!   closed form, both rotated into the nominal model's modal basis (the paper's axial legs);
//! * [`full`]: the whole model's terms (leg bending, joints, leg matrices, geometric stiffness,
//!   strut masses) at the reference point, with `M`'s Cholesky factor computed per lane;
//! * [`batch_eigen`]: the batched cyclic Jacobi eigen-solver, and why it is hand-written;
//! * [`lanes`]: the SIMD conventions and the run-time choice of AVX-512, AVX2 or portable code.
//!
//! Its results are checked against the general path (frequencies to 1e-12 relative, `Φᵀ M Φ =
//! I`, residuals `K Φ - M Φ Λ`) by the tests in `tests/integration/fast_path.rs`.

// Lane loops (`for l in 0..LANES`) index several arrays by lane on purpose: that is the
// structure-of-arrays form the auto-vectoriser turns into vector instructions.
#![allow(clippy::needless_range_loop)]

pub mod batch_eigen;
pub mod batch_model;
pub mod full;
pub mod kinematics;
pub mod lanes;

pub use batch_model::{
    Assembled, Assembler, Batch, FastModel, FastModelError, SampleLanes, SampleParameters,
    SampleSolution, SolveFailure,
};
pub use lanes::{Backend, LANES};
