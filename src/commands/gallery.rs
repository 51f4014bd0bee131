//! `floecrack gallery`: the paper's figures 3 and 4, one random floe per seed, in parallel,
//! with a progress bar on stderr.

use super::run::FieldsArg;
use super::{Failure, jobs_or_cores};
use floecrack::io::config::Config;
use floecrack::io::output;
use floecrack::plot::figures::outcome_words;
use floecrack::study::gallery::{GalleryOptions, check_config, parse_seeds, run_gallery};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// Arguments of `floecrack gallery`.
#[derive(clap::Args)]
pub struct GalleryArgs {
    /// A TOML configuration file; it must use the random network (thickness.kind = "dfn").
    /// Without one: the paper's figure 3 setup (random floes, tension D = 5 mm).
    pub config: Option<PathBuf>,
    /// The seeds of the random thickness networks, one floe (one column) each.
    #[arg(long, default_value = "1,2,3,4", value_name = "S1,S2,...")]
    pub seeds: String,
    /// Override one key, e.g. --set mesh.nx=100 (repeatable; applied after the file).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// The output folder.
    #[arg(long, default_value = "out/gallery")]
    pub out: PathBuf,
    /// Floes run at the same time (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Which fields each floe writes for ParaView.
    #[arg(long, value_enum, default_value = "final")]
    pub fields: FieldsArg,
    /// Side of each panel of gallery.png, in pixels.
    #[arg(long, default_value_t = 420, value_parser = clap::value_parser!(u32).range(120..=2000))]
    pub panel_size: u32,
    /// No progress bar (errors still go to stderr).
    #[arg(long)]
    pub quiet: bool,
}

/// The paper's figure 3 (random floes under tension), the gallery's setup without a file.
const FIGURE_3: [&str; 2] = ["thickness.kind=dfn", "loading.kind=tension"];

/// Runs the gallery and writes its outputs.
pub fn run(args: GalleryArgs) -> Result<(), Failure> {
    let seeds = parse_seeds(&args.seeds).map_err(|e| Failure::Input(e.to_string()))?;
    let overrides: Vec<String> = match args.config {
        Some(_) => args.overrides.clone(),
        None => FIGURE_3
            .iter()
            .map(|s| s.to_string())
            .chain(args.overrides.iter().cloned())
            .collect(),
    };
    let config = Config::load(args.config.as_deref(), &overrides)
        .map_err(|e| Failure::Input(e.to_string()))?;
    check_config(&config).map_err(|e| Failure::Input(e.to_string()))?;
    output::prepare_dir(&args.out).map_err(|e| Failure::Input(e.to_string()))?;
    let jobs = jobs_or_cores(args.jobs);
    if jobs == 0 {
        return Err(Failure::Input("--jobs must be at least 1".to_string()));
    }
    let nodes = floecrack::study::resources::estimated_nodes(&config);
    super::check_memory(nodes, jobs.min(seeds.len()), "gallery")?;
    let options = GalleryOptions {
        seeds,
        jobs,
        fields: args.fields.into(),
        panel_px: args.panel_size,
    };
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(options.seeds.len() as u64);
        bar.set_style(
            ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} floes {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        bar.set_message(format!("({jobs} at a time)"));
        bar.tick();
        bar
    };
    let warnings: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());
    let summary = run_gallery(&config, &args.out, &options, |seed, result| {
        let what = match result {
            Ok(run) => {
                if let Ok(mut w) = warnings.lock() {
                    w.extend(run.report.warnings.iter().cloned());
                }
                outcome_words(run.report.critical_load, run.report.fractured)
            }
            Err(_) => "failed".to_string(),
        };
        bar.set_message(format!("(seed {seed}: {what})"));
        bar.inc(1);
    })
    .inspect_err(|_| bar.abandon())?;
    bar.finish_and_clear();
    super::print_warning_counts(&warnings.into_inner().unwrap_or_default());
    for floe in &summary.floes {
        println!(
            "seed {}: {} (min s = {:.3}, {} iterations, {:.1} s) in {}",
            floe.seed,
            outcome_words(floe.critical_load, floe.fractured),
            floe.min_phase,
            floe.iterations,
            floe.seconds,
            args.out.join(&floe.folder).display()
        );
    }
    println!(
        "gallery of {} floes in {:.1} s: {}",
        summary.floes.len(),
        summary.seconds,
        args.out.join(&summary.figure).display()
    );
    Ok(())
}
