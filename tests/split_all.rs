//! `floecrack split-all`: a DEM state (a FeatureCollection of floes, one contact table) in
//! one call gives what one `floecrack split` per floe gives, at any `--jobs`, after an
//! interrupted run continued, and refuses bad rows before writing anything.

mod common;

use common::floecrack;
use serde_json::{Value, json};
use std::path::Path;

/// Coarse cells: each floe of the state solves in well under a second.
const MESH: [&str; 4] = [
    "--set",
    "mesh.cell_size=25",
    "--set",
    "mesh.fine_cell_size=10",
];

/// A 24-gon of radius `r` about `c`, as a GeoJSON ring.
fn ring(c: [f64; 2], r: f64) -> Vec<[f64; 2]> {
    (0..=24)
        .map(|k| {
            let t = 2.0 * std::f64::consts::PI * (k % 24) as f64 / 24.0;
            [c[0] + r * t.cos(), c[1] + r * t.sin()]
        })
        .collect()
}

/// Six floes (ids numbers and strings) and their contacts: two or three pressing each,
/// some hard enough to break it within the ramp to 1.
struct State {
    floes: Vec<(Value, [f64; 2], f64, f64)>,
    rows: Vec<(usize, [f64; 7])>,
}

fn state() -> State {
    let floes = vec![
        (json!(1), [0.0, 0.0], 80.0, 1.0),
        (json!(2), [300.0, 0.0], 60.0, 0.6),
        (json!("c"), [600.0, 0.0], 90.0, 1.5),
        (json!(4), [0.0, 300.0], 70.0, 0.8),
        (json!(5), [300.0, 300.0], 100.0, 1.2),
        (json!("floe-6"), [600.0, 300.0], 50.0, 0.5),
    ];
    let mut rows = Vec::new();
    for (k, (_, c, r, _)) in floes.iter().enumerate() {
        // Opposite pushes along a direction of its own, their magnitudes unequal (not in
        // equilibrium, as a DEM's are), a third contact on every other floe.
        let t = 0.4 * k as f64;
        let f = [3e6, 2e6, 4e7, 1e7, 6e7, 2e7][k];
        let (ct, st) = (t.cos(), t.sin());
        rows.push((
            k,
            [
                10.0,
                -f * ct,
                -f * st,
                c[0] + r * ct,
                c[1] + r * st,
                0.0,
                0.5,
            ],
        ));
        rows.push((
            k,
            [
                11.0,
                0.8 * f * ct,
                0.8 * f * st,
                c[0] - r * ct,
                c[1] - r * st,
                0.0,
                0.4,
            ],
        ));
        if k % 2 == 0 {
            rows.push((
                k,
                [
                    12.0,
                    0.3 * f * st,
                    -0.3 * f * ct,
                    c[0] - r * st,
                    c[1] + r * ct,
                    0.0,
                    0.1,
                ],
            ));
        }
    }
    State { floes, rows }
}

fn feature(id: &Value, c: [f64; 2], r: f64, h: f64) -> Value {
    json!({"type": "Feature", "id": id, "properties": {"thickness": h},
        "geometry": {"type": "Polygon", "coordinates": [ring(c, r)]}})
}

/// Writes `floes.geojson` and `contacts.csv` of `state` into `dir`.
fn write_state(dir: &Path, state: &State) {
    let features: Vec<Value> = state
        .floes
        .iter()
        .map(|(id, c, r, h)| feature(id, *c, *r, *h))
        .collect();
    std::fs::write(
        dir.join("floes.geojson"),
        json!({"type": "FeatureCollection", "features": features}).to_string(),
    )
    .expect("the floes");
    let mut csv = String::from("# a DEM state\nfloe_id,other_id,Fx,Fy,px,py,torque,overlap\n\n");
    for (k, r) in &state.rows {
        let id = match &state.floes[*k].0 {
            Value::String(s) => s.clone(),
            other => other.to_string(),
        };
        let cols: Vec<String> = r.iter().map(|x| format!("{x:?}")).collect();
        csv.push_str(&format!("{id},{}\n", cols.join(",")));
    }
    std::fs::write(dir.join("contacts.csv"), csv).expect("the contacts");
}

fn split_all(dir: &Path, out: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "split-all".to_string(),
        dir.join("floes.geojson").display().to_string(),
        "--contacts".to_string(),
        dir.join("contacts.csv").display().to_string(),
        "--out".to_string(),
        dir.join(out).display().to_string(),
    ];
    args.extend(MESH.iter().map(|s| s.to_string()));
    args.extend(extra.iter().map(|s| s.to_string()));
    floecrack(&args)
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("a file")).expect("JSON")
}

/// `floes.csv` without its `seconds` column (the only one that differs between runs).
fn table(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("floes.csv"))
        .expect("floes.csv")
        .lines()
        .map(|l| l.rsplit_once(',').expect("columns").0.to_string())
        .collect()
}

fn ok(r: &std::process::Output) {
    assert!(
        r.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&r.stdout),
        String::from_utf8_lossy(&r.stderr)
    );
}

#[test]
fn a_state_equals_one_split_per_floe_at_any_jobs() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let state = state();
    write_state(dir.path(), &state);
    ok(&split_all(dir.path(), "one", &["--jobs", "1"]));
    ok(&split_all(dir.path(), "two", &["--jobs", "2", "--quiet"]));
    // The same numbers, bit for bit, whatever the number of workers.
    assert_eq!(
        table(&dir.path().join("one")),
        table(&dir.path().join("two"))
    );
    let pieces = read_json(&dir.path().join("one/pieces.geojson"));
    assert_eq!(pieces, read_json(&dir.path().join("two/pieces.geojson")));
    let summary = read_json(&dir.path().join("one/summary.json"));
    assert_eq!(summary["floes"], json!(6));
    let rows = table(&dir.path().join("one"));
    assert_eq!(rows.len(), 7);
    // Each floe alone through `floecrack split`: the same pieces and factor.
    let mut outcomes = Vec::new();
    for (k, (id, c, r, h)) in state.floes.iter().enumerate() {
        let floe = dir.path().join(format!("floe-{k}.geojson"));
        std::fs::write(&floe, feature(id, *c, *r, *h).to_string()).expect("a floe");
        let contacts = dir.path().join(format!("contacts-{k}.csv"));
        let csv: String = state
            .rows
            .iter()
            .filter(|(j, _)| *j == k)
            .map(|(_, r)| {
                let cols: Vec<String> = r.iter().map(|x| format!("{x:?}")).collect();
                format!("{}\n", cols.join(","))
            })
            .collect();
        std::fs::write(&contacts, csv).expect("contacts");
        let out = dir.path().join(format!("single-{k}"));
        let mut args = vec![
            "split".to_string(),
            floe.display().to_string(),
            "--contacts".to_string(),
            contacts.display().to_string(),
            "--out".to_string(),
            out.display().to_string(),
        ];
        args.extend(MESH.iter().map(|s| s.to_string()));
        ok(&floecrack(&args));
        let single = read_json(&out.join("fragments.geojson"));
        let mine: Vec<&Value> = pieces["features"]
            .as_array()
            .expect("features")
            .iter()
            .filter(|f| f["properties"]["parent"] == *id)
            .collect();
        // `split` names the parent of its pieces; in a state's collection the cracks carry it
        // too.
        let mut single = single;
        for f in single["features"].as_array_mut().expect("features") {
            f["properties"]["parent"] = id.clone();
        }
        let theirs: Vec<&Value> = single["features"]
            .as_array()
            .expect("features")
            .iter()
            .collect();
        assert!(!mine.is_empty(), "floe {id} has pieces");
        // Equal as parsed JSON: every coordinate and measure the same f64 (both runs set up
        // the same configuration and solve it on one thread).
        assert_eq!(mine, theirs, "floe {id}");
        let factor = read_json(&out.join("summary.json"))["critical_load_factor"].clone();
        let cols: Vec<&str> = rows[k + 1].split(',').collect();
        let expected = factor.as_f64().map(|f| format!("{f}")).unwrap_or_default();
        assert_eq!(cols[2], expected, "floe {id}: the factor");
        outcomes.push(cols[1].to_string());
    }
    // The state exercises more than one outcome.
    outcomes.sort();
    outcomes.dedup();
    assert!(outcomes.len() >= 2, "{outcomes:?}");
}

#[test]
fn an_interrupted_state_continues_without_computing_twice() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let mut state = state();
    // A seventh floe with no contact holds without a solve.
    state.floes.push((json!(7), [900.0, 0.0], 40.0, 1.0));
    write_state(dir.path(), &state);
    ok(&split_all(dir.path(), "fresh", &["--jobs", "2"]));
    let fresh = dir.path().join("fresh");
    assert!(
        table(&fresh)[7].starts_with("7,holds,,,,1,0,"),
        "{:?}",
        table(&fresh)
    );
    // A run killed with two floes unfinished and one record half written: their records are
    // absent or a .tmp, and the tables and summary not yet written.
    let cut = dir.path().join("cut");
    std::fs::create_dir(&cut).expect("a folder");
    for entry in std::fs::read_dir(&fresh).expect("the folder") {
        let entry = entry.expect("an entry");
        if entry.file_type().expect("a type").is_file() && entry.file_name() == "split-all.json" {
            std::fs::copy(entry.path(), cut.join("split-all.json")).expect("a copy");
        }
    }
    std::fs::create_dir(cut.join("floes")).expect("floes/");
    for k in [0, 1, 3, 5, 6] {
        let name = format!("{k:06}.json");
        std::fs::copy(
            fresh.join("floes").join(&name),
            cut.join("floes").join(&name),
        )
        .expect("a record");
    }
    std::fs::write(cut.join("floes/000002.json.tmp"), "{\"index\": 2, \"i").expect("a torn record");
    let r = split_all(dir.path(), "cut", &["--jobs", "2"]);
    ok(&r);
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(
        stdout.contains("5 already recorded, 2 to compute"),
        "{stdout}"
    );
    assert!(!cut.join("floes/000002.json.tmp").exists());
    assert_eq!(table(&fresh), table(&cut));
    assert_eq!(
        read_json(&fresh.join("pieces.geojson")),
        read_json(&cut.join("pieces.geojson"))
    );
    // Again: nothing left to compute.
    let r = split_all(dir.path(), "cut", &[]);
    ok(&r);
    assert!(String::from_utf8_lossy(&r.stdout).contains("7 already recorded, 0 to compute"));
    // The folder of other inputs is refused, naming what differs.
    let r = split_all(dir.path(), "cut", &["--set", "material.toughness=2"]);
    assert_eq!(r.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(
        stderr.contains("holds the split of other inputs") && stderr.contains("floe 1 (feature 0)"),
        "{stderr}"
    );
}

#[test]
fn bad_rows_exit_2_naming_the_row_and_write_nothing() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let state = state();
    write_state(dir.path(), &state);
    let good = std::fs::read_to_string(dir.path().join("contacts.csv")).expect("contacts");
    let cases = [
        (
            "99,1,0,1e6,0,80,0,0\n",
            "line 19: floe_id `99` is not the id of a floe",
        ),
        (
            "4,1,NaN,1e6,0,380,0,0\n",
            "line 19: column 3 (Fx): `NaN` is not a finite number",
        ),
        ("4,1,abc,1e6,0,380,0,0\n", "line 19: column 3 (Fx): `abc`"),
        ("4,1,0,1e6,0,380,0\n", "line 19: 7 columns, expected 8"),
        // Floe 4 is a disc of radius 70 about (0, 300): (0, 500) is 130 m outside it.
        ("4,1,0,-1e6,0,500,0,0\n", "line 19) is 130"),
    ];
    for (row, message) in cases {
        std::fs::write(dir.path().join("contacts.csv"), format!("{good}{row}")).expect("contacts");
        let r = split_all(dir.path(), "out", &[]);
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{row}: {stderr}");
        assert!(
            stderr.contains(message) && stderr.contains("contacts.csv"),
            "{row}: {stderr}"
        );
        assert!(!dir.path().join("out").exists(), "{row}: nothing written");
    }
    // A floe without an id, and two with the same one, are named by their feature index.
    std::fs::write(dir.path().join("contacts.csv"), &good).expect("contacts");
    let mut collection = read_json(&dir.path().join("floes.geojson"));
    collection["features"][3]["id"] = json!(1);
    std::fs::write(dir.path().join("floes.geojson"), collection.to_string()).expect("floes");
    let r = split_all(dir.path(), "out", &[]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("features 0 and 3 have the same id `1`"));
    collection["features"][3]
        .as_object_mut()
        .expect("a feature")
        .remove("id");
    std::fs::write(dir.path().join("floes.geojson"), collection.to_string()).expect("floes");
    let r = split_all(dir.path(), "out", &[]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("feature 3 has no `id`"));
    assert!(!dir.path().join("out").exists());
}
