//! The reader on small files written here (ASCII and binary, either byte order, with faults
//! put in on purpose) and on the floe files of `examples/data`.

use super::*;
use crate::mesh::Patch;
use std::collections::HashMap;

/// A value of an MSH record: `size_t`, `int` or `double`.
#[derive(Clone, Copy)]
enum V {
    S(u64),
    I(i32),
    F(f64),
}
use V::{F, I, S};

/// The sections of a small MSH 4.1 file: the unit square of nodes 1–4 split into
/// elements 3 (counter-clockwise) and 4 (clockwise), its bottom side (curve 1) in the
/// physical group 1 "bottom", its right side (curve 2) in the unnamed group 7, and a
/// geometry point (node 10, element 5) off the surface. All nodes at height `z`.
fn square_sections(z: f64) -> Vec<(&'static str, Vec<Vec<V>>)> {
    let box6 = |a: [f64; 2], b: [f64; 2]| [F(a[0]), F(a[1]), F(z), F(b[0]), F(b[1]), F(z)];
    let curve = |tag, a, b, group| {
        let mut r = vec![I(tag)];
        r.extend(box6(a, b));
        r.extend([S(1), I(group), S(0)]);
        r
    };
    let mut surface = vec![I(1)];
    surface.extend(box6([0.0, 0.0], [1.0, 1.0]));
    surface.extend([S(0), S(2), I(1), I(2)]);
    let xyz = |x, y| vec![F(x), F(y), F(z)];
    vec![
        (
            "Entities",
            vec![
                vec![S(1), S(2), S(1), S(0)],
                vec![I(10), F(5.0), F(5.0), F(z), S(0)],
                curve(1, [0.0, 0.0], [1.0, 0.0], 1),
                curve(2, [1.0, 0.0], [1.0, 1.0], 7),
                surface,
            ],
        ),
        (
            "Nodes",
            vec![
                vec![S(2), S(5), S(1), S(10)],
                vec![I(0), I(10), I(0), S(1)],
                vec![S(10)],
                xyz(5.0, 5.0),
                vec![I(2), I(1), I(0), S(4)],
                vec![S(1)],
                vec![S(2)],
                vec![S(3)],
                vec![S(4)],
                xyz(0.0, 0.0),
                xyz(1.0, 0.0),
                xyz(1.0, 1.0),
                xyz(0.0, 1.0),
            ],
        ),
        (
            "Elements",
            vec![
                vec![S(4), S(5), S(1), S(5)],
                vec![I(0), I(10), I(15), S(1)],
                vec![S(5), S(10)],
                vec![I(1), I(1), I(1), S(1)],
                vec![S(1), S(1), S(2)],
                vec![I(1), I(2), I(1), S(1)],
                vec![S(2), S(2), S(3)],
                vec![I(2), I(1), I(2), S(2)],
                vec![S(3), S(1), S(2), S(3)],
                vec![S(4), S(1), S(4), S(3)],
            ],
        ),
    ]
}

/// The bytes of an MSH 4.1 file of `sections`: ASCII, or binary in the given byte order.
fn write_msh(sections: &[(&str, Vec<Vec<V>>)], binary: Option<bool>) -> Vec<u8> {
    let mut out = Vec::new();
    match binary {
        None => out.extend(b"$MeshFormat\n4.1 0 8\n$EndMeshFormat\n"),
        Some(little) => {
            out.extend(b"$MeshFormat\n4.1 1 8\n");
            out.extend(if little {
                1i32.to_le_bytes()
            } else {
                1i32.to_be_bytes()
            });
            out.extend(b"\n$EndMeshFormat\n");
        }
    }
    out.extend(b"$PhysicalNames\n2\n1 1 \"bottom\"\n2 3 \"ice\"\n$EndPhysicalNames\n");
    for (name, records) in sections {
        out.extend(format!("${name}\n").bytes());
        for record in records {
            match binary {
                None => {
                    let text: Vec<String> = record
                        .iter()
                        .map(|v| match v {
                            S(s) => s.to_string(),
                            I(i) => i.to_string(),
                            F(f) => f.to_string(),
                        })
                        .collect();
                    out.extend(text.join(" ").bytes());
                    out.push(b'\n');
                }
                Some(little) => {
                    for v in record {
                        match (v, little) {
                            (S(s), true) => out.extend(s.to_le_bytes()),
                            (S(s), false) => out.extend(s.to_be_bytes()),
                            (I(i), true) => out.extend(i.to_le_bytes()),
                            (I(i), false) => out.extend(i.to_be_bytes()),
                            (F(f), true) => out.extend(f.to_le_bytes()),
                            (F(f), false) => out.extend(f.to_be_bytes()),
                        }
                    }
                }
            }
        }
        if binary.is_some() {
            out.push(b'\n');
        }
        out.extend(format!("$End{name}\n").bytes());
    }
    out
}

fn square_ascii() -> String {
    String::from_utf8(write_msh(&square_sections(0.0), None)).expect("ASCII")
}

fn refused(text: &str) -> GmshError {
    parse_msh(text.as_bytes(), "square.msh").expect_err("refused")
}

/// The problem of a format error, with its section and item.
fn problem(error: GmshError) -> (String, String, Problem) {
    match error {
        GmshError::Format {
            section,
            item,
            problem,
            ..
        } => (section, item, problem),
        other => panic!("not a format error: {other}"),
    }
}

fn same_mesh(a: &Mesh, b: &Mesh) -> bool {
    a.nodes() == b.nodes() && a.triangles() == b.triangles() && a.patches() == b.patches()
}

#[test]
fn the_square_drops_the_geometry_point_and_names_its_patches() {
    let mesh = parse_msh(square_ascii().as_bytes(), "square.msh").expect("valid");
    // Node 10 belongs to no triangle: nodes 1–4 become 0–3.
    assert_eq!(
        mesh.nodes(),
        &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    );
    // Element 4 (1, 4, 3) is clockwise: Mesh::new turns it.
    assert_eq!(mesh.triangles(), &[[0, 1, 2], [0, 2, 3]]);
    assert_eq!(mesh.reoriented(), 1);
    // The named group keeps its name, the unnamed one is called by its tag; the 2D group
    // "ice" is not a patch.
    assert_eq!(
        mesh.patches(),
        &[
            Patch::new("bottom", vec![[0, 1]]),
            Patch::new("physical-7", vec![[1, 2]]),
        ]
    );
}

#[test]
fn ascii_and_binary_in_either_byte_order_give_the_same_square() {
    let ascii = parse_msh(square_ascii().as_bytes(), "square.msh").expect("ASCII");
    for little in [true, false] {
        let bytes = write_msh(&square_sections(0.0), Some(little));
        let binary = parse_msh(&bytes, "square.msh").expect("binary");
        assert!(same_mesh(&ascii, &binary), "little endian: {little}");
    }
}

#[test]
fn a_constant_height_is_dropped_a_varying_one_refused_naming_the_node() {
    let raised = write_msh(&square_sections(3.5), None);
    let mesh = parse_msh(&raised, "square.msh").expect("a plane at z = 3.5");
    assert_eq!(mesh.nodes()[2], [1.0, 1.0]);
    let tilted = square_ascii().replace("\n1 1 0\n", "\n1 1 0.5\n");
    let (section, item, problem) = problem(refused(&tilted));
    assert_eq!((section.as_str(), item.as_str()), ("$Nodes", "node 3"));
    assert_eq!(problem, Problem::NotPlane { z: 0.5, first: 0.0 });
    // The dropped geometry point may lie off the plane.
    let point_above = square_ascii().replace("\n5 5 0\n", "\n5 5 9\n");
    assert!(parse_msh(point_above.as_bytes(), "square.msh").is_ok());
}

#[test]
fn other_versions_and_element_types_are_refused_naming_them() {
    let old = refused(&square_ascii().replace("4.1 0 8", "2.2 0 8"));
    let message = old.to_string();
    assert!(message.starts_with("square.msh: $MeshFormat"), "{message}");
    assert!(message.contains("MSH version 2.2 is not supported, only 4.1"));
    assert_eq!(problem(old).2, Problem::Version("2.2".into()));

    let quad = square_ascii().replace("2 1 2 2\n3 1 2 3\n4 1 4 3\n", "2 1 3 1\n3 1 2 3 4\n");
    let quad = refused(&quad.replace("4 5 1 5", "4 4 1 5"));
    assert!(
        quad.to_string()
            .contains("element type 3 (4-node quadrangle)")
    );
    let (section, item, problem) = problem(quad);
    assert_eq!(section, "$Elements");
    assert_eq!(item, "the element block of entity 1 (dimension 2)");
    assert_eq!(problem, Problem::ElementType { code: 3 });

    let second_order = square_ascii().replace("2 1 2 2\n", "2 1 9 2\n");
    assert!(
        refused(&second_order)
            .to_string()
            .contains("element type 9 (6-node second-order triangle) is not supported")
    );
}

#[test]
fn bad_records_are_refused_naming_the_element_or_node() {
    let base = square_ascii();
    let cases = [
        ("3 1 2 3\n", "3 1 2 99\n", "$Elements", "element 3"),
        ("3 1 2 3\n", "3 1 2\n", "$Elements", "element 3"),
        ("3 1 2 3\n", "3 1 2 3 4\n", "$Elements", "element 3"),
        ("\n1 0 0\n", "\n1 zero 0\n", "$Nodes", "node 2"),
        (
            "\n2\n3\n",
            "\n2\n1\n",
            "$Nodes",
            "node 3 of 4 in the node block of entity 1 (dimension 2)",
        ),
        ("2 5 1 10", "2 6 1 10", "$Nodes", "its header"),
        (
            "1 1 \"bottom\"",
            "1 1 bottom",
            "$PhysicalNames",
            "physical group 1 of dimension 1",
        ),
        ("$EndNodes\n", "", "$Nodes", "its end"),
        (
            "2 1 0 4\n",
            "2 1 5 4\n",
            "$Nodes",
            "the node block of entity 1 (dimension 2)",
        ),
    ];
    for (from, to, section, item) in cases {
        assert!(base.contains(from), "{from}");
        let (s, i, p) = problem(refused(&base.replacen(from, to, 1)));
        assert_eq!((s.as_str(), i.as_str()), (section, item), "{to}: {p}");
    }
    let unknown = problem(refused(&base.replace("3 1 2 3\n", "3 1 2 99\n")));
    assert_eq!(unknown.2, Problem::UnknownNode(99));
    // A line of a physical curve that leaves the surface.
    let off = problem(refused(&base.replace("\n1 1 2\n", "\n1 1 10\n")));
    assert_eq!(
        off,
        (
            "$Elements".into(),
            "element 1".into(),
            Problem::LineOffMesh(10)
        )
    );
    // A duplicate triangle is refused by Mesh::new; the error adds the Gmsh tags.
    let twice = refused(&base.replace("4 1 4 3\n", "4 1 2 3\n"));
    assert!(matches!(
        &twice,
        GmshError::Mesh { error: MeshError::Duplicate { .. }, gmsh_tags, .. }
            if gmsh_tags == " (Gmsh elements 3 and 4)"
    ));
}

#[test]
fn sections_are_checked_and_unknown_ones_skipped() {
    let base = square_ascii();
    let comment = base.replace(
        "$Entities\n",
        "$Comments\n$Nodes in a comment\n$EndComments\n$Entities\n",
    );
    assert!(parse_msh(comment.as_bytes(), "square.msh").is_ok());
    let unterminated = base.replace("$Entities\n", "$Comments\n");
    assert!(matches!(
        problem(refused(&unterminated)).2,
        Problem::Unterminated(end) if end == "$EndComments"
    ));
    let stray = base.replace("$Entities\n", "hello\n$Entities\n");
    assert_eq!(problem(refused(&stray)).0, "between sections");
    let start = base.find("$Elements").expect("an $Elements section");
    assert_eq!(
        problem(refused(&base[..start])).2,
        Problem::Missing("$Elements")
    );
    let twice = format!("{base}{}", &base[start..]);
    assert_eq!(problem(refused(&twice)).2, Problem::Repeated);
    let partitioned = base.replace(
        "$Entities\n",
        "$PartitionedEntities\n$EndPartitionedEntities\n$Entities\n",
    );
    assert_eq!(problem(refused(&partitioned)).2, Problem::Partitioned);
    assert!(matches!(
        problem(refused("$MeshFormat\n4.1 1 3\n")).2,
        Problem::SizeT(s) if s == "3"
    ));
    assert!(matches!(refused("solid cube\n"), GmshError::Format { .. }));
}

/// Deterministic pseudo-random numbers (xorshift64*) for the garbage tests.
fn xorshift(state: &mut u64) -> u64 {
    *state ^= *state >> 12;
    *state ^= *state << 25;
    *state ^= *state >> 27;
    state.wrapping_mul(0x2545_f491_4f6c_dd1d)
}

/// Every strict prefix of `bytes` that cuts into content is refused (and none panics).
fn every_truncation_is_refused(bytes: &[u8], step: usize) {
    for cut in (0..bytes.len()).step_by(step) {
        if bytes[cut..].iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        assert!(parse_msh(&bytes[..cut], "cut.msh").is_err(), "cut at {cut}");
    }
}

#[test]
fn truncated_files_and_garbage_give_errors_not_panics() {
    every_truncation_is_refused(square_ascii().as_bytes(), 1);
    every_truncation_is_refused(&write_msh(&square_sections(0.0), Some(true)), 1);
    let mut state = 0x5eed_f10e_u64;
    for length in [0, 1, 7, 64, 1000] {
        let garbage: Vec<u8> = (0..length).map(|_| xorshift(&mut state) as u8).collect();
        assert!(parse_msh(&garbage, "garbage.msh").is_err());
        let mut headed = b"$MeshFormat\n4.1 1 8\n\x01\0\0\0\n$EndMeshFormat\n$Nodes\n".to_vec();
        headed.extend(&garbage);
        assert!(parse_msh(&headed, "garbage.msh").is_err());
    }
    // Flipped bits may leave a valid file (a changed coordinate) or not; either way the
    // reader answers.
    for little in [None, Some(true)] {
        let bytes = write_msh(&square_sections(0.0), little);
        for _ in 0..2000 {
            let mut flipped = bytes.clone();
            let at = xorshift(&mut state) as usize % flipped.len();
            flipped[at] ^= 1 << (xorshift(&mut state) % 8);
            let _ = parse_msh(&flipped, "flipped.msh");
        }
    }
}

// The floe of examples/data, made by Gmsh from floe.geo (see the command there).

fn data(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/data")
        .join(name)
}

fn floe(name: &str) -> Mesh {
    let path = data(name);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    parse_msh(&bytes, name).unwrap_or_else(|e| panic!("{e}"))
}

/// The points of floe.geo, by tag: (x, y) in m.
fn geo_points() -> HashMap<u32, [f64; 2]> {
    let text = std::fs::read_to_string(data("floe.geo")).expect("floe.geo");
    text.lines()
        .filter_map(|l| l.strip_prefix("Point("))
        .map(|l| {
            let (tag, rest) = l.split_once(')').expect("Point(tag)");
            let inside = rest.split_once('{').expect("{").1;
            let v: Vec<f64> = inside
                .split(',')
                .take(2)
                .map(|s| s.trim().parse().expect("a number"))
                .collect();
            (tag.parse().expect("a tag"), [v[0], v[1]])
        })
        .collect()
}

/// Signed area (shoelace) and perimeter of the polygon of the points `tags` of floe.geo.
fn polygon(tags: &[u32]) -> (f64, f64) {
    let points = geo_points();
    let p: Vec<[f64; 2]> = tags.iter().map(|t| points[t]).collect();
    let (mut area, mut length) = (0.0, 0.0);
    for k in 0..p.len() {
        let (a, b) = (p[k], p[(k + 1) % p.len()]);
        area += 0.5 * (a[0] * b[1] - b[0] * a[1]);
        length += (b[0] - a[0]).hypot(b[1] - a[1]);
    }
    (area, length)
}

fn side(a: u32, b: u32) -> f64 {
    let p = geo_points();
    (p[&b][0] - p[&a][0]).hypot(p[&b][1] - p[&a][1])
}

#[test]
fn the_ascii_and_binary_floe_files_give_the_same_mesh() {
    let ascii = floe("floe.msh");
    let binary = floe("floe-binary.msh");
    assert!((1000..=5000).contains(&ascii.triangles().len()));
    assert_eq!(ascii.triangles(), binary.triangles());
    assert_eq!(ascii.patches(), binary.patches());
    // Gmsh writes ASCII coordinates with 16 significant digits (`%.16g`), binary ones
    // exactly: they differ by half a unit of the 16th digit (at most 5e-16 of the value)
    // plus the rounding of the parsed decimal (1.1e-16 of it).
    assert_eq!(ascii.node_count(), binary.node_count());
    for (a, b) in ascii.nodes().iter().zip(binary.nodes()) {
        for axis in 0..2 {
            assert!(
                (a[axis] - b[axis]).abs() <= 7e-16 * b[axis].abs(),
                "{a:?} vs {b:?}"
            );
        }
    }
}

#[test]
fn the_floe_patches_are_the_named_physical_curves_with_the_geo_lengths() {
    let mesh = floe("floe.msh");
    let names: Vec<&str> = mesh.patches().iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["south", "north", "rest", "hole"]);
    // The sides are straight, so the edges add up to the polygon's sides to round-off.
    let (_, hole) = polygon(&[11, 12, 13, 14, 15]);
    for (name, length) in [
        ("south", side(1, 2)),
        ("north", side(4, 5)),
        ("rest", side(2, 3) + side(3, 4) + side(5, 6) + side(6, 1)),
        ("hole", hole),
    ] {
        let measured = mesh.patch_length(name);
        assert!(
            (measured - length).abs() < 1e-12 * length,
            "{name}: {measured} vs {length}"
        );
    }
}

#[test]
fn the_floe_area_is_the_outline_minus_the_hole_with_two_boundary_loops() {
    let mesh = floe("floe.msh");
    let (outline, _) = polygon(&[1, 2, 3, 4, 5, 6]);
    let (hole, _) = polygon(&[11, 12, 13, 14, 15]);
    let area: f64 = (0..mesh.triangles().len())
        .map(|t| mesh.triangle_area(t))
        .sum();
    // Straight sides: the triangles tile the polygon exactly; the sum of ~3000 areas
    // rounds at about 1e-13 of the total.
    let exact = outline - hole;
    assert!((area - exact).abs() < 1e-11 * exact, "{area} vs {exact}");
    let loops = &mesh.topology().boundary_loops;
    assert_eq!(loops.len(), 2);
    // Every boundary edge is in exactly one patch: the loops hold the patches' edges.
    let edges: usize = mesh.patches().iter().map(|p| p.edges.len()).sum();
    assert_eq!(loops.iter().map(Vec::len).sum::<usize>(), edges);
    let hole_edges = mesh.patch("hole").expect("a hole patch").edges.len();
    assert!(loops.iter().any(|l| l.len() == hole_edges));
}

#[test]
fn truncated_floe_files_are_refused() {
    for name in ["floe.msh", "floe-binary.msh"] {
        let bytes = std::fs::read(data(name)).expect("the floe file");
        every_truncation_is_refused(&bytes, 397);
    }
}
