//! One module per subcommand.

pub mod analyze;
pub mod bode;
pub mod check;
pub mod export;
pub mod forward;
pub mod montecarlo;
pub mod plot;
pub mod pose;
pub mod report;
pub mod sensitivity;
pub mod simulate;
pub mod spacecraft;
pub mod sweep;
pub mod validate;
pub mod verify;
pub mod workspace;
