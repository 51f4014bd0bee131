//! The staggered minimisation of the phase-field energy (MODEL.md; paper Algorithm 1).
//!
//! [`Staggered`] owns both discrete systems of a run. Their sparsity patterns, orderings and
//! symbolic factors are built once in [`Staggered::new`]; each half-step refills the matrix
//! values in place, refactorises into owned buffers and solves, allocating nothing.
//! Dirichlet conditions are eliminated (the constrained unknowns are not in the systems and
//! their values are lifted to the right-hand side), so both systems stay symmetric positive
//! definite.

use crate::acceleration::Anderson;
use crate::config::{Acceleration, ElasticitySolver, PhaseMass, PhaseSolver, SolverConfig};
use crate::fem::{Elements, sym3, unit_stiffness};
use crate::linalg::{CgWorkspace, LinalgError, Preconditioner, SpdSystem, conjugate_gradient};
use crate::material::Material;
use crate::mesh::Mesh;
use serde::Serialize;
use std::time::Instant;

/// A failure of the numerics.
#[derive(Debug, thiserror::Error)]
pub enum SolverError {
    #[error(transparent)]
    Linalg(#[from] LinalgError),
    #[error("the {0} solution is not finite (NaN or infinity)")]
    NotFinite(&'static str),
}

/// Marks a local unknown that the system does not contain (a Dirichlet value).
const FIXED: u32 = u32::MAX;

/// The iterative solves stop when the correction their preconditioner predicts is below
/// this fraction of the staggered tolerance ϵ at every node: for s in absolute terms, for u
/// relative to max|u|. A relative error δ in u moves s by at most about δ (Ψ is quadratic in
/// u, and s = 1/(1 + 4ℓΨ/G) in the homogeneous case), and the preconditioned operators have
/// condition numbers of order ten or less, so the linear-solver error stays about a hundred
/// times below what the stopping test can see.
const LINEAR_TOLERANCE_FRACTION: f64 = 1e-3;

/// Bounds of that fraction times ϵ.
const LINEAR_TOLERANCE_RANGE: (f64, f64) = (1e-15, 1e-8);

/// Conjugate-gradient iterations with the lagged elasticity factor before giving up and
/// refactorising; one such iteration costs one triangular solve pair (about a ninth of a
/// factorisation on the paper's mesh), so beyond this a fresh factor is cheaper.
const LAGGED_MAX_ITERATIONS: usize = 6;

/// The lagged factor is used only while no node's degradation s² + η has changed by more
/// than this fraction since the factorisation; beyond that CG needs so many iterations that
/// a fresh factor is cheaper (measured on the uniform ramp: 0.1 to 0.3 is best, 1e-3 and
/// 10 both cost about 20 % more).
const LAGGED_MAX_DRIFT: f64 = 0.1;

/// When the lagged factor needed more than this many iterations, the next elasticity solve
/// refactorises first.
const LAGGED_REFACTOR_AFTER: usize = 3;

/// Jacobi-CG iterations on the phase field before falling back to the direct solve.
const PHASE_CG_MAX_ITERATIONS: usize = 1000;

/// The numerical choices of a run that [`Staggered`] needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    pub mass: PhaseMass,
    pub elasticity: ElasticitySolver,
    pub phase: PhaseSolver,
    pub acceleration: Acceleration,
    pub anderson_depth: usize,
}

impl SolverOptions {
    /// The options a configuration's `[solver]` table selects.
    pub fn from_config(solver: &SolverConfig) -> SolverOptions {
        SolverOptions {
            mass: solver.phase_mass,
            elasticity: solver.elasticity_solver,
            phase: solver.phase_solver,
            acceleration: solver.acceleration,
            anderson_depth: solver.anderson_depth,
        }
    }
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions::from_config(&SolverConfig::default())
    }
}

/// Time spent in each part of the half-steps, seconds, and counts of the linear solves.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Timings {
    pub elasticity_assembly: f64,
    pub elasticity_factor: f64,
    pub elasticity_solve: f64,
    pub phase_assembly: f64,
    pub phase_solve: f64,
    /// Displacement half-steps done.
    pub elasticity_solves: usize,
    /// Numeric factorisations of the elasticity matrix.
    pub elasticity_factorizations: usize,
    /// Conjugate-gradient iterations with the lagged elasticity factor.
    pub elasticity_cg_iterations: usize,
    /// Phase-field half-steps done.
    pub phase_solves: usize,
    /// Conjugate-gradient iterations on the phase field.
    pub phase_cg_iterations: usize,
    /// Staggered iterations whose next iterate Anderson acceleration extrapolated, and times
    /// its safeguard dropped the history (a growing residual or an untrusted step).
    pub anderson_steps: usize,
    pub anderson_restarts: usize,
    /// Accelerated iterates rejected by the energy safeguard (they raised Π).
    pub anderson_rejections: usize,
}

/// Position of the local pair (p, q), p ≥ q, in a packed lower triangle.
const fn lower(p: usize, q: usize) -> usize {
    p * (p + 1) / 2 + q
}

/// When to stop the iterations of one load step.
#[derive(Debug, Clone, Copy)]
pub struct StopCriteria {
    /// ϵ: converged when max|s − s_prev| < ϵ.
    pub tolerance: f64,
    /// N: at most this many staggered iterations.
    pub max_iterations: usize,
}

/// How the iterations of one load step ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Staggered iterations done (each one displacement and one phase-field solve).
    pub iterations: usize,
    /// max|s − s_prev| of the last iteration.
    pub max_phase_change: f64,
    /// Whether max|s − s_prev| fell below the tolerance.
    pub converged: bool,
    /// Whether the caller's stop test ended the iterations.
    pub stopped: bool,
}

/// Both systems of a run and the state (u, s).
pub struct Staggered {
    mesh: Mesh,
    elements: Elements,
    material: Material,
    options: SolverOptions,

    /// Displacement dof (2·node + component) → unknown of the elasticity system, or FIXED.
    u_index: Vec<u32>,
    /// Unknown → displacement dof.
    u_free: Vec<usize>,
    /// Per element: where each local pair lands in the elasticity values.
    u_positions: Vec<[u32; 21]>,
    /// Per element: a bit per local dof that is fixed.
    u_fixed_mask: Vec<u8>,
    elasticity: SpdSystem,
    u_rhs: Vec<f64>,
    /// The elasticity unknowns (the solution of the last solve, the next warm start).
    u_unknowns: Vec<f64>,
    u_work: CgWorkspace,
    /// The lagged factor took many iterations last time: refactorise before the next solve.
    refactor_next: bool,
    /// The phase field when the elasticity matrix was last factorised.
    s_at_factor: Vec<f64>,
    /// Nodal forces, N, per displacement dof.
    loads: Vec<f64>,

    s_index: Vec<u32>,
    s_free: Vec<usize>,
    s_positions: Vec<[u32; 6]>,
    s_fixed_mask: Vec<u8>,
    phase: SpdSystem,
    s_rhs: Vec<f64>,
    s_unknowns: Vec<f64>,
    s_work: CgWorkspace,
    s_inverse_diagonal: Vec<f64>,
    /// ∫ N_i /(4ℓ) for each phase-field unknown.
    s_rhs_base: Vec<f64>,
    s_previous: Vec<f64>,

    /// Displacements, m, interleaved (u1, u2) per node.
    u: Vec<f64>,
    /// Phase field per node.
    s: Vec<f64>,
    /// The driving energy density per element, per metre of thickness (J/m³).
    driving: Vec<f64>,
    timings: Timings,
    /// Accuracy of the iterative linear solves (see [`LINEAR_TOLERANCE_FRACTION`]).
    linear_tolerance: f64,
    /// Anderson acceleration and its iterates (free phase-field unknowns).
    anderson: Option<Anderson>,
    s_iterate: Vec<f64>,
    s_next: Vec<f64>,
    /// The plain image S(U(x)) of the last accelerated iterate, kept for the safeguard.
    s_plain: Vec<f64>,
}

impl Staggered {
    /// Sets up both systems for the displacement dofs `fixed_dofs` and the phase-field nodes
    /// `fixed_nodes` held at the given values. The state starts at s = 1 and u = 0 (with the
    /// fixed values in place).
    pub fn new(
        mesh: Mesh,
        elements: Elements,
        material: Material,
        options: SolverOptions,
        fixed_dofs: &[(usize, f64)],
        fixed_nodes: &[(usize, f64)],
    ) -> Result<Staggered, SolverError> {
        let nn = mesh.node_count();
        let (u_index, u_free) = number_unknowns(2 * nn, fixed_dofs.iter().map(|f| f.0));
        let (s_index, s_free) = number_unknowns(nn, fixed_nodes.iter().map(|f| f.0));

        let u_local: Vec<[usize; 6]> = mesh
            .triangles
            .iter()
            .map(|t| local_dofs(t).map(|k| unknown(&u_index, k)))
            .collect();
        let elasticity =
            SpdSystem::from_elements("elasticity", u_free.len(), u_local.iter().map(|d| &d[..]))?;
        let (u_positions, u_fixed_mask) = positions::<6, 21>(&elasticity, &u_local);
        drop(u_local);

        let s_local: Vec<[usize; 3]> = mesh
            .triangles
            .iter()
            .map(|t| t.map(|k| unknown(&s_index, k)))
            .collect();
        let phase =
            SpdSystem::from_elements("phase-field", s_free.len(), s_local.iter().map(|d| &d[..]))?;
        let (s_positions, s_fixed_mask) = positions::<3, 6>(&phase, &s_local);
        drop(s_local);

        let quarter_inv_l = 1.0 / (4.0 * material.length_scale);
        let mut s_rhs_base = vec![0.0; s_free.len()];
        for (t, nodes) in mesh.triangles.iter().enumerate() {
            for &n in nodes {
                if s_index[n] != FIXED {
                    s_rhs_base[s_index[n] as usize] += elements.area[t] / 3.0 * quarter_inv_l;
                }
            }
        }

        let mut u = vec![0.0; 2 * nn];
        for &(d, v) in fixed_dofs {
            u[d] = v;
        }
        let mut s = vec![1.0; nn];
        for &(n, v) in fixed_nodes {
            s[n] = v;
        }
        let ne = mesh.triangles.len();
        let (nu, ns) = (u_free.len(), s_free.len());
        Ok(Staggered {
            u_rhs: vec![0.0; nu],
            u_unknowns: u_free.iter().map(|&d| u[d]).collect(),
            u_work: CgWorkspace::new(nu),
            refactor_next: false,
            s_at_factor: vec![1.0; nn],
            s_rhs: vec![0.0; ns],
            s_unknowns: s_free.iter().map(|&n| s[n]).collect(),
            s_work: CgWorkspace::new(ns),
            s_inverse_diagonal: vec![0.0; ns],
            timings: Timings::default(),
            linear_tolerance: 1e-11,
            anderson: match options.acceleration {
                Acceleration::None => None,
                Acceleration::Anderson => Some(Anderson::new(ns, options.anderson_depth)),
            },
            s_iterate: vec![0.0; ns],
            s_next: vec![0.0; ns],
            s_plain: vec![0.0; ns],
            s_previous: s.clone(),
            loads: vec![0.0; 2 * nn],
            driving: vec![0.0; ne],
            mesh,
            elements,
            material,
            options,
            u_index,
            u_free,
            u_positions,
            u_fixed_mask,
            elasticity,
            s_index,
            s_free,
            s_positions,
            s_fixed_mask,
            phase,
            s_rhs_base,
            u,
            s,
        })
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// The per-element data.
    pub fn elements(&self) -> &Elements {
        &self.elements
    }

    /// The material.
    pub fn material(&self) -> &Material {
        &self.material
    }

    /// Displacements, m, interleaved (u1, u2) per node.
    pub fn displacement(&self) -> &[f64] {
        &self.u
    }

    /// The phase field per node.
    pub fn phase_field(&self) -> &[f64] {
        &self.s
    }

    /// Unknowns of the elasticity and phase-field systems.
    pub fn system_sizes(&self) -> (usize, usize) {
        (self.elasticity.size(), self.phase.size())
    }

    /// Entries of the two Cholesky factors.
    pub fn factor_sizes(&self) -> (usize, usize) {
        (self.elasticity.factor_nnz(), self.phase.factor_nnz())
    }

    /// Sets the value of a fixed displacement dof, m.
    pub fn set_fixed_displacement(&mut self, dof: usize, value: f64) {
        debug_assert_eq!(self.u_index[dof], FIXED, "dof {dof} is not fixed");
        self.u[dof] = value;
    }

    /// Sets the nodal forces, N, per displacement dof.
    pub fn set_loads(&mut self, loads: &[f64]) {
        self.loads.copy_from_slice(loads);
    }

    /// The nodal forces, N.
    pub fn loads(&self) -> &[f64] {
        &self.loads
    }

    /// Replaces the phase field on the free nodes (fixed nodes keep their values).
    pub fn set_phase_field(&mut self, s: &[f64]) {
        for (n, &v) in s.iter().enumerate() {
            if self.s_index[n] != FIXED {
                self.s[n] = v;
                self.s_unknowns[self.s_index[n] as usize] = v;
            }
        }
    }

    /// Replaces the displacement on the free dofs (fixed dofs keep their values).
    pub fn set_displacement(&mut self, u: &[f64]) {
        for (d, &v) in u.iter().enumerate() {
            if self.u_index[d] != FIXED {
                self.u[d] = v;
                self.u_unknowns[self.u_index[d] as usize] = v;
            }
        }
    }

    /// Sets the accuracy of the iterative linear solves from the staggered tolerance ϵ
    /// (1e-3·ϵ, within [1e-15, 1e-8]); [`Staggered::minimise`] does this itself.
    pub fn set_linear_tolerance_for(&mut self, staggered_tolerance: f64) {
        let (lo, hi) = LINEAR_TOLERANCE_RANGE;
        self.linear_tolerance = (LINEAR_TOLERANCE_FRACTION * staggered_tolerance).clamp(lo, hi);
    }

    /// Time spent so far in each part of the half-steps.
    pub fn timings(&self) -> Timings {
        self.timings
    }

    /// Starts the timings from zero.
    pub fn reset_timings(&mut self) {
        self.timings = Timings::default();
    }

    /// Half-step (a): minimises over u for the current s, i.e. solves
    /// ∇·[(s²+η)σ(u)] = 0 with the fixed values and nodal loads (eq. 6).
    pub fn solve_displacement(&mut self) -> Result<(), SolverError> {
        let started = Instant::now();
        let eta = self.material.residual_stiffness;
        let (lambda, mu) = (self.material.lambda, self.material.mu);
        for (k, &d) in self.u_free.iter().enumerate() {
            self.u_rhs[k] = self.loads[d];
        }
        let values = self.elasticity.values_mut();
        values.iter_mut().for_each(|v| *v = 0.0);
        for (t, nodes) in self.mesh.triangles.iter().enumerate() {
            let weight = self
                .elements
                .degraded_thickness(t, nodes.map(|n| self.s[n]), eta);
            let k = unit_stiffness(&self.elements.grad[t], lambda, mu);
            let pos = &self.u_positions[t];
            for p in 0..6 {
                for q in 0..=p {
                    let ix = pos[lower(p, q)];
                    if ix != FIXED {
                        values[ix as usize] += weight * k[p][q];
                    }
                }
            }
            let mask = self.u_fixed_mask[t];
            if mask != 0 {
                let dofs = local_dofs(nodes);
                for p in 0..6 {
                    let row = self.u_index[dofs[p]];
                    if mask & (1 << p) != 0 || row == FIXED {
                        continue;
                    }
                    for q in 0..6 {
                        if mask & (1 << q) != 0 {
                            self.u_rhs[row as usize] -= weight * k[p][q] * self.u[dofs[q]];
                        }
                    }
                }
            }
        }
        let assembled = Instant::now();
        self.timings.elasticity_assembly += (assembled - started).as_secs_f64();
        self.timings.elasticity_solves += 1;
        let mut solved = false;
        if self.options.elasticity == ElasticitySolver::Reuse
            && self.elasticity.has_factor()
            && !self.refactor_next
            && self.degradation_drift() <= LAGGED_MAX_DRIFT
        {
            let scale = self.u_unknowns.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let outcome = conjugate_gradient(
                &mut self.elasticity,
                &self.u_rhs,
                &mut self.u_unknowns,
                Preconditioner::LastFactor,
                self.linear_tolerance * scale,
                LAGGED_MAX_ITERATIONS,
                &mut self.u_work,
            );
            self.timings.elasticity_cg_iterations += outcome.iterations;
            self.refactor_next = outcome.iterations > LAGGED_REFACTOR_AFTER;
            solved = outcome.converged;
        }
        let mut finished = Instant::now();
        self.timings.elasticity_solve += (finished - assembled).as_secs_f64();
        if !solved {
            self.elasticity.factorize()?;
            self.s_at_factor.copy_from_slice(&self.s);
            let factored = Instant::now();
            self.timings.elasticity_factor += (factored - finished).as_secs_f64();
            self.timings.elasticity_factorizations += 1;
            self.refactor_next = false;
            self.u_unknowns.copy_from_slice(&self.u_rhs);
            self.elasticity.solve_in_place(&mut self.u_unknowns);
            finished = Instant::now();
            self.timings.elasticity_solve += (finished - factored).as_secs_f64();
        }
        if !self.u_unknowns.iter().all(|v| v.is_finite()) {
            return Err(SolverError::NotFinite("displacement"));
        }
        for (k, &d) in self.u_free.iter().enumerate() {
            self.u[d] = self.u_unknowns[k];
        }
        Ok(())
    }

    /// The largest relative change of the degradation s² + η at a node since the last
    /// elasticity factorisation: how far the lagged factor is from the current matrix.
    fn degradation_drift(&self) -> f64 {
        let eta = self.material.residual_stiffness;
        self.s
            .iter()
            .zip(&self.s_at_factor)
            .map(|(&s, &f)| (s * s - f * f).abs() / (f * f + eta))
            .fold(0.0, f64::max)
    }

    /// Half-step (b): minimises over s for the current u, i.e. solves
    /// ℓΔs − s(1/(4ℓ) + Ψ(u)/G) = −1/(4ℓ) with the fixed values (eq. 7).
    pub fn solve_phase(&mut self) -> Result<(), SolverError> {
        let started = Instant::now();
        let l = self.material.length_scale;
        let quarter_inv_l = 1.0 / (4.0 * l);
        let inv_g = 1.0 / self.material.toughness;
        self.s_rhs.copy_from_slice(&self.s_rhs_base);
        let values = self.phase.values_mut();
        values.iter_mut().for_each(|v| *v = 0.0);
        for (t, nodes) in self.mesh.triangles.iter().enumerate() {
            let strain = self.elements.strain(t, *nodes, &self.u);
            let psi = self.material.driving_density(strain);
            self.driving[t] = psi;
            let area = self.elements.area[t];
            let g = &self.elements.grad[t];
            let mh = &self.elements.thickness_mass[t];
            let mut a = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..=i {
                    let grad = l * area * (g[i][0] * g[j][0] + g[i][1] * g[j][1]);
                    a[i][j] = grad;
                }
            }
            match self.options.mass {
                PhaseMass::Consistent => {
                    for i in 0..3 {
                        for j in 0..=i {
                            let mass = if i == j { area / 6.0 } else { area / 12.0 };
                            a[i][j] += mass * quarter_inv_l + psi * inv_g * mh[sym3(i, j)];
                        }
                    }
                }
                PhaseMass::Lumped => {
                    for i in 0..3 {
                        let row: f64 = (0..3).map(|j| mh[sym3(i, j)]).sum();
                        a[i][i] += area / 3.0 * quarter_inv_l + psi * inv_g * row;
                    }
                }
            }
            let pos = &self.s_positions[t];
            for i in 0..3 {
                for j in 0..=i {
                    let ix = pos[lower(i, j)];
                    if ix != FIXED {
                        values[ix as usize] += a[i][j];
                    }
                }
            }
            let mask = self.s_fixed_mask[t];
            if mask != 0 {
                for i in 0..3 {
                    let row = self.s_index[nodes[i]];
                    if row == FIXED {
                        continue;
                    }
                    for j in 0..3 {
                        if mask & (1 << j) != 0 {
                            let aij = if i >= j { a[i][j] } else { a[j][i] };
                            self.s_rhs[row as usize] -= aij * self.s[nodes[j]];
                        }
                    }
                }
            }
        }
        let assembled = Instant::now();
        self.timings.phase_assembly += (assembled - started).as_secs_f64();
        self.timings.phase_solves += 1;
        let mut solved = false;
        if self.options.phase == PhaseSolver::Cg {
            self.phase.diagonal(&mut self.s_inverse_diagonal);
            for d in &mut self.s_inverse_diagonal {
                *d = 1.0 / *d;
            }
            let outcome = conjugate_gradient(
                &mut self.phase,
                &self.s_rhs,
                &mut self.s_unknowns,
                Preconditioner::Jacobi(&self.s_inverse_diagonal),
                self.linear_tolerance,
                PHASE_CG_MAX_ITERATIONS,
                &mut self.s_work,
            );
            self.timings.phase_cg_iterations += outcome.iterations;
            solved = outcome.converged;
        }
        if !solved {
            self.phase.factorize()?;
            self.s_unknowns.copy_from_slice(&self.s_rhs);
            self.phase.solve_in_place(&mut self.s_unknowns);
        }
        self.timings.phase_solve += assembled.elapsed().as_secs_f64();
        if !self.s_unknowns.iter().all(|v| v.is_finite()) {
            return Err(SolverError::NotFinite("phase-field"));
        }
        for (k, &n) in self.s_free.iter().enumerate() {
            self.s[n] = self.s_unknowns[k];
        }
        Ok(())
    }

    /// Runs staggered iterations (a), (b) until max|s − s_prev| < ϵ, `max_iterations` are
    /// done, or `stop` (asked after every iteration) says to end. With Anderson
    /// acceleration, s_prev is the iterate the last iteration started from and the next
    /// iterate combines the history; the state left is always a plain half-step pair
    /// (u = U(s_prev), s = S(u)).
    pub fn minimise(
        &mut self,
        criteria: StopCriteria,
        mut stop: impl FnMut(&Staggered) -> bool,
    ) -> Result<Outcome, SolverError> {
        self.set_linear_tolerance_for(criteria.tolerance);
        self.s_previous.copy_from_slice(&self.s);
        if let Some(anderson) = &mut self.anderson {
            anderson.reset();
            self.s_iterate.copy_from_slice(&self.s_unknowns);
        }
        let mut outcome = Outcome {
            iterations: 0,
            max_phase_change: f64::INFINITY,
            converged: false,
            stopped: false,
        };
        // After an accelerated step: the total potential of the plain state it replaced,
        // which the accelerated iterate must not exceed once its u is known.
        let mut potential_to_beat: Option<f64> = None;
        while outcome.iterations < criteria.max_iterations {
            self.solve_displacement()?;
            if let Some(plain) = potential_to_beat.take() {
                // Energy safeguard: plain alternation never raises Π, so an extrapolated
                // iterate that does is rejected for the plain one (one extra elasticity
                // solve), and the history is dropped.
                if self.total_potential() > plain + 1e-12 * plain.abs() {
                    self.s_unknowns.copy_from_slice(&self.s_plain);
                    self.s_iterate.copy_from_slice(&self.s_plain);
                    for (k, &n) in self.s_free.iter().enumerate() {
                        self.s[n] = self.s_plain[k];
                    }
                    self.s_previous.copy_from_slice(&self.s);
                    if let Some(anderson) = &mut self.anderson {
                        anderson.reset();
                    }
                    self.timings.anderson_rejections += 1;
                    self.solve_displacement()?;
                }
            }
            self.solve_phase()?;
            outcome.iterations += 1;
            let mut change: f64 = 0.0;
            for (prev, &now) in self.s_previous.iter().zip(&self.s) {
                change = change.max((now - *prev).abs());
            }
            outcome.max_phase_change = change;
            if stop(self) {
                outcome.stopped = true;
                break;
            }
            if change < criteria.tolerance {
                outcome.converged = true;
                break;
            }
            if let Some(anderson) = &mut self.anderson {
                let restarts = anderson.restarts;
                let accelerated =
                    anderson.step(&self.s_iterate, &self.s_unknowns, &mut self.s_next);
                self.timings.anderson_restarts += anderson.restarts - restarts;
                if accelerated {
                    self.timings.anderson_steps += 1;
                    potential_to_beat = Some(self.total_potential());
                    self.s_plain.copy_from_slice(&self.s_unknowns);
                }
                self.s_iterate.copy_from_slice(&self.s_next);
                self.s_unknowns.copy_from_slice(&self.s_next);
                for (k, &n) in self.s_free.iter().enumerate() {
                    self.s[n] = self.s_next[k];
                }
            }
            self.s_previous.copy_from_slice(&self.s);
        }
        Ok(outcome)
    }

    /// ∫ (s²+η) Ψ(u) dx, J (Ψ = ½σ:ε, whatever drives the phase field).
    pub fn elastic_energy(&self) -> f64 {
        let eta = self.material.residual_stiffness;
        self.mesh
            .triangles
            .iter()
            .enumerate()
            .map(|(t, nodes)| {
                let strain = self.elements.strain(t, *nodes, &self.u);
                self.elements
                    .degraded_thickness(t, nodes.map(|n| self.s[n]), eta)
                    * self.material.energy_density(strain)
            })
            .sum()
    }

    /// G ∫ ((1−s)²/(4ℓ) + ℓ|∇s|²) dx, J, with the same mass integration as the phase-field
    /// matrix.
    pub fn surface_energy(&self) -> f64 {
        let l = self.material.length_scale;
        let mut total = 0.0;
        for (t, nodes) in self.mesh.triangles.iter().enumerate() {
            let area = self.elements.area[t];
            let g = &self.elements.grad[t];
            let s = nodes.map(|n| self.s[n]);
            let d = s.map(|v| 1.0 - v);
            let grad = [
                s[0] * g[0][0] + s[1] * g[1][0] + s[2] * g[2][0],
                s[0] * g[0][1] + s[1] * g[1][1] + s[2] * g[2][1],
            ];
            let mass = match self.options.mass {
                PhaseMass::Consistent => {
                    let sum = d[0] + d[1] + d[2];
                    area / 12.0 * (sum * sum + d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
                }
                PhaseMass::Lumped => area / 3.0 * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]),
            };
            total += mass / (4.0 * l) + l * area * (grad[0] * grad[0] + grad[1] * grad[1]);
        }
        self.material.toughness * total
    }

    /// The work of the nodal loads, Σ f·u, J.
    pub fn external_work(&self) -> f64 {
        self.loads.iter().zip(&self.u).map(|(f, u)| f * u).sum()
    }

    /// The total potential Π = E(u, s) − ∫ t·u ds, J (MODEL.md, Staggered minimisation).
    pub fn total_potential(&self) -> f64 {
        self.elastic_energy() + self.surface_energy() - self.external_work()
    }

    /// Σ over `dofs` of (K(s) u − f): the force the supports exert on the floe along those
    /// dofs, N.
    pub fn reaction(&self, dofs: &[usize]) -> f64 {
        let mut wanted = vec![false; self.u.len()];
        for &d in dofs {
            wanted[d] = true;
        }
        let eta = self.material.residual_stiffness;
        let mut total: f64 = -dofs.iter().map(|&d| self.loads[d]).sum::<f64>();
        for (t, nodes) in self.mesh.triangles.iter().enumerate() {
            let local = local_dofs(nodes);
            if !local.iter().any(|&d| wanted[d]) {
                continue;
            }
            let weight = self
                .elements
                .degraded_thickness(t, nodes.map(|n| self.s[n]), eta);
            let k = unit_stiffness(
                &self.elements.grad[t],
                self.material.lambda,
                self.material.mu,
            );
            for p in 0..6 {
                if wanted[local[p]] {
                    total += weight * (0..6).map(|q| k[p][q] * self.u[local[q]]).sum::<f64>();
                }
            }
        }
        total
    }

    /// min s, max s.
    pub fn phase_range(&self) -> (f64, f64) {
        self.s
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    }

    /// max over nodes of the displacement's vector norm, m.
    pub fn max_displacement(&self) -> f64 {
        self.u
            .chunks_exact(2)
            .map(|c| c[0].hypot(c[1]))
            .fold(0.0, f64::max)
    }

    /// The energy density Ψ = ½σ:ε per element for the actual thickness: Ψ per metre of
    /// thickness times the element's mean thickness, J/m².
    pub fn energy_density_per_element(&self) -> Vec<f64> {
        self.mesh
            .triangles
            .iter()
            .enumerate()
            .map(|(t, nodes)| {
                let strain = self.elements.strain(t, *nodes, &self.u);
                let mean_h = self.elements.thickness_integral[t] / self.elements.area[t];
                self.material.energy_density(strain) * mean_h
            })
            .collect()
    }

    /// The driving density of the last phase-field solve, per element, per metre of thickness.
    pub fn driving_density(&self) -> &[f64] {
        &self.driving
    }
}

/// The six displacement dofs of a triangle: (u1, u2) of each node.
fn local_dofs(nodes: &[usize; 3]) -> [usize; 6] {
    [
        2 * nodes[0],
        2 * nodes[0] + 1,
        2 * nodes[1],
        2 * nodes[1] + 1,
        2 * nodes[2],
        2 * nodes[2] + 1,
    ]
}

/// Numbers the unknowns that are not fixed, in increasing order.
fn number_unknowns(n: usize, fixed: impl Iterator<Item = usize>) -> (Vec<u32>, Vec<usize>) {
    let mut index = vec![0u32; n];
    for f in fixed {
        index[f] = FIXED;
    }
    let mut free = Vec::with_capacity(n);
    for (k, ix) in index.iter_mut().enumerate() {
        if *ix != FIXED {
            *ix = free.len() as u32;
            free.push(k);
        }
    }
    (index, free)
}

fn unknown(index: &[u32], k: usize) -> usize {
    match index[k] {
        FIXED => usize::MAX,
        i => i as usize,
    }
}

/// For each element, the value positions of its local pairs (p ≥ q) and a mask of its fixed
/// local unknowns.
fn positions<const K: usize, const P: usize>(
    system: &SpdSystem,
    local: &[[usize; K]],
) -> (Vec<[u32; P]>, Vec<u8>) {
    let mut pos = Vec::with_capacity(local.len());
    let mut masks = Vec::with_capacity(local.len());
    for dofs in local {
        let mut e = [FIXED; P];
        let mut mask = 0u8;
        for p in 0..K {
            if dofs[p] == usize::MAX {
                mask |= 1 << p;
                continue;
            }
            for q in 0..=p {
                if dofs[q] != usize::MAX {
                    e[lower(p, q)] = system
                        .position(dofs[p], dofs[q])
                        .map(|x| x as u32)
                        .unwrap_or(FIXED);
                }
            }
        }
        pos.push(e);
        masks.push(mask);
    }
    (pos, masks)
}
