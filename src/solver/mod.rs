//! The staggered minimisation of the phase-field energy (docs/model.md; paper Algorithm 1).
//!
//! [`Staggered`] runs the two half-steps of a [`Problem`]: [`elasticity::ElasticityStep`]
//! (half-step (a)) and [`phase::PhaseStep`] (half-step (b)), each owning its system and its
//! solver strategy, over one [`State`]; Anderson acceleration ([`anderson`]) combines their
//! iterates; with bounds on s (AT1, the irreversibility bound) the phase step is the
//! bound-constrained programme of [`bounded`], and [`Staggered::commit`] accepts a load step
//! for the irreversibility constraint (docs/model.md, Irreversibility). Sparsity patterns,
//! orderings and symbolic factors are built once in [`Staggered::new`]; each half-step
//! refills the matrix values in place, refactorises into owned buffers and solves,
//! allocating nothing. Dirichlet conditions are eliminated (the
//! constrained unknowns are not in the systems and their values are lifted to the
//! right-hand side, [`crate::fem::dofs`]), so both systems stay symmetric positive definite.

pub mod anderson;
pub mod bounded;
pub mod elasticity;
pub mod multigrid;
pub mod phase;

use crate::fem::dofs::SystemCache;
use crate::fem::{Discretisation, Elements};
use crate::linalg::LinalgError;
use crate::mesh::Mesh;
use crate::physics::material::Material;
use crate::post;
use crate::problem::{HeldDof, Problem, ProblemError, State, Support};
use anderson::Anderson;
use elasticity::ElasticityStep;
use phase::PhaseStep;
use serde::{Deserialize, Serialize};

/// A failure of the numerics.
#[derive(Debug, thiserror::Error)]
pub enum SolverError {
    #[error(transparent)]
    Linalg(#[from] LinalgError),
    #[error("the {0} solution is not finite (NaN or infinity)")]
    NotFinite(&'static str),
    #[error(
        "the {0} is not finite (NaN or infinity): the loads, lengths or moduli are beyond what double precision can hold"
    )]
    NotFiniteEnergy(&'static str),
    #[error(transparent)]
    Problem(#[from] ProblemError),
    #[error(transparent)]
    Multigrid(#[from] multigrid::MultigridError),
    #[error("the bound-constrained phase-field solve did not converge in {0} steps")]
    BoundNotConverged(usize),
    /// The caller's [`Cancel`] flag was raised: the iteration stopped where it was.
    #[error("the run was cancelled")]
    Cancelled,
}

/// A flag another thread raises to stop a run: [`Staggered::minimise`] looks at it before
/// every staggered iteration and returns [`SolverError::Cancelled`] once it is raised, so a
/// long load step stops within one iteration (an interactive caller's Ctrl-C). Clones share
/// the flag.
#[derive(Debug, Clone, Default)]
pub struct Cancel(std::sync::Arc<std::sync::atomic::AtomicBool>);

impl Cancel {
    /// A flag not raised yet.
    pub fn new() -> Cancel {
        Cancel::default()
    }

    /// Raises the flag.
    pub fn cancel(&self) {
        self.0.store(true, std::sync::atomic::Ordering::SeqCst);
    }

    /// Whether the flag was raised.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(std::sync::atomic::Ordering::SeqCst)
    }
}

/// The irreversibility of the phase field across load steps (docs/model.md, Irreversibility).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Irreversibility {
    /// None (the paper): s heals when the load is removed.
    None,
    /// Miehe, Welschinger and Hofacker (2010): each element's driving density is
    /// max(H, Ψ(u)), H the largest Ψ of the accepted load steps; the phase step stays linear.
    History,
    /// s ≤ s_committed node by node, s_committed the phase field of the last accepted load
    /// step: a bound-constrained phase step.
    Bound,
}

/// Acceleration of the staggered iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Acceleration {
    /// Plain alternation (Algorithm 1).
    None,
    /// Anderson acceleration on the phase field, with a fall-back to the plain step.
    Anderson,
}

/// The linear solver of the elasticity half-step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ElasticitySolver {
    /// A fresh sparse Cholesky factorisation every iteration.
    Direct,
    /// Conjugate gradients preconditioned by the last Cholesky factor, warm-started from the
    /// last u; the matrix is refactorised only when that stops converging fast.
    Reuse,
    /// Conjugate gradients preconditioned by a geometric multigrid V-cycle ([`multigrid`]),
    /// warm-started from the last u: no factorisation of the fine matrix, whatever s does.
    /// Only on the structured rectangle mesh with both counts even; the configuration allows
    /// it only for the linear displacement step (with the full split's Newton tangents many
    /// solves fall back to a factorisation).
    Multigrid,
}

/// The linear solver of the phase-field half-step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PhaseSolver {
    /// A fresh sparse Cholesky factorisation every iteration.
    Direct,
    /// Jacobi-preconditioned conjugate gradients warm-started from the last s.
    Cg,
}

/// The iterative solves stop when the correction their preconditioner predicts is below
/// this fraction of the staggered tolerance ϵ at every node: for s in absolute terms, for u
/// relative to max|u|. A relative error δ in u moves s by at most about δ (Ψ is quadratic in
/// u, and s = 1/(1 + 4ℓΨ/G) in the homogeneous case), and the preconditioned operators have
/// condition numbers of order ten or less, so the linear-solver error stays about a hundred
/// times below what the stopping test can see.
const LINEAR_TOLERANCE_FRACTION: f64 = 1e-3;

/// Bounds of that fraction times ϵ.
const LINEAR_TOLERANCE_RANGE: (f64, f64) = (1e-15, 1e-8);

/// The numerical choices of a run that [`Staggered`] needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    pub elasticity: ElasticitySolver,
    pub phase: PhaseSolver,
    pub acceleration: Acceleration,
    pub anderson_depth: usize,
    /// How the phase field is kept from healing between accepted load steps.
    pub irreversibility: Irreversibility,
}

impl Default for SolverOptions {
    /// The fast defaults: lagged-factor CG for elasticity, Jacobi CG for the phase field,
    /// Anderson acceleration of depth 5.
    fn default() -> Self {
        SolverOptions {
            elasticity: ElasticitySolver::Reuse,
            phase: PhaseSolver::Cg,
            acceleration: Acceleration::Anderson,
            anderson_depth: 5,
            irreversibility: Irreversibility::None,
        }
    }
}

impl SolverOptions {
    /// The paper's plain method: a direct solve of both systems every iteration, no
    /// acceleration.
    pub fn plain() -> SolverOptions {
        SolverOptions {
            elasticity: ElasticitySolver::Direct,
            phase: PhaseSolver::Direct,
            acceleration: Acceleration::None,
            anderson_depth: 5,
            irreversibility: Irreversibility::None,
        }
    }
}

/// Time spent in each part of the half-steps, seconds, and counts of the linear solves.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Timings {
    pub elasticity_assembly: f64,
    /// The numeric factorisations of the elasticity matrix, and with multigrid its numeric
    /// setup (the Galerkin products, the smoother's blocks, the coarsest factorisation).
    pub elasticity_factor: f64,
    pub elasticity_solve: f64,
    pub phase_assembly: f64,
    pub phase_solve: f64,
    /// Displacement half-steps done.
    pub elasticity_solves: usize,
    /// Numeric factorisations of the elasticity matrix.
    pub elasticity_factorizations: usize,
    /// Conjugate-gradient iterations with the lagged elasticity factor or the multigrid
    /// cycle.
    pub elasticity_cg_iterations: usize,
    /// Newton iterations of the full tension–compression split's displacement steps (each
    /// one linear solve; 0 when the step is linear).
    pub elasticity_newton_iterations: usize,
    /// Displacement steps of the full split whose Newton iteration stopped at its cap
    /// (before converging: in the runaway of a breaking floe), the energy lowered.
    pub elasticity_newton_capped: usize,
    /// Phase-field half-steps done.
    pub phase_solves: usize,
    /// Conjugate-gradient iterations on the phase field (with bounds on s: the steps of the
    /// bound-constrained solver, [`bounded`]).
    pub phase_cg_iterations: usize,
    /// Staggered iterations whose next iterate Anderson acceleration extrapolated, and times
    /// its safeguard dropped the history (a growing residual or an untrusted step).
    pub anderson_steps: usize,
    pub anderson_restarts: usize,
    /// Accelerated iterates rejected by the energy safeguard (they raised Π).
    pub anderson_rejections: usize,
    /// Over-relaxed iterates of runaway load steps ([`OverRelaxation`]), and those the
    /// energy safeguard rejected.
    pub over_relaxed_steps: usize,
    pub over_relaxation_rejections: usize,
}

impl Timings {
    /// The sum of two runs' timings.
    pub fn plus(&self, other: &Timings) -> Timings {
        Timings {
            elasticity_assembly: self.elasticity_assembly + other.elasticity_assembly,
            elasticity_factor: self.elasticity_factor + other.elasticity_factor,
            elasticity_solve: self.elasticity_solve + other.elasticity_solve,
            phase_assembly: self.phase_assembly + other.phase_assembly,
            phase_solve: self.phase_solve + other.phase_solve,
            elasticity_solves: self.elasticity_solves + other.elasticity_solves,
            elasticity_factorizations: self.elasticity_factorizations
                + other.elasticity_factorizations,
            elasticity_cg_iterations: self.elasticity_cg_iterations
                + other.elasticity_cg_iterations,
            elasticity_newton_iterations: self.elasticity_newton_iterations
                + other.elasticity_newton_iterations,
            elasticity_newton_capped: self.elasticity_newton_capped
                + other.elasticity_newton_capped,
            phase_solves: self.phase_solves + other.phase_solves,
            phase_cg_iterations: self.phase_cg_iterations + other.phase_cg_iterations,
            anderson_steps: self.anderson_steps + other.anderson_steps,
            anderson_restarts: self.anderson_restarts + other.anderson_restarts,
            anderson_rejections: self.anderson_rejections + other.anderson_rejections,
            over_relaxed_steps: self.over_relaxed_steps + other.over_relaxed_steps,
            over_relaxation_rejections: self.over_relaxation_rejections
                + other.over_relaxation_rejections,
        }
    }
}

/// When to stop the iterations of one load step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopCriteria {
    /// ϵ: converged when max|s − s_prev| < ϵ.
    pub tolerance: f64,
    /// N: at most this many staggered iterations.
    pub max_iterations: usize,
    /// Also require the error estimate of a contraction, change·ρ/(1 − ρ) with ρ the ratio
    /// of the last two changes, to be below ϵ (never converged while ρ ≥ 1), so that a step
    /// running slowly away is not accepted for a small change.
    pub rate_aware: bool,
    /// How accurately the iterative linear solves of each iteration solve.
    pub inner: InnerTolerance,
}

impl StopCriteria {
    /// ϵ and N with the plain test max|s − s_prev| < ϵ (the paper's).
    pub const fn plain(tolerance: f64, max_iterations: usize) -> StopCriteria {
        StopCriteria {
            tolerance,
            max_iterations,
            rate_aware: false,
            inner: InnerTolerance::Fixed,
        }
    }
}

/// The accuracy of the iterative linear solves within a load step (docs/model.md, Staggered
/// minimisation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InnerTolerance {
    /// 1e-3·ϵ in every iteration.
    Fixed,
    /// From the third iteration on, [`ADAPTIVE_TOLERANCE_FRACTION`] of the last
    /// max|s − s_prev|, capped at [`ADAPTIVE_TOLERANCE_CAP`] and never below the fixed one;
    /// and the lagged elasticity factor is tried whatever the softening since it was
    /// computed, as a single-precision preconditioner
    /// ([`crate::solver::elasticity::ElasticityStep::set_inexact`]). The
    /// first two iterations, which measure the contraction ratio ρ, solve to the fixed
    /// tolerance.
    Adaptive,
    /// [`InnerTolerance::Fixed`] until max|s − s_prev| has grown in
    /// [`GROWING_LOOSEN_AFTER`] iterations in a row (the step is running away), then
    /// [`InnerTolerance::Adaptive`]'s loose solves and inexact lagged factor while it keeps
    /// growing, and the fixed tolerance again from the first iteration whose change
    /// shrinks. A step whose change never grows (every holding step measured but a few)
    /// runs exactly as with the fixed tolerance, and the loose solves serve only the
    /// iterations right after growing changes, not the decay towards a holding state,
    /// where [`InnerTolerance::Adaptive`]'s accepted one floe of the paper study as holding
    /// before its slowly growing mode had shown (docs/model.md, Critical stress).
    Growing,
}

/// [`InnerTolerance::Growing`]: consecutive growing changes before the solves loosen.
pub const GROWING_LOOSEN_AFTER: usize = 2;

/// [`InnerTolerance::Adaptive`]: the linear solves' tolerance is this fraction of the last
/// staggered change. An error δ (relative to max|u|) in u moves the next s by about δ (see
/// the fixed tolerance), so the iteration's step is perturbed by about 1 % of
/// itself: an inexact fixed-point iteration whose forcing term keeps its contraction
/// (measured on the paper's mesh: the same critical loads, the holding steps' iteration
/// counts within one or two of the fixed tolerance's; 1e-3 saves half as many
/// factorisations, 3e-2 no more).
pub const ADAPTIVE_TOLERANCE_FRACTION: f64 = 1e-2;

/// [`InnerTolerance::Adaptive`]'s tolerance at most (relative to max|u|): in a breaking
/// step, where max|s − s_prev| is of order one, u is still solved to 0.1 %.
pub const ADAPTIVE_TOLERANCE_CAP: f64 = 1e-3;

/// Over-relaxation of a running-away load step (docs/model.md, Critical stress): once
/// max|s − s_prev| has grown for `after` consecutive iterations, each next iterate is
/// s_prev + ω(S(U(s_prev)) − s_prev), projected into the bounds of s, unless an
/// over-relaxed iterate has raised the total potential (then the plain one is taken and the
/// step goes on without over-relaxation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OverRelaxation {
    /// ω > 1.
    pub factor: f64,
    /// Consecutive growing changes before the first over-relaxed iterate.
    pub after: usize,
}

/// How the change of the staggered iteration has been growing: what a caller's stop test
/// may ask ([`Staggered::growth`]) to see a load step running away from every stable state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Growth {
    /// Consecutive iterations, up to the last, whose max|s − s_prev| exceeded the previous
    /// iteration's (0 when the last one did not).
    pub iterations: usize,
    /// max|u| after the load step's first displacement solve, m (the response of the state
    /// the step started from to its load); +∞ before it.
    pub first_displacement: f64,
    /// The longest run of growing changes so far in this load step.
    pub longest: usize,
}

impl Growth {
    const NONE: Growth = Growth {
        iterations: 0,
        first_displacement: f64::INFINITY,
        longest: 0,
    };

    /// The run of growing changes ended (or has not begun); the step's first max|u| and
    /// longest run stay.
    fn ended(self) -> Growth {
        Growth {
            first_displacement: self.first_displacement,
            longest: self.longest,
            ..Growth::NONE
        }
    }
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
    /// ρ: the second iteration's max|s − s_prev| over the first's (`None` before two
    /// iterations), a free measure of how close the load is to a stability limit.
    pub contraction: Option<f64>,
}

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

/// Both half-steps of a problem, its state (u, s) and the loads at the current load factor.
pub struct Staggered {
    discretisation: Discretisation,
    options: SolverOptions,
    elasticity: ElasticityStep,
    phase: PhaseStep,
    state: State,
    /// Nodal forces at load factor 1, N per displacement dof.
    reference_loads: Vec<f64>,
    /// Nodal forces now, N per displacement dof.
    loads: Vec<f64>,
    /// Held dofs whose values (m at factor 1) the load factor scales.
    scaled_dofs: Vec<(usize, f64)>,
    /// The driving energy density per element, per metre of thickness (J/m³).
    driving: Vec<f64>,
    /// Per node: whether Ψ⁺ < Ψ⁻ on every element around it (the hybrid split's reset).
    compression_dominated: Vec<bool>,
    timings: Timings,
    /// Accuracy of the iterative linear solves (see [`LINEAR_TOLERANCE_FRACTION`]).
    linear_tolerance: f64,
    /// Anderson acceleration and its iterates (free phase-field unknowns).
    anderson: Option<Anderson>,
    s_previous: Vec<f64>,
    s_iterate: Vec<f64>,
    s_next: Vec<f64>,
    /// The plain image S(U(x)) of the last accelerated iterate, kept for the safeguard.
    s_plain: Vec<f64>,
    /// The growth of the change in the current (or last) [`Staggered::minimise`].
    growth: Growth,
    /// `history`: H per element, the largest driving density of the accepted steps
    /// (J/m³ per metre of thickness); empty otherwise.
    history: Vec<f64>,
    /// `bound`: the phase field of the last accepted step, per node; empty otherwise.
    committed_phase: Vec<f64>,
    /// The caller's flag that stops [`Staggered::minimise`] (none: it runs to its end).
    cancel: Option<Cancel>,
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
        Ok(Staggered {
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
        })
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

    /// Half-step (a): minimises over u for the current s (eq. 6).
    pub fn solve_displacement(&mut self) -> Result<(), SolverError> {
        let problem = &self.discretisation.problem;
        self.elasticity.solve(
            &problem.mesh,
            &self.discretisation.elements,
            &problem.material,
            &self.state.s,
            &self.loads,
            &mut self.state.u,
            self.linear_tolerance,
            &mut self.timings,
        )
    }

    /// Half-step (b): minimises over s for the current u (eq. 7); with the hybrid split,
    /// then resets s to 1 where compression dominates (the hybrid reset, docs/model.md).
    pub fn solve_phase(&mut self) -> Result<(), SolverError> {
        let problem = &self.discretisation.problem;
        self.phase.solve(
            &problem.mesh,
            &self.discretisation.elements,
            &problem.material,
            &self.state.u,
            &mut self.state.s,
            &mut self.driving,
            phase::Committed {
                history: (!self.history.is_empty()).then_some(&self.history[..]),
                upper: (!self.committed_phase.is_empty()).then_some(&self.committed_phase[..]),
            },
            self.linear_tolerance,
            &mut self.timings,
        )?;
        if problem.material.hybrid_reset() {
            self.hybrid_reset();
        }
        Ok(())
    }

    /// The hybrid split's constraint Ψ⁺ < Ψ⁻ ⇒ s = 1 (Ambati, Gerasimov & De Lorenzis 2015;
    /// docs/model.md, Tension–compression split), made nodal: a free node is reset to s = 1 when
    /// Ψ⁺ < Ψ⁻ on every element around it, so that damage stays possible wherever any
    /// element next to the node is tension-dominated; with the bound of
    /// `irreversibility = "bound"`, to the committed s instead (a crack that is pressed
    /// shut does not heal).
    fn hybrid_reset(&mut self) {
        let problem = &self.discretisation.problem;
        let (mesh, elements, material) = (
            &problem.mesh,
            &self.discretisation.elements,
            &problem.material,
        );
        self.compression_dominated
            .iter_mut()
            .for_each(|c| *c = true);
        for (t, nodes) in mesh.triangles().iter().enumerate() {
            let r = material.split_response(elements.strain(t, *nodes, &self.state.u));
            if r.energy_plus >= r.energy_minus {
                for &n in nodes {
                    self.compression_dominated[n] = false;
                }
            }
        }
        let dofs = self.phase.dofs();
        for (n, &reset) in self.compression_dominated.iter().enumerate() {
            if reset && !dofs.is_fixed(n) {
                // With `irreversibility = "bound"` a reset never heals below the bound.
                self.state.s[n] = self.committed_phase.get(n).map_or(1.0, |b| b.min(1.0));
            }
        }
        self.phase.warm_start(&self.state.s);
    }

    /// Runs staggered iterations (a), (b) until max|s − s_prev| < ϵ, `max_iterations` are
    /// done, or `stop` (asked after every iteration) says to end; the [`Cancel`] flag, if
    /// set and raised, ends it before any iteration with [`SolverError::Cancelled`]. With Anderson
    /// acceleration, s_prev is the iterate the last iteration started from and the next
    /// iterate combines the history; the state left is always a plain half-step pair
    /// (u = U(s_prev), s = S(u)).
    pub fn minimise(
        &mut self,
        criteria: StopCriteria,
        stop: impl FnMut(&Staggered) -> bool,
    ) -> Result<Outcome, SolverError> {
        self.minimise_with(criteria, None, stop)
    }

    /// [`Staggered::minimise`], and with `over_relaxation`, over-relaxed iterates once the
    /// change has been growing ([`OverRelaxation`]): for load steps that a caller stops
    /// as soon as its test says the floe has broken, where only that verdict matters (an
    /// over-relaxed iteration need not follow the plain one's path to its state). While an
    /// iterate is over-relaxed Anderson acceleration takes no step and its history is
    /// dropped.
    pub fn minimise_with(
        &mut self,
        criteria: StopCriteria,
        over_relaxation: Option<OverRelaxation>,
        mut stop: impl FnMut(&Staggered) -> bool,
    ) -> Result<Outcome, SolverError> {
        self.set_linear_tolerance_for(criteria.tolerance);
        let fixed_tolerance = self.linear_tolerance;
        let adaptive = criteria.inner == InnerTolerance::Adaptive;
        self.elasticity.set_inexact(adaptive);
        let outcome = self.iterate(criteria, over_relaxation, fixed_tolerance, &mut stop);
        self.linear_tolerance = fixed_tolerance;
        self.elasticity.set_inexact(false);
        outcome
    }

    /// The iterations of [`Staggered::minimise_with`], whose linear solves start at
    /// `fixed_tolerance` (and, with [`InnerTolerance::Adaptive`], loosen from it).
    fn iterate(
        &mut self,
        criteria: StopCriteria,
        over_relaxation: Option<OverRelaxation>,
        fixed_tolerance: f64,
        stop: &mut impl FnMut(&Staggered) -> bool,
    ) -> Result<Outcome, SolverError> {
        self.s_previous.copy_from_slice(&self.state.s);
        self.growth = Growth::NONE;
        // s_iterate: the free values of the iterate each iteration starts from.
        if let Some(anderson) = &mut self.anderson {
            anderson.reset();
        }
        if self.anderson.is_some() || over_relaxation.is_some() {
            self.s_iterate.copy_from_slice(self.phase.unknowns());
        }
        let mut outcome = Outcome {
            iterations: 0,
            max_phase_change: f64::INFINITY,
            converged: false,
            stopped: false,
            contraction: None,
        };
        let mut first_change = f64::NAN;
        let mut last_change = f64::NAN;
        // After an extrapolated step (Anderson's or over-relaxed): the total potential of the
        // plain state it replaced, which the extrapolated iterate must not exceed once its u
        // is known, and whether it was over-relaxed.
        let mut potential_to_beat: Option<(f64, bool)> = None;
        let mut relaxation_allowed = over_relaxation.is_some();
        while outcome.iterations < criteria.max_iterations {
            if self.cancel.as_ref().is_some_and(Cancel::is_cancelled) {
                return Err(SolverError::Cancelled);
            }
            self.solve_displacement()?;
            if outcome.iterations == 0 {
                self.growth.first_displacement = self.max_displacement();
            }
            if let Some((plain, relaxed)) = potential_to_beat.take() {
                // Energy safeguard: plain alternation never raises Π, so an extrapolated
                // iterate that does is rejected for the plain one (one extra elasticity
                // solve), and the history is dropped.
                if self.total_potential() > plain + 1e-12 * plain.abs() {
                    self.phase.set_unknowns(&self.s_plain, &mut self.state.s);
                    self.s_iterate.copy_from_slice(&self.s_plain);
                    self.s_previous.copy_from_slice(&self.state.s);
                    if let Some(anderson) = &mut self.anderson {
                        anderson.reset();
                    }
                    if relaxed {
                        self.timings.over_relaxation_rejections += 1;
                        relaxation_allowed = false;
                    } else {
                        self.timings.anderson_rejections += 1;
                    }
                    self.solve_displacement()?;
                }
            }
            self.solve_phase()?;
            outcome.iterations += 1;
            let mut change: f64 = 0.0;
            for (prev, &now) in self.s_previous.iter().zip(&self.state.s) {
                change = change.max((now - *prev).abs());
            }
            outcome.max_phase_change = change;
            match outcome.iterations {
                1 => first_change = change,
                2 if first_change > 0.0 => outcome.contraction = Some(change / first_change),
                _ => {}
            }
            let ratio = change / last_change;
            last_change = change;
            if ratio > 1.0 {
                self.growth.iterations += 1;
                self.growth.longest = self.growth.longest.max(self.growth.iterations);
            } else {
                self.growth = self.growth.ended();
            }
            // The next iteration's linear tolerance.
            let loose = fixed_tolerance
                .max((ADAPTIVE_TOLERANCE_FRACTION * change).min(ADAPTIVE_TOLERANCE_CAP));
            match criteria.inner {
                InnerTolerance::Fixed => {}
                InnerTolerance::Adaptive => {
                    if outcome.iterations >= 2 {
                        self.linear_tolerance = loose;
                    }
                }
                InnerTolerance::Growing => {
                    let loosen = self.growth.iterations >= GROWING_LOOSEN_AFTER;
                    self.linear_tolerance = if loosen { loose } else { fixed_tolerance };
                    self.elasticity.set_inexact(loosen);
                }
            }
            if stop(self) {
                outcome.stopped = true;
                break;
            }
            let estimate_small = !criteria.rate_aware
                || change == 0.0
                || (ratio < 1.0 && change * ratio / (1.0 - ratio) < criteria.tolerance);
            if change < criteria.tolerance && estimate_small {
                outcome.converged = true;
                break;
            }
            let relax =
                over_relaxation.filter(|r| relaxation_allowed && self.growth.iterations >= r.after);
            if let Some(relaxation) = relax {
                let omega = relaxation.factor;
                for ((next, &x), &g) in self
                    .s_next
                    .iter_mut()
                    .zip(&self.s_iterate)
                    .zip(self.phase.unknowns())
                {
                    *next = x + omega * (g - x);
                }
                self.s_plain.copy_from_slice(self.phase.unknowns());
                potential_to_beat = Some((self.total_potential(), true));
                if let Some(anderson) = &mut self.anderson {
                    anderson.reset();
                }
                self.timings.over_relaxed_steps += 1;
            } else if let Some(anderson) = &mut self.anderson {
                let restarts = anderson.restarts;
                let accelerated =
                    anderson.step(&self.s_iterate, self.phase.unknowns(), &mut self.s_next);
                self.timings.anderson_restarts += anderson.restarts - restarts;
                if accelerated {
                    self.timings.anderson_steps += 1;
                    self.s_plain.copy_from_slice(self.phase.unknowns());
                    potential_to_beat = Some((self.total_potential(), false));
                }
            } else if over_relaxation.is_some() {
                self.s_next.copy_from_slice(self.phase.unknowns());
            }
            if relax.is_some() || self.anderson.is_some() {
                // An extrapolated iterate may leave the bounds: project it back.
                let upper = (!self.committed_phase.is_empty()).then_some(&self.committed_phase[..]);
                self.phase.project(&mut self.s_next, upper);
                self.phase.set_unknowns(&self.s_next, &mut self.state.s);
            }
            if self.anderson.is_some() || over_relaxation.is_some() {
                self.s_iterate.copy_from_slice(&self.s_next);
            }
            self.s_previous.copy_from_slice(&self.state.s);
        }
        self.check_finite()?;
        Ok(outcome)
    }

    /// How the change of the last [`Staggered::minimise`] has been growing, up to its last
    /// iteration.
    pub fn growth(&self) -> Growth {
        self.growth
    }

    /// Fails when the state's energies are not finite: the half-steps check their solutions,
    /// but finite displacements can still square to an infinite energy density (a
    /// displacement of 1e200 m), or a huge ℓ times a zero gradient can make the surface
    /// energy NaN; such a state is a numerical failure, not a result.
    fn check_finite(&self) -> Result<(), SolverError> {
        if !self.driving.iter().all(|v| v.is_finite()) {
            return Err(SolverError::NotFiniteEnergy("driving energy density"));
        }
        if !self.elastic_energy().is_finite() {
            return Err(SolverError::NotFiniteEnergy("elastic energy"));
        }
        if !self.surface_energy().is_finite() {
            return Err(SolverError::NotFiniteEnergy("surface energy"));
        }
        Ok(())
    }

    /// The elastic energy the displacement half-step minimises ([`post::elastic_energy`]), J.
    pub fn elastic_energy(&self) -> f64 {
        post::elastic_energy(&self.discretisation, &self.state)
    }

    /// G ∫ ((1−s)²/(4ℓ) + ℓ|∇s|²) dx, J, with the same mass integration as the phase-field
    /// matrix.
    pub fn surface_energy(&self) -> f64 {
        post::surface_energy(&self.discretisation, &self.state)
    }

    /// The work of the nodal loads, Σ f·u, J.
    pub fn external_work(&self) -> f64 {
        post::external_work(&self.loads, &self.state.u)
    }

    /// The total potential Π = E(u, s) − ∫ t·u ds, J (docs/model.md, Staggered minimisation).
    pub fn total_potential(&self) -> f64 {
        self.elastic_energy() + self.surface_energy() - self.external_work()
    }

    /// min s, max s.
    pub fn phase_range(&self) -> (f64, f64) {
        self.state.phase_range()
    }

    /// max over nodes of the displacement's vector norm, m; for a free floe, of the
    /// displacement less its best-fitting rigid motion ([`post::rigid_fit`]), so that a floe
    /// that drifts or turns as a whole is not taken for a broken one.
    pub fn max_displacement(&self) -> f64 {
        match self.problem().support {
            Support::Held => self.state.max_displacement(),
            Support::Free => {
                let rigid = post::rigid_fit(&self.discretisation, &self.state);
                let nodes = self.mesh().nodes();
                self.state
                    .u
                    .chunks_exact(2)
                    .zip(nodes)
                    .map(|(u, x)| {
                        let r = rigid.at(*x);
                        (u[0] - r[0]).hypot(u[1] - r[1])
                    })
                    .fold(0.0, f64::max)
            }
        }
    }

    /// The driving density of the last phase-field solve, per element, per metre of thickness.
    pub fn driving_density(&self) -> &[f64] {
        &self.driving
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{Diagonal, Mesh};
    use crate::physics::thickness::Thickness;
    use crate::problem::{Component, Dirichlet, Load};

    #[test]
    fn a_raised_cancel_flag_stops_the_iteration() {
        let mesh = Mesh::rectangle(100.0, 100.0, 4, 4, Diagonal::Right);
        let problem = Problem::new(mesh, Thickness::uniform(1.0), Material::default())
            .dirichlet(Dirichlet::patch("right", Component::Both, 0.0))
            .load(Load::traction("left", [-1.0, 0.0]));
        let mut solver = Staggered::new(problem, SolverOptions::plain()).unwrap();
        solver.set_load_factor(1e4);
        let cancel = Cancel::new();
        solver.set_cancel(Some(cancel.clone()));
        let criteria = StopCriteria::plain(1e-6, 100);
        // Not raised: the step runs (and converges, well below the critical load).
        assert!(solver.minimise(criteria, |_| false).unwrap().converged);
        // Raised by a clone: the next step stops before its first iteration.
        cancel.cancel();
        assert!(matches!(
            solver.minimise(criteria, |_| false),
            Err(SolverError::Cancelled)
        ));
    }
}
