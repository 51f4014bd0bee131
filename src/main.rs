//! The `floecrack` command line: a thin layer over the library.

mod commands;

use clap::{Parser, Subcommand};
use commands::Failure;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "floecrack",
    version,
    about = "Phase-field brittle fracture of sea-ice floes (Dinh, Giannakis, Slawinska, Stadler)"
)]
struct Cli {
    /// Run even when the mesh's memory estimate exceeds the memory available.
    #[arg(long, global = true)]
    force: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one floe: a displacement-loaded experiment or the traction ramp to fracture.
    /// With no CONFIG it runs the paper's section 3.3 setup.
    Run(commands::run::RunArgs),
    /// The paper's figures 3 and 4: one random floe per seed, run in parallel, and
    /// gallery.png with their thickness (top) and phase field with displacement arrows (bottom).
    Gallery(commands::gallery::GalleryArgs),
    /// The paper's critical-stress study (section 3.3): the traction ramp on N random floes,
    /// in parallel, resumable, optionally one shard of K; results in DIR/results.csv.
    Ensemble(commands::ensemble::EnsembleArgs),
    /// Combine the shard folders of one ensemble into the folder one unsharded run gives.
    Merge(commands::merge::MergeArgs),
    /// One-parameter studies of single floes (figure 7's red curve: `sweep line-height`).
    Sweep(commands::sweep::SweepArgs),
    /// The paper's figures 5-7 and stats.json from an ensemble's results.
    Report(commands::report::ReportArgs),
    /// Measure the cost of one staggered iteration per mesh and of standard whole runs.
    Bench(commands::bench::BenchArgs),
    /// Does a floe (GeoJSON) break under a DEM's contact forces (CSV), and into which
    /// pieces? Writes the pieces as GeoJSON; exit status 0 whether or not it breaks.
    Split(commands::split::SplitArgs),
    /// A whole DEM state in one call: every floe of a FeatureCollection split under its rows
    /// of one contact table, in parallel, into a resumable folder (pieces.geojson, floes.csv).
    SplitAll(commands::split_all::SplitAllArgs),
    /// Print the fully resolved configuration as TOML (no CONFIG: the built-in defaults,
    /// the paper's setup), after checking it as a run would.
    Config(commands::config::ConfigArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    commands::set_force(cli.force);
    let result = match cli.command {
        Command::Run(args) => commands::run::run(args),
        Command::Gallery(args) => commands::gallery::run(args),
        Command::Ensemble(args) => commands::ensemble::run(args),
        Command::Merge(args) => commands::merge::run(args),
        Command::Sweep(args) => commands::sweep::run(args),
        Command::Report(args) => commands::report::run(args),
        Command::Bench(args) => commands::bench::run(args),
        Command::Split(args) => commands::split::run(args),
        Command::SplitAll(args) => commands::split_all::run(args),
        Command::Config(args) => commands::config::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(message)) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
        Err(Failure::Run(message)) => {
            eprintln!("error: {message}");
            ExitCode::from(1)
        }
    }
}
