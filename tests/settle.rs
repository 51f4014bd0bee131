//! Settled cracks (`fracture.settle`): after the traction ramp finds the critical load, the
//! crack is settled under displacement control of the loaded edge, each step converged, so
//! the final state is a crack, not the early-stopped runaway.

mod common;

use common::floecrack;
use serde_json::Value;

fn summary(settle: bool) -> Value {
    run(settle).0
}

/// The summary and the fragments' GeoJSON (`Null` when none was written).
fn run(settle: bool) -> (Value, Value) {
    run_with(settle, &[])
}

/// As [`run`], with more `--set` overrides.
fn run_with(settle: bool, extra: &[&str]) -> (Value, Value) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let out = dir.path().join("out");
    let settle = format!("fracture.settle={settle}");
    let mut args = vec![
        "run",
        "--quiet",
        "--fields",
        "none",
        "--out",
        out.to_str().expect("UTF-8"),
        "--set",
        "floe.width=200",
        "--set",
        "floe.height=200",
        "--set",
        "mesh.nx=40",
        "--set",
        "mesh.ny=40",
        "--set",
        "thickness.kind=line",
        "--set",
        &settle,
    ];
    for e in extra {
        args.extend(["--set", e]);
    }
    let r = floecrack(&args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let summary =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("JSON");
    let pieces = std::fs::read_to_string(out.join("fragments.geojson"))
        .map(|t| serde_json::from_str(&t).expect("GeoJSON"))
        .unwrap_or(Value::Null);
    (summary, pieces)
}

#[test]
fn a_settled_line_crack_splits_the_floe_in_two_at_the_line() {
    let (v, geo) = run(true);
    let f = &v["fragments"];
    assert_eq!(f["count"], 2, "{f}");
    let areas: Vec<f64> = f["areas"]
        .as_array()
        .expect("areas")
        .iter()
        .map(|a| a.as_f64().expect("an area"))
        .collect();
    // The pieces tile the floe (area sums are exact up to round-off) and split at the line
    // x = 100 m within one band width (10 m) × height.
    assert!((areas.iter().sum::<f64>() - 40000.0).abs() < 1e-12 * 40000.0);
    for a in &areas {
        assert!((a - 20000.0).abs() <= 10.0 * 200.0, "{areas:?}");
    }
    // One crack, from the top edge to the bottom edge, of the floe's height within two cells.
    let cracks = f["cracks"].as_array().expect("cracks");
    assert_eq!(cracks.len(), 1);
    assert_eq!(cracks[0]["spans"], Value::Bool(true));
    let length = cracks[0]["length"].as_f64().expect("a length");
    assert!((length - 200.0).abs() < 10.0, "{length}");
    // fragments.geojson: two closed polygons and one line.
    let features = geo["features"].as_array().expect("a FeatureCollection");
    let kinds: Vec<&str> = features
        .iter()
        .map(|f| f["geometry"]["type"].as_str().unwrap_or(""))
        .collect();
    assert_eq!(kinds.iter().filter(|k| **k == "Polygon").count(), 2);
    assert_eq!(kinds.iter().filter(|k| **k == "LineString").count(), 1);
    for feature in features
        .iter()
        .filter(|f| f["geometry"]["type"] == "Polygon")
    {
        for ring in feature["geometry"]["coordinates"]
            .as_array()
            .expect("rings")
        {
            let ring = ring.as_array().expect("a ring");
            assert_eq!(ring.first(), ring.last(), "GeoJSON rings are closed");
        }
    }
}

#[test]
fn a_settled_crack_is_a_converged_crack() {
    let plain = summary(false);
    // Iterated to convergence in every step (no plateau stop).
    let settled = run_with(true, &["fracture.settle_plateau=0"]).0;
    // The critical load and the ramp are unchanged.
    assert_eq!(plain["critical_load"], settled["critical_load"]);
    assert_eq!(plain["steps"], {
        let mut s = settled["steps"].clone();
        for (a, b) in s
            .as_array_mut()
            .expect("steps")
            .iter_mut()
            .zip(plain["steps"].as_array().expect("steps"))
        {
            a["seconds"] = b["seconds"].clone();
        }
        s
    });
    assert!(plain.get("settle").is_none());
    let steps = settled["settle"].as_array().expect("settle steps");
    let last = steps.last().expect("at least one");
    // Every settle step converged, and the last separated the floe.
    assert!(steps.iter().all(|s| s["converged"] == Value::Bool(true)));
    assert_eq!(last["fractured"], Value::Bool(true));
    let f = |v: &Value, k: &str| v[k].as_f64().expect("a number");
    // The consistent mass overshoots a little in a converged crack (docs/model.md); the
    // early-stopped runaway far more.
    assert!(
        f(last, "min_phase") > -0.15 && f(last, "max_phase") < 1.15,
        "{last}"
    );
    let runaway = plain["steps"]
        .as_array()
        .expect("steps")
        .last()
        .expect("a step")
        .clone();
    assert!(f(&runaway, "min_phase") < -0.3, "{runaway}");
    // The crack's surface energy against an open crack's discrete cost at 5 m cells,
    // G·(1.233 + c/(4ℓ)) = 2.483 G per metre (docs/model.md, Settled cracks: the two halves of the
    // 1D profile plus one element at s = 0, without which the crack cannot open): within
    // 25 % for the settled crack (measured 0.89), the runaway more than five times.
    let settled_energy = f(last, "surface_energy");
    assert_open_crack_cost(settled_energy, 200.0);
    assert!(f(&runaway, "surface_energy") > 5.0 * open_crack_cost(200.0));
}

/// G·L·(1.233 + c/(4ℓ)), J: the discrete cost of an open crack of length `length` at the
/// tests' 5 m cells, G = 10 N/m, ℓ = 1 m.
fn open_crack_cost(length: f64) -> f64 {
    10.0 * length * (1.233 + 5.0 / 4.0)
}

/// A settled crack's surface energy is within 25 % of [`open_crack_cost`].
fn assert_open_crack_cost(energy: f64, length: f64) {
    let ratio = energy / open_crack_cost(length);
    assert!(
        (ratio - 1.0).abs() < 0.25,
        "{energy} J is {ratio} times the open-crack cost"
    );
}

#[test]
fn the_plateau_stop_keeps_the_pieces_of_the_converged_crack() {
    // The default settle ends the separating step once the total potential has levelled off;
    // the pieces must be those of the crack iterated to max|Δs| < 1e-6: the same count, each
    // area within four triangles (4 × 12.5 m² of the 40 × 40 mesh's 5 m cells: where
    // max|Δs| is not yet small the band's edge may still move by a cell at a few places;
    // measured: two), and the same crack lengths within a cell, in fewer iterations. The
    // uniform 200 m floe, whose crack from the clamped corners drifts for 20 iterations
    // after it has formed (the line floe's converges before the plateau is reached).
    let uniform = ["thickness.kind=\"uniform\""];
    let (quick, _) = run_with(true, &uniform);
    let (converged, _) = run_with(true, &[uniform[0], "fracture.settle_plateau=0"]);
    assert_same_pieces(&quick, &converged);
    let iterations = |v: &Value| -> u64 {
        v["settle"]
            .as_array()
            .expect("settle steps")
            .iter()
            .map(|s| s["iterations"].as_u64().expect("iterations"))
            .sum()
    };
    assert!(
        iterations(&quick) < iterations(&converged),
        "{} against {}",
        iterations(&quick),
        iterations(&converged)
    );
    // The separating step stopped at the plateau, still a crack: s within the converged
    // crack's overshoot bounds.
    let last = quick["settle"]
        .as_array()
        .and_then(|s| s.last())
        .expect("a settle step");
    assert_eq!(last["fractured"], Value::Bool(true));
    let min_phase = last["min_phase"].as_f64().expect("min s");
    let max_phase = last["max_phase"].as_f64().expect("max s");
    assert!(min_phase > -0.15 && max_phase < 1.15, "{last}");
    // Its surface energy is an open crack's along the crack the pieces report (measured 0.99).
    let length: f64 = numbers(&quick, "cracks").iter().sum();
    assert_open_crack_cost(last["surface_energy"].as_f64().expect("energy"), length);
}

/// The pieces' areas (key `areas`) or their cracks' lengths (`cracks`) in a summary.
fn numbers(v: &Value, key: &str) -> Vec<f64> {
    v["fragments"][key]
        .as_array()
        .expect("an array")
        .iter()
        .map(|a| {
            if key == "cracks" {
                a["length"].as_f64().expect("a length")
            } else {
                a.as_f64().expect("an area")
            }
        })
        .collect()
}

/// The same number of pieces, each area within four triangles (4 × 12.5 m² of the 40 × 40
/// mesh's 5 m cells) and each crack's length within a cell.
fn assert_same_pieces(a: &Value, b: &Value) {
    let count = |v: &Value| v["fragments"]["count"].as_u64().expect("a count");
    assert_eq!(count(a), count(b));
    for (x, y) in numbers(a, "areas").iter().zip(numbers(b, "areas")) {
        assert!((x - y).abs() <= 50.0, "{x} against {y}");
    }
    for (x, y) in numbers(a, "cracks").iter().zip(numbers(b, "cracks")) {
        assert!((x - y).abs() <= 5.0, "{x} against {y}");
    }
}

#[test]
fn the_adaptive_inner_tolerance_settles_the_same_pieces() {
    // `loading.inner_tolerance = "adaptive"` (opt-in) solves the ramp's and the
    // settle's linear systems to 1 % of each iteration's change: the same critical load and
    // the same pieces as the fixed tolerance, with fewer factorisations (measured on the
    // paper's uniform floe: 150 → 107, pieces within 25 m²).
    let uniform = "thickness.kind=\"uniform\"";
    let (fixed, _) = run_with(true, &[uniform]);
    let (adaptive, _) = run_with(true, &[uniform, "loading.inner_tolerance=adaptive"]);
    assert_eq!(fixed["critical_load"], adaptive["critical_load"]);
    assert!(fixed["critical_load"].is_number());
    assert_same_pieces(&fixed, &adaptive);
    // The settle's own factorisations: the run's less its ramp's (the same run unsettled).
    let factorisations = |v: &Value| {
        v["timings"]["elasticity_factorizations"]
            .as_u64()
            .expect("a count")
    };
    let (fixed_ramp, _) = run_with(false, &[uniform]);
    let (adaptive_ramp, _) = run_with(false, &[uniform, "loading.inner_tolerance=adaptive"]);
    let settled_fixed = factorisations(&fixed) - factorisations(&fixed_ramp);
    let settled_adaptive = factorisations(&adaptive) - factorisations(&adaptive_ramp);
    assert!(
        settled_adaptive < settled_fixed,
        "the settle's factorisations: {settled_adaptive} against {settled_fixed}"
    );
}

#[test]
fn the_ensembles_inner_tolerance_and_breaking_step_settle_the_same_pieces() {
    // An ensemble run with `--set fracture.settle=true` settles with the ensembles' ramp:
    // `growing` solves loosely only while a step's change grows, and the accelerated
    // breaking step ends the runaway early, but the settled crack starts from the state
    // that held, so the critical load and the pieces are those of the paper's ramp.
    let uniform = "thickness.kind=\"uniform\"";
    let (fixed, _) = run_with(true, &[uniform]);
    assert!(fixed["critical_load"].is_number());
    for extra in [
        &["loading.inner_tolerance=growing"][..],
        &[
            "loading.inner_tolerance=growing",
            "loading.breaking=accelerated",
        ],
        // The whole fast ramp of an ensemble.
        &[
            "loading.search=adaptive",
            "loading.tolerance=1e-4",
            "loading.rate_aware=true",
            "loading.inner_tolerance=growing",
            "loading.breaking=accelerated",
        ],
    ] {
        let mut keys = vec![uniform];
        keys.extend_from_slice(extra);
        let (fast, _) = run_with(true, &keys);
        assert_eq!(fixed["critical_load"], fast["critical_load"], "{extra:?}");
        assert_same_pieces(&fixed, &fast);
    }
}

/// The area of the triangles with a node below s = 1/2 per metre of the pieces' cracks, m:
/// the width of the crack band, for (settle) true and false, on the uniform 200 m floe.
fn band_width(settle: bool) -> f64 {
    let mut c = floecrack::io::config::Config::default();
    c.floe.width = 200.0;
    c.floe.height = 200.0;
    c.mesh.nx = 40;
    c.mesh.ny = 40;
    c.fracture.settle = settle;
    c.resolve();
    let mut floe = floecrack::study::experiment::Floe::new(&c).expect("set-up");
    let report = floe.run(|_, _| {}).expect("run");
    let length: f64 = report.fragments.cracks.iter().map(|c| c.length).sum();
    let mesh = floe.solver().mesh();
    let s = floe.solver().phase_field();
    let broken: f64 = (0..mesh.triangles().len())
        .filter(|&t| mesh.triangles()[t].iter().any(|&n| s[n] < 0.5))
        .map(|t| mesh.triangle_area(t))
        .sum();
    broken / length
}

#[test]
fn a_settled_crack_band_is_as_wide_as_an_open_discrete_profile() {
    // An open crack at 5 m cells is one element at s ≈ 0 between two lines of nodes at 0;
    // the discrete 1D profile is above 1/2 at the next nodes (s₁ ≈ 0.9), so the triangles
    // with a node below 1/2 are the three columns touching those lines: 15 m per metre of a
    // crack along the mesh, more where it zigzags across the diagonals. The settled band
    // must be within four cells (20 m); the early-stopped runaway's blobs are far wider.
    let settled = band_width(true);
    let runaway = band_width(false);
    eprintln!("band widths: settled {settled} m, runaway {runaway} m");
    assert!(settled > 5.0 && settled <= 20.0, "{settled}");
    assert!(runaway > 2.0 * settled, "{runaway} against {settled}");
}
