//! Where the time of the half-steps goes, and how many linear solves they took
//! ([`Timings`]).

use serde::Serialize;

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
    ///
    /// [`bounded`]: super::bounded
    pub phase_cg_iterations: usize,
    /// Staggered iterations whose next iterate Anderson acceleration extrapolated, and times
    /// its safeguard dropped the history (a growing residual or an untrusted step).
    pub anderson_steps: usize,
    pub anderson_restarts: usize,
    /// Accelerated iterates rejected by the energy safeguard (they raised Π).
    pub anderson_rejections: usize,
    /// Over-relaxed iterates of runaway load steps ([`OverRelaxation`]), and those the
    /// energy safeguard rejected.
    ///
    /// [`OverRelaxation`]: super::OverRelaxation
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
