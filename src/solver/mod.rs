//! The staggered minimisation of the phase-field energy (docs/model.md; paper Algorithm 1).
//!
//! [`Staggered`] runs the two half-steps of a [`Problem`](crate::problem::Problem):
//! [`elasticity::ElasticityStep`] (half-step (a)) and [`phase::PhaseStep`] (half-step (b)),
//! each owning its system and its solver strategy, over one [`State`]; Anderson acceleration
//! ([`anderson`]) combines their iterates; with bounds on s (AT1, the irreversibility bound)
//! the phase step is the bound-constrained programme of [`bounded`], and
//! [`Staggered::commit`] accepts a load step for the irreversibility constraint (docs/model.md,
//! Irreversibility). Sparsity patterns, orderings and symbolic factors are built once in
//! [`Staggered::new`]; each half-step refills the matrix values in place, refactorises into
//! owned buffers and solves, allocating nothing. Dirichlet conditions are eliminated (the
//! constrained unknowns are not in the systems and their values are lifted to the
//! right-hand side, [`crate::fem::dofs`]), so both systems stay symmetric positive definite.
//!
//! The entry point is [`Staggered::new`], once per problem, then [`Staggered::minimise`] for
//! each load step. The files: `setup.rs` (the set-up, and the state a caller reads and sets
//! between load steps), `half_steps.rs` (the two half-steps), `iterate.rs` (Algorithm 1's
//! iteration of a load step), `energies.rs` (the energies of the state), and what a caller
//! chooses and reads back: `options.rs` ([`SolverOptions`]), `criteria.rs`
//! ([`StopCriteria`]), `timings.rs` ([`Timings`]).

pub mod anderson;
pub mod bounded;
mod criteria;
pub mod elasticity;
mod energies;
mod half_steps;
mod iterate;
pub mod multigrid;
mod options;
pub mod phase;
mod setup;
mod timings;

pub use criteria::{
    ADAPTIVE_TOLERANCE_CAP, ADAPTIVE_TOLERANCE_FRACTION, GROWING_LOOSEN_AFTER, InnerTolerance,
    OverRelaxation, StopCriteria,
};
use criteria::{LINEAR_TOLERANCE_FRACTION, LINEAR_TOLERANCE_RANGE};
pub use iterate::{Growth, Outcome};
pub use options::{
    Acceleration, Cancel, ElasticitySolver, Irreversibility, PhaseSolver, SolverOptions,
};
pub use setup::Snapshot;
pub use timings::Timings;

use crate::fem::Discretisation;
use crate::linalg::LinalgError;
use crate::problem::{ProblemError, State};
use anderson::Anderson;
use elasticity::ElasticityStep;
use phase::PhaseStep;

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
