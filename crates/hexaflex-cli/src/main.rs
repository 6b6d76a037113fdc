//! `hexaflex`: the command-line front of the hexaflex library.
//!
//! Every subcommand takes an optional model file (TOML); without one it runs the paper's
//! built-in case study. Errors are one line on stderr with a non-zero exit status.

mod budget;
mod cmd;
use hexaflex::finite;
mod fmu;
mod load;
mod matfile;
mod npy;
mod samples_file;
mod table;
mod values;

use hexaflex_report::{bode, interrupt, output, plot, report};

use std::process::ExitCode;

use clap::error::{ContextKind, ContextValue, ErrorKind};
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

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
    /// One figure (geometry, modes, ...) as SVG or PNG.
    Plot(cmd::plot::Args),
    /// The whole study as one self-contained HTML report with its figures.
    Report(cmd::report::Args),
    /// Monte Carlo over manufacturing tolerances: spread of the six frequencies, worst sample.
    Montecarlo(cmd::montecarlo::Args),
    /// Frequencies on a one- or two-parameter grid over numeric model keys (CSV or JSON).
    Sweep(cmd::sweep::Args),
    /// Analytic sensitivities of the frequencies to every numeric model key.
    Sensitivity(cmd::sensitivity::Args),
    /// Frequency response (Bode diagram) of the equivalent and the linearised multibody models.
    Bode(cmd::bode::Args),
    /// The equivalent model against the nonlinear multibody hexapod (paper Section 4.4).
    Validate(cmd::validate::Args),
    /// The hexapod commanded to a pose: leg lengths, joint angles, stiffness and frequencies.
    Pose(cmd::pose::Args),
    /// Forward kinematics: the platform pose of six leg lengths (Newton's method).
    Forward(cmd::forward::Args),
    /// Frequencies over a grid of poses, the lowest, and a search for the worst-case pose.
    Workspace(cmd::workspace::Args),
    /// The free-floating spacecraft's coupled modes and which subsystems interact.
    Spacecraft(cmd::spacecraft::Args),
    /// State-space model (A, B, C, D) or two-port stiffness for control design and multibody tools.
    Export(cmd::export::Args),
    /// Checks the model's [requirements]; exits non-zero when one fails.
    Check(cmd::check::Args),
    /// Simulate the linear model, identify its oscillations and compare them with the analytic ones.
    Verify(cmd::verify::Args),
    /// Simulate the linear or the nonlinear model under a load history: DOFs, leg lengths and forces.
    Simulate(cmd::simulate::Args),
}

/// Every option that takes a value takes a negative number as that value (`--seed -1`), so that
/// the option's own check can say what is wrong with it instead of clap's "unexpected argument".
fn negative_numbers_are_values(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|a| {
        if a.get_action().takes_values() && !a.is_positional() {
            a.allow_negative_numbers(true)
        } else {
            a
        }
    })
    .mut_subcommands(negative_numbers_are_values)
}

/// Parses the command line; a negative number given to an option that cannot be negative gets
/// one line that says so.
fn parse() -> Cli {
    let matches = negative_numbers_are_values(Cli::command())
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m));
    match matches {
        Ok(cli) => cli,
        Err(e) => {
            if matches!(
                e.kind(),
                ErrorKind::ValueValidation | ErrorKind::InvalidValue
            ) && let (Some(ContextValue::String(arg)), Some(ContextValue::String(value))) = (
                e.get(ContextKind::InvalidArg),
                e.get(ContextKind::InvalidValue),
            ) && value.trim().parse::<f64>().is_ok_and(|v| v < 0.0)
                && e.to_string().contains("invalid digit")
            {
                eprintln!("error: invalid value '{value}' for '{arg}': must not be negative");
                std::process::exit(2);
            }
            e.exit()
        }
    }
}

fn main() -> ExitCode {
    interrupt::install();
    let cli = parse();
    let result = match cli.command {
        Command::Analyze(args) => cmd::analyze::run(&args),
        Command::Plot(args) => cmd::plot::run(&args),
        Command::Report(args) => cmd::report::run(&args),
        Command::Montecarlo(args) => cmd::montecarlo::run(&args),
        Command::Sweep(args) => cmd::sweep::run(&args),
        Command::Sensitivity(args) => cmd::sensitivity::run(&args),
        Command::Bode(args) => cmd::bode::run(&args),
        Command::Validate(args) => cmd::validate::run(&args),
        Command::Pose(args) => cmd::pose::run(&args),
        Command::Forward(args) => cmd::forward::run(&args),
        Command::Workspace(args) => cmd::workspace::run(&args),
        Command::Spacecraft(args) => cmd::spacecraft::run(&args),
        Command::Export(args) => cmd::export::run(&args),
        Command::Check(args) => cmd::check::run(&args),
        Command::Verify(args) => cmd::verify::run(&args),
        Command::Simulate(args) => cmd::simulate::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", output::terminal_safe(&one_line(&e)));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes on one line.
fn one_line(e: &anyhow::Error) -> String {
    format!("{e:#}").replace('\n', " ")
}
