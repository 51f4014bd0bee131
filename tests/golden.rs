//! Golden files: the `summary.json` of a set of runs, made by the build before the numerics were
//! restructured into a `Problem` and a solver by responsibility (tests/data/golden/). Every
//! later build must reproduce them: verdicts, critical loads, step counts and iteration counts
//! identically, every other number to 1e-9 relative. Exempt are the wall-clock `seconds`, the
//! `timings` table, and the traction ramp's `reaction`, which the old build reported as
//! load × edge length and the new one measures; it is checked against that product instead.
//! Keys and warnings the new build adds (mesh quality figures, the resolution guard) are
//! allowed; none may disappear.
//!
//! To regenerate after an intended, explained numerical change:
//! `FLOECRACK_BLESS=1 cargo test --release --test golden` (and say why in the commit).

mod common;

use common::floecrack;
use serde_json::Value;
use std::path::Path;

/// The small random floe of the paper-observation tests: 200 m, the paper's 5 m cells.
const SMALL: &[&str] = &[
    "floe.width=200",
    "floe.height=200",
    "mesh.nx=40",
    "mesh.ny=40",
    "thickness.kind=dfn",
    "thickness.length_range=[100,300]",
];

/// The paper's 1 km floe on a 40 × 40 mesh (25 m cells).
const COARSE: &[&str] = &["mesh.nx=40", "mesh.ny=40"];

/// (name, base settings, extra settings) of every golden run.
const CASES: &[(&str, &[&str], &[&str])] = &[
    ("uniform-ramp", COARSE, &[]),
    ("line-ramp", COARSE, &["thickness.kind=line"]),
    (
        "dfn-tension",
        SMALL,
        &[
            "thickness.seed=1",
            "loading.kind=tension",
            "loading.displacement=2e-3",
        ],
    ),
    (
        "dfn-shear",
        SMALL,
        &[
            "thickness.seed=1",
            "loading.kind=shear",
            "loading.displacement=2e-2",
        ],
    ),
    (
        "dfn-compression",
        SMALL,
        &[
            "thickness.seed=1",
            "loading.kind=compression",
            "loading.displacement=2e-3",
        ],
    ),
    ("dfn-ramp", SMALL, &["thickness.seed=3"]),
    (
        "dfn-bisect",
        SMALL,
        &["thickness.seed=3", "loading.search=bisect"],
    ),
    (
        "options-ramp",
        SMALL,
        &[
            "thickness.seed=4",
            "thickness.sampling=quadrature",
            "solver.phase_mass=lumped",
            "solver.phase_bc=natural",
            "material.lame=plane-stress",
            "material.psi=paper-literal",
            "boundary.right=roller",
        ],
    ),
    (
        "plain-reset",
        SMALL,
        &[
            "thickness.seed=5",
            "solver.acceleration=none",
            "solver.elasticity_solver=direct",
            "solver.phase_solver=direct",
            "solver.start=reset",
            "solver.early_stop=false",
            "solver.max_iterations=150",
        ],
    ),
];

fn golden_path(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/golden")
        .join(format!("{name}.json"))
}

fn run_case(base: &[&str], extra: &[&str], out: &Path) -> Value {
    let mut args = vec!["run", "--quiet", "--fields", "none", "--out"];
    let out_str = out.to_str().expect("a UTF-8 temporary path");
    args.push(out_str);
    for s in base.iter().chain(extra) {
        args.push("--set");
        args.push(s);
    }
    let result = floecrack(&args);
    assert!(
        result.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&result.stderr)
    );
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("summary.json parses")
}

/// Compares `new` with `old` at `path`; pushes every difference onto `errors`.
fn compare(path: &str, old: &Value, new: &Value, errors: &mut Vec<String>) {
    match (old, new) {
        (Value::Object(a), Value::Object(b)) => {
            let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
            for k in keys {
                if k == "seconds" || k == "timings" {
                    continue;
                }
                let p = format!("{path}.{k}");
                if k == "warnings" {
                    // New checks may add warnings (the resolution guard); none may vanish.
                    let new: Vec<&Value> = b
                        .get(k)
                        .and_then(Value::as_array)
                        .map(|v| v.iter().collect())
                        .unwrap_or_default();
                    for w in a.get(k).and_then(Value::as_array).into_iter().flatten() {
                        if !new.contains(&w) {
                            errors.push(format!("{p}: warning {w} is gone"));
                        }
                    }
                    continue;
                }
                match (a.get(k), b.get(k)) {
                    (Some(x), Some(y)) => compare(&p, x, y, errors),
                    // A key the new build adds (new mesh figures) is not a change.
                    (None, Some(_)) => {}
                    _ => errors.push(format!("{p}: missing in the new summary")),
                }
            }
        }
        (Value::Array(a), Value::Array(b)) => {
            if a.len() != b.len() {
                errors.push(format!("{path}: length {} vs {}", a.len(), b.len()));
                return;
            }
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                compare(&format!("{path}[{i}]"), x, y, errors);
            }
        }
        (Value::Number(x), Value::Number(y)) if x.is_f64() || y.is_f64() => {
            let (x, y) = (
                x.as_f64().unwrap_or(f64::NAN),
                y.as_f64().unwrap_or(f64::NAN),
            );
            // 1e-9 relative: far above a change of summation order (1e-15 per operation,
            // amplified by the condition of the systems), far below any real change. A
            // floor of 1e-300 lets exact zeros compare.
            if (x - y).abs() > 1e-9 * x.abs().max(y.abs()).max(1e-300) {
                errors.push(format!("{path}: {x} vs {y}"));
            }
        }
        _ => {
            if old != new {
                errors.push(format!("{path}: {old} vs {new}"));
            }
        }
    }
}

#[test]
fn summaries_match_the_golden_files() {
    let bless = std::env::var_os("FLOECRACK_BLESS").is_some();
    let dir = tempfile::tempdir().expect("a temporary folder");
    let mut errors = Vec::new();
    for (name, base, extra) in CASES {
        let mut new = run_case(base, extra, &dir.path().join(name));
        let path = golden_path(name);
        if bless {
            std::fs::create_dir_all(path.parent().expect("a parent")).expect("the golden folder");
            let text = serde_json::to_string_pretty(&new).expect("JSON") + "\n";
            std::fs::write(&path, text).expect("the golden file is written");
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("the golden file exists");
        let mut old: Value = serde_json::from_str(&text).expect("the golden file parses");
        let ramp = new["steps"][0]["load"].is_number();
        if ramp {
            // The measured reaction on the loaded edge balances the applied traction once a
            // step has converged: u solves K(s_prev)u = f, and s moved by less than ϵ = 1e-6
            // since, so K(s)u − f is of relative size ~2ϵ. An early-stopped breaking step is
            // no equilibrium (the crack is still running) and is not checked.
            let height = if name.starts_with("dfn")
                || name.starts_with("options")
                || name.starts_with("plain")
            {
                200.0
            } else {
                1000.0
            };
            for (k, step) in new["steps"].as_array().expect("steps").iter().enumerate() {
                if step["converged"] != Value::Bool(true) {
                    continue;
                }
                let load = step["load"].as_f64().expect("a load");
                let reaction = step["reaction"].as_f64().expect("a reaction");
                let expected = load * height;
                assert!(
                    (reaction - expected).abs() <= 1e-5 * expected,
                    "{name} step {k}: measured reaction {reaction} N vs load × height {expected} N"
                );
            }
            for v in [&mut old, &mut new] {
                for step in v["steps"].as_array_mut().expect("steps") {
                    step["reaction"] = Value::Null;
                }
            }
        }
        let before = errors.len();
        compare(name, &old, &new, &mut errors);
        if errors.len() > before {
            errors.insert(before, format!("--- {name} differs:"));
        }
    }
    assert!(errors.is_empty(), "{}", errors.join("\n"));
}
