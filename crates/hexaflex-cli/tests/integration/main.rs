//! The command's integration tests, one binary (one link, one set of monomorphised generics):
//! each module is one subject; `cargo test -p hexaflex-cli --test integration MODULE::` runs one.

mod analyze;
mod bad_input;
mod browser;
mod common;
mod examples;
mod export;
mod figures;
mod fmu;
mod leg_physics;
mod nastran;
mod pose;
mod readme;
mod reliability;
mod report;
mod simulate;
mod spacecraft;
mod uncertainty;
mod uncertainty_figures;
mod validate;
mod verify;
