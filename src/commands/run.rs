//! `floecrack run`: one floe, with progress on stderr and its outputs in a folder.

use super::Failure;
use floecrack::config::Config;
use floecrack::experiment::{Floe, describe_step};
use floecrack::output;
use std::path::PathBuf;

/// Arguments of `floecrack run`.
#[derive(clap::Args)]
pub struct RunArgs {
    /// A TOML configuration file (every key has a default).
    pub config: Option<PathBuf>,
    /// Override one key, e.g. --set mesh.nx=100 (repeatable; applied after the file).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// The output folder.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Print no progress lines (warnings and errors still go to stderr).
    #[arg(long)]
    pub quiet: bool,
}

/// Runs one floe and writes its outputs.
pub fn run(args: RunArgs) -> Result<(), Failure> {
    let config = Config::load(args.config.as_deref(), &args.overrides)
        .map_err(|e| Failure::Input(e.to_string()))?;
    output::prepare_dir(&args.out).map_err(|e| Failure::Input(e.to_string()))?;
    // A failed run must not leave an earlier run's summary behind as if it were its own.
    let summary = args.out.join("summary.json");
    if summary.exists() {
        std::fs::remove_file(&summary)
            .map_err(|e| Failure::Input(format!("cannot remove {}: {e}", summary.display())))?;
    }
    let mut floe =
        Floe::new(&config).map_err(|e| Failure::Run(format!("setting up the floe: {e}")))?;
    let info = floe.mesh_info();
    if !args.quiet {
        eprintln!(
            "floecrack {}: {} nodes, {} triangles, {} m cells, loading {:?}",
            env!("CARGO_PKG_VERSION"),
            info.nodes,
            info.triangles,
            info.cell_size,
            config.loading.kind
        );
    }
    let kind = config.loading.kind;
    let mut index = 0;
    let report = floe
        .run(|step, _| {
            index += 1;
            if !args.quiet {
                eprintln!("{}", describe_step(index, kind, step));
            }
        })
        .map_err(|e| Failure::Run(format!("numerical failure: {e}")))?;
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    output::write_run(&args.out, &config, &floe, &report)
        .map_err(|e| Failure::Run(e.to_string()))?;
    let verdict = match (report.critical_load, report.fractured) {
        (Some(l), _) => format!("critical load {:.1} kN/m", l / 1e3),
        (None, true) => "fractured".to_string(),
        (None, false) => "not fractured".to_string(),
    };
    println!(
        "{verdict} ({} load steps, {} iterations, {:.1} s); results in {}",
        report.steps.len(),
        report.steps.iter().map(|s| s.iterations).sum::<usize>(),
        report.seconds,
        args.out.display()
    );
    Ok(())
}
