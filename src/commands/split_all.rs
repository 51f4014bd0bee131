//! `floecrack split-all`: a whole DEM state in one call — every floe of a FeatureCollection
//! split under its rows of one contact table, in parallel, into a resumable folder.

use super::Failure;
use floecrack::io::config::{ConfigError, ConfigSource};
use floecrack::study::split::SplitOptions;
use floecrack::study::split_all::{self, DemState, Progress, SplitAllError, store};
use std::path::PathBuf;

/// Arguments of `floecrack split-all`.
#[derive(clap::Args)]
pub struct SplitAllArgs {
    /// The floes: a GeoJSON FeatureCollection of Polygons (m), each Feature with an `id` (the
    /// contact rows' floe_id, each piece's `parent`) and a `thickness` property (m).
    pub floes: PathBuf,
    /// The contact forces of the whole state: CSV rows `floe_id, other_id, Fx, Fy, px, py,
    /// torque, overlap` (a header line allowed; blank and # lines skipped).
    #[arg(long)]
    pub contacts: PathBuf,
    /// A TOML configuration for everything else (mesh sizes, thickness field, material),
    /// applied to every floe.
    pub config: Option<PathBuf>,
    /// Override one key, e.g. --set mesh.cell_size=10 (repeatable; applied last).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Keep raising each floe's load factor past 1 until it breaks (the critical factor).
    #[arg(long)]
    pub ramp: bool,
    /// The width of boundary (m) each contact force is spread over (default two fine cells).
    #[arg(long)]
    pub width: Option<f64>,
    /// Floes computed at the same time, each on one thread (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// The output folder; running the same command again continues it.
    #[arg(long, default_value = "out/split-all")]
    pub out: PathBuf,
    /// Print nothing but errors and warnings.
    #[arg(long)]
    pub quiet: bool,
}

/// Reads and validates every input (nothing is written before), then runs the floes not yet
/// recorded in the folder.
pub fn run(args: SplitAllArgs) -> Result<(), Failure> {
    let input = |e: ConfigError| Failure::Input(e.to_string());
    let read = |path: &PathBuf, what: &str| {
        floecrack::io::input::read_text(path, floecrack::io::input::DATA_LIMIT)
            .map_err(|e| Failure::Input(format!("cannot read the {what} {}: {e}", path.display())))
    };
    let floes_name = args.floes.display().to_string();
    let floes_text = read(&args.floes, "floes")?;
    let floes: serde_json::Value = serde_json::from_str(&floes_text)
        .map_err(|e| Failure::Input(format!("{floes_name}: not JSON: {e}")))?;
    let contacts_name = args.contacts.display().to_string();
    let contacts_text = read(&args.contacts, "contacts")?;
    let state =
        DemState::parse(&floes, &floes_name, &contacts_text, &contacts_name).map_err(input)?;
    let user = ConfigSource {
        file: ConfigSource::read_file(args.config.as_deref()).map_err(input)?,
        overrides: args.overrides.clone(),
    };
    let options = SplitOptions {
        width: args.width,
        ramp: args.ramp,
    };
    let prepared = state.prepare(&options, &user).map_err(input)?;
    let jobs = super::jobs_or_cores(args.jobs);
    if jobs == 0 {
        return Err(Failure::Input(
            "--jobs must be at least 1, got 0".to_string(),
        ));
    }
    let largest = prepared
        .iter()
        .filter_map(|f| f.config.as_ref())
        .filter_map(floecrack::study::resources::estimated_nodes)
        .max();
    super::check_memory(largest, jobs.min(prepared.len()), "split-all")?;
    let manifest = store::Manifest::of(&prepared, args.width, args.ramp, &user);
    let quiet = args.quiet;
    let on_progress = |p: Progress| match p {
        Progress::Started {
            floes,
            recorded,
            to_run,
            jobs,
        } => {
            if !quiet {
                let loaded = prepared.iter().filter(|f| f.config.is_some()).count();
                println!(
                    "split-all: {floes} floes ({loaded} with contacts), {recorded} already recorded, \
                     {to_run} to compute, {} at a time",
                    jobs.min(to_run.max(1))
                );
            }
        }
        Progress::Finished {
            record,
            done,
            floes,
        } => {
            if !quiet {
                let factor = record
                    .factor
                    .map(|f| format!(" at load factor {f:.3}"))
                    .unwrap_or_default();
                println!(
                    "[{done}/{floes}] floe {}: {}{factor}, {} piece{} ({} load steps, {:.1} s)",
                    record.id,
                    record.outcome.word(),
                    record.pieces,
                    if record.pieces == 1 { "" } else { "s" },
                    record.steps,
                    record.seconds
                );
            }
        }
        Progress::Failed { floe, message } => {
            eprintln!(
                "floe {} (feature {}) failed: {message}",
                floe.id, floe.index
            );
        }
    };
    let outcome = split_all::run_folder(&prepared, &manifest, &args.out, jobs, &on_progress)
        .map_err(|e| match e {
            SplitAllError::Store(store::StoreError::Refused(m)) => Failure::Input(m),
            e => Failure::Run(e.to_string()),
        })?;
    super::print_warning_counts(outcome.records.values().flat_map(|r| &r.warnings));
    if !outcome.failures.is_empty() {
        return Err(Failure::Run(format!(
            "{} floes failed (run the command again to retry them); {} recorded in {}",
            outcome.failures.len(),
            outcome.records.len(),
            args.out.display()
        )));
    }
    if !quiet {
        let counts = store::outcome_counts(&outcome.records);
        let words: Vec<String> = counts
            .iter()
            .map(|(o, n)| format!("{n} {}", o.word()))
            .collect();
        println!(
            "{} floes: {} ({} computed, {:.1} s); pieces in {}",
            outcome.records.len(),
            words.join(", "),
            outcome.computed,
            outcome.seconds,
            args.out.join("pieces.geojson").display()
        );
    }
    Ok(())
}
