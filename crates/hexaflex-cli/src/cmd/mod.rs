//! One module per subcommand.

pub mod analyze;
pub mod montecarlo;
pub mod sensitivity;
pub mod sweep;
