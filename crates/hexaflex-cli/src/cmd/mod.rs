//! One module per subcommand.

pub mod analyze;
pub mod bode;
pub mod check;
pub mod export;
pub mod forward;
pub mod pose;
pub mod spacecraft;
pub mod validate;
pub mod verify;
pub mod workspace;
