//! The fast paths (iterative linear solvers, Anderson acceleration, the bisection search)
//! must reach the same states and the same critical loads as the paper's plain method:
//! direct solves, plain staggered iteration, the full ramp.

use floecrack::io::config::{
    Acceleration, Breaking, Config, ConfigSource, ElasticitySolver, LoadingKind, PhaseSolver,
    Search,
};
use floecrack::protocols::{self, RampOptions};
use floecrack::solver::{SolverOptions, Staggered};
use floecrack::study::experiment::{Floe, FloeData, RunReport, SharedSetup, paper_problem};

/// A 200 m floe on 40 × 40 cells of 5 m (the paper's resolution), with `overrides`; its
/// crack is not settled (these tests compare critical loads and ramp states, which the
/// settled crack after the ramp does not change).
fn small_floe(overrides: &[&str]) -> Config {
    let mut all = vec![
        "fracture.settle=false",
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
        // The accelerated breaking step, with the fast solvers and with the plain ones.
        let mut accelerated = c.clone();
        accelerated.loading.breaking = Breaking::Accelerated;
        for (name, variant) in [
            ("fast solvers", fast(accelerated.clone(), Search::Ramp)),
            ("plain solvers", plain(accelerated)),
        ] {
            let (report, _, _) = run(&variant);
            assert_eq!(
                report.critical_load, reference.critical_load,
                "{floe:?}: accelerated breaking, {name}"
            );
        }
    }
}

#[test]
fn multigrid_reaches_the_direct_solvers_critical_loads_and_cracks() {
    // The multigrid-preconditioned CG solves each elasticity system to 1e-3·ϵ of max|u|
    // (the lagged factor's accuracy), so the staggered iterations follow the direct ones
    // within the same margins as the other fast paths: the same load step breaks the
    // floe, and a crack run to ϵ = 1e-9 agrees within 1e-6 (as the Anderson test below).
    let with_multigrid = |c: &Config| {
        let mut c = c.clone();
        c.solver.elasticity_solver = ElasticitySolver::Multigrid;
        c
    };
    for floe in [FLOES[0], FLOES[2]] {
        let c = plain(small_floe(floe));
        let (reference, _, _) = run(&c);
        let (report, _, _) = run(&with_multigrid(&c));
        assert!(reference.critical_load.is_some(), "{floe:?}");
        assert_eq!(report.critical_load, reference.critical_load, "{floe:?}");
        // Every system converged in the cycle's iteration cap: no fall-back factorisation.
        assert_eq!(report.timings.elasticity_factorizations, 0, "{floe:?}");
        assert!(report.timings.elasticity_cg_iterations > 0);
    }
    let c = plain(small_floe(&[
        "thickness.kind=dfn",
        "thickness.seed=2",
        "loading.kind=tension",
        "loading.displacement=2e-3",
        "solver.tolerance=1e-9",
    ]));
    let (reference, s_ref, _) = run(&c);
    let (report, s, _) = run(&with_multigrid(&c));
    assert!(
        reference.steps[0].min_phase < 0.1,
        "the reference did not crack"
    );
    let ds = max_difference(&s, &s_ref);
    assert!(ds < 1e-6, "s differs by {ds}");
    assert_eq!(report.timings.elasticity_factorizations, 0);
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

/// The fast ramp (the ensembles' default, `ENSEMBLE_FAST_RAMP`): the adaptive search, the
/// ramp's tolerance 1e-4 and the rate-aware stop, the linear solves at the fixed 1e-3·ϵ but
/// in running-away steps (`growing`), and the accelerated breaking step.
const FAST_RAMP: [&str; 5] = [
    "loading.search=adaptive",
    "loading.tolerance=1e-4",
    "loading.rate_aware=true",
    "loading.inner_tolerance=growing",
    "loading.breaking=accelerated",
];

/// The paper's breaking step, in place of the fast ramp's (to compare the inner tolerances
/// on their own).
const PLAIN_BREAKING: &str = "loading.breaking=plain";

/// The paper's inner tolerance in every iteration, in place of the fast ramp's.
const FIXED_INNER: &str = "loading.inner_tolerance=fixed";

/// The opt-in inner tolerance, in place of the fast ramp's.
const ADAPTIVE_INNER: &str = "loading.inner_tolerance=adaptive";

#[test]
fn the_tests_fast_ramp_is_the_ensembles() {
    let ensemble: Vec<String> = floecrack::study::ensemble::ENSEMBLE_FAST_RAMP
        .iter()
        .map(|(section, key, value)| format!("{section}.{key}={value}"))
        .collect();
    assert_eq!(ensemble, FAST_RAMP);
}

/// What a set of ramps took, added up over the floes.
#[derive(Debug, Default, Clone, Copy)]
struct RampCounts {
    load_steps: usize,
    iterations: usize,
    /// Iterations of the steps that held.
    holding_iterations: usize,
    factorisations: usize,
    /// Floes that broke below the ramp's max.
    broken: usize,
    /// Floes whose breaking step ended on the early verdict of `loading.breaking =
    /// "accelerated"` (broken with max |u| still below the paper's 1 m).
    early_verdicts: usize,
    over_relaxed_steps: usize,
}

/// The critical loads of random floes `seeds` with each of `variants` (keys added to the
/// floe's, and the search), and with the paper's ramp (every load, each from the last,
/// ϵ = 1e-6, the plain stop, plain breaking steps), all with the default solvers (which
/// `critical_loads_agree_with_the_plain_ramp` compares with the plain method), on `mesh`:
/// they must be the same floe by floe. Returns the paper ramp's counts, then each
/// variant's.
fn ramps_agree(
    mesh: &[&str],
    seeds: std::ops::Range<u64>,
    variants: &[(&[&str], Search)],
) -> Vec<RampCounts> {
    let mut counts = vec![RampCounts::default(); variants.len() + 1];
    for seed in seeds {
        let seed_key = format!("thickness.seed={seed}");
        let mut keys = vec!["thickness.kind=dfn", seed_key.as_str()];
        keys.extend_from_slice(mesh);
        let (reference, _, _) = run(&fast(small_floe(&keys), Search::Ramp));
        let mut add = |k: usize, report: &RunReport| {
            let c = &mut counts[k];
            c.load_steps += report.steps.len();
            c.iterations += report.steps.iter().map(|s| s.iterations).sum::<usize>();
            c.holding_iterations += report
                .steps
                .iter()
                .filter(|s| !s.fractured)
                .map(|s| s.iterations)
                .sum::<usize>();
            c.factorisations += report.timings.elasticity_factorizations;
            c.broken += usize::from(report.critical_load.is_some());
            c.early_verdicts += usize::from(
                report
                    .steps
                    .iter()
                    .any(|s| s.fractured && s.max_displacement <= 1.0),
            );
            c.over_relaxed_steps += report.timings.over_relaxed_steps;
        };
        add(0, &reference);
        for (k, (extra, search)) in variants.iter().enumerate() {
            let mut with = keys.clone();
            with.extend_from_slice(extra);
            let mut c = fast(small_floe(&with), *search);
            // A variant's own elasticity solver wins over `fast`'s.
            if extra.contains(&MULTIGRID) {
                c.solver.elasticity_solver = ElasticitySolver::Multigrid;
            }
            let (report, _, _) = run(&c);
            assert_eq!(
                report.critical_load, reference.critical_load,
                "seed {seed}, {extra:?}: the critical load differs from the paper ramp's"
            );
            assert_eq!(
                report.fractured, reference.fractured,
                "seed {seed}, {extra:?}"
            );
            add(k + 1, &report);
        }
    }
    assert!(counts[0].broken > 0, "no floe broke below the ramp's max");
    counts
}

/// The fast ramp finds the paper ramp's critical loads in fewer load steps, as the ensembles
/// run it and, with the paper's breaking step, with each inner tolerance; `growing` (the
/// ensembles') and `adaptive` need fewer factorisations than `fixed`, and the accelerated
/// breaking step fewer than the plain one. Returns the counts of the paper ramp, then of
/// the fast ramp as the ensembles run it, and with the plain breaking step and `growing`,
/// `fixed` and `adaptive`.
fn fast_ramp_agrees(mesh: &[&str], seeds: std::ops::Range<u64>) -> [RampCounts; 5] {
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        FAST_RAMP.iter().chain(extra).copied().collect()
    };
    let growing = with(&[PLAIN_BREAKING]);
    let fixed = with(&[PLAIN_BREAKING, FIXED_INNER]);
    let adaptive = with(&[PLAIN_BREAKING, ADAPTIVE_INNER]);
    let counts = ramps_agree(
        mesh,
        seeds,
        &[
            (&FAST_RAMP, Search::Adaptive),
            (&growing, Search::Adaptive),
            (&fixed, Search::Adaptive),
            (&adaptive, Search::Adaptive),
        ],
    );
    let [plain, ensembles, growing, fixed, adaptive] =
        [counts[0], counts[1], counts[2], counts[3], counts[4]];
    println!(
        "paper ramp {plain:?}\nensembles' fast ramp {ensembles:?}\nplain breaking, growing inner {growing:?}\nfixed inner {fixed:?}\nadaptive inner {adaptive:?}"
    );
    for fast in [ensembles, growing, fixed, adaptive] {
        assert!(
            fast.load_steps < plain.load_steps,
            "the fast ramp took {fast:?}, the plain one {plain:?}"
        );
    }
    // Neither the inner tolerance nor the breaking step changes a step's load.
    assert_eq!(growing.load_steps, fixed.load_steps);
    assert_eq!(ensembles.load_steps, growing.load_steps);
    // Measured at 40 × 40 and 200 × 200: about 0.6 and 0.5 of the fixed tolerance's for
    // `adaptive`, 0.77 and 0.74 for `growing`, which saves only in running-away steps.
    assert!(
        (adaptive.factorisations as f64) < 0.8 * fixed.factorisations as f64,
        "adaptive inner tolerance {adaptive:?}, fixed {fixed:?}"
    );
    assert!(
        (growing.factorisations as f64) < 0.9 * fixed.factorisations as f64,
        "growing inner tolerance {growing:?}, fixed {fixed:?}"
    );
    // The accelerated breaking step ends breaking steps early.
    assert!(
        ensembles.early_verdicts > 0
            && ensembles.iterations < growing.iterations
            && ensembles.factorisations < growing.factorisations,
        "accelerated {ensembles:?}, plain breaking step {growing:?}"
    );
    [plain, ensembles, growing, fixed, adaptive]
}

/// The accelerated breaking step, alone and with the fast ramp, finds the paper ramp's
/// critical loads in fewer iterations and factorisations, and both of its parts are used:
/// the early verdict and over-relaxed iterates.
fn accelerated_breaking_agrees(mesh: &[&str], seeds: std::ops::Range<u64>) {
    const ACCELERATED: [&str; 1] = ["loading.breaking=accelerated"];
    let counts = ramps_agree(
        mesh,
        seeds,
        &[(&ACCELERATED, Search::Ramp), (&FAST_RAMP, Search::Adaptive)],
    );
    let (plain, accelerated, fast) = (counts[0], counts[1], counts[2]);
    assert_eq!(
        plain.early_verdicts + plain.over_relaxed_steps,
        0,
        "the plain breaking step used the accelerated one's verdict or iterates"
    );
    for (name, c) in [("accelerated", accelerated), ("with the fast ramp", fast)] {
        assert!(
            c.early_verdicts > 0 && c.over_relaxed_steps > 0,
            "{name}: {c:?}"
        );
    }
    assert!(
        accelerated.iterations < plain.iterations
            && accelerated.factorisations < plain.factorisations,
        "accelerated {accelerated:?}, plain {plain:?}"
    );
    // The same loads, and the steps that hold run exactly as the plain ones.
    assert_eq!(accelerated.load_steps, plain.load_steps);
    assert_eq!(accelerated.holding_iterations, plain.holding_iterations);
}

#[test]
fn the_accelerated_breaking_step_runs_as_plain_with_irreversibility_or_a_split() {
    // With the spectral split, seed 1's crack runs and stops at 35 kN/m, and the floe holds
    // to 45 kN/m; the early verdict, were it used, would call it broken at 35.
    for extra in ["solver.irreversibility=history", "material.split=spectral"] {
        let c = small_floe(&["thickness.kind=dfn", "thickness.seed=1", extra]);
        let mut accelerated = c.clone();
        accelerated.loading.breaking = Breaking::Accelerated;
        let (reference, _, _) = run(&c);
        let (report, _, _) = run(&accelerated);
        let iterations = |r: &RunReport| r.steps.iter().map(|s| s.iterations).collect::<Vec<_>>();
        assert_eq!(iterations(&report), iterations(&reference), "{extra}");
        assert!(reference.critical_load.is_some(), "{extra}: it breaks");
        assert_eq!(report.critical_load, reference.critical_load, "{extra}");
        assert_eq!(report.timings.over_relaxed_steps, 0, "{extra}");
    }
}

#[test]
fn the_accelerated_breaking_step_runs_as_plain_on_cells_coarser_than_five_length_scales() {
    // The paper's 1 km floe on 6 × 6 cells of 166 m (ℓ = 1 m): random floe 1's breaking
    // step at 75 kN/m runs into a partly cracked state that holds (min s < 0, max|u|
    // about 15 times the step's first) up to the ramp's 100 kN/m; the early verdict, were
    // it used, would call it broken at 75.
    let config = |breaking: Breaking| {
        let mut c = Config::from_source(&ConfigSource {
            file: None,
            overrides: [
                "fracture.settle=false",
                "mesh.nx=6",
                "mesh.ny=6",
                "thickness.kind=dfn",
                "thickness.seed=1",
            ]
            .iter()
            .chain(&FAST_RAMP)
            .map(|s| s.to_string())
            .collect(),
        })
        .expect("valid test configuration");
        c.loading.breaking = breaking;
        c
    };
    let (reference, _, _) = run(&config(Breaking::Plain));
    let (report, _, _) = run(&config(Breaking::Accelerated));
    assert_eq!(reference.critical_load, None, "the coarse floe holds");
    let iterations = |r: &RunReport| r.steps.iter().map(|s| s.iterations).collect::<Vec<_>>();
    assert_eq!(iterations(&report), iterations(&reference));
    assert_eq!(report.critical_load, None);
    assert_eq!(report.timings.over_relaxed_steps, 0);
}

#[test]
fn the_fast_ramp_finds_the_plain_ramps_critical_loads_on_fifty_random_floes() {
    let [_, ensembles, growing, fixed, _] = fast_ramp_agrees(&[], 100..150);
    // No holding step of these floes grows, so each runs exactly as with `fixed`, and as
    // with the plain breaking step.
    assert_eq!(growing.holding_iterations, fixed.holding_iterations);
    assert_eq!(ensembles.holding_iterations, growing.holding_iterations);
    // Every breaking step of these floes ends on the early verdict (measured on 200 floes).
    assert_eq!(ensembles.early_verdicts, ensembles.broken, "{ensembles:?}");
}

#[test]
#[ignore = "the paper's 5 m cells on 1 km floes: minutes"]
fn the_fast_ramp_finds_the_plain_ramps_critical_loads_on_the_paper_mesh() {
    fast_ramp_agrees(&PAPER_MESH, 0..50);
}

#[test]
#[ignore = "the paper's 5 m cells on a 1 km floe: a minute"]
fn the_ensembles_fast_ramp_breaks_study_sample_180_where_the_paper_ramp_does() {
    // Sample 180 of the paper study (ensemble seed 1) holds at 30 kN/m; at 35 kN/m the
    // paper's ramp sees max|Δs| fall to 2e-4 and then grow by about 4 % per iteration, and
    // the floe breaks after 64 iterations. A step accepted before the slowly growing mode
    // shows would put the critical load one step too high: with the adaptive inner
    // tolerance the fast ramp's 35 kN/m step converged in 14 iterations (min s 0.655) and
    // the floe broke at 40 kN/m, which is why that tolerance is not the ensembles' default;
    // `growing` solves the decay exactly and loosens only once the mode grows.
    let floe = [
        "thickness.kind=dfn",
        "thickness.seed=1",
        "thickness.sample=180",
    ];
    let paper: Vec<&str> = PAPER_MESH.iter().chain(&floe).copied().collect();
    let ensembles: Vec<&str> = paper.iter().chain(&FAST_RAMP).copied().collect();
    let (reference, _, _) = run(&small_floe(&paper));
    let (report, _, _) = run(&small_floe(&ensembles));
    assert_eq!(reference.critical_load, Some(35_000.0));
    assert_eq!(report.critical_load, reference.critical_load);
}

/// The paper's 1 km floe on its 200 × 200 mesh, with its segment lengths.
const PAPER_MESH: [&str; 5] = [
    "floe.width=1000",
    "floe.height=1000",
    "mesh.nx=200",
    "mesh.ny=200",
    "thickness.length_range=[500, 1500]",
];

const MULTIGRID: &str = "solver.elasticity_solver=multigrid";

/// Multigrid-preconditioned CG in place of the lagged factorisation, with the ensembles'
/// fast ramp, finds the paper ramp's critical loads; returns the counts of the paper ramp
/// (with the lagged factor) and of multigrid, whose factorisations are its fall-backs when
/// CG hits the cycle's iteration cap (the coarsest level's small factor is not counted).
fn multigrid_agrees(mesh: &[&str], seeds: std::ops::Range<u64>) -> (RampCounts, RampCounts) {
    let with: Vec<&str> = FAST_RAMP.iter().copied().chain([MULTIGRID]).collect();
    let counts = ramps_agree(mesh, seeds, &[(&with, Search::Adaptive)]);
    assert!(counts[0].factorisations > 0, "{:?}", counts[0]);
    (counts[0], counts[1])
}

#[test]
fn multigrid_finds_the_plain_ramps_critical_loads_on_fifty_random_floes() {
    let (_, multigrid) = multigrid_agrees(&[], 200..250);
    assert_eq!(multigrid.factorisations, 0, "{multigrid:?}");
}

#[test]
#[ignore = "the paper's 5 m cells on 1 km floes: minutes"]
fn multigrid_finds_the_plain_ramps_critical_loads_on_the_paper_mesh() {
    // Measured: 2 fall-backs in the 378 iterations of these 10 floes.
    let (plain, multigrid) = multigrid_agrees(&PAPER_MESH, 0..10);
    assert!(
        20 * multigrid.factorisations <= plain.factorisations,
        "{multigrid:?} against {plain:?}"
    );
}

#[test]
fn the_accelerated_breaking_step_finds_the_plain_ramps_critical_loads_on_fifty_random_floes() {
    accelerated_breaking_agrees(&[], 150..200);
}

#[test]
#[ignore = "the paper's 5 m cells on 1 km floes: minutes"]
fn the_accelerated_breaking_step_finds_the_plain_ramps_critical_loads_on_the_paper_mesh() {
    accelerated_breaking_agrees(&PAPER_MESH, 1..6);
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
            let outcome =
                protocols::traction_ramp(&mut solver, &paper.probe, &options, |_, _| {}).unwrap();
            let min_s = solver
                .phase_field()
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            (outcome, min_s)
        };
        let (reference, reference_min_s) = ramp(Search::Ramp, 0.9);
        let (adaptive, adaptive_min_s) = ramp(Search::Adaptive, 3.0);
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
        // Both end in the breaking step at the critical load (the final fields), however
        // the adaptive search got there.
        let s_star = RampOptions::default().fracture.min_phase;
        for (outcome, min_s) in [(&reference, reference_min_s), (&adaptive, adaptive_min_s)] {
            let last = outcome.steps.last().expect("steps");
            assert!(last.fractured && last.load == Some(critical), "seed {seed}");
            assert!(
                min_s < s_star,
                "seed {seed}: the final state holds (min s = {min_s})"
            );
        }
    }
    assert!(
        overshoots > 0,
        "no probe overshot: the way back was not tested"
    );
}

/// Floes that share one set-up (an ensemble's: the structured mesh, the systems' patterns,
/// symbolic factors and position tables) run number for number as each on its own, and a
/// floe whose held dofs differ builds its own elasticity system.
#[test]
fn floes_sharing_a_set_up_run_exactly_as_alone() {
    let shared = SharedSetup::default();
    let same = |a: &(RunReport, Vec<f64>, Vec<f64>), b: &(RunReport, Vec<f64>, Vec<f64>)| {
        assert_eq!(a.0.critical_load, b.0.critical_load);
        let iterations = |r: &RunReport| r.steps.iter().map(|s| s.iterations).collect::<Vec<_>>();
        assert_eq!(iterations(&a.0), iterations(&b.0));
        assert_eq!(a.1, b.1, "phase fields differ");
        assert_eq!(a.2, b.2, "displacements differ");
    };
    let with_shared = |c: &Config| {
        let mut floe = Floe::with_shared(c, FloeData::default(), &shared).expect("set-up");
        let report = floe.run(|_, _| {}).expect("run");
        let s = floe.solver().phase_field().to_vec();
        (report, s, floe.solver().displacement().to_vec())
    };
    for seed in [1, 2] {
        let c = small_floe(&["thickness.kind=dfn", &format!("thickness.seed={seed}")]);
        same(&with_shared(&c), &run(&c));
    }
    // The second floe took the mesh and both systems from the first.
    assert_eq!((shared.mesh_hits(), shared.systems().hits()), (1, 2));
    // The paper's tension holds the left edge's u1 as well: the same mesh and phase-field
    // system, its own elasticity system; it runs as alone, and the cache now serves both.
    let tension = small_floe(&[
        "thickness.kind=dfn",
        "loading.kind=tension",
        "loading.displacement=1e-4",
    ]);
    same(&with_shared(&tension), &run(&tension));
    assert_eq!((shared.mesh_hits(), shared.systems().hits()), (2, 3));
    same(&with_shared(&tension), &run(&tension));
    assert_eq!((shared.mesh_hits(), shared.systems().hits()), (3, 5));
}

/// Floes with the multigrid solver on one set-up share its hierarchy (the mesh part of it)
/// and run number for number as alone.
#[test]
fn floes_sharing_a_set_up_share_the_multigrid_hierarchy() {
    let shared = SharedSetup::default();
    for seed in [1, 2] {
        let mut c = small_floe(&["thickness.kind=dfn", &format!("thickness.seed={seed}")]);
        c.solver.elasticity_solver = ElasticitySolver::Multigrid;
        let mut floe = Floe::with_shared(&c, FloeData::default(), &shared).expect("set-up");
        let report = floe.run(|_, _| {}).expect("run");
        let (alone, s, u) = run(&c);
        assert_eq!(report.critical_load, alone.critical_load, "seed {seed}");
        assert_eq!(floe.solver().phase_field(), &s[..], "seed {seed}");
        assert_eq!(floe.solver().displacement(), &u[..], "seed {seed}");
    }
    assert_eq!(shared.systems().derived_hits(), 1);
}

/// Floe `sample` of the paper-mesh ensemble of seed 1 (the fast ramp and the accelerated
/// breaking step, as an ensemble runs it) on the loads `start`..=`max`: the critical load
/// must be the one the plain breaking step finds on the same ramp.
fn accelerated_agrees_on_ensemble_floe(sample: u64, start: f64, max: f64) {
    let critical = |breaking: &str| {
        let sets: Vec<String> = [
            "thickness.seed=1".to_string(),
            format!("thickness.sample={sample}"),
            format!("loading.start={start}"),
            format!("loading.max={max}"),
            format!("loading.breaking={breaking}"),
        ]
        .into();
        let c = floecrack::study::ensemble::ensemble_config(None, &sets).expect("configuration");
        let mut floe = Floe::new(&c).expect("set-up");
        floe.run(|_, _| {}).expect("run").critical_load
    };
    let plain = critical("plain");
    assert!(plain.is_some(), "sample {sample} breaks below {max}");
    assert_eq!(critical("accelerated"), plain, "sample {sample}");
}

/// A crack that runs and stops within a holding step (sample 273 at 30 kN/m: max|Δs| grows
/// for 8 iterations in a row while min s falls below s*, then the crack stops and the step
/// converges, the floe 1.24 times as compliant) is not a break.
#[test]
fn a_crack_that_runs_and_stops_is_not_a_break() {
    accelerated_agrees_on_ensemble_floe(273, 25e3, 35e3);
}

/// A partial crack that drifts slowly (sample 204 at 25 kN/m: min s < 0 from the start,
/// max|Δs| growing for 28 iterations in a row, max|u| constant) is not a break.
#[test]
#[ignore = "the paper's 5 m cells on 1 km floes: about a minute"]
fn a_slowly_drifting_crack_is_not_a_break() {
    accelerated_agrees_on_ensemble_floe(204, 20e3, 30e3);
}
