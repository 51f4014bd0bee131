//! The paper's experiments from a configuration: the floe of `[floe]`, `[mesh]` and
//! `[thickness]` as a [`Problem`] with the right edge held and the left edge loaded (docs/model.md,
//! Boundary conditions), run by a protocol of [`crate::protocols`]: a displacement-loaded
//! run (eqs. 11, 12) or the traction ramp of section 3.3 (eq. 13).

use crate::fem::dofs::SystemCache;
use crate::io::config::{
    Config, FloeShape, LoadKind, LoadingKind, MeshKind, RightEdge, ThicknessKind,
};
use crate::mesh::Mesh;
use crate::mesh::Patch;
use crate::mesh::{MeshOptions, RefinementZone};
use crate::physics::material::{FractureModel, Material};
use crate::physics::thickness::{Network, Segment, Thickness, ThicknessField};
use crate::plot::figures::{Labels, LoadingWords};
use crate::post;
use crate::post::fragments::{FragmentOptions, Fragments};
use crate::problem::ProblemError;
use crate::problem::{Component, Dirichlet, Load, ModelOptions, Problem};
use crate::protocols::report::thickness_info;
pub use crate::protocols::report::{
    CrackSummary, FragmentSummary, MeshInfo, RunReport, SegmentInfo, ThicknessInfo,
};
use crate::protocols::{
    self, DisplacementFracture, Protocol, RampOptions, RampProtocol, SettleOptions,
    TractionFracture,
};
use crate::solver::{SolverError, SolverOptions, Staggered, StopCriteria};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering as AtomicOrdering};
use std::sync::{Arc, Mutex, PoisonError};

pub use crate::protocols::StepRecord;

mod floe;
mod problem;
mod warnings;

pub use floe::{Floe, SharedSetup};
use problem::paper_problem_shared;
pub use problem::{
    FloeData, PaperProblem, floe_mesh, network, paper_problem, paper_problem_with, thickness_field,
    thickness_field_in,
};
use warnings::length_scale_warning;
pub use warnings::{band_cell_size, discrete_crack_cost, resolution_warnings};

/// At most this many displacement steps settle a crack (each half a load step).
const SETTLE_MAX_STEPS: usize = 40;

/// A settled crack gives up past 1.5 times the critical load's displacement of the loaded dofs.
const SETTLE_MAX_OVERLOAD: f64 = 1.5;

/// Everything a run needs, read from the configuration once ([`Experiment::from_config`]):
/// the problem, the force a run reports, the protocol, the solver's options, how pieces are
/// found, the words of the pictures and the set-up's warnings. Nothing after it reads the
/// configuration; a program may also build one in code.
pub struct Experiment {
    pub problem: Problem,
    /// The weights of the force reported as each step's `reaction`.
    pub probe: Vec<f64>,
    /// The thickness field the problem was built from (its segments are reported).
    pub thickness: ThicknessField,
    pub solver: SolverOptions,
    pub protocol: Protocol,
    /// How the final state is cut into pieces.
    pub fragments: FragmentOptions,
    /// The words of the pictures' titles.
    pub labels: Labels,
    /// The configuration's and the mesh's warnings, reported with the run.
    pub warnings: Vec<String>,
    /// Whether the mesh and the nodal thickness were given in memory ([`FloeData`]): the
    /// configuration names no file for them, so a record of the run writes them.
    pub mesh_in_memory: bool,
    pub thickness_in_memory: bool,
}

impl Experiment {
    /// The experiment of a validated, resolved configuration, with `data` in place of the
    /// files it would name.
    pub fn from_config(config: &Config, data: FloeData) -> Result<Experiment, ProblemError> {
        Experiment::build(config, data, None)
    }

    /// As [`Experiment::from_config`], taking a structured mesh from `shared` when it holds
    /// it.
    fn build(
        config: &Config,
        data: FloeData,
        shared: Option<&SharedSetup>,
    ) -> Result<Experiment, ProblemError> {
        let mesh_in_memory = data.mesh.is_some();
        let thickness_in_memory = data.nodal_thickness.is_some();
        let PaperProblem {
            problem,
            probe,
            field: thickness,
        } = paper_problem_shared(config, data, shared)?;
        let mut warnings = config.warnings();
        warnings.extend(length_scale_warning(config, &problem, &thickness));
        warnings.extend(resolution_warnings(&problem.mesh, &thickness, config));
        let fragments = config.fragment_options(problem.mesh.quality().largest_cell);
        Ok(Experiment {
            probe,
            solver: solver_options(config),
            protocol: protocol(config, fragments),
            fragments,
            labels: labels(config),
            warnings,
            mesh_in_memory,
            thickness_in_memory,
            problem,
            thickness,
        })
    }
}

/// The solver's options of `[solver]`.
pub fn solver_options(config: &Config) -> SolverOptions {
    SolverOptions {
        elasticity: config.solver.elasticity_solver,
        phase: config.solver.phase_solver,
        acceleration: config.solver.acceleration,
        anderson_depth: config.solver.anderson_depth,
        irreversibility: config.solver.irreversibility,
        // One thread per floe: a single run asks for more with `Floe::set_threads`.
        threads: 1,
    }
}

/// The protocol of `[loading]`, `[solver]` and `[fracture]`: the paper's displacement loading
/// or a ramp of the load factor, its crack settled when `fracture.settle` asks.
pub fn protocol(config: &Config, fragments: FragmentOptions) -> Protocol {
    let c = config;
    let criteria = StopCriteria::plain(c.solver.tolerance, c.solver.max_iterations);
    let test = DisplacementFracture {
        min_phase: c.fracture.min_phase,
        residual_fraction: c.fracture.residual_fraction,
    };
    if c.loading.kind.is_displacement() {
        return Protocol::Displacement { criteria, test };
    }
    let l = &c.loading;
    let options = RampOptions {
        start: l.start,
        step: l.step,
        max: l.max,
        search: l.search,
        breaking: l.breaking,
        bracket_tolerance: l.bracket_tolerance,
        start_from: c.solver.start,
        early_stop: c.solver.early_stop,
        criteria: StopCriteria {
            tolerance: l.tolerance.unwrap_or(c.solver.tolerance),
            rate_aware: l.rate_aware,
            inner: l.inner_tolerance,
            ..criteria
        },
        fracture: TractionFracture {
            min_phase: c.fracture.min_phase,
            min_displacement: c.fracture.min_displacement,
            fragments: (c.fracture.test == crate::io::config::FractureTest::Fragments)
                .then_some(fragments),
        },
        ..RampOptions::default()
    };
    let settle = c.fracture.settle.then_some(SettleOptions {
        criteria: StopCriteria {
            inner: l.inner_tolerance,
            ..criteria
        },
        max_steps: SETTLE_MAX_STEPS,
        test,
        plateau: c.fracture.settle_plateau,
        pieces: Some(fragments),
        max_overload: SETTLE_MAX_OVERLOAD,
    });
    Protocol::Ramp(Box::new(RampProtocol {
        options,
        settle,
        factor: !c.loads.is_empty(),
    }))
}

/// The words of the pictures of a run of `config`.
pub fn labels(config: &Config) -> Labels {
    Labels {
        intact_thickness: config.thickness.value,
        loading: loading_words(config),
        thickness_model: thickness_words(config),
    }
}

/// The loading of `config`, as the pictures and progress lines name it.
pub fn loading_words(config: &Config) -> LoadingWords {
    if !config.loads.is_empty() {
        return LoadingWords::Loads(config.loads.len());
    }
    let value = config.loading.displacement.unwrap_or(0.0);
    match config.loading.kind {
        LoadingKind::Tension => LoadingWords::Displacement {
            name: "tension",
            symbol: "D",
            value,
        },
        LoadingKind::Compression => LoadingWords::Displacement {
            name: "compression",
            symbol: "D",
            value,
        },
        LoadingKind::Shear => LoadingWords::Displacement {
            name: "shear",
            symbol: "u2",
            value,
        },
        LoadingKind::TractionRamp => LoadingWords::TractionRamp,
    }
}

/// The thickness model of `config` in words.
pub fn thickness_words(config: &Config) -> String {
    let t = &config.thickness;
    let significant = crate::plot::figures::significant;
    match t.kind {
        ThicknessKind::Uniform => format!("uniform h = {} m", significant(t.value)),
        ThicknessKind::Line => format!("one line of h = {} m", significant(t.height)),
        ThicknessKind::Dfn => format!("random network, seed {}", t.seed),
        ThicknessKind::Segments => format!("{} segments", t.segments.len()),
        ThicknessKind::Grid => "gridded".to_string(),
        ThicknessKind::Nodal => "nodal values".to_string(),
    }
}

/// Describes a step in one line for progress output (`loading` names its load).
pub fn describe_step(index: usize, loading: &LoadingWords, s: &StepRecord) -> String {
    format!(
        "step {index}: {}, {} iterations{}, min s = {:.3e}, max |u| = {:.3e} m, reaction = {:.4e} N{} ({:.2} s)",
        loading.step(s.load),
        s.iterations,
        if s.converged { "" } else { " (not converged)" },
        s.min_phase,
        s.max_displacement,
        s.reaction,
        if s.fractured { ", FRACTURED" } else { "" },
        s.seconds
    )
}
