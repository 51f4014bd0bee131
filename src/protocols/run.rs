//! One run of a floe: the protocol a study chose, as data ([`Protocol`]), carried out by
//! [`run`] on a solver into a [`RunReport`]. A displacement-loaded run (eqs. 11, 12) is one
//! converged step; a ramp (eq. 13, or a load factor on any loads) raises the load to the
//! first factor at which the floe breaks and, when asked, settles the crack.

use crate::physics::material::{Split, SplitMode};
use crate::physics::thickness::ThicknessField;
use crate::post::contacts::{self, FloeStress};
use crate::post::fragments::{self, FragmentOptions, Fragments};
use crate::protocols::report::{
    CrackDirection, CriticalBracket, FloeOutcome, FragmentSummary, MAX_DAMAGE_ZONES, MeshInfo,
    RunReport, Verdict, thickness_info,
};
use crate::protocols::{
    DisplacementFracture, RampOptions, SettleOptions, StepRecord, displacement_loading, settle,
    traction_ramp,
};
use crate::solver::{SolverError, Staggered, StopCriteria};
use std::time::Instant;

/// What a run does, as data: built once from the configuration (or in code), read by [`run`].
#[derive(Debug, Clone, PartialEq)]
pub enum Protocol {
    /// The prescribed displacement of the problem, solved to a converged state and judged by
    /// `test` (the paper's tension, compression and shear).
    Displacement {
        criteria: StopCriteria,
        test: DisplacementFracture,
    },
    /// A ramp of the load factor to the first one at which the floe breaks.
    Ramp(Box<RampProtocol>),
}

/// A ramp of the load factor ([`crate::protocols::traction_ramp`]) and what follows it.
#[derive(Debug, Clone, PartialEq)]
pub struct RampProtocol {
    pub options: RampOptions,
    /// Settle the crack of the critical load ([`crate::protocols::settle`]); `None`: the
    /// fields are those of the breaking step.
    pub settle: Option<SettleOptions>,
    /// Whether the load factor scales arbitrary loads (reported as `critical_load_factor`)
    /// rather than the paper's unit traction (reported as `critical_load`, N/m).
    pub factor: bool,
}

/// Runs `protocol` on `solver` (set up for the problem whose unit load case the protocol
/// scales), reporting each step's force along `probe`. `thickness` is the field the problem
/// was built from (its segments are reported), `fragments` how the final state is cut into
/// pieces, `warnings` those of the set-up (the run's own follow them). `on_step` sees every
/// load step as it finishes, with the solver's state at its end. Returns the report and the
/// fragments of the final state; a settled crack replaces `solver` by the settle's.
pub fn run(
    solver: &mut Staggered,
    probe: &[f64],
    protocol: &Protocol,
    thickness: &ThicknessField,
    fragment_options: &FragmentOptions,
    warnings: Vec<String>,
    mut on_step: impl FnMut(&StepRecord, &Staggered),
) -> Result<(RunReport, Fragments), SolverError> {
    let started = Instant::now();
    let mut warnings = warnings;
    let mut settle_steps = Vec::new();
    let mut ramp_timings = None;
    let mut factor_run = false;
    let mut bracket = None;
    let mut asked = None;
    // The forces' stress and points, from the problem as posed (a settle replaces it).
    let forces = applied_forces(solver)?;
    let (steps, critical_load, intact_reaction, fractured) = match protocol {
        Protocol::Displacement { criteria, test } => {
            let run = displacement_loading(solver, probe, *criteria, *test)?;
            on_step(&run.step, solver);
            let fractured = run.step.fractured;
            (vec![run.step], None, Some(run.intact_reaction), fractured)
        }
        Protocol::Ramp(ramp_protocol) => {
            factor_run = ramp_protocol.factor;
            asked = Some(ramp_protocol.options.max);
            let ramp = traction_ramp(solver, probe, &ramp_protocol.options, &mut on_step)?;
            bracket = ramp.critical_load.map(|broken| CriticalBracket {
                held: ramp.held.as_ref().map(|(h, _)| *h),
                broken,
            });
            if let (Some(critical), Some(options)) = (ramp.critical_load, &ramp_protocol.settle) {
                let (settled, outcome) = settle(
                    solver.problem(),
                    *solver.options(),
                    ramp.held.as_ref(),
                    critical,
                    probe,
                    options,
                    solver.cancel(),
                )?;
                if !outcome.separated {
                    warnings.push(format!(
                        "the settled crack did not separate the floe within {} displacement steps or {} times the critical load's displacement of the loaded dofs (crushing rather than a split?); the fields are those of the last step",
                        options.max_steps, options.max_overload
                    ));
                }
                settle_steps = outcome.steps;
                ramp_timings = Some(solver.timings());
                *solver = settled;
            }
            if ramp.critical_load.is_none() {
                let max = ramp_protocol.options.max;
                // With arbitrary loads the ramp raises a load factor, not a traction.
                warnings.push(if factor_run {
                    format!("the load factor reached loading.max = {max} without complete fracture")
                } else {
                    format!(
                        "the traction ramp reached loading.max = {max} N/m without complete fracture"
                    )
                });
            }
            let fractured = ramp.critical_load.is_some();
            (ramp.steps, ramp.critical_load, None, fractured)
        }
    };
    warnings.extend(unconverged_warnings(&steps));
    let pieces = final_fragments(solver, fragment_options);
    let outcome = forces.map(|(stress, points)| {
        floe_outcome(
            solver,
            &pieces,
            fragment_options,
            stress,
            &points,
            fractured,
            critical_load,
            asked.unwrap_or(1.0),
        )
    });
    let report = RunReport {
        fractured,
        critical_load: if factor_run { None } else { critical_load },
        critical_load_factor: if factor_run { critical_load } else { None },
        intact_reaction,
        steps,
        settle: settle_steps,
        warnings,
        seconds: started.elapsed().as_secs_f64(),
        mesh: MeshInfo::of(solver.mesh()),
        thickness: thickness_info(solver.elements(), thickness),
        fragments: FragmentSummary::of(&pieces),
        timings: match ramp_timings {
            Some(t) => t.plus(&solver.timings()),
            None => solver.timings(),
        },
        bracket,
        outcome,
    };
    Ok((report, pieces))
}

/// The floe-average stress of the applied forces and their points, for a free floe under
/// forces; `None` otherwise.
fn applied_forces(solver: &Staggered) -> Result<Option<AppliedForces>, SolverError> {
    let free = solver.problem().support == crate::problem::Support::Free
        && !solver.problem().loads.is_empty();
    Ok(if free {
        let problem = solver.problem();
        let stress = contacts::floe_stress(problem, solver.elements())?;
        let points: Vec<[f64; 2]> = contacts::load_points(problem)?
            .into_iter()
            .map(|(p, _)| p)
            .collect();
        Some((stress, points))
    } else {
        None
    })
}

/// The applied forces' floe-average stress and their points (m).
type AppliedForces = (contacts::FloeStress, Vec<[f64; 2]>);

/// A warning for each load step that neither converged nor broke.
fn unconverged_warnings(steps: &[StepRecord]) -> Vec<String> {
    steps
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.converged && !s.fractured)
        .map(|(i, s)| {
            format!(
                "load step {} did not converge in {} iterations (last max |Δs| = {:.3e})",
                i + 1,
                s.iterations,
                s.max_phase_change
            )
        })
        .collect()
}

/// The outcome of a free floe ([`FloeOutcome`]): split when the final state is at least two
/// pieces; crushed when it is one but the fracture test fired or a zone of broken triangles
/// (below the fragments' threshold) is at least the smallest piece the fragments resolve
/// (`min_fragment_area`: damage a piece's size that separates nothing); else holding. Its
/// damage by zone with the nearest of `points`, the forces' `stress` and the longest crack's
/// direction against it.
#[allow(clippy::too_many_arguments)]
fn floe_outcome(
    solver: &Staggered,
    pieces: &Fragments,
    fragment_options: &FragmentOptions,
    stress: FloeStress,
    points: &[[f64; 2]],
    fractured: bool,
    critical: Option<f64>,
    asked: f64,
) -> FloeOutcome {
    let threshold = fragment_options.phase_threshold;
    let mut damage = contacts::damage_zones(solver.mesh(), solver.phase_field(), threshold, points);
    // A zone of at least the smallest resolved piece, or at least one triangle when the
    // fragments merge nothing.
    let crushed_at = damage
        .first()
        .is_some_and(|z| z.area >= fragment_options.min_fragment_area && z.area > 0.0);
    let verdict = if pieces.pieces.len() >= 2 {
        Verdict::Splits
    } else if fractured || crushed_at {
        Verdict::Crushed
    } else {
        Verdict::Holds
    };
    let damaged_area: f64 = damage.iter().map(|z| z.area).sum();
    let area: f64 = solver.elements().area.iter().sum();
    damage.truncate(MAX_DAMAGE_ZONES);
    let split = solver.material().split;
    let crack = pieces
        .cracks
        .iter()
        .max_by(|a, b| a.length.total_cmp(&b.length))
        .map(|c| CrackDirection {
            length: c.length,
            orientation_deg: c.orientation_deg,
            angle_to_major_deg: stress.angle_to_major_deg(c.orientation_deg),
        });
    FloeOutcome {
        verdict,
        split: split.name().to_string(),
        split_mode: (split != Split::None).then(|| {
            match solver.material().split_mode {
                SplitMode::Full => "full",
                SplitMode::Hybrid => "hybrid",
            }
            .to_string()
        }),
        load_factor_asked: asked,
        critical_load_factor: critical,
        pieces: pieces.pieces.len(),
        damaged_area,
        damaged_fraction: damaged_area / area,
        damage,
        stress,
        crack,
    }
}

/// The fragments of the solver's current state.
pub fn final_fragments(solver: &Staggered, options: &FragmentOptions) -> Fragments {
    fragments::fragments(
        solver.mesh(),
        solver.elements(),
        solver.phase_field(),
        solver.material().density,
        options,
    )
}
