//! Half-step (b): for fixed u, minimise over s, i.e. solve
//! ℓΔs − s(1/(4ℓ) + Ψ(u)/G) = −1/(4ℓ) with the fixed values (eq. 7), or its AT1 form, with Ψ
//! replaced by the history field max(H, Ψ) under `history` irreversibility (docs/model.md,
//! Irreversibility). The step owns its system and its solver strategy: Jacobi-preconditioned
//! conjugate gradients warm-started from the last s (falling back to a direct solve), or a
//! direct solve every time; with bounds on s (AT1's 0 ≤ s ≤ 1, the irreversibility bound
//! s ≤ s_committed) the bound-constrained solver of [`super::bounded`] instead.

use super::bounded::{BoxWorkspace, solve_box_qp};
use super::{PhaseSolver, SolverError, Timings};
use crate::fem::dofs::{DofMap, ElementScatter, SystemCache};
use crate::fem::{Elements, kernels};
use crate::linalg::{CgWorkspace, Preconditioner, SpdSystem, conjugate_gradient};
use crate::mesh::Mesh;
use crate::physics::material::{FractureModel, Material};
use crate::problem::PhaseMass;
use std::time::Instant;

/// Jacobi-CG iterations on the phase field before falling back to the direct solve.
const PHASE_CG_MAX_ITERATIONS: usize = 1000;

/// Steps of the bound-constrained solver before it gives up (an error): its Jacobi-scaled
/// systems have condition numbers of order ten to a few hundred, which it solves in tens to
/// hundreds of steps.
const PHASE_BOX_MAX_ITERATIONS: usize = 20_000;

/// The bounds of the phase field on the unknowns and the bound-constrained solver's work.
struct Bounds {
    /// 0 for AT1, −∞ for AT2.
    lower_value: f64,
    lower: Vec<f64>,
    upper: Vec<f64>,
    work: BoxWorkspace,
}

/// What the irreversibility constraint gives one phase-field solve (docs/model.md,
/// Irreversibility): the committed history H per element (J/m³ per metre of thickness) and
/// the committed phase field per node, each when that kind is in use.
#[derive(Debug, Clone, Copy, Default)]
pub struct Committed<'a> {
    /// H_t: the driving density is max(H_t, Ψ_t(u)).
    pub history: Option<&'a [f64]>,
    /// s_committed: the bound s ≤ s_committed, node by node.
    pub upper: Option<&'a [f64]>,
}

/// The phase-field system of a run and how it is solved.
pub struct PhaseStep {
    dofs: DofMap,
    scatter: ElementScatter<3, 6>,
    system: SpdSystem,
    rhs: Vec<f64>,
    /// The solution of the last solve (the next warm start).
    unknowns: Vec<f64>,
    work: CgWorkspace,
    inverse_diagonal: Vec<f64>,
    /// ∫ N_i /(4ℓ) for each unknown.
    rhs_base: Vec<f64>,
    strategy: PhaseSolver,
    mass: PhaseMass,
    /// `Some` when s is bounded (AT1, or the irreversibility bound).
    bounds: Option<Bounds>,
}

impl PhaseStep {
    /// The system of `mesh` with the nodes `fixed` held; `s` holds their values. `bounded`
    /// (the irreversibility bound) or AT1 selects the bound-constrained solver.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        mesh: &Mesh,
        elements: &Elements,
        material: &Material,
        mass: PhaseMass,
        fixed: impl IntoIterator<Item = usize>,
        s: &[f64],
        strategy: PhaseSolver,
        bounded: bool,
        cache: &SystemCache,
    ) -> Result<PhaseStep, SolverError> {
        let dofs = DofMap::new(mesh.node_count(), fixed);
        let local = mesh.triangles().to_vec();
        let (system, scatter) = ElementScatter::new_shared("phase-field", &dofs, local, cache)?;
        let n = dofs.unknowns();
        let mut rhs_base = vec![0.0; n];
        for (t, nodes) in mesh.triangles().iter().enumerate() {
            for &node in nodes {
                if let Some(k) = dofs.unknown(node) {
                    rhs_base[k] += kernels::phase_load(elements, t, material);
                }
            }
        }
        let mut unknowns = vec![0.0; n];
        dofs.gather(s, &mut unknowns);
        let at1 = material.model == FractureModel::At1;
        let bounds = (bounded || at1).then(|| Bounds {
            lower_value: if at1 { 0.0 } else { f64::NEG_INFINITY },
            lower: vec![0.0; n],
            upper: vec![0.0; n],
            work: BoxWorkspace::new(n),
        });
        Ok(PhaseStep {
            bounds,
            rhs: vec![0.0; n],
            unknowns,
            work: CgWorkspace::new(n),
            inverse_diagonal: vec![0.0; n],
            rhs_base,
            strategy,
            mass,
            dofs,
            scatter,
            system,
        })
    }

    /// Runs the factorisations and triangular solves on `threads` threads
    /// ([`SpdSystem::set_threads`]).
    pub fn set_threads(&mut self, threads: usize) {
        self.system.set_threads(threads);
    }

    /// The numbering of the phase-field nodes.
    pub fn dofs(&self) -> &DofMap {
        &self.dofs
    }

    /// Unknowns of the system and entries of its Cholesky factor (0 before the first).
    pub fn sizes(&self) -> (usize, usize) {
        (self.system.size(), self.system.factor_nnz())
    }

    /// The free values of s from the last solve (or the last [`PhaseStep::set_unknowns`]).
    pub fn unknowns(&self) -> &[f64] {
        &self.unknowns
    }

    /// Replaces the free values of s (the warm start of the next solve) and writes them
    /// into the full field `s`.
    pub fn set_unknowns(&mut self, values: &[f64], s: &mut [f64]) {
        self.unknowns.copy_from_slice(values);
        self.dofs.scatter(values, s);
    }

    /// Replaces the warm start by the free entries of `s`.
    pub fn warm_start(&mut self, s: &[f64]) {
        self.dofs.gather(s, &mut self.unknowns);
    }

    /// Whether s is bounded (AT1 or the irreversibility bound).
    pub fn is_bounded(&self) -> bool {
        self.bounds.is_some()
    }

    /// Clamps free values of s (`values`, one per unknown) into the bounds: AT1's
    /// 0 ≤ s ≤ 1, and s ≤ `upper` (a full nodal field) when given. Nothing without bounds.
    pub fn project(&self, values: &mut [f64], upper: Option<&[f64]>) {
        let Some(bounds) = &self.bounds else { return };
        let at1 = bounds.lower_value == 0.0;
        for (k, v) in values.iter_mut().enumerate() {
            let mut hi = if at1 { 1.0 } else { f64::INFINITY };
            if let Some(u) = upper {
                hi = hi.min(u[self.dofs.free_dofs()[k]]);
            }
            *v = v.max(bounds.lower_value).min(hi);
        }
    }

    /// Solves for the free entries of `s` given u and the committed irreversibility data;
    /// records the driving density of every element (per metre of thickness, J/m³, after the
    /// history maximum) in `driving`.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        mesh: &Mesh,
        elements: &Elements,
        material: &Material,
        u: &[f64],
        s: &mut [f64],
        driving: &mut [f64],
        committed: Committed<'_>,
        linear_tolerance: f64,
        timings: &mut Timings,
    ) -> Result<(), SolverError> {
        let started = Instant::now();
        self.rhs.copy_from_slice(&self.rhs_base);
        let values = self.system.values_mut();
        values.iter_mut().for_each(|v| *v = 0.0);
        for (t, nodes) in mesh.triangles().iter().enumerate() {
            let mut psi = material.driving_density(elements.strain(t, *nodes, u));
            if let Some(history) = committed.history {
                psi = psi.max(history[t]);
            }
            driving[t] = psi;
            let a = kernels::phase_matrix(elements, t, psi, material, self.mass);
            self.scatter
                .add(t, &a, &self.dofs, s, values, &mut self.rhs);
        }
        let assembled = Instant::now();
        timings.phase_assembly += (assembled - started).as_secs_f64();
        timings.phase_solves += 1;
        let mut solved = false;
        if let Some(bounds) = &mut self.bounds {
            // AT1 bounds s by 1 as well (d ≥ 0).
            let top = if bounds.lower_value == 0.0 {
                1.0
            } else {
                f64::INFINITY
            };
            for (k, &node) in self.dofs.free_dofs().iter().enumerate() {
                bounds.lower[k] = bounds.lower_value;
                bounds.upper[k] = committed.upper.map_or(top, |u| u[node].min(top));
            }
            let outcome = solve_box_qp(
                &self.system,
                &self.rhs,
                &bounds.lower,
                &bounds.upper,
                &mut self.unknowns,
                linear_tolerance,
                PHASE_BOX_MAX_ITERATIONS,
                &mut bounds.work,
            );
            timings.phase_cg_iterations += outcome.iterations;
            if !outcome.converged {
                return Err(SolverError::BoundNotConverged(outcome.iterations));
            }
            solved = true;
        }
        if !solved && self.strategy == PhaseSolver::Cg {
            self.system.diagonal(&mut self.inverse_diagonal);
            for d in &mut self.inverse_diagonal {
                *d = 1.0 / *d;
            }
            let outcome = conjugate_gradient(
                &mut self.system,
                &self.rhs,
                &mut self.unknowns,
                Preconditioner::Jacobi(&self.inverse_diagonal),
                linear_tolerance,
                PHASE_CG_MAX_ITERATIONS,
                &mut self.work,
            );
            timings.phase_cg_iterations += outcome.iterations;
            solved = outcome.converged;
        }
        if !solved {
            self.system.factorize()?;
            self.unknowns.copy_from_slice(&self.rhs);
            self.system.solve_in_place(&mut self.unknowns);
        }
        timings.phase_solve += assembled.elapsed().as_secs_f64();
        if !self.unknowns.iter().all(|v| v.is_finite()) {
            return Err(SolverError::NotFinite("phase-field"));
        }
        self.dofs.scatter(&self.unknowns, s);
        Ok(())
    }
}
