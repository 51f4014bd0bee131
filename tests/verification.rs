//! Verification of the solver against exact solutions and theory (docs/model.md, Reference values).
//! Each tolerance is argued where it is asserted.

use floecrack::fem::{QUADRATURE, body_force_loads};
use floecrack::io::config::{
    Config, Diagonal, Lame, LoadingKind, MaterialConfig, PhaseBoundary, RightEdge, SegmentConfig,
    ThicknessKind,
};
use floecrack::mesh::Mesh;
use floecrack::physics::material::Material;
use floecrack::physics::thickness::{Thickness, ThicknessField};
use floecrack::problem::{Component, Dirichlet, ModelOptions, PhaseMass, Problem};
use floecrack::solver::{SolverOptions, Staggered, StopCriteria};
use floecrack::study::experiment::{Floe, network, paper_problem};

/// A solver for `mesh` with the displacement dofs `fixed_dofs` and the phase-field nodes
/// `fixed_nodes` held at the given values (natural phase condition elsewhere), consistent
/// phase-field mass.
fn solver_on(
    mesh: Mesh,
    thickness: &ThicknessField,
    material: Material,
    options: SolverOptions,
    fixed_dofs: &[(usize, f64)],
    fixed_nodes: &[(usize, f64)],
) -> Staggered {
    solver_with_mass(
        mesh,
        thickness,
        material,
        options,
        PhaseMass::Consistent,
        fixed_dofs,
        fixed_nodes,
    )
}

/// [`solver_on`] with the phase-field mass `mass`.
fn solver_with_mass(
    mesh: Mesh,
    thickness: &ThicknessField,
    material: Material,
    options: SolverOptions,
    mass: PhaseMass,
    fixed_dofs: &[(usize, f64)],
    fixed_nodes: &[(usize, f64)],
) -> Staggered {
    let mut problem = Problem::new(mesh, Thickness::nodal_field(thickness.clone()), material)
        .model(ModelOptions {
            phase_boundary: PhaseBoundary::Natural,
            phase_mass: mass,
        });
    for &(dof, value) in fixed_dofs {
        let component = if dof % 2 == 0 {
            Component::X
        } else {
            Component::Y
        };
        problem = problem.dirichlet(Dirichlet::nodes(vec![dof / 2], component, value));
    }
    problem.phase_dirichlet = fixed_nodes.to_vec();
    Staggered::new(problem, options).expect("set-up")
}

/// The 1D crack profile (docs/model.md): s pinned to 0 on a vertical line of nodes, Ψ = 0, natural
/// phase condition, with the phase-field mass `mass`. Returns (max nodal error against
/// 1 − exp(−|x|/(2ℓ)), surface energy per metre of crack in units of G, (min s, max s)).
fn crack_profile(cell: f64, rows: usize, mass: PhaseMass) -> (f64, f64, (f64, f64)) {
    let half = 30.0;
    let n = (2.0 * half / cell).round() as usize;
    let height = rows as f64 * cell;
    let mesh = Mesh::rectangle(2.0 * half, height, n, rows, Diagonal::Right);
    let crack: Vec<(usize, f64)> = (0..mesh.node_count())
        .filter(|&k| (mesh.nodes()[k][0] - half).abs() < 1e-9)
        .map(|k| (k, 0.0))
        .collect();
    let material = Material::from(&MaterialConfig::default());
    let nodes = mesh.nodes().to_vec();
    let mut solver = solver_with_mass(
        mesh,
        &ThicknessField::uniform(1.0),
        material,
        SolverOptions::default(),
        mass,
        &[(0, 0.0), (1, 0.0)],
        &crack,
    );
    solver.solve_phase().expect("phase solve");
    let l = material.length_scale;
    let error = nodes
        .iter()
        .zip(solver.phase_field())
        .map(|(x, s)| (s - (1.0 - (-(x[0] - half).abs() / (2.0 * l)).exp())).abs())
        .fold(0.0, f64::max);
    (
        error,
        solver.surface_energy() / (material.toughness * height),
        solver.phase_range(),
    )
}

/// The 1D discrete crack cost per length, in units of G, for P1 elements of size h. The
/// energy per unit length of d = 1 − s is dᵀA d with, per node, A_kk = b and A_k,k±1 = a:
/// from ℓ∫|d'|² (stiffness ℓ/h·[1 −1; −1 1] per element) and ∫d²/(4ℓ), whose element mass is
/// h/6·[2 1; 1 2] when consistent and h/2·[1 0; 0 1] when lumped. Away from the pinned node d
/// solves the 3-point recurrence a(d_{k−1} + d_{k+1}) + b d_k = 0, so d_k = r^k, and the
/// energy of one side is b/2 + a r.
fn discrete_crack_cost_1d(h: f64, l: f64, mass: PhaseMass) -> f64 {
    let (a, b) = match mass {
        PhaseMass::Consistent => (-l / h + h / (24.0 * l), 2.0 * l / h + h / (6.0 * l)),
        PhaseMass::Lumped => (-l / h, 2.0 * l / h + h / (4.0 * l)),
    };
    let q = -b / a;
    // The root of r + 1/r = q with |r| < 1.
    let r = if q > 0.0 {
        (q - (q * q - 4.0).sqrt()) / 2.0
    } else {
        (q + (q * q - 4.0).sqrt()) / 2.0
    };
    2.0 * (b / 2.0 + a * r)
}

#[test]
fn crack_profile_converges_and_costs_match_model() {
    // docs/model.md's discrete costs are the 1D closed form; check that first.
    for (h, cost) in [(5.0, 1.233), (2.5, 1.063), (1.0, 1.010)] {
        assert!(
            (discrete_crack_cost_1d(h, 1.0, PhaseMass::Consistent) - cost).abs() < 5e-4,
            "h = {h}"
        );
    }
    let mut last_error = f64::INFINITY;
    let mut last_cost = f64::INFINITY;
    for cell in [5.0, 2.5, 1.0, 0.5] {
        let (error, cost, _) = crack_profile(cell, 64, PhaseMass::Consistent);
        // The profile error falls as the cells shrink from 5ℓ to ℓ/2 (second order: the
        // measured errors are 0.16, 0.057, 0.0094, 0.0024).
        assert!(
            error < last_error,
            "cell {cell}: error {error} did not fall"
        );
        // P1 functions are a subspace of H¹ and every integral is exact, so the discrete
        // minimum can only exceed the continuous one, G per metre; it falls towards it.
        assert!(cost > 1.0 && cost < last_cost, "cell {cell}: cost {cost}");
        // The x-only profile is the 1D minimiser in every interior row; the top and bottom
        // rows of the one-diagonal mesh couple columns asymmetrically and relax it a little,
        // a one-row boundary layer, so the 2D cost approaches the 1D value as 1/rows
        // (measured: 1.9e-3 at 8 rows, 4.9e-4 at 32 rows for 5 m cells). 64 rows: < 5e-4.
        let exact_1d = discrete_crack_cost_1d(cell, 1.0, PhaseMass::Consistent);
        assert!(
            (cost - exact_1d).abs() < 5e-4,
            "cell {cell}: {cost} vs {exact_1d}"
        );
        last_error = error;
        last_cost = cost;
    }
    assert!(last_error < 5e-3);
    // The boundary layer shrinks with more rows: the effect is geometric, not an error.
    let exact_5 = discrete_crack_cost_1d(5.0, 1.0, PhaseMass::Consistent);
    let few = (crack_profile(5.0, 8, PhaseMass::Consistent).1 - exact_5).abs();
    let many = (crack_profile(5.0, 32, PhaseMass::Consistent).1 - exact_5).abs();
    assert!(many < 0.5 * few);
}

#[test]
fn lumped_crack_costs_match_the_lumped_recurrence_and_stay_in_bounds() {
    // docs/model.md: the lumped mass raises the 1D crack cost to 1.60 G at 5 m cells.
    assert!((discrete_crack_cost_1d(5.0, 1.0, PhaseMass::Lumped) - 1.601).abs() < 5e-4);
    let mut last_cost = f64::INFINITY;
    for cell in [5.0, 2.5, 1.0] {
        let (_, cost, (lo, hi)) = crack_profile(cell, 64, PhaseMass::Lumped);
        // As for the consistent mass: a subspace of H¹ and exact integrals (the lumped
        // surface energy is the lumped quadratic form the solver minimises), so the cost
        // exceeds G and falls under refinement. Without the consistent mass's coupling along
        // the diagonals there is no boundary layer: the lumped mass is diagonal and the
        // right-triangle Laplacian couples a node only to its horizontal and vertical
        // neighbours (the hypotenuse's cotangent weight is zero), so the x-only profile
        // solves every row, top and bottom rows included, and the 2D cost is the 1D
        // recurrence's up to the finite floe (the far ends at 30 m hold d = r^(30/h),
        // r^(60/h) ≤ 2e-11) and the CG tolerance (measured: 4e-11). 1e-8 is tight.
        let exact_1d = discrete_crack_cost_1d(cell, 1.0, PhaseMass::Lumped);
        assert!(cost > 1.0 && cost < last_cost, "cell {cell}: cost {cost}");
        assert!(
            (cost - exact_1d).abs() < 1e-8,
            "cell {cell}: lumped cost {cost} vs {exact_1d}"
        );
        // Lumped mass on a mesh without obtuse angles gives an M-matrix (off-diagonals
        // −ℓ∫∇N_i·∇N_j ≤ 0) with a non-negative right-hand side, and 1 − s solves the same
        // matrix with a non-negative one: 0 ≤ s ≤ 1 exactly (here a = −ℓ/h < 0, r > 0, a
        // monotone profile). The phase CG stops when its predicted correction is below 1e-11
        // at every node, with a Jacobi-preconditioned condition number of order ten, so
        // 1e-9 bounds its error.
        assert!(
            lo > -1e-9 && hi < 1.0 + 1e-9,
            "cell {cell}: s in [{lo}, {hi}]"
        );
        last_cost = cost;
    }
    // The consistent mass does overshoot on 5 m cells (a > 0, so r ≈ −1/148 < 0: s next to
    // the crack is 1 − r ≈ 1.0068): the bound above is a property of lumping.
    let (_, _, (_, hi)) = crack_profile(5.0, 64, PhaseMass::Consistent);
    assert!(hi > 1.005, "consistent max s = {hi}");
}

/// Both displacement components of every boundary node held at `exact`.
fn boundary_values(mesh: &Mesh, exact: impl Fn([f64; 2]) -> [f64; 2]) -> Vec<(usize, f64)> {
    mesh.boundary_nodes()
        .into_iter()
        .flat_map(|n| {
            let u = exact(mesh.nodes()[n]);
            [(2 * n, u[0]), (2 * n + 1, u[1])]
        })
        .collect()
}

#[test]
fn patch_test_reproduces_linear_fields() {
    for diagonal in [Diagonal::Right, Diagonal::Left] {
        let mesh = Mesh::rectangle(3.0, 2.0, 7, 5, diagonal);
        let exact = |x: [f64; 2]| {
            [
                1e-3 + 2e-4 * x[0] - 3e-4 * x[1],
                -5e-4 + 1e-4 * x[0] + 4e-4 * x[1],
            ]
        };
        let fixed = boundary_values(&mesh, exact);
        let nodes = mesh.nodes().to_vec();
        let material = Material::from(&MaterialConfig::default());
        let mut solver = solver_on(
            mesh,
            &ThicknessField::uniform(1.0),
            material,
            SolverOptions::default(),
            &fixed,
            &[],
        );
        solver.solve_displacement().unwrap();
        // Linear fields are in the P1 space and satisfy the equations exactly, so the only
        // error is round-off: κ(K) ≈ 1e2 for this mesh times ε ≈ 2e-16, well below 1e-12.
        let u = solver.displacement();
        for (k, x) in nodes.iter().enumerate() {
            let e = exact(*x);
            assert!((u[2 * k] - e[0]).abs() < 1e-12 * 2e-3, "node {k}");
            assert!((u[2 * k + 1] - e[1]).abs() < 1e-12 * 2e-3, "node {k}");
        }
    }
}

/// L2 and energy-norm errors of the elasticity solve on the unit square for the exact
/// displacement u = (sin πx sin πy, cos πx sin πy), imposed on the whole boundary, with the
/// matching body force.
fn manufactured_errors(n: usize) -> (f64, f64) {
    use std::f64::consts::PI;
    let material = Material::from(&MaterialConfig {
        youngs_modulus: 1.0,
        ..MaterialConfig::default()
    });
    let (lambda, mu) = (material.lambda, material.mu);
    // s ≡ 1: the weight of σ is (1 + η).
    let weight = 1.0 + material.residual_stiffness;
    let exact = |x: [f64; 2]| {
        let (sx, cx) = (PI * x[0]).sin_cos();
        let (sy, _) = (PI * x[1]).sin_cos();
        [sx * sy, cx * sy]
    };
    // Gradients [[u1,1, u1,2], [u2,1, u2,2]].
    let gradient = |x: [f64; 2]| {
        let (sx, cx) = (PI * x[0]).sin_cos();
        let (sy, cy) = (PI * x[1]).sin_cos();
        [[PI * cx * sy, PI * sx * cy], [-PI * sx * sy, PI * cx * cy]]
    };
    let force = |x: [f64; 2]| {
        let (sx, cx) = (PI * x[0]).sin_cos();
        let (sy, cy) = (PI * x[1]).sin_cos();
        let p2 = PI * PI;
        let (u1_11, u1_22, u1_12) = (-p2 * sx * sy, -p2 * sx * sy, p2 * cx * cy);
        let (u2_11, u2_22, u2_12) = (-p2 * cx * sy, -p2 * cx * sy, -p2 * sx * cy);
        // −div σ with div σ_1 = (λ+2μ)u1,11 + μ u1,22 + (λ+μ) u2,12 and likewise for 2.
        [
            -weight * ((lambda + 2.0 * mu) * u1_11 + mu * u1_22 + (lambda + mu) * u2_12),
            -weight * (mu * u2_11 + (lambda + 2.0 * mu) * u2_22 + (lambda + mu) * u1_12),
        ]
    };
    let mesh = Mesh::rectangle(1.0, 1.0, n, n, Diagonal::Right);
    let fixed = boundary_values(&mesh, exact);
    let loads = body_force_loads(&mesh, force);
    let copy = mesh.clone();
    let mut solver = solver_on(
        mesh,
        &ThicknessField::uniform(1.0),
        material,
        SolverOptions::default(),
        &fixed,
        &[],
    );
    solver.set_loads(&loads);
    solver.solve_displacement().unwrap();
    let u = solver.displacement();
    let el = solver.elements();
    let (mut l2, mut energy) = (0.0, 0.0);
    for (t, nodes) in copy.triangles().iter().enumerate() {
        let p = nodes.map(|k| copy.nodes()[k]);
        let uh_grad = el.grad[t];
        let mut g = [[0.0; 2]; 2];
        for i in 0..3 {
            for c in 0..2 {
                for d in 0..2 {
                    g[c][d] += u[2 * nodes[i] + c] * uh_grad[i][d];
                }
            }
        }
        for (bary, w) in QUADRATURE {
            let x = [
                bary[0] * p[0][0] + bary[1] * p[1][0] + bary[2] * p[2][0],
                bary[0] * p[0][1] + bary[1] * p[1][1] + bary[2] * p[2][1],
            ];
            let ue = exact(x);
            let uh: [f64; 2] = [0, 1].map(|c| (0..3).map(|i| bary[i] * u[2 * nodes[i] + c]).sum());
            l2 += w * el.area[t] * ((uh[0] - ue[0]).powi(2) + (uh[1] - ue[1]).powi(2));
            let ge = gradient(x);
            let e = [
                g[0][0] - ge[0][0],
                g[1][1] - ge[1][1],
                0.5 * (g[0][1] + g[1][0] - ge[0][1] - ge[1][0]),
            ];
            energy += w * el.area[t] * 2.0 * material.energy_density(e);
        }
    }
    (l2.sqrt(), energy.sqrt())
}

#[test]
fn manufactured_solution_converges_at_the_optimal_rates() {
    let errors: Vec<(f64, f64)> = [8, 16, 32, 64].map(manufactured_errors).to_vec();
    let rates: Vec<(f64, f64)> = errors
        .windows(2)
        .map(|w| ((w[0].0 / w[1].0).log2(), (w[0].1 / w[1].1).log2()))
        .collect();
    // P1 theory: O(h²) in L2 and O(h) in the energy norm. On the two finest pairs the
    // pre-asymptotic terms are a few per cent, so ±0.1 of the rate is a sharp test.
    for &(l2_rate, energy_rate) in &rates[1..] {
        assert!((l2_rate - 2.0).abs() < 0.1, "L2 rates {rates:?}");
        assert!((energy_rate - 1.0).abs() < 0.1, "energy rates {rates:?}");
    }
}

/// A configuration for the homogeneous uniaxial state: roller right edge, natural phase
/// condition, uniform thickness `h0`, a small mesh (the state is exact on any mesh).
fn homogeneous_config(lame: Lame, h0: f64) -> Config {
    let mut c = Config::default();
    c.floe.width = 1000.0;
    c.floe.height = 600.0;
    c.mesh.nx = 5;
    c.mesh.ny = 3;
    c.boundary.right = RightEdge::Roller;
    c.solver.phase_bc = PhaseBoundary::Natural;
    c.material.lame = lame;
    c.thickness.value = h0;
    c
}

/// The membrane modulus h0·E′ (N/m) of uniform ice of thickness `h0`: Ψ per unit area is
/// h0·Ψ₁ (docs/model.md, eq. 8) while G is not scaled by h, so the h = 1 branch holds with E′
/// replaced by h0·E′: s = 1/(1 + 2ℓh0E′e²/G), stress (s² + η)h0E′e, peak strain
/// 1/sqrt(6ℓh0E′/G) and peak stress (9/16)·sqrt(h0E′G/(6ℓ)) = √h0 times the h = 1 peak.
fn membrane_modulus(material: &Material, h0: f64) -> f64 {
    h0 * material.uniaxial_modulus()
}

/// Runs the homogeneous floe of thickness `h0` under tension at strains below, at and beyond
/// the peak strain and compares s and the stress with the exact branch.
fn check_exact_branch(lame: Lame, h0: f64) {
    let base = homogeneous_config(lame, h0);
    let material = Material::from(&base.material);
    let e_modulus = membrane_modulus(&material, h0);
    let (g, l, eta) = (
        material.toughness,
        material.length_scale,
        material.residual_stiffness,
    );
    let peak_strain = 1.0 / (6.0 * l * e_modulus / g).sqrt();
    // Below, at and beyond the peak strain.
    for factor in [0.5, 1.0, 2.0, 4.0] {
        let strain = factor * peak_strain;
        let mut c = base.clone();
        c.loading.kind = LoadingKind::Tension;
        c.loading.displacement = Some(strain * c.floe.width);
        c.resolve();
        let mut floe = Floe::new(&c).unwrap();
        let report = floe.run(|_, _| {}).unwrap();
        let s_exact = 1.0 / (1.0 + 2.0 * l * e_modulus * strain * strain / g);
        let stress_exact = (s_exact * s_exact + eta) * e_modulus * strain;
        // The discrete state is exactly homogeneous (a linear u and a constant s solve
        // both discrete equations), so only round-off separates it from the exact branch.
        for &s in floe.solver().phase_field() {
            assert!(
                (s - s_exact).abs() < 1e-6 * s_exact,
                "{lame:?} h0 = {h0} e = {factor} e_c: s = {s} vs {s_exact}"
            );
        }
        let stress = report.steps[0].reaction / c.floe.height;
        assert!(
            (stress - stress_exact).abs() < 1e-6 * stress_exact,
            "{lame:?} h0 = {h0} e = {factor} e_c: {stress} vs {stress_exact}"
        );
    }
}

#[test]
fn homogeneous_damage_follows_the_exact_branch() {
    for lame in [Lame::Paper, Lame::PlaneStress] {
        check_exact_branch(lame, 1.0);
    }
}

#[test]
fn homogeneous_damage_follows_the_exact_branch_in_thin_ice() {
    // h0 ≠ 1 separates Ψ = h·Ψ₁ from Ψ₁ and the thickness mass M^h from the plain mass:
    // dropping h from the driving energy moves s to the h = 1 branch, 1/(1 + 2ℓE′e²/G).
    for lame in [Lame::Paper, Lame::PlaneStress] {
        check_exact_branch(lame, 0.25);
    }
}

/// The 1 kN/m ramp from `start` on the homogeneous floe of thickness `h0`: it holds at
/// `holds` on the stable branch and breaks at `breaks`.
fn check_ramp(lame: Lame, h0: f64, start: f64, holds: f64, breaks: f64) {
    let mut c = homogeneous_config(lame, h0);
    c.loading.start = start;
    c.loading.step = 1e3;
    c.loading.max = breaks + 8e3;
    c.solver.tolerance = 1e-10;
    c.resolve();
    let material = Material::from(&c.material);
    let peak = material.homogeneous_peak_stress() * h0.sqrt();
    assert!(
        holds < peak && peak < breaks,
        "{lame:?} h0 = {h0}: peak {peak}"
    );
    let mut floe = Floe::new(&c).unwrap();
    let report = floe.run(|_, _| {}).unwrap();
    assert_eq!(report.critical_load, Some(breaks), "{lame:?} h0 = {h0}");
    let last_held = &report.steps[report.steps.len() - 2];
    assert_eq!(last_held.load, Some(holds));
    assert!(last_held.converged && !last_held.fractured);
    // At the last load held the state is on the stable homogeneous branch: solve
    // L = (s(e)² + η)E_h e for e below the peak strain by bisection and compare s. The
    // iteration stopped at max|Δs| < 1e-10 with contraction factor ≤ 0.95 there, so s
    // is within 2e-9 of its fixed point; 1e-7 leaves room.
    let (e_mod, g, l, eta) = (
        membrane_modulus(&material, h0),
        material.toughness,
        material.length_scale,
        material.residual_stiffness,
    );
    let s_of = |e: f64| 1.0 / (1.0 + 2.0 * l * e_mod * e * e / g);
    let (mut lo, mut hi) = (0.0, 1.0 / (6.0 * l * e_mod / g).sqrt());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (s_of(mid).powi(2) + eta) * e_mod * mid < holds {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let s_exact = s_of(lo);
    assert!(
        (last_held.min_phase - s_exact).abs() < 1e-7,
        "{lame:?} h0 = {h0}"
    );
    assert!(
        (last_held.max_phase - s_exact).abs() < 1e-7,
        "{lame:?} h0 = {h0}"
    );
}

#[test]
fn homogeneous_ramp_brackets_the_peak_stress() {
    for (lame, holds, breaks) in [(Lame::Paper, 72e3, 73e3), (Lame::PlaneStress, 68e3, 69e3)] {
        check_ramp(lame, 1.0, 66e3, holds, breaks);
    }
}

#[test]
fn homogeneous_ramp_brackets_the_thin_ice_peak_stress() {
    // At h0 = 0.25 the peak is √0.25 = 1/2 of the h = 1 peak: 36.11 kN/m (`paper`), 34.44
    // kN/m (`plane-stress`), quoted to four digits. The load/peak ratios at the last load held
    // (0.997, 0.987) are those of the h = 1 ramps, so the iteration behaves the same.
    let material = Material::from(&MaterialConfig::default());
    assert!((material.homogeneous_peak_stress() * 0.5 / 36.11e3 - 1.0).abs() < 1e-4);
    for (lame, holds, breaks) in [(Lame::Paper, 36e3, 37e3), (Lame::PlaneStress, 34e3, 35e3)] {
        check_ramp(lame, 0.25, 30e3, holds, breaks);
    }
}

/// The small floe with one vertical thin line of the energy tests (200 m, 10 m cells,
/// D = 4e-3 m, 80 kN/m under traction), set up with `options`.
fn line_floe(kind: LoadingKind, options: SolverOptions) -> Staggered {
    let mut c = Config::default();
    c.floe.width = 200.0;
    c.floe.height = 200.0;
    c.mesh.nx = 20;
    c.mesh.ny = 20;
    c.thickness.kind = ThicknessKind::Line;
    c.thickness.height = 0.2;
    c.loading.kind = kind;
    c.loading.displacement = Some(4e-3);
    c.resolve();
    let paper = paper_problem(&c).expect("the paper's problem");
    let mut solver = Staggered::new(paper.problem, options).expect("set-up");
    if kind == LoadingKind::TractionRamp {
        // The paper's traction problem carries the unit traction: the factor is L in N/m.
        solver.set_load_factor(80e3);
    }
    solver
}

/// The line floe loaded past its critical state, whose total potential is recorded after
/// every half-step of 40 plain staggered iterations.
fn potentials(kind: LoadingKind) -> Vec<f64> {
    let mut solver = line_floe(kind, SolverOptions::default());
    let mut pi = vec![solver.total_potential()];
    for _ in 0..40 {
        solver.solve_displacement().unwrap();
        pi.push(solver.total_potential());
        solver.solve_phase().unwrap();
        pi.push(solver.total_potential());
    }
    assert!(
        solver.phase_range().0 < 0.5,
        "{kind:?}: the floe did not crack: min s = {}",
        solver.phase_range().0
    );
    pi
}

#[test]
fn total_potential_never_increases() {
    for kind in [LoadingKind::TractionRamp, LoadingKind::Tension] {
        let pi = potentials(kind);
        let scale = pi.iter().map(|p| p.abs()).fold(0.0, f64::max);
        // Each half-step minimises Π exactly in its own variable (direct solves, the same
        // exact integration in the matrices and in Π), so Π can rise only by round-off:
        // a sum of ~1e3 element terms, each with relative error 1e-16, is far below 1e-10.
        for (k, w) in pi.windows(2).enumerate() {
            assert!(
                w[1] <= w[0] + 1e-10 * scale,
                "{kind:?} half-step {k}: {} -> {}",
                w[0],
                w[1]
            );
        }
        // And it falls by far more than round-off: the test sees the crack grow.
        assert!(pi[pi.len() - 1] < pi[1] - 1e-3 * scale, "{kind:?}");
    }
}

#[test]
fn total_potential_never_increases_over_the_accepted_iterates() {
    // The production loop (Anderson acceleration, CG solves warm-started from the last
    // iterate, the lagged elasticity factor), recorded by the stop callback after every
    // iteration. Each recorded state is a plain pair (U(x), S(U(x))) of the iterate x the
    // iteration started from. Π(U(x), x) ≤ Π of the last recorded state: for the plain x by
    // the two half-steps, for an extrapolated x by the energy safeguard (which lets it pass
    // with 1e-12·|Π| of slack); then S lowers Π further. CG warm-started from the previous
    // iterate lowers the quadratic energy at every iteration, so inexact solves cannot raise Π
    // either. What remains is the safeguard's slack and round-off in Π, a sum of ~1e3
    // element terms: 1e-10 of the largest |Π| is a margin of 100 over the slack.
    for (kind, iterations) in [
        (LoadingKind::Tension, 2000),
        (LoadingKind::TractionRamp, 400),
    ] {
        let mut solver = line_floe(kind, SolverOptions::default());
        let mut pi = Vec::new();
        solver
            .minimise(StopCriteria::plain(1e-9, iterations), |s| {
                pi.push(s.total_potential());
                false
            })
            .unwrap();
        let timings = solver.timings();
        assert!(
            solver.phase_range().0 < 1e-3,
            "{kind:?}: the floe did not crack: min s = {}",
            solver.phase_range().0
        );
        // The acceleration was used, so the test sees its iterates.
        assert!(timings.anderson_steps > 0, "{kind:?}: no accelerated step");
        let scale = pi.iter().map(|p| p.abs()).fold(0.0, f64::max);
        for (k, w) in pi.windows(2).enumerate() {
            assert!(
                w[1] <= w[0] + 1e-10 * scale,
                "{kind:?} iteration {k}: {} -> {}",
                w[0],
                w[1]
            );
        }
        // And it falls by far more than round-off: the test sees the crack grow.
        assert!(pi[pi.len() - 1] < pi[0] - 1e-3 * scale, "{kind:?}");
    }
}

/// Runs a floe with explicit thin-ice segments under tension and returns (s, u) per node.
fn segments_run(diagonal: Diagonal, mirror: bool) -> (Vec<f64>, Vec<f64>) {
    let height = 200.0;
    let y = |v: f64| if mirror { height - v } else { v };
    let mut c = Config::default();
    c.floe.width = 200.0;
    c.floe.height = height;
    c.mesh.nx = 20;
    c.mesh.ny = 20;
    c.mesh.diagonal = diagonal;
    c.thickness.kind = ThicknessKind::Segments;
    c.thickness.segments = vec![
        SegmentConfig {
            a: [60.0, y(30.0)],
            b: [130.0, y(170.0)],
            height: 0.3,
        },
        SegmentConfig {
            a: [20.0, y(120.0)],
            b: [180.0, y(100.0)],
            height: 0.5,
        },
    ];
    c.loading.kind = LoadingKind::Tension;
    c.loading.displacement = Some(2.5e-3);
    c.solver.tolerance = 1e-9;
    c.resolve();
    let mut floe = Floe::new(&c).unwrap();
    floe.run(|_, _| {}).unwrap();
    (
        floe.solver().phase_field().to_vec(),
        floe.solver().displacement().to_vec(),
    )
}

#[test]
fn mirrored_floes_give_mirrored_fields() {
    let (s, u) = segments_run(Diagonal::Right, false);
    let (sm, um) = segments_run(Diagonal::Left, true);
    let (nx, ny) = (20, 20);
    let umax = u.iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(
        s.iter().copied().fold(f64::INFINITY, f64::min) < 0.9,
        "no damage to compare"
    );
    for j in 0..=ny {
        for i in 0..=nx {
            let k = j * (nx + 1) + i;
            let m = (ny - j) * (nx + 1) + i;
            // The two problems are the same algebraic system up to a permutation of the
            // unknowns, so they differ by round-off in each solve; the staggered map is a
            // contraction near the converged state, so these errors do not grow (measured 3e-15).
            assert!(
                (s[k] - sm[m]).abs() < 1e-10,
                "s at ({i}, {j}): {} vs {}",
                s[k],
                sm[m]
            );
            assert!((u[2 * k] - um[2 * m]).abs() < 1e-10 * umax);
            assert!((u[2 * k + 1] + um[2 * m + 1]).abs() < 1e-10 * umax);
        }
    }
}

#[test]
fn random_network_matches_golden_values_and_draw_order() {
    use rand::{RngExt, SeedableRng};
    let mut c = Config::default();
    c.thickness.kind = ThicknessKind::Dfn;
    c.resolve();
    let segments = network(&c).segments(1, 0);
    assert_eq!(segments.len(), 10);
    // Golden values for seed 1, stream 0 (rand 0.10.5, rand_chacha 0.10.0); a release of
    // either crate that changes the stream shows up here.
    // Every segment of the default seed, [a_x, a_y, b_x, b_y, H] (m), printed once from
    // the build of this test: they freeze the whole draw order (c_x, c_y, θ, b, H per
    // segment), not only its first five numbers. The endpoints pass through one sin_cos;
    // 1e-9 m is far above a libm's last-bit differences (1e-13 m here) and far below any
    // change of draws (a different draw moves a segment by metres).
    const GOLDEN: [[f64; 5]; 10] = [
        [
            697.9593387366609,
            285.45021122015,
            107.0119885930352,
            -124.68279336058602,
            0.28369059130373764,
        ],
        [
            315.89680180666414,
            -101.67915704467742,
            1105.3236455555532,
            1023.855503458509,
            0.7066240720855618,
        ],
        [
            173.48537542416767,
            353.75006599136833,
            793.0289372508366,
            800.6682082760476,
            0.45345972465534234,
        ],
        [
            -336.36165486753316,
            1369.6529633188538,
            896.8191054154579,
            612.411783484138,
            0.13324391242530798,
        ],
        [
            548.9215949666992,
            325.87146461570364,
            138.4466275742586,
            634.7330299172565,
            0.04891968420549486,
        ],
        [
            218.57610824585703,
            233.22407179524998,
            151.68293889373422,
            817.8258707681794,
            0.10045458891458559,
        ],
        [
            571.2978821367003,
            355.4971801844512,
            1410.73566768241,
            1034.493420206604,
            0.7307476136117299,
        ],
        [
            404.05418869507264,
            314.5817764775245,
            1005.246880649444,
            132.2599753203009,
            0.6325227106342147,
        ],
        [
            448.83969691421373,
            840.6436353283159,
            1158.9379845442677,
            322.0476709383617,
            0.4768371818738736,
        ],
        [
            1197.1466614873277,
            616.3439864843008,
            647.2313008115616,
            60.74300294033418,
            0.22682901826571544,
        ],
    ];
    for (k, (got, want)) in segments.iter().zip(&GOLDEN).enumerate() {
        for (g, w) in [got.a[0], got.a[1], got.b[0], got.b[1], got.height]
            .into_iter()
            .zip(want)
        {
            assert!((g - w).abs() < 1e-9, "segment {k}: {g} vs {w}");
        }
    }
    // The draw order (docs/model.md): per segment c_x, c_y, θ, b, H, uniform on their ranges.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    rng.set_stream(5);
    let draws: Vec<f64> = (0..5).map(|_| rng.random::<f64>()).collect();
    let s = network(&c).segments(1, 5)[0];
    let center = [(s.a[0] + s.b[0]) / 2.0, (s.a[1] + s.b[1]) / 2.0];
    assert!((center[0] - 1000.0 * draws[0]).abs() < 1e-9);
    assert!((center[1] - 1000.0 * draws[1]).abs() < 1e-9);
    assert!((s.angle_deg() - 360.0 * draws[2]).abs() < 1e-9);
    assert!((s.length() - (500.0 + 1000.0 * draws[3])).abs() < 1e-9);
    assert!((s.height - draws[4]).abs() < 1e-15);
    // Different members of the ensemble get different floes.
    assert_ne!(segments[0], s);
}
