//! What `floecrack split` tells a discrete-element model: the outcome (`holds`, `splits`,
//! `crushed`) under the split's default physics (the full spectral split) and under the
//! paper's model, and the critical factor of the geometric search (`split --ramp`) against a
//! fine ramp, with its bracket checked by single loads.

mod common;

use common::floecrack;
use serde_json::Value;
use std::path::Path;

/// The 48-gon of radius 100 m about the origin, 1 m thick (examples/data/disc.geojson).
const DISC: &str = "examples/data/disc.geojson";
/// Two opposite contacts of 20 MN across its vertical diameter.
const DISC_CONTACTS: &str = "examples/data/disc-contacts.csv";
/// The DEM floe of 174 800 m² under three contacts.
const FLOE: &str = "examples/data/split-floe.geojson";
const FLOE_CONTACTS: &str = "examples/data/contacts.csv";

fn example(path: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(path)
        .display()
        .to_string()
}

/// `floecrack split floe --contacts contacts --width width [extra]`, its summary.json.
fn split(dir: &Path, name: &str, floe: &str, contacts: &str, width: &str, extra: &[&str]) -> Value {
    let out = dir.join(name);
    let (floe, contacts) = (example(floe), example(contacts));
    let mut args = vec![
        "split",
        &floe,
        "--contacts",
        &contacts,
        "--width",
        width,
        "--out",
        out.to_str().expect("UTF-8"),
    ];
    args.extend_from_slice(extra);
    let r = floecrack(&args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
        .expect("JSON")
}

/// The disc's settings: 10 m cells, 2.5 m within reach of a crack, ϵ = 1e-5 (the guide's).
const DISC_MESH: [&str; 6] = [
    "--set",
    "mesh.cell_size=10",
    "--set",
    "mesh.fine_cell_size=2.5",
    "--set",
    "solver.tolerance=1e-5",
];

#[test]
fn the_brazilian_disc_splits_into_halves_with_the_defaults() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let summary = split(dir.path(), "disc", DISC, DISC_CONTACTS, "25", &DISC_MESH);
    let outcome = &summary["outcome"];
    assert_eq!(outcome["verdict"], "splits", "{outcome}");
    assert_eq!(outcome["split"], "spectral");
    assert_eq!(outcome["split_mode"], "full");
    let mut areas: Vec<f64> = summary["fragments"]["areas"]
        .as_array()
        .expect("areas")
        .iter()
        .map(|a| a.as_f64().expect("an area"))
        .collect();
    assert!(areas.len() >= 2, "{areas:?}");
    areas.sort_by(|a, b| b.total_cmp(a));
    // The halves share what the contact wedges (any pieces beyond two) leave of the 48-gon;
    // 5 %: the crack band is a cell or two wide (2.5 m cells over a 200 m diameter, about
    // 2 % of a half's area either way) and the mesh is not symmetric.
    let disc = 24.0 * 1e4 * (2.0 * std::f64::consts::PI / 48.0).sin();
    let wedges: f64 = areas[2..].iter().sum();
    let half = 0.5 * (disc - wedges);
    for a in &areas[..2] {
        assert!((a - half).abs() < 0.05 * half, "{areas:?} vs {half}");
    }
    // Along the loading diameter: the forces' floe-average stress is uniaxial compression
    // along y, so σ1's axis is x and the crack is normal to it. 10°: the band's mean
    // direction over 2.5 m cells (measured 89°).
    let stress = &outcome["stress"];
    assert_eq!(stress["xx"].as_f64(), Some(0.0));
    // σyy = Σ ry Fy / (A h) = 2 · (100 m · −20 MN) / (31 326 m² · 1 m); 1e-6: the file's
    // vertices are rounded, its area off the exact 48-gon's by about 1e-7.
    let yy = stress["yy"].as_f64().expect("yy");
    assert!((yy + 4e9 / disc).abs() < 1e-6 * yy.abs(), "{yy}");
    let angle = outcome["crack"]["angle_to_major_deg"]
        .as_f64()
        .expect("an angle");
    assert!(angle > 80.0, "{outcome}");
    // The 0.1-step ramp's bracket.
    assert!(summary["bracket"]["held"].as_f64().is_some(), "{summary}");
}

#[test]
fn the_papers_model_crushes_the_disc_at_its_contacts() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let mut extra = DISC_MESH.to_vec();
    extra.extend(["--set", "material.split=none"]);
    let summary = split(dir.path(), "disc", DISC, DISC_CONTACTS, "25", &extra);
    let outcome = &summary["outcome"];
    assert_eq!(outcome["verdict"], "crushed", "{outcome}");
    assert_eq!(outcome["split"], "none");
    assert_eq!(outcome["pieces"], 1);
    // Damage a piece's size that separates nothing, starting at a contact: the largest zone
    // reaches within a cell (10 m) of a contact point.
    let zone = &outcome["damage"][0];
    assert!(outcome["damaged_area"].as_f64().expect("an area") > 0.0);
    assert!(
        zone["distance"].as_f64().expect("a distance") < 10.0,
        "{zone}"
    );
}

/// The search's summary, and whether a single load `factor` from the intact floe breaks it.
fn single_load_breaks(dir: &Path, name: &str, case: &Case, factor: f64) -> bool {
    let load = format!("loading.start={factor}");
    let max = format!("loading.max={factor}");
    let mut extra = case.extra.to_vec();
    extra.extend(["--ramp", "--set", &load, "--set", &max]);
    extra.extend(["--set", "loading.search=ramp"]);
    let summary = split(dir, name, case.floe, case.contacts, case.width, &extra);
    summary["fractured"].as_bool().expect("fractured")
}

/// A floe, its contacts and its settings for the search's test.
struct Case {
    floe: &'static str,
    contacts: &'static str,
    width: &'static str,
    extra: &'static [&'static str],
    /// Whether a single load from the intact floe reaches the search's state: not with the
    /// paper's model, whose ice crushed at the contacts makes the state depend on the path
    /// (measured: the 2.5 m disc holds at 3.2 × its forces reached from 1.6, and breaks there
    /// from 3.1; split-floe at 10 m cells breaks at 64.16 from the intact floe, and holds
    /// there on the search's path).
    path_free: bool,
}

/// Coarse meshes, no settled crack (the search is what is tested).
/// (The spectral split on split-floe at these cells is crushed at its contacts and as
/// path-dependent as the paper's model: 9.55 holds from the search's path and breaks from the
/// intact floe; a fine ramp from the first factor, with Newton in every iteration, is too
/// slow for this test.)
const CASES: [Case; 2] = [
    Case {
        floe: DISC,
        contacts: DISC_CONTACTS,
        width: "25",
        extra: &[
            "--set",
            "mesh.cell_size=20",
            "--set",
            "mesh.fine_cell_size=5",
            "--set",
            "solver.tolerance=1e-5",
            "--set",
            "fracture.settle=false",
        ],
        path_free: true,
    },
    Case {
        floe: FLOE,
        contacts: FLOE_CONTACTS,
        width: "20",
        extra: &[
            "--set",
            "mesh.cell_size=40",
            "--set",
            "mesh.fine_cell_size=10",
            "--set",
            "solver.tolerance=1e-5",
            "--set",
            "fracture.settle=false",
            "--set",
            "material.split=none",
        ],
        path_free: false,
    },
];

#[test]
fn the_geometric_search_finds_the_fine_ramps_critical_factor_and_its_bracket_holds() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    for (k, case) in CASES.iter().enumerate() {
        let mut extra = case.extra.to_vec();
        extra.push("--ramp");
        let search = split(
            dir.path(),
            &format!("search-{k}"),
            case.floe,
            case.contacts,
            case.width,
            &extra,
        );
        let held = search["bracket"]["held"].as_f64().expect("a held factor");
        let broken = search["bracket"]["broken"]
            .as_f64()
            .expect("a broken factor");
        assert_eq!(search["critical_load_factor"].as_f64(), Some(broken));
        // The search's own stop: (broken − held) / broken ≤ 1 %.
        assert!(broken - held <= 0.01 * broken + 1e-12, "{held} {broken}");
        // The bracket: the held factor holds and the broken one breaks, each a single load
        // from the intact floe (without irreversibility the state at a load does not depend
        // on the path, if it is unique).
        if case.path_free {
            let held_breaks = single_load_breaks(dir.path(), &format!("held-{k}"), case, held);
            assert!(!held_breaks, "case {k}: {held} breaks");
            let broken_breaks =
                single_load_breaks(dir.path(), &format!("broken-{k}"), case, broken);
            assert!(broken_breaks, "case {k}: {broken} holds");
        }
        // A fine ramp, its critical factor r the first grid load that breaks, so that the
        // critical factor lies in (r − step, r]; the search's bracket must overlap that
        // interval. Steps of half the tolerance from 0.95 of the held factor where the path
        // does not matter; else steps of the tolerance from the first, the ramp's path.
        let (step, start) = if case.path_free {
            (0.005 * broken, 0.95 * held)
        } else {
            (0.01 * broken, 0.01 * broken)
        };
        let (start_key, step_key) = (
            format!("loading.start={start}"),
            format!("loading.step={step}"),
        );
        let mut extra = case.extra.to_vec();
        extra.extend(["--ramp", "--set", "loading.search=ramp"]);
        extra.extend(["--set", &start_key, "--set", &step_key]);
        let ramp = split(
            dir.path(),
            &format!("ramp-{k}"),
            case.floe,
            case.contacts,
            case.width,
            &extra,
        );
        let r = ramp["critical_load_factor"]
            .as_f64()
            .expect("the ramp breaks");
        assert!(
            ramp["bracket"]["held"].as_f64().is_some(),
            "the ramp's first load broke"
        );
        assert!(
            held < r && broken > r - step * (1.0 + 1e-9),
            "case {k}: search ({held}, {broken}], ramp {r} step {step}"
        );
    }
}
