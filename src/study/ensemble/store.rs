//! The results folder of an ensemble, and how nothing in it is ever lost or mixed.
//!
//! ```text
//! DIR/ensemble.json        what the folder holds: software version, seed, samples, variant,
//!                          shard and the resolved base configuration (written first)
//! DIR/config.toml          the same base configuration as TOML
//! DIR/floes/000017.json    one record per finished floe (FloeResult)
//! DIR/results.csv          rebuilt from the records: one row per floe, by sample
//! DIR/segments.csv         rebuilt from the records: one row per thin-ice segment
//! DIR/.lock                held (flock) while a process writes into DIR
//! ```
//!
//! A floe's record is written once the floe is finished, to a temporary name in `floes/`
//! and then renamed to `<sample>.json`. A rename within one folder is atomic, so at every
//! instant the record is either absent or complete: a process killed at any point (even
//! during the write) leaves at most a `.tmp` file, which the next run deletes, and the floe
//! is simply computed again. Each sample has exactly one file name, so a record can never be
//! duplicated, and the tables are always rebuilt from the records, sorted by sample.
//! The lock is an advisory `flock`, which the kernel releases when the process dies, so a
//! killed run never leaves a stale lock behind.

use super::results::{FloeResult, results_csv, segments_csv};
use super::{Ensemble, EnsembleError, Shard, Variant};
use crate::io::config::Config;
use crate::io::output::{LockError, write_atomic};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};

/// The contents of `ensemble.json`: everything that decides the numbers in the folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Always `floecrack`.
    pub software: String,
    /// The floecrack version that computed the floes.
    pub version: String,
    /// S: floe i uses `thickness.seed = seed`, `thickness.sample = i`.
    pub seed: u64,
    /// N: the ensemble's samples are 0, 1, ..., N − 1.
    pub samples: u64,
    /// The extra experiment on every floe, if any.
    pub variant: Option<Variant>,
    /// The share of the samples in this folder (`null`: all of them).
    pub shard: Option<Shard>,
    /// The resolved base configuration (`thickness.sample` is replaced per floe).
    pub config: Config,
}

impl Manifest {
    /// The manifest of an ensemble run by this build of floecrack.
    pub fn of(ensemble: &Ensemble) -> Manifest {
        Manifest {
            software: "floecrack".to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            seed: ensemble.seed,
            samples: ensemble.samples,
            variant: ensemble.variant,
            shard: ensemble.shard,
            config: ensemble.config.clone(),
        }
    }

    /// The ensemble the manifest describes.
    pub fn ensemble(&self) -> Ensemble {
        Ensemble {
            config: self.config.clone(),
            seed: self.seed,
            samples: self.samples,
            variant: self.variant,
            shard: self.shard,
        }
    }

    /// Reads `DIR/ensemble.json`.
    pub fn read(dir: &Path) -> Result<Manifest, EnsembleError> {
        let path = dir.join("ensemble.json");
        let text = std::fs::read_to_string(&path).map_err(|e| EnsembleError::Corrupt {
            path: path.clone(),
            message: format!(
                "cannot read it ({e}); is {} an ensemble folder?",
                dir.display()
            ),
        })?;
        serde_json::from_str(&text).map_err(|e| EnsembleError::Corrupt {
            path,
            message: format!("not a floecrack ensemble manifest: {e}"),
        })
    }

    fn write(&self, dir: &Path) -> Result<(), EnsembleError> {
        let path = dir.join("ensemble.json");
        let mut text =
            serde_json::to_string_pretty(self).map_err(|e| EnsembleError::io(&path, e))?;
        text.push('\n');
        write_atomic(&path, text.as_bytes()).map_err(|e| EnsembleError::io(&path, e))?;
        let toml_path = dir.join("config.toml");
        let toml = format!(
            "# The resolved base configuration of a floecrack {} ensemble: floe i of it uses\n\
             # thickness.seed = {} and thickness.sample = i. To continue or repeat it:\n\
             # floecrack ensemble config.toml --samples {} --seed {}{}\n\n{}",
            self.version,
            self.seed,
            self.samples,
            self.seed,
            self.variant
                .map(|v| format!(" --variant {v}"))
                .unwrap_or_default(),
            self.config.to_toml()
        );
        write_atomic(&toml_path, toml.as_bytes()).map_err(|e| EnsembleError::io(&toml_path, e))
    }

    /// The differences from `other`, as `key: here vs there` lines (at most `limit`).
    pub fn differences(&self, other: &Manifest, limit: usize) -> Vec<String> {
        let (Ok(a), Ok(b)) = (serde_json::to_value(self), serde_json::to_value(other)) else {
            return vec!["the manifests cannot be compared".to_string()];
        };
        let mut out = Vec::new();
        diff_values("", &a, &b, &mut out);
        out.truncate(limit);
        out
    }
}

/// Collects `key: a vs b` for every leaf where two JSON values differ.
fn diff_values(key: &str, a: &serde_json::Value, b: &serde_json::Value, out: &mut Vec<String>) {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                let sub = if key.is_empty() {
                    k.clone()
                } else {
                    format!("{key}.{k}")
                };
                let null = Value::Null;
                diff_values(
                    &sub,
                    x.get(k).unwrap_or(&null),
                    y.get(k).unwrap_or(&null),
                    out,
                );
            }
        }
        _ if a != b => out.push(format!("{key} = {a} vs {b}")),
        _ => {}
    }
}

/// An ensemble results folder opened for writing (its lock held).
pub struct EnsembleDir {
    path: PathBuf,
    floes: PathBuf,
    /// Held for as long as the folder is open; the kernel releases it with the process.
    _lock: File,
}

impl EnsembleDir {
    /// Opens (or creates) `dir` for the ensemble `manifest` describes and reads the floes
    /// already recorded there. A folder of the same ensemble with fewer samples grows to
    /// `manifest`'s count (its manifest is rewritten; the floes recorded are kept). Refuses a
    /// folder of another ensemble (another configuration, seed, a lower sample count,
    /// variant, shard or floecrack version), a folder with results but no
    /// manifest, records that do not belong to the ensemble, and a folder another process is
    /// writing into.
    pub fn open(
        dir: &Path,
        manifest: &Manifest,
    ) -> Result<(EnsembleDir, BTreeMap<u64, FloeResult>), EnsembleError> {
        crate::io::output::prepare_dir(dir).map_err(|e| EnsembleError::Argument(e.to_string()))?;
        let lock = crate::io::output::lock_folder(dir).map_err(|e| match e {
            LockError::InUse => EnsembleError::Locked(dir.to_path_buf()),
            LockError::Lock(path, e) => EnsembleError::io(&path, e),
            LockError::Create(e) => EnsembleError::Argument(format!(
                "cannot write into the output folder {}: {e}",
                dir.display()
            )),
        })?;
        let floes = dir.join("floes");
        if dir.join("ensemble.json").exists() {
            let existing = Manifest::read(dir)?;
            // More samples of the same ensemble: floe i depends on (seed, i) alone, so the
            // floes recorded stay members and only the new ones are computed.
            let grows = existing.samples < manifest.samples
                && Manifest {
                    samples: manifest.samples,
                    ..existing.clone()
                } == *manifest;
            if grows {
                manifest.write(dir)?;
            } else if existing != *manifest {
                let lines = manifest_mismatch(&existing, manifest);
                return Err(EnsembleError::Mismatch(format!(
                    "{} holds another ensemble; it differs in (there vs here):\n  {}\n\
                     Use another --out folder, or repeat that ensemble's arguments to continue it \
                     (its configuration is {}).",
                    dir.display(),
                    lines.join("\n  "),
                    dir.join("config.toml").display()
                )));
            }
            // A published copy (docs/paper-study keeps the tables, not the records): there is
            // nothing to continue, and recomputing every floe into it would overwrite the
            // tables it was kept for.
            if !floes.exists() && dir.join("results.csv").exists() {
                return Err(EnsembleError::Mismatch(format!(
                    "{} holds results.csv but no floes/ folder of per-floe records (a copy of \
                     an ensemble's tables), so it cannot be continued; use another --out folder \
                     to repeat the ensemble",
                    dir.display()
                )));
            }
        } else {
            for name in ["floes", "results.csv", "segments.csv"] {
                if dir.join(name).exists() {
                    return Err(EnsembleError::Mismatch(format!(
                        "{} has {name} but no ensemble.json, so what it holds is unknown; use another --out folder",
                        dir.display()
                    )));
                }
            }
            manifest.write(dir)?;
        }
        std::fs::create_dir_all(&floes).map_err(|e| EnsembleError::io(&floes, e))?;
        let store = EnsembleDir {
            path: dir.to_path_buf(),
            floes,
            _lock: lock,
        };
        let recorded = read_records(&store.floes, &manifest.ensemble(), true)?;
        Ok((store, recorded))
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Records a finished floe (atomically: see the module documentation).
    pub fn record(&self, result: &FloeResult) -> Result<(), EnsembleError> {
        let path = record_path(&self.floes, result.sample);
        let mut text =
            serde_json::to_string_pretty(result).map_err(|e| EnsembleError::io(&path, e))?;
        text.push('\n');
        write_atomic(&path, text.as_bytes()).map_err(|e| EnsembleError::io(&path, e))
    }

    /// Rebuilds `results.csv` and `segments.csv` from `results` (keyed, so sorted, by sample).
    pub fn write_tables(
        &self,
        results: &BTreeMap<u64, FloeResult>,
        variant: Option<Variant>,
    ) -> Result<(), EnsembleError> {
        let with_most_vertical = variant == Some(Variant::MostVertical);
        for (name, text) in [
            (
                "results.csv",
                results_csv(results.values(), with_most_vertical),
            ),
            ("segments.csv", segments_csv(results.values())),
        ] {
            let path = self.path.join(name);
            write_atomic(&path, text.as_bytes()).map_err(|e| EnsembleError::io(&path, e))?;
        }
        Ok(())
    }
}

fn manifest_mismatch(there: &Manifest, here: &Manifest) -> Vec<String> {
    let mut lines = there.differences(here, 8);
    if lines.is_empty() {
        lines.push("the manifests differ".to_string());
    }
    lines
}

/// `floes/<sample>.json`, zero-padded so that a listing is in sample order.
fn record_path(floes: &Path, sample: u64) -> PathBuf {
    floes.join(format!("{sample:06}.json"))
}

/// Reads every record in `floes`, checking that each belongs to `ensemble` (its sample is a
/// member and the file name matches). With `clean`, leftover `.tmp` files of an interrupted
/// write are deleted (only the process holding the lock may do that).
fn read_records(
    floes: &Path,
    ensemble: &Ensemble,
    clean: bool,
) -> Result<BTreeMap<u64, FloeResult>, EnsembleError> {
    let mut records = BTreeMap::new();
    if !floes.is_dir() {
        let dir = floes.parent().unwrap_or(floes);
        return Err(EnsembleError::Corrupt {
            path: floes.to_path_buf(),
            message: if floes.exists() {
                format!("is not a folder; is {} an ensemble folder?", dir.display())
            } else {
                format!("is missing; is {} an ensemble folder?", dir.display())
            },
        });
    }
    let entries = std::fs::read_dir(floes).map_err(|e| EnsembleError::io(floes, e))?;
    for entry in entries {
        let entry = entry.map_err(|e| EnsembleError::io(floes, e))?;
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().to_string();
        if name.ends_with(".tmp") {
            if clean {
                std::fs::remove_file(&path).map_err(|e| EnsembleError::io(&path, e))?;
            }
            continue;
        }
        let corrupt = |message: String| EnsembleError::Corrupt {
            path: path.clone(),
            message,
        };
        let Some(stem) = name.strip_suffix(".json") else {
            return Err(corrupt(
                "not a floe record (floes/ holds only <sample>.json files); remove it".to_string(),
            ));
        };
        let bytes = std::fs::read(&path).map_err(|e| EnsembleError::io(&path, e))?;
        let record: FloeResult = serde_json::from_slice(&bytes).map_err(|e| {
            corrupt(format!(
                "not a floe record: {e}; remove it to recompute that floe"
            ))
        })?;
        if let Some(problem) = record.implausible() {
            return Err(corrupt(format!(
                "not a record floecrack writes: {problem}; remove it to recompute that floe"
            )));
        }
        if stem.parse::<u64>().ok() != Some(record.sample) {
            return Err(corrupt(format!(
                "holds sample {}, which does not match its file name",
                record.sample
            )));
        }
        if record.sample >= ensemble.samples
            || ensemble.shard.is_some_and(|s| !s.contains(record.sample))
        {
            return Err(corrupt(format!(
                "sample {} is not a member of this ensemble ({} samples{})",
                record.sample,
                ensemble.samples,
                ensemble
                    .shard
                    .map(|s| format!(", shard {s}"))
                    .unwrap_or_default()
            )));
        }
        records.insert(record.sample, record);
    }
    Ok(records)
}

/// What [`merge`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct MergeOutcome {
    /// N, all of them present once.
    pub samples: u64,
    /// How many floes broke.
    pub fractured: usize,
    /// The ensemble merged.
    pub manifest: Manifest,
}

/// Combines result folders of one ensemble (typically its shards) into `out`, which then
/// holds exactly what one unsharded run would have written (each floe's `seconds` is the time
/// measured in the run that computed it). Refuses folders of different ensembles, a sample
/// recorded in two folders, and samples missing from all of them.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<MergeOutcome, EnsembleError> {
    if inputs.is_empty() {
        return Err(EnsembleError::Argument(
            "merge needs at least one input folder".to_string(),
        ));
    }
    let out_canonical = out.canonicalize().ok();
    let mut first: Option<(PathBuf, Manifest)> = None;
    let mut all: BTreeMap<u64, (FloeResult, &Path)> = BTreeMap::new();
    for dir in inputs {
        if out_canonical.is_some() && dir.canonicalize().ok() == out_canonical {
            return Err(EnsembleError::Argument(format!(
                "the output folder {} is also an input; merge into a new folder",
                dir.display()
            )));
        }
        let manifest = Manifest::read(dir)?;
        let unsharded = Manifest {
            shard: None,
            ..manifest.clone()
        };
        match &first {
            None => first = Some((dir.clone(), unsharded)),
            Some((first_dir, m)) => {
                if *m != unsharded {
                    return Err(EnsembleError::Mismatch(format!(
                        "{} and {} hold different ensembles; they differ in ({} vs {}):\n  {}",
                        first_dir.display(),
                        dir.display(),
                        first_dir.display(),
                        dir.display(),
                        manifest_mismatch(m, &unsharded).join("\n  ")
                    )));
                }
            }
        }
        let records = read_records(&dir.join("floes"), &manifest.ensemble(), false)?;
        for (sample, record) in records {
            if let Some((_, other)) = all.get(&sample) {
                return Err(EnsembleError::Mismatch(format!(
                    "sample {sample} is recorded both in {} and in {}; merge each shard once",
                    other.display(),
                    dir.display()
                )));
            }
            all.insert(sample, (record, dir.as_path()));
        }
    }
    let Some((_, manifest)) = first else {
        return Err(EnsembleError::Argument("no input folders".to_string()));
    };
    let missing: Vec<u64> = (0..manifest.samples)
        .filter(|i| !all.contains_key(i))
        .collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(u64::to_string).collect();
        return Err(EnsembleError::Mismatch(format!(
            "{} of the {} samples are in none of the folders (samples {}{}): a shard is missing or \
             unfinished; run it again (it continues where it stopped) and merge then",
            missing.len(),
            manifest.samples,
            shown.join(", "),
            if missing.len() > shown.len() {
                ", ..."
            } else {
                ""
            }
        )));
    }
    let (store, existing) = EnsembleDir::open(out, &manifest)?;
    for (sample, record) in &existing {
        if all.get(sample).map(|(r, _)| r) != Some(record) {
            return Err(EnsembleError::Mismatch(format!(
                "{} already holds a different record of sample {sample}; merge into a new folder",
                out.display()
            )));
        }
    }
    let results: BTreeMap<u64, FloeResult> = all.into_iter().map(|(k, (r, _))| (k, r)).collect();
    for record in results.values() {
        if !existing.contains_key(&record.sample) {
            store.record(record)?;
        }
    }
    store.write_tables(&results, manifest.variant)?;
    Ok(MergeOutcome {
        samples: manifest.samples,
        fractured: results.values().filter(|r| r.fractured).count(),
        manifest,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::ensemble::ensemble_config;

    #[test]
    fn differences_name_the_keys() {
        let c = ensemble_config(None, &[]).unwrap();
        let a = Manifest::of(&Ensemble::new(c.clone(), 1, 10, None, None).unwrap());
        let mut c2 = c;
        c2.mesh.nx = 40;
        let b = Manifest::of(&Ensemble::new(c2, 2, 10, None, None).unwrap());
        let d = a.differences(&b, 10);
        assert!(d.iter().any(|l| l == "config.mesh.nx = 200 vs 40"), "{d:?}");
        assert!(d.iter().any(|l| l == "seed = 1 vs 2"), "{d:?}");
        assert!(
            d.iter().any(|l| l.starts_with("config.thickness.seed")),
            "{d:?}"
        );
        assert!(a.differences(&a, 10).is_empty());
    }

    #[test]
    fn manifest_round_trips_through_json() {
        let c = ensemble_config(None, &["thickness.mollifier_spread=0.1".into()]).unwrap();
        let shard = Some(Shard { index: 2, count: 3 });
        let m = Manifest::of(&Ensemble::new(c, 9, 30, Some(Variant::MostVertical), shard).unwrap());
        let text = serde_json::to_string_pretty(&m).unwrap();
        let back: Manifest = serde_json::from_str(&text).unwrap();
        assert_eq!(back, m);
    }
}
