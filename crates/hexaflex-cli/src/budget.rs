//! Memory budgets: every allocation whose size a user chooses (`montecarlo --samples`, a sweep
//! grid, `bode --points`) is estimated and checked here before it is made,
//! so that a large request ends in a clear error with the estimate instead of an abort.
//!
//! The limit is the memory available now (`MemAvailable` of `/proc/meminfo` on Linux) less a
//! quarter for everything else; where that cannot be read, [`FALLBACK_LIMIT_BYTES`].

use anyhow::{Result, bail};

/// The limit where the available memory cannot be read: 4 GiB, what a small machine has free.
pub const FALLBACK_LIMIT_BYTES: u64 = 4 << 30;

/// The memory this run may use, in bytes.
pub fn limit_bytes() -> u64 {
    available_bytes().map_or(FALLBACK_LIMIT_BYTES, |a| a / 4 * 3)
}

/// `MemAvailable` (bytes), where the system says.
fn available_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// Bytes as text: `3.2 GB`.
pub fn human(bytes: f64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut v = bytes;
    let mut unit = 0;
    while v >= 1000.0 && unit + 1 < units.len() {
        v /= 1000.0;
        unit += 1;
    }
    if v.is_finite() {
        format!("{v:.1} {}", units[unit])
    } else {
        "more than any machine has".to_string()
    }
}

/// Fails unless `count` items of `bytes_each` fit in [`limit_bytes`]; `what` names the request
/// (the option and its value) and `hint` says how to ask for less.
pub fn ensure_fits(what: &str, count: f64, bytes_each: f64, hint: &str) -> Result<()> {
    let need = count * bytes_each;
    let limit = limit_bytes();
    if need.is_nan() || need > limit as f64 {
        bail!(
            "{what} needs about {} of memory ({count:.0} × {bytes_each} bytes), more than the {} this run may use; {hint}",
            human(need),
            human(limit as f64)
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn estimates_are_checked_against_the_limit() {
        assert!(ensure_fits("--samples 10", 10.0, 48.0, "").is_ok());
        let e = ensure_fits("--samples 1e18", 1e18, 48.0, "use fewer")
            .unwrap_err()
            .to_string();
        assert!(e.contains("48.0 EB") && e.contains("use fewer"), "{e}");
        assert!(ensure_fits("x", f64::INFINITY, 1.0, "").is_err());
        assert_eq!(human(1.5e9), "1.5 GB");
    }
}
