//! Every scenario in `examples/` runs, on a coarse mesh, and so does every `floecrack`
//! command its comments show: the examples cannot rot. The exact verification case is also
//! checked against its known result.

use serde_json::Value;
use std::path::{Path, PathBuf};

mod common;
use common::floecrack_in;

// Every command runs in the crate's folder, where the examples' comments mean it to be typed
// (their paths are relative to it).

/// The coarse mesh the examples run on here (50 m cells on the paper's 1 km floe).
const COARSE: [&str; 4] = ["--set", "mesh.nx=20", "--set", "mesh.ny=20"];

fn examples() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("examples/ exists")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

/// The commands shown in an example's comments (`#   floecrack ...`), as argument lists.
fn documented_commands(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .filter_map(|l| l.trim_start_matches('#').trim().strip_prefix("floecrack "))
        .map(|c| c.split_whitespace().map(str::to_string).collect())
        .collect()
}

#[test]
fn the_paper_examples_exist_and_explain_themselves() {
    let names: Vec<String> = examples()
        .iter()
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    for expected in [
        "paper-tension.toml",
        "paper-compression.toml",
        "paper-shear.toml",
        "paper-critical.toml",
        "verify-homogeneous.toml",
    ] {
        assert!(names.iter().any(|n| n == expected), "examples/{expected}");
    }
    for path in examples() {
        let text = std::fs::read_to_string(&path).expect("readable");
        assert!(
            text.contains("What you should see"),
            "{} does not say what the user should see",
            path.display()
        );
        assert!(
            !documented_commands(&text).is_empty(),
            "{} shows no command",
            path.display()
        );
    }
}

#[test]
fn every_example_runs_on_a_coarse_mesh() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    for (k, path) in examples().iter().enumerate() {
        let out = dir.path().join(format!("run-{k}"));
        let mut args: Vec<String> = ["run", "--quiet", "--fields", "none"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        args.push(path.to_string_lossy().into_owned());
        args.extend(["--out".to_string(), out.to_string_lossy().into_owned()]);
        args.extend(COARSE.iter().map(|s| s.to_string()));
        let result = floecrack_in(env!("CARGO_MANIFEST_DIR"), &args);
        assert!(
            result.status.success(),
            "{}: {}",
            path.display(),
            String::from_utf8_lossy(&result.stderr)
        );
        assert!(out.join("summary.json").is_file(), "{}", path.display());
        assert!(out.join("phase.png").is_file(), "{}", path.display());
    }
}

#[test]
fn every_documented_command_runs_on_a_coarse_mesh() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let mut ran = 0;
    for path in examples() {
        let text = std::fs::read_to_string(&path).expect("readable");
        for (k, mut args) in documented_commands(&text).into_iter().enumerate() {
            // The documented output folder goes to a temporary one.
            let out = dir.path().join(format!(
                "{}-{k}",
                path.file_stem().map_or("x".into(), |s| s.to_string_lossy())
            ));
            match args.iter().position(|a| a == "--out") {
                Some(i) if i + 1 < args.len() => args[i + 1] = out.to_string_lossy().into_owned(),
                _ => args.extend(["--out".to_string(), out.to_string_lossy().into_owned()]),
            }
            args.extend(COARSE.iter().map(|s| s.to_string()));
            args.push("--quiet".to_string());
            let result = floecrack_in(env!("CARGO_MANIFEST_DIR"), &args);
            assert!(
                result.status.success(),
                "{}: floecrack {}: {}",
                path.display(),
                args.join(" "),
                String::from_utf8_lossy(&result.stderr)
            );
            let written = if args[0] == "gallery" {
                "gallery.json"
            } else {
                "summary.json"
            };
            assert!(out.join(written).is_file(), "{}", args.join(" "));
            ran += 1;
        }
    }
    assert!(ran >= 5, "only {ran} documented commands");
}

#[test]
fn the_homogeneous_example_breaks_at_the_exact_peak_stress() {
    // docs/model.md: the homogeneous floe's peak traction is 72.22 kN/m; a ramp in 1 kN/m steps
    // holds at 72 and breaks at 73 kN/m, and the state stays homogeneous (min s = max s up
    // to the solver tolerance 1e-6) at every step before.
    let dir = tempfile::tempdir().expect("a temporary folder");
    let out = dir.path().join("homogeneous");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/verify-homogeneous.toml");
    let args: Vec<String> = [
        "run",
        "--quiet",
        path.to_str().expect("utf-8 path"),
        "--out",
        out.to_str().expect("utf-8 path"),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let result = floecrack_in(env!("CARGO_MANIFEST_DIR"), &args);
    assert!(result.status.success());
    let summary: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("summary.json")).expect("summary.json"),
    )
    .expect("JSON");
    assert_eq!(summary["critical_load"], 73000.0);
    let steps = summary["steps"].as_array().expect("steps");
    for step in &steps[..steps.len() - 1] {
        let (lo, hi) = (
            step["min_phase"].as_f64().expect("min s"),
            step["max_phase"].as_f64().expect("max s"),
        );
        assert!(hi - lo < 1e-6, "load {}: s in [{lo}, {hi}]", step["load"]);
    }
}
