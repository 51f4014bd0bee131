//! The observations of the paper's section 3.2, asserted on floes small enough for CI.
//!
//! The paper's floe is 1 km wide on 5 m cells (200 × 200). A 0.2 m line no longer controls
//! fracture on 10 m cells, so the small floe keeps the 5 m cells on a 200 m floe (40 × 40).
//! Keeping D/width (D = 1e-3 m) is not enough there: the thin band (about 20 m of
//! softened ice) is a larger part of a small floe's compliance and there is less stored
//! energy to drive the crack, so a line that breaks the paper's floe at D = 5e-3 m does not
//! break the 200 m floe at D = 1e-3 m (min s = 0.80). The small floe takes D = 2e-3 m
//! (D/width 2.5 times the paper's) and D̄ = 2e-2 m for shear (the paper's D̄/D = 10). D/width
//! = 1e-5 is still below the uniform floe's homogeneous critical strain 1.3e-5 (docs/model.md),
//! so the uniform floe still holds. The random networks keep the paper's statistics scaled to
//! the floe (centres uniform in the floe, lengths 100 to 300 m).
//!
//! The `#[ignore]`d tests run the same checks on the paper's floe (seconds to minutes each):
//! `cargo test --release --test paper_observations -- --ignored`.

use floecrack::io::config::{Config, ConfigSource};
use floecrack::study::experiment::{Floe, RunReport};
use rayon::prelude::*;

/// A floe size and the displacements that go with it.
#[derive(Debug, Clone, Copy)]
struct Scale {
    width: f64,
    cells: usize,
    tension: f64,
    shear: f64,
}

/// The CI floe: 200 m, 5 m cells.
const SMALL: Scale = Scale {
    width: 200.0,
    cells: 40,
    tension: 2e-3,
    shear: 2e-2,
};

/// The paper's floe: 1000 m, 5 m cells, D = 5 mm, D̄ = 50 mm.
const PAPER: Scale = Scale {
    width: 1000.0,
    cells: 200,
    tension: 5e-3,
    shear: 5e-2,
};

fn config(scale: Scale, loading: &str, extra: &[String]) -> Config {
    let displacement = if loading == "shear" {
        scale.shear
    } else {
        scale.tension
    };
    let mut overrides = vec![
        format!("floe.width={}", scale.width),
        format!("floe.height={}", scale.width),
        format!("mesh.nx={}", scale.cells),
        format!("mesh.ny={}", scale.cells),
        format!("loading.kind={loading}"),
        format!("loading.displacement={displacement}"),
        format!(
            "thickness.length_range=[{}, {}]",
            0.5 * scale.width,
            1.5 * scale.width
        ),
    ];
    overrides.extend_from_slice(extra);
    Config::from_source(&ConfigSource {
        file: None,
        overrides,
    })
    .expect("a valid configuration")
}

/// Runs a floe; returns the report, the nodal phase field and the displacement.
fn run(config: &Config) -> (RunReport, Vec<f64>, Vec<f64>) {
    let mut floe = Floe::new(config).expect("the floe sets up");
    let report = floe.run(|_, _| {}).expect("the run succeeds");
    let s = floe.solver().phase_field().to_vec();
    let u = floe.solver().displacement().to_vec();
    (report, s, u)
}

/// The phase field of the structured mesh at node (i, j).
fn at(s: &[f64], n: usize, i: usize, j: usize) -> f64 {
    s[j * (n + 1) + i]
}

/// Measures of a crack on the structured n × n mesh, from the nodes where s < ½.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Crack {
    /// Crack length by the Cauchy–Crofton formula with the mesh's rows and columns,
    /// π/4 · cell · (crossings of the interior rows + of the interior columns), divided by
    /// the floe's height: about 1 for a straight crack across the floe, more for one that
    /// turns, branches or runs along the pull.
    length: f64,
    /// Crossings per interior column: how much the crack runs along x.
    column_crossings: f64,
    /// The pieces the crack leaves: connected sets of interior nodes with s ≥ ½ holding at
    /// least 1 % of the nodes (s = 1 is imposed on the boundary, so its nodes would join
    /// every piece).
    pieces: usize,
}

fn crack(s: &[f64], n: usize) -> Crack {
    let cracked = |i: usize, j: usize| at(s, n, i, j) < 0.5;
    let mut row_crossings = 0;
    let mut column_crossings = 0;
    for k in 1..n {
        // Runs of cracked nodes along row k and along column k.
        row_crossings += (0..=n)
            .filter(|&i| cracked(i, k) && (i == 0 || !cracked(i - 1, k)))
            .count();
        column_crossings += (0..=n)
            .filter(|&j| cracked(k, j) && (j == 0 || !cracked(k, j - 1)))
            .count();
    }
    let mut seen = vec![false; (n + 1) * (n + 1)];
    let mut pieces = 0;
    for j0 in 1..n {
        for i0 in 1..n {
            if seen[j0 * (n + 1) + i0] || cracked(i0, j0) {
                continue;
            }
            seen[j0 * (n + 1) + i0] = true;
            let mut stack = vec![(i0, j0)];
            let mut size = 0;
            while let Some((i, j)) = stack.pop() {
                size += 1;
                for (p, q) in [(i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)] {
                    if (1..n).contains(&p)
                        && (1..n).contains(&q)
                        && !seen[q * (n + 1) + p]
                        && !cracked(p, q)
                    {
                        seen[q * (n + 1) + p] = true;
                        stack.push((p, q));
                    }
                }
            }
            if size * 100 >= (n - 1) * (n - 1) {
                pieces += 1;
            }
        }
    }
    let interior = (n - 1) as f64;
    Crack {
        length: std::f64::consts::FRAC_PI_4 * (row_crossings + column_crossings) as f64 / n as f64,
        column_crossings: column_crossings as f64 / interior,
        pieces,
    }
}

fn uniform_floe_holds(scale: Scale) {
    let (report, s, _) = run(&config(scale, "tension", &[]));
    assert!(!report.fractured, "{:?}", report.steps);
    let step = &report.steps[0];
    assert!(step.converged);
    // Damage stays diffuse: no node is near the crack state, and the floe keeps most of its
    // stiffness, far above the 10 % that calls a floe broken (measured: min s = 0.68 and
    // 70 % of the intact reaction on the small floe, at 77 % of the homogeneous critical
    // strain; 0.76 and 91 % on the paper's floe, at 38 %).
    assert!(step.min_phase > 0.5, "min s = {}", step.min_phase);
    let intact = report.intact_reaction.expect("displacement loading");
    assert!(
        step.reaction > 0.5 * intact,
        "reaction {} of intact {intact}",
        step.reaction
    );
    assert_eq!(crack(&s, scale.cells).pieces, 1);
}

fn line_breaks_along_the_line(scale: Scale) {
    let extra = ["thickness.kind=line".to_string()];
    let (report, s, _) = run(&config(scale, "tension", &extra));
    assert!(report.fractured, "{:?}", report.steps);
    let n = scale.cells;
    let cell = scale.width / n as f64;
    let centre = scale.width / 2.0;
    // In every interior row the phase field is lowest within the thin band: the line is
    // 2·d_m = 10 m wide at its full depth and softened for another ~10 m on each side, so the
    // crack may run anywhere in |x − centre| ≤ 3 cells (15 m), and nowhere else.
    for j in 1..n {
        let (i_min, s_min) = (0..=n)
            .map(|i| (i, at(&s, n, i, j)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("a row has nodes");
        let x = i_min as f64 * cell;
        assert!(
            (x - centre).abs() <= 3.0 * cell + 1e-9,
            "row {j}: min s = {s_min} at x = {x} m"
        );
        assert!(s_min < 0.1, "row {j} is not cracked: min s = {s_min}");
    }
    // One crack straight across the floe, two pieces.
    let c = crack(&s, n);
    assert_eq!(c.pieces, 2, "{c:?}");
    assert!(c.length > 0.7 && c.length < 1.1, "{c:?}");
}

fn compression_mirrors_tension(scale: Scale) {
    let extra = ["thickness.kind=line".to_string()];
    let (tension, s_t, u_t) = run(&config(scale, "tension", &extra));
    let (compression, s_c, u_c) = run(&config(scale, "compression", &extra));
    // No tension/compression split: Ψ(−u) = Ψ(u) and the elasticity problem is linear, so
    // u → −u is an exact symmetry of every half-step. In IEEE arithmetic negation commutes
    // with rounding, so the two runs agree to the last bit; 1e-12 leaves room for a solver
    // whose summation order depended on the sign, and nothing more.
    assert_eq!(tension.fractured, compression.fractured);
    assert!(tension.fractured);
    assert_eq!(tension.steps[0].iterations, compression.steps[0].iterations);
    let ds = s_t
        .iter()
        .zip(&s_c)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(ds <= 1e-12, "max |s_compression − s_tension| = {ds}");
    let scale_u = u_t.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let du = u_t
        .iter()
        .zip(&u_c)
        .map(|(a, b)| (a + b).abs())
        .fold(0.0, f64::max);
    assert!(
        du <= 1e-12 * scale_u,
        "max |u_compression + u_tension| = {du}"
    );
    let (rt, rc) = (tension.steps[0].reaction, compression.steps[0].reaction);
    assert!((rt - rc).abs() <= 1e-12 * rt.abs(), "{rt} vs {rc}");
}

/// Whether a floe broke, and its crack.
#[derive(Debug, Clone, Copy)]
struct Outcome {
    fractured: bool,
    crack: Crack,
}

/// One random floe under tension and under shear.
#[derive(Debug, Clone, Copy)]
struct Pair {
    seed: u64,
    tension: Outcome,
    shear: Outcome,
}

fn random_floes(scale: Scale, seeds: &[u64]) -> Vec<Pair> {
    seeds
        .par_iter()
        .map(|&seed| {
            let extra = [
                "thickness.kind=dfn".to_string(),
                format!("thickness.seed={seed}"),
            ];
            let outcome = |loading: &str| {
                let (report, s, _) = run(&config(scale, loading, &extra));
                Outcome {
                    fractured: report.fractured,
                    crack: crack(&s, scale.cells),
                }
            };
            Pair {
                seed,
                tension: outcome("tension"),
                shear: outcome("shear"),
            }
        })
        .collect()
}

fn shear_cracks_are_more_complex(scale: Scale, seeds: &[u64]) {
    let results = random_floes(scale, seeds);
    for r in &results {
        eprintln!("{r:?}");
    }
    // The paper's figure 4: under shear every floe breaks, into several pieces or with
    // sharp turns; under tension (figure 3) some floes hold and a crack runs roughly
    // across the pull, leaving at most two pieces.
    for r in &results {
        assert!(r.shear.fractured, "seed {}: the sheared floe held", r.seed);
        assert!(
            r.tension.crack.pieces <= 2,
            "seed {}: tension left {} pieces",
            r.seed,
            r.tension.crack.pieces
        );
    }
    assert!(results.iter().any(|r| r.shear.crack.pieces >= 3));
    let total = |measure: fn(&Crack) -> f64, of: fn(&Pair) -> Outcome| -> f64 {
        results.iter().map(|r| measure(&of(r).crack)).sum()
    };
    // Measured: shear cracks are 1.46 times as long on the small floes (seeds 1–8) and 2.7
    // times on the paper's floes (seeds 1–4, two of which hold under tension), and run along
    // x 2.0 and 5.2 times as much; 1.2 and 1.5 leave margin for other seeds and solver
    // changes.
    let (lt, ls) = (
        total(|c| c.length, |r| r.tension),
        total(|c| c.length, |r| r.shear),
    );
    assert!(ls > 1.2 * lt, "crack lengths: shear {ls}, tension {lt}");
    let (ct, cs) = (
        total(|c| c.column_crossings, |r| r.tension),
        total(|c| c.column_crossings, |r| r.shear),
    );
    assert!(cs > 1.5 * ct, "crack turns: shear {cs}, tension {ct}");
}

#[test]
fn uniform_floe_under_tension_does_not_break() {
    uniform_floe_holds(SMALL);
}

#[test]
fn a_thin_vertical_line_breaks_under_tension_along_the_line() {
    line_breaks_along_the_line(SMALL);
}

#[test]
fn compression_gives_the_tension_crack_with_reversed_displacement() {
    compression_mirrors_tension(SMALL);
}

#[test]
fn shear_cracks_random_floes_in_more_complex_patterns_than_tension() {
    shear_cracks_are_more_complex(SMALL, &[1, 2, 3, 4, 5, 6, 7, 8]);
}

#[test]
fn displacement_fracture_needs_both_a_crack_and_a_lost_reaction() {
    // docs/model.md: fractured when min s < s* and the reaction has fallen below
    // residual_fraction of the intact floe's. The thresholds only label the result: the
    // fields are the same whatever they are.
    //
    // The cracked line floe keeps 6.1 % of its intact reaction: a fraction of 0.03 calls it
    // unbroken, the default 0.1 broken.
    let line = "thickness.kind=line".to_string();
    let (broken, s_default, _) = run(&config(SMALL, "tension", std::slice::from_ref(&line)));
    let ratio = broken.steps[0].reaction / broken.intact_reaction.expect("displacement");
    assert!(broken.fractured && ratio > 0.03 && ratio < 0.1, "{ratio}");
    let strict = [line, "fracture.residual_fraction=0.03".to_string()];
    let (held, s_strict, _) = run(&config(SMALL, "tension", &strict));
    assert!(!held.fractured);
    assert_eq!(s_strict, s_default);
    // The uniform floe keeps 70 % of its reaction with min s = 0.68: with a fraction of 0.9
    // the reaction test holds, but the floe is unbroken until s* exceeds its min s.
    let lenient = "fracture.residual_fraction=0.9".to_string();
    let (uniform, _, _) = run(&config(SMALL, "tension", std::slice::from_ref(&lenient)));
    let step = &uniform.steps[0];
    assert!(step.reaction < 0.9 * uniform.intact_reaction.expect("displacement"));
    assert!(step.min_phase > 0.6 && step.min_phase < 0.75 && !uniform.fractured);
    let high = [lenient, "fracture.min_phase=0.75".to_string()];
    let (labelled, _, _) = run(&config(SMALL, "tension", &high));
    assert!(labelled.fractured);
}

#[test]
#[ignore = "the paper's 200 x 200 floe: about 2 s"]
fn paper_floe_uniform_under_tension_does_not_break() {
    uniform_floe_holds(PAPER);
}

#[test]
#[ignore = "the paper's 200 x 200 floe: about 10 s"]
fn paper_floe_thin_line_breaks_along_the_line() {
    line_breaks_along_the_line(PAPER);
}

#[test]
#[ignore = "the paper's 200 x 200 floe: about 20 s"]
fn paper_floe_compression_mirrors_tension() {
    compression_mirrors_tension(PAPER);
}

#[test]
#[ignore = "the paper's 200 x 200 floe, 8 runs: about 5 minutes on 2 cores"]
fn paper_floe_shear_cracks_are_more_complex() {
    shear_cracks_are_more_complex(PAPER, &[1, 2, 3, 4]);
}
