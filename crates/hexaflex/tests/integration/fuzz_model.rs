//! A fuzz driver for the model parser and validator that runs on the stable toolchain, as an
//! ordinary test, for a bounded time (cargo-fuzz needs a nightly compiler).
//!
//! Each case is a mutation of one of the example models (`examples/*.toml`): a number replaced
//! by an extreme one (0, negative, 1e-300, 1e300, the float limits, NaN, inf, huge integers), a
//! line deleted or repeated, bytes flipped, inserted or removed, or the text cut short. Every
//! case must be parsed and validated without a panic; one that is accepted must then analyse
//! without a panic, and its result must be right or refused: finite frequencies, none of them
//! zero (a fixed base has no rigid-body mode), mass-normalised mode shapes.
//!
//! The generator is a seeded SplitMix64, so case `i` is the same case on every machine; a
//! failure prints the case's index and text. `HEXAFLEX_FUZZ_SECONDS` sets the time budget
//! (default 10 s; the cases run until it is spent or [`MAX_CASES`] are done), and
//! `HEXAFLEX_FUZZ_SEED` the seed.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::time::{Duration, Instant};

use hexaflex::{Analysis, Model};

/// The most cases one run tries.
const MAX_CASES: u64 = 1_000_000;

/// SplitMix64 (Steele, Lea and Flood, 2014): a small, fast, well-mixed generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Numbers that break naive numerics.
const EXTREMES: &[&str] = &[
    "0",
    "0.0",
    "-0.0",
    "-1",
    "-1e-12",
    "1e-300",
    "5e-324",
    "1e300",
    "1.7976931348623157e308",
    "-1.7976931348623157e308",
    "2.2250738585072014e-308",
    "1e150",
    "1e-150",
    "1e-9",
    "1e9",
    "1e20",
    "nan",
    "inf",
    "-inf",
    "123456789012345678901234567890",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551616",
    "0x10",
    "1_000",
    "\"text\"",
    "[]",
    "{}",
    "true",
];

/// The byte ranges of the numbers in `text` (a simple scan: digits with sign, point, exponent).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            || (matches!(b[i], b'-' | b'+') && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        let inside_word = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !inside_word {
            let start = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_digit()
                    || matches!(b[i], b'.' | b'e' | b'E' | b'_')
                    || (matches!(b[i], b'-' | b'+') && matches!(b[i - 1], b'e' | b'E')))
            {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

/// One mutation of `text`.
fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut s = text.to_string();
    // One to three mutations, numbers most often (they reach the numerics).
    for _ in 0..1 + rng.below(3) {
        match rng.below(10) {
            0..=5 => {
                let spans = numbers(&s);
                if spans.is_empty() {
                    continue;
                }
                let (a, b) = spans[rng.below(spans.len())];
                let new = match rng.below(3) {
                    0 => EXTREMES[rng.below(EXTREMES.len())].to_string(),
                    // Scaled by a power of ten (a unit mistake).
                    1 => format!("{}e{}", &s[a..b], [-12, -6, -3, 3, 6, 12][rng.below(6)]),
                    _ => format!("-{}", &s[a..b]),
                };
                s.replace_range(a..b, &new);
            }
            6 => {
                let lines: Vec<&str> = s.lines().collect();
                if lines.is_empty() {
                    continue;
                }
                let drop = rng.below(lines.len());
                let repeat = rng.below(2) == 0;
                let mut out = String::with_capacity(s.len() + 80);
                for (i, l) in lines.iter().enumerate() {
                    if i != drop || repeat {
                        out.push_str(l);
                        out.push('\n');
                    }
                    if i == drop && repeat {
                        out.push_str(l);
                        out.push('\n');
                    }
                }
                s = out;
            }
            7 => {
                let mut bytes = s.into_bytes();
                if !bytes.is_empty() {
                    let at = rng.below(bytes.len());
                    match rng.below(3) {
                        0 => bytes[at] ^= 1 << rng.below(8),
                        1 => {
                            bytes.remove(at);
                        }
                        _ => bytes.insert(at, b"=[]{}\"'#.,-\n\\\x00\x1b"[rng.below(14)]),
                    }
                }
                s = String::from_utf8_lossy(&bytes).into_owned();
            }
            8 => {
                let cut = rng.below(s.len() + 1);
                let cut = (0..=cut)
                    .rev()
                    .find(|&c| s.is_char_boundary(c))
                    .unwrap_or(0);
                s.truncate(cut);
            }
            _ => {
                // Two numbers swapped (a plausible slip that keeps the syntax).
                let spans = numbers(&s);
                if spans.len() < 2 {
                    continue;
                }
                let (i, j) = (rng.below(spans.len()), rng.below(spans.len()));
                let (x, y) = (spans[i.min(j)], spans[i.max(j)]);
                if x == y {
                    continue;
                }
                let (vx, vy) = (s[x.0..x.1].to_string(), s[y.0..y.1].to_string());
                s.replace_range(y.0..y.1, &vx);
                s.replace_range(x.0..x.1, &vy);
            }
        }
    }
    s
}

/// Parses, validates and (if valid) analyses `text`; `Err` describes a wrong answer.
fn exercise(text: &str) -> Result<&'static str, String> {
    let Ok((model, _warnings)) = Model::from_toml_str(text) else {
        return Ok("refused");
    };
    let Ok(analysis) = Analysis::try_new(&model, 1.0) else {
        return Ok("analysis refused");
    };
    let f = analysis.modes.frequencies_hz();
    if let Some(bad) = f.iter().find(|v| !v.is_finite() || **v <= 0.0) {
        return Err(format!("a frequency of {bad} Hz in {f:?}"));
    }
    // Mass-normalised: Φᵀ M Φ = I, to a precision that scales with nothing.
    let phi = analysis.modes.shapes();
    let m = hexaflex::math::to_dynamic(&analysis.mass_matrix);
    let gram = phi.transpose() * m * phi;
    let worst = (0..6)
        .flat_map(|i| (0..6).map(move |j| (i, j)))
        .map(|(i, j)| (gram[(i, j)] - f64::from(u8::from(i == j))).abs())
        .fold(0.0_f64, f64::max);
    if worst.is_nan() || worst >= 1e-6 {
        return Err(format!("Φᵀ M Φ differs from I by {worst:e}"));
    }
    Ok("analysed")
}

#[test]
fn mutated_models_never_panic_and_never_give_a_wrong_answer() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut seeds: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    seeds.sort();
    assert!(seeds.len() >= 5, "the example models are the seeds");
    let seconds: f64 = std::env::var("HEXAFLEX_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10.0);
    let seed: u64 = std::env::var("HEXAFLEX_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(16);
    let budget = Duration::from_secs_f64(seconds);
    let started = Instant::now();
    // A panic is reported by the test, not printed once per case.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut rng = Rng(seed);
    let mut counts = std::collections::BTreeMap::<&str, u64>::new();
    let mut failure = None;
    let mut case = 0;
    while case < MAX_CASES && started.elapsed() < budget {
        let (name, text) = &seeds[rng.below(seeds.len())];
        let mutant = mutate(text, &mut rng);
        match catch_unwind(AssertUnwindSafe(|| exercise(&mutant))) {
            Ok(Ok(outcome)) => *counts.entry(outcome).or_default() += 1,
            Ok(Err(wrong)) => {
                failure = Some(format!("case {case} (from {name}): {wrong}\n{mutant}"));
                break;
            }
            Err(panic) => {
                let what = panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                failure = Some(format!(
                    "case {case} (from {name}) panicked: {what}\n{mutant}"
                ));
                break;
            }
        }
        case += 1;
    }
    std::panic::set_hook(hook);
    if let Some(f) = failure {
        panic!("seed {seed}, {f}");
    }
    println!(
        "{case} cases in {:.1} s (seed {seed}): {counts:?}",
        started.elapsed().as_secs_f64()
    );
    // The mutations reach every stage: some cases are refused, some analysed.
    assert!(counts.get("refused").copied().unwrap_or(0) > 0);
    assert!(counts.get("analysed").copied().unwrap_or(0) > 0);
}

#[test]
fn the_number_scanner_finds_numbers_and_not_names() {
    let text = "leg1 = 1.5e-3\nx = [-2, 3_000]\nname = \"a2b\"";
    let found: Vec<&str> = numbers(text).iter().map(|&(a, b)| &text[a..b]).collect();
    assert_eq!(found, ["1.5e-3", "-2", "3_000"]);
}

/// A leg's modal summary read as a model gets one line that says what the file is.
#[test]
fn a_modal_summary_given_as_a_model_is_named_as_such() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/athena_leg_modes.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let err = Model::from_toml_str(&text).unwrap_err().to_string();
    assert!(err.contains("leg's modal summary, not a model"), "{err}");
    assert!(!err.contains('\n'));
}
