//! The numerical options that no other test touches: `solver.early_stop`, `solver.start` and
//! `solver.phase_mass` on a floe that breaks (docs/model.md, Staggered minimisation). The
//! thickness sampling is checked in `fem`'s unit tests, the lumped crack cost in
//! `verification`.

mod common;

use common::SMALL_RAMP;
use floecrack::io::config::{Config, ConfigSource};
use floecrack::study::experiment::{Floe, RunReport};

/// The small random floe of the CLI tests (`SMALL_RAMP`: 20 × 20 cells, seed 3, 10 kN/m
/// steps) with `extra` settings, run to its critical load.
fn small_ramp(extra: &[&str]) -> RunReport {
    let overrides = SMALL_RAMP
        .chunks(2)
        .map(|pair| pair[1])
        .chain(extra.iter().copied())
        .map(str::to_string)
        .collect();
    let config = Config::from_source(&ConfigSource {
        file: None,
        overrides,
    })
    .expect("a valid configuration");
    let mut floe = Floe::new(&config).expect("the floe sets up");
    floe.run(|_, _| {}).expect("the run succeeds")
}

#[test]
fn early_stop_and_reset_keep_the_critical_load() {
    let reference = small_ramp(&[]);
    let critical = reference.critical_load.expect("the small floe breaks");
    let steps = reference.steps.len();
    // Without early stop the breaking step runs on into the runaway (docs/model.md: the only
    // equilibrium left is held by η); the fracture test still holds at its end, since the
    // broken state only drifts further. Every load held converges to the same equilibrium,
    // so the ramp is the same up to the breaking step.
    let full = small_ramp(&["solver.early_stop=false"]);
    assert_eq!(full.critical_load, Some(critical));
    assert_eq!(full.steps.len(), steps);
    // The option acts only once the fracture test holds, so the held steps are the same
    // computation: identical records.
    for (a, b) in full.steps.iter().zip(&reference.steps).take(steps - 1) {
        assert_eq!((a.iterations, a.min_phase), (b.iterations, b.min_phase));
    }
    assert!(
        full.steps[steps - 1].iterations > reference.steps[steps - 1].iterations,
        "early_stop = false did not iterate past the fracture test"
    );
    // Starting every load step from s = 1 (Algorithm 1 literally): below the critical load the
    // staggered map contracts to the same equilibrium from either start, and at the critical
    // load no intact equilibrium is left to stop at.
    let reset = small_ramp(&["solver.start=reset"]);
    assert_eq!(reset.critical_load, Some(critical));
    assert_eq!(reset.steps.len(), steps);
    // Both starts stop within ϵ·ρ/(1 − ρ) of the same fixed point (ϵ = 1e-5, contraction
    // factors ρ ≤ 0.9 on these short held steps), so their held states agree to 1e-4
    // (measured 3e-6); the iteration counts differ, which shows the option acted.
    for (a, b) in reset.steps.iter().zip(&reference.steps).take(steps - 1) {
        assert!((a.min_phase - b.min_phase).abs() < 1e-4, "{a:?} vs {b:?}");
    }
    let iterations = |r: &RunReport| r.steps.iter().map(|s| s.iterations).collect::<Vec<_>>();
    assert_ne!(iterations(&reset), iterations(&reference));
}

#[test]
fn lumped_phase_mass_keeps_the_phase_field_in_bounds_on_a_breaking_floe() {
    let lumped = small_ramp(&["solver.phase_mass=lumped"]);
    assert!(
        lumped.critical_load.is_some(),
        "the lumped floe did not break"
    );
    // With the lumped mass the phase-field matrix is an M-matrix on these right-angled
    // meshes (the Laplacian's off-diagonals are ≤ 0, every reaction term, including
    // Ψ/G·Σ_j M^h_ij, sits on the diagonal), its right-hand side is ≥ 0, and 1 − s solves the
    // same matrix with a right-hand side ≥ 0: 0 ≤ s ≤ 1 after every phase solve, which is
    // the state each step ends in. The CG stops when its predicted correction is below
    // 1e-3·ϵ = 1e-8 at every node, with a Jacobi-preconditioned condition number of order
    // ten: 1e-6 bounds the solver error with a wide margin.
    for (k, step) in lumped.steps.iter().enumerate() {
        assert!(
            step.min_phase > -1e-6 && step.max_phase < 1.0 + 1e-6,
            "step {k}: s in [{}, {}]",
            step.min_phase,
            step.max_phase
        );
    }
    // The consistent mass on the same floe overshoots far below 0 once it cracks (docs/model.md):
    // the bound is a property of the lumping, so a swap of the two would show here.
    let consistent = small_ramp(&[]);
    let lowest = consistent.steps.last().expect("a step").min_phase;
    assert!(lowest < -0.01, "consistent min s = {lowest}");
}
