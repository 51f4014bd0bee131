//! Helpers shared by the end-to-end tests of the `floecrack` binary.

// Each test binary compiles this module and uses only some of it.
#![allow(dead_code)]

use std::process::{Command, Output};

/// Runs the binary built for these tests with `args`.
pub fn floecrack(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_floecrack"))
        .args(args)
        .output()
        .expect("the floecrack binary runs")
}

/// A small random floe under a traction ramp: 20 × 20 cells, seed 3, 10 kN/m steps; it
/// breaks within a few load steps and runs in well under a second.
pub const SMALL_RAMP: [&str; 12] = [
    "--set",
    "mesh.nx=20",
    "--set",
    "mesh.ny=20",
    "--set",
    "thickness.kind=dfn",
    "--set",
    "thickness.seed=3",
    "--set",
    "loading.step=10000",
    "--set",
    "solver.tolerance=1e-5",
];
