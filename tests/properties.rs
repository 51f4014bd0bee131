//! Property-based tests of the input promises (README, exit status): random configurations,
//! random keys and values of every type, and random results files, fed to the parser, the
//! validator, `run`, `report` and `merge` on tiny meshes. Only the promises are asserted:
//! the exit status is 0, 1 or 2, a failure says something, a failure leaves no
//! `summary.json`, nothing panics, and a success writes only finite numbers.
//!
//! The number of cases is small enough for CI (about a minute in all); for a longer search,
//! `FLOECRACK_PROPTEST_CASES=2000 cargo test --release --test properties`.

use floecrack::io::config::{Config, ConfigSource};
use proptest::prelude::*;
use std::path::Path;
use std::process::Output;

mod common;
use common::{copy_dir, floecrack, run_tiny_ensemble};

/// Cases per property: the environment's `FLOECRACK_PROPTEST_CASES`, or `default`.
fn cases(default: u32) -> ProptestConfig {
    let n = std::env::var("FLOECRACK_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default);
    ProptestConfig {
        cases: n,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Keys of the configuration, some misspelt, some unknown.
const KEYS: &[&str] = &[
    "floe.width",
    "floe.height",
    "floe.shape",
    "floe.outline",
    "floe.holes",
    "mesh.nx",
    "mesh.ny",
    "mesh.kind",
    "mesh.cell_size",
    "mesh.fine_cell_size",
    "mesh.min_angle",
    "mesh.diagonal",
    "material.youngs_modulus",
    "material.poisson_ratio",
    "material.toughness",
    "material.length_scale",
    "material.residual_stiffness",
    "material.lame",
    "material.psi",
    "material.density",
    "thickness.kind",
    "thickness.value",
    "thickness.floor",
    "thickness.height",
    "thickness.count",
    "thickness.seed",
    "thickness.center",
    "thickness.angle",
    "thickness.length",
    "thickness.length_range",
    "thickness.height_range",
    "thickness.angle_range",
    "thickness.segments",
    "thickness.mollifier_width",
    "thickness.mollifier_spread",
    "boundary.right",
    "boundary.support",
    "loading.kind",
    "loading.start",
    "loading.step",
    "loading.max",
    "loading.displacement",
    "loading.search",
    "solver.tolerance",
    "solver.max_iterations",
    "solver.anderson_depth",
    "solver.phase_mass",
    "fracture.min_phase",
    "fracture.phase_threshold",
    "fracture.settle",
    "fracture.test",
    "mesh.nxx",
    "nonsense",
    "loads",
];

/// A TOML value of any type, with extreme numbers.
fn value() -> impl Strategy<Value = String> {
    let number = prop_oneof![
        Just("0".to_string()),
        Just("-0.0".to_string()),
        Just("1e308".to_string()),
        Just("-1e308".to_string()),
        Just("5e-324".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("9223372036854775807".to_string()),
        Just("-9223372036854775808".to_string()),
        (-1e6f64..1e6).prop_map(|v| format!("{v:e}")),
        (0u32..500).prop_map(|v| v.to_string()),
    ];
    let leaf = prop_oneof![
        number.clone(),
        Just("true".to_string()),
        Just("\"tension\"".to_string()),
        Just("\"line\"".to_string()),
        Just("\"\"".to_string()),
        "[a-z]{0,6}".prop_map(|s| format!("\"{s}\"")),
    ];
    prop_oneof![
        3 => leaf.clone(),
        1 => prop::collection::vec(number.clone(), 0..4).prop_map(|v| format!("[{}]", v.join(", "))),
        1 => prop::collection::vec(prop::collection::vec(number, 0..3), 0..3).prop_map(|v| {
            let rows: Vec<String> = v.iter().map(|r| format!("[{}]", r.join(", "))).collect();
            format!("[{}]", rows.join(", "))
        }),
        1 => Just("{a = [0, 0], b = [1, 1], height = 0.1}".to_string()),
    ]
}

/// `key = value` lines, each under its table.
fn document() -> impl Strategy<Value = Vec<(String, String)>> {
    prop::collection::vec((prop::sample::select(KEYS), value()), 0..6)
        .prop_map(|v| v.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
}

fn toml_text(pairs: &[(String, String)]) -> String {
    // Dotted keys at the top level are valid TOML for any table.
    pairs.iter().map(|(k, v)| format!("{k} = {v}\n")).collect()
}

proptest! {
    #![proptest_config(cases(400))]

    #[test]
    fn the_parser_and_validator_never_panic(file in document(), overrides in document()) {
        let source = ConfigSource {
            file: Some(("random.toml".to_string(), toml_text(&file))),
            overrides: overrides.iter().map(|(k, v)| format!("{k}={v}")).collect(),
        };
        let outcome = std::panic::catch_unwind(|| Config::from_source(&source).map(|_| ()));
        prop_assert!(outcome.is_ok(), "panicked on {source:?}");
        if let Ok(Err(e)) = outcome {
            prop_assert!(!e.to_string().trim().is_empty());
        }
    }
}

fn status_is_promised(o: &Output, out: &Path, what: &str) -> Result<(), TestCaseError> {
    let code = o.status.code();
    let stderr = String::from_utf8_lossy(&o.stderr);
    prop_assert!(
        matches!(code, Some(0..=2)),
        "{what}: exit {code:?}: {stderr}"
    );
    prop_assert!(!stderr.contains("panicked"), "{what}: {stderr}");
    if code != Some(0) {
        prop_assert!(
            stderr.contains("error"),
            "{what}: a failure without a message"
        );
        prop_assert!(
            !out.join("summary.json").exists(),
            "{what}: summary.json after a failure"
        );
    }
    Ok(())
}

/// Every number in a JSON document (JSON cannot hold inf or NaN: serde writes them as
/// null, so a null where a number belongs is caught by the energy check below).
fn energies_are_finite(summary: &serde_json::Value) -> bool {
    summary["steps"].as_array().is_none_or(|steps| {
        steps.iter().all(|s| {
            ["elastic_energy", "surface_energy"].iter().all(|k| {
                s.get(*k)
                    .is_none_or(|v| v.as_f64().is_some_and(f64::is_finite))
            })
        })
    })
}

/// Keys whose values a run on a tiny mesh can take in a moment.
const RUN_KEYS: &[&str] = &[
    "material.youngs_modulus",
    "material.poisson_ratio",
    "material.toughness",
    "material.length_scale",
    "thickness.value",
    "thickness.floor",
    "thickness.height",
    "thickness.kind",
    "loading.kind",
    "loading.start",
    "loading.step",
    "loading.displacement",
    "solver.tolerance",
    "fracture.phase_threshold",
    "boundary.right",
];

proptest! {
    #![proptest_config(cases(24))]

    #[test]
    fn runs_keep_the_exit_status_promises(
        pairs in prop::collection::vec((prop::sample::select(RUN_KEYS), value()), 1..4)
    ) {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("o");
        let mut args: Vec<String> = ["run", "--quiet", "--fields", "none", "--out"]
            .iter().map(|s| s.to_string()).collect();
        args.push(out.display().to_string());
        for fixed in ["mesh.nx=4", "mesh.ny=4", "loading.max=20000", "solver.max_iterations=50"] {
            args.extend(["--set".to_string(), fixed.to_string()]);
        }
        for (k, v) in &pairs {
            args.extend(["--set".to_string(), format!("{k}={v}")]);
        }
        let o = floecrack(&args);
        status_is_promised(&o, &out, &format!("{pairs:?}"))?;
        if o.status.success() {
            let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
            let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
            prop_assert!(energies_are_finite(&summary), "{pairs:?}: non-finite energy");
        }
    }
}

/// A tiny ensemble, run once for all cases of the results-file properties.
fn tiny_ensemble() -> &'static Path {
    static DIR: std::sync::OnceLock<tempfile::TempDir> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        run_tiny_ensemble(&dir.path().join("ens"));
        dir
    })
    .path()
}

/// A CSV field: a number, an extreme, a boolean or garbage.
fn field() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::new()),
        Just("true".to_string()),
        Just("false".to_string()),
        Just("1e308".to_string()),
        Just("-1".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        (0.0f64..1e5).prop_map(|v| v.to_string()),
        "[a-z0-9.]{0,5}",
    ]
}

proptest! {
    #![proptest_config(cases(16))]

    #[test]
    fn report_and_merge_survive_random_results(
        rows in prop::collection::vec(prop::collection::vec(field(), 10), 0..5),
        record in prop::collection::vec(any::<u8>(), 0..64),
        which in 0usize..3,
    ) {
        let base = tiny_ensemble().join("ens");
        let dir = tempfile::tempdir().unwrap();
        let ens = dir.path().join("ens");
        copy_dir(&base, &ens);
        let header = std::fs::read_to_string(base.join("results.csv")).unwrap();
        let header = header.lines().next().unwrap().to_string();
        let mut text = header + "\n";
        for r in &rows {
            text.push_str(&r.join(","));
            text.push('\n');
        }
        std::fs::write(ens.join("results.csv"), text).unwrap();
        let report = dir.path().join("report");
        let o = floecrack(["report", ens.to_str().unwrap(), "--out", report.to_str().unwrap()]);
        status_is_promised(&o, &report, "report")?;
        if o.status.success() {
            let stats = std::fs::read_to_string(report.join("stats.json")).unwrap_or_default();
            prop_assert!(!stats.contains("inf") && !stats.contains("NaN"));
        }
        // A damaged per-floe record, for merge.
        let name = format!("{which:06}.json");
        std::fs::write(ens.join("floes").join(name), &record).unwrap();
        let merged = dir.path().join("merged");
        let o = floecrack(["merge", ens.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
        status_is_promised(&o, &merged, "merge")?;
        prop_assert!(o.status.code() != Some(0), "merge accepted a damaged record");
    }
}
