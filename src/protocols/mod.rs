//! The experiment protocols as functions over a solver: displacement loading to a converged
//! state, and the traction ramp (or its bisection) to the first load factor at which a
//! fracture test holds (docs/model.md, Critical stress). They take a [`Staggered`] set up for a
//! [`crate::problem::Problem`] whose loads are the unit load case (the protocol scales them
//! by the load factor), and the weights of the force they report as the step's `reaction`
//! ([`crate::post::elastic_force`]). Nothing here knows the configuration.
//!
//! Entry point: [`run`], which carries out a [`Protocol`] (what a study chose, as data) into
//! a [`RunReport`] ([`report`]); [`traction_ramp`], [`displacement_loading`] and [`settle`]
//! are its parts, usable alone.

pub mod report;
mod run;

pub use report::RunReport;
pub use run::{Protocol, RampProtocol, final_fragments, run};

use crate::physics::material::Split;
use crate::post;
use crate::problem::Problem;
use crate::solver::{
    Cancel, Irreversibility, Outcome, OverRelaxation, Snapshot, SolverError, SolverOptions,
    Staggered, StopCriteria,
};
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
    /// From a load that held, straight to the highest load of the ramp below 0.9 of the
    /// critical load its contraction ratio predicts ([`predicted_critical_load`]), the
    /// ramp's own step once that is the next load or once a probe has broken the floe; each
    /// probe starts from the state of the highest load known to hold. Only with `irreversibility = none`, where the state at a load does
    /// not depend on the path; with irreversibility it runs as [`Search::Ramp`].
    Adaptive,
    /// Not on the grid: the load factor doubled from `start` while it holds (capped at
    /// `max`), then the bracket (highest held, lowest broken) bisected until
    /// (broken − held) / broken ≤ [`RampOptions::bracket_tolerance`]; each probe starts from
    /// the state of the highest load known to hold. The critical load is the lowest broken
    /// one, within that relative tolerance above the first load that breaks; every split,
    /// model and irreversibility (as [`Search::Bisect`]).
    Geometric,
}

/// The default of [`RampOptions::bracket_tolerance`]: the geometric search's bracket to 1 %.
pub const BRACKET_TOLERANCE: f64 = 0.01;

/// The critical load that a load which held with contraction ratio ρ (the second
/// iteration's max|Δs| over the first's) predicts, on the low side: ρ rises with the load
/// nearly the same way on every floe measured, as a function of x = load / critical load
/// (uniform and random floes on the paper's mesh, 1 kN/m steps: ρ ≈ 0.45·x² for x < 0.4,
/// 0.13–0.145 at x = 0.5, 0.51–0.54 at x = 0.86, ≥ 0.87 at the last load that holds), and
/// always above [`CONTRACTION_COEFFICIENT`]·x², so x ≥ √(ρ / 0.42) and the critical load is
/// at most load / x. `None` when ρ is unknown (a step that converged in one iteration).
pub fn predicted_critical_load(load: f64, contraction: Option<f64>) -> Option<f64> {
    let rho = contraction?;
    if rho.is_nan() || rho <= 0.0 || !load.is_finite() {
        return None;
    }
    let x = (rho / CONTRACTION_COEFFICIENT).sqrt().min(1.0);
    Some(load / x)
}

/// The lower bound a of the contraction ratio ρ ≥ a·x² ([`predicted_critical_load`]).
pub const CONTRACTION_COEFFICIENT: f64 = 0.42;

/// The adaptive search aims its next probe at this fraction of the predicted critical load.
pub const PROBE_FRACTION: f64 = 0.9;

/// How a traction ramp's step iterates once the floe has started to break (docs/model.md,
/// Critical stress).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Breaking {
    /// Plain iterations until the fracture test holds (the paper).
    Plain,
    /// Once the step runs away (max|Δs| growing for [`RELAXATION_AFTER`] iterations),
    /// over-relaxed iterates ([`RELAXATION_FACTOR`]); and the floe counts as broken as soon
    /// as it is running away with min s below the test's s* ([`TractionFracture::runaway`]).
    /// Only with early stopping, the paper's test, `irreversibility = none`, no
    /// tension–compression split and cells at most [`ACCELERATED_MAX_CELL_OVER_LENGTH`] ℓ;
    /// otherwise it runs as [`Breaking::Plain`].
    Accelerated,
}

/// ω of [`Breaking::Accelerated`]'s over-relaxed iterates (measured on the uniform and
/// random floes, docs/model.md, Critical stress).
pub const RELAXATION_FACTOR: f64 = 3.0;

/// The growing changes in a row after which [`Breaking::Accelerated`] over-relaxes.
pub const RELAXATION_AFTER: usize = 2;

/// The growing changes in a row that make a step a runaway for [`Breaking::Accelerated`]'s
/// verdict ([`TractionFracture::runaway`]).
pub const RUNAWAY_ITERATIONS: usize = 3;

/// How many times its first max|u| the displacement of a breaking step must have grown
/// before [`Breaking::Accelerated`] counts the floe as broken ([`TractionFracture::runaway`]).
/// A crack that runs and stops within a holding step leaves the floe with a bounded
/// compliance: on the paper's mesh (ensemble seed 1) max|u| rose 1.24× over such a step
/// (sample 273 at 30 kN/m) and 1.003× over a slowly drifting one with min s < 0
/// (sample 204 at 25 kN/m), both with max|Δs| growing for 8 and 28 iterations in a row;
/// a floe breaking through has no equilibrium, and its max|u| grows without bound (the
/// paper's test waits for 1 m, about 150× the first). Over every iteration of the paper
/// study's holding steps on the ensembles' default path, max|u| rose up to 2.35× while the
/// verdict's other conditions held (docs/model.md): a factor of 2 would have misjudged a floe.
pub const RUNAWAY_DISPLACEMENT_FACTOR: f64 = 10.0;

/// The coarsest mesh on which [`Breaking::Accelerated`] is used, as cell size over ℓ
/// ([`crate::mesh::Mesh::cell_size`]): its verdict was checked on meshes of 5 m cells for
/// ℓ = 1 m (the paper's), and on coarser ones a crack band a cell wide need not cut the
/// floe's stiffness (s overshoots below 0, and s² + η grows again: on 166 m cells, partly
/// cracked states hold with more than ten times the first max|u|, so the verdict called
/// floes broken that the paper's test lets hold). Coarser meshes run as [`Breaking::Plain`].
pub const ACCELERATED_MAX_CELL_OVER_LENGTH: f64 = 5.0;

/// How each load step starts (docs/model.md, Staggered minimisation).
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
    /// `Some`: the floe has broken when its phase field makes at least two fragments
    /// ([`post::fragments`]) instead (the test for free floes, which do not drift apart).
    pub fragments: Option<post::fragments::FragmentOptions>,
}

impl TractionFracture {
    /// The earlier verdict of [`Breaking::Accelerated`] (paper's test only): min s is below
    /// s*, the iteration has run away (its max|Δs| grew for [`RUNAWAY_ITERATIONS`]
    /// iterations in a row at some point of the step), and max|u| has grown
    /// [`RUNAWAY_DISPLACEMENT_FACTOR`] times over the step. Near a stable state the
    /// staggered map contracts, so its changes shrink; growing ones mean the iterate is
    /// leaving every basin of an intact state, and with s* reached the crack has formed: the
    /// plain iteration goes on to max |u| > 1 m. Growing changes alone are not enough: a
    /// crack may run and stop within a holding step (two of the first 312 floes of the
    /// paper-mesh ensemble, seed 1, and commonly with a tension–compression split, where
    /// [`Breaking::Accelerated`] is not used), so max|u| must also have grown
    /// [`RUNAWAY_DISPLACEMENT_FACTOR`] times over the step, which a crack that stops does
    /// not do.
    pub fn runaway(&self, solver: &Staggered) -> bool {
        let growth = solver.growth();
        let min_phase = solver.phase_range().0;
        self.fragments.is_none()
            && growth.longest >= RUNAWAY_ITERATIONS
            && min_phase < self.min_phase
            && solver.max_displacement() > RUNAWAY_DISPLACEMENT_FACTOR * growth.first_displacement
    }

    /// Whether the solver's state has broken.
    pub fn broken(&self, solver: &Staggered) -> bool {
        match &self.fragments {
            None => {
                solver.phase_range().0 < self.min_phase
                    && solver.max_displacement() > self.min_displacement
            }
            Some(options) => {
                solver.phase_range().0 < options.phase_threshold
                    && post::fragments::fragment_count(solver.mesh(), solver.phase_field(), options)
                        >= 2
            }
        }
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
    /// `Search::Adaptive` aims its next probe at this fraction of the predicted critical
    /// load ([`PROBE_FRACTION`]; a fraction above 1 overshoots on purpose, to test the way
    /// back).
    pub probe_fraction: f64,
    /// How a step iterates once the floe has started to break.
    pub breaking: Breaking,
    /// [`Search::Geometric`] stops when (broken − held) / broken is at most this.
    pub bracket_tolerance: f64,
}

impl RampOptions {
    /// The `k`-th load factor of the grid, start + k·step (a multiple of the step, not a
    /// running sum, so that it stays exact).
    pub fn load(&self, k: usize) -> f64 {
        self.start + k as f64 * self.step
    }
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
            criteria: StopCriteria::plain(1e-6, 5000),
            fracture: TractionFracture {
                min_phase: 1e-3,
                min_displacement: 1.0,
                fragments: None,
            },
            probe_fraction: PROBE_FRACTION,
            breaking: Breaking::Plain,
            bracket_tolerance: BRACKET_TOLERANCE,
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
    /// The highest load factor known to hold below the critical one, and its state with the
    /// irreversibility data committed there (`None` when the first load broke the floe, or
    /// when it never broke).
    pub held: Option<(f64, Snapshot)>,
}

/// Raises the load factor through `options`' loads until the fracture test holds (or
/// bisects over them), reporting the force with `probe` weights; `on_step` sees every step as
/// it finishes, with the solver's state at its end. Every step that holds is committed
/// ([`Staggered::commit`]); a bisection probe starts from the snapshot (state and committed
/// irreversibility data) of the highest load known to hold.
pub fn traction_ramp(
    solver: &mut Staggered,
    probe: &[f64],
    options: &RampOptions,
    mut on_step: impl FnMut(&StepRecord, &Staggered),
) -> Result<RampOutcome, SolverError> {
    let count = ((options.max - options.start) / options.step + 1e-9).floor() as usize + 1;
    let mut steps = Vec::new();
    let mut critical_load = None;
    let mut held: Option<(f64, Snapshot)> = None;
    let search = match options.search {
        Search::Adaptive if solver.options().irreversibility != Irreversibility::None => {
            Search::Ramp
        }
        s => s,
    };
    match search {
        Search::Adaptive => {
            // `next` is the next load to probe.
            let mut bracket = Bracket::new(solver, count);
            let mut next = 0;
            let mut careful = false;
            while next < bracket.broke {
                let (record, contraction) =
                    load_step_measured(solver, probe, options, options.load(next))?;
                on_step(&record, solver);
                let fractured = record.fractured;
                steps.push(record);
                if fractured {
                    // Back to the paper's grid from the last load that held (unless this
                    // is the load after it: then the run ends in this breaking step).
                    bracket.broke = next;
                    careful = true;
                    next = bracket.lowest_untried();
                    if next < bracket.broke {
                        solver.restore(&bracket.saved);
                    }
                } else {
                    bracket.hold(next, solver);
                    // The highest load of the grid below the fraction of the predicted
                    // critical load, at least the next one.
                    let aim = match predicted_critical_load(options.load(next), contraction) {
                        Some(c) if !careful => {
                            ((options.probe_fraction * c - options.start) / options.step + 1e-9)
                                .floor()
                        }
                        _ => 0.0,
                    };
                    let ahead = if aim > next as f64 {
                        (aim as usize).min(count) - next
                    } else {
                        1
                    }
                    .max(1);
                    next = if bracket.broke == count && next + 1 < count && next + ahead >= count {
                        // Never step over the last load without trying it.
                        count - 1
                    } else {
                        (next + ahead).min(bracket.broke)
                    };
                }
            }
            (critical_load, held) =
                bracket.finish(solver, probe, options, count, &mut steps, &mut on_step)?;
        }
        Search::Ramp => {
            let mut held_load: Option<f64> = None;
            for k in 0..count {
                let before = solver.snapshot();
                let record = load_step(solver, probe, options, options.load(k))?;
                on_step(&record, solver);
                let broke = record.fractured;
                steps.push(record);
                if broke {
                    critical_load = Some(options.load(k));
                    held = held_load.map(|l| (l, before));
                    break;
                }
                solver.commit();
                held_load = Some(options.load(k));
            }
        }
        Search::Bisect => {
            let mut bracket = Bracket::new(solver, count);
            loop {
                let low = bracket.lowest_untried();
                if low >= bracket.broke {
                    break;
                }
                let mid = (low + bracket.broke - 1) / 2;
                solver.restore(&bracket.saved);
                let record = load_step(solver, probe, options, options.load(mid))?;
                on_step(&record, solver);
                if record.fractured {
                    bracket.broke = mid;
                } else {
                    bracket.hold(mid, solver);
                }
                steps.push(record);
            }
            (critical_load, held) =
                bracket.finish(solver, probe, options, count, &mut steps, &mut on_step)?;
        }
        Search::Geometric => {
            (critical_load, held) =
                geometric_search(solver, probe, options, &mut steps, &mut on_step)?;
        }
    }
    Ok(RampOutcome {
        steps,
        critical_load,
        held,
    })
}

/// [`Search::Geometric`]: doubling from `options.start` while the floe holds, then bisection
/// of the bracket to `options.bracket_tolerance`, ending as the ramp does in the breaking
/// step at the critical load from the highest load that held. Returns the critical load and
/// the held state ([`RampOutcome`]).
fn geometric_search(
    solver: &mut Staggered,
    probe: &[f64],
    options: &RampOptions,
    steps: &mut Vec<StepRecord>,
    on_step: &mut impl FnMut(&StepRecord, &Staggered),
) -> Result<(Option<f64>, HeldState), SolverError> {
    let mut held: Option<f64> = None;
    let mut saved = solver.snapshot();
    let mut probe_step = |solver: &mut Staggered, load: f64, steps: &mut Vec<StepRecord>| {
        let record = load_step(solver, probe, options, load)?;
        on_step(&record, solver);
        let fractured = record.fractured;
        steps.push(record);
        Ok::<bool, SolverError>(fractured)
    };
    // Bracketing: each probe from the last, which held.
    let mut load = options.start;
    let mut broken = loop {
        if probe_step(solver, load, steps)? {
            break load;
        }
        solver.commit();
        saved = solver.snapshot();
        held = Some(load);
        if load >= options.max {
            return Ok((None, None));
        }
        load = if load > 0.0 { 2.0 * load } else { options.step }.min(options.max);
    };
    // Bisection, each probe from the highest load that held.
    loop {
        let low = held.unwrap_or(0.0);
        // Nothing held: bisect towards 0 no further than the tolerance times the first load.
        let floor = held.is_none() && broken <= options.bracket_tolerance * options.start;
        if broken - low <= options.bracket_tolerance * broken || floor {
            break;
        }
        let middle = 0.5 * (low + broken);
        solver.restore(&saved);
        if probe_step(solver, middle, steps)? {
            broken = middle;
        } else {
            solver.commit();
            saved = solver.snapshot();
            held = Some(middle);
        }
    }
    // The last probe held (the solver holds its state): the breaking step again from it.
    let ended_there = steps
        .last()
        .is_some_and(|s| s.fractured && s.load == Some(broken));
    if !ended_there {
        probe_step(solver, broken, steps)?;
    }
    Ok((Some(broken), held.map(|h| (h, saved))))
}

/// [`RampOutcome::held`].
type HeldState = Option<(f64, Snapshot)>;

/// Where the adaptive search and bisection stand on the ramp's grid of loads: every load up
/// to index `held` holds (`None`: none found yet, the intact state), the load at index `broke`
/// breaks (the grid's count: none found yet), and `saved` is the state of the highest load
/// that held, with its irreversibility data committed.
struct Bracket {
    held: Option<usize>,
    broke: usize,
    saved: Snapshot,
}

impl Bracket {
    fn new(solver: &Staggered, count: usize) -> Self {
        Bracket {
            held: None,
            broke: count,
            saved: solver.snapshot(),
        }
    }

    /// The lowest load index not known to hold.
    fn lowest_untried(&self) -> usize {
        self.held.map_or(0, |h| h + 1)
    }

    /// Records that the load at `index`, the solver's current state, holds.
    fn hold(&mut self, index: usize, solver: &mut Staggered) {
        self.held = Some(index);
        solver.commit();
        self.saved = solver.snapshot();
    }

    /// Ends a search as the paper's ramp ends, in the critical load's breaking step from the
    /// last load that held: when the last probe run was not that step (the climb back after
    /// an overshoot, or a bisection, ended on the load below), the solver holds the state of
    /// the load below and the breaking step is run again from it, so that the final fields
    /// and fragments are those of the critical load. Returns the ramp's critical load and
    /// held state ([`RampOutcome`]).
    fn finish(
        self,
        solver: &mut Staggered,
        probe: &[f64],
        options: &RampOptions,
        count: usize,
        steps: &mut Vec<StepRecord>,
        on_step: &mut impl FnMut(&StepRecord, &Staggered),
    ) -> Result<(Option<f64>, HeldState), SolverError> {
        if self.broke >= count {
            return Ok((None, None));
        }
        let critical = options.load(self.broke);
        let ended_there = steps
            .last()
            .is_some_and(|s| s.fractured && s.load == Some(critical));
        if !ended_there {
            let record = load_step(solver, probe, options, critical)?;
            on_step(&record, solver);
            steps.push(record);
        }
        let held = self.held.map(|h| (options.load(h), self.saved));
        Ok((Some(critical), held))
    }
}

/// One step of a ramp at load factor `load`.
fn load_step(
    solver: &mut Staggered,
    probe: &[f64],
    options: &RampOptions,
    load: f64,
) -> Result<StepRecord, SolverError> {
    load_step_measured(solver, probe, options, load).map(|(record, _)| record)
}

/// [`load_step`] and the step's contraction ratio ρ ([`crate::solver::Outcome`]).
fn load_step_measured(
    solver: &mut Staggered,
    probe: &[f64],
    options: &RampOptions,
    load: f64,
) -> Result<(StepRecord, Option<f64>), SolverError> {
    let started = Instant::now();
    if options.start_from == StartFrom::Reset {
        let ones = vec![1.0; solver.mesh().node_count()];
        solver.set_phase_field(&ones);
    }
    solver.set_load_factor(load);
    let test = options.fracture;
    let early = options.early_stop;
    // The accelerated breaking step only where the verdict is all that is used, and where
    // its early verdict was measured right (with a split, cracks that run and then stop in
    // a holding step are common; on coarse meshes, partly cracked states hold).
    let accelerated = options.breaking == Breaking::Accelerated
        && early
        && test.fragments.is_none()
        && solver.options().irreversibility == Irreversibility::None
        && solver.material().split == Split::None
        && solver.mesh().cell_size()
            <= ACCELERATED_MAX_CELL_OVER_LENGTH * solver.material().length_scale * (1.0 + 1e-9);
    let relaxation = accelerated.then_some(OverRelaxation {
        factor: RELAXATION_FACTOR,
        after: RELAXATION_AFTER,
    });
    let outcome = solver.minimise_with(options.criteria, relaxation, |s| {
        early && (test.broken(s) || (accelerated && test.runaway(s)))
    })?;
    let fractured = test.broken(solver) || (accelerated && test.runaway(solver));
    let reaction = post::elastic_force(solver.discretisation(), solver.state(), probe);
    Ok((
        StepRecord::of(solver, Some(load), &outcome, reaction, fractured, started),
        outcome.contraction,
    ))
}

/// The elastic check (docs/model.md, The elastic check): the intact floe (s = 1) solved once at
/// load factor 1, no staggered iterations, and its AT1 onset ratio
/// ([`post::onset_check`]). Leaves the solver in that elastic state.
pub fn check_elastic(solver: &mut Staggered) -> Result<post::OnsetCheck, SolverError> {
    let ones = vec![1.0; solver.mesh().node_count()];
    solver.set_phase_field(&ones);
    solver.set_load_factor(1.0);
    solver.solve_displacement()?;
    Ok(post::onset_check(solver.discretisation(), solver.state()))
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
/// solver must hold), measuring the force with `probe` weights before and after, and commits
/// the result ([`Staggered::commit`]).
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
    solver.commit();
    Ok(DisplacementOutcome {
        step: StepRecord::of(solver, None, &outcome, reaction, fractured, started),
        intact_reaction: intact,
    })
}

/// How [`settle`] continues a load-controlled run past its critical load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SettleOptions {
    /// Each step's iterations run to convergence (or N).
    pub criteria: StopCriteria,
    /// At most this many displacement steps.
    pub max_steps: usize,
    /// When the floe has separated, without `pieces`: min s and the residual reaction (as
    /// for displacement loading).
    pub test: DisplacementFracture,
    /// When given, the floe has separated when the phase field makes at least two pieces
    /// ([`post::fragments::fragment_count`]) instead: the reaction test cannot see a piece
    /// that carried little of the measured force, and calls a floe separated while a
    /// ligament still joins its parts.
    pub pieces: Option<post::fragments::FragmentOptions>,
    /// The settle gives up once the loaded dofs would move more than this many times as far
    /// as the held state's displacement scaled to the critical load (the floe has not
    /// separated by then: crushing, not a split).
    pub max_overload: f64,
    /// A step that has separated the floe also ends when the total potential has fallen by
    /// less than this fraction of itself over the last [`PLATEAU_WINDOW`] iterations (the
    /// crack has formed; what remains is a slow drift of the band, docs/model.md, Settled
    /// cracks); 0 iterates every step to convergence.
    pub plateau: f64,
}

/// The iterations over which [`SettleOptions::plateau`] measures the fall of the potential.
pub const PLATEAU_WINDOW: usize = 10;

/// The steps of a settled crack; `load` is the multiplier of the held state's displacement
/// of the loaded dofs.
#[derive(Debug, Clone, PartialEq)]
pub struct SettleOutcome {
    pub steps: Vec<StepRecord>,
    /// Whether the floe separated within `max_steps`.
    pub separated: bool,
}

/// `problem` under displacement control: each of its `loaded` dofs held at its value in
/// `reference` times the load factor (a free floe's pins held where they are).
fn displacement_controlled(
    problem: &Problem,
    loaded: &[usize],
    reference: &crate::problem::State,
) -> Problem {
    let mut controlled = problem.clone();
    controlled.support = crate::problem::Support::Held;
    for &dof in loaded {
        let component = if dof % 2 == 0 {
            crate::problem::Component::X
        } else {
            crate::problem::Component::Y
        };
        controlled = controlled.dirichlet(
            crate::problem::Dirichlet::nodes(vec![dof / 2], component, reference.u[dof]).scaled(),
        );
    }
    // A free floe was held by its pins; under displacement control the loaded dofs hold it,
    // but the pins keep the rigid motions out when the loads are all parallel.
    if problem.support == crate::problem::Support::Free {
        for dof in problem.rigid_pins() {
            if !loaded.contains(&dof) {
                let component = if dof % 2 == 0 {
                    crate::problem::Component::X
                } else {
                    crate::problem::Component::Y
                };
                controlled = controlled.dirichlet(crate::problem::Dirichlet::nodes(
                    vec![dof / 2],
                    component,
                    reference.u[dof],
                ));
            }
        }
    }
    controlled
}

/// The crack a load-controlled floe actually forms (docs/model.md, Settled cracks): from `held`
/// (the last load factor that held and its snapshot, committed irreversibility data
/// included; `None` when the first load broke the floe, and then the intact elastic state
/// at `critical`), the dofs that carry the problem's
/// loads are held at m times their displacement there, m raised in steps of half a load
/// step (relative), each step converged, until the floe separates (min s below the test's
/// and the force through the loaded dofs below its fraction of the intact floe's at the same
/// displacement). Under displacement control the broken-off part stays held, so every step
/// is well posed. Every step is committed. Returns the solver of the displacement-controlled problem, holding the
/// settled state, and the steps. `cancel` stops its iterations as [`Staggered::minimise`]
/// says (and is set on the solver returned).
pub fn settle(
    problem: &Problem,
    solver_options: SolverOptions,
    held: Option<&(f64, Snapshot)>,
    critical: f64,
    probe: &[f64],
    options: &SettleOptions,
    cancel: Option<&Cancel>,
) -> Result<(Staggered, SettleOutcome), SolverError> {
    let f = problem.nodal_loads()?;
    let largest = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let loaded: Vec<usize> = (0..f.len())
        .filter(|&d| f[d].abs() > 1e-12 * largest)
        .collect();
    // The reference displacement of the loaded dofs, and the multiplier's step.
    let (reference, step) = match held {
        Some((factor, snapshot)) if *factor > 0.0 => (
            snapshot.state.clone(),
            (0.5 * (critical - factor) / factor).max(1e-3),
        ),
        _ => {
            let mut elastic = Staggered::new(problem.clone(), SolverOptions::plain())?;
            elastic.set_load_factor(critical);
            elastic.solve_displacement()?;
            (elastic.state().clone(), 0.05)
        }
    };
    let controlled = displacement_controlled(problem, &loaded, &reference);
    let mut solver = Staggered::new(controlled, solver_options)?;
    solver.set_cancel(cancel.cloned());
    // The intact floe's force at the reference displacement (s = 1, the fresh state).
    solver.set_load_factor(1.0);
    solver.solve_displacement()?;
    let intact = post::elastic_force(solver.discretisation(), solver.state(), probe);
    match held {
        Some((factor, snapshot)) if *factor > 0.0 => solver.restore(snapshot),
        _ => solver.set_state(&reference),
    }
    // The largest multiplier: `max_overload` times the critical load's displacement.
    let largest = match held {
        Some((factor, _)) if *factor > 0.0 => options.max_overload * critical / factor,
        _ => options.max_overload,
    };
    let mut steps = Vec::new();
    let mut separated = false;
    for k in 1..=options.max_steps {
        let started = Instant::now();
        let m = 1.0 + k as f64 * step;
        solver.set_load_factor(m);
        if m > largest {
            break;
        }
        let has_separated = |solver: &Staggered| {
            let (min_phase, _) = solver.phase_range();
            match &options.pieces {
                Some(pieces) => {
                    min_phase < pieces.phase_threshold
                        && post::fragments::fragment_count(
                            solver.mesh(),
                            solver.phase_field(),
                            pieces,
                        ) >= 2
                }
                None => {
                    min_phase < options.test.min_phase
                        && post::elastic_force(solver.discretisation(), solver.state(), probe).abs()
                            < options.test.residual_fraction * (m * intact).abs()
                }
            }
        };
        // The total potential after each iteration, for the plateau test.
        let mut potentials: Vec<f64> = Vec::new();
        let outcome = solver.minimise(options.criteria, |solver| {
            if options.plateau <= 0.0 {
                return false;
            }
            let now = solver.total_potential();
            potentials.push(now);
            let Some(&before) = potentials
                .len()
                .checked_sub(PLATEAU_WINDOW + 1)
                .map(|k| &potentials[k])
            else {
                return false;
            };
            before - now < options.plateau * now.abs() && has_separated(solver)
        })?;
        let reaction = post::elastic_force(solver.discretisation(), solver.state(), probe);
        separated = has_separated(&solver);
        solver.commit();
        steps.push(StepRecord::of(
            &solver,
            Some(m),
            &outcome,
            reaction,
            separated,
            started,
        ));
        if separated {
            break;
        }
    }
    Ok((solver, SettleOutcome { steps, separated }))
}
