//! One module per subcommand.

pub mod analyze;
pub mod plot;
pub mod report;
