//! Interruption: on SIGINT or SIGTERM every temporary file or directory the run has made is
//! removed, one line goes to stderr, and the process exits with 128 + the signal number (130
//! for SIGINT, 143 for SIGTERM), as a shell reports a process killed by that signal.
//!
//! The outputs are written to temporaries beside their targets and renamed into place when
//! complete (see `output`); each temporary is registered here while it exists. The signals are
//! received on a thread by `signal-hook` (the handler itself only wakes that thread, which is
//! what is safe in a signal handler), so the removal runs as ordinary code.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// The temporaries that exist now, with a serial number each.
static TEMPORARIES: Mutex<Vec<(u64, PathBuf)>> = Mutex::new(Vec::new());

/// The next serial number.
static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

fn temporaries() -> MutexGuard<'static, Vec<(u64, PathBuf)>> {
    // A panic while the list was held leaves it usable: it is a plain list of paths.
    TEMPORARIES
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Starts the thread that handles SIGINT and SIGTERM (once, at the start of `main`).
pub fn install() {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGINT, SIGTERM};
        match signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) {
            Ok(mut signals) => {
                std::thread::spawn(move || {
                    if let Some(signal) = signals.forever().next() {
                        interrupted(signal);
                    }
                });
            }
            Err(e) => eprintln!("warning: cannot handle interruptions: {e}"),
        }
    }
}

/// Removes the temporaries, says so and exits.
#[cfg(unix)]
fn interrupted(signal: i32) -> ! {
    use std::io::{IsTerminal, Write};
    // Held until the exit, so that no temporary is registered or renamed meanwhile.
    let list = temporaries();
    let mut removed = 0;
    for (_, path) in list.iter() {
        let gone = if path.is_dir() {
            std::fs::remove_dir_all(path)
        } else {
            std::fs::remove_file(path)
        };
        removed += usize::from(gone.is_ok());
    }
    let name = if signal == signal_hook::consts::SIGINT {
        "SIGINT"
    } else {
        "SIGTERM"
    };
    let mut stderr = std::io::stderr();
    // Over a progress bar's line, start a clean one.
    let clear = if stderr.is_terminal() {
        "\r\x1b[2K"
    } else {
        ""
    };
    let _ = writeln!(
        stderr,
        "{clear}interrupted by {name}: stopped; {removed} temporary file(s) removed"
    );
    std::process::exit(128 + signal)
}

/// A temporary path known to the interruption handler until this guard is dropped.
#[derive(Debug)]
pub struct Registered(u64);

/// Registers `path` (a file or a directory) for removal on interruption.
pub fn register(path: &Path) -> Registered {
    let id = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    temporaries().push((id, path.to_path_buf()));
    Registered(id)
}

impl Drop for Registered {
    fn drop(&mut self) {
        temporaries().retain(|(id, _)| *id != self.0);
    }
}
