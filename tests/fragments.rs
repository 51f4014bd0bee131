//! Fragments end to end: a crack that stops inside the floe (one piece, a crack that does not
//! span), a floe in two pieces that the paper's test does not call broken, and (ignored, the
//! paper's mesh) the shear gallery's pieces, which tile the floe without overlapping.

mod common;

use common::floecrack;
use serde_json::Value;
use std::path::Path;

fn run(config: Option<&Path>, sets: &[&str], out: &Path) -> Value {
    let mut args = vec!["run", "--quiet", "--fields", "none", "--out"];
    args.push(out.to_str().expect("UTF-8"));
    if let Some(c) = config {
        args.push(c.to_str().expect("UTF-8"));
    }
    for s in sets {
        args.extend_from_slice(&["--set", s]);
    }
    let r = floecrack(&args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("JSON")
}

fn number(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// A 200 m square floe whose left edge is split at y = 100 m by a 20 m free gap; the edge's
/// upper part is pulled up and the lower part down by the same displacement, scaled by the
/// load factor (a double cantilever beam: the crack opens along y = 100 m from the gap).
/// A thin line (0.3 m) runs along y = 100 m from x = 30 m to 110 m. Under displacement
/// control a double cantilever's crack grows stably (its energy release rate falls as it
/// lengthens), so each factor has a converged crack that stops inside the floe.
const DOUBLE_CANTILEVER: &str = r#"
[floe]
shape = "polygon"
outline = [[0.0, 0.0], [200.0, 0.0], [200.0, 200.0], [0.0, 200.0], [0.0, 110.0], [0.0, 90.0]]
[[floe.patches]]
name = "upper"
edges = [3]
[[floe.patches]]
name = "lower"
edges = [5]
[mesh]
kind = "delaunay"
cell_size = 10.0
fine_cell_size = 5.0
[thickness]
kind = "segments"
[[thickness.segments]]
a = [30.0, 100.0]
b = [110.0, 100.0]
height = 0.3
[loading]
kind = "traction-ramp"
start = 0.25
step = 0.25
max = 1.0
[[loads]]
kind = "displacement"
patch = "upper"
ux = 0.0
uy = 2e-3
scaled = true
[[loads]]
kind = "displacement"
patch = "lower"
ux = 0.0
uy = -2e-3
scaled = true
"#;

#[test]
fn a_crack_that_stops_inside_the_floe_is_one_piece_and_a_crack_that_does_not_span() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let config = dir.path().join("dcb.toml");
    std::fs::write(&config, DOUBLE_CANTILEVER).expect("write");
    let v = run(Some(&config), &[], &dir.path().join("out"));
    // The displacements are millimetres, so the paper's test (max |u| > 1 m) never holds.
    assert_eq!(v["fractured"], Value::Bool(false), "{v}");
    let last = v["steps"]
        .as_array()
        .expect("steps")
        .last()
        .expect("a step");
    assert!(
        number(&last["min_phase"]) < 0.0,
        "a crack has formed: {last}"
    );
    assert_eq!(last["converged"], Value::Bool(true));
    let f = &v["fragments"];
    // One piece, the whole floe (a sum of triangle areas: exact to round-off).
    assert_eq!(f["count"], 1, "{f}");
    assert!((number(&f["areas"][0]) - 40_000.0).abs() <= 1e-12 * 40_000.0);
    // One crack, which does not run across: it starts at the gap (x = 0) and stops inside.
    // It follows the thin line past its end at x = 110 m (measured: 158 m at factor 1, the
    // thin ice's 80 m cracking first), and it is shorter than the floe's 200 m width less a
    // band (10 m): it reaches no other edge.
    let cracks = f["cracks"].as_array().expect("cracks");
    assert_eq!(cracks.len(), 1, "{f}");
    assert_eq!(cracks[0]["spans"], Value::Bool(false));
    let length = number(&cracks[0]["length"]);
    assert!((110.0..190.0).contains(&length), "{length}");
}

#[test]
fn a_floe_in_two_pieces_under_displacement_control_is_not_broken_by_the_papers_test() {
    // A short thin line (0.05 m, 80 m of the 200 m height) pulled by a 1.4 mm displacement
    // of the left edge: the crack runs from the line to both free edges (measured: 207 m)
    // and the floe is in two pieces, but nothing moves 1 m, so the paper's test says
    // unbroken; `fracture.test = "fragments"` would call it broken.
    let dir = tempfile::tempdir().expect("a temporary folder");
    let v = run(
        None,
        &[
            "floe.width=200",
            "floe.height=200",
            "mesh.nx=40",
            "mesh.ny=40",
            "thickness.kind=segments",
            "thickness.segments=[{a=[100.0,60.0],b=[100.0,140.0],height=0.05}]",
            "loading.kind=tension",
            "loading.displacement=1.4e-3",
        ],
        &dir.path().join("out"),
    );
    assert_eq!(v["fractured"], Value::Bool(false), "{v}");
    let f = &v["fragments"];
    assert_eq!(f["count"], 2, "{f}");
    let cracks = f["cracks"].as_array().expect("cracks");
    assert_eq!(cracks.len(), 1, "{f}");
    assert_eq!(cracks[0]["spans"], Value::Bool(true));
    // From the top edge to the bottom edge: at least the floe's height, and within two
    // cells of it plus the line's offset (it kinks at the line's ends).
    let length = number(&cracks[0]["length"]);
    assert!((200.0..220.0).contains(&length), "{length}");
}

/// Whether `p` lies inside the GeoJSON polygon `rings` (outer ring and holes, closed), by
/// the even–odd rule.
fn inside(rings: &[Value], p: [f64; 2]) -> bool {
    let mut odd = false;
    for ring in rings {
        let points: Vec<[f64; 2]> = ring
            .as_array()
            .expect("a ring")
            .iter()
            .map(|q| [number(&q[0]), number(&q[1])])
            .collect();
        for w in points.windows(2) {
            let (a, b) = (w[0], w[1]);
            if (a[1] > p[1]) != (b[1] > p[1]) {
                let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
                if p[0] < x {
                    odd = !odd;
                }
            }
        }
    }
    odd
}

#[test]
#[ignore = "the paper's 200 × 200 mesh: about 50 s on 2 cores"]
fn the_shear_gallery_floes_break_into_the_pieces_the_pictures_show() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let out = dir.path().join("shear");
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/paper-shear.toml");
    let r = floecrack(&[
        "gallery",
        example.to_str().expect("UTF-8"),
        "--seeds",
        "1,2,3,4",
        "--fields",
        "none",
        "--quiet",
        "--out",
        out.to_str().expect("UTF-8"),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    // docs/gallery-shear.png: floe 1 in three pieces (a crack along its long diagonal line
    // and one from there to the bottom edge), floes 2 to 4 in two.
    for (seed, pieces) in [(1, 3), (2, 2), (3, 2), (4, 2)] {
        let folder = out.join(format!("seed-{seed}"));
        let text = std::fs::read_to_string(folder.join("fragments.geojson")).expect("GeoJSON");
        let geo: Value = serde_json::from_str(&text).expect("JSON");
        let polygons: Vec<&Value> = geo["features"]
            .as_array()
            .expect("features")
            .iter()
            .filter(|f| f["geometry"]["type"] == "Polygon")
            .collect();
        assert_eq!(polygons.len(), pieces, "seed {seed}");
        // The pieces tile the 1 km² floe: their areas are sums of its triangles' areas, so
        // they add up to it to round-off (1e-12 relative for 80 000 terms).
        let total: f64 = polygons
            .iter()
            .map(|f| number(&f["properties"]["area"]))
            .sum();
        assert!((total - 1e6).abs() <= 1e-12 * 1e6, "seed {seed}: {total}");
        // And their outlines do not overlap or leave gaps: every point of a 1 km grid of
        // 99 × 99 points, offset so that none lies on a mesh line (5 m) or a simplified
        // outline's vertex, is inside exactly one piece.
        for i in 0..99 {
            for j in 0..99 {
                let p = [7.3 + 10.1 * i as f64, 6.7 + 10.1 * j as f64];
                let n = polygons
                    .iter()
                    .filter(|f| inside(f["geometry"]["coordinates"].as_array().expect("rings"), p))
                    .count();
                assert_eq!(n, 1, "seed {seed}: {p:?} is in {n} pieces");
            }
        }
    }
}
