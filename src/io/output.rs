//! What a run writes: `summary.json` (machine-readable result), `config.toml` (the fully
//! resolved configuration, which reproduces the run) and `fields.vtu` (the final fields for
//! ParaView). Every file is written to a temporary name and renamed, so a reader never sees
//! half a file.

use crate::io::vtu::{self, DataArray, VtuError};
use crate::post;
use crate::protocols::RunReport;
use crate::solver::Staggered;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A failure to write an output file.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("cannot write {path}: {message}")]
    Write { path: PathBuf, message: String },
}

/// Writes `bytes` to `path` atomically (a temporary file in the same folder, then a rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let fail = |e: std::io::Error| OutputError::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let mut file = std::fs::File::create(&tmp).map_err(fail)?;
    file.write_all(bytes).map_err(fail)?;
    file.sync_all().map_err(fail)?;
    drop(file);
    std::fs::rename(&tmp, path).map_err(fail)
}

/// Removes the files `names` of `dir` that an earlier run of the same kind (`what`, e.g.
/// "run" or "gallery") left, so that a folder never mixes two runs.
pub fn remove_earlier(dir: &Path, names: &[&str], what: &str) -> Result<(), OutputError> {
    for name in names {
        let path = dir.join(name);
        if path.exists() {
            std::fs::remove_file(&path).map_err(|e| OutputError::Write {
                path: path.clone(),
                message: format!("cannot remove the earlier {what}'s file: {e}"),
            })?;
        }
    }
    Ok(())
}

/// Why a results folder could not be locked ([`lock_folder`]).
#[derive(Debug)]
pub enum LockError {
    /// Another process holds the lock: it is writing into the folder.
    InUse,
    /// The lock file `DIR/.lock` could not be created: the folder is not writable.
    Create(std::io::Error),
    /// The lock file could not be locked.
    Lock(PathBuf, std::io::Error),
}

/// Takes the lock of a results folder (`DIR/.lock`, an advisory file lock that the kernel
/// releases when the process ends, so a killed run never blocks the next): the folder stays
/// this process's while the returned file is held.
pub fn lock_folder(dir: &Path) -> Result<std::fs::File, LockError> {
    let path = dir.join(".lock");
    let lock = std::fs::File::options()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(LockError::Create)?;
    match lock.try_lock() {
        Ok(()) => Ok(lock),
        Err(std::fs::TryLockError::WouldBlock) => Err(LockError::InUse),
        Err(std::fs::TryLockError::Error(e)) => Err(LockError::Lock(path, e)),
    }
}

/// Creates the output folder (and its parents) and checks that it can be written.
/// The file system's root is refused: a run writes several files into its folder, which in
/// `/` is certainly a mistake.
pub fn prepare_dir(dir: &Path) -> Result<(), OutputError> {
    let fail = |e: std::io::Error| OutputError::Write {
        path: dir.to_path_buf(),
        message: e.to_string(),
    };
    let refuse = |message: &str| OutputError::Write {
        path: dir.to_path_buf(),
        message: message.to_string(),
    };
    if std::path::absolute(dir).is_ok_and(|d| d.parent().is_none()) {
        return Err(refuse(
            "the root folder is no output folder (a run writes several files into it); name a folder such as --out out",
        ));
    }
    if dir.exists() && !dir.is_dir() {
        return Err(refuse(
            "is a file, not a folder; name a folder for the outputs",
        ));
    }
    std::fs::create_dir_all(dir).map_err(fail)?;
    let probe = dir.join(".floecrack-write-test");
    std::fs::write(&probe, b"").map_err(fail)?;
    std::fs::remove_file(&probe).map_err(fail)
}

/// The document written as `summary.json`.
#[derive(Debug, Serialize)]
pub struct Summary<'a> {
    /// The floecrack version that made it.
    pub version: &'static str,
    #[serde(flatten)]
    pub report: &'a RunReport,
    /// The file holding the resolved configuration, relative to the summary.
    pub config: &'static str,
}

/// Writes `summary.json`.
pub fn write_summary(path: &Path, report: &RunReport) -> Result<(), OutputError> {
    let summary = Summary {
        version: env!("CARGO_PKG_VERSION"),
        report,
        config: "config.toml",
    };
    let mut text = serde_json::to_string_pretty(&summary).map_err(|e| OutputError::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// Writes `check.json`: the elastic check of a run ([`post::OnsetCheck`]).
pub fn write_check(path: &Path, check: &post::OnsetCheck) -> Result<(), OutputError> {
    #[derive(Serialize)]
    struct Check<'a> {
        version: &'static str,
        #[serde(flatten)]
        check: &'a post::OnsetCheck,
        /// What the numbers mean for the run's model.
        note: &'static str,
    }
    let note = match check.model {
        crate::physics::material::FractureModel::At1 => {
            "ratio = max h*Psi / (3 G / (16 l0)), l0 = 2 l: damage starts at the load factor onset_load_factor"
        }
        crate::physics::material::FractureModel::At2 => {
            "at2 has no elastic threshold (it damages at any load): these are the numbers AT1 would have with the same G and l"
        }
    };
    let mut text = serde_json::to_string_pretty(&Check {
        version: env!("CARGO_PKG_VERSION"),
        check,
        note,
    })
    .map_err(|e| OutputError::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// The fields of the solver's current state as the bytes of a VTU file ([`crate::io::vtu`]):
/// point data u (m, 3 components with u3 = 0), s, h (m); cell data Ψ (J/m², ½σ:ε for the
/// element's mean thickness) and the degraded membrane stress (s²+η)·h·σ (N/m; components
/// xx, yy, xy, averaged over the element). Usable while a run is in progress (from its
/// per-step callback).
pub fn state_vtk(solver: &Staggered) -> Result<Vec<u8>, VtuError> {
    let mesh = solver.mesh();
    let el = solver.elements();
    let u = solver.displacement();
    let s = solver.phase_field();
    let displacement: Vec<[f64; 3]> = u.chunks_exact(2).map(|c| [c[0], c[1], 0.0]).collect();
    let fields = post::element_fields(solver.discretisation(), solver.state());
    let [sxx, syy, sxy] =
        [0, 1, 2].map(|c| fields.stress.iter().map(|s| s[c]).collect::<Vec<f64>>());
    vtu::triangle_grid(
        mesh.nodes(),
        mesh.triangles(),
        &[
            DataArray::vectors("u", &displacement),
            DataArray::scalars("s", s),
            DataArray::scalars("h", &el.nodal_thickness),
        ],
        &[
            DataArray::scalars("psi", &fields.psi),
            DataArray::scalars("stress_xx", &sxx),
            DataArray::scalars("stress_yy", &syy),
            DataArray::scalars("stress_xy", &sxy),
        ],
    )
}

/// Writes the fields of the solver's state as VTU ([`state_vtk`]).
pub fn write_fields(path: &Path, solver: &Staggered) -> Result<(), OutputError> {
    let bytes = state_vtk(solver).map_err(|e| OutputError::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_atomic(path, &bytes)
}
