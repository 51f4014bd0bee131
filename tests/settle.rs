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
    let dir = tempfile::tempdir().expect("a temporary folder");
    let out = dir.path().join("out");
    let settle = format!("fracture.settle={settle}");
    let r = floecrack(&[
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
    ]);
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
    let settled = summary(true);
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
    // The consistent mass overshoots a little in a converged crack (MODEL.md); the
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
    // The crack's surface energy: G × the floe's height × the discrete cost 1.23 of a crack
    // at 5 m cells is 2466 J. The settled crack costs less than twice that (the damage fills
    // the thin-ice band's core and meets the s = 1 edges: measured 1.8 times), the runaway
    // more than ten times.
    let ideal = 10.0 * 200.0 * 1.233;
    let settled_energy = f(last, "surface_energy");
    assert!(
        settled_energy > ideal && settled_energy < 2.0 * ideal,
        "{settled_energy}"
    );
    assert!(f(&runaway, "surface_energy") > 10.0 * ideal);
}
