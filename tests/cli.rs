//! End-to-end tests of `floecrack run`: the output contract, reproducibility, and exit
//! statuses for bad input and numerical failure.

use serde_json::Value;
use std::path::Path;
use std::process::Output;

mod common;
mod vtu_reader;
use common::{SMALL_RAMP, floecrack};
use vtu_reader::{CELL_FIELDS, POINT_FIELDS};

fn run_small(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    args.extend_from_slice(&SMALL_RAMP);
    floecrack(&args)
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The summary with every timing field (`seconds`, `timings`) removed.
fn without_timing(mut v: Value) -> Value {
    if let Value::Object(map) = &mut v {
        map.remove("seconds");
        map.remove("timings");
        for key in ["steps", "settle"] {
            if let Some(Value::Array(steps)) = map.get_mut(key) {
                for s in steps {
                    if let Value::Object(step) = s {
                        step.remove("seconds");
                    }
                }
            }
        }
    }
    v
}

#[test]
fn run_writes_the_contracted_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let result = run_small(&out, &[]);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let summary = read_json(&out.join("summary.json"));
    for key in [
        "fractured",
        "critical_load",
        "seconds",
        "warnings",
        "mesh",
        "steps",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(summary["mesh"]["nodes"], 441);
    assert_eq!(summary["mesh"]["triangles"], 800);
    assert_eq!(summary["mesh"]["cell_size"], 50.0);
    let steps = summary["steps"].as_array().unwrap();
    for key in [
        "load",
        "iterations",
        "converged",
        "max_phase_change",
        "min_phase",
        "max_phase",
        "max_displacement",
        "reaction",
        "elastic_energy",
        "surface_energy",
        "fractured",
        "seconds",
    ] {
        assert!(steps[0].get(key).is_some(), "steps lack {key}");
    }
    // The ramp stops at the first broken step, which is the critical load.
    if summary["fractured"] == true {
        assert_eq!(summary["critical_load"], steps.last().unwrap()["load"]);
    }
    // One progress line per load step, and the cell-size warning.
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(
        stderr.lines().filter(|l| l.starts_with("step ")).count(),
        steps.len()
    );
    assert!(
        summary["warnings"][0]
            .as_str()
            .unwrap()
            .contains("cell size 50 m")
    );
    // fields.vtu, read back by an independent parser, holds the mesh and the final state the
    // summary describes, to the bit (the summary's floats round-trip).
    let vtu = vtu_reader::read(&out.join("fields.vtu"));
    assert_eq!((vtu.points, vtu.cells), (441, 800));
    assert_eq!(vtu.point_layout(), POINT_FIELDS);
    assert_eq!(vtu.cell_layout(), CELL_FIELDS);
    // The final state: the settled crack's last step (settled by default), else the ramp's.
    let last = summary["settle"]
        .as_array()
        .and_then(|settle| settle.last())
        .unwrap_or_else(|| steps.last().unwrap());
    let s = &vtu.point("s").values;
    let min = s.iter().copied().fold(f64::INFINITY, f64::min);
    let max = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(
        (min, max),
        (
            last["min_phase"].as_f64().unwrap(),
            last["max_phase"].as_f64().unwrap()
        )
    );
    let max_u = vtu
        .point("u")
        .values
        .chunks_exact(3)
        .map(|u| {
            assert_eq!(u[2], 0.0);
            u[0].hypot(u[1])
        })
        .fold(0.0, f64::max);
    assert_eq!(max_u, last["max_displacement"].as_f64().unwrap());
    // The thickness reaches the summary's smallest nodal value and never exceeds the intact
    // 1 m (the default thickness.value).
    let h = &vtu.point("h").values;
    let h_min = h.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(h_min, summary["thickness"]["min"].as_f64().unwrap());
    assert!(h.iter().all(|&h| h <= 1.0));
}

#[test]
fn same_configuration_gives_identical_outputs_and_config_reproduces() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        dir.path().join("a"),
        dir.path().join("b"),
        dir.path().join("c"),
    );
    assert!(run_small(&a, &[]).status.success());
    assert!(run_small(&b, &[]).status.success());
    let again = floecrack(&[
        "run",
        a.join("config.toml").to_str().unwrap(),
        "--out",
        c.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(again.status.success());
    let reference = without_timing(read_json(&a.join("summary.json")));
    for other in [&b, &c] {
        assert_eq!(
            reference,
            without_timing(read_json(&other.join("summary.json")))
        );
        assert_eq!(
            std::fs::read(a.join("fields.vtu")).unwrap(),
            std::fs::read(other.join("fields.vtu")).unwrap()
        );
        assert_eq!(
            std::fs::read_to_string(a.join("config.toml")).unwrap(),
            std::fs::read_to_string(other.join("config.toml")).unwrap()
        );
    }
    assert_eq!(
        reference["thickness"]["segments"].as_array().unwrap().len(),
        10
    );
}

/// Runs with bad input and checks exit status 2, a message naming `key`, and no summary.
fn refuses(args: &[&str], config: Option<&str>, key: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut full = vec!["run".to_string()];
    if let Some(text) = config {
        let path = dir.path().join("bad.toml");
        std::fs::write(&path, text).unwrap();
        full.push(path.to_str().unwrap().to_string());
    }
    full.extend([
        "--out".to_string(),
        out.to_str().unwrap().to_string(),
        "--quiet".to_string(),
    ]);
    full.extend(args.iter().map(|s| s.to_string()));
    let refs: Vec<&str> = full.iter().map(String::as_str).collect();
    let result = floecrack(&refs);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(
        stderr.contains(key),
        "{args:?}: message does not name {key}: {stderr}"
    );
    assert!(!out.join("summary.json").exists());
}

#[test]
fn bad_input_exits_with_status_2_and_names_the_key() {
    refuses(&["--set", "mesh.nx=0"], None, "mesh.nx");
    refuses(
        &["--set", "material.poisson_ratio=0.5"],
        None,
        "material.poisson_ratio",
    );
    refuses(&["--set", "floe.width=-1"], None, "floe.width");
    refuses(&["--set", "thickness.value=-0.5"], None, "thickness.value");
    refuses(&["--set", "loading.step=0"], None, "loading.step");
    refuses(&["--set", "mesh.nx=ten"], None, "mesh.nx");
    refuses(&["--set", "solver.colour=blue"], None, "colour");
    refuses(&["--set", "loading.kind=pull"], None, "pull");
    refuses(&[], Some("[mesh]\nnx = 10\nny = -3\n"), "ny");
    refuses(&[], Some("[material]\ntoughness = 0\n"), "line 2");
    refuses(&[], Some("[mesh]\nnx = \n"), "line 2");
    refuses(
        &[],
        Some(
            "[thickness]\nkind = \"segments\"\n[[thickness.segments]]\na = [0, 0]\nb = [1, 1]\nheight = -1\n",
        ),
        "thickness.segments[0].height",
    );
    refuses(
        &["--set", "thickness.kind=segments"],
        None,
        "thickness.segments",
    );
    refuses(&["no-such-file.toml"], None, "no-such-file.toml");
    // Multigrid needs the structured mesh's nested coarse meshes.
    refuses(
        &[
            "--set",
            "solver.elasticity_solver=multigrid",
            "--set",
            "mesh.nx=21",
        ],
        None,
        "solver.elasticity_solver",
    );
    refuses(
        &[
            "--set",
            "solver.elasticity_solver=multigrid",
            "--set",
            "mesh.kind=delaunay",
        ],
        None,
        "solver.elasticity_solver",
    );
}

#[test]
fn numerical_failure_exits_with_status_1_and_writes_no_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // E near the largest double overflows the stiffness of 1 m cells.
    let result = floecrack(&[
        "run",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "floe.width=10",
        "--set",
        "floe.height=10",
        "--set",
        "mesh.nx=10",
        "--set",
        "mesh.ny=10",
        "--set",
        "material.youngs_modulus=1.7e308",
    ]);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("not finite"), "{stderr}");
    assert!(!out.join("summary.json").exists());
}

#[test]
fn warnings_name_the_floor_and_an_unbroken_ramp() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("floor");
    // A line of zero thickness needs the floor; a ramp stopped at 10 kN/m cannot break it.
    let result = floecrack(&[
        "run",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--set",
        "mesh.nx=10",
        "--set",
        "mesh.ny=10",
        "--set",
        "thickness.kind=line",
        "--set",
        "thickness.height=0",
        "--set",
        "thickness.mollifier_width=60",
        "--set",
        "loading.max=10000",
    ]);
    assert!(result.status.success());
    let summary = read_json(&out.join("summary.json"));
    let warnings: Vec<&str> = summary["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(Value::as_str)
        .collect();
    assert!(
        warnings.iter().any(|w| w.contains("thickness.floor")),
        "{warnings:?}"
    );
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("without complete fracture")),
        "{warnings:?}"
    );
    assert_eq!(summary["thickness"]["floor_active"], true);
    assert_eq!(summary["thickness"]["min"], 1e-3);
    assert_eq!(summary["fractured"], false);
    assert!(summary["critical_load"].is_null());
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("warning: the thickness floor"), "{stderr}");
}

#[test]
fn an_output_folder_that_cannot_be_written_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    // A regular file where the folder should be.
    let blocker = dir.path().join("file");
    std::fs::write(&blocker, b"not a folder").unwrap();
    let out = blocker.join("out");
    let result = floecrack(&["run", "--out", out.to_str().unwrap(), "--set", "mesh.nx=2"]);
    assert_eq!(result.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&result.stderr).contains("cannot write"));
}

/// `floecrack config` prints the resolved defaults (the configuration an empty file gives,
/// key for key), takes `--set`, and refuses a bad value as a run does.
#[test]
fn config_prints_the_resolved_configuration() {
    let o = floecrack(&["config"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let printed: floecrack::io::config::Config =
        toml::from_str(&String::from_utf8_lossy(&o.stdout)).expect("TOML of a configuration");
    let defaults = floecrack::io::config::Config::load(None, &[]).expect("the defaults");
    assert_eq!(printed, defaults);
    assert_eq!(printed.mesh.nx, 200);
    assert_eq!(printed.loading.displacement, Some(defaults.displacement()));
    let o = floecrack(&["config", "--set", "mesh.nx=50"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("nx = 50"), "{text}");
    let o = floecrack(&["config", "--set", "mesh.nx=0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("mesh.nx"));
    assert!(o.stdout.is_empty());
}
