//! Any floe, any load: exact elasticity solutions on graded polygon meshes (Kirsch's plate
//! with a hole, the Brazilian disc), invariance under rotation and translation, agreement of
//! a graded Delaunay mesh with the paper's structured one, and Gmsh meshes.

mod common;

use common::floecrack;
use floecrack::geometry::Polygon;
use floecrack::mesh::{Mesh, Patch};
use floecrack::mesh::{MeshOptions, RefinementZone};
use floecrack::physics::material::Material;
use floecrack::physics::thickness::Thickness;
use floecrack::post;
use floecrack::problem::{Load, Problem, Support};
use floecrack::solver::{SolverOptions, Staggered};
use serde_json::Value;
use std::f64::consts::PI;

fn solved(problem: Problem) -> Staggered {
    let mut solver = Staggered::new(problem, SolverOptions::plain()).expect("set-up");
    solver.set_load_factor(1.0);
    solver.solve_displacement().expect("elasticity solve");
    solver
}

/// A regular n-gon of radius r about c, counter-clockwise.
fn ngon(c: [f64; 2], r: f64, n: usize) -> Vec<[f64; 2]> {
    (0..n)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / n as f64;
            [c[0] + r * t.cos(), c[1] + r * t.sin()]
        })
        .collect()
}

/// Kirsch's stress (σxx, σyy, σxy) around a hole of radius a in an infinite plate under
/// uniaxial tension σ along x, at the point (r, θ) from the hole's centre.
fn kirsch(sigma: f64, a: f64, r: f64, theta: f64) -> [f64; 3] {
    let (q2, q4) = ((a / r).powi(2), (a / r).powi(4));
    let (c2, s2) = ((2.0 * theta).cos(), (2.0 * theta).sin());
    let rr = 0.5 * sigma * (1.0 - q2) + 0.5 * sigma * (1.0 - 4.0 * q2 + 3.0 * q4) * c2;
    let tt = 0.5 * sigma * (1.0 + q2) - 0.5 * sigma * (1.0 + 3.0 * q4) * c2;
    let rt = -0.5 * sigma * (1.0 + 2.0 * q2 - 3.0 * q4) * s2;
    let (c, s) = (theta.cos(), theta.sin());
    [
        rr * c * c + tt * s * s - 2.0 * rt * s * c,
        rr * s * s + tt * c * c + 2.0 * rt * s * c,
        (rr - tt) * s * c + rt * (c * c - s * s),
    ]
}

/// The square plate [0, 1000]² with a hole of radius 40 m at its centre (a 96-gon), pulled
/// by σ∞ = 1e4 N/m on its left and right edges, free (the pulls balance), meshed with cells
/// of `fine` m within 40 m of the hole and 100 m away. Returns, for the elements whose
/// centroids lie within `fine` of the hole's edge near θ = 90° and θ = 0°, the largest
/// error of the element stress against Kirsch's at the centroid, in units of σ∞, and the
/// stress of the element nearest the hole's top, in units of σ∞.
fn kirsch_errors(fine: f64) -> (f64, f64, usize) {
    let (c, a, sigma) = ([500.0, 500.0], 40.0, 1e4);
    let outline = vec![[0.0, 0.0], [1000.0, 0.0], [1000.0, 1000.0], [0.0, 1000.0]];
    let mut hole = ngon(c, a, 96);
    hole.reverse();
    let polygon = Polygon::new(outline, vec![hole]).expect("a plate with a hole");
    let options = MeshOptions {
        cell_size: 100.0,
        fine_cell_size: Some(fine),
        refine_near: vec![RefinementZone::disc(c, 2.0 * a)],
        ..MeshOptions::default()
    };
    let (mesh, _) = Mesh::from_polygon(&polygon, &options).expect("a graded mesh");
    let nodes = mesh.node_count();
    // Intact: G so large that Ψ cannot drive the phase field (one elasticity solve anyway).
    let material = Material {
        toughness: 1e30,
        ..Default::default()
    };
    let problem = Problem::new(mesh, Thickness::uniform(1.0), material)
        .support(Support::Free)
        .load(Load::traction("edge-3", [-sigma, 0.0]))
        .load(Load::traction("edge-1", [sigma, 0.0]));
    let solver = solved(problem);
    let fields = post::element_fields(solver.discretisation(), solver.state());
    let mesh = solver.mesh();
    // The area-weighted RMS error of the element stresses against Kirsch's at the element
    // centroids over the annulus a < r < 2a, and σxx of the element nearest the hole's top.
    let (mut err2, mut area, mut top, mut top_distance) = (0.0, 0.0, 0.0, f64::INFINITY);
    for (t, tri) in mesh.triangles().iter().enumerate() {
        let p = tri.map(|n| mesh.nodes()[n]);
        let x = [
            (p[0][0] + p[1][0] + p[2][0]) / 3.0,
            (p[0][1] + p[1][1] + p[2][1]) / 3.0,
        ];
        let (dx, dy) = (x[0] - c[0], x[1] - c[1]);
        let (r, theta) = (dx.hypot(dy), dy.atan2(dx));
        if r > 2.0 * a {
            continue;
        }
        // The stress reported is (1 + η)·h·σ, which the tractions balance exactly.
        let exact = kirsch(sigma, a, r, theta);
        let got = fields.stress[t];
        let w = solver.elements().area[t];
        err2 += w
            * (0..3)
                .map(|k| ((got[k] - exact[k]) / sigma).powi(2))
                .sum::<f64>();
        area += w;
        let d = dx.abs() + (dy - a).abs();
        if d < top_distance {
            top_distance = d;
            top = got[0] / sigma;
        }
    }
    ((err2 / area).sqrt(), top, nodes)
}

#[test]
fn kirsch_hole_concentrates_the_stress_threefold() {
    let (coarse, top_coarse, n_coarse) = kirsch_errors(8.0);
    let (fine, top_fine, n_fine) = kirsch_errors(4.0);
    eprintln!(
        "Kirsch: RMS error {coarse} ({n_coarse} nodes) -> {fine} ({n_fine} nodes); top {top_coarse} -> {top_fine}"
    );
    // P1 stresses converge at first order in the cell size; with the 96-gon's fixed corners
    // and the graded cells the measured rate is about 0.6 (0.073 → 0.049), so halving the
    // cells must cut the error by a fifth at least.
    assert!(fine < 0.8 * coarse, "errors {coarse} -> {fine}");
    // The element at the top of the hole sees 3σ∞ (Kirsch: 3 at the edge; the finite plate,
    // a/W = 0.04, raises it by under 1 %, the polygonal hole by a few per cent).
    assert!((top_fine - 3.0).abs() < 0.15, "{top_coarse} -> {top_fine}");
    assert!((top_coarse - 3.0).abs() < 0.15, "{top_coarse}");
}

#[test]
fn brazilian_disc_is_in_tension_across_the_loading_line() {
    // A free disc of diameter 200 m pressed by two opposite forces P at its top and bottom,
    // each spread over 4 m of boundary. At the centre the exact membrane stress is
    // σxx = 2P/(πD) (tension), σyy = −6P/(πD).
    let (d, p) = (200.0, 1e6);
    let c = [0.0, 0.0];
    let polygon = Polygon::new(ngon(c, 0.5 * d, 180), Vec::new()).expect("a disc");
    let options = MeshOptions {
        cell_size: 10.0,
        fine_cell_size: Some(1.0),
        refine_near: vec![
            RefinementZone::disc([0.0, 100.0], 6.0),
            RefinementZone::disc([0.0, -100.0], 6.0),
            RefinementZone::disc(c, 10.0),
        ],
        ..MeshOptions::default()
    };
    let (mesh, _) = Mesh::from_polygon(&polygon, &options).expect("a graded disc");
    let problem = Problem::new(mesh, Thickness::uniform(1.0), Material::default())
        .support(Support::Free)
        .load(Load::Point {
            at: [0.0, 100.5],
            force: [0.0, -p],
            width: 4.0,
        })
        .load(Load::Point {
            at: [0.0, -100.5],
            force: [0.0, p],
            width: 4.0,
        });
    let solver = solved(problem);
    // The loads balance: inertia relief adds nothing.
    let relief = post::inertia_relief(solver.discretisation(), solver.loads());
    assert!(relief.mass * relief.acceleration[0].hypot(relief.acceleration[1]) < 1e-9 * p);
    assert!(relief.polar_moment * relief.angular_acceleration.abs() < 1e-9 * p * d);
    let fields = post::element_fields(solver.discretisation(), solver.state());
    let mesh = solver.mesh();
    // Average over the elements within 3 m of the centre (the stress varies there by
    // O((3/100)²) of its value).
    let (mut sxx, mut syy, mut n) = (0.0, 0.0, 0.0);
    for (t, tri) in mesh.triangles().iter().enumerate() {
        let q = tri.map(|k| mesh.nodes()[k]);
        let x = [
            (q[0][0] + q[1][0] + q[2][0]) / 3.0,
            (q[0][1] + q[1][1] + q[2][1]) / 3.0,
        ];
        if x[0].hypot(x[1]) < 3.0 {
            sxx += fields.stress[t][0];
            syy += fields.stress[t][1];
            n += 1.0;
        }
    }
    let (sxx, syy) = (sxx / n, syy / n);
    let tension = 2.0 * p / (PI * d);
    // A few per cent: the 180-gon and the 4 m spread of each force perturb the exact
    // point-load solution by O(spread/D) ≈ 2 %.
    assert!(
        (sxx / tension - 1.0).abs() < 0.04,
        "σxx = {sxx} vs {tension}"
    );
    assert!(
        (syy / (-3.0 * tension) - 1.0).abs() < 0.04,
        "σyy = {syy} vs {}",
        -3.0 * tension
    );
}

/// The rectangle 300 × 100 m as a polygon turned by `angle` about the origin and shifted by
/// `shift`, a thin-ice line across it, pulled on its short ends: its critical load factor
/// and final phase field, by node.
fn turned_floe(angle_deg: f64, shift: [f64; 2]) -> (Option<f64>, Vec<f64>, Vec<[f64; 2]>) {
    let (s, c) = angle_deg.to_radians().sin_cos();
    let turn = |p: [f64; 2]| {
        [
            c * p[0] - s * p[1] + shift[0],
            s * p[0] + c * p[1] + shift[1],
        ]
    };
    let rotate = |v: [f64; 2]| [c * v[0] - s * v[1], s * v[0] + c * v[1]];
    // One mesh, built once in the floe's own frame and moved: the same triangles.
    let polygon = Polygon::new(
        vec![[0.0, 0.0], [300.0, 0.0], [300.0, 100.0], [0.0, 100.0]],
        Vec::new(),
    )
    .expect("a rectangle");
    let segment = floecrack::physics::thickness::Segment {
        a: [150.0, -10.0],
        b: [140.0, 110.0],
        height: 0.3,
    };
    let options = MeshOptions {
        cell_size: 20.0,
        fine_cell_size: Some(2.5),
        refine_near: vec![RefinementZone::segment(segment.a, segment.b, 12.0)],
        ..MeshOptions::default()
    };
    let (base, _) = Mesh::from_polygon(&polygon, &options).expect("a mesh");
    let nodes: Vec<[f64; 2]> = base.nodes().iter().map(|&p| turn(p)).collect();
    let patches: Vec<Patch> = base.patches().to_vec();
    let mesh = Mesh::new(nodes.clone(), base.triangles().to_vec(), patches).expect("moved");
    let mut field = floecrack::physics::thickness::ThicknessField::uniform(1.0);
    field.segments.push(floecrack::physics::thickness::Segment {
        a: turn(segment.a),
        b: turn(segment.b),
        height: segment.height,
    });
    let problem = Problem::new(mesh, Thickness::nodal_field(field), Material::default())
        .support(Support::Free)
        .load(Load::traction("edge-3", rotate([-1.0, 0.0])))
        .load(Load::traction("edge-1", rotate([1.0, 0.0])));
    let mut solver = Staggered::new(problem, SolverOptions::default()).expect("set-up");
    let n = nodes.len();
    let all: Vec<usize> = (0..n).collect();
    let probe = post::node_weights(n, &all, [0.0, 0.0]);
    let options = floecrack::protocols::RampOptions {
        start: 10e3,
        step: 10e3,
        max: 200e3,
        ..Default::default()
    };
    let ramp = floecrack::protocols::traction_ramp(&mut solver, &probe, &options, |_, _| {})
        .expect("the ramp");
    (ramp.critical_load, solver.phase_field().to_vec(), nodes)
}

#[test]
fn turned_and_shifted_floes_break_alike() {
    let (l0, s0, _) = turned_floe(0.0, [0.0, 0.0]);
    let (l1, s1, _) = turned_floe(30.0, [0.0, 0.0]);
    let (l2, s2, _) = turned_floe(0.0, [5e3, -2e3]);
    assert!(l0.is_some(), "the floe breaks");
    // Rotation and translation map the discrete problem onto itself (the same triangles,
    // rotated strains): the same load steps break, and the phase fields agree node by node
    // up to round-off, amplified by the iteration (tolerance 1e-6 on max |Δs|).
    assert_eq!(l0, l1);
    assert_eq!(l0, l2);
    // The fields at fracture are those of an early-stopped runaway, so compare loosely.
    let diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    assert!(diff(&s0, &s1) < 1e-3, "rotated: {}", diff(&s0, &s1));
    assert!(diff(&s0, &s2) < 1e-3, "shifted: {}", diff(&s0, &s2));
}

fn run_json(args: &[&str]) -> Value {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let out = dir.path().join("out");
    let mut all: Vec<&str> = vec!["run", "--quiet", "--fields", "none", "--out"];
    let out_s = out.to_str().expect("UTF-8");
    all.push(out_s);
    all.extend_from_slice(args);
    let r = floecrack(&all);
    assert!(
        r.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
        .expect("JSON")
}

#[test]
fn a_graded_delaunay_rectangle_agrees_with_the_paper_mesh() {
    // The paper's 1 km floe with a spanning 0.2 m line, as a polygon meshed with 5 m cells at
    // the line (and the loaded edge) and 20 m away: the structured 200 × 200 mesh breaks it at
    // 40 kN/m.
    let v = run_json(&[
        "--set",
        "mesh.kind=delaunay",
        "--set",
        "mesh.cell_size=20",
        "--set",
        "mesh.fine_cell_size=5",
        "--set",
        "thickness.kind=line",
    ]);
    let load = v["critical_load"].as_f64().expect("it breaks");
    assert!((load - 40e3).abs() <= 5e3, "critical load {load}");
    let nodes = v["mesh"]["nodes"].as_u64().expect("nodes");
    assert!(nodes < 40401 / 2, "{nodes} nodes");
    // The band is resolved: no resolution warning.
    let warnings = v["warnings"].as_array().expect("warnings");
    assert!(
        !warnings
            .iter()
            .any(|w| w.as_str().unwrap_or("").contains("thin-ice segment"))
    );
    assert!(v["mesh"]["smallest_angle"].as_f64().expect("angle") >= 20.0);
}

#[test]
fn the_coarse_structured_mesh_triggers_the_resolution_warning() {
    let mut c = floecrack::io::config::Config::default();
    c.thickness.kind = floecrack::io::config::ThicknessKind::Line;
    c.resolve();
    for (n, warns) in [(100, true), (200, false)] {
        c.mesh.nx = n;
        c.mesh.ny = n;
        let mesh = Mesh::rectangle(1000.0, 1000.0, n, n, floecrack::mesh::Diagonal::Right);
        let field = floecrack::study::experiment::thickness_field(&c);
        let w = floecrack::study::experiment::resolution_warnings(&mesh, &field, &c);
        assert_eq!(!w.is_empty(), warns, "{n} × {n}: {w:?}");
        if warns {
            assert!(w[0].contains("10 m"), "{}", w[0]);
        }
    }
}

#[test]
fn a_gmsh_floe_runs_like_the_same_mesh_given_in_code() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let file = format!("{dir}/examples/data/floe.msh");
    let set = format!("mesh.file={file:?}");
    let v = run_json(&[
        "--set",
        "mesh.kind=gmsh",
        "--set",
        &set,
        "--set",
        "loads=[{kind=\"displacement\",patch=\"south\",ux=0.0,uy=0.0},{kind=\"traction\",patch=\"north\",traction=[0.0,1.0]}]",
        "--set",
        "loading.start=20000",
        "--set",
        "loading.step=20000",
        "--set",
        "loading.max=600000",
    ]);
    let factor = v["critical_load_factor"]
        .as_f64()
        .expect("the Gmsh floe breaks");
    // The same mesh, built in code from the file's arrays, and the same conditions.
    let read = floecrack::io::input::read_msh(std::path::Path::new(&file)).expect("the file");
    let mesh = Mesh::new(
        read.nodes().to_vec(),
        read.triangles().to_vec(),
        read.patches().to_vec(),
    )
    .expect("the same mesh");
    let problem = Problem::new(mesh, Thickness::uniform(1.0), Material::default())
        .dirichlet(floecrack::problem::Dirichlet::patch(
            "south",
            floecrack::problem::Component::Both,
            0.0,
        ))
        .load(Load::traction("north", [0.0, 1.0]));
    let mut solver = Staggered::new(problem, SolverOptions::default()).expect("set-up");
    let n = solver.mesh().node_count();
    let probe = vec![0.0; 2 * n];
    let options = floecrack::protocols::RampOptions {
        start: 20e3,
        step: 20e3,
        max: 600e3,
        ..Default::default()
    };
    let ramp = floecrack::protocols::traction_ramp(&mut solver, &probe, &options, |_, _| {})
        .expect("the ramp");
    assert_eq!(ramp.critical_load, Some(factor));
    assert_eq!(v["mesh"]["nodes"].as_u64(), Some(n as u64));
}

#[test]
fn a_gridded_thickness_is_interpolated_bilinearly() {
    // h = 0.5 + 0.5·x/1000 on an 11 × 11 grid: bilinear interpolation is exact for it, the
    // nodal P1 interpolant too, so the floe's mean thickness is 0.75 m to round-off.
    let dir = tempfile::tempdir().expect("a temporary folder");
    let mut text = String::from("x,y,h\n");
    for j in 0..=10 {
        for i in 0..=10 {
            let (x, y) = (100.0 * i as f64, 100.0 * j as f64);
            text.push_str(&format!("{x},{y},{}\n", 0.5 + 0.5 * x / 1000.0));
        }
    }
    let file = dir.path().join("h.csv");
    std::fs::write(&file, text).expect("the grid file");
    let set = format!("thickness.file={:?}", file.display().to_string());
    let v = run_json(&[
        "--set",
        "mesh.nx=20",
        "--set",
        "mesh.ny=20",
        "--set",
        "thickness.kind=grid",
        "--set",
        &set,
        "--set",
        "loading.kind=tension",
    ]);
    let mean = v["thickness"]["mean"].as_f64().expect("a mean thickness");
    assert!((mean - 0.75).abs() < 1e-12, "{mean}");
    assert!((v["thickness"]["min"].as_f64().expect("a minimum") - 0.5).abs() < 1e-12);
}

#[test]
fn nodal_thickness_values_equal_the_same_values_on_a_grid() {
    // A valley of thin ice along x = 500 m, h = 1 − 0.5 exp(−((x − 500)/60)²), given at the
    // 21 × 21 nodes of the structured mesh twice: as a grid at exactly the nodes (bilinear
    // interpolation gives back each value there) and as nodal values in the mesh's node
    // order (row by row from the lower-left corner, x fastest). Both give the same nodal h,
    // so the same run to the last digit.
    let dir = tempfile::tempdir().expect("a temporary folder");
    let (mut grid, mut nodal) = (String::from("x,y,h\n"), String::from("# h, m\n"));
    for j in 0..=20 {
        for i in 0..=20 {
            let (x, y) = (1000.0 * i as f64 / 20.0, 1000.0 * j as f64 / 20.0);
            let h = 1.0 - 0.5 * (-((x - 500.0) / 60.0f64).powi(2)).exp();
            grid.push_str(&format!("{x:?},{y:?},{h:?}\n"));
            nodal.push_str(&format!("{h:?}\n"));
        }
    }
    std::fs::write(dir.path().join("grid.csv"), grid).expect("the grid file");
    std::fs::write(dir.path().join("nodal.csv"), nodal).expect("the nodal file");
    let run = |kind: &str, file: &str| {
        let kind = format!("thickness.kind={kind}");
        let file = format!(
            "thickness.file={:?}",
            dir.path().join(file).display().to_string()
        );
        let mut v = run_json(&[
            "--set",
            "mesh.nx=20",
            "--set",
            "mesh.ny=20",
            "--set",
            &kind,
            "--set",
            &file,
            "--set",
            "loading.step=5000",
        ]);
        // Timings differ from run to run.
        for key in ["seconds", "timings"] {
            v.as_object_mut().expect("a summary").remove(key);
        }
        for key in ["steps", "settle"] {
            for step in v[key].as_array_mut().into_iter().flatten() {
                step.as_object_mut().expect("a step").remove("seconds");
            }
        }
        v
    };
    let (gridded, nodal) = (run("grid", "grid.csv"), run("nodal", "nodal.csv"));
    assert_eq!(gridded, nodal);
    // The valley lowers the uniform floe's 75 kN/m on this mesh.
    let critical = nodal["critical_load"].as_f64().expect("it breaks");
    assert!(critical < 75e3, "{critical}");
}

#[test]
fn a_scaled_displacement_follows_the_load_factor() {
    use floecrack::problem::{Component, Dirichlet};
    let mesh =
        floecrack::mesh::Mesh::rectangle(100.0, 50.0, 10, 5, floecrack::mesh::Diagonal::Right);
    let problem = Problem::new(mesh, Thickness::uniform(1.0), Material::default())
        .dirichlet(Dirichlet::patch("right", Component::Both, 0.0))
        .dirichlet(Dirichlet::patch("left", Component::X, -1e-3).scaled())
        .dirichlet(Dirichlet::patch("bottom", Component::Y, 2e-3));
    let mut solver = Staggered::new(problem, SolverOptions::plain()).expect("set-up");
    // Factor 0 before any load: the scaled value starts at 0, the fixed one at its value.
    assert_eq!(solver.displacement()[2 * 55], 0.0);
    assert_eq!(solver.displacement()[3], 2e-3);
    solver.set_load_factor(3.0);
    solver.solve_displacement().expect("a solve");
    assert!((solver.displacement()[2 * 55] + 3e-3).abs() < 1e-18);
    assert_eq!(solver.displacement()[3], 2e-3);
}

/// The Brazilian disc of radius 100 m (a 96-gon, Delaunay cells of 10 m, 2.5 m within each
/// contact) pressed by two opposite forces of `factor` MN at its top and bottom, each spread
/// over `width` m of boundary, with the energy split `split` (`"none"`, or a split in
/// `mode`). The load factor is raised by bisection over 0.05 to 40 MN in 0.05 MN steps until
/// damage starts (min s < ½, the middle of the crack profile; each probe stops as soon as
/// an iterate has, and s falls monotonically from the held state towards its fixed point);
/// returns that force (MN) and the node of min s then, or `None` when s stays above ½ up to
/// 40 MN (or its iteration cycles there: at most 500 staggered iterations a probe).
fn disc_damage_onset(width: f64, split: &str, mode: &str) -> Option<(f64, [f64; 2])> {
    use floecrack::io::config::{Config, ConfigSource};
    use floecrack::study::experiment::Floe;
    let outline: Vec<String> = (0..96)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / 96.0;
            format!("[{}, {}]", 100.0 * t.cos(), 100.0 * t.sin())
        })
        .collect();
    let text = format!(
        "[floe]\nshape = \"polygon\"\noutline = [{}]\n\
         [mesh]\nkind = \"delaunay\"\ncell_size = 10.0\nfine_cell_size = 2.5\n\
         [boundary]\nsupport = \"free\"\n\
         [material]\nsplit = \"{split}\"\nsplit_mode = \"{mode}\"\n\
         [loading]\nkind = \"traction-ramp\"\nstart = 0.05\nstep = 0.05\nmax = 40.0\nsearch = \"bisect\"\n\
         [solver]\ntolerance = 1e-5\nmax_iterations = 500\n\
         [fracture]\nmin_phase = 0.5\nmin_displacement = 1e-12\n\
         [[loads]]\nkind = \"force\"\nat = [0.0, 100.0]\nforce = [0.0, -1e6]\nwidth = {width}\n\
         [[loads]]\nkind = \"force\"\nat = [0.0, -100.0]\nforce = [0.0, 1e6]\nwidth = {width}\n",
        outline.join(", ")
    );
    let config = Config::from_source(&ConfigSource {
        file: Some(("disc.toml".to_string(), text)),
        overrides: Vec::new(),
    })
    .expect("a valid disc");
    let mut floe = Floe::new(&config).expect("the disc sets up");
    let mut onsets: Vec<(f64, [f64; 2])> = Vec::new();
    let report = floe
        .run(|record, solver| {
            if record.fractured {
                let s = solver.phase_field();
                let k = (0..s.len())
                    .min_by(|&a, &b| s[a].total_cmp(&s[b]))
                    .expect("nodes");
                onsets.push((record.load.expect("a ramp load"), solver.mesh().nodes()[k]));
            }
        })
        .expect("the run");
    let critical = report.critical_load_factor?;
    onsets.into_iter().find(|(l, _)| *l == critical)
}

#[test]
#[ignore = "the Brazilian disc with and without the split, ten runs: about 4 minutes"]
fn brazilian_disc_damage_starts_where_the_split_says() {
    // Narrow contacts (two fine cells, 5 m): the contact zone is crushed first, at a force
    // that rises as less of the contact's compression is degraded: none < volumetric–
    // deviatoric < spectral. Wide contacts (a quarter of the radius, 25 m): the paper's model
    // still damages at the contacts first (its Ψ counts compression), the spectral split
    // first inside the disc on the loading diameter, where σxx = 2P/(πD) is tensile, in a
    // band along it. "At the contact" is within 6 m of the boundary (the first nodes inside,
    // s = 1 being held on the boundary, at 2.5 m cells); "on the diameter" within 10 m of
    // x = 0 (one coarse cell).
    let variants = [
        ("none", "full"),
        ("volumetric-deviatoric", "full"),
        ("volumetric-deviatoric", "hybrid"),
        ("spectral", "full"),
        ("spectral", "hybrid"),
    ];
    for width in [5.0, 25.0] {
        let mut onset = Vec::new();
        for (split, mode) in variants {
            let found = disc_damage_onset(width, split, mode);
            match found {
                Some((force, at)) => {
                    let depth = 100.0 - at[0].hypot(at[1]);
                    eprintln!(
                        "width {width} m, {split} {mode}: damage starts at {force:.2} MN, min s at ({:.1}, {:.1}) m, {depth:.1} m inside",
                        at[0], at[1]
                    );
                }
                None => eprintln!("width {width} m, {split} {mode}: no damage up to 40 MN"),
            }
            onset.push(found);
        }
        let depth = |k: usize| onset[k].map(|(_, at)| 100.0 - at[0].hypot(at[1]));
        let force = |k: usize| onset[k].map(|(f, _)| f);
        if width == 5.0 {
            for (k, variant) in variants.iter().enumerate().take(4) {
                assert!(depth(k).expect("damage") < 6.0, "{variant:?}");
            }
            assert!(force(0) < force(1) && force(0) < force(2), "{onset:?}");
            assert!(force(1) < force(3) && force(2) < force(3), "{onset:?}");
        } else {
            assert!(depth(0).expect("damage") < 6.0, "{onset:?}");
            let (_, at) = onset[3].expect("the spectral split damages the disc");
            assert!(
                100.0 - at[0].hypot(at[1]) > 6.0 && at[0].abs() < 10.0,
                "{at:?}"
            );
        }
    }
}
