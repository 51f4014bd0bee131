//! Setting up a [`Staggered`] ([`Staggered::new`]: both half-steps, the intact state, the
//! loads) and what a caller reads and sets between load steps: the state, the load factor,
//! the accepted steps of the irreversibility constraint ([`Staggered::commit`],
//! [`Snapshot`]), the timings.

use super::anderson::Anderson;
use super::elasticity::ElasticityStep;
use super::iterate::Growth;
use super::phase::PhaseStep;
use super::{
    Acceleration, Cancel, Irreversibility, LINEAR_TOLERANCE_FRACTION, LINEAR_TOLERANCE_RANGE,
    SolverError, SolverOptions, Staggered, Timings,
};
use crate::fem::dofs::SystemCache;
use crate::fem::{Discretisation, Elements};
use crate::mesh::Mesh;
use crate::physics::material::Material;
use crate::post;
use crate::problem::{HeldDof, Problem, State, Support};

/// A state with the irreversibility data committed with it ([`Staggered::snapshot`]), to
/// go back to ([`Staggered::restore`]): what a protocol holds when it may retreat.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// (u, s).
    pub state: State,
    /// The committed history H per element (empty unless `history`).
    pub history: Vec<f64>,
    /// The committed phase field per node (empty unless `bound`).
    pub committed_phase: Vec<f64>,
}

impl Staggered {
    /// Sets up both half-steps of `problem` (validated first). The state starts intact and at
    /// rest (s = 1, u = 0) with the Dirichlet values in place, and the loads at factor 0.
    pub fn new(problem: Problem, options: SolverOptions) -> Result<Staggered, SolverError> {
        Staggered::with_cache(problem, options, &SystemCache::default())
    }

    /// As [`Staggered::new`], with the systems' mesh-only parts (patterns, symbolic factors,
    /// position tables) taken from `cache` when an earlier run on the same mesh with the same
    /// held dofs left them there, and left there for the next one.
    pub fn with_cache(
        problem: Problem,
        options: SolverOptions,
        cache: &SystemCache,
    ) -> Result<Staggered, SolverError> {
        let discretisation = Discretisation::new(problem)?;
        let problem = &discretisation.problem;
        let mesh = &problem.mesh;
        let nn = mesh.node_count();
        let mut fixed_dofs = problem.fixed_dofs()?;
        if problem.support == Support::Free {
            fixed_dofs.extend(problem.rigid_pins().into_iter().map(|dof| HeldDof {
                dof,
                value: 0.0,
                scaled: false,
            }));
        }
        let fixed_phase = problem.fixed_phase();
        let mut state = State::intact(nn);
        for held in &fixed_dofs {
            // Scaled values start at load factor 0.
            if !held.scaled {
                state.u[held.dof] = held.value;
            }
        }
        let scaled_dofs: Vec<(usize, f64)> = fixed_dofs
            .iter()
            .filter(|h| h.scaled)
            .map(|h| (h.dof, h.value))
            .collect();
        for &(n, v) in &fixed_phase {
            state.s[n] = v;
        }
        let elasticity = ElasticityStep::new(
            mesh,
            fixed_dofs.iter().map(|f| f.dof),
            &state.u,
            options.elasticity,
            cache,
        )?;
        let phase = PhaseStep::new(
            mesh,
            &discretisation.elements,
            &problem.material,
            problem.model.phase_mass,
            fixed_phase.iter().map(|f| f.0),
            &state.s,
            options.phase,
            options.irreversibility == Irreversibility::Bound,
            cache,
        )?;
        let mut reference_loads = problem.nodal_loads()?;
        if problem.support == Support::Free {
            let relief = post::inertia_relief(&discretisation, &reference_loads);
            for (f, r) in reference_loads.iter_mut().zip(&relief.nodal_loads) {
                *f += r;
            }
        }
        let ns = phase.dofs().unknowns();
        let mut solver = Staggered {
            scaled_dofs,
            loads: vec![0.0; 2 * nn],
            reference_loads,
            driving: vec![0.0; mesh.triangles().len()],
            compression_dominated: vec![false; nn],
            timings: Timings::default(),
            linear_tolerance: 1e-11,
            anderson: match options.acceleration {
                Acceleration::None => None,
                Acceleration::Anderson => Some(Anderson::new(ns, options.anderson_depth)),
            },
            s_previous: state.s.clone(),
            s_iterate: vec![0.0; ns],
            s_next: vec![0.0; ns],
            s_plain: vec![0.0; ns],
            growth: Growth::NONE,
            history: match options.irreversibility {
                Irreversibility::History => vec![0.0; mesh.triangles().len()],
                _ => Vec::new(),
            },
            committed_phase: match options.irreversibility {
                Irreversibility::Bound => state.s.clone(),
                _ => Vec::new(),
            },
            discretisation,
            options,
            elasticity,
            phase,
            state,
            cancel: None,
        };
        solver.set_threads(options.threads);
        Ok(solver)
    }

    /// Runs the sparse factorisations and triangular solves of both half-steps on `threads`
    /// threads of the current rayon pool (1: sequential); see [`SolverOptions::threads`].
    pub fn set_threads(&mut self, threads: usize) {
        let threads = threads.max(1);
        self.options.threads = threads;
        self.elasticity.set_threads(threads);
        self.phase.set_threads(threads);
    }

    /// Sets the flag that stops [`Staggered::minimise`] before its next iteration (`None`:
    /// nothing stops it).
    pub fn set_cancel(&mut self, cancel: Option<Cancel>) {
        self.cancel = cancel;
    }

    /// The flag that stops [`Staggered::minimise`], if any.
    pub fn cancel(&self) -> Option<&Cancel> {
        self.cancel.as_ref()
    }

    /// The solver's options.
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// The problem.
    pub fn problem(&self) -> &Problem {
        &self.discretisation.problem
    }

    /// The problem with its per-element data (what post-processing needs).
    pub fn discretisation(&self) -> &Discretisation {
        &self.discretisation
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.discretisation.problem.mesh
    }

    /// The per-element data.
    pub fn elements(&self) -> &Elements {
        &self.discretisation.elements
    }

    /// The material.
    pub fn material(&self) -> &Material {
        &self.discretisation.problem.material
    }

    /// The state (u, s).
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Displacements, m, interleaved (u1, u2) per node.
    pub fn displacement(&self) -> &[f64] {
        &self.state.u
    }

    /// The phase field per node.
    pub fn phase_field(&self) -> &[f64] {
        &self.state.s
    }

    /// The displacement half-step (its Newton record, for the full split).
    pub fn elasticity_step(&self) -> &ElasticityStep {
        &self.elasticity
    }

    /// Unknowns of the elasticity and phase-field systems.
    pub fn system_sizes(&self) -> (usize, usize) {
        (self.elasticity.sizes().0, self.phase.sizes().0)
    }

    /// Entries of the two Cholesky factors.
    pub fn factor_sizes(&self) -> (usize, usize) {
        (self.elasticity.sizes().1, self.phase.sizes().1)
    }

    /// Sets the loads, and the held displacements marked `scaled`, to `factor` times the
    /// problem's.
    pub fn set_load_factor(&mut self, factor: f64) {
        for (f, r) in self.loads.iter_mut().zip(&self.reference_loads) {
            *f = factor * r;
        }
        for &(dof, value) in &self.scaled_dofs {
            self.state.u[dof] = factor * value;
        }
    }

    /// Sets the nodal forces, N, per displacement dof, directly.
    pub fn set_loads(&mut self, loads: &[f64]) {
        self.loads.copy_from_slice(loads);
    }

    /// The nodal forces, N.
    pub fn loads(&self) -> &[f64] {
        &self.loads
    }

    /// Replaces the phase field on the free nodes (fixed nodes keep their values).
    pub fn set_phase_field(&mut self, s: &[f64]) {
        let dofs = self.phase.dofs();
        for (n, &v) in s.iter().enumerate() {
            if !dofs.is_fixed(n) {
                self.state.s[n] = v;
            }
        }
        self.phase.warm_start(&self.state.s);
    }

    /// Replaces the displacement on the free dofs (fixed dofs keep their values).
    pub fn set_displacement(&mut self, u: &[f64]) {
        let dofs = self.elasticity.dofs();
        for (d, &v) in u.iter().enumerate() {
            if !dofs.is_fixed(d) {
                self.state.u[d] = v;
            }
        }
        self.elasticity.warm_start(&self.state.u);
    }

    /// Replaces the state on the free dofs (as [`Staggered::set_displacement`] and
    /// [`Staggered::set_phase_field`]).
    pub fn set_state(&mut self, state: &State) {
        self.set_displacement(&state.u);
        self.set_phase_field(&state.s);
    }

    /// Accepts the current state as the end of a load step (docs/model.md, Irreversibility):
    /// `history` raises H to max(H, Ψ(u)) element by element, `bound` makes the current s the
    /// bound of the steps to come; `none` does nothing. The protocols call it after every
    /// accepted load step.
    pub fn commit(&mut self) {
        match self.options.irreversibility {
            Irreversibility::None => {}
            Irreversibility::History => {
                let problem = &self.discretisation.problem;
                let el = &self.discretisation.elements;
                for (t, nodes) in problem.mesh.triangles().iter().enumerate() {
                    let psi = problem
                        .material
                        .driving_density(el.strain(t, *nodes, &self.state.u));
                    self.history[t] = self.history[t].max(psi);
                }
            }
            Irreversibility::Bound => self.committed_phase.copy_from_slice(&self.state.s),
        }
    }

    /// The state and the committed irreversibility data, to [`Staggered::restore`] later.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            state: self.state.clone(),
            history: self.history.clone(),
            committed_phase: self.committed_phase.clone(),
        }
    }

    /// Goes back to a snapshot of a solver of the same problem and options: the state on
    /// the free dofs (as [`Staggered::set_state`]) and the committed data.
    pub fn restore(&mut self, snapshot: &Snapshot) {
        self.set_state(&snapshot.state);
        if self.history.len() == snapshot.history.len() {
            self.history.copy_from_slice(&snapshot.history);
        }
        if self.committed_phase.len() == snapshot.committed_phase.len() {
            self.committed_phase
                .copy_from_slice(&snapshot.committed_phase);
        }
    }

    /// The committed history H per element (empty unless `history`), J/m³ per metre of
    /// thickness.
    pub fn history(&self) -> &[f64] {
        &self.history
    }

    /// The committed phase field per node (empty unless `bound`).
    pub fn committed_phase(&self) -> &[f64] {
        &self.committed_phase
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
}
