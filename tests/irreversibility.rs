//! AT1, the irreversibility constraints and the toughness scaling against exact solutions
//! (docs/model.md, AT1, Irreversibility, Toughness scaling): the homogeneous uniaxial floe (roller
//! right edge, natural phase condition: the discrete state is exactly homogeneous on any
//! mesh, so a coarse one suffices), and a thin-line floe loaded, unloaded and reloaded.

use floecrack::io::config::{
    Config, Diagonal, FractureModel, Irreversibility, LoadingKind, PhaseBoundary, RightEdge,
    ThicknessKind, ToughnessScaling,
};
use floecrack::mesh::Mesh;
use floecrack::physics::material::Material;
use floecrack::physics::thickness::Thickness;
use floecrack::post;
use floecrack::problem::{Component, Dirichlet, Load, ModelOptions, PhaseMass, Problem};
use floecrack::protocols::{self, RampOptions, Search};
use floecrack::solver::{SolverOptions, Staggered, StopCriteria};
use floecrack::study::experiment::{Floe, paper_problem};

const WIDTH: f64 = 1000.0;
const HEIGHT: f64 = 600.0;

/// Converged to max|Δs| < 1e-10: the homogeneous iterations reach their fixed point in one or
/// two steps, so this only sets the linear solves' tolerance (1e-13).
const TIGHT: StopCriteria = StopCriteria::plain(1e-10, 200);

/// How the left edge of the homogeneous floe is loaded at load factor 1.
#[derive(Clone, Copy)]
enum Left {
    /// u1 held at this value (m), scaled by the load factor.
    Displacement(f64),
    /// A unit traction along −x (the load factor is L in N/m).
    Traction,
}

/// The homogeneous floe (1000 m × 600 m, 5 × 3 cells) of uniform thickness `h0`.
fn homogeneous(material: Material, h0: f64, left: Left) -> Problem {
    let mesh = Mesh::rectangle(WIDTH, HEIGHT, 5, 3, Diagonal::Right);
    let right = mesh.patch_nodes("right").expect("a right edge");
    let lowest = *right
        .iter()
        .min_by(|&&a, &&b| mesh.nodes()[a][1].total_cmp(&mesh.nodes()[b][1]))
        .expect("a node");
    let problem = Problem::new(mesh, Thickness::uniform(h0), material)
        .model(ModelOptions {
            phase_boundary: PhaseBoundary::Natural,
            phase_mass: PhaseMass::Consistent,
        })
        .dirichlet(Dirichlet::patch("right", Component::X, 0.0))
        .dirichlet(Dirichlet::nodes(vec![lowest], Component::Y, 0.0));
    match left {
        Left::Displacement(u) => {
            problem.dirichlet(Dirichlet::patch("left", Component::X, u).scaled())
        }
        Left::Traction => problem.load(Load::traction("left", [-1.0, 0.0])),
    }
}

fn at1() -> Material {
    Material {
        model: FractureModel::At1,
        ..Material::default()
    }
}

fn with(irreversibility: Irreversibility) -> SolverOptions {
    SolverOptions {
        irreversibility,
        ..SolverOptions::default()
    }
}

/// The membrane stress the floe carries through its left edge, N/m.
fn stress(solver: &Staggered) -> f64 {
    let left = solver.mesh().patch_nodes("left").expect("a left edge");
    let w = post::node_weights(solver.mesh().node_count(), &left, [-1.0, 0.0]);
    post::elastic_force(solver.discretisation(), solver.state(), &w) / HEIGHT
}

/// The AT1 onset strain of uniaxial stress, e_c = sqrt(3G/(8ℓ₀hE′)), ℓ₀ = 2ℓ: h·Ψ =
/// ½hE′e² reaches 3G/(16ℓ₀) there (docs/model.md, AT1).
fn at1_onset_strain(m: &Material, h0: f64) -> f64 {
    (3.0 * m.toughness / (8.0 * 2.0 * m.length_scale * h0 * m.uniaxial_modulus())).sqrt()
}

#[test]
fn at1_homogeneous_floe_follows_the_exact_branch() {
    // Below the onset the bound s ≤ 1 is active (the unconstrained s would exceed 1), so s is
    // exactly 1; above it s = 3G/(16ℓ₀hΨ) = (e_c/e)² and σ = (s² + η)hE′e (docs/model.md, AT1).
    let material = at1();
    let (e_modulus, g, l0, eta) = (
        material.uniaxial_modulus(),
        material.toughness,
        2.0 * material.length_scale,
        material.residual_stiffness,
    );
    let e_c = at1_onset_strain(&material, 1.0);
    // The onset stress the issue quotes, 136.2 kN/m, to its four digits.
    assert!((e_modulus * e_c / 136.2e3 - 1.0).abs() < 5e-4);
    for factor in [0.5, 0.999, 1.5, 2.0, 4.0] {
        let e = factor * e_c;
        let problem = homogeneous(material, 1.0, Left::Displacement(-e * WIDTH));
        let mut solver = Staggered::new(problem, SolverOptions::default()).unwrap();
        solver.set_load_factor(1.0);
        let outcome = solver.minimise(TIGHT, |_| false).unwrap();
        assert!(outcome.converged);
        let s_exact = (1.0 / (factor * factor)).min(1.0);
        for &s in solver.phase_field() {
            // Exactly 1 on the elastic stage (the bound holds the value itself); beyond it
            // only the linear tolerance 1e-13 and round-off separate s from the branch.
            if factor < 1.0 {
                assert_eq!(s, 1.0, "e = {factor} e_c");
            } else {
                assert!(
                    (s - s_exact).abs() < 1e-9,
                    "e = {factor} e_c: {s} vs {s_exact}"
                );
            }
        }
        let sigma_exact = (s_exact * s_exact + eta) * e_modulus * e;
        assert!(
            (stress(&solver) / sigma_exact - 1.0).abs() < 1e-8,
            "e = {factor} e_c: {} vs {sigma_exact}",
            stress(&solver)
        );
        // The AT1 surface energy of a uniform s: (3G/8)(1 − s)/ℓ₀ per unit area.
        let surface = 3.0 * g / 8.0 * (1.0 - s_exact) / l0 * WIDTH * HEIGHT;
        assert!(
            (solver.surface_energy() - surface).abs() <= 1e-8 * surface.max(1.0),
            "e = {factor} e_c: {} vs {surface}",
            solver.surface_energy()
        );
    }
}

/// The homogeneous floe of the verification tests as a configuration: roller right edge,
/// natural phase condition, 5 × 3 cells, a traction ramp from `start` in steps of `step`.
fn homogeneous_config(h0: f64, start: f64, step: f64, max: f64) -> Config {
    let mut c = Config::default();
    c.floe.width = WIDTH;
    c.floe.height = HEIGHT;
    c.mesh.nx = 5;
    c.mesh.ny = 3;
    c.boundary.right = RightEdge::Roller;
    c.solver.phase_bc = PhaseBoundary::Natural;
    c.solver.tolerance = 1e-10;
    c.thickness.value = h0;
    c.loading.start = start;
    c.loading.step = step;
    c.loading.max = max;
    c.resolve();
    c
}

#[test]
fn at1_ramp_holds_at_136_and_breaks_at_137_kn_per_m() {
    let mut c = homogeneous_config(1.0, 120e3, 1e3, 145e3);
    c.material.model = FractureModel::At1;
    let mut floe = Floe::new(&c).unwrap();
    // The elastic check's onset (its own formula) lies in the bracket the phase step gives.
    let onset = floe.check_elastic().unwrap().onset_load_factor;
    assert!(136e3 < onset && onset < 137e3, "{onset}");
    let mut floe = Floe::new(&c).unwrap();
    let report = floe.run(|_, _| {}).unwrap();
    assert_eq!(report.critical_load, Some(137e3));
    // On the elastic stage the bound s ≤ 1 is active everywhere: no damage at all, s = 1
    // exactly (not merely to the tolerance) at every load held.
    for step in &report.steps[..report.steps.len() - 1] {
        assert!(step.load < Some(137e3) && !step.fractured);
        assert_eq!((step.min_phase, step.max_phase), (1.0, 1.0), "{step:?}");
        assert_eq!(step.surface_energy, 0.0);
    }
    // The same floe with AT2 damages from the first load on (s < 1 at 120 kN/m: above its
    // own peak of 72.22 kN/m it breaks at once).
    c.material.model = FractureModel::At2;
    let report = Floe::new(&c).unwrap().run(|_, _| {}).unwrap();
    assert_eq!(report.critical_load, Some(120e3));
}

#[test]
fn thickness_scaled_toughness_moves_the_peak_from_root_h_to_h() {
    // AT2's homogeneous peak is (9/16)·sqrt(hE′G/(6ℓ)): with G fixed √h times the h = 1
    // peak of 72.22 kN/m, with G = G_ref·h/h_ref h times it. At h = 0.25: 36.11 and
    // 18.06 kN/m, bracketed by a 0.5 kN/m ramp (docs/model.md, Toughness scaling).
    let peak = Material::default().homogeneous_peak_stress();
    for (scaling, expected, holds, breaks) in [
        (ToughnessScaling::None, peak * 0.5, 36.0e3, 36.5e3),
        (ToughnessScaling::Thickness, peak * 0.25, 18.0e3, 18.5e3),
    ] {
        assert!(
            holds < expected && expected < breaks,
            "{scaling:?}: {expected}"
        );
        let mut c = homogeneous_config(0.25, breaks - 4e3, 0.5e3, breaks + 4e3);
        c.material.toughness_scaling = scaling;
        let report = Floe::new(&c).unwrap().run(|_, _| {}).unwrap();
        assert_eq!(report.critical_load, Some(breaks), "{scaling:?}");
        let last = &report.steps[report.steps.len() - 2];
        assert_eq!(last.load, Some(holds));
    }
    // AT1: the onset sqrt(3G_t·hE′/(8ℓ₀)) becomes h·136.2 = 34.04 kN/m (η moves it by 1e-6).
    let onset = 0.25 * at1_onset_stress(&Material::default(), 10.0, 1.0);
    assert!(34.0e3 < onset && onset < 34.5e3, "{onset}");
    let mut c = homogeneous_config(0.25, 31e3, 0.5e3, 38e3);
    c.material.model = FractureModel::At1;
    c.material.toughness_scaling = ToughnessScaling::Thickness;
    let report = Floe::new(&c).unwrap().run(|_, _| {}).unwrap();
    assert_eq!(report.critical_load, Some(34.5e3));
    // A reference thickness of 0.25 m makes G_t = G at h = 0.25: the unscaled peak again.
    let mut c = homogeneous_config(0.25, 32.5e3, 0.5e3, 40e3);
    c.material.toughness_scaling = ToughnessScaling::Thickness;
    c.material.reference_thickness = 0.25;
    let report = Floe::new(&c).unwrap().run(|_, _| {}).unwrap();
    assert_eq!(report.critical_load, Some(36.5e3));
}

/// Damages the homogeneous floe under displacement control at strain `e1`, unloads it to
/// zero (both steps committed) and returns s after each, then reloads it under traction from
/// that snapshot with a 1 kN/m ramp and returns the critical load.
fn cycle(material: Material, irreversibility: Irreversibility, e1: f64) -> (f64, f64, f64) {
    let options = with(irreversibility);
    let problem = homogeneous(material, 1.0, Left::Displacement(-e1 * WIDTH));
    let mut solver = Staggered::new(problem, options).unwrap();
    let mut s_after = [0.0; 2];
    for (k, factor) in [1.0, 0.0].into_iter().enumerate() {
        solver.set_load_factor(factor);
        assert!(solver.minimise(TIGHT, |_| false).unwrap().converged);
        solver.commit();
        let (lo, hi) = solver.phase_range();
        // Homogeneous: one value everywhere.
        assert!(hi - lo < 1e-12, "s in [{lo}, {hi}]");
        s_after[k] = lo;
    }
    let snapshot = solver.snapshot();
    let mut traction = Staggered::new(homogeneous(material, 1.0, Left::Traction), options).unwrap();
    traction.restore(&snapshot);
    let options = RampOptions {
        start: 1e3,
        step: 1e3,
        max: 200e3,
        search: Search::Ramp,
        criteria: TIGHT,
        ..RampOptions::default()
    };
    let probe = vec![0.0; 2 * traction.mesh().node_count()];
    let ramp = protocols::traction_ramp(&mut traction, &probe, &options, |_, _| {}).unwrap();
    (
        s_after[0],
        s_after[1],
        ramp.critical_load.expect("it breaks"),
    )
}

#[test]
fn a_damaged_homogeneous_floe_stays_damaged_and_breaks_lower_on_reload() {
    let eta = Material::default().residual_stiffness;
    // AT1 at e1 = 2e_c: s1 = (e_c/e1)² = 1/4. On reload under traction with H (or the
    // bound) from e1, s stays 1/4 until the strain passes e1, i.e. up to
    // L1 = (s1² + η)E′e1 = σ_c/8 = 17.02 kN/m; beyond it the branch softens and the floe
    // breaks: at 18 kN/m. Healed (none) it breaks at σ_c = 136.2 kN/m, at 137.
    let m1 = at1();
    let e_c = at1_onset_strain(&m1, 1.0);
    let l1 = (1.0 / 16.0 + eta) * m1.uniaxial_modulus() * 2.0 * e_c;
    assert!(17e3 < l1 && l1 < 18e3, "{l1}");
    // AT2 at e1 = 2e_peak with e_peak² = G/(6ℓE′): s1 = 1/(1 + 2ℓE′e1²/G) = 3/7, and the
    // reload breaks past L1 = (s1² + η)E′e1 = 47.16 kN/m, at 48; healed at 73.
    let m2 = Material::default();
    let e_peak = (m2.toughness / (6.0 * m2.length_scale * m2.uniaxial_modulus())).sqrt();
    let l2 = ((3.0f64 / 7.0).powi(2) + eta) * m2.uniaxial_modulus() * 2.0 * e_peak;
    assert!(47e3 < l2 && l2 < 48e3, "{l2}");
    for (material, e1, s1, breaks_damaged, breaks_healed) in [
        (m1, 2.0 * e_c, 0.25, 18e3, 137e3),
        (m2, 2.0 * e_peak, 3.0 / 7.0, 48e3, 73e3),
    ] {
        for irreversibility in [Irreversibility::History, Irreversibility::Bound] {
            let (loaded, unloaded, critical) = cycle(material, irreversibility, e1);
            let case = format!("{:?} {irreversibility:?}", material.model);
            // The homogeneous phase solve is exact to the linear tolerance (1e-13).
            assert!((loaded - s1).abs() < 1e-9, "{case}: {loaded} vs {s1}");
            // The crack stays: with the bound s is held at the committed value itself;
            // with the history field it solves the same equation as at e1.
            match irreversibility {
                Irreversibility::Bound => assert_eq!(unloaded, loaded, "{case}"),
                _ => assert!((unloaded - loaded).abs() < 1e-9, "{case}: {unloaded}"),
            }
            assert_eq!(critical, breaks_damaged, "{case}");
        }
        // Without irreversibility (the paper's model) the floe heals completely at zero
        // load (Ψ = 0 makes s ≡ 1 the exact minimiser) and breaks at the intact peak.
        let (loaded, unloaded, critical) = cycle(material, Irreversibility::None, e1);
        assert!((loaded - s1).abs() < 1e-9);
        assert!(
            (unloaded - 1.0).abs() < 1e-9,
            "{:?}: {unloaded}",
            material.model
        );
        assert_eq!(critical, breaks_healed, "{:?}", material.model);
    }
}

/// The thin-line floe (200 m, 10 m cells, a vertical 0.2 m line) under a scaled tension
/// D = 4e-3 m at load factor 1, with the phase-field mass `mass`.
fn line_floe(irreversibility: Irreversibility, mass: PhaseMass) -> (Staggered, Vec<f64>) {
    let mut c = Config::default();
    c.floe.width = 200.0;
    c.floe.height = 200.0;
    c.mesh.nx = 20;
    c.mesh.ny = 20;
    c.thickness.kind = ThicknessKind::Line;
    c.thickness.height = 0.2;
    c.loading.kind = LoadingKind::Tension;
    c.loading.displacement = Some(4e-3);
    c.solver.phase_mass = mass;
    c.resolve();
    let mut paper = paper_problem(&c).expect("the paper's problem");
    let last = paper.problem.dirichlet.len() - 1;
    paper.problem.dirichlet[last].scaled = true;
    let solver = Staggered::new(paper.problem, with(irreversibility)).expect("set-up");
    (solver, paper.probe)
}

/// What [`cycle_line`] measured at each accepted step.
struct LineCycle {
    /// The force through the left edge, N.
    reactions: Vec<f64>,
    /// The largest rise of s at a node from one accepted step to the next, over the whole
    /// cycle and over the unloading and reloading only (after the first loading's end).
    rise: f64,
    rise_after_peak: f64,
    /// max |s − 1| at zero load.
    unloaded_damage: f64,
}

/// The load factors of the line floe's cycle: the crack forms between 0.25 and 0.5 (the
/// force drops from 8.6 MN to 2.7 MN), grows to 1, the floe is unloaded to 0 and reloaded.
const CYCLE: [f64; 9] = [0.25, 0.5, 0.75, 1.0, 0.0, 0.25, 0.5, 0.75, 1.0];

/// Runs the line floe through [`CYCLE`], each step converged to ϵ = 1e-7 and committed.
fn cycle_line(irreversibility: Irreversibility, mass: PhaseMass) -> LineCycle {
    let criteria = StopCriteria::plain(1e-7, 5000);
    let (mut solver, probe) = line_floe(irreversibility, mass);
    let mut previous = solver.phase_field().to_vec();
    let mut out = LineCycle {
        reactions: Vec::new(),
        rise: 0.0,
        rise_after_peak: 0.0,
        unloaded_damage: 0.0,
    };
    for (k, &m) in CYCLE.iter().enumerate() {
        solver.set_load_factor(m);
        let outcome = solver.minimise(criteria, |_| false).unwrap();
        assert!(outcome.converged, "{irreversibility:?} step {k}");
        solver.commit();
        out.reactions.push(post::elastic_force(
            solver.discretisation(),
            solver.state(),
            &probe,
        ));
        for (now, before) in solver.phase_field().iter().zip(&previous) {
            out.rise = out.rise.max(now - before);
            if k > 3 {
                out.rise_after_peak = out.rise_after_peak.max(now - before);
            }
        }
        if m == 0.0 {
            out.unloaded_damage = solver
                .phase_field()
                .iter()
                .fold(0.0, |d, s| d.max((s - 1.0).abs()));
        }
        previous.copy_from_slice(solver.phase_field());
    }
    out
}

#[test]
fn thin_line_crack_stays_through_unloading() {
    // Without irreversibility (the paper's model) the floe heals at zero load (Ψ = 0: s ≡ 1
    // is the exact minimiser; measured 5e-11) and the reload repeats the first loading:
    // every step is the same computation from the same (intact) state, to ϵ.
    let none = cycle_line(Irreversibility::None, PhaseMass::Consistent);
    assert!(none.unloaded_damage < 1e-8, "{}", none.unloaded_damage);
    for k in 0..4 {
        let (first, again) = (none.reactions[k], none.reactions[k + 5]);
        assert!(
            (again / first - 1.0).abs() < 1e-6,
            "{k}: {first} vs {again}"
        );
    }
    let first_peak = none.reactions[0];
    for (irreversibility, mass) in [
        (Irreversibility::Bound, PhaseMass::Consistent),
        (Irreversibility::History, PhaseMass::Lumped),
        (Irreversibility::History, PhaseMass::Consistent),
    ] {
        let run = cycle_line(irreversibility, mass);
        let case = format!("{irreversibility:?} {mass:?}");
        // The crack stays: at zero load s is far from 1 (the line is broken through).
        assert!(run.unloaded_damage > 0.9, "{case}: {}", run.unloaded_damage);
        match (irreversibility, mass) {
            // The bound holds s ≤ s_committed exactly: s never rises, not even by round-off.
            (Irreversibility::Bound, _) => assert_eq!(run.rise, 0.0, "{case}"),
            // With the lumped mass the phase matrix is an M-matrix (docs/model.md): s decreases
            // as H grows, so s can rise only by the iteration error, ϵ·ρ/(1 − ρ) with
            // ϵ = 1e-7 (1e-5 leaves room for contraction factors up to 0.99).
            (_, PhaseMass::Lumped) => assert!(run.rise < 1e-5, "{case}: {}", run.rise),
            // With the consistent mass H is monotone but s is not: as the crack forms, the
            // overshoot s > 1 beside it (docs/model.md) raises s at nearby nodes (measured
            // 0.23). Once H stops growing, s is the same solve again: no rise beyond ϵ.
            _ => {
                assert!(run.rise > 0.01, "{case}: {}", run.rise);
                assert!(
                    run.rise_after_peak < 1e-5,
                    "{case}: {}",
                    run.rise_after_peak
                );
            }
        }
        // The reload is elastic with the committed damage: the force grows linearly with the
        // load factor (to the solver's ϵ) up to the largest earlier load, and stays far below
        // the first loading's peak: the damaged floe breaks at a lower load.
        let unit = run.reactions[5] / 0.25;
        for (k, m) in [(6, 0.5), (7, 0.75)] {
            assert!(
                (run.reactions[k] / (unit * m) - 1.0).abs() < 1e-4,
                "{case}: {:?}",
                run.reactions
            );
        }
        let reload_peak = run.reactions[5..].iter().fold(0.0f64, |a, &b| a.max(b));
        assert!(
            reload_peak < 0.5 * first_peak,
            "{case}: {reload_peak} vs {first_peak}"
        );
        assert!(run.reactions[5] < 0.1 * first_peak, "{case}");
    }
}

/// The closed-form AT1 onset traction of uniform ice of thickness h0 with toughness G_t:
/// σ_c = sqrt(3G_t·h0E′/(8ℓ₀)), ℓ₀ = 2ℓ (docs/model.md, AT1).
fn at1_onset_stress(m: &Material, g_t: f64, h0: f64) -> f64 {
    (3.0 * g_t * h0 * m.uniaxial_modulus() / (8.0 * 2.0 * m.length_scale)).sqrt()
}

#[test]
fn elastic_check_matches_the_closed_form_on_the_homogeneous_floe() {
    let m = Material::default();
    // (model, h0, scaling, onset traction): G_t = G, or G·h0/h_ref with h_ref = 1 m.
    for (model, h0, scaling, g_t) in [
        (FractureModel::At1, 1.0, ToughnessScaling::None, m.toughness),
        (FractureModel::At2, 1.0, ToughnessScaling::None, m.toughness),
        (
            FractureModel::At1,
            0.25,
            ToughnessScaling::None,
            m.toughness,
        ),
        (
            FractureModel::At1,
            0.25,
            ToughnessScaling::Thickness,
            0.25 * m.toughness,
        ),
    ] {
        let mut c = homogeneous_config(h0, 5e3, 5e3, 100e3);
        c.material.model = model;
        c.material.toughness_scaling = scaling;
        let mut floe = Floe::new(&c).unwrap();
        let check = floe.check_elastic().unwrap();
        // The intact stiffness is (1 + η)h0E′ (s = 1 in s² + η), so the onset traction of the
        // discrete model is (1 + η)σ_c.
        let sigma_c = at1_onset_stress(&m, g_t, h0) * (1.0 + m.residual_stiffness);
        // The unit traction's state is exactly homogeneous: h·Ψ = 1/(2(1 + η)²h0E′) in every
        // element, so only round-off and the elastic solve's tolerance (1e-11) separate the
        // ratio from 1/σ_c².
        let case = format!("{model:?} h0 = {h0} {scaling:?}");
        assert!(
            (check.onset_load_factor / sigma_c - 1.0).abs() < 1e-6,
            "{case}: {check:?}"
        );
        assert!(
            (check.ratio * sigma_c * sigma_c - 1.0).abs() < 1e-6,
            "{case}"
        );
        assert_eq!(check.model, model);
        // No staggered solve: the solver holds the intact elastic state.
        assert_eq!(floe.solver().phase_range(), (1.0, 1.0));
    }
    // The numbers the issue quotes: 136.2 kN/m at h = 1, and h·136.2 with scaled toughness.
    assert!((at1_onset_stress(&m, m.toughness, 1.0) / 136.2e3 - 1.0).abs() < 5e-4);
}

#[test]
fn elastic_check_finds_the_thin_line() {
    // A vertical 0.5 m line through the centre of a 200 m floe on rollers: the membrane
    // force N is nearly uniform across the line, and h·Ψ = N²/(2hE′) is largest where h is
    // smallest, on the line (its full-depth core is |x − 100| ≤ d_m = 5 m).
    let mut c = homogeneous_config(1.0, 5e3, 5e3, 100e3);
    c.floe.width = 200.0;
    c.floe.height = 200.0;
    c.mesh.nx = 40;
    c.mesh.ny = 40;
    c.thickness.kind = ThicknessKind::Line;
    c.thickness.height = 0.5;
    c.thickness.center = None;
    c.thickness.length = None;
    c.resolve();
    c.material.model = FractureModel::At1;
    let mut floe = Floe::new(&c).unwrap();
    let check = floe.check_elastic().unwrap();
    assert!((check.point[0] - 100.0).abs() <= 5.0, "{check:?}");
    // Thin ice lowers the onset below the uniform floe's σ_c = 136.2 kN/m towards
    // √0.5·σ_c = 96.3 kN/m (the P1 band's mean thickness is a little above 0.5 m).
    let m = Material::default();
    let uniform = at1_onset_stress(&m, m.toughness, 1.0);
    let thin = at1_onset_stress(&m, m.toughness, 0.5);
    assert!(
        check.onset_load_factor < uniform && check.onset_load_factor > thin,
        "{check:?}"
    );
}

mod common;

#[test]
fn check_elastic_flag_reports_on_stdout_and_in_check_json() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let output = common::floecrack([
        "run",
        "--check-elastic",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "mesh.nx=5",
        "--set",
        "mesh.ny=3",
        "--set",
        "floe.height=600",
        "--set",
        "boundary.right=\"roller\"",
        "--set",
        "solver.phase_bc=\"natural\"",
        "--set",
        "material.model=\"at1\"",
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{output:?}");
    assert!(stdout.contains("elastic check"), "{stdout}");
    let text = std::fs::read_to_string(out.join("check.json")).expect("check.json");
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let m = Material::default();
    let sigma_c = at1_onset_stress(&m, m.toughness, 1.0) * (1.0 + m.residual_stiffness);
    let factor = json["onset_load_factor"].as_f64().unwrap();
    assert!((factor / sigma_c - 1.0).abs() < 1e-6, "{json}");
    assert!((json["ratio"].as_f64().unwrap() * sigma_c * sigma_c - 1.0).abs() < 1e-6);
    assert_eq!(json["model"], "at1");
    assert!(json["element"].is_u64() && json["point"].is_array());
    // The load factor is printed to seven digits.
    assert!(stdout.contains(&format!("{factor:.6e}")), "{stdout}");
    // No staggered solve, so no run outputs.
    assert!(!out.join("summary.json").exists());
    // AT2 reports AT1's numbers and says so.
    let output = common::floecrack([
        "run",
        "--check-elastic",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "mesh.nx=5",
        "--set",
        "mesh.ny=3",
    ]);
    assert!(output.status.success());
    assert!(String::from_utf8_lossy(&output.stdout).contains("no elastic threshold"));
    let text = std::fs::read_to_string(out.join("check.json")).expect("check.json");
    assert!(text.contains("\"model\": \"at2\"") && text.contains("no elastic threshold"));
}

#[test]
fn bad_values_of_the_new_keys_exit_2_naming_key_and_value() {
    for (set, key, value) in [
        ("material.model=\"at3\"", "material.model", "at3"),
        (
            "solver.irreversibility=\"forever\"",
            "solver.irreversibility",
            "forever",
        ),
        (
            "material.toughness_scaling=\"area\"",
            "material.toughness_scaling",
            "area",
        ),
        (
            "material.reference_thickness=0",
            "material.reference_thickness",
            "0",
        ),
        (
            "material.reference_thickness=-2",
            "material.reference_thickness",
            "-2",
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let output = common::floecrack([
            "run",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
            "--set",
            set,
        ]);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{set}: {stderr}");
        assert!(
            stderr.contains(key) && stderr.contains(value),
            "{set}: {stderr}"
        );
        assert!(!out.join("summary.json").exists());
    }
    // Good values are accepted and kept in the resolved configuration.
    let config = Config::load(
        None,
        &[
            "material.model=\"at1\"".to_string(),
            "solver.irreversibility=\"bound\"".to_string(),
            "material.toughness_scaling=\"thickness\"".to_string(),
            "material.reference_thickness=2".to_string(),
        ],
    )
    .unwrap();
    assert_eq!(config.material.model, FractureModel::At1);
    assert_eq!(config.solver.irreversibility, Irreversibility::Bound);
    assert_eq!(
        config.material.toughness_scaling,
        ToughnessScaling::Thickness
    );
    assert_eq!(config.material.reference_thickness, 2.0);
    let again: Config = toml::from_str(&config.to_toml()).unwrap();
    assert_eq!(again, config);
    // AT1's band is twice as wide: the default smallest fragment on 1 m cells is (2·4ℓ)²
    // instead of AT2's (2·2ℓ)².
    assert_eq!(config.fragment_options(1.0).min_fragment_area, 64.0);
    assert_eq!(
        Config::default().fragment_options(1.0).min_fragment_area,
        16.0
    );
}

#[test]
fn a_settled_crack_keeps_the_bound_of_the_last_load_held() {
    // The traction ramp on the thin-line floe with the bound, then the settled crack
    // (docs/model.md, Settled cracks): settle builds a new solver, which must start from the held
    // snapshot's committed phase field, so that every settled s stays below the held s
    // node by node (exactly: the bound holds the value itself).
    let mut c = Config::default();
    c.floe.width = 200.0;
    c.floe.height = 200.0;
    c.mesh.nx = 20;
    c.mesh.ny = 20;
    c.thickness.kind = ThicknessKind::Line;
    c.thickness.height = 0.2;
    c.resolve();
    let paper = paper_problem(&c).expect("the paper's problem");
    let options = with(Irreversibility::Bound);
    let mut solver = Staggered::new(paper.problem.clone(), options).unwrap();
    let ramp_options = RampOptions {
        start: 10e3,
        step: 10e3,
        max: 200e3,
        ..RampOptions::default()
    };
    let ramp =
        protocols::traction_ramp(&mut solver, &paper.probe, &ramp_options, |_, _| {}).unwrap();
    let critical = ramp.critical_load.expect("the line breaks");
    let (load, held) = ramp.held.as_ref().expect("a load held");
    assert!(*load < critical);
    // The held state was committed: its bound is its own phase field.
    assert_eq!(held.committed_phase, held.state.s);
    let settle = protocols::SettleOptions {
        criteria: StopCriteria::plain(1e-6, 5000),
        max_steps: 40,
        test: protocols::DisplacementFracture::default(),
        plateau: 0.0,
        pieces: None,
        max_overload: 2.0,
    };
    let (settled, outcome) = protocols::settle(
        &paper.problem,
        options,
        ramp.held.as_ref(),
        critical,
        &paper.probe,
        &settle,
        None,
    )
    .unwrap();
    assert!(outcome.separated, "{:?}", outcome.steps.last());
    let rise = settled
        .phase_field()
        .iter()
        .zip(&held.state.s)
        .fold(f64::NEG_INFINITY, |m, (now, then)| m.max(now - then));
    assert!(rise <= 0.0, "s rose by {rise} above the held bound");
    assert!(settled.phase_range().1 <= 1.0);
}

#[test]
fn at1_half_steps_never_raise_the_total_potential() {
    // The thin-line floe with AT1 and the bound, under 110 kN/m of traction (above its
    // elastic check's onset, 82.8 kN/m) and under D = 4e-3 m. The bound-constrained step
    // descends monotonically from its feasible warm start (every MPRGP step lowers the
    // quadratic: CG steps, expansion steps of length ≤ 2/‖A‖, proportioning steps), and Π uses
    // the AT1 surface energy of the phase matrix, so Π can rise only by round-off (a sum of
    // ~1e3 element terms: far below 1e-10 of |Π|).
    for kind in [LoadingKind::TractionRamp, LoadingKind::Tension] {
        let mut c = Config::default();
        c.floe.width = 200.0;
        c.floe.height = 200.0;
        c.mesh.nx = 20;
        c.mesh.ny = 20;
        c.thickness.kind = ThicknessKind::Line;
        c.thickness.height = 0.2;
        c.loading.kind = kind;
        c.loading.displacement = Some(4e-3);
        c.material.model = FractureModel::At1;
        c.resolve();
        let paper = paper_problem(&c).expect("the paper's problem");
        let options = SolverOptions {
            irreversibility: Irreversibility::Bound,
            ..SolverOptions::plain()
        };
        let mut solver = Staggered::new(paper.problem, options).unwrap();
        if kind == LoadingKind::TractionRamp {
            solver.set_load_factor(110e3);
        }
        let mut pi = vec![solver.total_potential()];
        for _ in 0..40 {
            solver.solve_displacement().unwrap();
            pi.push(solver.total_potential());
            solver.solve_phase().unwrap();
            pi.push(solver.total_potential());
        }
        let scale = pi.iter().map(|p| p.abs()).fold(0.0, f64::max);
        for (k, w) in pi.windows(2).enumerate() {
            assert!(
                w[1] <= w[0] + 1e-10 * scale,
                "{kind:?} half-step {k}: {w:?}"
            );
        }
        // The line damages (s well below 1 on it) and Π falls by far more than round-off.
        assert!(
            solver.phase_range().0 < 0.5,
            "{kind:?}: {:?}",
            solver.phase_range()
        );
        assert!(pi[pi.len() - 1] < pi[1] - 1e-3 * scale, "{kind:?}");
        let (lo, hi) = solver.phase_range();
        assert!(lo >= 0.0 && hi <= 1.0);
    }
}
