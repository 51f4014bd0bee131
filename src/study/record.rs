//! One floe run with every output it writes: `config.toml`, the fields for ParaView
//! (`fields.vtu`, and with [`FieldOutput::Steps`] the per-step series and `steps.pvd`),
//! the pictures (`thickness.png`, `phase.png`, for a traction ramp `ramp.png`) and, last,
//! `summary.json`. `floecrack run` and every floe of `floecrack gallery` are recorded this
//! way, so their folders look alike.

use crate::io::config::{Config, write_config};
use crate::io::fields::{COLLECTION_FILE, FieldOutput, STEPS_DIR, StepSeries};
use crate::io::output::{self, OutputError};
use crate::plot::figures::{self, FigureError, FloePicture};
use crate::post::fragments;
use crate::protocols::{Protocol, RunReport, StepRecord};
use crate::solver::SolverError;
use crate::study::experiment::Floe;
use std::path::Path;

/// What a recorded run writes besides `config.toml` and `summary.json`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RecordOptions {
    /// Which VTU files.
    pub fields: FieldOutput,
}

/// Why a recorded run failed.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The floe could not be set up (a factorisation of the intact floe failed).
    #[error("setting up the floe: {0}")]
    Setup(SolverError),
    /// The staggered iteration failed (a NaN, a factorisation that failed).
    #[error("numerical failure: {0}")]
    Solver(SolverError),
    /// An output file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A picture could not be drawn or written.
    #[error(transparent)]
    Figure(#[from] FigureError),
}

/// A finished recorded run.
#[derive(Debug, Clone)]
pub struct RecordedRun {
    /// What the run did (as in `summary.json`).
    pub report: RunReport,
    /// The final state, as the pictures show it.
    pub picture: FloePicture,
}

/// The files of a run folder that [`run_recorded`] owns; it removes them before a run so
/// that a folder never mixes two runs. `config.toml` is only replaced once the run has
/// finished: it may be the very file the run was read from.
const RUN_FILES: [&str; 7] = [
    "summary.json",
    "fragments.geojson",
    "fields.vtu",
    COLLECTION_FILE,
    "thickness.png",
    "phase.png",
    "ramp.png",
];

/// Removes the files of an earlier run from `dir` (those [`run_recorded`] writes), so that a
/// folder never mixes two runs.
pub fn clear_run_files(dir: &Path) -> Result<(), OutputError> {
    output::remove_earlier(dir, &RUN_FILES, "run")
}

/// Runs `floe` (freshly set up from `config`) and writes its outputs into `dir` (which must
/// exist and be writable, see [`output::prepare_dir`]); `config.toml` records `config`. `on_step` sees every load step as it finishes
/// (its 1-based index and record), to report progress. `summary.json` is written last, so its
/// presence means the run completed.
pub fn run_recorded(
    config: &Config,
    floe: &mut Floe,
    dir: &Path,
    options: RecordOptions,
    mut on_step: impl FnMut(usize, &StepRecord),
) -> Result<RecordedRun, RecordError> {
    clear_run_files(dir)?;
    if !options.fields.writes_steps() {
        // Stale step files would not be listed anywhere; an earlier series goes with its
        // collection.
        let steps = dir.join(STEPS_DIR);
        if steps.is_dir() {
            StepSeries::create(dir)?;
            // Leaves the folder in place when it holds files of the user's.
            let _ = std::fs::remove_dir(&steps);
        }
    }
    let displacement = config.loading.displacement.unwrap_or(0.0);
    let mut series = if options.fields.writes_steps() {
        Some(StepSeries::create(dir)?)
    } else {
        None
    };
    let mut series_error = None;
    let mut index = 0;
    let report = floe
        .run(|step, solver| {
            index += 1;
            on_step(index, step);
            if let Some(series) = series.as_mut()
                && series_error.is_none()
                && let Err(e) = series.write_step(index, step.load.unwrap_or(displacement), solver)
            {
                series_error = Some(e);
            }
        })
        .map_err(RecordError::Solver)?;
    if let Some(e) = series_error {
        return Err(e.into());
    }
    if let Some(series) = &series {
        series.write_collection()?;
    }
    let picture = write_outputs(config, floe, &report, dir, options.fields.writes_final())?;
    Ok(RecordedRun { report, picture })
}

/// The file a record writes the mesh of a floe given in memory to, next to `config.toml`.
pub const MESH_FILE: &str = "mesh.msh";

/// The file a record writes the nodal thickness of a floe given in memory to.
pub const THICKNESS_FILE: &str = "thickness.csv";

/// The configuration `config.toml` records for `floe` (set up from `config`): `config`, with
/// a mesh or nodal thickness given in memory written into `dir` ([`MESH_FILE`],
/// [`THICKNESS_FILE`]) and named relative to it, so that `floecrack run dir/config.toml`
/// runs the same floe.
fn recorded_config(config: &Config, floe: &Floe, dir: &Path) -> Result<Config, OutputError> {
    let mut config = config.clone();
    if floe.mesh_in_memory() {
        let path = dir.join(MESH_FILE);
        let text =
            crate::mesh::gmsh::msh_text(floe.solver().mesh()).map_err(|e| OutputError::Write {
                path: path.clone(),
                message: e.to_string(),
            })?;
        output::write_atomic(&path, text.as_bytes())?;
        config.mesh.file = Some(MESH_FILE.to_string());
    }
    if floe.thickness_in_memory() {
        let text =
            crate::physics::thickness::nodal_values_text(&floe.solver().elements().nodal_thickness);
        output::write_atomic(&dir.join(THICKNESS_FILE), text.as_bytes())?;
        config.thickness.file = Some(THICKNESS_FILE.to_string());
    }
    Ok(config)
}

/// Writes the outputs of a finished run of `floe` (set up from `config`; its `report`) into
/// `dir`: `config.toml`
/// (and the mesh and nodal thickness of a floe given in memory, [`MESH_FILE`] and
/// [`THICKNESS_FILE`]), with `fields` `fields.vtu`, the pictures, `fragments.geojson` when the floe broke and,
/// last, `summary.json`. Returns the picture of the final state. [`run_recorded`] ends with
/// it; a caller that ran the floe itself (the Python bindings) writes the same files.
pub fn write_outputs(
    config: &Config,
    floe: &Floe,
    report: &RunReport,
    dir: &Path,
    fields: bool,
) -> Result<FloePicture, RecordError> {
    write_config(
        &dir.join("config.toml"),
        &recorded_config(config, floe, dir)?,
    )?;
    if fields {
        output::write_fields(&dir.join("fields.vtu"), floe.solver())?;
    }
    let pieces = floe.fragments();
    let picture = FloePicture::new(
        floe.solver(),
        floe.labels(),
        floe.thickness(),
        report,
        &pieces,
    );
    figures::write_thickness_png(&dir.join("thickness.png"), &picture)?;
    figures::write_phase_png(&dir.join("phase.png"), &picture)?;
    if matches!(floe.protocol(), Protocol::Ramp(_)) {
        figures::write_ramp_png(&dir.join("ramp.png"), report, &picture.thickness_model)?;
    }
    if report.fractured || report.fragments.count > 1 || !report.fragments.cracks.is_empty() {
        // The pieces and cracks in the floe's own frame (a GeoJSON floe's coordinates).
        let mut text =
            serde_json::to_string_pretty(&fragments::geojson(&pieces, None)).map_err(|e| {
                OutputError::Write {
                    path: dir.join("fragments.geojson"),
                    message: e.to_string(),
                }
            })?;
        text.push('\n');
        output::write_atomic(&dir.join("fragments.geojson"), text.as_bytes())?;
    }
    output::write_summary(&dir.join("summary.json"), report)?;
    Ok(picture)
}
