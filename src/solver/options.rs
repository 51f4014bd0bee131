//! The numerical choices of a run ([`SolverOptions`]: the linear solvers of the two
//! half-steps, the acceleration, the irreversibility) and the flag that cancels it
//! ([`Cancel`]).

use serde::{Deserialize, Serialize};

/// A flag another thread raises to stop a run: [`Staggered::minimise`] looks at it before
/// every staggered iteration and returns [`SolverError::Cancelled`] once it is raised, so a
/// long load step stops within one iteration (an interactive caller's Ctrl-C). Clones share
/// the flag.
///
/// [`Staggered::minimise`]: super::Staggered::minimise
/// [`SolverError::Cancelled`]: super::SolverError::Cancelled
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
    ///
    /// [`multigrid`]: super::multigrid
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

/// The numerical choices of a run that [`Staggered`] needs.
///
/// [`Staggered`]: super::Staggered
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    pub elasticity: ElasticitySolver,
    pub phase: PhaseSolver,
    pub acceleration: Acceleration,
    pub anderson_depth: usize,
    /// How the phase field is kept from healing between accepted load steps.
    pub irreversibility: Irreversibility,
    /// Threads of the sparse Cholesky factorisations and triangular solves (faer's
    /// supernodal kernels, on the current rayon pool); 1 keeps them sequential, as the
    /// floes of an ensemble run (one thread each). The numbers do not depend on it
    /// (docs/performance.md, "Both cores for one floe").
    pub threads: usize,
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
            threads: 1,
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
            threads: 1,
        }
    }
}
