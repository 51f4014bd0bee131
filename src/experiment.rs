//! The paper's experiments from a configuration: the floe of `[floe]`, `[mesh]` and
//! `[thickness]` as a [`Problem`] with the right edge held and the left edge loaded (MODEL.md,
//! Boundary conditions), run by a protocol of [`crate::protocols`]: a displacement-loaded
//! run (eqs. 11, 12) or the traction ramp of section 3.3 (eq. 13).

use crate::config::{Config, LoadingKind, RightEdge, ThicknessKind};
use crate::fem::Elements;
use crate::material::Material;
use crate::mesh::Mesh;
use crate::post;
use crate::problem::{Component, Dirichlet, Load, ModelOptions, Problem};
use crate::protocols::{self, DisplacementFracture, RampOptions, TractionFracture};
use crate::solver::{SolverError, SolverOptions, Staggered, StopCriteria, Timings};
use crate::thickness::{Network, Segment, Thickness, ThicknessField};
use serde::Serialize;
use std::time::Instant;

pub use crate::protocols::StepRecord;

/// The mesh of a run, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshInfo {
    pub nodes: usize,
    pub triangles: usize,
    /// m.
    pub cell_size: f64,
}

/// The thickness field of a run, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThicknessInfo {
    /// ∫h / |Ω|, m.
    pub mean: f64,
    /// Smallest nodal thickness, m.
    pub min: f64,
    pub floor_active: bool,
    /// α of eq. 14.
    pub alpha: f64,
    pub segments: Vec<SegmentInfo>,
}

/// One thin-ice segment, as reported (angles in degrees).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentInfo {
    pub a: [f64; 2],
    pub b: [f64; 2],
    pub angle: f64,
    pub length: f64,
    pub height: f64,
}

impl From<&Segment> for SegmentInfo {
    fn from(s: &Segment) -> Self {
        SegmentInfo {
            a: s.a,
            b: s.b,
            angle: s.angle_deg(),
            length: s.length(),
            height: s.height,
        }
    }
}

/// The result of one floe run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunReport {
    pub fractured: bool,
    /// The first traction at which the floe broke, N/m (traction ramp only).
    pub critical_load: Option<f64>,
    /// The intact floe's reaction at the prescribed displacement, N (displacement loading).
    pub intact_reaction: Option<f64>,
    pub steps: Vec<StepRecord>,
    pub warnings: Vec<String>,
    pub seconds: f64,
    pub mesh: MeshInfo,
    pub thickness: ThicknessInfo,
    /// Where the time went: the parts of the half-steps and counts of the linear solves.
    pub timings: Timings,
}

/// The floe a configuration describes, as a problem, and the weights of the force a run
/// reports as its `reaction` (the loaded edge, in the loaded direction).
pub struct PaperProblem {
    pub problem: Problem,
    pub probe: Vec<f64>,
}

/// The thickness field of a configuration (after [`Config::resolve`]).
pub fn thickness_field(config: &Config) -> ThicknessField {
    let t = &config.thickness;
    let segments = match t.kind {
        ThicknessKind::Uniform => Vec::new(),
        ThicknessKind::Line => vec![Segment::from_center(
            config.line_center(),
            t.angle,
            config.line_length(),
            t.height,
        )],
        ThicknessKind::Dfn => network(config).segments(t.seed, t.sample),
        ThicknessKind::Segments => t
            .segments
            .iter()
            .map(|s| Segment {
                a: s.a,
                b: s.b,
                height: s.height,
            })
            .collect(),
    };
    ThicknessField {
        intact: t.value,
        floor: t.floor,
        mollifier_width: t.mollifier_width,
        mollifier_spread: t.mollifier_spread,
        segments,
    }
}

/// The random network of a configuration: centres uniform in the floe's rectangle.
pub fn network(config: &Config) -> Network {
    let t = &config.thickness;
    Network {
        x_range: [0.0, config.floe.width],
        y_range: [0.0, config.floe.height],
        count: t.count,
        angle_range: t.angle_range,
        length_range: t.length_range,
        height_range: t.height_range.unwrap_or([0.0, t.value]),
    }
}

/// The problem of a validated, resolved configuration: the structured mesh, the thickness,
/// the right edge clamped (or on rollers) and the left edge loaded; a traction ramp's load is
/// the unit traction 1 N/m along −x, so the load factor is L in N/m.
pub fn paper_problem(config: &Config) -> PaperProblem {
    let mesh = Mesh::rectangle(
        config.floe.width,
        config.floe.height,
        config.mesh.nx,
        config.mesh.ny,
        config.mesh.diagonal,
    );
    let thickness = Thickness::Field {
        field: thickness_field(config),
        sampling: config.thickness.sampling,
    };
    let mut problem =
        Problem::new(mesh, thickness, Material::from(&config.material)).model(ModelOptions {
            phase_boundary: config.solver.phase_bc,
            phase_mass: config.solver.phase_mass,
        });
    match config.boundary.right {
        RightEdge::Clamped => {
            problem = problem.dirichlet(Dirichlet::patch("right", Component::Both, 0.0));
        }
        RightEdge::Roller => {
            problem = problem.dirichlet(Dirichlet::patch("right", Component::X, 0.0));
            let right = problem.mesh.patch_nodes("right").unwrap_or_default();
            let nodes = problem.mesh.nodes();
            if let Some(&lowest) = right
                .iter()
                .min_by(|&&a, &&b| nodes[a][1].total_cmp(&nodes[b][1]))
            {
                problem = problem.dirichlet(Dirichlet::nodes(vec![lowest], Component::Y, 0.0));
            }
        }
    }
    let d = config.displacement();
    let loaded = match config.loading.kind {
        LoadingKind::Tension => Some((Component::X, -d, -1.0)),
        LoadingKind::Compression => Some((Component::X, d, 1.0)),
        LoadingKind::Shear => Some((Component::Y, d, 1.0)),
        LoadingKind::TractionRamp => None,
    };
    let node_count = problem.mesh.node_count();
    let probe = match loaded {
        Some((component, value, sign)) => {
            problem = problem.dirichlet(Dirichlet::patch("left", component, value));
            // The loaded condition's own dofs (a node also on the right edge stays clamped).
            let index = problem.dirichlet.len() - 1;
            let mut weights = vec![0.0; 2 * node_count];
            for dof in problem.dirichlet_dofs(index).unwrap_or_default() {
                weights[dof] = sign;
            }
            weights
        }
        None => {
            problem = problem.load(Load::traction("left", [-1.0, 0.0]));
            let left = problem.mesh.patch_nodes("left").unwrap_or_default();
            post::node_weights(node_count, &left, [-1.0, 0.0])
        }
    };
    PaperProblem { problem, probe }
}

/// A floe set up for a run: the configuration, its problem and the solver.
pub struct Floe {
    config: Config,
    thickness: ThicknessField,
    probe: Vec<f64>,
    solver: Staggered,
    setup_warnings: Vec<String>,
}

impl Floe {
    /// Builds everything a run needs from a validated, resolved configuration.
    pub fn new(config: &Config) -> Result<Floe, SolverError> {
        let PaperProblem { problem, probe } = paper_problem(config);
        let thickness = thickness_field(config);
        let options = SolverOptions {
            elasticity: config.solver.elasticity_solver,
            phase: config.solver.phase_solver,
            acceleration: config.solver.acceleration,
            anderson_depth: config.solver.anderson_depth,
        };
        let solver = Staggered::new(problem, options)?;
        let mut setup_warnings = Vec::new();
        let h = solver.mesh().cell_size();
        let material = solver.material();
        if h > material.length_scale {
            setup_warnings.push(format!(
                "cell size {h} m exceeds the phase-field length scale {} m: the crack band is \
                 under-resolved and a crack costs more than G per metre (about 1.23 G at 5 m cells, \
                 MODEL.md); refine mesh.nx and mesh.ny for converged crack energies",
                material.length_scale
            ));
        }
        if solver.elements().floor_active {
            setup_warnings.push(format!(
                "the thickness floor thickness.floor = {} m was active: some thin-ice segment is \
                 thinner than the floor",
                thickness.floor
            ));
        }
        Ok(Floe {
            config: config.clone(),
            thickness,
            probe,
            solver,
            setup_warnings,
        })
    }

    /// The staggered solver and its state.
    pub fn solver(&self) -> &Staggered {
        &self.solver
    }

    /// The staggered solver, to drive half-steps directly (benchmarks, studies).
    pub fn solver_mut(&mut self) -> &mut Staggered {
        &mut self.solver
    }

    /// The thickness field.
    pub fn thickness(&self) -> &ThicknessField {
        &self.thickness
    }

    /// The configuration of the run.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The weights of the force reported as each step's `reaction`.
    pub fn probe(&self) -> &[f64] {
        &self.probe
    }

    /// Runs the configured experiment; `on_step` sees every load step as it finishes, with
    /// the solver's state at the end of that step (to print progress or write fields).
    pub fn run(
        &mut self,
        mut on_step: impl FnMut(&StepRecord, &Staggered),
    ) -> Result<RunReport, SolverError> {
        let started = Instant::now();
        let c = &self.config;
        let criteria = StopCriteria {
            tolerance: c.solver.tolerance,
            max_iterations: c.solver.max_iterations,
        };
        let mut warnings = self.setup_warnings.clone();
        let (steps, critical_load, intact_reaction, fractured) = if c.loading.kind.is_displacement()
        {
            let test = DisplacementFracture {
                min_phase: c.fracture.min_phase,
                residual_fraction: c.fracture.residual_fraction,
            };
            let run =
                protocols::displacement_loading(&mut self.solver, &self.probe, criteria, test)?;
            on_step(&run.step, &self.solver);
            let fractured = run.step.fractured;
            (vec![run.step], None, Some(run.intact_reaction), fractured)
        } else {
            let l = &c.loading;
            let options = RampOptions {
                start: l.start,
                step: l.step,
                max: l.max,
                search: l.search,
                start_from: c.solver.start,
                early_stop: c.solver.early_stop,
                criteria,
                fracture: TractionFracture {
                    min_phase: c.fracture.min_phase,
                    min_displacement: c.fracture.min_displacement,
                },
            };
            let ramp = protocols::traction_ramp(&mut self.solver, &self.probe, &options, on_step)?;
            if ramp.critical_load.is_none() {
                warnings.push(format!(
                    "the traction ramp reached loading.max = {} N/m without complete fracture",
                    l.max
                ));
            }
            let fractured = ramp.critical_load.is_some();
            (ramp.steps, ramp.critical_load, None, fractured)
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
        Ok(RunReport {
            fractured,
            critical_load,
            intact_reaction,
            steps,
            warnings,
            seconds: started.elapsed().as_secs_f64(),
            mesh: self.mesh_info(),
            thickness: self.thickness_info(),
            timings: self.solver.timings(),
        })
    }

    /// The mesh's size figures.
    pub fn mesh_info(&self) -> MeshInfo {
        let mesh = self.solver.mesh();
        MeshInfo {
            nodes: mesh.node_count(),
            triangles: mesh.triangles().len(),
            cell_size: mesh.cell_size(),
        }
    }

    /// The thickness figures of the run.
    pub fn thickness_info(&self) -> ThicknessInfo {
        thickness_info(self.solver.elements(), &self.thickness)
    }
}

/// The thickness figures of a run with these elements and field.
pub fn thickness_info(el: &Elements, field: &ThicknessField) -> ThicknessInfo {
    let area: f64 = el.area.iter().sum();
    ThicknessInfo {
        mean: el.thickness_integral.iter().sum::<f64>() / area,
        min: el
            .nodal_thickness
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min),
        floor_active: el.floor_active,
        alpha: field.alpha(),
        segments: field.segments.iter().map(SegmentInfo::from).collect(),
    }
}

/// Describes a step in one line for progress output.
pub fn describe_step(index: usize, kind: LoadingKind, s: &StepRecord) -> String {
    let load = match s.load {
        Some(l) => format!("L = {:.1} kN/m", l / 1e3),
        None => format!("{kind:?}").to_lowercase(),
    };
    format!(
        "step {index}: {load}, {} iterations{}, min s = {:.3e}, max |u| = {:.3e} m, reaction = {:.4e} N{} ({:.2} s)",
        s.iterations,
        if s.converged { "" } else { " (not converged)" },
        s.min_phase,
        s.max_displacement,
        s.reaction,
        if s.fractured { ", FRACTURED" } else { "" },
        s.seconds
    )
}
