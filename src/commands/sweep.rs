//! `floecrack sweep`: one-parameter studies of single floes.

use super::{Failure, jobs_or_cores};
use floecrack::io::config::Config;
use floecrack::io::output;
use floecrack::study::ensemble::sweep::{self, SweepPoint};
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `floecrack sweep`.
#[derive(clap::Args)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub kind: SweepKind,
}

/// The sweeps.
#[derive(clap::Subcommand)]
pub enum SweepKind {
    /// The critical load of a floe with one thin-ice line (thickness.kind = "line": by default
    /// vertical, through the centre, spanning the floe) against the line's thickness: the red
    /// curve of the paper's figure 7.
    LineHeight(LineHeightArgs),
}

/// Arguments of `floecrack sweep line-height`.
#[derive(clap::Args)]
pub struct LineHeightArgs {
    /// The line thicknesses H in m, START:STOP:STEP (STOP included), e.g. 0:1:0.05.
    #[arg(long, value_name = "START:STOP:STEP")]
    pub heights: String,
    /// A TOML configuration file (default: the paper's section 3.3 setup).
    pub config: Option<PathBuf>,
    /// Override one key, e.g. --set mesh.nx=100 (repeatable; applied after the file).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// The output folder.
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// Floes computed at the same time, each on one thread (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Print no progress lines.
    #[arg(long)]
    pub quiet: bool,
}

/// The document written as `sweep.json`.
#[derive(serde::Serialize)]
struct SweepSummary<'a> {
    software: &'static str,
    version: &'static str,
    sweep: &'static str,
    heights: &'a str,
    points: &'a [SweepPoint],
    /// The base configuration (thickness.height is replaced per point).
    config: &'a Config,
}

/// Runs a sweep.
pub fn run(args: SweepArgs) -> Result<(), Failure> {
    let SweepKind::LineHeight(args) = args.kind;
    let heights = sweep::parse_range(&args.heights)?;
    let base = Config::load(args.config.as_deref(), &args.overrides)
        .map_err(|e| Failure::Input(e.to_string()))?;
    let base = sweep::line_config(&base, heights[0])?;
    output::prepare_dir(&args.out).map_err(|e| Failure::Input(e.to_string()))?;
    let jobs = jobs_or_cores(args.jobs);
    let nodes = floecrack::study::resources::estimated_nodes(&base);
    super::check_memory(nodes, jobs.min(heights.len()), "sweep")?;
    if !args.quiet {
        eprintln!(
            "floecrack {}: line-height sweep, {} heights from {} to {} m, {} threads",
            env!("CARGO_PKG_VERSION"),
            heights.len(),
            heights[0],
            heights[heights.len() - 1],
            jobs.min(heights.len()).max(1)
        );
    }
    let total = heights.len();
    let on_point = |p: &SweepPoint, done: usize| {
        if !args.quiet {
            let load = p
                .critical_load
                .map(|l| format!("critical load {:.1} kN/m", l / 1e3))
                .unwrap_or_else(|| "unbroken".to_string());
            let mut err = std::io::stderr().lock();
            let _ = writeln!(
                err,
                "H = {} m: {load} ({:.1} s); {done}/{total} done",
                p.height, p.seconds
            );
        }
    };
    let points = sweep::line_height(&base, &heights, jobs, &on_point)?;
    super::print_warning_counts(points.iter().flat_map(|p| &p.warnings));
    let csv = args.out.join("sweep.csv");
    output::write_atomic(&csv, sweep::sweep_csv(&points).as_bytes())
        .map_err(|e| Failure::Run(e.to_string()))?;
    let summary = SweepSummary {
        software: "floecrack",
        version: env!("CARGO_PKG_VERSION"),
        sweep: "line-height",
        heights: &args.heights,
        points: &points,
        config: &base,
    };
    let json = args.out.join("sweep.json");
    let mut text = serde_json::to_string_pretty(&summary)
        .map_err(|e| Failure::Run(format!("{}: {e}", json.display())))?;
    text.push('\n');
    output::write_atomic(&json, text.as_bytes()).map_err(|e| Failure::Run(e.to_string()))?;
    println!("{} points; results in {}", points.len(), csv.display());
    Ok(())
}
