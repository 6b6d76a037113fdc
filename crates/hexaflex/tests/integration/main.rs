//! The library's integration tests, one binary (one link, one set of monomorphised generics):
//! each module is one subject; `cargo test -p hexaflex --test integration MODULE::` runs one.

mod architecture;
mod common;
mod consistency;
mod damped_verification;
mod fast_path;
mod fuzz_model;
mod fuzz_scaling;
mod identification;
mod identities;
mod integrators;
mod kinematics;
mod leg_physics;
mod monte_carlo;
mod monte_carlo_free_base;
mod monte_carlo_full_physics;
mod multibody;
mod multibody_legs;
mod paper_case;
mod properties;
mod sensitivity;
mod spacecraft;
mod state_space;
mod validation;
mod verification;
mod workspace;
