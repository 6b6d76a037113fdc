//! Cancellation of long computations: one process-wide request that the library's long loops
//! poll, so that a caller (the Python package on Ctrl-C) can stop them.
//!
//! [`request`] raises the request; the loops call [`check`] between units of work and return
//! [`Cancelled`] (inside their own error) while it is raised: the time integrators every
//! [`crate::sim::linear::PROGRESS_EVERY`] steps (linear and multibody, so `verify`, `validate`
//! and the report's studies), the Monte Carlo between blocks of
//! [`crate::uncertainty::BLOCK_SAMPLES`] samples, the sweep between grid points. The caller
//! [`clear`]s it once its computation has stopped. Nothing raises it unless asked (the `hexaflex`
//! command does not: on Ctrl-C it removes its temporaries and exits, see its `interrupt`
//! module), and a poll costs one relaxed atomic load.
//!
//! The request is process-wide, not per computation, because the loops run on rayon's worker
//! threads, which share no per-call state with the caller: every computation running when it
//! is raised stops. (For the same reason it is tested from Python, in
//! `crates/hexaflex-py/tests/test_interrupt.py`: a unit test raising it would stop the tests
//! running beside it.)

use std::sync::atomic::{AtomicBool, Ordering};

/// Whether a cancellation is requested.
static REQUESTED: AtomicBool = AtomicBool::new(false);

/// The error of a computation stopped by [`request`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("cancelled")]
pub struct Cancelled;

/// Asks every running computation to stop at its next poll.
pub fn request() {
    REQUESTED.store(true, Ordering::Relaxed);
}

/// Withdraws the request (after the computation it was for has stopped).
pub fn clear() {
    REQUESTED.store(false, Ordering::Relaxed);
}

/// Whether a cancellation is requested.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// `Err(Cancelled)` while a cancellation is requested.
pub fn check() -> Result<(), Cancelled> {
    if requested() { Err(Cancelled) } else { Ok(()) }
}
