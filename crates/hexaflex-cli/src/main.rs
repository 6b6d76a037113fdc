//! `hexaflex`: the command-line front of the hexaflex library.
//!
//! Every subcommand takes an optional model file (TOML); without one it runs the paper's
//! built-in case study. Errors are one line on stderr with a non-zero exit status.

mod cmd;
mod load;
mod table;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Flexible hexapod models: stiffness, modes and responses, verified.
#[derive(Parser)]
#[command(name = "hexaflex", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Derived geometry, stiffness K, mass matrix M, modes and the Table A2 oscillations.
    Analyze(cmd::analyze::Args),
    /// Frequency response (Bode diagram) of the equivalent and the linearised multibody models.
    Bode(cmd::bode::Args),
    /// The equivalent model against the nonlinear multibody hexapod (paper Section 4.4).
    Validate(cmd::validate::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Analyze(args) => cmd::analyze::run(&args),
        Command::Bode(args) => cmd::bode::run(&args),
        Command::Validate(args) => cmd::validate::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes on one line.
fn one_line(e: &anyhow::Error) -> String {
    format!("{e:#}").replace('\n', " ")
}
