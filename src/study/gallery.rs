//! A gallery of random floes, the paper's figures 3 and 4: one floe per seed of the random
//! thickness network, run in parallel, each recorded in its own folder `seed-<n>/`, and
//! `gallery.png` with the thickness fields on top and the phase fields with displacement
//! arrows below, one column per seed; `gallery.json` sums it up.

use crate::io::config::{Config, LoadingKind, ThicknessKind};
use crate::io::fields::FieldOutput;
use crate::io::output::{self, OutputError};
use crate::plot::figures::{self, FigureError, GalleryColumn};
use crate::study::experiment::Floe;
use crate::study::record::{RecordError, RecordOptions, RecordedRun, run_recorded};
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// What is wrong with a gallery's input, or why it failed.
#[derive(Debug, thiserror::Error)]
pub enum GalleryError {
    /// The seed list was empty.
    #[error("--seeds: the list of seeds is empty; give e.g. --seeds 1,2,3,4")]
    NoSeeds,
    /// An entry of the seed list is not a non-negative integer.
    #[error("--seeds: `{0}` is not a seed (a whole number from 0 to 18446744073709551615)")]
    BadSeed(String),
    /// A seed was given twice (its floe would be run twice into the same folder).
    #[error("--seeds: seed {0} is given twice")]
    DuplicateSeed(u64),
    /// The thickness is not a random network, so every seed would give the same floe.
    #[error(
        "the gallery varies thickness.seed, which only the random network uses, but \
         thickness.kind is `{0}`: every floe would be the same; set thickness.kind = \"dfn\" \
         (for example --set thickness.kind=dfn), or use `floecrack run` for a single floe"
    )]
    NotRandom(String),
    /// The worker threads could not be started.
    #[error("cannot start {jobs} worker threads: {message}")]
    Threads { jobs: usize, message: String },
    /// Some floes failed; the others' folders are complete.
    #[error("{}", .0.iter().map(|(seed, e)| format!("seed {seed}: {e}")).collect::<Vec<_>>().join("; "))]
    Floes(Vec<(u64, RecordError)>),
    /// A file of the gallery itself could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// `gallery.png` could not be drawn or written.
    #[error(transparent)]
    Figure(#[from] FigureError),
}

impl GalleryError {
    /// Whether the error is the user's input (exit status 2) rather than a failure of the
    /// work (exit status 1).
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            GalleryError::NoSeeds
                | GalleryError::BadSeed(_)
                | GalleryError::DuplicateSeed(_)
                | GalleryError::NotRandom(_)
        )
    }
}

/// Parses a comma-separated seed list such as `1,2,3,4` (spaces allowed), refusing an empty
/// list, entries that are not whole numbers and repeated seeds.
pub fn parse_seeds(text: &str) -> Result<Vec<u64>, GalleryError> {
    if text.trim().is_empty() {
        return Err(GalleryError::NoSeeds);
    }
    let mut seeds = Vec::new();
    for entry in text.split(',') {
        let entry = entry.trim();
        let seed: u64 = entry
            .parse()
            .map_err(|_| GalleryError::BadSeed(entry.to_string()))?;
        if seeds.contains(&seed) {
            return Err(GalleryError::DuplicateSeed(seed));
        }
        seeds.push(seed);
    }
    Ok(seeds)
}

/// How to run a gallery.
#[derive(Debug, Clone)]
pub struct GalleryOptions {
    /// One floe per seed, in this order (the columns of `gallery.png`).
    pub seeds: Vec<u64>,
    /// Floes run at the same time; each floe's numerics are single-threaded, so results do
    /// not depend on it.
    pub jobs: usize,
    /// Which VTU files each floe writes.
    pub fields: FieldOutput,
    /// Side of each panel of `gallery.png`, px.
    pub panel_px: u32,
}

/// One floe of a gallery, as `gallery.json` lists it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GalleryFloe {
    /// The seed of its thickness network (`thickness.seed`).
    pub seed: u64,
    /// Its folder, relative to the gallery's.
    pub folder: String,
    pub fractured: bool,
    /// N/m, traction ramp only.
    pub critical_load: Option<f64>,
    /// min s at the end of the run.
    pub min_phase: f64,
    /// N, displacement loading: the reaction at the end and the intact floe's.
    pub reaction: f64,
    pub intact_reaction: Option<f64>,
    /// ∫h/|Ω|, m.
    pub mean_thickness: f64,
    /// α of eq. 14.
    pub alpha: f64,
    /// Staggered iterations over all load steps.
    pub iterations: usize,
    pub seconds: f64,
}

impl GalleryFloe {
    fn new(seed: u64, run: &RecordedRun) -> GalleryFloe {
        let r = &run.report;
        let last = r.steps.last();
        GalleryFloe {
            seed,
            folder: seed_folder(seed),
            fractured: r.fractured,
            critical_load: r.critical_load,
            min_phase: last.map_or(1.0, |s| s.min_phase),
            reaction: last.map_or(0.0, |s| s.reaction),
            intact_reaction: r.intact_reaction,
            mean_thickness: r.thickness.mean,
            alpha: r.thickness.alpha,
            iterations: r.steps.iter().map(|s| s.iterations).sum(),
            seconds: r.seconds,
        }
    }
}

/// The document written as `gallery.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GallerySummary {
    /// The floecrack version that made it.
    pub version: &'static str,
    /// The configuration every floe shares, apart from `thickness.seed` (relative path).
    pub config: String,
    /// The picture (relative path).
    pub figure: String,
    /// Floes run at the same time.
    pub jobs: usize,
    /// Wall-clock seconds for the whole gallery.
    pub seconds: f64,
    pub floes: Vec<GalleryFloe>,
}

/// The folder of seed `seed`'s floe inside the gallery folder.
pub fn seed_folder(seed: u64) -> String {
    format!("seed-{seed}")
}

/// The configuration of seed `seed`'s floe: `base` with `thickness.seed = seed`.
pub fn seed_config(base: &Config, seed: u64) -> Config {
    let mut config = base.clone();
    config.thickness.seed = seed;
    config
}

/// Checks that `base` makes a meaningful gallery (a random thickness network).
pub fn check_config(base: &Config) -> Result<(), GalleryError> {
    if base.thickness.kind != ThicknessKind::Dfn {
        let kind = match base.thickness.kind {
            ThicknessKind::Uniform => "uniform",
            ThicknessKind::Line => "line",
            ThicknessKind::Segments => "segments",
            ThicknessKind::Dfn => "dfn",
            ThicknessKind::Grid => "grid",
            ThicknessKind::Nodal => "nodal",
        };
        return Err(GalleryError::NotRandom(kind.to_string()));
    }
    Ok(())
}

/// The title of `gallery.png`.
fn gallery_title(base: &Config) -> String {
    let loading = crate::study::experiment::loading_words(base).describe(None);
    let equation = match base.loading.kind {
        LoadingKind::Tension | LoadingKind::Compression => "eq. 11",
        LoadingKind::Shear => "eq. 12",
        LoadingKind::TractionRamp => "eq. 13",
    };
    let mut title = format!(
        "{loading} ({equation}) on random floes with K = {} thin-ice lines. Top: thickness \
         (thinner ice brighter); bottom: phase field s (crack red) and displacement arrows",
        base.thickness.count
    );
    if let Some(first) = title.get_mut(0..1) {
        first.make_ascii_uppercase();
    }
    title
}

/// Runs one floe per seed of `options` from `base` into `out/seed-<n>/` (`out` must exist
/// and be writable), `options.jobs` at a time, calling `on_floe_done` (from the worker
/// threads) as each finishes; then writes `out/config.toml`, `out/gallery.png` and, last,
/// `out/gallery.json`. When a floe fails the others still finish, and the error names every
/// failed seed; `gallery.png` and `gallery.json` are then not written.
pub fn run_gallery(
    base: &Config,
    out: &Path,
    options: &GalleryOptions,
    on_floe_done: impl Fn(u64, &Result<RecordedRun, RecordError>) + Sync,
) -> Result<GallerySummary, GalleryError> {
    if options.seeds.is_empty() {
        return Err(GalleryError::NoSeeds);
    }
    check_config(base)?;
    let started = std::time::Instant::now();
    output::remove_earlier(out, &["gallery.json", "gallery.png"], "gallery")?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()
        .map_err(|e| GalleryError::Threads {
            jobs: options.jobs,
            message: e.to_string(),
        })?;
    let record = RecordOptions {
        fields: options.fields,
    };
    let results: Vec<(u64, Result<RecordedRun, RecordError>)> = pool.install(|| {
        options
            .seeds
            .par_iter()
            .map(|&seed| {
                let dir: PathBuf = out.join(seed_folder(seed));
                let result = output::prepare_dir(&dir)
                    .map_err(RecordError::from)
                    .and_then(|()| {
                        let config = seed_config(base, seed);
                        let mut floe = Floe::new(&config).map_err(RecordError::Setup)?;
                        run_recorded(&config, &mut floe, &dir, record, |_, _| {})
                    });
                on_floe_done(seed, &result);
                (seed, result)
            })
            .collect()
    });
    let mut runs = Vec::new();
    let mut failures = Vec::new();
    for (seed, result) in results {
        match result {
            Ok(run) => runs.push((seed, run)),
            Err(e) => failures.push((seed, e)),
        }
    }
    if !failures.is_empty() {
        return Err(GalleryError::Floes(failures));
    }
    crate::io::config::write_config(&out.join("config.toml"), base)?;
    let headings: Vec<String> = runs
        .iter()
        .map(|(seed, _)| format!("seed {seed}"))
        .collect();
    let columns: Vec<GalleryColumn> = runs
        .iter()
        .zip(&headings)
        .map(|((_, run), heading)| GalleryColumn {
            heading,
            picture: &run.picture,
        })
        .collect();
    figures::write_gallery_png(
        &out.join("gallery.png"),
        &gallery_title(base),
        &columns,
        options.panel_px,
    )?;
    let summary = GallerySummary {
        version: env!("CARGO_PKG_VERSION"),
        config: "config.toml".to_string(),
        figure: "gallery.png".to_string(),
        jobs: options.jobs.max(1),
        seconds: started.elapsed().as_secs_f64(),
        floes: runs
            .iter()
            .map(|(seed, run)| GalleryFloe::new(*seed, run))
            .collect(),
    };
    let mut text = serde_json::to_string_pretty(&summary).map_err(|e| OutputError::Write {
        path: out.join("gallery.json"),
        message: e.to_string(),
    })?;
    text.push('\n');
    output::write_atomic(&out.join("gallery.json"), text.as_bytes())?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_parse_in_order_and_bad_lists_are_refused() {
        assert_eq!(parse_seeds("1,2,3,4").unwrap(), vec![1, 2, 3, 4]);
        assert_eq!(parse_seeds(" 7 , 0,42").unwrap(), vec![7, 0, 42]);
        assert!(matches!(parse_seeds(""), Err(GalleryError::NoSeeds)));
        assert!(matches!(parse_seeds("  "), Err(GalleryError::NoSeeds)));
        assert!(matches!(parse_seeds("1,x"), Err(GalleryError::BadSeed(s)) if s == "x"));
        assert!(matches!(parse_seeds("1,,2"), Err(GalleryError::BadSeed(s)) if s.is_empty()));
        assert!(matches!(parse_seeds("-1"), Err(GalleryError::BadSeed(_))));
        assert!(matches!(
            parse_seeds("2,2"),
            Err(GalleryError::DuplicateSeed(2))
        ));
        assert!(GalleryError::NoSeeds.is_input());
    }

    #[test]
    fn only_a_random_network_makes_a_gallery_and_the_seed_goes_to_the_thickness() {
        let mut config = Config::default();
        let err = check_config(&config).unwrap_err();
        assert!(err.is_input());
        assert!(err.to_string().contains("thickness.kind is `uniform`"));
        config.thickness.kind = ThicknessKind::Dfn;
        assert!(check_config(&config).is_ok());
        let seeded = seed_config(&config, 9);
        assert_eq!(seeded.thickness.seed, 9);
        assert_eq!(seeded.thickness.sample, config.thickness.sample);
        assert_eq!(seed_folder(9), "seed-9");
    }
}
