//! One floe, end to end: a displacement-loaded run (eqs. 11, 12) or the traction ramp of
//! section 3.3 (eq. 13) with the paper's test of complete fracture (MODEL.md, Critical
//! stress).

use crate::config::{Config, LoadingKind, Search, StartFrom};
use crate::fem::Elements;
use crate::loading::{BoundaryConditions, boundary_conditions, traction_loads};
use crate::material::Material;
use crate::mesh::{BoundaryTag, Mesh};
use crate::solver::{Outcome, SolverError, SolverOptions, Staggered, StopCriteria, Timings};
use crate::thickness::{Segment, ThicknessField};
use serde::Serialize;
use std::time::Instant;

/// What one load step did (a line of `summary.json`'s `steps`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepRecord {
    /// The traction L, N/m; `None` for displacement loading.
    pub load: Option<f64>,
    pub iterations: usize,
    pub converged: bool,
    pub max_phase_change: f64,
    pub min_phase: f64,
    pub max_phase: f64,
    /// max over nodes of |u|, m.
    pub max_displacement: f64,
    /// Total force on the loaded edge in the loaded direction, N.
    pub reaction: f64,
    /// J.
    pub elastic_energy: f64,
    /// J.
    pub surface_energy: f64,
    pub fractured: bool,
    pub seconds: f64,
}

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

/// A floe set up for a run: the mesh, thickness, both systems and the boundary conditions.
pub struct Floe {
    config: Config,
    thickness: ThicknessField,
    boundary: BoundaryConditions,
    solver: Staggered,
    setup_warnings: Vec<String>,
}

impl Floe {
    /// Builds everything a run needs from a validated, resolved configuration.
    pub fn new(config: &Config) -> Result<Floe, SolverError> {
        let mesh = Mesh::rectangle(
            config.floe.width,
            config.floe.height,
            config.mesh.nx,
            config.mesh.ny,
            config.mesh.diagonal,
        );
        let thickness = ThicknessField::from_config(config);
        let elements = Elements::new(&mesh, &thickness, config.thickness.sampling);
        let material = Material::from_config(&config.material);
        let boundary = boundary_conditions(config, &mesh);
        let mut setup_warnings = Vec::new();
        let h = mesh.cell_size();
        if h > material.length_scale {
            setup_warnings.push(format!(
                "cell size {h} m exceeds the phase-field length scale {} m: the crack band is \
                 under-resolved and a crack costs more than G per metre (about 1.23 G at 5 m cells, \
                 MODEL.md); refine mesh.nx and mesh.ny for converged crack energies",
                material.length_scale
            ));
        }
        if elements.floor_active {
            setup_warnings.push(format!(
                "the thickness floor thickness.floor = {} m was active: some thin-ice segment is \
                 thinner than the floor",
                thickness.floor
            ));
        }
        let solver = Staggered::new(
            mesh,
            elements,
            material,
            SolverOptions::from_config(&config.solver),
            &boundary.fixed_dofs,
            &boundary.fixed_nodes,
        )?;
        Ok(Floe {
            config: config.clone(),
            thickness,
            boundary,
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

    /// The boundary conditions.
    pub fn boundary(&self) -> &BoundaryConditions {
        &self.boundary
    }

    /// Runs the configured experiment; `on_step` sees every load step as it finishes, with
    /// the solver's state at the end of that step (to print progress or write fields).
    pub fn run(
        &mut self,
        mut on_step: impl FnMut(&StepRecord, &Staggered),
    ) -> Result<RunReport, SolverError> {
        let started = Instant::now();
        let mut warnings = self.setup_warnings.clone();
        let mut steps = Vec::new();
        let mut critical_load = None;
        let mut intact_reaction = None;
        let criteria = StopCriteria {
            tolerance: self.config.solver.tolerance,
            max_iterations: self.config.solver.max_iterations,
        };
        if self.config.loading.kind.is_displacement() {
            let record = self.displacement_step(criteria, &mut intact_reaction)?;
            on_step(&record, &self.solver);
            steps.push(record);
        } else {
            let l = &self.config.loading;
            let (start, step, max) = (l.start, l.step, l.max);
            // The ramp's loads: multiples of the step, not a running sum, so that they stay
            // exact.
            let count = ((max - start) / step + 1e-9).floor() as usize + 1;
            let load_of = |k: usize| start + k as f64 * step;
            let height = self.solver.mesh().tagged_length(BoundaryTag::Left);
            let unit = traction_loads(self.solver.mesh(), BoundaryTag::Left, 1.0, [-1.0, 0.0]);
            let mut loads = vec![0.0; unit.len()];
            let mut solve_at = |floe: &mut Floe, k: usize| -> Result<StepRecord, SolverError> {
                let load = load_of(k);
                for (f, u) in loads.iter_mut().zip(&unit) {
                    *f = load * u;
                }
                floe.traction_step(criteria, load, height, &loads)
            };
            match l.search {
                Search::Ramp => {
                    for k in 0..count {
                        let record = solve_at(self, k)?;
                        on_step(&record, &self.solver);
                        let broke = record.fractured;
                        steps.push(record);
                        if broke {
                            critical_load = Some(load_of(k));
                            break;
                        }
                    }
                }
                Search::Bisect => {
                    // Invariant: every load up to index `held` holds (None: none tried yet,
                    // the intact state), and index `broke` breaks (count: none found yet).
                    let mut held: Option<usize> = None;
                    let mut broke = count;
                    let mut saved = (
                        self.solver.displacement().to_vec(),
                        self.solver.phase_field().to_vec(),
                    );
                    loop {
                        let low = held.map_or(0, |h| h + 1);
                        if low >= broke {
                            break;
                        }
                        let mid = (low + broke - 1) / 2;
                        self.solver.set_displacement(&saved.0);
                        self.solver.set_phase_field(&saved.1);
                        let record = solve_at(self, mid)?;
                        on_step(&record, &self.solver);
                        if record.fractured {
                            broke = mid;
                        } else {
                            held = Some(mid);
                            saved.0.copy_from_slice(self.solver.displacement());
                            saved.1.copy_from_slice(self.solver.phase_field());
                        }
                        steps.push(record);
                    }
                    if broke < count {
                        critical_load = Some(load_of(broke));
                    }
                }
            }
            if critical_load.is_none() {
                warnings.push(format!(
                    "the traction ramp reached loading.max = {max} N/m without complete fracture"
                ));
            }
        }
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
        let fractured = if self.config.loading.kind.is_displacement() {
            steps.last().is_some_and(|s| s.fractured)
        } else {
            critical_load.is_some()
        };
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

    fn traction_step(
        &mut self,
        criteria: StopCriteria,
        load: f64,
        height: f64,
        loads: &[f64],
    ) -> Result<StepRecord, SolverError> {
        let started = Instant::now();
        if self.config.solver.start == StartFrom::Reset {
            let ones = vec![1.0; self.solver.mesh().node_count()];
            self.solver.set_phase_field(&ones);
        }
        self.solver.set_loads(loads);
        let f = self.config.fracture.clone();
        let broken = move |s: &Staggered| {
            s.phase_range().0 < f.min_phase && s.max_displacement() > f.min_displacement
        };
        let early = self.config.solver.early_stop;
        let outcome = self.solver.minimise(criteria, |s| early && broken(s))?;
        let fractured = broken(&self.solver);
        Ok(self.record(Some(load), &outcome, load * height, fractured, started))
    }

    /// The record of a load step that has just ended, from the solver's state.
    fn record(
        &self,
        load: Option<f64>,
        outcome: &Outcome,
        reaction: f64,
        fractured: bool,
        started: Instant,
    ) -> StepRecord {
        let (min_phase, max_phase) = self.solver.phase_range();
        StepRecord {
            load,
            iterations: outcome.iterations,
            converged: outcome.converged,
            max_phase_change: outcome.max_phase_change,
            min_phase,
            max_phase,
            max_displacement: self.solver.max_displacement(),
            reaction,
            elastic_energy: self.solver.elastic_energy(),
            surface_energy: self.solver.surface_energy(),
            fractured,
            seconds: started.elapsed().as_secs_f64(),
        }
    }

    fn displacement_step(
        &mut self,
        criteria: StopCriteria,
        intact_reaction: &mut Option<f64>,
    ) -> Result<StepRecord, SolverError> {
        let started = Instant::now();
        let sign = self.boundary.reaction_sign;
        // The intact floe (s ≡ 1, the initial state) at the same displacement.
        self.solver.solve_displacement()?;
        let intact = sign * self.solver.reaction(&self.boundary.loaded_dofs);
        *intact_reaction = Some(intact);
        let outcome = self.solver.minimise(criteria, |_| false)?;
        let min_phase = self.solver.phase_range().0;
        let reaction = sign * self.solver.reaction(&self.boundary.loaded_dofs);
        let f = &self.config.fracture;
        let fractured =
            min_phase < f.min_phase && reaction.abs() < f.residual_fraction * intact.abs();
        Ok(self.record(None, &outcome, reaction, fractured, started))
    }

    /// The mesh's size figures.
    pub fn mesh_info(&self) -> MeshInfo {
        let mesh = self.solver.mesh();
        MeshInfo {
            nodes: mesh.node_count(),
            triangles: mesh.triangles.len(),
            cell_size: mesh.cell_size(),
        }
    }

    /// The thickness figures of the run.
    pub fn thickness_info(&self) -> ThicknessInfo {
        let el = self.solver.elements();
        let area: f64 = el.area.iter().sum();
        ThicknessInfo {
            mean: el.thickness_integral.iter().sum::<f64>() / area,
            min: el
                .nodal_thickness
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min),
            floor_active: el.floor_active,
            alpha: self.thickness.alpha(),
            segments: self
                .thickness
                .segments
                .iter()
                .map(SegmentInfo::from)
                .collect(),
        }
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
