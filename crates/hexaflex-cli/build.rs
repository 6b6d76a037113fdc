//! Builds the FMU binary that `hexaflex export --format fmu` packs: the `hexaflex-fmu` crate's
//! sources compiled by the same `rustc`, for the same target, as a `cdylib` in `OUT_DIR`, which
//! `src/cmd/fmu.rs` embeds with `include_bytes!`.
//!
//! Why not another way: a nested `cargo build` would need its own target directory and
//! registry access and doubles the build; an artifact dependency is unstable in cargo; looking
//! for the library next to the executable breaks `cargo install` and `cargo run -p
//! hexaflex-cli` (which does not build a workspace member it does not depend on). The FMU crate
//! depends on std only, so one `rustc` call (a second or two) builds it, here, every time the
//! command is built.
//!
//! When that call fails (a target whose FMI platform is unknown, say), the build goes on with
//! an empty binary and a warning, and `export --format fmu` says so in one line.

use std::path::PathBuf;
use std::process::Command;

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let source_dir = manifest.join("../hexaflex-fmu/src");
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").unwrap_or_default());
    let target = std::env::var("TARGET").unwrap_or_default();
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    println!("cargo:rerun-if-changed={}", source_dir.display());
    println!("cargo:rerun-if-changed=build.rs");

    // The FMI 2.0 platform folder and the library's file name on it.
    let (platform, extension) = if target.contains("windows") {
        (
            if target.starts_with("x86_64") {
                "win64"
            } else {
                "win32"
            },
            "dll",
        )
    } else if target.contains("apple") {
        ("darwin64", "dylib")
    } else if target.starts_with("x86_64") && target.contains("linux") {
        ("linux64", "so")
    } else if target.starts_with("aarch64") && target.contains("linux") {
        ("aarch64-linux", "so")
    } else if target.starts_with("i686") && target.contains("linux") {
        ("linux32", "so")
    } else {
        ("", "")
    };
    let binary = out_dir.join("hexaflex_fmu.bin");
    let mut built = false;
    if !platform.is_empty() {
        let library = out_dir.join(format!("hexaflex_fmu.{extension}"));
        let status = Command::new(&rustc)
            .args(["--crate-name", "hexaflex_fmu", "--crate-type", "cdylib"])
            .args([
                "--edition",
                "2024",
                "-C",
                "opt-level=3",
                "--cap-lints",
                "allow",
            ])
            .args(["--target", &target])
            .arg("-o")
            .arg(&library)
            .arg(source_dir.join("lib.rs"))
            .status();
        match status {
            Ok(s) if s.success() => match std::fs::copy(&library, &binary) {
                Ok(_) => built = true,
                Err(e) => println!("cargo:warning=cannot copy the FMU binary: {e}"),
            },
            Ok(s) => println!("cargo:warning=the FMU binary did not build ({s})"),
            Err(e) => println!("cargo:warning=cannot run rustc for the FMU binary: {e}"),
        }
    } else {
        println!("cargo:warning=no FMI 2.0 platform for target {target}: no FMU export");
    }
    if !built {
        let _ = std::fs::write(&binary, b"");
    }
    println!("cargo:rustc-env=HEXAFLEX_FMU_PLATFORM={platform}");
    println!("cargo:rustc-env=HEXAFLEX_FMU_EXTENSION={extension}");
}
