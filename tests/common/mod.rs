//! Helpers shared by the end-to-end tests of the `floecrack` binary.

// Each test binary compiles this module and uses only some of it.
#![allow(dead_code)]

use std::ffi::OsStr;
use std::path::Path;
use std::process::{Command, Output};

/// The binary built for these tests, with `args`, ready to run.
pub fn command<I>(args: I) -> Command
where
    I: IntoIterator,
    I::Item: AsRef<OsStr>,
{
    let mut command = Command::new(env!("CARGO_BIN_EXE_floecrack"));
    command.args(args);
    command
}

/// Runs the binary built for these tests with `args`.
pub fn floecrack<I>(args: I) -> Output
where
    I: IntoIterator,
    I::Item: AsRef<OsStr>,
{
    command(args).output().expect("the floecrack binary runs")
}

/// Runs the binary with `args` in the folder `dir` (so that relative paths in `args` are
/// relative to it).
pub fn floecrack_in<I>(dir: impl AsRef<Path>, args: I) -> Output
where
    I: IntoIterator,
    I::Item: AsRef<OsStr>,
{
    command(args)
        .current_dir(dir)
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
