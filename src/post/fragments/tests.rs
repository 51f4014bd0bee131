//! Fragments of known phase fields on the paper's kind of mesh: straight, crossing, stopping
//! and closed cracks, islands in the band, simplification, GeoJSON.

use super::*;
use crate::fem::Elements;
use crate::mesh::Diagonal;
use crate::mesh::Mesh;
use crate::physics::material::ICE_DENSITY;
use crate::physics::thickness::Thickness;

/// The paper's kind of mesh: 200 m × 100 m in 5 m squares.
fn floe() -> (Mesh, Elements) {
    let mesh = Mesh::rectangle(200.0, 100.0, 40, 20, Diagonal::Right);
    let elements = Elements::new(&mesh, &Thickness::uniform(1.0));
    (mesh, elements)
}

/// The 1D optimal profile with ℓ = 1 m at distance `d` from the crack.
fn profile(d: f64) -> f64 {
    1.0 - (-d.abs() / 2.0).exp()
}

fn field(mesh: &Mesh, f: impl Fn([f64; 2]) -> f64) -> Vec<f64> {
    mesh.nodes().iter().map(|&x| f(x)).collect()
}

fn split(s: &[f64], options: &FragmentOptions) -> Fragments {
    let (mesh, elements) = floe();
    fragments(&mesh, &elements, s, ICE_DENSITY, options)
}

fn total_area(f: &Fragments) -> f64 {
    f.pieces.iter().map(|p| p.area).sum()
}

#[test]
fn a_vertical_crack_splits_the_floe_in_two_halves() {
    let (mesh, _) = floe();
    let s = field(&mesh, |x| profile(x[0] - 100.0));
    let f = split(&s, &FragmentOptions::default());
    assert_eq!(f.pieces.len(), 2);
    // The band is split evenly, to within one cell column (5 m × 100 m).
    for piece in &f.pieces {
        assert!((piece.area - 10_000.0).abs() <= 500.0, "{}", piece.area);
    }
    // The fragments tile the floe: only round-off in summing 1600 cell areas.
    assert!((total_area(&f) - 20_000.0).abs() <= 1e-12 * 20_000.0);
    assert_eq!(f.cracks.len(), 1);
    let crack = &f.cracks[0];
    assert!(crack.spans);
    assert_eq!(crack.fragments, [0, 1]);
    // Within a cell: the interface is a staircase at worst.
    assert!((crack.length - 100.0).abs() <= 5.0, "{}", crack.length);
    // A few degrees: one cell of sideways step over the 100 m crack is about 3°.
    assert!(
        (crack.orientation_deg - 90.0).abs() <= 3.0,
        "{}",
        crack.orientation_deg
    );
    // Uniform 1 m ice: mean and smallest thickness are 1 m, the mass ρ·A·1 m.
    for piece in &f.pieces {
        assert!((piece.mean_thickness - 1.0).abs() < 1e-12);
        assert!((piece.min_thickness - 1.0).abs() < 1e-12);
        assert!((piece.mass - ICE_DENSITY * piece.area).abs() < 1e-9 * piece.mass);
        assert_eq!(piece.rings.len(), 1);
    }
}

#[test]
fn an_intact_floe_is_one_fragment_with_the_moments_of_a_rectangle() {
    let (mesh, _) = floe();
    let f = split(&vec![1.0; mesh.node_count()], &FragmentOptions::default());
    assert_eq!(f.pieces.len(), 1);
    assert!(f.cracks.is_empty());
    let p = &f.pieces[0];
    // Exact closed forms on exactly representable coordinates: round-off only.
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    assert!(rel(p.area, 20_000.0) < 1e-12);
    assert!(rel(p.centroid[0], 100.0) < 1e-12 && rel(p.centroid[1], 50.0) < 1e-12);
    assert!(
        rel(p.ixx, 200.0 * 100f64.powi(3) / 12.0) < 1e-12,
        "{}",
        p.ixx
    );
    assert!(
        rel(p.iyy, 100.0 * 200f64.powi(3) / 12.0) < 1e-12,
        "{}",
        p.iyy
    );
    assert!(p.ixy.abs() < 1e-12 * p.ixx);
    assert!(rel(p.perimeter, 600.0) < 1e-12);
    assert!(
        twice_area(&p.rings[0]) > 0.0,
        "the outer ring runs counter-clockwise"
    );
}

fn twice_area(ring: &[[f64; 2]]) -> f64 {
    (0..ring.len())
        .map(|i| {
            let (p, q) = (ring[i], ring[(i + 1) % ring.len()]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum()
}

#[test]
fn crossing_cracks_give_four_fragments() {
    let (mesh, _) = floe();
    let s = field(&mesh, |x| profile(x[0] - 100.0).min(profile(x[1] - 50.0)));
    let f = split(&s, &FragmentOptions::default());
    assert_eq!(f.pieces.len(), 4);
    // Each quarter 100 m × 50 m, to within a cell row and a cell column.
    for p in &f.pieces {
        assert!(
            (p.area - 5_000.0).abs() <= 5.0 * 100.0 + 5.0 * 50.0,
            "{}",
            p.area
        );
    }
    assert!((total_area(&f) - 20_000.0).abs() <= 1e-12 * 20_000.0);
    // Four arms from the crossing to the boundary, none spanning: each ends at a junction.
    // The lowest-index tie-break gives the crossing's cells to one quarter, so the
    // four-fold junction may resolve into two three-fold ones joined by a short
    // interface between opposite quarters: four or five cracks.
    let on_boundary = |p: [f64; 2]| p[0] == 0.0 || p[0] == 200.0 || p[1] == 0.0 || p[1] == 100.0;
    let arms = f
        .cracks
        .iter()
        .filter(|c| c.ends.iter().any(|&p| on_boundary(p)));
    assert_eq!(arms.count(), 4);
    assert!((4..=5).contains(&f.cracks.len()), "{}", f.cracks.len());
    assert!(f.cracks.iter().all(|c| !c.spans));
    // 200 m + 100 m of crack; each of the ≤ 4 steps around the crossing adds at most a
    // cell (5 m).
    let length: f64 = f.cracks.iter().map(|c| c.length).sum();
    assert!((length - 300.0).abs() <= 20.0, "{length}");
}

#[test]
fn a_crack_that_stops_inside_the_floe_separates_nothing() {
    let (mesh, _) = floe();
    let s = field(&mesh, |x| {
        if (30.0..=70.0).contains(&x[1]) {
            profile(x[0] - 100.0)
        } else {
            1.0
        }
    });
    let f = split(&s, &FragmentOptions::default());
    // The intact ice connects around the crack's ends: one piece, and no interface, but
    // one crack inside the piece along x = 100 m, 30 m < y < 70 m.
    assert_eq!(f.pieces.len(), 1);
    assert!((f.pieces[0].area - 20_000.0).abs() <= 1e-12 * 20_000.0);
    assert_eq!(f.cracks.len(), 1, "{:?}", f.cracks);
    let c = &f.cracks[0];
    assert!(!c.spans);
    assert_eq!(c.fragments, [0, 0]);
    // The broken triangles touch the crack's nodes, so the band reaches one 5 m cell past
    // each tip and its outermost centroids lie within that cell: the length is the true
    // 40 m plus at most a cell at each end. The centre line is the line x = 100 m (the
    // band is symmetric about it up to the diagonals' direction, a third of a cell), so
    // over its 40 m or more it leans by at most atan(2 · 5/3 / 40) ≈ 4.8°.
    assert!((40.0..=50.0).contains(&c.length), "{}", c.length);
    assert!(
        (c.orientation_deg - 90.0).abs() < 4.8,
        "{}",
        c.orientation_deg
    );
    for p in &c.points {
        assert!((p[0] - 100.0).abs() <= 5.0 / 3.0, "{p:?}");
    }
    // A damaged spot as wide as it is long is no crack.
    let spot = field(&mesh, |x| {
        if (x[0] - 100.0).abs() <= 5.0 && (x[1] - 50.0).abs() <= 5.0 {
            0.0
        } else {
            1.0
        }
    });
    assert!(split(&spot, &FragmentOptions::default()).cracks.is_empty());
}

/// A broken band 80 m < x < 120 m with an intact 10 m × 10 m island in its middle.
fn band_with_island(mesh: &Mesh) -> Vec<f64> {
    field(mesh, |x| {
        let island = (x[0] - 100.0).abs() <= 5.0 && (x[1] - 50.0).abs() <= 5.0;
        if (x[0] - 100.0).abs() < 20.0 && !island {
            0.0
        } else {
            1.0
        }
    })
}

#[test]
fn an_island_in_the_crack_band_merges_away() {
    let (mesh, _) = floe();
    let s = band_with_island(&mesh);
    let unmerged = split(&s, &FragmentOptions::default());
    assert_eq!(unmerged.pieces.len(), 3);
    let island = unmerged
        .pieces
        .iter()
        .map(|p| p.area)
        .fold(f64::INFINITY, f64::min);
    // The island's share of the band is far below half the floe.
    assert!(island < 2_000.0, "{island}");
    let options = FragmentOptions {
        min_fragment_area: 2_000.0,
        ..FragmentOptions::default()
    };
    let merged = split(&s, &options);
    assert_eq!(merged.pieces.len(), 2);
    assert!((total_area(&merged) - 20_000.0).abs() <= 1e-12 * 20_000.0);
    assert_eq!(merged.cracks.len(), 1);
    // The mesh-derived threshold for 5 m cells and ℓ = 1 m: (2·max(5, 2·1))² m².
    assert_eq!(FragmentOptions::for_mesh(5.0, 1.0).min_fragment_area, 100.0);
}

/// A directed ring segment, its points' coordinates as bits (compared exactly).
type Segment = [[u64; 2]; 2];

/// The node sequences along which the rings of fragments `a` and `b` touch, as directed
/// segments: those of `a` must be those of `b` reversed.
fn shared_segments(f: &Fragments, a: usize, b: usize) -> (Vec<Segment>, Vec<Segment>) {
    let segments = |p: usize| -> Vec<Segment> {
        f.pieces[p]
            .rings
            .iter()
            .flat_map(|r| (0..r.len()).map(move |i| [r[i], r[(i + 1) % r.len()]]))
            .map(|[p, q]| [p.map(f64::to_bits), q.map(f64::to_bits)])
            .collect()
    };
    let (sa, sb) = (segments(a), segments(b));
    let mut ab: Vec<_> = sa
        .iter()
        .filter(|s| sb.contains(&[s[1], s[0]]))
        .copied()
        .collect();
    let mut ba: Vec<_> = sb
        .iter()
        .filter(|s| sa.contains(&[s[1], s[0]]))
        .map(|s| [s[1], s[0]])
        .collect();
    ab.sort_unstable();
    ba.sort_unstable();
    (ab, ba)
}

#[test]
fn neighbours_share_their_edges_with_and_without_simplification() {
    let (mesh, _) = floe();
    // A slanted crack, a staircase on the mesh, that the simplification straightens.
    let s = field(&mesh, |x| profile(x[0] - 80.0 - 0.4 * x[1]));
    for tolerance in [None, Some(6.0)] {
        let options = FragmentOptions {
            simplify_tolerance: tolerance,
            ..FragmentOptions::default()
        };
        let f = split(&s, &options);
        assert_eq!(f.pieces.len(), 2);
        let (ab, ba) = shared_segments(&f, 0, 1);
        assert!(!ab.is_empty());
        assert_eq!(ab, ba);
        // Every crack point is a corner of both rings.
        let crack = &f.cracks[0];
        for p in &crack.points {
            for piece in &f.pieces {
                assert!(piece.rings[0].contains(p));
            }
        }
        // The shared chain covers the whole crack: the number of segments matches.
        assert_eq!(ab.len(), crack.points.len() - 1);
        if tolerance.is_some() {
            // Within 6 m of a straight 100 m × 40 m diagonal: its length √(100²+40²)
            // to within two tolerances of lateral wandering.
            let straight = 100f64.hypot(40.0);
            assert!((crack.length - straight).abs() < 12.0, "{}", crack.length);
            // tan⁻¹(100/40) = 68.2°, within a few degrees.
            assert!(
                (crack.orientation_deg - 68.2).abs() < 5.0,
                "{}",
                crack.orientation_deg
            );
            assert!(f.pieces[0].rings[0].len() < 12);
        }
    }
}

#[test]
fn geojson_parses_back_with_closed_rings() {
    let (mesh, _) = floe();
    let s = field(&mesh, |x| profile(x[0] - 100.0).min(profile(x[1] - 50.0)));
    let f = split(&s, &FragmentOptions::default());
    let parent = serde_json::json!("floe-7");
    let text = serde_json::to_string(&geojson(&f, Some(&parent))).expect("serialisable");
    let back: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
    assert_eq!(back["type"], "FeatureCollection");
    let features = back["features"].as_array().expect("features");
    assert_eq!(features.len(), f.pieces.len() + f.cracks.len());
    let mut fraction = 0.0;
    for feature in &features[..f.pieces.len()] {
        assert_eq!(feature["geometry"]["type"], "Polygon");
        assert_eq!(feature["properties"]["parent"], "floe-7");
        fraction += feature["properties"]["area_fraction"]
            .as_f64()
            .expect("a number");
        for ring in feature["geometry"]["coordinates"]
            .as_array()
            .expect("rings")
        {
            let points = ring.as_array().expect("points");
            assert!(points.len() >= 4);
            assert_eq!(points[0], points[points.len() - 1]);
        }
    }
    // The area fractions of a tiling sum to one, up to round-off.
    assert!((fraction - 1.0).abs() < 1e-12);
    for feature in &features[f.pieces.len()..] {
        assert_eq!(feature["geometry"]["type"], "LineString");
        assert!(feature["properties"]["length"].as_f64().expect("a length") > 0.0);
    }
}

#[test]
fn the_numbering_is_deterministic() {
    let (mesh, _) = floe();
    let s = band_with_island(&mesh);
    let a = split(&s, &FragmentOptions::default());
    let b = split(&s, &FragmentOptions::default());
    assert_eq!(a, b);
}

#[test]
fn a_closed_crack_cuts_out_a_disc_and_leaves_a_hole() {
    let (mesh, _) = floe();
    // ℓ = 5 m, one cell: a curved crack off the grid lines needs ℓ ≳ h for its band
    // (s < 0.5 within 2ℓ ln 2 of the circle) to be a closed chain of triangles.
    let s = field(&mesh, |x| {
        let d = (x[0] - 100.0).hypot(x[1] - 50.0) - 30.0;
        1.0 - (-d.abs() / 10.0).exp()
    });
    for tolerance in [None, Some(2.0)] {
        let options = FragmentOptions {
            simplify_tolerance: tolerance,
            ..FragmentOptions::default()
        };
        let f = split(&s, &options);
        assert_eq!(f.pieces.len(), 2);
        // The outside comes first (its lowest triangle is at the origin).
        let (outside, disc) = (&f.pieces[0], &f.pieces[1]);
        assert_eq!(outside.rings.len(), 2);
        assert_eq!(disc.rings.len(), 1);
        assert!(twice_area(&outside.rings[0]) > 0.0);
        assert!(
            twice_area(&outside.rings[1]) < 0.0,
            "the hole runs clockwise"
        );
        assert!(twice_area(&disc.rings[0]) > 0.0);
        // π·30² to within a ring of cells (2π·30 m × 5 m) around the circle: where in
        // the band the interface runs is decided cell by cell.
        let disc_area = std::f64::consts::PI * 900.0;
        assert!((disc.area - disc_area).abs() < 2.0 * std::f64::consts::PI * 30.0 * 5.0);
        assert!((total_area(&f) - 20_000.0).abs() <= 1e-12 * 20_000.0);
        // One closed interface, not reaching the boundary.
        assert_eq!(f.cracks.len(), 1);
        let crack = &f.cracks[0];
        assert!(!crack.spans);
        assert_eq!(crack.ends[0], crack.ends[1]);
        let (ab, ba) = shared_segments(&f, 0, 1);
        assert_eq!(ab, ba);
        assert_eq!(ab.len(), crack.points.len() - 1);
    }
}
