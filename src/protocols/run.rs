//! One run of a floe: the protocol a study chose, as data ([`Protocol`]), carried out by
//! [`run`] on a solver into a [`RunReport`]. A displacement-loaded run (eqs. 11, 12) is one
//! converged step; a ramp (eq. 13, or a load factor on any loads) raises the load to the
//! first factor at which the floe breaks and, when asked, settles the crack.

use crate::physics::thickness::ThicknessField;
use crate::post::fragments::{self, FragmentOptions, Fragments};
use crate::protocols::report::{FragmentSummary, MeshInfo, RunReport, thickness_info};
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
    let (steps, critical_load, intact_reaction, fractured) = match protocol {
        Protocol::Displacement { criteria, test } => {
            let run = displacement_loading(solver, probe, *criteria, *test)?;
            on_step(&run.step, solver);
            let fractured = run.step.fractured;
            (vec![run.step], None, Some(run.intact_reaction), fractured)
        }
        Protocol::Ramp(ramp_protocol) => {
            factor_run = ramp_protocol.factor;
            let ramp = traction_ramp(solver, probe, &ramp_protocol.options, &mut on_step)?;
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
    for (i, s) in steps.iter().enumerate() {
        if !s.converged && !s.fractured {
            warnings.push(format!(
                "load step {} did not converge in {} iterations (last max |Δs| = {:.3e})",
                i + 1,
                s.iterations,
                s.max_phase_change
            ));
        }
    }
    let pieces = final_fragments(solver, fragment_options);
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
    };
    Ok((report, pieces))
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
