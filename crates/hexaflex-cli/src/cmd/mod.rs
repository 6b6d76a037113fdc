//! One module per subcommand.

pub mod analyze;
pub mod check;
pub mod export;
pub mod forward;
pub mod plot;
pub mod pose;
pub mod report;
pub mod spacecraft;
pub mod verify;
pub mod workspace;
