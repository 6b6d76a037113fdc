//! One module per subcommand.

pub mod analyze;
pub mod bode;
pub mod validate;
