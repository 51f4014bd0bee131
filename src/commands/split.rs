//! `floecrack split`: the discrete-element model's question in one call — does this floe
//! break under these contact forces, and into which pieces?

use super::Failure;
use floecrack::io::config::ConfigSource;
use floecrack::io::fields::FieldOutput;
use floecrack::io::output;
use floecrack::post::fragments;
use floecrack::study::experiment::Floe;
use floecrack::study::record::{RecordOptions, run_recorded};
use floecrack::study::resources::with_threads;
use floecrack::study::split::{self, SplitFloe, SplitOptions};
use std::path::PathBuf;

/// Arguments of `floecrack split`.
#[derive(clap::Args)]
pub struct SplitArgs {
    /// The floe: a GeoJSON Polygon, Feature or FeatureCollection with one polygon (m); a
    /// `thickness` property (m) sets its intact thickness, its `id` becomes each piece's
    /// `parent`.
    pub floe: PathBuf,
    /// The contact forces: the DEM's seven-column CSV rows `other_id, Fx, Fy, px, py, torque,
    /// overlap`.
    #[arg(long)]
    pub contacts: PathBuf,
    /// A TOML configuration for everything else (mesh sizes, thickness field, material).
    pub config: Option<PathBuf>,
    /// Override one key, e.g. --set mesh.cell_size=10 (repeatable; applied last).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Keep raising the load factor past 1 until the floe breaks, and report the critical
    /// load factor.
    #[arg(long)]
    pub ramp: bool,
    /// The width of boundary (m) each contact force is spread over (default two fine cells).
    #[arg(long)]
    pub width: Option<f64>,
    /// The output folder.
    #[arg(long, default_value = "out/split")]
    pub out: PathBuf,
    /// Threads of the floe's sparse factorisations and triangular solves (default 1: two
    /// were slower on 2 cores at the paper's sizes); the numbers do not depend on it.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}

/// Runs the split and writes `fragments.geojson` and `summary.json` (with the run's other
/// files) into the output folder.
pub fn run(args: SplitArgs) -> Result<(), Failure> {
    let input = |e: floecrack::io::config::ConfigError| Failure::Input(e.to_string());
    let floe = SplitFloe::read(&args.floe).map_err(input)?;
    let contacts = split::read_contacts(&args.contacts).map_err(input)?;
    let user = ConfigSource {
        file: ConfigSource::read_file(args.config.as_deref()).map_err(input)?,
        overrides: args.overrides.clone(),
    };
    let options = SplitOptions {
        width: args.width,
        ramp: args.ramp,
    };
    let config = split::split_config(&floe, &contacts, &options, &user).map_err(input)?;
    let parent = floe.id;
    super::check_memory(
        floecrack::study::resources::estimated_nodes(&config),
        1,
        "split",
    )?;
    output::prepare_dir(&args.out).map_err(|e| Failure::Input(e.to_string()))?;
    let mut floe =
        Floe::new(&config).map_err(|e| Failure::Run(format!("setting up the floe: {e}")))?;
    let record = RecordOptions {
        fields: FieldOutput::Final,
    };
    let threads = super::threads_or_cores(args.threads)?;
    floe.set_threads(threads);
    let run = with_threads(threads, || {
        run_recorded(&config, &mut floe, &args.out, record, |_, _| {})
    })
    .map_err(Failure::Run)?
    .map_err(|e| Failure::Run(e.to_string()))?;
    // The pieces, whole floe included when it held, each with its parent.
    let pieces = floe.fragments();
    let mut text = serde_json::to_string_pretty(&fragments::geojson(&pieces, parent.as_ref()))
        .map_err(|e| Failure::Run(e.to_string()))?;
    text.push('\n');
    output::write_atomic(&args.out.join("fragments.geojson"), text.as_bytes())
        .map_err(|e| Failure::Run(e.to_string()))?;
    let report = &run.report;
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    println!(
        "{} ({} load steps, {:.1} s); pieces in {}",
        verdict_line(report, pieces.pieces.len()),
        report.steps.len(),
        report.seconds,
        args.out.join("fragments.geojson").display()
    );
    Ok(())
}

/// The printed verdict: the outcome, the critical factor with its bracket, the damage or
/// the crack's direction against the forces' stress, and the model it holds for.
fn verdict_line(report: &floecrack::protocols::RunReport, n: usize) -> String {
    let Some(o) = &report.outcome else {
        return format!("{n} pieces");
    };
    let model = match &o.split_mode {
        None => "the paper's model, no energy split".to_string(),
        Some(mode) => format!("{} split, {mode} mode", o.split),
    };
    let factor = match report.bracket {
        Some(b) => format!(
            " at load factor {:.3} (held at {})",
            b.broken,
            b.held
                .map_or("none tried".to_string(), |h| format!("{h:.3}"))
        ),
        None => format!(" up to load factor {}", o.load_factor_asked),
    };
    let what = match o.verdict {
        floecrack::protocols::report::Verdict::Splits => {
            let crack = o.crack.map_or(String::new(), |c| {
                format!(
                    ", longest crack {:.0} m at {:.0}° to the forces' major stress axis",
                    c.length, c.angle_to_major_deg
                )
            });
            format!("splits{factor} into {n} pieces{crack}")
        }
        floecrack::protocols::report::Verdict::Crushed => format!(
            "crushed{factor}: one piece, {:.0} m² damaged ({:.1} %), no piece separated",
            o.damaged_area,
            100.0 * o.damaged_fraction
        ),
        floecrack::protocols::report::Verdict::Holds => format!("holds{factor} (one piece)"),
    };
    format!("{what}; {model}")
}
