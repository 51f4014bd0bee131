//! The library as a toolkit: a problem the configuration cannot express, built in code (an
//! L-shaped floe meshed by hand, with patches of its own), solved, and checked against the
//! laws that hold whatever the mesh: global equilibrium of forces and moments, and
//! independence of the triangles' orientation.

use floecrack::mesh::{Mesh, MeshError, Patch};
use floecrack::physics::material::Material;
use floecrack::physics::thickness::Thickness;
use floecrack::post;
use floecrack::problem::{Component, Dirichlet, Load, Problem, Traction};
use floecrack::solver::{SolverOptions, Staggered};
use std::sync::Arc;

/// An L-shaped floe: [0, 40] × [0, 20] with [0, 20] × [20, 40] on top, 2 m squares each split
/// into two triangles, counter-clockwise unless `clockwise`. Patches: `base` (y = 0),
/// `arm-end` (x = 40) and `arm-top` (y = 40, the top of the upright part).
fn l_shaped(clockwise: bool) -> Mesh {
    let h = 2.0;
    let n = 20;
    let inside_square = |i: usize, j: usize| j < 10 || i < 10;
    let inside_node = |i: usize, j: usize| j <= 10 || i <= 10;
    // Number the nodes of the L row by row.
    let mut index = vec![None; (n + 1) * (n + 1)];
    let mut nodes = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            if inside_node(i, j) {
                index[j * (n + 1) + i] = Some(nodes.len());
                nodes.push([i as f64 * h, j as f64 * h]);
            }
        }
    }
    let id = |i: usize, j: usize| index[j * (n + 1) + i].expect("a node of the L");
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            if inside_square(i, j) {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                if clockwise {
                    triangles.push([a, c, b]);
                    triangles.push([a, d, c]);
                } else {
                    triangles.push([a, b, c]);
                    triangles.push([a, c, d]);
                }
            }
        }
    }
    let patches = vec![
        Patch::new("base", (0..n).map(|i| [id(i, 0), id(i + 1, 0)]).collect()),
        Patch::new(
            "arm-end",
            (0..10).map(|j| [id(n, j), id(n, j + 1)]).collect(),
        ),
        Patch::new(
            "arm-top",
            (0..10).map(|i| [id(i + 1, n), id(i, n)]).collect(),
        ),
    ];
    Mesh::new(nodes, triangles, patches).expect("a valid L-shaped mesh")
}

fn l_problem(clockwise: bool) -> Problem {
    let mesh = l_shaped(clockwise);
    let corner = mesh
        .nodes()
        .iter()
        .position(|x| x[0] == 20.0 && x[1] == 20.0)
        .expect("the inner corner");
    let h: Vec<f64> = mesh
        .nodes()
        .iter()
        .map(|x| 0.5 + 0.01 * x[0] + 0.005 * x[1])
        .collect();
    Problem::new(mesh, Thickness::Nodal(h), Material::default())
        .dirichlet(Dirichlet::patch("base", Component::Both, 0.0))
        .load(Load::traction("arm-end", [2e4, -5e3]))
        .load(Load::Traction {
            patch: "arm-top".into(),
            traction: Traction::Function(Arc::new(|x| [1e3 * x[0], 3e4])),
        })
        .load(Load::Nodal {
            node: corner,
            force: [-1e5, 0.0],
        })
}

fn solved(problem: Problem) -> Staggered {
    let mut solver = Staggered::new(problem, SolverOptions::plain()).expect("set-up");
    solver.set_load_factor(1.0);
    solver.solve_displacement().expect("elasticity solve");
    solver
}

#[test]
fn the_clamped_patch_balances_the_applied_loads() {
    let solver = solved(l_problem(false));
    let d = solver.discretisation();
    let mesh = solver.mesh();
    let loads = solver.loads();
    let base = mesh.patch_nodes("base").expect("the base patch");
    let n = mesh.node_count();
    // Rigid motions: the two translations and the rotation about the origin, as dof
    // weights; K annihilates them, so Σ w·(Ku − f) over all dofs is −Σ w·f, and the free
    // dofs carry no residual: the reaction on the base balances the loads.
    let all: Vec<usize> = (0..n).collect();
    let rotation = |nodes: &[usize]| {
        let mut w = vec![0.0; 2 * n];
        for &k in nodes {
            let x = mesh.nodes()[k];
            w[2 * k] = -x[1];
            w[2 * k + 1] = x[0];
        }
        w
    };
    for (name, on_base, everywhere) in [
        (
            "force x",
            post::node_weights(n, &base, [1.0, 0.0]),
            post::node_weights(n, &all, [1.0, 0.0]),
        ),
        (
            "force y",
            post::node_weights(n, &base, [0.0, 1.0]),
            post::node_weights(n, &all, [0.0, 1.0]),
        ),
        ("moment", rotation(&base), rotation(&all)),
    ] {
        let reaction = post::reaction(d, solver.state(), loads, &on_base);
        let applied: f64 = everywhere.iter().zip(loads).map(|(w, f)| w * f).sum();
        assert!(applied.abs() > 1e4, "{name}: the load must not vanish");
        // A direct Cholesky solve leaves a residual of round-off times the condition
        // number (~1e5 for this mesh and thickness), far below 1e-8 of the load.
        assert!(
            (reaction + applied).abs() <= 1e-8 * applied.abs(),
            "{name}: reaction {reaction} vs applied {applied}"
        );
        // At the free dofs the elastic force equals the load (equilibrium).
        let free: Vec<usize> = (0..n).filter(|k| !base.contains(k)).collect();
        let w = post::node_weights(n, &free, [1.0, 1.0]);
        let residual = post::reaction(d, solver.state(), loads, &w);
        assert!(residual.abs() <= 1e-8 * applied.abs(), "{name}: {residual}");
    }
}

#[test]
fn a_clockwise_mesh_is_turned_and_gives_the_same_solution() {
    let ccw = solved(l_problem(false));
    let cw = solved(l_problem(true));
    assert_eq!(ccw.mesh().reoriented(), 0);
    assert_eq!(cw.mesh().reoriented(), cw.mesh().triangles().len());
    let umax = ccw
        .displacement()
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(umax > 0.0);
    // Turning a triangle permutes its local dofs: the same global matrix up to summation
    // order, so the solutions agree to round-off.
    for (a, b) in ccw.displacement().iter().zip(cw.displacement()) {
        assert!((a - b).abs() <= 1e-10 * umax);
    }
    // Areas, and so the thickness masses, are positive.
    assert!(cw.elements().area.iter().all(|&a| a > 0.0));
}

#[test]
fn bad_meshes_are_refused_through_the_public_api() {
    let nodes = vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [2.0, 0.0]];
    assert!(matches!(
        Mesh::new(nodes.clone(), vec![[0, 1, 4]], vec![]),
        Err(MeshError::IndexOutOfRange { node: 4, .. })
    ));
    assert!(matches!(
        Mesh::new(nodes.clone(), vec![[0, 1, 3]], vec![]),
        Err(MeshError::Degenerate { triangle: 0, .. })
    ));
    assert!(matches!(
        Mesh::new(nodes.clone(), vec![[0, 1, 2]], vec![]),
        Err(MeshError::UnusedNode(3))
    ));
    let err = Mesh::new(
        nodes[..3].to_vec(),
        vec![[0, 1, 2]],
        vec![Patch::new("x", vec![[1, 1]])],
    )
    .expect_err("an edge that is not in the mesh");
    assert!(err.to_string().contains("patch `x`"), "{err}");
}
