//! `floecrack split`: a GeoJSON floe and a DEM's contact table in, the pieces out as GeoJSON
//! (in the input's coordinates, each with its parent), exit status 0 whether or not it breaks.

mod common;

use common::floecrack;
use serde_json::Value;

#[test]
fn a_weak_pair_of_contacts_leaves_one_piece_with_its_parent() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    // A disc of radius 100 m (a 48-gon) about (1000, 2000): coordinates of its own frame.
    let ring: Vec<Vec<f64>> = (0..=48)
        .map(|k| {
            let t = 2.0 * std::f64::consts::PI * (k % 48) as f64 / 48.0;
            vec![1000.0 + 100.0 * t.cos(), 2000.0 + 100.0 * t.sin()]
        })
        .collect();
    let floe = serde_json::json!({
        "type": "Feature",
        "id": 42,
        "properties": {"thickness": 0.8},
        "geometry": {"type": "Polygon", "coordinates": [ring]}
    });
    std::fs::write(dir.path().join("floe.geojson"), floe.to_string()).expect("the floe");
    // Two opposite contacts pressing the disc, far too weak to break it.
    std::fs::write(
        dir.path().join("contacts.csv"),
        "other_id,Fx,Fy,px,py,torque,overlap\n7,0,-1e4,1000,2100,0,0.1\n9,0,1e4,1000,1900,0,0.1\n",
    )
    .expect("the contacts");
    let out = dir.path().join("out");
    let r = floecrack(&[
        "split",
        dir.path().join("floe.geojson").to_str().expect("UTF-8"),
        "--contacts",
        dir.path().join("contacts.csv").to_str().expect("UTF-8"),
        "--out",
        out.to_str().expect("UTF-8"),
        "--set",
        "mesh.cell_size=25",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("JSON");
    assert_eq!(summary["fractured"], Value::Bool(false));
    // The thickness property became the intact thickness.
    assert!((summary["thickness"]["mean"].as_f64().expect("a mean") - 0.8).abs() < 1e-12);
    let geo: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("fragments.geojson")).expect("fragments.geojson"),
    )
    .expect("GeoJSON");
    let features = geo["features"].as_array().expect("features");
    assert_eq!(features.len(), 1);
    let piece = &features[0];
    assert_eq!(piece["properties"]["parent"], 42);
    assert_eq!(piece["properties"]["area_fraction"], 1.0);
    // The 48-gon's area, (48/2)·r²·sin(2π/48), in the input's coordinates.
    let area = piece["properties"]["area"].as_f64().expect("an area");
    let exact = 24.0 * 1e4 * (2.0 * std::f64::consts::PI / 48.0).sin();
    assert!((area - exact).abs() < 1e-9 * exact, "{area} vs {exact}");
    let outer = piece["geometry"]["coordinates"][0]
        .as_array()
        .expect("a ring");
    assert_eq!(outer.first(), outer.last());
    let x0 = outer[0][0].as_f64().expect("x");
    assert!(x0 > 800.0 && x0 < 1200.0, "the input's frame: {x0}");
    // The mass is ρ h A.
    let mass = piece["properties"]["mass"].as_f64().expect("a mass");
    assert!((mass - 917.0 * 0.8 * exact).abs() < 1e-9 * mass);
}

#[test]
fn a_bad_floe_file_is_refused() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join("floe.geojson"), "{\"type\": \"Point\"}").expect("a file");
    std::fs::write(dir.path().join("c.csv"), "1,0,1,0,0,0,0\n").expect("a file");
    let r = floecrack(&[
        "split",
        dir.path().join("floe.geojson").to_str().expect("UTF-8"),
        "--contacts",
        dir.path().join("c.csv").to_str().expect("UTF-8"),
        "--out",
        dir.path().join("out").to_str().expect("UTF-8"),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("floe.geojson"));
}
