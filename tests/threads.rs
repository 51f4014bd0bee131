//! A floe's factorisations and triangular solves on two threads (`--threads 2`) give the
//! numbers of the one-thread run (docs/performance.md, "Both cores for one floe"): the same
//! counts and verdicts, and states within 1e-12 relative where faer's parallel kernels add
//! the same products in another order (on these small meshes they do not: the states were
//! equal bit for bit when this was written, which the tests print but do not require).

use floecrack::io::config::{Config, ConfigSource};
use floecrack::linalg::SpdSystem;
use floecrack::study::experiment::{Floe, RunReport};
use floecrack::study::resources::with_threads;

/// The largest difference between two vectors relative to the largest entry of the first.
fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = a
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// The bound of docs/performance.md: the parallel kernels may add the same products in
/// another order, each sum then moving by a few ulps, which the factorisation's backward
/// stability keeps at this order in systems of condition number up to about 1e4 (the
/// grid's is about 1e5·h², the run's states are fixed points of well-posed load steps).
const TOLERANCE: f64 = 1e-12;

/// The P1 stiffness plus mass matrix of an n × n grid of squares cut into triangles, as the
/// phase-field system has it (its unknowns the grid's nodes), with the right-hand side 1.
fn grid_system(n: usize) -> (SpdSystem, Vec<f64>) {
    let node = |i: usize, j: usize| Some(j * (n + 1) + i);
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            triangles.push([node(i, j), node(i + 1, j), node(i + 1, j + 1)]);
            triangles.push([node(i, j), node(i + 1, j + 1), node(i, j + 1)]);
        }
    }
    let unknowns = (n + 1) * (n + 1);
    let mut system =
        SpdSystem::from_elements("grid", unknowns, triangles.iter().map(|t| &t[..])).unwrap();
    // A right-angled P1 triangle's stiffness is 1 at its right angle's corner (the second
    // node of the lower triangle, the third of the upper), ½ at the other two, −½ between
    // the corner and each of them and 0 between those two; its mass is h²/24 times 2 on
    // the diagonal and 1 off it.
    let h2 = 1.0 / (n * n) as f64;
    for (t, nodes) in triangles.iter().enumerate() {
        let corner = if t % 2 == 0 { 1 } else { 2 };
        for a in 0..3 {
            for b in 0..3 {
                let (p, q) = (nodes[a].unwrap(), nodes[b].unwrap());
                if p < q {
                    continue;
                }
                let stiffness = match (a == corner, b == corner, a == b) {
                    (true, true, _) => 1.0,
                    (_, _, true) => 0.5,
                    (true, false, _) | (false, true, _) => -0.5,
                    _ => 0.0,
                };
                let mass = h2 / 24.0 * if a == b { 2.0 } else { 1.0 };
                let k = system.position(p, q).unwrap();
                system.values_mut()[k] += stiffness + mass;
            }
        }
    }
    (system, vec![1.0; unknowns])
}

/// Factorises and solves the system of a 300 × 300 grid (90 601 unknowns, as many as the
/// paper's elasticity system: faer's parallel kernels split its larger supernodes) with
/// `threads` threads.
fn grid_solution(threads: usize) -> Vec<f64> {
    let (mut system, mut x) = grid_system(300);
    system.set_threads(threads);
    with_threads(threads, || {
        system.factorize().unwrap();
        system.solve_in_place(&mut x);
        // The lagged-factor path: a second factorisation into the same buffers.
        system.factorize().unwrap();
        system.solve_in_place(&mut x);
    })
    .unwrap();
    x
}

#[test]
fn two_threads_factorise_and_solve_as_one() {
    let one = grid_solution(1);
    let two = grid_solution(2);
    let difference = relative_difference(&one, &two);
    assert!(
        difference <= TOLERANCE,
        "relative difference {difference:e}"
    );
    eprintln!(
        "grid: bit for bit {}, relative difference {difference:e}",
        one == two
    );
}

/// The paper's floe on 60 × 60 cells with the fast ramp, its crack not settled.
fn floe() -> Config {
    let overrides = [
        "fracture.settle=false",
        "mesh.nx=60",
        "mesh.ny=60",
        "loading.search=adaptive",
        "loading.tolerance=1e-4",
        "loading.rate_aware=true",
    ];
    Config::from_source(&ConfigSource {
        file: None,
        overrides: overrides.iter().map(|s| s.to_string()).collect(),
    })
    .expect("valid test configuration")
}

fn run(threads: usize) -> (RunReport, Vec<f64>, Vec<f64>) {
    let mut floe = Floe::new(&floe()).expect("set-up");
    floe.set_threads(threads);
    let report = with_threads(threads, || floe.run(|_, _| {}))
        .expect("a pool")
        .expect("run");
    let state = floe.solver().state();
    (report, state.u.clone(), state.s.clone())
}

#[test]
fn a_two_thread_run_is_the_one_thread_run() {
    let (one, u1, s1) = run(1);
    let (two, u2, s2) = run(2);
    assert_eq!(one.critical_load, two.critical_load);
    assert_eq!(one.fractured, two.fractured);
    let iterations = |r: &RunReport| r.steps.iter().map(|s| s.iterations).collect::<Vec<_>>();
    assert_eq!(iterations(&one), iterations(&two));
    assert_eq!(one.fragments.count, two.fragments.count);
    for (name, a, b) in [("u", &u1, &u2), ("s", &s1, &s2)] {
        let difference = relative_difference(a, b);
        assert!(
            difference <= TOLERANCE,
            "{name}: relative difference {difference:e}"
        );
        eprintln!(
            "{name}: bit for bit {}, relative difference {difference:e}",
            a == b
        );
    }
}
