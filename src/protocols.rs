//! The experiment protocols as functions over a solver: displacement loading to a converged
//! state, and the traction ramp (or its bisection) to the first load factor at which a
//! fracture test holds (MODEL.md, Critical stress). They take a [`Staggered`] set up for a
//! [`crate::problem::Problem`] whose loads are the unit load case (the protocol scales them
//! by the load factor), and the weights of the force they report as the step's `reaction`
//! ([`crate::post::elastic_force`]). Nothing here knows the configuration.

use crate::post;
use crate::solver::{Outcome, SolverError, Staggered, StopCriteria};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// How the traction ramp looks for the critical load (the first load of start + k·step at
/// which the floe breaks).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Search {
    /// Every load in turn, each step starting from the previous one (the paper).
    Ramp,
    /// Bisection over the ramp's loads, each probe starting from the state of the highest
    /// load known to hold.
    Bisect,
}

/// How each load step starts (MODEL.md, Staggered minimisation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StartFrom {
    /// From the previous step's (u, s).
    Continue,
    /// From s = 1 (Algorithm 1 literally).
    Reset,
}

/// What one load step did (a line of `summary.json`'s `steps`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepRecord {
    /// The load factor (for the paper's unit traction, L in N/m); `None` for displacement
    /// loading.
    pub load: Option<f64>,
    pub iterations: usize,
    pub converged: bool,
    pub max_phase_change: f64,
    pub min_phase: f64,
    pub max_phase: f64,
    /// max over nodes of |u|, m.
    pub max_displacement: f64,
    /// The force the floe transmits through the loaded part of its boundary in the loaded
    /// direction, N (measured: [`post::elastic_force`] with the protocol's weights).
    pub reaction: f64,
    /// J.
    pub elastic_energy: f64,
    /// J.
    pub surface_energy: f64,
    pub fractured: bool,
    pub seconds: f64,
}

impl StepRecord {
    /// The record of a load step that has just ended, from the solver's state.
    pub fn of(
        solver: &Staggered,
        load: Option<f64>,
        outcome: &Outcome,
        reaction: f64,
        fractured: bool,
        started: Instant,
    ) -> StepRecord {
        let (min_phase, max_phase) = solver.phase_range();
        StepRecord {
            load,
            iterations: outcome.iterations,
            converged: outcome.converged,
            max_phase_change: outcome.max_phase_change,
            min_phase,
            max_phase,
            max_displacement: solver.max_displacement(),
            reaction,
            elastic_energy: solver.elastic_energy(),
            surface_energy: solver.surface_energy(),
            fractured,
            seconds: started.elapsed().as_secs_f64(),
        }
    }
}

/// The paper's test of complete fracture under load control: min s below `min_phase` and
/// max |u| above `min_displacement` (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TractionFracture {
    pub min_phase: f64,
    pub min_displacement: f64,
}

impl TractionFracture {
    /// Whether the solver's state has broken.
    pub fn holds(&self, solver: &Staggered) -> bool {
        solver.phase_range().0 < self.min_phase && solver.max_displacement() > self.min_displacement
    }
}

/// How a load-controlled run proceeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RampOptions {
    /// The load factors tried are start + k·step ≤ max.
    pub start: f64,
    pub step: f64,
    pub max: f64,
    pub search: Search,
    /// How each load step starts.
    pub start_from: StartFrom,
    /// End a step's iterations as soon as the fracture test holds.
    pub early_stop: bool,
    pub criteria: StopCriteria,
    pub fracture: TractionFracture,
}

impl Default for RampOptions {
    /// The paper's section 3.3 ramp: L = 5, 10, … ≤ 100 kN/m (for the unit traction of
    /// 1 N/m), each step from the previous state, ϵ = 1e-6, N = 5000, stopped early once the
    /// floe has broken (min s < 1e-3 and max |u| > 1 m).
    fn default() -> Self {
        RampOptions {
            start: 5e3,
            step: 5e3,
            max: 1e5,
            search: Search::Ramp,
            start_from: StartFrom::Continue,
            early_stop: true,
            criteria: StopCriteria {
                tolerance: 1e-6,
                max_iterations: 5000,
            },
            fracture: TractionFracture {
                min_phase: 1e-3,
                min_displacement: 1.0,
            },
        }
    }
}

/// The result of a ramp.
#[derive(Debug, Clone, PartialEq)]
pub struct RampOutcome {
    /// The steps in the order they ran.
    pub steps: Vec<StepRecord>,
    /// The first load factor at which the floe broke.
    pub critical_load: Option<f64>,
}

/// Raises the load factor through `options`' loads until the fracture test holds (or
/// bisects over them), reporting the force with `probe` weights; `on_step` sees every step as
/// it finishes, with the solver's state at its end.
pub fn traction_ramp(
    solver: &mut Staggered,
    probe: &[f64],
    options: &RampOptions,
    mut on_step: impl FnMut(&StepRecord, &Staggered),
) -> Result<RampOutcome, SolverError> {
    // The loads are multiples of the step, not a running sum, so that they stay exact.
    let count = ((options.max - options.start) / options.step + 1e-9).floor() as usize + 1;
    let load_of = |k: usize| options.start + k as f64 * options.step;
    let mut steps = Vec::new();
    let mut critical_load = None;
    match options.search {
        Search::Ramp => {
            for k in 0..count {
                let record = load_step(solver, probe, options, load_of(k))?;
                on_step(&record, solver);
                let broke = record.fractured;
                steps.push(record);
                if broke {
                    critical_load = Some(load_of(k));
                    break;
                }
            }
        }
        Search::Bisect => {
            // Invariant: every load up to index `held` holds (None: none tried yet, the
            // intact state), and index `broke` breaks (count: none found yet).
            let mut held: Option<usize> = None;
            let mut broke = count;
            let mut saved = solver.state().clone();
            loop {
                let low = held.map_or(0, |h| h + 1);
                if low >= broke {
                    break;
                }
                let mid = (low + broke - 1) / 2;
                solver.set_state(&saved);
                let record = load_step(solver, probe, options, load_of(mid))?;
                on_step(&record, solver);
                if record.fractured {
                    broke = mid;
                } else {
                    held = Some(mid);
                    saved.clone_from(solver.state());
                }
                steps.push(record);
            }
            if broke < count {
                critical_load = Some(load_of(broke));
            }
        }
    }
    Ok(RampOutcome {
        steps,
        critical_load,
    })
}

/// One step of a ramp at load factor `load`.
fn load_step(
    solver: &mut Staggered,
    probe: &[f64],
    options: &RampOptions,
    load: f64,
) -> Result<StepRecord, SolverError> {
    let started = Instant::now();
    if options.start_from == StartFrom::Reset {
        let ones = vec![1.0; solver.mesh().node_count()];
        solver.set_phase_field(&ones);
    }
    solver.set_load_factor(load);
    let test = options.fracture;
    let early = options.early_stop;
    let outcome = solver.minimise(options.criteria, |s| early && test.holds(s))?;
    let fractured = test.holds(solver);
    let reaction = post::elastic_force(solver.discretisation(), solver.state(), probe);
    Ok(StepRecord::of(
        solver,
        Some(load),
        &outcome,
        reaction,
        fractured,
        started,
    ))
}

/// The paper's test of complete fracture under displacement control: min s below
/// `min_phase` and the reaction below `residual_fraction` of the intact floe's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplacementFracture {
    pub min_phase: f64,
    pub residual_fraction: f64,
}

impl Default for DisplacementFracture {
    /// The paper's s* = 1e-3 and a residual reaction below 10 % of the intact one.
    fn default() -> Self {
        DisplacementFracture {
            min_phase: 1e-3,
            residual_fraction: 0.1,
        }
    }
}

/// The result of a displacement-loaded run.
#[derive(Debug, Clone, PartialEq)]
pub struct DisplacementOutcome {
    pub step: StepRecord,
    /// The intact floe's (s ≡ 1) force with the same weights at the same displacement, N.
    pub intact_reaction: f64,
}

/// Minimises at the problem's prescribed displacements from the intact state (which the
/// solver must hold), measuring the force with `probe` weights before and after.
pub fn displacement_loading(
    solver: &mut Staggered,
    probe: &[f64],
    criteria: StopCriteria,
    test: DisplacementFracture,
) -> Result<DisplacementOutcome, SolverError> {
    let started = Instant::now();
    solver.solve_displacement()?;
    let intact = post::elastic_force(solver.discretisation(), solver.state(), probe);
    let outcome = solver.minimise(criteria, |_| false)?;
    let min_phase = solver.phase_range().0;
    let reaction = post::elastic_force(solver.discretisation(), solver.state(), probe);
    let fractured =
        min_phase < test.min_phase && reaction.abs() < test.residual_fraction * intact.abs();
    Ok(DisplacementOutcome {
        step: StepRecord::of(solver, None, &outcome, reaction, fractured, started),
        intact_reaction: intact,
    })
}
