//! Meshes of squares, holes, refinement bands and sharp or slanted edges against their exact
//! areas, patch lengths, angle limits and size field.

use super::*;
use crate::geometry::{Ring, distance_to_segment};
use std::collections::HashMap;

fn square(x0: f64, y0: f64, side: f64) -> Vec<Point> {
    vec![
        [x0, y0],
        [x0 + side, y0],
        [x0 + side, y0 + side],
        [x0, y0 + side],
    ]
}

fn mesh_area(mesh: &Mesh) -> f64 {
    (0..mesh.triangles().len())
        .map(|t| mesh.triangle_area(t))
        .sum()
}

fn longest_edge(mesh: &Mesh, t: usize) -> f64 {
    let p = mesh.triangles()[t].map(|n| mesh.nodes()[n]);
    (0..3)
        .map(|k| length(p[k], p[(k + 1) % 3]))
        .fold(0.0, f64::max)
}

/// Every boundary edge of the mesh lies in exactly one patch, and every patch edge is on
/// the boundary (Mesh::new checks the latter too).
fn assert_patches_cover_the_boundary(mesh: &Mesh) {
    let mut count: HashMap<[usize; 2], usize> = HashMap::new();
    for ring in &mesh.topology().boundary_loops {
        for k in 0..ring.len() {
            count.insert([ring[k], ring[(k + 1) % ring.len()]], 0);
        }
    }
    for patch in mesh.patches() {
        for e in &patch.edges {
            *count
                .get_mut(e)
                .expect("a patch edge runs along the boundary, ice on its left") += 1;
        }
    }
    assert!(count.values().all(|&c| c == 1), "{count:?}");
}

fn assert_patch_lengths(mesh: &Mesh, polygon: &Polygon, names: &[(Ring, &str)]) {
    for &(ring, prefix) in names {
        let pts = polygon.ring(ring);
        for j in 0..pts.len() {
            let k = polygon.user_edge(ring, j);
            let name = format!("{prefix}edge-{k}");
            let expected = length(pts[j], pts[(j + 1) % pts.len()]);
            // The pieces lie on the edge to round-off, so they add up to its length.
            assert!(
                (mesh.patch_length(&name) - expected).abs() < 1e-12,
                "{name}: {} vs {expected}",
                mesh.patch_length(&name)
            );
        }
    }
}

#[test]
fn unit_square_meshes_exactly_with_good_angles_and_one_patch_per_edge() {
    let polygon = Polygon::new(square(0.0, 0.0, 1.0), vec![]).expect("valid");
    let options = MeshOptions {
        cell_size: 0.1,
        ..MeshOptions::default()
    };
    let (mesh, report) = Mesh::from_polygon(&polygon, &options).expect("meshed");
    assert_eq!(
        mesh.reoriented(),
        0,
        "spade's triangles are counter-clockwise"
    );
    assert_eq!(mesh.nodes()[0], [0.0, 0.0]);
    // The triangles tile the square: their areas add up to 1 to round-off.
    assert!((mesh_area(&mesh) - 1.0).abs() < 1e-12);
    // The square's corners are 90°, so spade's angle guarantee holds everywhere.
    assert!(report.smallest_angle_deg >= 25.0, "{report:?}");
    // The size field is met to a relative 1e-9 (equal boundary pieces of 0.1 round off).
    assert!(report.largest_cell <= 0.1 * (1.0 + 1e-9), "{report:?}");
    assert_eq!(report.nodes, mesh.node_count());
    assert_eq!(report.triangles, mesh.triangles().len());
    let names: Vec<&str> = mesh.patches().iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["edge-0", "edge-1", "edge-2", "edge-3"]);
    assert_patches_cover_the_boundary(&mesh);
    assert_patch_lengths(&mesh, &polygon, &[(Ring::Outline, "")]);
    // Edge 0 runs along y = 0 from vertex 0 to vertex 1, its edges in that order.
    let bottom = &mesh.patch("edge-0").expect("named").edges;
    assert_eq!(mesh.nodes()[bottom[0][0]], [0.0, 0.0]);
    assert_eq!(mesh.nodes()[bottom[bottom.len() - 1][1]], [1.0, 0.0]);
    assert!(bottom.windows(2).all(|w| w[0][1] == w[1][0]));
    assert!(
        bottom
            .iter()
            .all(|e| e.iter().all(|&n| mesh.nodes()[n][1] == 0.0))
    );
}

#[test]
fn square_with_a_hole_has_two_boundary_loops_and_hole_patches() {
    let polygon =
        Polygon::new(square(0.0, 0.0, 1.0), vec![square(0.25, 0.5, 0.25)]).expect("valid");
    let options = MeshOptions {
        cell_size: 0.05,
        ..MeshOptions::default()
    };
    let (mesh, report) = Mesh::from_polygon(&polygon, &options).expect("meshed");
    assert!((mesh_area(&mesh) - (1.0 - 0.0625)).abs() < 1e-12);
    assert_eq!(mesh.topology().boundary_loops.len(), 2);
    assert!(report.smallest_angle_deg >= 25.0, "{report:?}");
    assert_eq!(mesh.patches().len(), 8);
    assert_eq!(mesh.patches()[4].name, "hole-0-edge-0");
    assert_patches_cover_the_boundary(&mesh);
    assert_patch_lengths(
        &mesh,
        &polygon,
        &[(Ring::Outline, ""), (Ring::Hole(0), "hole-0-")],
    );
    // No triangle in the hole.
    let hole = Polygon::new(square(0.25, 0.5, 0.25), vec![]).expect("valid");
    for tri in mesh.triangles() {
        let p = tri.map(|n| mesh.nodes()[n]);
        let c = [
            (p[0][0] + p[1][0] + p[2][0]) / 3.0,
            (p[0][1] + p[1][1] + p[2][1]) / 3.0,
        ];
        assert!(!hole.contains(c));
    }
}

#[test]
fn clockwise_input_gives_the_same_mesh_with_the_callers_edge_numbers() {
    let ccw = square(0.0, 0.0, 2.0);
    let cw: Vec<Point> = std::iter::once(ccw[0])
        .chain(ccw[1..].iter().rev().copied())
        .collect();
    let options = MeshOptions {
        cell_size: 0.3,
        ..MeshOptions::default()
    };
    let mesh_of = |ring: Vec<Point>| {
        let polygon = Polygon::new(ring, vec![]).expect("valid");
        Mesh::from_polygon(&polygon, &options).expect("meshed").0
    };
    let (a, b) = (mesh_of(ccw), mesh_of(cw));
    assert_eq!(a.nodes(), b.nodes());
    assert_eq!(a.triangles(), b.triangles());
    assert!((mesh_area(&b) - 4.0).abs() < 1e-12);
    // The caller's clockwise edge k (vertex k to k + 1) is counter-clockwise edge 3 − k.
    for k in 0..4 {
        let name = |j: usize| format!("edge-{j}");
        assert_eq!(
            b.patch(&name(k)).expect("named").edges,
            a.patch(&name(3 - k)).expect("named").edges
        );
        assert!((b.patch_length(&name(k)) - 2.0).abs() < 1e-12);
    }
}

#[test]
fn a_refinement_band_grades_the_mesh() {
    // A 1 km floe with a 10 m wide band of 2.5 m cells along a slanted line across it,
    // 20 m cells elsewhere.
    let polygon = Polygon::new(square(0.0, 0.0, 1000.0), vec![]).expect("valid");
    let (from, to) = ([0.0, 400.0], [1000.0, 600.0]);
    let options = MeshOptions {
        cell_size: 20.0,
        fine_cell_size: Some(2.5),
        refine_near: vec![RefinementZone::segment(from, to, 5.0)],
        ..MeshOptions::default()
    };
    let (mesh, report) = Mesh::from_polygon(&polygon, &options).expect("meshed");
    // The triangles tile the square to round-off (1e-12 relative).
    assert!((mesh_area(&mesh) - 1e6).abs() < 1e-6);
    assert!(report.smallest_angle_deg >= 25.0, "{report:?}");
    assert_patches_cover_the_boundary(&mesh);
    assert_patch_lengths(&mesh, &polygon, &[(Ring::Outline, "")]);
    let (mut near, mut far) = (0, Vec::new());
    for t in 0..mesh.triangles().len() {
        let d = mesh.triangles()[t]
            .iter()
            .map(|&n| distance_to_segment(mesh.nodes()[n], from, to))
            .fold(f64::INFINITY, f64::min);
        let h = longest_edge(&mesh, t);
        if d <= 5.0 {
            // Met by construction: a triangle touching the band has target size 2.5 m.
            assert!(h <= 2.5 * (1.0 + 1e-9), "{h} m at {d} m");
            near += 1;
        } else if d >= 200.0 {
            far.push(h);
        }
    }
    assert!(
        near > 1000 && far.len() > 1000,
        "{near} near, {} far",
        far.len()
    );
    // Far from the band the cells are coarse. Half the cell size is not a guarantee of
    // Delaunay refinement (a point can land near a corner), but it holds here: the
    // smallest of about 7400 is 10.01 m, the median 16 m.
    assert!(
        far.iter().all(|&h| h >= 10.0),
        "{:?}",
        far.iter().fold(f64::INFINITY, |a: f64, &b| a.min(b))
    );
    // A uniform mesh of 2.5 m equilateral triangles would have 1e6 / (√3/2 · 2.5²)
    // ≈ 185 000 nodes (this mesher makes 400 000 at a uniform 2.5 m; the graded mesh has
    // about 18 000).
    let uniform = 1e6 / (3f64.sqrt() / 2.0 * 2.5 * 2.5);
    assert!((mesh.node_count() as f64) < uniform / 5.0, "{report:?}");
}

#[test]
fn the_same_input_gives_the_same_mesh() {
    let polygon = Polygon::new(
        vec![
            [0.0, 0.0],
            [30.0, 2.0],
            [26.0, 21.0],
            [12.0, 12.0],
            [3.0, 25.0],
        ],
        vec![vec![[8.0, 4.0], [12.0, 5.0], [9.0, 8.0]]],
    )
    .expect("valid");
    let options = MeshOptions {
        cell_size: 2.0,
        fine_cell_size: Some(0.3),
        refine_near: vec![RefinementZone::disc([12.0, 12.0], 1.0)],
        ..MeshOptions::default()
    };
    let (a, ra) = Mesh::from_polygon(&polygon, &options).expect("meshed");
    let (b, rb) = Mesh::from_polygon(&polygon, &options).expect("meshed");
    assert_eq!(a.nodes(), b.nodes());
    assert_eq!(a.triangles(), b.triangles());
    assert_eq!(a.patches(), b.patches());
    assert_eq!(ra, rb);
    assert!((mesh_area(&a) - polygon.area()).abs() < 1e-12 * polygon.area());
    assert_patches_cover_the_boundary(&a);
    // The reflex corner at (12, 12) is refined: cells touching the disc are at most 0.3 m.
    for t in 0..a.triangles().len() {
        let touches = a.triangles()[t]
            .iter()
            .any(|&n| length(a.nodes()[n], [12.0, 12.0]) <= 1.0);
        if touches {
            assert!(longest_edge(&a, t) <= 0.3 * (1.0 + 1e-9));
        }
    }
}

#[test]
fn a_sharp_input_angle_is_kept_and_reported() {
    // A 10° wedge: spade cannot raise angles at its tip above the input angle.
    let tip = 10f64.to_radians();
    let polygon = Polygon::new(
        vec![
            [0.0, 0.0],
            [10.0, 0.0],
            [10.0 * tip.cos(), 10.0 * tip.sin()],
        ],
        vec![],
    )
    .expect("valid");
    let options = MeshOptions {
        cell_size: 0.5,
        ..MeshOptions::default()
    };
    let (mesh, report) = Mesh::from_polygon(&polygon, &options).expect("meshed");
    assert!((mesh_area(&mesh) - polygon.area()).abs() < 1e-12 * polygon.area());
    assert!(report.smallest_angle_deg <= 10.0 + 1e-9, "{report:?}");
    assert!(report.smallest_angle_deg > 1.0, "{report:?}");
}

#[test]
fn slanted_edges_keep_the_angle_limit() {
    // A 600 × 400 m floe turned by 20°, 37° and 45°, with a band across it. Boundary
    // points on a slanted edge are collinear only to round-off; without the guard points
    // outside, spade left flat triangles on such edges (smallest angles 5° to 10° in these
    // cases), since it would not split a boundary piece beside an outside sliver.
    for degrees in [20.0f64, 37.0, 45.0] {
        let (sin, cos) = degrees.to_radians().sin_cos();
        let turn = |p: Point| {
            [
                p[0] * cos - p[1] * sin + 500.0,
                p[0] * sin + p[1] * cos - 300.0,
            ]
        };
        let outline = [[0.0, 0.0], [600.0, 0.0], [600.0, 400.0], [0.0, 400.0]].map(turn);
        let polygon = Polygon::new(outline.to_vec(), vec![]).expect("valid");
        for (cell, fine) in [(25.0, 3.0), (15.0, 1.0)] {
            let options = MeshOptions {
                cell_size: cell,
                fine_cell_size: Some(fine),
                refine_near: vec![RefinementZone::segment(
                    turn([-100.0, 100.0]),
                    turn([700.0, 300.0]),
                    1.0,
                )],
                ..MeshOptions::default()
            };
            let (mesh, report) = Mesh::from_polygon(&polygon, &options).expect("meshed");
            assert!(report.smallest_angle_deg >= 25.0, "{degrees}°: {report:?}");
            // Triangle areas add up to the polygon's to round-off.
            assert!((mesh_area(&mesh) - polygon.area()).abs() < 1e-12 * polygon.area());
            assert_patches_cover_the_boundary(&mesh);
        }
    }
}

#[test]
fn bad_options_and_budgets_are_refused() {
    let polygon = Polygon::new(square(0.0, 0.0, 1.0), vec![]).expect("valid");
    let refuse =
        |options: MeshOptions| Mesh::from_polygon(&polygon, &options).expect_err("refused");
    assert!(matches!(
        refuse(MeshOptions {
            cell_size: 0.0,
            ..MeshOptions::default()
        }),
        PolygonMeshError::Options(_)
    ));
    assert!(matches!(
        refuse(MeshOptions {
            refine_near: vec![RefinementZone::disc([0.5, 0.5], 0.1)],
            ..MeshOptions::default()
        }),
        PolygonMeshError::Options(_)
    ));
    assert!(matches!(
        refuse(MeshOptions {
            cell_size: 0.1,
            fine_cell_size: Some(0.2),
            refine_near: vec![RefinementZone::disc([0.5, 0.5], 0.1)],
            ..MeshOptions::default()
        }),
        PolygonMeshError::Options(_)
    ));
    assert_eq!(
        refuse(MeshOptions {
            cell_size: 0.01,
            max_nodes: 1000,
            ..MeshOptions::default()
        }),
        PolygonMeshError::TooManyNodes { max_nodes: 1000 }
    );
}
