//! The folder of a `split-all` run, resumable like an ensemble's:
//!
//! ```text
//! DIR/split-all.json        the manifest: what the folder holds (every floe's set-up, as a digest)
//! DIR/floes/<index>.json    one record per finished floe (written under .tmp, then renamed)
//! DIR/pieces.geojson        every piece and crack of every floe, each with its `parent`
//! DIR/floes.csv             one row per floe
//! DIR/summary.json          written last: the run is complete
//! DIR/.lock                 held (flock) while a process writes into DIR
//! ```
//!
//! A record is renamed into place only once complete, so a killed run leaves each floe's
//! record whole or absent; the next run with the same inputs keeps the records and computes
//! only the floes without one. A folder made from other inputs is refused.

use super::{FloeRecord, Outcome, PreparedFloe};
use crate::io::config::ConfigSource;
use crate::io::output::write_atomic;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};

/// The manifest's file name.
pub const MANIFEST: &str = "split-all.json";

/// What a `split-all` folder holds: the floecrack version, every floe's id and the digest of
/// its resolved configuration (outline, thickness, contacts, the user's settings), and the
/// arguments that made them, to repeat the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub version: String,
    pub floes: Vec<ManifestFloe>,
    /// `--width`, m.
    pub width: Option<f64>,
    pub ramp: bool,
    /// The user's configuration file (its text), if any.
    pub config: Option<String>,
    /// The `--set` overrides, in order.
    pub overrides: Vec<String>,
}

/// One floe in the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManifestFloe {
    pub id: Value,
    /// FNV-1a of the floe's resolved configuration as JSON (its contacts' file names left
    /// out, so that the same table under another path continues the folder); empty for a
    /// floe without contacts.
    pub setup: String,
}

impl Manifest {
    /// The manifest of `floes` run with these arguments.
    pub fn of(floes: &[PreparedFloe], width: Option<f64>, ramp: bool, user: &ConfigSource) -> Self {
        Manifest {
            version: env!("CARGO_PKG_VERSION").to_string(),
            floes: floes
                .iter()
                .map(|f| ManifestFloe {
                    id: f.id.clone(),
                    setup: f.config.as_ref().map(setup_digest).unwrap_or_default(),
                })
                .collect(),
            width,
            ramp,
            config: user.file.as_ref().map(|(_, text)| text.clone()),
            overrides: user.overrides.clone(),
        }
    }

    /// What differs from `other` (there vs here), at most `limit` floes named.
    fn differences(&self, here: &Manifest, limit: usize) -> Vec<String> {
        let mut out = Vec::new();
        if self.version != here.version {
            out.push(format!("floecrack {} vs {}", self.version, here.version));
        }
        if self.floes.len() != here.floes.len() {
            out.push(format!(
                "{} floes vs {}",
                self.floes.len(),
                here.floes.len()
            ));
        }
        let changed: Vec<String> = self
            .floes
            .iter()
            .zip(&here.floes)
            .enumerate()
            .filter(|(_, (a, b))| a != b)
            .map(|(k, (a, b))| {
                if a.id == b.id {
                    format!(
                        "floe {} (feature {k}): its outline, thickness, contacts or settings",
                        b.id
                    )
                } else {
                    format!("feature {k}: id {} vs {}", a.id, b.id)
                }
            })
            .collect();
        let more = changed.len().saturating_sub(limit);
        out.extend(changed.into_iter().take(limit));
        if more > 0 {
            out.push(format!("and {more} more floes"));
        }
        if self.width != here.width || self.ramp != here.ramp {
            out.push(format!(
                "--width {:?} --ramp {} vs --width {:?} --ramp {}",
                self.width, self.ramp, here.width, here.ramp
            ));
        }
        out
    }
}

/// FNV-1a (64 bits) of `config` as JSON, its contacts' file names blanked.
fn setup_digest(config: &crate::io::config::Config) -> String {
    let mut config = config.clone();
    for load in &mut config.loads {
        if let Some(c) = load.contact.as_mut() {
            c.file.clear();
        }
    }
    let text = serde_json::to_string(&config).unwrap_or_default();
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{hash:016x}")
}

/// Why a `split-all` folder could not be used.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// The folder holds another state, is in use, or is no `split-all` folder (bad input).
    #[error("{0}")]
    Refused(String),
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io { path: PathBuf, message: String },
}

fn io(path: &Path, e: impl std::fmt::Display) -> StoreError {
    StoreError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// A `split-all` folder opened for writing (its lock held).
pub struct StateDir {
    path: PathBuf,
    floes: PathBuf,
    _lock: File,
}

impl StateDir {
    /// Opens (or creates) `dir` for `manifest` and reads the floes recorded there. Refuses a
    /// folder of other inputs (naming what differs), one with outputs but no manifest,
    /// records that belong to no floe of the manifest, and a folder in use.
    pub fn open(
        dir: &Path,
        manifest: &Manifest,
    ) -> Result<(StateDir, BTreeMap<usize, FloeRecord>), StoreError> {
        crate::io::output::prepare_dir(dir).map_err(|e| StoreError::Refused(e.to_string()))?;
        let lock = crate::io::output::lock_folder(dir).map_err(|e| match e {
            crate::io::output::LockError::InUse => StoreError::Refused(format!(
                "{} is in use by another floecrack process",
                dir.display()
            )),
            crate::io::output::LockError::Create(e) => io(&dir.join(".lock"), e),
            crate::io::output::LockError::Lock(path, e) => io(&path, e),
        })?;
        let manifest_path = dir.join(MANIFEST);
        if manifest_path.exists() {
            let bytes = std::fs::read(&manifest_path).map_err(|e| io(&manifest_path, e))?;
            let there: Manifest = serde_json::from_slice(&bytes)
                .map_err(|e| io(&manifest_path, format!("not a split-all manifest: {e}")))?;
            if there != *manifest {
                return Err(StoreError::Refused(format!(
                    "{} holds the split of other inputs; it differs in (there vs here):\n  {}\n\
                     Use another --out folder, or repeat that run's inputs to continue it.",
                    dir.display(),
                    there.differences(manifest, 5).join("\n  ")
                )));
            }
        } else {
            for name in ["floes", "pieces.geojson", "floes.csv", "summary.json"] {
                if dir.join(name).exists() {
                    return Err(StoreError::Refused(format!(
                        "{} has {name} but no {MANIFEST}, so what it holds is unknown; use another --out folder",
                        dir.display()
                    )));
                }
            }
            let mut text =
                serde_json::to_string_pretty(manifest).map_err(|e| io(&manifest_path, e))?;
            text.push('\n');
            write_atomic(&manifest_path, text.as_bytes()).map_err(|e| io(&manifest_path, e))?;
        }
        let floes = dir.join("floes");
        std::fs::create_dir_all(&floes).map_err(|e| io(&floes, e))?;
        let store = StateDir {
            path: dir.to_path_buf(),
            floes,
            _lock: lock,
        };
        let recorded = store.read_records(manifest)?;
        Ok((store, recorded))
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Records a finished floe, atomically.
    pub fn record(&self, record: &FloeRecord) -> Result<(), StoreError> {
        let path = self.floes.join(format!("{:06}.json", record.index));
        let mut text = serde_json::to_string(record).map_err(|e| io(&path, e))?;
        text.push('\n');
        write_atomic(&path, text.as_bytes()).map_err(|e| io(&path, e))
    }

    /// The records in `floes/`, each checked against the manifest; `.tmp` leftovers of a
    /// killed write are removed.
    fn read_records(&self, manifest: &Manifest) -> Result<BTreeMap<usize, FloeRecord>, StoreError> {
        let mut records = BTreeMap::new();
        let entries = std::fs::read_dir(&self.floes).map_err(|e| io(&self.floes, e))?;
        for entry in entries {
            let entry = entry.map_err(|e| io(&self.floes, e))?;
            let path = entry.path();
            let name = entry.file_name().to_string_lossy().to_string();
            if name.ends_with(".tmp") {
                std::fs::remove_file(&path).map_err(|e| io(&path, e))?;
                continue;
            }
            let corrupt = |m: String| {
                StoreError::Refused(format!(
                    "{}: {m}; remove it to recompute that floe",
                    path.display()
                ))
            };
            let bytes = std::fs::read(&path).map_err(|e| io(&path, e))?;
            let record: FloeRecord = serde_json::from_slice(&bytes)
                .map_err(|e| corrupt(format!("not a floe record: {e}")))?;
            let expected = format!("{:06}.json", record.index);
            match manifest.floes.get(record.index) {
                Some(f) if f.id == record.id && name == expected => {}
                _ => {
                    return Err(corrupt(format!(
                        "floe {} (feature {}) is not that feature of this state",
                        record.id, record.index
                    )));
                }
            }
            records.insert(record.index, record);
        }
        Ok(records)
    }

    /// Writes `pieces.geojson` and `floes.csv` from `records` (by feature index), then
    /// `summary.json` with `summary`.
    pub fn write_outputs(
        &self,
        records: &BTreeMap<usize, FloeRecord>,
        summary: &Value,
    ) -> Result<(), StoreError> {
        let features: Vec<&Value> = records.values().flat_map(|r| &r.features).collect();
        let pieces = serde_json::json!({"type": "FeatureCollection", "features": features});
        let path = self.path.join("pieces.geojson");
        let mut text = serde_json::to_string(&pieces).map_err(|e| io(&path, e))?;
        text.push('\n');
        write_atomic(&path, text.as_bytes()).map_err(|e| io(&path, e))?;
        let path = self.path.join("floes.csv");
        write_atomic(&path, floes_csv(records).as_bytes()).map_err(|e| io(&path, e))?;
        let path = self.path.join("summary.json");
        let mut text = serde_json::to_string_pretty(summary).map_err(|e| io(&path, e))?;
        text.push('\n');
        write_atomic(&path, text.as_bytes()).map_err(|e| io(&path, e))
    }
}

/// `floes.csv`: one row per floe, numbers in their shortest round-trip form, empty when
/// absent.
pub fn floes_csv(records: &BTreeMap<usize, FloeRecord>) -> String {
    let mut out = String::from(
        "id,outcome,factor,held,broken,pieces,crack_length,crack_orientation_deg,seconds\n",
    );
    let opt = |x: Option<f64>| x.map(|x| format!("{x}")).unwrap_or_default();
    for r in records.values() {
        let id = match &r.id {
            Value::String(s) if s.contains([',', '"', '\n']) => {
                format!("\"{}\"", s.replace('"', "\"\""))
            }
            Value::String(s) => s.clone(),
            other => other.to_string(),
        };
        out.push_str(&format!(
            "{id},{},{},{},{},{},{},{},{}\n",
            r.outcome.word(),
            opt(r.factor),
            opt(r.held),
            opt(r.broken),
            r.pieces,
            r.crack_length,
            opt(r.crack_orientation_deg),
            r.seconds
        ));
    }
    out
}

/// The counts of each outcome among `records`.
pub fn outcome_counts(records: &BTreeMap<usize, FloeRecord>) -> [(Outcome, usize); 3] {
    let count = |o: Outcome| records.values().filter(|r| r.outcome == o).count();
    [
        (Outcome::Holds, count(Outcome::Holds)),
        (Outcome::Splits, count(Outcome::Splits)),
        (Outcome::Crushed, count(Outcome::Crushed)),
    ]
}
