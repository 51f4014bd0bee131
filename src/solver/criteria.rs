//! When the iterations of one load step stop ([`StopCriteria`]), how accurately their linear
//! solves solve ([`InnerTolerance`] and the tolerances behind it), and the over-relaxation of
//! a running-away step ([`OverRelaxation`]).

use serde::{Deserialize, Serialize};

/// The iterative solves stop when the correction their preconditioner predicts is below
/// this fraction of the staggered tolerance ϵ at every node: for s in absolute terms, for u
/// relative to max|u|. A relative error δ in u moves s by at most about δ (Ψ is quadratic in
/// u, and s = 1/(1 + 4ℓΨ/G) in the homogeneous case), and the preconditioned operators have
/// condition numbers of order ten or less, so the linear-solver error stays about a hundred
/// times below what the stopping test can see.
pub(super) const LINEAR_TOLERANCE_FRACTION: f64 = 1e-3;

/// Bounds of that fraction times ϵ.
pub(super) const LINEAR_TOLERANCE_RANGE: (f64, f64) = (1e-15, 1e-8);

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
