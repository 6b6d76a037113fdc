//! `hexaflex report [MODEL] --out DIR`: the whole study as one self-contained HTML page with
//! its figures beside it (see `crate::report`).

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args as ClapArgs;
use hexaflex::response::TABLE_A2_IMPULSE;
use indicatif::{ProgressBar, ProgressStyle};

use crate::cmd::analyze::positive_f64;
use crate::load::load;
use crate::report::{self, sections::Inputs};

/// Arguments of `hexaflex report`.
#[derive(ClapArgs)]
pub struct Args {
    /// Model file (TOML). Without one, the paper's built-in case study.
    pub model: Option<PathBuf>,
    /// The report directory to write (`index.html` and `figures/`); its parent must exist. An
    /// existing directory must be empty, or --force given.
    #[arg(long, short)]
    pub out: PathBuf,
    /// Write into an existing non-empty directory: the report's own files (index.html,
    /// figures/*.svg) are replaced, all together; nothing else there is touched.
    #[arg(long)]
    pub force: bool,
    /// Also write every figure as DIR/NAME.svg (an existing directory), e.g. docs/figures.
    #[arg(long, value_name = "DIR")]
    pub figures: Option<PathBuf>,
    /// Impulse of each Table A2 case (N s for forces, N m s for torques).
    #[arg(long, default_value_t = TABLE_A2_IMPULSE, value_parser = positive_f64)]
    pub impulse: f64,
    /// Print no warnings and no progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// A progress bar on stderr, or nothing when stderr is not a terminal or with --quiet.
struct Bar(ProgressBar);

impl report::sections::Progress for Bar {
    fn step(&mut self, what: &str) {
        self.0.inc(1);
        self.0.set_message(what.to_string());
    }
}

/// The number of progress steps of a report (see `report::sections::build`).
const STEPS: u64 = 9;

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    if let Some(dir) = &args.figures
        && !dir.is_dir()
    {
        anyhow::bail!("--figures {}: not an existing directory", dir.display());
    }
    let loaded = load(args.model.as_deref(), args.quiet)?;
    let bar = if args.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(STEPS);
        bar.set_style(
            ProgressStyle::with_template(
                "{prefix} [{elapsed_precise}] [{bar:30}] {pos}/{len} {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        bar.set_prefix("report");
        bar.enable_steady_tick(std::time::Duration::from_millis(250));
        bar
    };
    let mut progress = Bar(bar);
    let inputs = Inputs {
        loaded: &loaded,
        text: &loaded.text,
        impulse: args.impulse,
    };
    let built = report::build(&inputs, &mut progress)?;
    report::write_dir(&built, &args.out, args.force)?;
    if let Some(dir) = &args.figures {
        report::write_figures(&built, dir)?;
    }
    progress.0.finish_and_clear();
    if !args.quiet {
        let s = built.summary(&args.out);
        eprintln!(
            "wrote {} ({} figures; {} of {} checks passed{})",
            s.index,
            s.figures.len(),
            s.passed,
            s.passed + s.failed,
            if s.not_applicable > 0 {
                format!(", {} not applicable", s.not_applicable)
            } else {
                String::new()
            }
        );
    }
    Ok(())
}
