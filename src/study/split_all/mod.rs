//! `floecrack split-all`: a whole DEM state in one call. A FeatureCollection of floes (each
//! with an `id` and a `thickness`) and one table of contact rows `floe_id, other_id, Fx, Fy,
//! px, py, torque, overlap` ([`DemState`]) become one split per floe, each set up exactly as
//! `floecrack split` sets up that floe alone ([`super::split::split_config`]), validated all
//! together before any floe runs ([`DemState::prepare`]), computed in parallel, each floe on
//! one thread ([`compute`]), into a resumable folder ([`store`]).

pub mod store;

use crate::io::config::{Config, ConfigError, ConfigSource, Contact, ContactRecord};
use crate::post::fragments::{self, Fragments};
use crate::protocols::RunReport;
use crate::study::experiment::Floe;
use crate::study::split::{SplitFloe, SplitOptions, split_config};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

/// The columns of a DEM state's contact table.
pub const CONTACT_COLUMNS: [&str; 8] = [
    "floe_id", "other_id", "Fx", "Fy", "px", "py", "torque", "overlap",
];

/// One floe of a DEM state: its split floe (outline, `id`, `thickness`), the id as the
/// contact table names it ([`id_key`]) and its contacts.
#[derive(Debug, Clone)]
pub struct StateFloe {
    pub floe: SplitFloe,
    pub key: String,
    pub contacts: Vec<Contact>,
}

/// A DEM state: floes in the order of their FeatureCollection, each with its contacts.
#[derive(Debug, Clone)]
pub struct DemState {
    pub floes: Vec<StateFloe>,
}

/// A floe ready to run: its index in the state, id, and the split's configuration (`None`
/// for a floe without contacts, which holds without a solve).
#[derive(Debug, Clone)]
pub struct PreparedFloe {
    pub index: usize,
    pub id: Value,
    pub config: Option<Config>,
}

/// How a floe ends, as a DEM acts on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// One piece, no step broke (up to the largest load factor asked).
    Holds,
    /// Two pieces or more.
    Splits,
    /// A step broke (the fracture test fired) but the settled state is one piece: damage at a
    /// contact that separates nothing.
    Crushed,
}

impl Outcome {
    /// The word in `floes.csv`.
    pub fn word(self) -> &'static str {
        match self {
            Outcome::Holds => "holds",
            Outcome::Splits => "splits",
            Outcome::Crushed => "crushed",
        }
    }
}

/// The verdict on one floe from its run: the outcome, the critical load factor and its
/// bracket.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    pub outcome: Outcome,
    /// The first load factor at which the floe broke.
    pub factor: Option<f64>,
    /// The highest load factor among the steps that held.
    pub held: Option<f64>,
    /// The lowest load factor among the steps that broke.
    pub broken: Option<f64>,
}

/// The verdict of a run that ended in `pieces` pieces: the library's outcome of a free floe
/// under forces ([`crate::protocols::report::FloeOutcome`]) and its bracket when the run
/// has them; else `splits` with two pieces or more, `crushed` when a step broke but the floe
/// is one piece, `holds` otherwise, with the bracket from the steps.
pub fn verdict(report: &RunReport, pieces: usize) -> Verdict {
    use crate::protocols::report::Verdict as Library;
    let loads = |fractured: bool| {
        report
            .steps
            .iter()
            .filter(move |s| s.fractured == fractured)
            .filter_map(|s| s.load)
    };
    let (held, broken) = match &report.bracket {
        Some(b) => (b.held, Some(b.broken)),
        None => (loads(false).reduce(f64::max), loads(true).reduce(f64::min)),
    };
    let outcome = match report.outcome.as_ref().map(|o| o.verdict) {
        Some(Library::Splits) => Outcome::Splits,
        Some(Library::Crushed) => Outcome::Crushed,
        Some(Library::Holds) => Outcome::Holds,
        None if pieces >= 2 => Outcome::Splits,
        None if broken.is_some() || report.critical_load_factor.is_some() => Outcome::Crushed,
        None => Outcome::Holds,
    };
    Verdict {
        outcome,
        factor: report.critical_load_factor,
        held,
        broken,
    }
}

/// What is recorded of one finished floe (`floes/<index>.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloeRecord {
    /// The floe's position in the FeatureCollection, from 0.
    pub index: usize,
    pub id: Value,
    pub outcome: Outcome,
    pub factor: Option<f64>,
    pub held: Option<f64>,
    pub broken: Option<f64>,
    /// The number of pieces (1 for a floe that holds).
    pub pieces: usize,
    /// The total length of its cracks, m.
    pub crack_length: f64,
    /// The orientation of its longest crack, degrees (`None` without cracks).
    pub crack_orientation_deg: Option<f64>,
    /// Load steps solved (0 for a floe without contacts).
    pub steps: usize,
    pub seconds: f64,
    pub warnings: Vec<String>,
    /// The pieces and cracks as GeoJSON Features, each with `parent` (none for a floe
    /// without contacts, which was not solved).
    pub features: Vec<Value>,
}

impl FloeRecord {
    /// The record of a floe without contacts: it holds, unsolved.
    pub fn unloaded(index: usize, id: Value) -> FloeRecord {
        FloeRecord {
            index,
            id,
            outcome: Outcome::Holds,
            factor: None,
            held: None,
            broken: None,
            pieces: 1,
            crack_length: 0.0,
            crack_orientation_deg: None,
            steps: 0,
            seconds: 0.0,
            warnings: Vec::new(),
            features: Vec::new(),
        }
    }

    /// The record of a solved floe from its run and pieces.
    pub fn of_run(
        index: usize,
        id: Value,
        report: &RunReport,
        pieces: &Fragments,
        seconds: f64,
    ) -> FloeRecord {
        let v = verdict(report, pieces.pieces.len());
        let longest = pieces
            .cracks
            .iter()
            .max_by(|a, b| a.length.total_cmp(&b.length));
        let mut features = match fragments::geojson(pieces, Some(&id)).get_mut("features") {
            Some(Value::Array(f)) => std::mem::take(f),
            _ => Vec::new(),
        };
        // In one collection of many floes a crack needs its floe too.
        for f in &mut features {
            if let Some(p) = f.get_mut("properties").and_then(Value::as_object_mut) {
                p.entry("parent").or_insert_with(|| id.clone());
            }
        }
        FloeRecord {
            index,
            id,
            outcome: v.outcome,
            factor: v.factor,
            held: v.held,
            broken: v.broken,
            pieces: pieces.pieces.len(),
            crack_length: pieces.cracks.iter().fold(0.0, |sum, c| sum + c.length),
            crack_orientation_deg: longest.map(|c| c.orientation_deg),
            steps: report.steps.len(),
            seconds,
            warnings: report.warnings.clone(),
            features,
        }
    }
}

/// The key by which the contact table names a floe: a number in its shortest form (`3`,
/// `3.5`), a string as it is.
pub fn id_key(id: &Value) -> Option<String> {
    match id {
        Value::String(s) if !s.trim().is_empty() => Some(number_key(s.trim())),
        Value::Number(n) => n.as_f64().map(|x| format!("{x}")),
        _ => None,
    }
}

fn number_key(s: &str) -> String {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() => format!("{x}"),
        _ => s.to_string(),
    }
}

impl DemState {
    /// The floes of a GeoJSON FeatureCollection (`name`, the file's, is named in errors) and
    /// the contact table `contacts_text` (file `contacts_name`). Refused, naming the feature
    /// or the line: a feature that is no polygon, a missing or duplicate `id`, a bad
    /// `thickness`; a contact row with other than 8 columns, a value that is not a finite
    /// number, a floe id that is no floe of the collection.
    pub fn parse(
        floes: &Value,
        name: &str,
        contacts_text: &str,
        contacts_name: &str,
    ) -> Result<DemState, ConfigError> {
        let general = |m: String| ConfigError::general(format!("{name}: {m}"));
        if floes.get("type").and_then(Value::as_str) != Some("FeatureCollection") {
            return Err(general(
                "expected a GeoJSON FeatureCollection of floes".to_string(),
            ));
        }
        let features = floes
            .get("features")
            .and_then(Value::as_array)
            .ok_or_else(|| general("the FeatureCollection has no \"features\" array".into()))?;
        if features.is_empty() {
            return Err(general("the FeatureCollection has no floes".to_string()));
        }
        let mut state = DemState {
            floes: Vec::with_capacity(features.len()),
        };
        let mut by_key = std::collections::HashMap::new();
        for (k, feature) in features.iter().enumerate() {
            let floe = SplitFloe::from_geojson(feature, &format!("{name}, feature {k}"))?;
            let key = match floe.id.as_ref().filter(|id| !id.is_null()) {
                None => {
                    return Err(general(format!(
                        "feature {k} has no `id` (each floe needs one: the contact rows name it)"
                    )));
                }
                Some(id) => id_key(id).ok_or_else(|| {
                    general(format!(
                        "feature {k}: its `id` must be a string or a number, got {id}"
                    ))
                })?,
            };
            if let Some(first) = by_key.insert(key.clone(), k) {
                return Err(general(format!(
                    "features {first} and {k} have the same id `{key}`"
                )));
            }
            state.floes.push(StateFloe {
                floe,
                key,
                contacts: Vec::new(),
            });
        }
        let rows = state.read_contacts(&by_key, name, contacts_text, contacts_name)?;
        if rows == 0 {
            return Err(ConfigError {
                key: None,
                location: Some(contacts_name.to_string()),
                message: "has no contact rows".to_string(),
            });
        }
        Ok(state)
    }

    /// Adds the contact rows of `contacts_text` (file `contacts_name`) to the floes their
    /// `floe_id` names (`by_key`: a floe's id key to its index); returns how many rows.
    fn read_contacts(
        &mut self,
        by_key: &std::collections::HashMap<String, usize>,
        name: &str,
        contacts_text: &str,
        contacts_name: &str,
    ) -> Result<usize, ConfigError> {
        let fail = |line: usize, m: String| ConfigError {
            key: None,
            location: Some(contacts_name.to_string()),
            message: format!("line {line}: {m}"),
        };
        let mut first = true;
        let mut rows = 0;
        for (i, line) in contacts_text.lines().enumerate() {
            let line_no = i + 1;
            let trimmed = line.trim();
            if trimmed.is_empty() || trimmed.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = trimmed.split(',').map(str::trim).collect();
            // A header is a first line of words only; a typo in a row of numbers is an error.
            if std::mem::take(&mut first) && fields.iter().all(|f| f.parse::<f64>().is_err()) {
                continue;
            }
            if fields.len() != CONTACT_COLUMNS.len() {
                return Err(fail(
                    line_no,
                    format!(
                        "{} columns, expected 8 ({})",
                        fields.len(),
                        CONTACT_COLUMNS.join(", ")
                    ),
                ));
            }
            let key = number_key(fields[0].trim_matches('"'));
            let Some(&k) = by_key.get(&key) else {
                return Err(fail(
                    line_no,
                    format!("floe_id `{}` is not the id of a floe of {name}", fields[0]),
                ));
            };
            let mut v = [0.0; 7];
            for (c, field) in fields[1..].iter().enumerate() {
                match field.parse::<f64>() {
                    Ok(x) if x.is_finite() => v[c] = x,
                    _ => {
                        return Err(fail(
                            line_no,
                            format!(
                                "column {} ({}): `{field}` is not a finite number",
                                c + 2,
                                CONTACT_COLUMNS[c + 1]
                            ),
                        ));
                    }
                }
            }
            rows += 1;
            self.floes[k].contacts.push((
                [v[3], v[4]],
                [v[1], v[2]],
                ContactRecord {
                    file: contacts_name.to_string(),
                    line: line_no,
                    other_id: v[0],
                    torque: v[5],
                    overlap: v[6],
                },
            ));
        }
        Ok(rows)
    }

    /// Every floe's split configuration ([`split_config`]: the split's preset, then `user`),
    /// resolved and validated before any floe runs; an error names the floe (its id and
    /// feature index) and, for a contact, the file and line of its row.
    pub fn prepare(
        &self,
        options: &SplitOptions,
        user: &ConfigSource,
    ) -> Result<Vec<PreparedFloe>, ConfigError> {
        self.floes
            .iter()
            .enumerate()
            .map(|(index, f)| {
                let id = f.floe.id.clone().unwrap_or(Value::Null);
                let config = if f.contacts.is_empty() {
                    None
                } else {
                    let config =
                        split_config(&f.floe, &f.contacts, options, user).map_err(|mut e| {
                            e.message =
                                format!("{} (floe `{}`, feature {index})", e.message, f.key);
                            e
                        })?;
                    Some(config)
                };
                Ok(PreparedFloe { index, id, config })
            })
            .collect()
    }
}

/// Solves one prepared floe (single-threaded) into its record.
pub fn solve(floe: &PreparedFloe) -> Result<FloeRecord, String> {
    let Some(config) = &floe.config else {
        return Ok(FloeRecord::unloaded(floe.index, floe.id.clone()));
    };
    let started = Instant::now();
    let mut solver = Floe::new(config).map_err(|e| format!("setting up the floe: {e}"))?;
    let report = solver
        .run(|_, _| {})
        .map_err(|e| format!("numerical failure: {e}"))?;
    let pieces = solver.fragments();
    Ok(FloeRecord::of_run(
        floe.index,
        floe.id.clone(),
        &report,
        &pieces,
        started.elapsed().as_secs_f64(),
    ))
}

/// Solves `floes`, `jobs` at a time (a rayon pool, each floe on one thread), the largest
/// meshes first so that the pool ends together; `on_finished` sees every floe as it ends
/// (its record, or the failure's message), from the worker that solved it, and returns
/// whether to go on (no new floe starts after a `false`).
pub fn compute(
    floes: &[&PreparedFloe],
    jobs: usize,
    on_finished: &(dyn Fn(&PreparedFloe, Result<FloeRecord, String>) -> bool + Sync),
) -> Result<(), String> {
    let mut order: Vec<&PreparedFloe> = floes.to_vec();
    let size = |f: &PreparedFloe| {
        f.config
            .as_ref()
            .and_then(crate::study::resources::estimated_nodes)
            .unwrap_or(0)
    };
    order.sort_by_key(|f| (std::cmp::Reverse(size(f)), f.index));
    let workers = jobs.max(1).min(order.len().max(1));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(workers)
        .thread_name(|i| format!("floecrack-floe-{i}"))
        .build()
        .map_err(|e| format!("cannot start {workers} threads: {e}"))?;
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    pool.scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|_| {
                loop {
                    if stop.load(Ordering::Relaxed) {
                        break;
                    }
                    let Some(floe) = order.get(next.fetch_add(1, Ordering::Relaxed)) else {
                        break;
                    };
                    if !on_finished(floe, solve(floe)) {
                        stop.store(true, Ordering::Relaxed);
                    }
                }
            });
        }
    });
    Ok(())
}

/// What [`run_folder`] reports as it goes.
pub enum Progress<'a> {
    /// The folder is open: `recorded` of `floes` floes were already done, `to_run` remain.
    Started {
        floes: usize,
        recorded: usize,
        to_run: usize,
        jobs: usize,
    },
    /// A floe finished and was recorded (`done` of `floes` are now).
    Finished {
        record: &'a FloeRecord,
        done: usize,
        floes: usize,
    },
    /// A floe failed numerically; it is not recorded, and a later run retries it.
    Failed {
        floe: &'a PreparedFloe,
        message: &'a str,
    },
}

/// What [`run_folder`] did.
#[derive(Debug, Clone)]
pub struct FolderOutcome {
    /// Every floe recorded, by feature index.
    pub records: std::collections::BTreeMap<usize, FloeRecord>,
    /// Floes computed by this run.
    pub computed: usize,
    /// The floes that failed: (feature index, message).
    pub failures: Vec<(usize, String)>,
    /// This run's wall time, s.
    pub seconds: f64,
}

/// Why [`run_folder`] stopped.
#[derive(Debug, thiserror::Error)]
pub enum SplitAllError {
    #[error(transparent)]
    Store(#[from] store::StoreError),
    #[error("{0}")]
    Threads(String),
}

/// Runs the floes of `floes` not yet recorded in `dir` (see [`store`]), `jobs` at a time,
/// records each as it finishes and, once every floe is recorded, writes `pieces.geojson`,
/// `floes.csv` and, last, `summary.json` (with `manifest`, to repeat the run).
pub fn run_folder(
    floes: &[PreparedFloe],
    manifest: &store::Manifest,
    dir: &std::path::Path,
    jobs: usize,
    on_progress: &(dyn Fn(Progress) + Sync),
) -> Result<FolderOutcome, SplitAllError> {
    let started = Instant::now();
    let (dir_store, recorded) = store::StateDir::open(dir, manifest)?;
    let to_run: Vec<&PreparedFloe> = floes
        .iter()
        .filter(|f| !recorded.contains_key(&f.index))
        .collect();
    on_progress(Progress::Started {
        floes: floes.len(),
        recorded: recorded.len(),
        to_run: to_run.len(),
        jobs,
    });
    struct Shared {
        records: std::collections::BTreeMap<usize, FloeRecord>,
        computed: usize,
        failures: Vec<(usize, String)>,
        error: Option<store::StoreError>,
    }
    let shared = std::sync::Mutex::new(Shared {
        records: recorded,
        computed: 0,
        failures: Vec::new(),
        error: None,
    });
    compute(&to_run, jobs, &|floe, result| {
        let recorded = result.map(|r| dir_store.record(&r).map(|()| r));
        let Ok(mut s) = shared.lock() else {
            return false;
        };
        match recorded {
            Ok(Ok(record)) => {
                s.computed += 1;
                let index = record.index;
                s.records.insert(index, record);
                let done = s.records.len();
                if let Some(record) = s.records.get(&index) {
                    on_progress(Progress::Finished {
                        record,
                        done,
                        floes: floes.len(),
                    });
                }
                true
            }
            Ok(Err(e)) => {
                s.error.get_or_insert(e);
                false
            }
            Err(message) => {
                on_progress(Progress::Failed {
                    floe,
                    message: &message,
                });
                s.failures.push((floe.index, message));
                true
            }
        }
    })
    .map_err(SplitAllError::Threads)?;
    let s = shared
        .into_inner()
        .map_err(|_| SplitAllError::Threads("a worker thread panicked".to_string()))?;
    if let Some(e) = s.error {
        return Err(e.into());
    }
    let mut failures = s.failures;
    failures.sort_by_key(|f| f.0);
    let seconds = started.elapsed().as_secs_f64();
    if failures.is_empty() {
        let counts = store::outcome_counts(&s.records);
        let summary = serde_json::json!({
            "version": env!("CARGO_PKG_VERSION"),
            "floes": s.records.len(),
            "outcomes": counts.iter().map(|(o, n)| (o.word().to_string(), Value::from(*n)))
                .collect::<serde_json::Map<_, _>>(),
            "pieces": s.records.values().map(|r| r.pieces).sum::<usize>(),
            "computed": s.computed,
            "seconds": seconds,
            "floe_seconds": s.records.values().map(|r| r.seconds).sum::<f64>(),
            "jobs": jobs,
            "width": manifest.width,
            "ramp": manifest.ramp,
            "config": manifest.config,
            "overrides": manifest.overrides,
        });
        dir_store.write_outputs(&s.records, &summary)?;
    }
    Ok(FolderOutcome {
        records: s.records,
        computed: s.computed,
        failures,
        seconds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(id: Value) -> Value {
        serde_json::json!({"type": "Feature", "id": id, "properties": {"thickness": 1.0},
            "geometry": {"type": "Polygon",
                "coordinates": [[[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]]]}})
    }

    fn collection(ids: &[Value]) -> Value {
        serde_json::json!({"type": "FeatureCollection",
            "features": ids.iter().cloned().map(square).collect::<Vec<_>>()})
    }

    #[test]
    fn numbers_and_strings_name_floes_alike() {
        let floes = collection(&[serde_json::json!(3), serde_json::json!("b")]);
        let rows = "floe_id,other_id,Fx,Fy,px,py,torque,overlap\n3.0,1,1,0,0,50,0,0\n\"b\",2,0,1,50,0,0,0\n";
        let state = DemState::parse(&floes, "f", rows, "c").unwrap();
        assert_eq!(state.floes[0].contacts.len(), 1);
        assert_eq!(state.floes[1].contacts[0].2.line, 3);
    }

    #[test]
    fn bad_rows_and_ids_are_named() {
        let floes = collection(&[serde_json::json!(1), serde_json::json!(2)]);
        let e = |rows: &str| {
            DemState::parse(&floes, "f", rows, "c")
                .unwrap_err()
                .to_string()
        };
        assert!(e("9,1,1,0,0,0,0,0\n").contains("line 1: floe_id `9`"));
        assert!(e("1,1,1,0,0,0,0,0\n2,1,NaN,0,0,0,0,0\n").contains("line 2: column 3 (Fx)"));
        assert!(e("1,1,1,0,0,0,0\n").contains("7 columns"));
        let same = collection(&[serde_json::json!(1), serde_json::json!("1")]);
        let e = DemState::parse(&same, "f", "1,1,1,0,0,0,0,0", "c").unwrap_err();
        assert!(e.to_string().contains("features 0 and 1 have the same id"));
        let none = collection(&[serde_json::json!(1), Value::Null]);
        let e = DemState::parse(&none, "f", "1,1,1,0,0,0,0,0", "c").unwrap_err();
        assert!(e.to_string().contains("feature 1 has no `id`"));
    }
}
