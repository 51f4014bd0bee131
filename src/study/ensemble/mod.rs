//! Ensembles of random floes: the paper's critical-stress study (section 3.3, figures 5–7).
//!
//! An [`Ensemble`] is a base configuration, a seed S and a number of samples N. Floe i
//! (0 ≤ i < N) is the base configuration with `thickness.seed = S` and `thickness.sample = i`,
//! so its random network depends on (S, i) alone: how the floes are split between threads,
//! processes or cluster jobs never changes a number. [`run`] computes the floes of one
//! ensemble (or of one [`Shard`] of it) in parallel into a results folder ([`store`]), where
//! every finished floe is recorded atomically and a repeated run skips what is done.
//! [`store::merge`] combines shard folders into the folder one unsharded run would give.

pub mod results;
pub mod store;
pub mod sweep;

use crate::io::config::{
    Config, ConfigError, ConfigSource, FractureTest, SegmentConfig, ThicknessKind,
};
use crate::solver::SolverError;
use crate::study::experiment::{Floe, FloeData, RunReport, SharedSetup};
use results::{FloeResult, MostVerticalResult, SegmentRecord};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};
use store::EnsembleDir;

/// What went wrong with an ensemble, a merge or a sweep.
#[derive(Debug, thiserror::Error)]
pub enum EnsembleError {
    /// An argument is malformed (`--shard`, `--heights`, `--samples`, `--jobs`).
    #[error("{0}")]
    Argument(String),
    /// The configuration is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A results folder belongs to another ensemble, or folders cannot be combined.
    #[error("{0}")]
    Mismatch(String),
    /// A results folder holds a file floecrack did not write or cannot read.
    #[error("{path}: {message}")]
    Corrupt { path: PathBuf, message: String },
    /// Another floecrack process is writing into the same folder.
    #[error(
        "{0} is in use by another floecrack process (it holds the lock on {0}/.lock); wait for it to finish or use another --out folder"
    )]
    Locked(PathBuf),
    /// Reading or writing a file failed.
    #[error("{path}: {message}")]
    Io { path: PathBuf, message: String },
    /// The numerics failed (a sweep point; ensemble floes are reported one by one).
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// Setting up or running a floe failed numerically.
    #[error("sample {sample}: {source}")]
    Solver {
        sample: u64,
        #[source]
        source: SolverError,
    },
}

impl EnsembleError {
    /// Whether the error is the user's input (exit status 2) rather than a failure of the
    /// work (exit status 1).
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            EnsembleError::Argument(_)
                | EnsembleError::Config(_)
                | EnsembleError::Mismatch(_)
                | EnsembleError::Corrupt { .. }
                | EnsembleError::Locked(_)
        )
    }

    pub(crate) fn io(path: &Path, e: impl fmt::Display) -> EnsembleError {
        EnsembleError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        }
    }
}

/// One process's share of an ensemble: `index` of `count` (1-based), the samples i with
/// i mod count = index − 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1 ≤ index ≤ count.
    pub index: u64,
    /// The number of shards K.
    pub count: u64,
}

impl Shard {
    /// Parses `I/K` with 1 ≤ I ≤ K.
    pub fn parse(text: &str) -> Result<Shard, EnsembleError> {
        let bad = |why: &str| {
            EnsembleError::Argument(format!(
                "--shard {text}: {why}; expected I/K with 1 <= I <= K, e.g. --shard 2/8"
            ))
        };
        let (i, k) = text.split_once('/').ok_or_else(|| bad("no `/`"))?;
        let index: u64 = i
            .trim()
            .parse()
            .map_err(|_| bad("I is not a whole number"))?;
        let count: u64 = k
            .trim()
            .parse()
            .map_err(|_| bad("K is not a whole number"))?;
        if count == 0 || index == 0 || index > count {
            return Err(bad("I must lie between 1 and K"));
        }
        Ok(Shard { index, count })
    }

    /// Whether sample `i` belongs to this shard.
    pub fn contains(&self, sample: u64) -> bool {
        sample % self.count == self.index - 1
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// An extra experiment done on every floe of an ensemble.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// Rerun each floe with only its most vertical segment (largest |sin θ|), same mollifier
    /// and floor (the paper's figure 7); recorded as `critical_load_most_vertical`.
    MostVertical,
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Variant::MostVertical => write!(f, "most-vertical"),
        }
    }
}

/// The base configuration of an ensemble from a file and `--set` overrides: like
/// [`Config::load`], except that `thickness.kind` is `"dfn"` (the paper's random network)
/// unless the file or an override sets it.
pub fn ensemble_config(path: Option<&Path>, overrides: &[String]) -> Result<Config, ConfigError> {
    let file = ConfigSource::read_file(path)?;
    let table = file
        .as_ref()
        .and_then(|(_, text)| text.parse::<toml::Table>().ok());
    let mut all = ensemble_defaults(|section, key| {
        table
            .as_ref()
            .and_then(|t| t.get(section))
            .and_then(|v| v.as_table())
            .is_some_and(|t| t.contains_key(key))
            || overrides
                .iter()
                .any(|o| o.split('=').next().map(str::trim) == Some(&*format!("{section}.{key}")))
    });
    all.extend(overrides.iter().cloned());
    Config::from_source(&ConfigSource {
        file,
        overrides: all,
    })
}

/// The `--set` defaults an ensemble puts before the caller's configuration, for the keys
/// `given(section, key)` says the caller does not set: the random network
/// (`thickness.kind = "dfn"`); no settled cracks (`fracture.settle = false`: an ensemble
/// records critical loads, which settling leaves unchanged, at three to six times a random
/// floe's ramp; set it to record the pieces of settled cracks); and the fast ramp
/// ([`ENSEMBLE_FAST_RAMP`]), which finds the paper ramp's critical loads
/// (tests/fast_solvers.rs) in about half its time.
pub fn ensemble_defaults(given: impl Fn(&str, &str) -> bool) -> Vec<String> {
    let mut defaults = vec![
        ("thickness", "kind", "dfn"),
        ("fracture", "settle", "false"),
    ];
    defaults.extend(ENSEMBLE_FAST_RAMP);
    defaults
        .into_iter()
        .filter(|(section, key, _)| !given(section, key))
        .map(|(section, key, value)| format!("{section}.{key}={value}"))
        .collect()
}

/// The ramp an ensemble's floes run unless the caller sets these keys: the adaptive search
/// and ϵ = 1e-4 for the ramp's steps with the rate-aware stop (docs/model.md, Critical
/// stress and Staggered minimisation; docs/performance.md), with the linear solves at the
/// fixed 1e-3·ϵ except while a step runs away (`loading.inner_tolerance = "growing"`), and
/// the accelerated breaking step (`loading.breaking = "accelerated"`: over-relaxed iterates
/// and the early verdict once a step runs away, on meshes of cells up to 5ℓ), with which
/// the whole paper study (ensemble seed 1) gave the committed critical loads of all 1000
/// floes in both columns. `loading.inner_tolerance = "adaptive"` stays opt-in: its inexact
/// solves let sample 180 settle at 35 kN/m in a state that the paper's ramp, and the fast
/// ramp with exact solves, see slowly running away (docs/performance.md).
pub const ENSEMBLE_FAST_RAMP: [(&str, &str, &str); 5] = [
    ("loading", "search", "adaptive"),
    ("loading", "tolerance", "1e-4"),
    ("loading", "rate_aware", "true"),
    ("loading", "inner_tolerance", "growing"),
    ("loading", "breaking", "accelerated"),
];

/// The most floes one ensemble holds: its to-do list and its results table are kept in
/// memory (a few hundred bytes per floe), and ten million floes of the paper's mesh are
/// years of CPU time.
pub const MAX_SAMPLES: u64 = 10_000_000;

/// An ensemble: N floes of one base configuration, floe i on random stream (seed, i).
#[derive(Debug, Clone, PartialEq)]
pub struct Ensemble {
    /// The base configuration, with `thickness.seed` = the ensemble's seed and
    /// `thickness.sample` = 0 (each floe replaces it by its own index).
    pub config: Config,
    /// S.
    pub seed: u64,
    /// N.
    pub samples: u64,
    /// The extra experiment on every floe, if any.
    pub variant: Option<Variant>,
    /// The share of the samples this process computes (`None`: all of them).
    pub shard: Option<Shard>,
}

impl Ensemble {
    /// Checks and normalises an ensemble; `config` must be resolved and valid.
    pub fn new(
        mut config: Config,
        seed: u64,
        samples: u64,
        variant: Option<Variant>,
        shard: Option<Shard>,
    ) -> Result<Ensemble, EnsembleError> {
        if samples == 0 {
            return Err(EnsembleError::Argument(
                "--samples must be at least 1, got 0".to_string(),
            ));
        }
        if samples > MAX_SAMPLES {
            return Err(EnsembleError::Argument(format!(
                "--samples must be at most {MAX_SAMPLES} (ten million floes, years of CPU time), got {samples}; split a larger study into several ensembles with different --seed"
            )));
        }
        config.thickness.seed = seed;
        config.thickness.sample = 0;
        if variant == Some(Variant::MostVertical) {
            let t = &config.thickness;
            let has_segments = match t.kind {
                ThicknessKind::Uniform | ThicknessKind::Grid | ThicknessKind::Nodal => false,
                ThicknessKind::Dfn => t.count > 0,
                ThicknessKind::Line | ThicknessKind::Segments => true,
            };
            if !has_segments {
                return Err(EnsembleError::Argument(format!(
                    "--variant most-vertical needs floes with thin-ice segments, but thickness.kind = {:?} with {} segments has none",
                    t.kind, t.count
                )));
            }
        }
        Ok(Ensemble {
            config,
            seed,
            samples,
            variant,
            shard,
        })
    }

    /// The samples this ensemble (or its shard) computes, ascending.
    pub fn members(&self) -> Vec<u64> {
        (0..self.samples)
            .filter(|&i| self.shard.is_none_or(|s| s.contains(i)))
            .collect()
    }

    /// Floe `sample`'s configuration: the base with `thickness.sample = sample`.
    pub fn floe_config(&self, sample: u64) -> Config {
        let mut c = self.config.clone();
        c.thickness.sample = sample;
        c
    }

    /// Runs floe `sample` (and its variant) to the end of its loading.
    /// Floes run with one `shared` setup build what depends on the mesh alone once.
    pub fn run_floe(&self, sample: u64, shared: &SharedSetup) -> Result<FloeResult, EnsembleError> {
        let started = Instant::now();
        let solver_error = |source| EnsembleError::Solver { sample, source };
        let config = self.floe_config(sample);
        let mut floe =
            Floe::with_shared(&config, FloeData::default(), shared).map_err(solver_error)?;
        let report = floe.run(|_, _| {}).map_err(solver_error)?;
        let segments: Vec<SegmentRecord> = report
            .thickness
            .segments
            .iter()
            .map(SegmentRecord::from)
            .collect();
        let field = floe.thickness();
        let most_vertical_index = field.most_vertical();
        let most_vertical_segment = most_vertical_index.map(|i| field.segments[i]);
        let most_vertical = match (self.variant, most_vertical_segment) {
            (Some(Variant::MostVertical), Some(segment)) => {
                let mut only = config.clone();
                only.thickness.kind = ThicknessKind::Segments;
                only.thickness.segments = vec![SegmentConfig {
                    a: segment.a,
                    b: segment.b,
                    height: segment.height,
                }];
                // Only its critical load is recorded, which settling leaves unchanged.
                only.fracture.settle = false;
                only.validate()?;
                let mut floe =
                    Floe::with_shared(&only, FloeData::default(), shared).map_err(solver_error)?;
                let r = floe.run(|_, _| {}).map_err(solver_error)?;
                Some(MostVerticalResult {
                    critical_load: r.critical_load,
                    fractured: r.fractured,
                    iterations: total_iterations(&r),
                    seconds: r.seconds,
                })
            }
            _ => None,
        };
        // A traction ramp's breaking step is early-stopped: unless the crack was settled (or
        // the fragments test stopped it at its first separation), its pieces are blobs of
        // the runaway, not the floe's fragments, and are not recorded.
        let runaway = report.fractured
            && report.settle.is_empty()
            && config.fracture.test == FractureTest::Paper
            && report.steps.last().is_some_and(|s| !s.converged);
        let (fragments, crack_length, fragment_areas) = if runaway {
            (None, None, Vec::new())
        } else {
            (
                Some(report.fragments.count),
                Some(report.fragments.cracks.iter().map(|c| c.length).sum()),
                report.fragments.areas.clone(),
            )
        };
        Ok(FloeResult {
            sample,
            critical_load: report.critical_load,
            fractured: report.fractured,
            fragments,
            crack_length,
            fragment_areas,
            mean_thickness: report.thickness.mean,
            min_thickness: report.thickness.min,
            alpha: report.thickness.alpha,
            most_vertical_height: most_vertical_segment.map(|s| s.height),
            most_vertical_sin: most_vertical_segment.map(|s| s.abs_sin()),
            most_vertical_segment: most_vertical_index,
            iterations: total_iterations(&report),
            seconds: started.elapsed().as_secs_f64(),
            most_vertical,
            warnings: report.warnings.clone(),
            segments,
        })
    }
}

fn total_iterations(report: &RunReport) -> usize {
    report.steps.iter().map(|s| s.iterations).sum()
}

/// What [`run`] tells its caller as floes finish.
#[derive(Debug)]
pub enum Progress<'a> {
    /// Before any floe runs: how many of the members are already recorded.
    Started {
        members: usize,
        already_done: usize,
        already_fractured: usize,
        to_run: usize,
    },
    /// A floe finished and was recorded.
    Finished {
        result: &'a FloeResult,
        done: usize,
        fractured: usize,
        members: usize,
    },
    /// A floe failed numerically; it is not recorded, so a repeated run tries it again.
    Failed { sample: u64, message: String },
}

/// What a call of [`run`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The members of the ensemble (or shard).
    pub members: usize,
    /// Recorded by an earlier run and skipped.
    pub skipped: usize,
    /// Computed and recorded by this run.
    pub computed: usize,
    /// Recorded floes that broke (all runs).
    pub fractured: usize,
    /// Samples that failed, with the reason; they are not recorded.
    pub failures: Vec<(u64, String)>,
    /// Wall time of this call, s.
    pub seconds: f64,
    /// Every recorded floe, by sample.
    pub results: Vec<FloeResult>,
}

/// The CSV tables are rebuilt at most this often while floes finish (and always at the end),
/// so that they can be looked at during a long run without rewriting megabytes per floe.
const TABLE_REFRESH: Duration = Duration::from_secs(2);

/// What the workers of [`run`] share: the results so far and what went wrong.
struct Shared {
    results: std::collections::BTreeMap<u64, FloeResult>,
    fractured: usize,
    failures: Vec<(u64, String)>,
    io_error: Option<EnsembleError>,
    last_tables: Instant,
    computed: usize,
}

impl Shared {
    /// Takes the recorded `result` of a floe, reports it and, every [`TABLE_REFRESH`],
    /// rewrites the tables.
    fn finished(
        &mut self,
        result: FloeResult,
        members: usize,
        store: &EnsembleDir,
        variant: Option<Variant>,
        on_progress: &(dyn Fn(Progress) + Sync),
    ) {
        let sample = result.sample;
        self.computed += 1;
        if result.fractured {
            self.fractured += 1;
        }
        self.results.insert(sample, result);
        let (done, fractured) = (self.results.len(), self.fractured);
        if let Some(r) = self.results.get(&sample) {
            on_progress(Progress::Finished {
                result: r,
                done,
                fractured,
                members,
            });
        }
        if self.last_tables.elapsed() >= TABLE_REFRESH {
            if let Err(e) = store.write_tables(&self.results, variant) {
                self.io_error.get_or_insert(e);
            }
            self.last_tables = Instant::now();
        }
    }
}

/// Runs the members of `ensemble` not yet recorded in `dir`, `jobs` floes at a time, each
/// floe single-threaded, in ascending sample order. Every finished floe is recorded at once
/// (atomically, see [`store`]); `results.csv` and `segments.csv` are rebuilt from the records.
/// A floe that fails numerically is reported and left unrecorded; the others go on.
pub fn run(
    ensemble: &Ensemble,
    dir: &Path,
    jobs: usize,
    on_progress: &(dyn Fn(Progress) + Sync),
) -> Result<Outcome, EnsembleError> {
    if jobs == 0 {
        return Err(EnsembleError::Argument(
            "--jobs must be at least 1, got 0".to_string(),
        ));
    }
    let started = Instant::now();
    let (store, recorded) = EnsembleDir::open(dir, &store::Manifest::of(ensemble))?;
    let members = ensemble.members();
    let to_run: Vec<u64> = members
        .iter()
        .copied()
        .filter(|i| !recorded.contains_key(i))
        .collect();
    let skipped = members.len() - to_run.len();
    let already_fractured = recorded.values().filter(|r| r.fractured).count();
    on_progress(Progress::Started {
        members: members.len(),
        already_done: skipped,
        already_fractured,
        to_run: to_run.len(),
    });
    store.write_tables(&recorded, ensemble.variant)?;

    let shared = Mutex::new(Shared {
        results: recorded,
        fractured: already_fractured,
        failures: Vec::new(),
        io_error: None,
        last_tables: Instant::now(),
        computed: 0,
    });
    let next = AtomicUsize::new(0);
    // One mesh, its patterns and symbolic factors for all the floes (and their variants).
    let setup = SharedSetup::default();
    let workers = jobs.min(to_run.len()).max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(workers)
        .thread_name(|i| format!("floecrack-floe-{i}"))
        .build()
        .map_err(|e| EnsembleError::Argument(format!("cannot start {workers} threads: {e}")))?;
    // Each worker takes the next unfinished sample, so floes finish roughly in sample order
    // and an interrupted run has done a prefix of the samples.
    let worker = || {
        loop {
            let k = next.fetch_add(1, Ordering::Relaxed);
            let Some(&sample) = to_run.get(k) else { break };
            if shared.lock().map(|s| s.io_error.is_some()).unwrap_or(true) {
                break;
            }
            let outcome = ensemble
                .run_floe(sample, &setup)
                .and_then(|r| store.record(&r).map(|()| r));
            let Ok(mut s) = shared.lock() else { break };
            match outcome {
                Ok(result) => {
                    s.finished(result, members.len(), &store, ensemble.variant, on_progress)
                }
                Err(e @ (EnsembleError::Solver { .. } | EnsembleError::Config(_))) => {
                    let message = e.to_string();
                    on_progress(Progress::Failed {
                        sample,
                        message: message.clone(),
                    });
                    s.failures.push((sample, message));
                }
                Err(e) => {
                    s.io_error.get_or_insert(e);
                }
            }
        }
    };
    pool.scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|_| worker());
        }
    });
    let shared = shared
        .into_inner()
        .map_err(|_| EnsembleError::Argument("a worker thread panicked".to_string()))?;
    store.write_tables(&shared.results, ensemble.variant)?;
    if let Some(e) = shared.io_error {
        return Err(e);
    }
    let mut failures = shared.failures;
    failures.sort_by_key(|f| f.0);
    Ok(Outcome {
        members: members.len(),
        skipped,
        computed: shared.computed,
        fractured: shared.fractured,
        failures,
        seconds: started.elapsed().as_secs_f64(),
        results: shared.results.into_values().collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_ensemble_runs_the_fast_ramp_unless_told_otherwise() {
        use crate::protocols::{Breaking, Search};
        let set = |o: &[&str]| {
            let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
            ensemble_config(None, &o).unwrap()
        };
        let c = set(&[]);
        assert_eq!(c.thickness.kind, crate::io::config::ThicknessKind::Dfn);
        assert!(!c.fracture.settle);
        assert_eq!(c.loading.search, Search::Adaptive);
        assert_eq!(c.loading.tolerance, Some(1e-4));
        assert!(c.loading.rate_aware);
        assert_eq!(
            c.loading.inner_tolerance,
            crate::solver::InnerTolerance::Growing
        );
        assert_eq!(c.loading.breaking, Breaking::Accelerated);
        // The caller's keys win.
        let c = set(&[
            "loading.search=ramp",
            "loading.breaking=plain",
            "loading.inner_tolerance=adaptive",
        ]);
        assert_eq!(c.loading.search, Search::Ramp);
        assert_eq!(c.loading.breaking, Breaking::Plain);
        assert_eq!(
            c.loading.inner_tolerance,
            crate::solver::InnerTolerance::Adaptive
        );
        assert_eq!(
            set(&["loading.tolerance=1e-6"]).loading.tolerance,
            Some(1e-6)
        );
    }

    #[test]
    fn shards_partition_the_samples() {
        let k = 3;
        let mut seen = vec![0; 10];
        for i in 1..=k {
            let shard = Shard::parse(&format!("{i}/{k}")).unwrap();
            for s in 0..10u64 {
                if shard.contains(s) {
                    seen[s as usize] += 1;
                }
            }
        }
        assert!(seen.iter().all(|&n| n == 1), "{seen:?}");
        assert_eq!(
            Shard::parse(" 2 / 5 ").unwrap(),
            Shard { index: 2, count: 5 }
        );
        for bad in ["0/3", "4/3", "1/0", "1", "a/3", "1/b", "-1/3", ""] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn members_of_a_shard() {
        let config = ensemble_config(None, &["mesh.nx=4".into(), "mesh.ny=4".into()]).unwrap();
        let e = Ensemble::new(config, 7, 7, None, Some(Shard { index: 2, count: 3 })).unwrap();
        assert_eq!(e.members(), vec![1, 4]);
        assert_eq!(e.floe_config(4).thickness.sample, 4);
        assert_eq!(e.floe_config(4).thickness.seed, 7);
    }

    #[test]
    fn dfn_is_the_default_unless_given() {
        let c = ensemble_config(None, &[]).unwrap();
        assert_eq!(c.thickness.kind, ThicknessKind::Dfn);
        let c = ensemble_config(None, &["thickness.kind=line".into()]).unwrap();
        assert_eq!(c.thickness.kind, ThicknessKind::Line);
        let dir = std::env::temp_dir().join(format!("floecrack-ens-cfg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let with_kind = dir.join("uniform.toml");
        std::fs::write(&with_kind, "[thickness]\nkind = \"uniform\"\n").unwrap();
        let c = ensemble_config(Some(&with_kind), &[]).unwrap();
        assert_eq!(c.thickness.kind, ThicknessKind::Uniform);
        let without = dir.join("mesh.toml");
        std::fs::write(&without, "[mesh]\nnx = 10\n").unwrap();
        let c = ensemble_config(Some(&without), &[]).unwrap();
        assert_eq!(c.thickness.kind, ThicknessKind::Dfn);
        assert_eq!(c.mesh.nx, 10);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn most_vertical_needs_segments() {
        let c = ensemble_config(None, &["thickness.kind=uniform".into()]).unwrap();
        let e = Ensemble::new(c, 1, 3, Some(Variant::MostVertical), None);
        assert!(matches!(e, Err(EnsembleError::Argument(_))));
        let c = ensemble_config(None, &[]).unwrap();
        assert!(Ensemble::new(c.clone(), 1, 0, None, None).is_err());
        assert!(Ensemble::new(c, 1, 3, Some(Variant::MostVertical), None).is_ok());
    }
}
