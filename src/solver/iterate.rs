//! Algorithm 1's iteration of one load step ([`Staggered::minimise`]): the half-steps in
//! turn until the phase field stops changing, with Anderson acceleration or over-relaxation of
//! the phase-field iterates, the energy safeguard that rejects an extrapolated iterate, and the
//! linear solves' tolerance set iteration by iteration.

use super::{
    ADAPTIVE_TOLERANCE_CAP, ADAPTIVE_TOLERANCE_FRACTION, Cancel, GROWING_LOOSEN_AFTER,
    InnerTolerance, OverRelaxation, SolverError, Staggered, StopCriteria,
};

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
    pub(super) const NONE: Growth = Growth {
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

impl Staggered {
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
        self.start_iterations(over_relaxation.is_some());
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
            if let Some((plain, relaxed)) = potential_to_beat.take()
                && self.safeguard(plain, relaxed)?
            {
                relaxation_allowed = false;
            }
            self.solve_phase()?;
            outcome.iterations += 1;
            let change = self.phase_change();
            outcome.max_phase_change = change;
            match outcome.iterations {
                1 => first_change = change,
                2 if first_change > 0.0 => outcome.contraction = Some(change / first_change),
                _ => {}
            }
            let ratio = change / last_change;
            last_change = change;
            self.record_growth(ratio);
            self.set_next_tolerance(criteria.inner, fixed_tolerance, change, outcome.iterations);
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
            potential_to_beat = self.next_iterate(relax, over_relaxation.is_some());
        }
        self.check_finite()?;
        Ok(outcome)
    }

    /// The start of a load step's iterations: s_prev is the current s, no growth yet, no
    /// Anderson history, and (with acceleration or `over_relaxing`) s_iterate, the free values
    /// of the iterate each iteration starts from, is the current one.
    fn start_iterations(&mut self, over_relaxing: bool) {
        self.s_previous.copy_from_slice(&self.state.s);
        self.growth = Growth::NONE;
        if let Some(anderson) = &mut self.anderson {
            anderson.reset();
        }
        if self.anderson.is_some() || over_relaxing {
            self.s_iterate.copy_from_slice(self.phase.unknowns());
        }
    }

    /// The energy safeguard, once the displacement of an extrapolated iterate is known: plain
    /// alternation never raises Π, so an extrapolated iterate whose Π exceeds `plain` (that of
    /// the plain state it replaced) is rejected for the plain one (one extra elasticity
    /// solve), and the history is dropped. Returns whether an over-relaxed (`relaxed`)
    /// iterate was rejected, after which the step goes on without over-relaxation.
    fn safeguard(&mut self, plain: f64, relaxed: bool) -> Result<bool, SolverError> {
        let rejected = self.total_potential() > plain + 1e-12 * plain.abs();
        if rejected {
            self.phase.set_unknowns(&self.s_plain, &mut self.state.s);
            self.s_iterate.copy_from_slice(&self.s_plain);
            self.s_previous.copy_from_slice(&self.state.s);
            if let Some(anderson) = &mut self.anderson {
                anderson.reset();
            }
            if relaxed {
                self.timings.over_relaxation_rejections += 1;
            } else {
                self.timings.anderson_rejections += 1;
            }
            self.solve_displacement()?;
        }
        Ok(rejected && relaxed)
    }

    /// max|s − s_prev| over the nodes.
    fn phase_change(&self) -> f64 {
        let mut change: f64 = 0.0;
        for (prev, &now) in self.s_previous.iter().zip(&self.state.s) {
            change = change.max((now - *prev).abs());
        }
        change
    }

    /// Counts a growing change (`ratio`, this iteration's change over the last one's, above
    /// 1) or ends the run of growing changes.
    fn record_growth(&mut self, ratio: f64) {
        if ratio > 1.0 {
            self.growth.iterations += 1;
            self.growth.longest = self.growth.longest.max(self.growth.iterations);
        } else {
            self.growth = self.growth.ended();
        }
    }

    /// The next iteration's linear tolerance after `iterations` iterations whose last
    /// changed s by `change` (see [`InnerTolerance`]).
    fn set_next_tolerance(
        &mut self,
        inner: InnerTolerance,
        fixed_tolerance: f64,
        change: f64,
        iterations: usize,
    ) {
        let loose =
            fixed_tolerance.max((ADAPTIVE_TOLERANCE_FRACTION * change).min(ADAPTIVE_TOLERANCE_CAP));
        match inner {
            InnerTolerance::Fixed => {}
            InnerTolerance::Adaptive => {
                if iterations >= 2 {
                    self.linear_tolerance = loose;
                }
            }
            InnerTolerance::Growing => {
                let loosen = self.growth.iterations >= GROWING_LOOSEN_AFTER;
                self.linear_tolerance = if loosen { loose } else { fixed_tolerance };
                self.elasticity.set_inexact(loosen);
            }
        }
    }

    /// The iterate the next iteration starts from: over-relaxed (`relax`), Anderson's
    /// extrapolation, or the plain one, projected into the bounds of s; `over_relaxing` when
    /// the step may over-relax at all. Returns the total potential of the plain state an
    /// extrapolated iterate replaced, for [`Staggered::safeguard`], and whether it was
    /// over-relaxed.
    fn next_iterate(
        &mut self,
        relax: Option<OverRelaxation>,
        over_relaxing: bool,
    ) -> Option<(f64, bool)> {
        let mut potential_to_beat = None;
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
        } else if over_relaxing {
            self.s_next.copy_from_slice(self.phase.unknowns());
        }
        if relax.is_some() || self.anderson.is_some() {
            // An extrapolated iterate may leave the bounds: project it back.
            let upper = (!self.committed_phase.is_empty()).then_some(&self.committed_phase[..]);
            self.phase.project(&mut self.s_next, upper);
            self.phase.set_unknowns(&self.s_next, &mut self.state.s);
        }
        if self.anderson.is_some() || over_relaxing {
            self.s_iterate.copy_from_slice(&self.s_next);
        }
        self.s_previous.copy_from_slice(&self.state.s);
        potential_to_beat
    }

    /// How the change of the last [`Staggered::minimise`] has been growing, up to its last
    /// iteration.
    pub fn growth(&self) -> Growth {
        self.growth
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{Diagonal, Mesh};
    use crate::physics::material::Material;
    use crate::physics::thickness::Thickness;
    use crate::problem::{Component, Dirichlet, Load, Problem};
    use crate::solver::SolverOptions;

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
