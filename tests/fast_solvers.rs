//! The fast paths (iterative linear solvers, Anderson acceleration, the bisection search)
//! must reach the same states and the same critical loads as the paper's plain method:
//! direct solves, plain staggered iteration, the full ramp.

use floecrack::config::{
    Acceleration, Config, ConfigSource, ElasticitySolver, LoadingKind, PhaseSolver, Search,
};
use floecrack::experiment::{Floe, RunReport, paper_problem};
use floecrack::protocols::{self, RampOptions};
use floecrack::solver::{SolverOptions, Staggered};

/// A 200 m floe on 40 × 40 cells of 5 m (the paper's resolution), with `overrides`.
fn small_floe(overrides: &[&str]) -> Config {
    let mut all = vec![
        "floe.width=200",
        "floe.height=200",
        "mesh.nx=40",
        "mesh.ny=40",
        "thickness.length_range=[100, 300]",
    ];
    all.extend_from_slice(overrides);
    Config::from_source(&ConfigSource {
        file: None,
        overrides: all.iter().map(|s| s.to_string()).collect(),
    })
    .expect("valid test configuration")
}

fn plain(mut c: Config) -> Config {
    c.solver.elasticity_solver = ElasticitySolver::Direct;
    c.solver.phase_solver = PhaseSolver::Direct;
    c.solver.acceleration = Acceleration::None;
    c.loading.search = Search::Ramp;
    c
}

fn fast(mut c: Config, search: Search) -> Config {
    c.solver.elasticity_solver = ElasticitySolver::Reuse;
    c.solver.phase_solver = PhaseSolver::Cg;
    c.solver.acceleration = Acceleration::Anderson;
    c.loading.search = search;
    c
}

fn run(c: &Config) -> (RunReport, Vec<f64>, Vec<f64>) {
    let mut floe = Floe::new(c).expect("set-up");
    let report = floe.run(|_, _| {}).expect("run");
    (
        report,
        floe.solver().phase_field().to_vec(),
        floe.solver().displacement().to_vec(),
    )
}

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The floes of these tests: uniform, one thin vertical line, and three random networks.
const FLOES: [&[&str]; 5] = [
    &[],
    &["thickness.kind=line", "thickness.height=0.2"],
    &["thickness.kind=dfn", "thickness.seed=1"],
    &["thickness.kind=dfn", "thickness.seed=2"],
    &["thickness.kind=dfn", "thickness.seed=3"],
];

#[test]
fn converged_fields_agree_with_the_plain_method() {
    // Displacement loading (one step) run to ϵ = 1e-10, and tractions held at 0.7–0.8 of the
    // floes' critical loads (75 and 35 kN/m, from the plain ramp). Near a fixed point with
    // contraction factor ρ both runs stop within ϵ/(1 − ρ) of it; ρ ≤ 0.99 here, so they
    // agree to ~1e-8: 1e-7 is tight.
    let cases: [&[&str]; 5] = [
        &[
            "loading.start=60000",
            "loading.max=60000",
            "solver.tolerance=1e-10",
        ],
        &[
            "loading.kind=tension",
            "loading.displacement=1e-3",
            "solver.tolerance=1e-10",
        ],
        &[
            "loading.kind=tension",
            "loading.displacement=1e-3",
            "solver.tolerance=1e-10",
            "thickness.kind=dfn",
            "thickness.seed=2",
        ],
        &[
            "loading.kind=shear",
            "loading.displacement=1e-2",
            "solver.tolerance=1e-10",
            "thickness.kind=line",
        ],
        &[
            "loading.start=25000",
            "loading.max=25000",
            "solver.tolerance=1e-10",
            "thickness.kind=dfn",
            "thickness.seed=1",
        ],
    ];
    for case in cases {
        let c = small_floe(case);
        let traction = c.loading.kind == LoadingKind::TractionRamp;
        let (reference, s_ref, u_ref) = run(&plain(c.clone()));
        let (report, s, u) = run(&fast(c, Search::Ramp));
        assert_eq!(reference.fractured, report.fractured, "{case:?}");
        if traction {
            // A broken floe under traction has no equilibrium to compare.
            assert!(
                !reference.fractured,
                "{case:?}: choose a load below the critical one"
            );
        }
        let umax = u_ref.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(
            max_difference(&s, &s_ref) < 1e-7,
            "{case:?}: s differs by {}",
            max_difference(&s, &s_ref)
        );
        assert!(
            max_difference(&u, &u_ref) < 1e-6 * umax,
            "{case:?}: u differs"
        );
        assert!(
            report.steps[0].iterations <= reference.steps[0].iterations,
            "{case:?}: acceleration took more iterations ({} vs {})",
            report.steps[0].iterations,
            reference.steps[0].iterations
        );
    }
}

#[test]
fn critical_loads_agree_with_the_plain_ramp() {
    for floe in FLOES {
        let c = small_floe(floe);
        let (reference, _, _) = run(&plain(c.clone()));
        assert!(
            reference.critical_load.is_some(),
            "{floe:?}: did not break below the max"
        );
        for search in [Search::Ramp, Search::Bisect] {
            let (report, _, _) = run(&fast(c.clone(), search));
            assert_eq!(
                report.critical_load, reference.critical_load,
                "{floe:?} {search:?}"
            );
            assert_eq!(report.fractured, reference.fractured);
        }
    }
}

#[test]
fn cracking_random_floes_under_tension_reach_the_same_cracks() {
    // The case where plain iteration is slowest and the energy has several stationary
    // states: cracks run through the floes. Extrapolating from the first iteration on
    // reached a different crack on seed 3 (reaction 3e-4 lower); the accelerated iteration
    // must follow the plain one to the same state on all eight. ϵ = 1e-9 with contraction
    // factors up to 0.999 in the tail leaves the two within 1e-6.
    for seed in 1..=8 {
        let seed_key = format!("thickness.seed={seed}");
        let c = small_floe(&[
            "thickness.kind=dfn",
            &seed_key,
            "loading.kind=tension",
            "loading.displacement=2e-3",
            "solver.tolerance=1e-9",
        ]);
        let (reference, s_ref, _) = run(&plain(c.clone()));
        let (report, s, _) = run(&fast(c, Search::Ramp));
        assert!(
            reference.steps[0].min_phase < 0.1,
            "seed {seed}: the reference did not crack"
        );
        assert_eq!(reference.fractured, report.fractured, "seed {seed}");
        let ds = max_difference(&s, &s_ref);
        assert!(ds < 1e-6, "seed {seed}: s differs by {ds}");
        let (r, r_ref) = (report.steps[0].reaction, reference.steps[0].reaction);
        assert!(
            (r - r_ref).abs() < 1e-6 * r_ref.abs(),
            "seed {seed}: reaction {r} vs {r_ref}"
        );
        assert!(
            report.steps[0].iterations < reference.steps[0].iterations,
            "seed {seed}"
        );
    }
}

/// The fast ramp: the adaptive search, the ramp's tolerance 1e-4 and the rate-aware stop.
const FAST_RAMP: [&str; 3] = [
    "loading.search=adaptive",
    "loading.tolerance=1e-4",
    "loading.rate_aware=true",
];

/// The critical loads of random floes `seeds` with the fast ramp, and with the paper's ramp
/// (every load, each from the last, ϵ = 1e-6, the plain stop), both with the default
/// solvers (which `critical_loads_agree_with_the_plain_ramp` compares with the plain
/// method), on `mesh`: they must be the same floe by floe.
fn fast_ramp_agrees(mesh: &[&str], seeds: std::ops::Range<u64>) {
    let mut broken = 0;
    let (mut fast_steps, mut plain_steps) = (0, 0);
    for seed in seeds {
        let seed_key = format!("thickness.seed={seed}");
        let mut keys = vec!["thickness.kind=dfn", seed_key.as_str()];
        keys.extend_from_slice(mesh);
        let (reference, _, _) = run(&fast(small_floe(&keys), Search::Ramp));
        keys.extend_from_slice(&FAST_RAMP);
        let (report, _, _) = run(&fast(small_floe(&keys), Search::Adaptive));
        assert_eq!(
            report.critical_load, reference.critical_load,
            "seed {seed}: the fast ramp's critical load differs from the plain ramp's"
        );
        broken += usize::from(reference.critical_load.is_some());
        fast_steps += report.steps.len();
        plain_steps += reference.steps.len();
    }
    assert!(broken > 0, "no floe broke below the ramp's max");
    assert!(
        fast_steps < plain_steps,
        "the fast ramp took {fast_steps} load steps, the plain one {plain_steps}"
    );
}

#[test]
fn the_fast_ramp_finds_the_plain_ramps_critical_loads_on_fifty_random_floes() {
    fast_ramp_agrees(&[], 100..150);
}

#[test]
#[ignore = "the paper's 5 m cells on 1 km floes: minutes"]
fn the_fast_ramp_finds_the_plain_ramps_critical_loads_on_the_paper_mesh() {
    fast_ramp_agrees(
        &[
            "floe.width=1000",
            "floe.height=1000",
            "mesh.nx=200",
            "mesh.ny=200",
            "thickness.length_range=[500, 1500]",
        ],
        0..50,
    );
}

#[test]
fn the_adaptive_search_finds_its_way_back_after_overshooting() {
    // Probes aimed at 3 times the predicted critical load break the floe early on; the
    // search must go back to the last load that held and on one load at a time.
    let mut overshoots = 0;
    for seed in 1..=6u64 {
        let seed_key = format!("thickness.seed={seed}");
        let mut c = small_floe(&["thickness.kind=dfn", &seed_key]);
        c.resolve();
        let ramp = |search: Search, fraction: f64| {
            let paper = paper_problem(&c).expect("problem");
            let mut solver = Staggered::new(paper.problem, SolverOptions::default()).unwrap();
            let options = RampOptions {
                search,
                probe_fraction: fraction,
                ..RampOptions::default()
            };
            protocols::traction_ramp(&mut solver, &paper.probe, &options, |_, _| {}).unwrap()
        };
        let reference = ramp(Search::Ramp, 0.9);
        let adaptive = ramp(Search::Adaptive, 3.0);
        assert_eq!(
            adaptive.critical_load, reference.critical_load,
            "seed {seed}"
        );
        let critical = reference.critical_load.expect("it breaks");
        let broke = adaptive.steps.iter().filter(|s| s.fractured).count();
        overshoots += usize::from(broke > 1);
        // The held state handed on is the last load below the critical one.
        let held = adaptive.held.as_ref().map(|(l, _)| *l);
        assert_eq!(
            held,
            reference.held.as_ref().map(|(l, _)| *l),
            "seed {seed}"
        );
        assert!(held.is_none_or(|l| (critical - l - 5e3).abs() < 1e-9));
    }
    assert!(
        overshoots > 0,
        "no probe overshot: the way back was not tested"
    );
}
