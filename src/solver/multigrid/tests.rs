//! The hierarchy against the coarse meshes' own matrices, and the preconditioner's iteration
//! counts on intact and cracked floes of growing size.

use super::cycle::{Multigrid, galerkin_values};
use super::pattern::{full_pattern, galerkin_pattern};
use super::transfer::prolongation;
use super::*;
use crate::fem::dofs::DofMap;
use crate::fem::dofs::ElementScatter;
use crate::fem::{Elements, elasticity_dofs, kernels};
use crate::linalg::SpdSystem;
use crate::linalg::{CgWorkspace, Preconditioner, conjugate_gradient};
use crate::mesh::{Diagonal, Mesh};
use crate::physics::material::Material;
use crate::physics::thickness::Thickness;
use std::sync::Arc;

/// The 1 km floe of the paper on n × n squares.
fn floe(n: usize, diagonal: Diagonal) -> Mesh {
    Mesh::rectangle(1000.0, 1000.0, n, n, diagonal)
}

/// The elasticity system of `mesh` with unit thickness, the default ice, the nodal
/// phase field `s` and the dofs `fixed` held at 0, and the right-hand side of a
/// traction (−1, 0.3) kN/m on the left side.
fn elasticity(mesh: &Mesh, fixed: &[usize], s: &[f64]) -> (DofMap, SpdSystem, Vec<f64>) {
    let dofs = DofMap::new(2 * mesh.node_count(), fixed.iter().copied());
    let local = mesh.triangles().iter().map(elasticity_dofs).collect();
    let (mut system, scatter) =
        ElementScatter::<6, 21>::new("test", &dofs, local).expect("pattern");
    let elements = Elements::new(mesh, &Thickness::uniform(1.0));
    let material = Material::default();
    let zero = vec![0.0; 2 * mesh.node_count()];
    let mut lifted = vec![0.0; dofs.unknowns()];
    for (t, nodes) in mesh.triangles().iter().enumerate() {
        let k = kernels::elasticity_matrix(&elements, t, nodes.map(|n| s[n]), &material);
        scatter.add(t, &k, &dofs, &zero, system.values_mut(), &mut lifted);
    }
    let mut loads = vec![0.0; 2 * mesh.node_count()];
    let left = mesh.patch_nodes("left").expect("left side");
    let share = mesh.patch_length("left") / (left.len() - 1) as f64;
    for n in left {
        loads[2 * n] = -1e3 * share;
        loads[2 * n + 1] = 0.3e3 * share;
    }
    let mut rhs = vec![0.0; dofs.unknowns()];
    dofs.gather(&loads, &mut rhs);
    (dofs, system, rhs)
}

/// Both components of every node of the right side: the paper's clamped edge.
fn clamped_right(mesh: &Mesh) -> Vec<usize> {
    let nodes = mesh.patch_nodes("right").expect("right side");
    nodes.iter().flat_map(|&n| [2 * n, 2 * n + 1]).collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Solves the system by the direct factorisation and by multigrid-preconditioned CG from
/// zero until the predicted correction is 1e-12 of max|u|; returns the CG iterations,
/// the largest difference of the two solutions relative to max|u|, and the relative
/// residual ‖b − A x‖₂/‖b‖₂ of the CG solution.
fn solve_both(mesh: &Mesh, fixed: &[usize], s: &[f64]) -> (usize, f64, f64) {
    let (dofs, mut system, rhs) = elasticity(mesh, fixed, s);
    let hierarchy = Arc::new(Hierarchy::new(mesh, &dofs, &system).expect("hierarchy"));
    let mut mg = Multigrid::new(hierarchy);
    mg.update(&system, s, Material::default().residual_stiffness)
        .expect("numeric setup");
    system.factorize().expect("SPD");
    let mut direct = rhs.clone();
    system.solve_in_place(&mut direct);
    let scale = max_abs(&direct);
    let mut x = vec![0.0; rhs.len()];
    let mut work = CgWorkspace::new(rhs.len());
    let outcome = conjugate_gradient(
        &mut system,
        &rhs,
        &mut x,
        Preconditioner::Operator(&mut mg),
        1e-12 * scale,
        500,
        &mut work,
    );
    assert!(outcome.converged, "{outcome:?}");
    let difference = x
        .iter()
        .zip(&direct)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let mut ax = vec![0.0; rhs.len()];
    system.multiply(&x, &mut ax);
    let norm = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
    let r: Vec<f64> = rhs.iter().zip(&ax).map(|(b, a)| b - a).collect();
    (
        outcome.iterations,
        difference / scale,
        norm(&r) / norm(&rhs),
    )
}

#[test]
fn the_grid_of_a_structured_mesh_is_recognised() {
    for diagonal in [Diagonal::Right, Diagonal::Left] {
        let mesh = Mesh::rectangle(30.0, 20.0, 6, 4, diagonal);
        let grid = StructuredGrid::of(&mesh).expect("a structured mesh");
        assert_eq!((grid.nx, grid.ny, grid.diagonal), (6, 4, diagonal));
        assert!(grid.coarsens());
    }
    assert!(
        !StructuredGrid::of(&Mesh::rectangle(3.0, 2.0, 3, 2, Diagonal::Left))
            .expect("structured")
            .coarsens()
    );
    // The same nodes with the triangles of the other diagonal swapped in one square.
    let mesh = floe(4, Diagonal::Right);
    let mut triangles = mesh.triangles().to_vec();
    triangles[0] = [0, 1, 5];
    triangles[1] = [1, 6, 5];
    let other = Mesh::new(mesh.nodes().to_vec(), triangles, Vec::new()).expect("valid");
    assert_eq!(StructuredGrid::of(&other), None);
}

#[test]
fn prolongation_reproduces_affine_fields() {
    // P1 interpolation is exact for affine fields, and the coarse space nests in the
    // fine one: the prolonged field is the affine field at every fine node, to
    // round-off of its size (~1e3).
    for diagonal in [Diagonal::Right, Diagonal::Left] {
        let fine = Mesh::rectangle(300.0, 200.0, 6, 4, diagonal);
        let coarse = Mesh::rectangle(300.0, 200.0, 3, 2, diagonal);
        let grid = StructuredGrid::of(&fine).expect("structured");
        let free: Vec<usize> = (0..2 * fine.node_count()).collect();
        let (transfer, coarse_free) = prolongation(&grid, &free);
        assert_eq!(coarse_free.len(), 2 * coarse.node_count());
        let field = |x: [f64; 2]| [1.0 + 2.0 * x[0] - 3.0 * x[1], -4.0 + 0.5 * x[0] + x[1]];
        let uc: Vec<f64> = coarse.nodes().iter().flat_map(|&x| field(x)).collect();
        for (k, (cols, weights)) in transfer.rows.iter().enumerate() {
            let value = weights[0] * uc[cols[0] as usize] + weights[1] * uc[cols[1] as usize];
            let exact = field(fine.nodes()[k / 2])[k % 2];
            assert!((value - exact).abs() < 1e-12 * 1e3, "{diagonal:?} dof {k}");
        }
    }
}

#[test]
fn galerkin_products_are_the_coarse_mesh_matrices() {
    // For a constant s the fine space holds the coarse one, so Pᵀ A P is the coarse
    // mesh's own stiffness matrix; entries are sums of a few dozen terms of size ~1e9
    // (E h), so they agree to ~1e-14 of the largest.
    for diagonal in [Diagonal::Right, Diagonal::Left] {
        let fine = floe(8, diagonal);
        let coarse = floe(4, diagonal);
        let s = 0.7;
        let (dofs, system, _) = elasticity(&fine, &[], &vec![s; fine.node_count()]);
        let (_, direct, _) = elasticity(&coarse, &[], &vec![s; coarse.node_count()]);
        let (col_ptr, row_idx) = system.lower_pattern();
        let (pattern, positions) = full_pattern(col_ptr, row_idx);
        let mut values = vec![0.0; pattern.col.len()];
        for (&v, &[a, b]) in system.values().iter().zip(&positions) {
            values[a as usize] = v;
            values[b as usize] = v;
        }
        let grid = StructuredGrid::of(&fine).expect("structured");
        let (transfer, _) = prolongation(&grid, dofs.free_dofs());
        let product = galerkin_pattern(&pattern, &transfer);
        let mut product_values = vec![0.0; product.col.len()];
        let mut position = vec![0; product.rows()];
        let geometric: Vec<[f64; 2]> = transfer.rows.iter().map(|r| r.1).collect();
        galerkin_values(
            &pattern,
            &values,
            &transfer,
            &geometric,
            &transfer.transpose_weight,
            &product,
            &mut product_values,
            &mut position,
        );
        // The operator-dependent weights of a constant s are exactly the P1 ones (both
        // sides of every midpoint see the same mean coefficient).
        let fixed = clamped_right(&fine);
        let (dofs, held, _) = elasticity(&fine, &fixed, &vec![s; fine.node_count()]);
        let mut mg = Multigrid::new(Arc::new(
            Hierarchy::new(&fine, &dofs, &held).expect("hierarchy"),
        ));
        mg.update(&held, &vec![s; fine.node_count()], 1e-6)
            .expect("numeric setup");
        for (w, t) in mg.row_weights.iter().zip(&mg.hierarchy.transfers) {
            assert!(w.iter().zip(&t.rows).all(|(a, b)| *a == b.1));
        }
        let largest = max_abs(direct.values());
        let mut compared = 0;
        for r in 0..product.rows() {
            for k in product.row(r) {
                let c = product.col[k] as usize;
                let expected = direct.position(r, c).map_or(0.0, |p| direct.values()[p]);
                assert!(
                    (product_values[k] - expected).abs() < 1e-13 * largest,
                    "{diagonal:?} ({r}, {c}): {} against {expected}",
                    product_values[k]
                );
                compared += 1;
            }
        }
        // Every stored coarse entry has its place in the product's pattern.
        assert!(compared >= 2 * direct.nnz() - direct.size());
    }
}

#[test]
fn intact_floe_iterations_do_not_grow_with_the_mesh() {
    // A V-cycle's contraction factor on a nested hierarchy is bounded independently of
    // h (standard multigrid theory), so CG needs about as many iterations on every
    // mesh; measured 14, 17, 17, 18 for 32² to 256².
    let mut counts = Vec::new();
    for n in [32, 64, 128, 256] {
        let mesh = floe(n, Diagonal::Right);
        let s = vec![1.0; mesh.node_count()];
        let (iterations, difference, residual) = solve_both(&mesh, &clamped_right(&mesh), &s);
        // The stopping test bounds the error near 1e-12 of max|u| (the preconditioned
        // operator is well conditioned; measured 0.5e-12 to 1.5e-12), and the direct
        // solve's own round-off is below that. The relative residual (measured 4e-11 to
        // 2.4e-10) carries the high-frequency part of that error times ‖A‖, and sits
        // near the floor that the loads on one side only, small against the internal
        // forces, leave.
        assert!(difference < 1e-10, "{n}²: difference {difference}");
        assert!(residual < 1e-9, "{n}²: residual {residual}");
        counts.push(iterations);
    }
    let (lo, hi) = (counts.iter().min().unwrap(), counts.iter().max().unwrap());
    assert!(hi <= &(lo + 5), "{counts:?}");
}

#[test]
fn cracked_floe_converges_in_a_bounded_number_of_iterations() {
    // s = 0 on a band of nodes two wide (so that the elements between them carry only
    // η = 1e-6: a crack), across 7/8 of the floe: a vertical band on columns n/2 + 1
    // and n/2 + 2 (one off every coarse grid line), and a diagonal band against the
    // mesh's diagonal. The piece left of the crack hangs on a thin ligament and the
    // crack's faces are free. With P1 weights (continuous across the crack) the coarse
    // spaces miss the opening modes and CG needed 33 and 22 iterations; the weights
    // that follow the degradation let coarse functions jump across the band.
    let n = 64;
    let mesh = floe(n, Diagonal::Right);
    let band = |inside: &dyn Fn(usize, usize) -> bool| -> Vec<f64> {
        (0..mesh.node_count())
            .map(|p| {
                let (i, j) = (p % (n + 1), p / (n + 1));
                if inside(i, j) && j >= n / 8 { 0.0 } else { 1.0 }
            })
            .collect()
    };
    let vertical = band(&|i, _| i == n / 2 + 1 || i == n / 2 + 2);
    let diagonal = band(&|i, j| i + j == n || i + j == n + 1);
    for (name, s) in [("vertical", vertical), ("diagonal", diagonal)] {
        let (iterations, difference, residual) = solve_both(&mesh, &clamped_right(&mesh), &s);
        // Measured: 19 iterations for both, differences of 1.2e-11 and 1.2e-12 of
        // max|u|, relative residuals of 3.7e-9 and 1.3e-10 (the crack's weak modes carry
        // error at a residual η times smaller). Bounds: twice the iterations, and the
        // measured figures times 100 (the direct solve's round-off grows with the
        // conditioning too).
        assert!(difference < 2e-9, "{name}: difference {difference}");
        assert!(residual < 5e-7, "{name}: residual {residual}");
        assert!(iterations <= 38, "{name}: {iterations} iterations");
    }
}
