//! `floecrack split`: a GeoJSON floe and a DEM's contact table in, the pieces out as GeoJSON
//! (in the input's coordinates, each with its parent), exit status 0 whether or not it breaks.

mod common;

use common::floecrack;
use serde_json::Value;

/// Writes a GeoJSON Feature: a disc of radius 100 m (a 48-gon) about `centre`, with its `id`
/// and a `thickness` property (m).
fn write_disc(path: &std::path::Path, centre: [f64; 2], id: Value, thickness: f64) {
    let ring: Vec<Vec<f64>> = (0..=48)
        .map(|k| {
            let t = 2.0 * std::f64::consts::PI * (k % 48) as f64 / 48.0;
            vec![centre[0] + 100.0 * t.cos(), centre[1] + 100.0 * t.sin()]
        })
        .collect();
    let floe = serde_json::json!({
        "type": "Feature",
        "id": id,
        "properties": {"thickness": thickness},
        "geometry": {"type": "Polygon", "coordinates": [ring]}
    });
    std::fs::write(path, floe.to_string()).expect("the floe");
}

#[test]
fn a_weak_pair_of_contacts_leaves_one_piece_with_its_parent() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    // A disc of radius 100 m (a 48-gon) about (1000, 2000): coordinates of its own frame.
    write_disc(
        &dir.path().join("floe.geojson"),
        [1000.0, 2000.0],
        serde_json::json!(42),
        0.8,
    );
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

/// Whether segments pq and rs cross (proper intersection or touching), in exact orientation
/// tests on the coordinates as written.
fn segments_cross(p: [f64; 2], q: [f64; 2], r: [f64; 2], s: [f64; 2]) -> bool {
    let orient = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).signum()
    };
    let (d1, d2) = (orient(r, s, p), orient(r, s, q));
    let (d3, d4) = (orient(p, q, r), orient(p, q, s));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// A closed ring with no two non-adjacent edges crossing.
fn is_simple(ring: &[[f64; 2]]) -> bool {
    let n = ring.len() - 1;
    for i in 0..n {
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            if segments_cross(ring[i], ring[i + 1], ring[j], ring[j + 1]) {
                return false;
            }
        }
    }
    true
}

#[test]
fn a_strong_pair_splits_a_disc_with_the_spectral_split() {
    // The Brazilian test as a DEM would pose it: a disc of radius 100 m (a 48-gon), 1 m
    // thick, pressed by two opposite contacts of 20 MN spread over 25 m, above the 15 MN at
    // which the spectral split's disc separates along its loading diameter
    // (examples/brazilian-disc.toml). Without a split the paper's model crushes it at the
    // contacts instead (README, `floecrack split`).
    let dir = tempfile::tempdir().expect("a temporary folder");
    write_disc(
        &dir.path().join("floe.geojson"),
        [0.0, 0.0],
        serde_json::json!("disc"),
        1.0,
    );
    std::fs::write(
        dir.path().join("contacts.csv"),
        "other_id,Fx,Fy,px,py,torque,overlap\n1,0,-2e7,0,100,0,0.5\n2,0,2e7,0,-100,0,0.5\n",
    )
    .expect("the contacts");
    let out = dir.path().join("out");
    let r = floecrack(&[
        "split",
        dir.path().join("floe.geojson").to_str().expect("UTF-8"),
        "--contacts",
        dir.path().join("contacts.csv").to_str().expect("UTF-8"),
        "--width",
        "25",
        "--out",
        out.to_str().expect("UTF-8"),
        "--set",
        "mesh.cell_size=10",
        "--set",
        "mesh.fine_cell_size=2.5",
        "--set",
        "material.split=spectral",
        "--set",
        "loading.step=0.1",
        "--set",
        "solver.tolerance=1e-5",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("JSON");
    assert_eq!(
        summary["fractured"],
        Value::Bool(true),
        "{}",
        summary["fragments"]
    );
    let geo: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("fragments.geojson")).expect("fragments.geojson"),
    )
    .expect("GeoJSON");
    let pieces: Vec<&Value> = geo["features"]
        .as_array()
        .expect("features")
        .iter()
        .filter(|f| f["geometry"]["type"] == "Polygon")
        .collect();
    assert!(pieces.len() >= 2, "{} pieces", pieces.len());
    // The pieces tile the disc: their areas sum to the 48-gon's to round-off.
    let exact = 24.0 * 1e4 * (2.0 * std::f64::consts::PI / 48.0).sin();
    let total: f64 = pieces
        .iter()
        .map(|p| p["properties"]["area"].as_f64().expect("an area"))
        .sum();
    assert!((total - exact).abs() < 1e-9 * exact, "{total} vs {exact}");
    // The two largest pieces are the halves either side of the loading diameter x = 0 (their
    // centroids on opposite sides), each at least three quarters of the half disc: the
    // wedges crushed under the contacts (a base of 25 m, about as deep; measured 2000 and
    // 800 m²) and the band's width (about 10 m, one cell each side) take the rest.
    let mut halves: Vec<(f64, f64)> = pieces
        .iter()
        .map(|p| {
            let area = p["properties"]["area"].as_f64().expect("an area");
            let x = p["properties"]["centroid"][0].as_f64().expect("a centroid");
            (area, x)
        })
        .collect();
    halves.sort_by(|a, b| b.0.total_cmp(&a.0));
    assert!(halves[0].1 * halves[1].1 < 0.0, "{halves:?}");
    for (a, _) in &halves[..2] {
        assert!(*a > 0.75 * exact / 2.0, "{halves:?}");
    }
    // Every ring parses back as a closed, simple polygon with the parent's id.
    for p in &pieces {
        assert_eq!(p["properties"]["parent"], "disc");
        for ring in p["geometry"]["coordinates"].as_array().expect("rings") {
            let ring: Vec<[f64; 2]> = ring
                .as_array()
                .expect("a ring")
                .iter()
                .map(|v| [v[0].as_f64().expect("x"), v[1].as_f64().expect("y")])
                .collect();
            assert!(ring.len() >= 4 && ring.first() == ring.last());
            assert!(is_simple(&ring), "a self-intersecting ring");
        }
    }
}
