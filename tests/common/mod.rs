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

/// Copies the folder `from` into `to`, recursively (to damage a copy of an ensemble).
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("a folder");
    for entry in std::fs::read_dir(from).expect("a readable folder") {
        let entry = entry.expect("an entry");
        let target = to.join(entry.file_name());
        if entry.file_type().expect("a file type").is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).expect("a copy");
        }
    }
}

/// Runs a tiny ensemble (three floes on 6 × 6 cells, seed 1) into `out`.
pub fn run_tiny_ensemble(out: &Path) {
    let o = tiny_ensemble_output(out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Runs (or continues) the tiny ensemble of [`run_tiny_ensemble`] into `out`, whatever the
/// outcome.
pub fn tiny_ensemble_output(out: &Path) -> Output {
    floecrack([
        "ensemble",
        "--seed",
        "1",
        "--samples",
        "3",
        "--jobs",
        "1",
        "--quiet",
        "--out",
        out.to_str().expect("UTF-8"),
        "--set",
        "mesh.nx=6",
        "--set",
        "mesh.ny=6",
        "--set",
        "loading.step=20000",
    ])
}
