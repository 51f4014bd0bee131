//! The tension–compression split (docs/model.md, Tension–compression split): the Newton solve of
//! the full split, the homogeneous branches against their closed forms and root finders,
//! tension against compression, and the configuration keys.

mod common;

use common::floecrack;
use floecrack::io::config::{
    Config, LoadingKind, PhaseBoundary, RightEdge, Split, SplitMode, ThicknessKind,
};
use floecrack::mesh::{Diagonal, Mesh};
use floecrack::physics::material::Material;
use floecrack::physics::thickness::Thickness;
use floecrack::problem::{Component, Dirichlet, Load, ModelOptions, PhaseMass, Problem};
use floecrack::protocols::{self, RampOptions, Search};
use floecrack::solver::{SolverOptions, Staggered, StopCriteria};
use floecrack::study::experiment::paper_problem;

/// The 200 m floe on 10 m cells with a 0.2 m line, sheared (u2 = D̄ on the left edge, the
/// right edge clamped: principal strains of both signs everywhere), with `split` in `mode`.
fn sheared_floe(split: Split, mode: SplitMode, options: SolverOptions) -> Staggered {
    let mut c = Config::default();
    c.floe.width = 200.0;
    c.floe.height = 200.0;
    c.mesh.nx = 20;
    c.mesh.ny = 20;
    c.thickness.kind = ThicknessKind::Line;
    c.loading.kind = LoadingKind::Shear;
    c.loading.displacement = Some(2e-2);
    c.material.split = split;
    c.material.split_mode = mode;
    c.resolve();
    let paper = paper_problem(&c).expect("the paper's problem");
    Staggered::new(paper.problem, options).expect("set-up")
}

#[test]
fn newton_converges_quadratically_and_never_raises_the_energy() {
    for split in [Split::VolumetricDeviatoric, Split::Spectral] {
        let mut solver = sheared_floe(split, SplitMode::Full, SolverOptions::plain());
        // A damaged band across the floe: s = 0.05 within 15 m of x = 100 m.
        let s: Vec<f64> = solver
            .mesh()
            .nodes()
            .iter()
            .map(|x| {
                if (x[0] - 100.0).abs() < 15.0 {
                    0.05
                } else {
                    1.0
                }
            })
            .collect();
        solver.set_phase_field(&s);
        solver.solve_displacement().expect("Newton");
        let r = solver.elasticity_step().newton_residuals();
        let e = solver.elasticity_step().newton_energies();
        // The line search accepts only steps that lower Π_u (Armijo), so the iterates'
        // energies fall; 1e-12 relative is round-off of a sum over 800 elements.
        for (k, w) in e.windows(2).enumerate() {
            assert!(
                w[1] <= w[0] + 1e-12 * w[0].abs(),
                "{split:?} iterate {k}: {e:?}"
            );
        }
        assert!(e[e.len() - 1] < 0.01 * e[0], "{split:?}: {e:?}");
        match split {
            // Piecewise quadratic with a piecewise constant Hessian: once every element has
            // its final sign of tr ε, one Newton step is exact (measured: 8 steps, the last
            // residual 1e-7 N of an initial 7e7 N, 1.4e-15 relative).
            Split::VolumetricDeviatoric => {
                assert!(r[r.len() - 1] < 1e-12 * r[0], "{r:?}");
                assert!(r.len() <= 12, "{r:?}");
            }
            // The spectral Hessian varies continuously in the mixed-sign region (the
            // eigenprojection term), so the exact tangent gives quadratic convergence:
            // r_{k+1} ≈ C r_k². Over the last three steps r falls by 1e7 (1.5e5 → 1.3e-2 N)
            // while r_{k+1}/r_k² stays within a factor 1.5 (measured C = 6.7e-7, 6.9e-7,
            // 4.9e-7 N⁻¹); linear convergence would make that quotient grow by the factor
            // r falls, a tangent off by a relative δ would stall at r_{k+1} ≈ δ r_k. Factor
            // 10 is a clear margin between the two.
            _ => {
                let n = r.len();
                assert!((5..=15).contains(&n), "{r:?}");
                let c: Vec<f64> = (n - 4..n - 1).map(|k| r[k + 1] / (r[k] * r[k])).collect();
                let (lo, hi) = c
                    .iter()
                    .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
                assert!(hi < 10.0 * lo, "r = {r:?}, C = {c:?}");
                assert!(r[n - 1] < 1e-6 * r[n - 4], "r = {r:?}");
            }
        }
    }
}

/// ⟨x⟩₊ and ⟨x⟩₋.
fn pos(x: f64) -> f64 {
    x.max(0.0)
}
fn neg(x: f64) -> f64 {
    x.min(0.0)
}

/// Ψ⁺ and the stresses (σ⁺11, σ⁺22, σ⁻11, σ⁻22) of the principal strains (e1, e2) (ε12 = 0),
/// written out for the test independently of the library: volumetric–deviatoric with
/// K = λ + μ, ε_dev:ε_dev = 2d², d = (e1 − e2)/2; spectral with the principal strains
/// themselves.
fn split_parts(m: &Material, split: Split, e1: f64, e2: f64) -> (f64, [f64; 4]) {
    let (l, mu) = (m.lambda, m.mu);
    let tr = e1 + e2;
    match split {
        Split::VolumetricDeviatoric => {
            let k = l + mu;
            let d = 0.5 * (e1 - e2);
            (
                0.5 * k * pos(tr).powi(2) + 2.0 * mu * d * d,
                [
                    k * pos(tr) + 2.0 * mu * d,
                    k * pos(tr) - 2.0 * mu * d,
                    k * neg(tr),
                    k * neg(tr),
                ],
            )
        }
        Split::Spectral => (
            0.5 * l * pos(tr).powi(2) + mu * (pos(e1).powi(2) + pos(e2).powi(2)),
            [
                l * pos(tr) + 2.0 * mu * pos(e1),
                l * pos(tr) + 2.0 * mu * pos(e2),
                l * neg(tr) + 2.0 * mu * neg(e1),
                l * neg(tr) + 2.0 * mu * neg(e2),
            ],
        ),
        Split::None => unreachable!("the branch of no split is docs/model.md's closed form"),
    }
}

/// The homogeneous uniaxial state (σ22 = 0, h = 1, natural phase condition) at axial strain
/// `e1`: (s, σ11 in N/m). The phase equation of a constant s is s(1/(4ℓ) + Ψ⁺/G) = 1/(4ℓ).
/// Hybrid: the u-step is isotropic, so e2 = −ν′e1 and σ11 = (s² + η)E′e1. Full: e2 solves
/// σ22 = (s² + η)σ⁺22 + σ⁻22 = 0 with s = s(e1, e2), by bisection between 0 and −e1 (σ22 has
/// the sign of e1 at e2 = 0 and the opposite one at e2 = −e1 for both splits), to the last
/// bit.
fn branch(m: &Material, split: Split, mode: SplitMode, e1: f64) -> (f64, f64) {
    let (g, ell, eta) = (m.toughness, m.length_scale, m.residual_stiffness);
    let phase = |psi_plus: f64| 1.0 / (1.0 + 4.0 * ell * psi_plus / g);
    match mode {
        SplitMode::Hybrid => {
            let nu = m.lambda / (m.lambda + 2.0 * m.mu);
            let s = phase(split_parts(m, split, e1, -nu * e1).0);
            (s, (s * s + eta) * m.uniaxial_modulus() * e1)
        }
        SplitMode::Full => {
            let sigma22 = |e2: f64| {
                let (psi, st) = split_parts(m, split, e1, e2);
                let s = phase(psi);
                (
                    s,
                    (s * s + eta) * st[1] + st[3],
                    (s * s + eta) * st[0] + st[2],
                )
            };
            let (mut a, mut b) = (0.0, -e1);
            let sign_a = sigma22(a).1.signum();
            assert!(sign_a != sigma22(b).1.signum(), "no bracket at e1 = {e1}");
            for _ in 0..200 {
                let mid = 0.5 * (a + b);
                if sigma22(mid).1.signum() == sign_a {
                    a = mid;
                } else {
                    b = mid;
                }
            }
            let (s, _, sigma11) = sigma22(0.5 * (a + b));
            (s, sigma11)
        }
    }
}

/// The no-split peak strain e_c = 1/sqrt(6ℓE′/G) (docs/model.md, Reference values).
fn peak_strain_no_split(m: &Material) -> f64 {
    1.0 / (6.0 * m.length_scale * m.uniaxial_modulus() / m.toughness).sqrt()
}

/// The branch's |σ11| at 2000 strains up to 40 e_c, in order.
fn scan(m: &Material, split: Split, mode: SplitMode, sign: f64) -> Vec<f64> {
    let top = 40.0 * peak_strain_no_split(m);
    (1..=2000)
        .map(|k| sign * branch(m, split, mode, sign * top * k as f64 / 2000.0).1)
        .collect()
}

/// The peak |σ11| of the branch under tension (`sign` = 1) or compression (−1), and the
/// strain where it is reached: the scan, then golden-section search to 1e-12 of the strain
/// (the peak value is then exact to far below 1e-10, the branch being smooth with a zero
/// slope there).
fn peak(m: &Material, split: Split, mode: SplitMode, sign: f64) -> (f64, f64) {
    let f = |e: f64| sign * branch(m, split, mode, sign * e).1;
    let top = 40.0 * peak_strain_no_split(m);
    let values = scan(m, split, mode, sign);
    let k = 1
        + (0..values.len())
            .max_by(|&a, &b| values[a].total_cmp(&values[b]))
            .expect("a scan");
    assert!(k < 2000, "the peak lies beyond the scan");
    let (mut a, mut b) = (top * (k - 1) as f64 / 2000.0, top * (k + 1) as f64 / 2000.0);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    while b - a > 1e-12 * b {
        let (c, d) = (b - r * (b - a), a + r * (b - a));
        if f(c) > f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    let e = 0.5 * (a + b);
    (f(e), e)
}

/// The homogeneous floe of the verification tests (1000 × 600 m on 5 × 3 cells, roller right
/// edge, natural phase condition, h = 1) with `split` in `mode`, pulled (`sign` = 1) or pushed
/// (−1) on its left edge by a traction raised in `step` steps from `start` to `max` (N/m):
/// the ramp.
fn homogeneous_ramp(
    split: Split,
    mode: SplitMode,
    sign: f64,
    start: f64,
    step: f64,
    max: f64,
) -> protocols::RampOutcome {
    let mut c = Config::default();
    c.floe.width = 1000.0;
    c.floe.height = 600.0;
    c.mesh.nx = 5;
    c.mesh.ny = 3;
    c.boundary.right = RightEdge::Roller;
    c.solver.phase_bc = PhaseBoundary::Natural;
    c.material.split = split;
    c.material.split_mode = mode;
    c.resolve();
    let mut paper = paper_problem(&c).expect("the homogeneous floe");
    paper.problem.loads = vec![Load::traction("left", [-sign, 0.0])];
    let probe: Vec<f64> = paper.probe.iter().map(|w| sign * w).collect();
    let mut solver = Staggered::new(paper.problem, SolverOptions::default()).expect("set-up");
    let options = RampOptions {
        start,
        step,
        max,
        search: Search::Ramp,
        criteria: StopCriteria::plain(1e-10, 5000),
        ..RampOptions::default()
    };
    protocols::traction_ramp(&mut solver, &probe, &options, |_, _| {}).expect("the ramp")
}

#[test]
fn homogeneous_uniaxial_branches_match_the_homogeneous_equations() {
    let m = Material::default();
    let tension_peak = m.homogeneous_peak_stress();
    // The hybrid branch in closed form (docs/model.md): in uniaxial compression tr ε < 0, so
    // Ψ⁺ = μ ε_dev:ε_dev = ½μ(1+ν′)²e² = Ψ·μ(1+ν′)²/E′ (0.714 Ψ > Ψ⁻: no reset), and the
    // peak scales by sqrt(E′/(μ(1+ν′)²)) = 1.1832 for the paper's ice: 85.45 kN/m. The full
    // volumetric–deviatoric branch has the same peak: σ22 = 0 gives σ11 = σ11 − σ22 =
    // (s²+η)·4μd with d = (e1 − e2)/2 and s = 1/(1 + 8ℓμd²/G), the hybrid's function of d
    // (there 4μ = 2E′/(1+ν′)); only the lateral strain differs.
    let nu = m.lambda / (m.lambda + 2.0 * m.mu);
    let ratio = (m.uniaxial_modulus() / (m.mu * (1.0 + nu).powi(2))).sqrt();
    let (hybrid, _) = peak(&m, Split::VolumetricDeviatoric, SplitMode::Hybrid, -1.0);
    // η = 1e-6 lowers the peak's s² + η by about η/s² = 2e-6 of the η → 0 closed form.
    assert!(
        (hybrid / (ratio * tension_peak) - 1.0).abs() < 5e-6,
        "{hybrid}"
    );
    assert!((ratio - 1.1832).abs() < 1e-4, "{ratio}");
    for split in [Split::VolumetricDeviatoric, Split::Spectral] {
        for mode in [SplitMode::Full, SplitMode::Hybrid] {
            for sign in [1.0, -1.0] {
                if split == Split::Spectral && mode == SplitMode::Full && sign < 0.0 {
                    // The compressive principal strain e1 keeps its stiffness: σ11 =
                    // (s²+η)λ⟨tr⟩₊ + λ⟨tr⟩₋ + 2μe1 with |σ11| ≥ 2μ|e1| − λ⟨tr⟩₊ growing
                    // without bound, so uniaxial compression never breaks the floe. The
                    // branch rises monotonically to 40 e_c, and the FE floe holds to
                    // 400 kN/m, 5.5 times the tensile peak.
                    let values = scan(&m, split, mode, sign);
                    assert!(values.windows(2).all(|w| w[1] > w[0]));
                    let ramp = homogeneous_ramp(split, mode, sign, 100e3, 100e3, 400e3);
                    assert_eq!(ramp.critical_load, None);
                    continue;
                }
                if split == Split::Spectral && mode == SplitMode::Hybrid && sign < 0.0 {
                    // Hybrid, uniaxial compression: e2 = −ν′e1 > 0 is the only tensile
                    // principal strain, Ψ⁺ = μν′²e1² = 0.128 Ψ < Ψ⁻ for the paper's ice, so
                    // every node is reset to s = 1 after every phase solve: no damage at any
                    // load (the closed-form peak 2.79 times the tensile one, 201.4 kN/m,
                    // would hold only without the reset).
                    let nu = m.lambda / (m.lambda + 2.0 * m.mu);
                    assert!(2.0 * m.mu * nu * nu / m.uniaxial_modulus() < 0.5);
                    let ramp = homogeneous_ramp(split, mode, sign, 100e3, 100e3, 400e3);
                    assert_eq!(ramp.critical_load, None);
                    for step in &ramp.steps {
                        assert_eq!((step.min_phase, step.max_phase), (1.0, 1.0));
                    }
                    continue;
                }
                let (peak, _) = peak(&m, split, mode, sign);
                if split == Split::VolumetricDeviatoric && sign > 0.0 {
                    // tr ε > 0 in uniaxial tension: Ψ⁺ = Ψ, the no-split branch.
                    assert!((peak / tension_peak - 1.0).abs() < 5e-6, "{mode:?}: {peak}");
                } else {
                    assert!(
                        peak > 1.05 * tension_peak,
                        "{split:?} {mode:?} {sign}: {peak}"
                    );
                }
                let start = (peak / 1e3).floor() * 1e3 - 4e3;
                let ramp = homogeneous_ramp(split, mode, sign, start, 1e3, start + 12e3);
                let breaks = (peak / 1e3).ceil() * 1e3;
                eprintln!(
                    "{split:?} {mode:?} {sign}: peak {peak}, critical {:?}",
                    ramp.critical_load
                );
                assert_eq!(
                    ramp.critical_load,
                    Some(breaks),
                    "{split:?} {mode:?} {sign}: peak {peak}"
                );
                // At the last load held the discrete state is the homogeneous one (a linear
                // u and a constant s solve both discrete equations exactly): find the
                // strain of the stable branch at that load by bisection below the peak
                // strain and compare s. The ramp stopped at max|Δs| < 1e-10 with a
                // contraction factor ≤ 0.95, so s is within 2e-9 of its fixed point; 1e-7
                // as in the verification test.
                let (held, _) = ramp.held.clone().expect("a load held");
                let record = &ramp.steps[ramp.steps.len() - 2];
                assert_eq!(record.load, Some(held));
                let (_, e_peak) = peak_strain(&m, split, mode, sign);
                let (mut lo, mut hi) = (0.0, e_peak);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if sign * branch(&m, split, mode, sign * mid).1 < held {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let (s_exact, _) = branch(&m, split, mode, sign * lo);
                assert!(
                    (record.min_phase - s_exact).abs() < 1e-7
                        && (record.max_phase - s_exact).abs() < 1e-7,
                    "{split:?} {mode:?} {sign}: s in [{}, {}] vs {s_exact}",
                    record.min_phase,
                    record.max_phase
                );
            }
        }
    }
}

fn peak_strain(m: &Material, split: Split, mode: SplitMode, sign: f64) -> (f64, f64) {
    peak(m, split, mode, sign)
}

#[test]
fn equibiaxial_strain_damages_as_without_a_split_in_tension_and_never_in_compression() {
    // u = e·x on the whole boundary of a 100 m square (6 × 6 cells), natural phase
    // condition: the discrete state is exactly homogeneous, ε = e I. Then Ψ⁺ = Ψ = 2(λ+μ)e²
    // in tension with either split (material's unit test), so s = 1/(1 + 4ℓΨ/G) as without
    // a split; in compression Ψ⁺ = 0, so s = 1 (the phase equation's solution is 1 exactly,
    // up to the CG's round-off: 1e-12).
    for split in [Split::None, Split::VolumetricDeviatoric, Split::Spectral] {
        for mode in [SplitMode::Full, SplitMode::Hybrid] {
            for e in [1e-5, 4e-5, -1e-5, -1e-3] {
                let mesh = Mesh::rectangle(100.0, 100.0, 6, 6, Diagonal::Right);
                let material = Material {
                    split,
                    split_mode: mode,
                    ..Material::default()
                };
                let boundary: Vec<usize> = (0..mesh.node_count())
                    .filter(|&k| {
                        let [x, y] = mesh.nodes()[k];
                        x.min(y) < 1e-9 || x.max(y) > 100.0 - 1e-9
                    })
                    .collect();
                let nodes = mesh.nodes().to_vec();
                let mut problem =
                    Problem::new(mesh, Thickness::uniform(1.0), material).model(ModelOptions {
                        phase_boundary: PhaseBoundary::Natural,
                        phase_mass: PhaseMass::Consistent,
                    });
                for &k in &boundary {
                    for (c, comp) in [(0, Component::X), (1, Component::Y)] {
                        problem =
                            problem.dirichlet(Dirichlet::nodes(vec![k], comp, e * nodes[k][c]));
                    }
                }
                let mut solver = Staggered::new(problem, SolverOptions::default()).expect("set-up");
                let criteria = StopCriteria::plain(1e-12, 500);
                let outcome = solver.minimise(criteria, |_| false).expect("minimise");
                assert!(outcome.converged, "{split:?} {mode:?} {e}");
                let psi = 2.0 * (material.lambda + material.mu) * e * e;
                let exact = if e > 0.0 || split == Split::None {
                    1.0 / (1.0 + 4.0 * material.length_scale * psi / material.toughness)
                } else {
                    1.0
                };
                // Tension: s converged to 1e-12 per iteration with contraction factors well
                // below 1 at these strains: 1e-9. Compression: s = 1 solves the phase
                // equation with a zero residual, so the CG never moves it: round-off only.
                let tolerance = if exact == 1.0 { 1e-14 } else { 1e-9 };
                for &s in solver.phase_field() {
                    assert!(
                        (s - exact).abs() < tolerance,
                        "{split:?} {mode:?} e = {e}: s = {s} vs {exact}"
                    );
                }
            }
        }
    }
}

/// The critical load (N/m) of the 200 m floe on 10 m cells with a 0.2 m line across it,
/// clamped on the right and pulled (`sign` = 1) or pushed (−1) on the left by a traction
/// ramp of 10 kN/m steps, with `split` in `mode`.
fn line_floe_critical(split: Split, mode: SplitMode, sign: f64) -> Option<f64> {
    let mut c = Config::default();
    c.floe.width = 200.0;
    c.floe.height = 200.0;
    c.mesh.nx = 20;
    c.mesh.ny = 20;
    c.thickness.kind = ThicknessKind::Line;
    c.material.split = split;
    c.material.split_mode = mode;
    c.resolve();
    let mut paper = paper_problem(&c).expect("the line floe");
    paper.problem.loads = vec![Load::traction("left", [-sign, 0.0])];
    let probe: Vec<f64> = paper.probe.iter().map(|w| sign * w).collect();
    let mut solver = Staggered::new(paper.problem, SolverOptions::default()).expect("set-up");
    let mut options = RampOptions {
        start: 50e3,
        step: 5e3,
        max: 200e3,
        criteria: StopCriteria::plain(1e-5, 5000),
        ..RampOptions::default()
    };
    // Broken when the crack has run across: min s < 1e-3 and max|u| > 0.1 m (the intact floe
    // moves 2 mm at 60 kN/m, a cracked one 0.3 to 0.8 m). The paper's 1 m waits for the
    // broken floe's residual stiffness to give way, which the split changes (its crack
    // band keeps Ψ⁻) and which is not the question here.
    options.fracture.min_displacement = 0.1;
    protocols::traction_ramp(&mut solver, &probe, &options, |_, _| {})
        .expect("the ramp")
        .critical_load
}

#[test]
fn compression_differs_from_tension_only_with_a_split() {
    // Without a split u → −u is an exact symmetry (Ψ(−ε) = Ψ(ε), a linear u-step): the same
    // critical load (measured 65 kN/m). With one, compression breaks later or not at all
    // (measured: 65 kN/m in tension for all four; in compression 85 kN/m with the
    // volumetric–deviatoric split in both modes, no break up to 200 kN/m with the spectral).
    let tension = line_floe_critical(Split::None, SplitMode::Full, 1.0);
    let compression = line_floe_critical(Split::None, SplitMode::Full, -1.0);
    assert!(tension.is_some());
    assert_eq!(tension, compression);
    for split in [Split::VolumetricDeviatoric, Split::Spectral] {
        for mode in [SplitMode::Full, SplitMode::Hybrid] {
            let t = line_floe_critical(split, mode, 1.0).expect("tension breaks the floe");
            let c = line_floe_critical(split, mode, -1.0);
            assert!(c.is_none_or(|c| c > t), "{split:?} {mode:?}: {t} vs {c:?}");
        }
    }
}

/// Runs the CLI with `args` and checks exit status 2 and a message naming every string of
/// `names`.
fn refused(args: &[&str], names: &[&str]) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let out = dir.path().join("out");
    let mut full = vec!["run", "--quiet", "--out", out.to_str().expect("UTF-8")];
    full.extend_from_slice(args);
    let r = floecrack(&full);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{args:?}: {stderr}");
    for name in names {
        assert!(stderr.contains(name), "{args:?}: no `{name}` in {stderr}");
    }
    assert!(!out.join("summary.json").exists());
}

#[test]
fn bad_split_settings_exit_with_status_2_naming_the_key_and_value() {
    refused(
        &["--set", "material.split=tension"],
        &["material.split", "tension"],
    );
    refused(
        &["--set", "material.split_mode=partial"],
        &["material.split_mode", "partial"],
    );
    refused(
        &[
            "--set",
            "material.split=spectral",
            "--set",
            "material.psi=paper-literal",
        ],
        &[
            "material.split",
            "material.psi",
            "spectral",
            "paper-literal",
        ],
    );
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, "[material]\nsplit = \"volumetric\"\n").expect("a file");
    refused(
        &[path.to_str().expect("UTF-8")],
        &["split", "volumetric", "line 2"],
    );
}

#[test]
fn the_total_potential_never_increases_with_the_full_split() {
    // The full split's half-steps minimise one energy: Newton with a line search in u
    // (converged to 1e-11 of max|u|), the linear phase equation with Ψ⁺ in s, and Π is the
    // same energy (post::elastic_energy). So Π falls over every half-step up to round-off
    // and the Newton tolerance, far below 1e-10 of max|Π| (as the paper model's test).
    for split in [Split::VolumetricDeviatoric, Split::Spectral] {
        let mut solver = sheared_floe(split, SplitMode::Full, SolverOptions::plain());
        let mut pi = vec![solver.total_potential()];
        for _ in 0..30 {
            solver.solve_displacement().expect("u");
            pi.push(solver.total_potential());
            solver.solve_phase().expect("s");
            pi.push(solver.total_potential());
        }
        let scale = pi.iter().fold(0.0f64, |m, p| m.max(p.abs()));
        for (k, w) in pi.windows(2).enumerate() {
            assert!(
                w[1] <= w[0] + 1e-10 * scale,
                "{split:?} half-step {k}: {} -> {}",
                w[0],
                w[1]
            );
        }
        assert!(pi[pi.len() - 1] < pi[1] - 1e-3 * scale, "{split:?}: {pi:?}");
        // The element stress is the split's, w⁺σ⁺ + w⁻σ⁻ per area: Ψ± are homogeneous of
        // degree 2 in ε, so σ±:ε = 2Ψ± (Euler) and ½∫σ:ε is the elastic energy to
        // round-off. The isotropic (s²+η)σ would give ∫(s²+η)Ψ instead, short by the
        // undegraded Ψ⁻ of the damaged band.
        let fields = floecrack::post::element_fields(solver.discretisation(), solver.state());
        let mesh = solver.mesh();
        let el = solver.elements();
        let mut work = 0.0;
        for (t, nodes) in mesh.triangles().iter().enumerate() {
            let e = el.strain(t, *nodes, solver.displacement());
            let st = fields.stress[t];
            work += el.area[t] * (st[0] * e[0] + st[1] * e[1] + 2.0 * st[2] * e[2]);
        }
        let energy = solver.elastic_energy();
        assert!(
            (0.5 * work / energy - 1.0).abs() < 1e-10,
            "{split:?}: {} vs {energy}",
            0.5 * work
        );
    }
}
