//! `floecrack ensemble`: many random floes in parallel into a resumable results folder.

use super::{Failure, jobs_or_cores};
use floecrack::study::ensemble::{self, Ensemble, Progress, Shard, Variant};
use floecrack::study::stats;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;

/// The extra experiments `--variant` offers.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum VariantArg {
    /// Rerun each floe with only its most vertical segment (the paper's figure 7).
    MostVertical,
}

/// Arguments of `floecrack ensemble`.
#[derive(clap::Args)]
pub struct EnsembleArgs {
    /// A TOML configuration file (default: the paper's section 3.3 setup). `thickness.kind`
    /// is "dfn", and the ramp the fast one (docs/guide/ensembles-and-clusters.md), for each key the file or a
    /// --set does not give.
    pub config: Option<PathBuf>,
    /// N: the number of floes; floe i (0 <= i < N) uses thickness.sample = i.
    #[arg(long)]
    pub samples: u64,
    /// S: the seed of every floe's random network (thickness.seed).
    #[arg(long)]
    pub seed: u64,
    /// Floes computed at the same time, each on one thread (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Compute only shard I of K (1-based): the samples i with i mod K = I - 1.
    #[arg(long, value_name = "I/K")]
    pub shard: Option<String>,
    /// The results folder; a repeated run continues it.
    #[arg(long, default_value = "out/ensemble")]
    pub out: PathBuf,
    /// Override one key, e.g. --set mesh.nx=100 (repeatable; applied after the file).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// An extra experiment on every floe.
    #[arg(long, value_enum)]
    pub variant: Option<VariantArg>,
    /// No progress bar or progress lines (the final summary is still printed).
    #[arg(long)]
    pub quiet: bool,
}

/// How the command shows progress: a bar on a terminal, a line per floe otherwise (logs of
/// batch jobs), or nothing.
enum Display {
    Bar(ProgressBar),
    Lines,
    Quiet,
}

fn kn(load: Option<f64>) -> String {
    load.map(|l| format!("{:.1} kN/m", l / 1e3))
        .unwrap_or_else(|| "unbroken".to_string())
}

/// Runs (or continues) an ensemble.
pub fn run(args: EnsembleArgs) -> Result<(), Failure> {
    let config = ensemble::ensemble_config(args.config.as_deref(), &args.overrides)
        .map_err(|e| Failure::Input(e.to_string()))?;
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    let variant = args
        .variant
        .map(|VariantArg::MostVertical| Variant::MostVertical);
    let ensemble = Ensemble::new(config, args.seed, args.samples, variant, shard)?;
    let jobs = jobs_or_cores(args.jobs);
    let nodes = floecrack::study::resources::estimated_nodes(&ensemble.config);
    super::check_memory(nodes, jobs, "ensemble")?;
    let display = Display::for_stderr(args.quiet);
    let warnings: Mutex<BTreeMap<String, usize>> = Mutex::new(BTreeMap::new());
    let on_progress = |p: Progress| match p {
        Progress::Started {
            members,
            already_done,
            already_fractured,
            to_run,
        } => {
            let intro = format!(
                "floecrack {}: {} floes{} into {}, {already_done} already done, {to_run} to run, {} at a time",
                env!("CARGO_PKG_VERSION"),
                members,
                shard
                    .map(|s| format!(" (shard {s} of {} samples)", args.samples))
                    .unwrap_or_default(),
                args.out.display(),
                jobs.min(to_run).max(1)
            );
            match &display {
                Display::Bar(bar) => {
                    bar.println(intro);
                    bar.set_length(members as u64);
                    bar.set_position(already_done as u64);
                    bar.set_message(format!("{already_fractured} broken"));
                    bar.reset_eta();
                }
                Display::Lines => eprintln!("{intro}"),
                Display::Quiet => {}
            }
        }
        Progress::Finished {
            result,
            done,
            fractured,
            members,
        } => {
            if let Ok(mut w) = warnings.lock() {
                for text in &result.warnings {
                    *w.entry(text.clone()).or_default() += 1;
                }
            }
            match &display {
                Display::Bar(bar) => {
                    bar.set_position(done as u64);
                    bar.set_message(format!("{fractured} broken"));
                }
                Display::Lines => eprintln!(
                    "floe {}: {} ({} iterations, {:.1} s); {done}/{members} done, {fractured} broken",
                    result.sample,
                    kn(result.critical_load),
                    result.iterations,
                    result.seconds
                ),
                Display::Quiet => {}
            }
        }
        Progress::Failed { sample, message } => {
            let line = format!("error: floe {sample} failed: {message}");
            match &display {
                Display::Bar(bar) => bar.println(line),
                _ => eprintln!("{line}"),
            }
        }
    };
    let outcome = ensemble::run(&ensemble, &args.out, jobs, &on_progress)?;
    if let Display::Bar(bar) = &display {
        bar.finish_and_clear();
    }
    print_outcome(
        &outcome,
        warnings.into_inner().unwrap_or_default(),
        &args.out,
    )
}

impl Display {
    /// A bar on a terminal, one line per floe otherwise, nothing when `quiet`.
    fn for_stderr(quiet: bool) -> Display {
        if quiet {
            Display::Quiet
        } else if std::io::stderr().is_terminal() {
            let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:30} {pos}/{len} floes, {msg}, {elapsed} elapsed, about {eta} left",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            Display::Bar(bar)
        } else {
            Display::Lines
        }
    }
}

/// Prints the warnings of the floes (the five most common kinds), the ensemble's outcome in
/// one line, and fails naming the samples that failed.
fn print_outcome(
    outcome: &ensemble::Outcome,
    warnings: BTreeMap<String, usize>,
    out: &std::path::Path,
) -> Result<(), Failure> {
    for (text, count) in warnings.iter().take(5) {
        eprintln!("warning ({count} floes): {text}");
    }
    if warnings.len() > 5 {
        eprintln!(
            "warning: {} more kinds of warnings; each floe's are in {}/floes/<sample>.json",
            warnings.len() - 5,
            out.display()
        );
    }
    let mut loads: Vec<f64> = outcome
        .results
        .iter()
        .filter_map(|r| r.critical_load)
        .collect();
    loads.sort_by(f64::total_cmp);
    let distribution = if loads.is_empty() {
        String::new()
    } else {
        format!(
            "; critical load min {:.1}, median {:.1}, max {:.1} kN/m",
            loads[0] / 1e3,
            stats::quantile(&loads, 0.5) / 1e3,
            loads[loads.len() - 1] / 1e3
        )
    };
    println!(
        "{}/{} floes recorded ({} computed now in {:.1} s, {} from before), {} broken{}; results in {}",
        outcome.results.len(),
        outcome.members,
        outcome.computed,
        outcome.seconds,
        outcome.skipped,
        outcome.fractured,
        distribution,
        out.join("results.csv").display()
    );
    if !outcome.failures.is_empty() {
        let samples: Vec<String> = outcome.failures.iter().map(|f| f.0.to_string()).collect();
        return Err(Failure::Run(format!(
            "{} floes failed (samples {}); they are not recorded, and running the same command again retries them",
            outcome.failures.len(),
            samples.join(", ")
        )));
    }
    Ok(())
}
