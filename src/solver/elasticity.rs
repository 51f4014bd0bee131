//! Half-step (a): for fixed s, minimise over u, i.e. solve ∇·[(s²+η)σ(u)] = 0 with the
//! Dirichlet values and the nodal loads (eq. 6). The step owns its system and its solver
//! strategy: a fresh sparse Cholesky factor, or conjugate gradients preconditioned by the
//! last factor while the degradation has drifted little since it was computed, or conjugate
//! gradients preconditioned by a multigrid V-cycle ([`super::multigrid`]). With the full
//! tension–compression split the step is nonlinear (piecewise quadratic) and is solved by
//! Newton's method, each iteration one such linear solve with the consistent tangent.

use super::multigrid::{Hierarchy, Multigrid, StructuredGrid};
use super::{ElasticitySolver, SolverError, Timings};
use crate::fem::dofs::{DofMap, ElementScatter, SystemCache};
use crate::fem::{Elements, elasticity_dofs, kernels};
use crate::linalg::{CgWorkspace, Precondition, Preconditioner, SpdSystem, conjugate_gradient};
use crate::mesh::Mesh;
use crate::physics::material::Material;
use std::time::Instant;

/// Conjugate-gradient iterations with the lagged elasticity factor before giving up and
/// refactorising; one such iteration costs one triangular solve pair (about a ninth of a
/// factorisation on the paper's mesh), so beyond this a fresh factor is cheaper.
const LAGGED_MAX_ITERATIONS: usize = 6;

/// The lagged factor is used only while no node's degradation s² + η has changed by more
/// than this fraction since the factorisation; beyond that CG needs so many iterations that
/// a fresh factor is cheaper (measured on the uniform ramp: 0.1 to 0.3 is best, 1e-3 and
/// 10 both cost about 20 % more).
const LAGGED_MAX_DRIFT: f64 = 0.1;

/// [`ElasticityStep::set_inexact`]: the lagged factor is tried while no node's degradation
/// s² + η has changed by more than this fraction since the factorisation: every softening (a
/// relative change of s² + η that lowers it is below 1) and any healing short of doubling.
/// With the loose tolerance the lagged factor converges in a few iterations even across a
/// running crack's tip (measured on random floes at 200 × 200: half the factorisations of
/// the fixed drift limit, 0.1, and 4 % less time than 0.5).
pub const INEXACT_LAGGED_DRIFT: f64 = 1.0;

/// When the lagged factor needed more than this many iterations, the next elasticity solve
/// refactorises first.
const LAGGED_REFACTOR_AFTER: usize = 3;

/// Conjugate-gradient iterations with the multigrid cycle before giving up and solving by a
/// fresh factorisation: about ten times what the intact and cracked floes need (14 to 19
/// for a correction of 1e-12 of max|u| from 32² to 256², 19 to 24 for 1e-9 with crack
/// bands up to 1000²), so that only a cycle that has stopped working falls back.
const MULTIGRID_MAX_ITERATIONS: usize = 200;

/// Newton iterations of one displacement step of the full split at most. The energy is
/// piecewise quadratic and convex, so Newton with a line search settles on the final
/// pattern of tensile and compressive elements and then converges in one or two more
/// iterations (measured: 2 to 10 per half-step while the floe holds). In a floe breaking
/// under load control the crack band's elements switch between stiffnesses 1 and η across
/// tr ε = 0 and the line search cuts most steps short (measured: up to several hundred
/// iterations in the runaway); there the step stops at this cap with the energy lowered,
/// and the next staggered iteration goes on from its u (counted in
/// [`Timings::elasticity_newton_capped`]).
const NEWTON_MAX_ITERATIONS: usize = 100;

/// A Newton correction within this factor of the target that did not halve the previous
/// one has reached the round-off floor of the residual.
const ROUND_OFF_FLOOR: f64 = 100.0;

/// Relative size of the round-off in Π_u: a sum of ~1e4 element terms with relative
/// errors of 1e-16 each.
const ENERGY_ROUND_OFF: f64 = 1e-14;

/// The sufficient decrease of the Armijo line search: Π_u(u + αδ) ≤ Π_u(u) − c·α·(−∇Π_u·δ).
const ARMIJO_FRACTION: f64 = 1e-4;

/// The smallest step fraction the line search tries (2⁻³⁰).
const LINE_SEARCH_MIN_STEP: f64 = 1.0 / 1_073_741_824.0;

/// Π_u(u) = Σ_e [w⁺Ψ⁺ + w⁻Ψ⁻] − f·u, J: the energy the full split's displacement step
/// minimises (docs/model.md, Tension–compression split).
fn split_potential(
    mesh: &Mesh,
    elements: &Elements,
    material: &Material,
    s: &[f64],
    loads: &[f64],
    u: &[f64],
) -> f64 {
    let eta = material.residual_stiffness;
    let stored: f64 = mesh
        .triangles()
        .iter()
        .enumerate()
        .map(|(t, nodes)| {
            material.element_energy(
                elements.strain(t, *nodes, u),
                elements.degraded_thickness(t, nodes.map(|n| s[n]), eta),
                elements.thickness_integral[t],
            )
        })
        .sum();
    stored - loads.iter().zip(u).map(|(f, v)| f * v).sum::<f64>()
}

/// The elasticity system of a run and how it is solved.
pub struct ElasticityStep {
    dofs: DofMap,
    scatter: ElementScatter<6, 21>,
    system: SpdSystem,
    rhs: Vec<f64>,
    /// The solution of the last solve (the next warm start).
    unknowns: Vec<f64>,
    work: CgWorkspace,
    strategy: ElasticitySolver,
    /// The lagged factor took many iterations last time: refactorise before the next solve.
    refactor_next: bool,
    /// The lagged factor is tried while the degradation has drifted at most this much
    /// ([`ElasticityStep::set_inexact`]).
    lagged_drift: f64,
    /// The phase field when the matrix was last factorised.
    s_at_factor: Vec<f64>,
    /// The multigrid cycle (the `multigrid` strategy only), and its first estimate of u
    /// (empty without multigrid).
    multigrid: Option<Multigrid>,
    estimate: Vec<f64>,
    /// A trial displacement of the full split's line search (all dofs).
    trial: Vec<f64>,
    /// The last Newton solve's residual max|f − f_int(u)| over the free dofs (N) and its
    /// energy Π_u (J) at each iterate, the last entry the accepted state's energy before
    /// the final full step.
    newton_residuals: Vec<f64>,
    newton_energies: Vec<f64>,
}

impl ElasticityStep {
    /// The system of `mesh` with the displacement dofs `fixed` held; `u` holds their values.
    pub fn new(
        mesh: &Mesh,
        fixed: impl IntoIterator<Item = usize>,
        u: &[f64],
        strategy: ElasticitySolver,
        cache: &SystemCache,
    ) -> Result<ElasticityStep, SolverError> {
        let dofs = DofMap::new(2 * mesh.node_count(), fixed);
        let local = mesh.triangles().iter().map(elasticity_dofs).collect();
        let (system, scatter) = ElementScatter::new_shared("elasticity", &dofs, local, cache)?;
        let n = dofs.unknowns();
        let mut unknowns = vec![0.0; n];
        dofs.gather(u, &mut unknowns);
        let multigrid = match strategy {
            ElasticitySolver::Multigrid => {
                // The hierarchy depends on the pattern (the mesh's topology and the held
                // dofs) and the grid: floes sharing the one share the other.
                let grid = StructuredGrid::of(mesh);
                let hierarchy = cache.derived(
                    system.pattern(),
                    |h: &Hierarchy| Some(h.grid()) == grid,
                    || Hierarchy::new(mesh, &dofs, &system),
                )?;
                Some(Multigrid::new(hierarchy))
            }
            ElasticitySolver::Direct | ElasticitySolver::Reuse => None,
        };
        Ok(ElasticityStep {
            estimate: vec![0.0; if multigrid.is_some() { n } else { 0 }],
            multigrid,
            rhs: vec![0.0; n],
            unknowns,
            work: CgWorkspace::new(n),
            strategy,
            refactor_next: false,
            lagged_drift: LAGGED_MAX_DRIFT,
            s_at_factor: vec![1.0; mesh.node_count()],
            trial: vec![0.0; 2 * mesh.node_count()],
            newton_residuals: Vec::with_capacity(NEWTON_MAX_ITERATIONS),
            newton_energies: Vec::with_capacity(NEWTON_MAX_ITERATIONS),
            dofs,
            scatter,
            system,
        })
    }

    /// Runs the factorisations and triangular solves (the coarsest multigrid level's too) on
    /// `threads` threads ([`SpdSystem::set_threads`]).
    pub fn set_threads(&mut self, threads: usize) {
        self.system.set_threads(threads);
        if let Some(multigrid) = &mut self.multigrid {
            multigrid.set_threads(threads);
        }
    }

    /// The numbering of the displacement dofs.
    pub fn dofs(&self) -> &DofMap {
        &self.dofs
    }

    /// Unknowns of the system and entries of its Cholesky factor (0 before the first).
    pub fn sizes(&self) -> (usize, usize) {
        (self.system.size(), self.system.factor_nnz())
    }

    /// The residuals max|f − f_int(u)| (N) at the iterates of the last Newton solve (the
    /// full split's displacement step), the first at the starting u; empty when the step
    /// is linear.
    pub fn newton_residuals(&self) -> &[f64] {
        &self.newton_residuals
    }

    /// The energies Π_u (J) of the iterates of the last Newton solve, as
    /// [`ElasticityStep::newton_residuals`].
    pub fn newton_energies(&self) -> &[f64] {
        &self.newton_energies
    }

    /// Switches the `reuse` strategy between its two regimes. Off (the default), for linear
    /// solves to 1e-3·ϵ: the lagged factor is tried while no node's degradation s² + η has
    /// changed by more than 10 % (relative) since the factorisation (a larger
    /// drift makes CG miss its iteration cap more often than it saves a factorisation), in
    /// double precision. On, for the loose solves of [`super::InnerTolerance::Adaptive`]
    /// (and of [`super::InnerTolerance::Growing`] in a running-away step), which converge
    /// across larger drifts: tried up to [`INEXACT_LAGGED_DRIFT`], as a
    /// single-precision preconditioner
    /// ([`crate::linalg::SpdSystem::set_single_precision_preconditioner`]). The solve right
    /// after a factorisation stays a double-precision direct solve either way.
    pub fn set_inexact(&mut self, on: bool) {
        self.lagged_drift = if on {
            INEXACT_LAGGED_DRIFT
        } else {
            LAGGED_MAX_DRIFT
        };
        self.system.set_single_precision_preconditioner(on);
    }

    /// Replaces the warm start by the free entries of `u`.
    pub fn warm_start(&mut self, u: &[f64]) {
        self.dofs.gather(u, &mut self.unknowns);
    }

    /// Solves for the free entries of `u` given s, the loads and the fixed entries of `u`.
    /// `linear_tolerance` is relative to max|u| (see the solver's module doc).
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        mesh: &Mesh,
        elements: &Elements,
        material: &Material,
        s: &[f64],
        loads: &[f64],
        u: &mut [f64],
        linear_tolerance: f64,
        timings: &mut Timings,
    ) -> Result<(), SolverError> {
        if !material.linear_elasticity() {
            return self.solve_newton(
                mesh,
                elements,
                material,
                s,
                loads,
                u,
                linear_tolerance,
                timings,
            );
        }
        let started = Instant::now();
        self.dofs.gather(loads, &mut self.rhs);
        let values = self.system.values_mut();
        values.iter_mut().for_each(|v| *v = 0.0);
        for (t, nodes) in mesh.triangles().iter().enumerate() {
            let k = kernels::elasticity_matrix(elements, t, nodes.map(|n| s[n]), material);
            self.scatter
                .add(t, &k, &self.dofs, u, values, &mut self.rhs);
        }
        let assembled = Instant::now();
        timings.elasticity_assembly += (assembled - started).as_secs_f64();
        timings.elasticity_solves += 1;
        let scale = self.unknowns.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        self.solve_system(
            s,
            material.residual_stiffness,
            linear_tolerance,
            scale,
            timings,
        )?;
        self.dofs.scatter(&self.unknowns, u);
        Ok(())
    }

    /// Solves the assembled system for `self.unknowns` (its initial guess on entry) with the
    /// step's strategy: CG preconditioned by the lagged factor to `linear_tolerance` times
    /// `scale` (the size of u; absolute, in the max norm of the predicted correction) while
    /// the degradation has drifted little, or by the multigrid cycle of the current matrix
    /// to the same tolerance; else (and when multigrid fails) a fresh factorisation.
    fn solve_system(
        &mut self,
        s: &[f64],
        eta: f64,
        linear_tolerance: f64,
        scale: f64,
        timings: &mut Timings,
    ) -> Result<(), SolverError> {
        let tolerance = linear_tolerance * scale;
        let mut started = Instant::now();
        let mut solved = false;
        if self.strategy == ElasticitySolver::Reuse
            && self.system.has_factor()
            && !self.refactor_next
            && self.degradation_drift(s, eta) <= self.lagged_drift
        {
            let outcome = conjugate_gradient(
                &mut self.system,
                &self.rhs,
                &mut self.unknowns,
                Preconditioner::LastFactor,
                tolerance,
                LAGGED_MAX_ITERATIONS,
                &mut self.work,
            );
            timings.elasticity_cg_iterations += outcome.iterations;
            self.refactor_next = outcome.iterations > LAGGED_REFACTOR_AFTER;
            solved = outcome.converged;
        }
        if let Some(multigrid) = &mut self.multigrid {
            // A matrix the setup refuses (not positive definite on a level) goes to the
            // factorisation below, which reports it if it is the fine matrix's fault.
            let ready = multigrid.update(&self.system, s, eta).is_ok();
            let set_up = Instant::now();
            timings.elasticity_factor += (set_up - started).as_secs_f64();
            started = set_up;
            if ready {
                let tolerance = if scale > 0.0 {
                    tolerance
                } else {
                    // No u to measure the tolerance by (the first solve from rest): one
                    // cycle from zero, M⁻¹f, is an estimate of u within a small factor.
                    multigrid.apply(&self.rhs, &mut self.estimate);
                    linear_tolerance * self.estimate.iter().fold(0.0f64, |m, v| m.max(v.abs()))
                };
                let outcome = conjugate_gradient(
                    &mut self.system,
                    &self.rhs,
                    &mut self.unknowns,
                    Preconditioner::Operator(multigrid),
                    tolerance,
                    MULTIGRID_MAX_ITERATIONS,
                    &mut self.work,
                );
                timings.elasticity_cg_iterations += outcome.iterations;
                solved = outcome.converged && self.unknowns.iter().all(|v| v.is_finite());
            }
        }
        let mut finished = Instant::now();
        timings.elasticity_solve += (finished - started).as_secs_f64();
        if !solved {
            self.system.factorize()?;
            self.s_at_factor.copy_from_slice(s);
            let factored = Instant::now();
            timings.elasticity_factor += (factored - finished).as_secs_f64();
            timings.elasticity_factorizations += 1;
            self.refactor_next = false;
            self.unknowns.copy_from_slice(&self.rhs);
            self.system.solve_in_place(&mut self.unknowns);
            finished = Instant::now();
            timings.elasticity_solve += (finished - factored).as_secs_f64();
        }
        if !self.unknowns.iter().all(|v| v.is_finite()) {
            return Err(SolverError::NotFinite("displacement"));
        }
        Ok(())
    }

    /// Half-step (a) of the full split: minimises the piecewise quadratic, convex
    /// Π_u(u) = Σ_e [w⁺Ψ⁺(ε_e) + w⁻Ψ⁻(ε_e)] − f·u over the free dofs by Newton's method with
    /// the consistent tangent ([`kernels::split_elasticity`]) refilled in the system's
    /// pattern, and a backtracking (Armijo) line search on Π_u. Converged when the Newton
    /// correction is below `linear_tolerance` times max|u| at every dof, the accuracy of the
    /// linear solves.
    #[allow(clippy::too_many_arguments)]
    fn solve_newton(
        &mut self,
        mesh: &Mesh,
        elements: &Elements,
        material: &Material,
        s: &[f64],
        loads: &[f64],
        u: &mut [f64],
        linear_tolerance: f64,
        timings: &mut Timings,
    ) -> Result<(), SolverError> {
        timings.elasticity_solves += 1;
        let mut energy = split_potential(mesh, elements, material, s, loads, u);
        let mut last_correction = f64::INFINITY;
        self.newton_residuals.clear();
        self.newton_energies.clear();
        for _ in 0..NEWTON_MAX_ITERATIONS {
            let started = Instant::now();
            self.dofs.gather(loads, &mut self.rhs);
            let values = self.system.values_mut();
            values.iter_mut().for_each(|v| *v = 0.0);
            for (t, nodes) in mesh.triangles().iter().enumerate() {
                let e = elements.strain(t, *nodes, u);
                let (k, force, _) =
                    kernels::split_elasticity(elements, t, nodes.map(|n| s[n]), e, material);
                self.scatter.add_matrix(t, &k, values);
                for (p, &dof) in self.scatter.local_dofs(t).iter().enumerate() {
                    if let Some(row) = self.dofs.unknown(dof) {
                        self.rhs[row] -= force[p];
                    }
                }
            }
            timings.elasticity_assembly += started.elapsed().as_secs_f64();
            timings.elasticity_newton_iterations += 1;
            self.newton_residuals
                .push(self.rhs.iter().fold(0.0f64, |m, v| m.max(v.abs())));
            self.newton_energies.push(energy);
            let scale = u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            self.unknowns.iter_mut().for_each(|v| *v = 0.0);
            self.solve_system(
                s,
                material.residual_stiffness,
                linear_tolerance,
                scale,
                timings,
            )?;
            let correction = self.unknowns.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            self.trial.copy_from_slice(u);
            for (k, &dof) in self.dofs.free_dofs().iter().enumerate() {
                self.trial[dof] += self.unknowns[k];
            }
            let new_scale = self.trial.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let target = linear_tolerance * new_scale;
            // −∇Π_u·δ = rhs·δ ≥ 0 (δ solves an SPD system with right-hand side −∇Π_u), and
            // half of it is the decrease of Π_u that the quadratic model predicts.
            let descent: f64 = self
                .rhs
                .iter()
                .zip(&self.unknowns)
                .map(|(r, d)| r * d)
                .sum();
            // Converged: the correction is within the linear solves' accuracy of the
            // minimiser; or the predicted decrease is below the round-off of Π_u (no line
            // search could judge the step, and after it the error is the square of an
            // already negligible one); or the correction sits near the target without Newton
            // halving it (the round-off floor of the residual f − f_int(u), which with
            // η = 1e-6 in a cracked floe is about 1e-8 of max|u| in δ). The full step is taken.
            if correction <= target
                || 0.5 * descent <= ENERGY_ROUND_OFF * energy.abs()
                || (correction <= ROUND_OFF_FLOOR * target && correction > 0.5 * last_correction)
            {
                u.copy_from_slice(&self.trial);
                return Ok(());
            }
            last_correction = correction;
            let mut step = 1.0;
            loop {
                let trial_energy = split_potential(mesh, elements, material, s, loads, &self.trial);
                if trial_energy <= energy - ARMIJO_FRACTION * step * descent {
                    u.copy_from_slice(&self.trial);
                    energy = trial_energy;
                    break;
                }
                step *= 0.5;
                if step < LINE_SEARCH_MIN_STEP {
                    // No decrease along a descent direction down to 2⁻³⁰ of the step: the
                    // energy differences are round-off, u is the minimiser to that accuracy.
                    return Ok(());
                }
                self.trial.copy_from_slice(u);
                for (k, &dof) in self.dofs.free_dofs().iter().enumerate() {
                    self.trial[dof] += step * self.unknowns[k];
                }
            }
        }
        timings.elasticity_newton_capped += 1;
        Ok(())
    }

    /// The largest relative change of the degradation s² + η at a node since the last
    /// factorisation: how far the lagged factor is from the current matrix.
    fn degradation_drift(&self, s: &[f64], eta: f64) -> f64 {
        s.iter()
            .zip(&self.s_at_factor)
            .map(|(&s, &f)| (s * s - f * f).abs() / (f * f + eta))
            .fold(0.0, f64::max)
    }
}
