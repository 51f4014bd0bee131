//! A floe set up for a run ([`Floe`]: an [`Experiment`] with its problem inside the solver)
//! and what the floes of an ensemble share ([`SharedSetup`]).

use super::*;

/// What the floes of an ensemble on one mesh share (docs/performance.md): the structured
/// mesh itself, and the patterns, symbolic factors and position tables of its two systems
/// (those depend on the mesh and the held dofs alone; the thickness, and with it every
/// matrix value, is each floe's own). Built by the first floe that needs each part and
/// shared read-only by the others and their threads; cloning shares it. A floe whose mesh
/// or held dofs differ builds its own parts (and leaves them for the next such floe).
#[derive(Clone, Default)]
pub struct SharedSetup {
    systems: SystemCache,
    mesh: Arc<Mutex<Option<(StructuredKey, Mesh)>>>,
    mesh_hits: Arc<AtomicUsize>,
}

/// The structured mesh's parameters: width and height (their bits), nx, ny, diagonal.
type StructuredKey = (u64, u64, usize, usize, crate::mesh::Diagonal);

impl SharedSetup {
    /// The parts of the linear systems kept for the next floe.
    pub fn systems(&self) -> &SystemCache {
        &self.systems
    }

    /// How many floes took the structured mesh from here instead of building it.
    pub fn mesh_hits(&self) -> usize {
        self.mesh_hits.load(AtomicOrdering::Relaxed)
    }

    /// The structured mesh of `config`: the one kept here when its parameters are the same,
    /// else a new one (then kept).
    pub(super) fn structured_mesh(&self, config: &Config) -> Mesh {
        let m = &config.mesh;
        let key = (
            config.floe.width.to_bits(),
            config.floe.height.to_bits(),
            m.nx,
            m.ny,
            m.diagonal,
        );
        // The slot holds a finished mesh or nothing, consistent after any panic.
        let mut slot = self.mesh.lock().unwrap_or_else(PoisonError::into_inner);
        match slot.as_ref() {
            Some((k, mesh)) if *k == key => {
                self.mesh_hits.fetch_add(1, AtomicOrdering::Relaxed);
                mesh.clone()
            }
            _ => {
                let mesh = Mesh::rectangle(
                    config.floe.width,
                    config.floe.height,
                    m.nx,
                    m.ny,
                    m.diagonal,
                );
                *slot = Some((key, mesh.clone()));
                mesh
            }
        }
    }
}

/// A floe set up for a run: its [`Experiment`] with the problem inside the solver.
pub struct Floe {
    solver: Staggered,
    probe: Vec<f64>,
    thickness: ThicknessField,
    protocol: Protocol,
    fragment_options: FragmentOptions,
    labels: Labels,
    setup_warnings: Vec<String>,
    mesh_in_memory: bool,
    thickness_in_memory: bool,
    /// The fragments of the state a finished run left, computed once for the summary, the
    /// pictures and `fragments.geojson`.
    final_fragments: Option<Fragments>,
}

impl Floe {
    /// Builds everything a run needs from a validated, resolved configuration.
    pub fn new(config: &Config) -> Result<Floe, SolverError> {
        Floe::with_data(config, FloeData::default())
    }

    /// Like [`Floe::new`], with a mesh or nodal thickness given in memory in place of the
    /// files the configuration would name (see [`FloeData`]; the configuration is checked
    /// against it by [`Config::from_source_with`]).
    pub fn with_data(config: &Config, data: FloeData) -> Result<Floe, SolverError> {
        Floe::with_shared(config, data, &SharedSetup::default())
    }

    /// Like [`Floe::with_data`], taking what depends on the mesh alone from `shared` when
    /// an earlier floe on the same mesh left it there (an ensemble's floes; see
    /// [`SharedSetup`]). The run is the same as without it, number for number.
    pub fn with_shared(
        config: &Config,
        data: FloeData,
        shared: &SharedSetup,
    ) -> Result<Floe, SolverError> {
        let experiment = Experiment::build(config, data, Some(shared))?;
        Floe::from_experiment_with(experiment, shared.systems())
    }

    /// The floe of `experiment`: its solver set up (the intact floe's first factorisation).
    pub fn from_experiment(experiment: Experiment) -> Result<Floe, SolverError> {
        Floe::from_experiment_with(experiment, &SystemCache::default())
    }

    /// As [`Floe::from_experiment`], taking the systems' patterns and symbolic factors
    /// from `systems` when an earlier floe left them there.
    pub fn from_experiment_with(
        experiment: Experiment,
        systems: &SystemCache,
    ) -> Result<Floe, SolverError> {
        let Experiment {
            problem,
            probe,
            thickness,
            solver,
            protocol,
            fragments,
            labels,
            mut warnings,
            mesh_in_memory,
            thickness_in_memory,
        } = experiment;
        let solver = Staggered::with_cache(problem, solver, systems)?;
        if solver.elements().floor_active {
            warnings.push(format!(
                "the thickness floor thickness.floor = {} m was active: some thin-ice segment is \
                 thinner than the floor",
                thickness.floor
            ));
        }
        Ok(Floe {
            solver,
            probe,
            thickness,
            protocol,
            fragment_options: fragments,
            labels,
            setup_warnings: warnings,
            mesh_in_memory,
            thickness_in_memory,
            final_fragments: None,
        })
    }

    /// The staggered solver and its state.
    pub fn solver(&self) -> &Staggered {
        &self.solver
    }

    /// The staggered solver, to drive half-steps directly (benchmarks, studies).
    pub fn solver_mut(&mut self) -> &mut Staggered {
        // The caller may change the state: the run's fragments no longer describe it.
        self.final_fragments = None;
        &mut self.solver
    }

    /// The thickness field.
    pub fn thickness(&self) -> &ThicknessField {
        &self.thickness
    }

    /// What a run of the floe does.
    pub fn protocol(&self) -> &Protocol {
        &self.protocol
    }

    /// The words of the floe's pictures.
    pub fn labels(&self) -> &Labels {
        &self.labels
    }

    /// Whether the mesh was given in memory ([`FloeData::mesh`]), so that no file holds it.
    pub fn mesh_in_memory(&self) -> bool {
        self.mesh_in_memory
    }

    /// Whether the nodal thickness was given in memory ([`FloeData::nodal_thickness`]), so
    /// that no file holds it.
    pub fn thickness_in_memory(&self) -> bool {
        self.thickness_in_memory
    }

    /// The fragment options of the run's mesh and `[fracture]`.
    pub fn fragment_options(&self) -> FragmentOptions {
        self.fragment_options
    }

    /// The fragments of the current state.
    pub fn fragments(&self) -> Fragments {
        match &self.final_fragments {
            Some(f) => f.clone(),
            None => protocols::final_fragments(&self.solver, &self.fragment_options),
        }
    }

    /// The elastic check of the floe ([`protocols::check_elastic`]): the intact floe at
    /// load factor 1 and its AT1 onset ratio, without a staggered solve.
    pub fn check_elastic(&mut self) -> Result<post::OnsetCheck, SolverError> {
        self.final_fragments = None;
        protocols::check_elastic(&mut self.solver)
    }

    /// Sets the flag that stops a run ([`Floe::run`]) within one staggered iteration once
    /// another thread raises it: the run then returns [`SolverError::Cancelled`]. `None`
    /// (the default): nothing stops it.
    pub fn set_cancel(&mut self, cancel: Option<crate::solver::Cancel>) {
        self.solver.set_cancel(cancel);
    }

    /// Runs the solver's sparse factorisations and triangular solves on `threads` threads
    /// (1, the default of every floe: sequential); call the run inside a pool of that many
    /// ([`crate::study::resources::with_threads`]). The numbers do not depend on it.
    pub fn set_threads(&mut self, threads: usize) {
        self.solver.set_threads(threads);
    }

    /// The weights of the force reported as each step's `reaction`.
    pub fn probe(&self) -> &[f64] {
        &self.probe
    }

    /// Runs the floe's protocol ([`protocols::run`]); `on_step` sees every load step as it
    /// finishes, with the solver's state at the end of that step (to print progress or
    /// write fields).
    pub fn run(
        &mut self,
        on_step: impl FnMut(&StepRecord, &Staggered),
    ) -> Result<RunReport, SolverError> {
        self.final_fragments = None;
        let (report, pieces) = protocols::run(
            &mut self.solver,
            &self.probe,
            &self.protocol,
            &self.thickness,
            &self.fragment_options,
            self.setup_warnings.clone(),
            on_step,
        )?;
        self.final_fragments = Some(pieces);
        Ok(report)
    }

    /// The mesh's size figures.
    pub fn mesh_info(&self) -> MeshInfo {
        MeshInfo::of(self.solver.mesh())
    }

    /// The thickness figures of the run.
    pub fn thickness_info(&self) -> ThicknessInfo {
        thickness_info(self.solver.elements(), &self.thickness)
    }
}
