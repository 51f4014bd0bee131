//! `floecrack run`: one floe, with progress on stderr and its outputs in a folder.

use super::Failure;
use floecrack::io::config::Config;
use floecrack::io::fields::FieldOutput;
use floecrack::io::output;
use floecrack::plot::figures::outcome_words_with;
use floecrack::study::experiment::{Floe, describe_step};
use floecrack::study::record::{RecordOptions, run_recorded};
use floecrack::study::resources::with_threads;
use std::path::PathBuf;

/// Which VTU files a run writes (`--fields`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FieldsArg {
    /// No VTU files.
    None,
    /// `fields.vtu`, the final state.
    Final,
    /// `fields.vtu`, one `steps/step-NNNN.vtu` per load step and the collection `steps.pvd`.
    Steps,
}

impl From<FieldsArg> for FieldOutput {
    fn from(arg: FieldsArg) -> Self {
        match arg {
            FieldsArg::None => FieldOutput::None,
            FieldsArg::Final => FieldOutput::Final,
            FieldsArg::Steps => FieldOutput::Steps,
        }
    }
}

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
    /// Which fields to write for ParaView.
    #[arg(long, value_enum, default_value = "final")]
    pub fields: FieldsArg,
    /// Print no progress lines (warnings and errors still go to stderr).
    #[arg(long)]
    pub quiet: bool,
    /// Solve the intact floe once at load factor 1 and report the largest ratio of the
    /// driving energy to the AT1 onset value 3G/(16ℓ₀), where it occurs and the load factor
    /// at which damage would start (stdout and OUT/check.json); no staggered solve.
    #[arg(long)]
    pub check_elastic: bool,
    /// Threads of the floe's sparse factorisations and triangular solves (default 1: two
    /// were slower on 2 cores at the paper's sizes); the numbers do not depend on it.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}

/// Runs one floe and writes its outputs.
pub fn run(args: RunArgs) -> Result<(), Failure> {
    let config = Config::load(args.config.as_deref(), &args.overrides)
        .map_err(|e| Failure::Input(e.to_string()))?;
    super::check_memory(
        floecrack::study::resources::estimated_nodes(&config),
        1,
        "run",
    )?;
    output::prepare_dir(&args.out).map_err(|e| Failure::Input(e.to_string()))?;
    let mut floe = Floe::new(&config).map_err(|e| match e {
        // A problem the configuration could not see (a thickness grid that misses a node of
        // the mesh) is bad input.
        floecrack::solver::SolverError::Problem(p) => {
            Failure::Input(format!("setting up the floe: {p}"))
        }
        e => Failure::Run(format!("setting up the floe: {e}")),
    })?;
    if args.check_elastic {
        let check = floe
            .check_elastic()
            .map_err(|e| Failure::Run(e.to_string()))?;
        output::write_check(&args.out.join("check.json"), &check)
            .map_err(|e| Failure::Run(e.to_string()))?;
        let at2 = if check.model == floecrack::physics::material::FractureModel::At2 {
            " (material.model = at2 has no elastic threshold: AT1's numbers for the same G and ℓ)"
        } else {
            ""
        };
        println!(
            "elastic check{at2}: largest h·Ψ / (3G/(16ℓ₀)) = {:.6e} at element {} ({:.3}, {:.3}) m; damage starts at load factor {:.6e}; results in {}",
            check.ratio,
            check.element,
            check.point[0],
            check.point[1],
            check.onset_load_factor,
            args.out.display()
        );
        return Ok(());
    }
    let info = floe.mesh_info();
    let kind = config.loading.kind;
    if !args.quiet {
        eprintln!(
            "floecrack {}: {} nodes, {} triangles, {} m cells, loading {kind:?}",
            env!("CARGO_PKG_VERSION"),
            info.nodes,
            info.triangles,
            info.cell_size,
        );
    }
    let options = RecordOptions {
        fields: args.fields.into(),
    };
    let loading = floe.labels().loading.clone();
    let threads = super::threads_or_cores(args.threads)?;
    floe.set_threads(threads);
    let run = with_threads(threads, || {
        run_recorded(&config, &mut floe, &args.out, options, |index, step| {
            if !args.quiet {
                eprintln!("{}", describe_step(index, &loading, step));
            }
        })
    })
    .map_err(Failure::Run)?
    .map_err(|e| Failure::Run(e.to_string()))?;
    let report = &run.report;
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    let verdict = match report.critical_load_factor {
        Some(factor) => format!("critical load factor {factor}"),
        None => outcome_words_with(report.critical_load, report.fractured, |kn| {
            format!("{kn:.1}")
        }),
    };
    // A free floe under forces: what a discrete-element model acts on.
    let verdict = match &report.outcome {
        Some(o) => format!(
            "{verdict}; {} ({} {})",
            o.verdict.name(),
            o.pieces,
            if o.pieces == 1 { "piece" } else { "pieces" }
        ),
        None => verdict,
    };
    let settled = match report.settle.last() {
        Some(last) => format!(
            "; crack settled in {} displacement steps, {} iterations{}",
            report.settle.len(),
            report.settle.iter().map(|s| s.iterations).sum::<usize>(),
            if last.fractured {
                format!(", {} pieces", report.fragments.count)
            } else {
                ", not separated".to_string()
            }
        ),
        None => String::new(),
    };
    println!(
        "{verdict} ({} load steps, {} iterations{settled}, {:.1} s); results in {}",
        report.steps.len(),
        report.steps.iter().map(|s| s.iterations).sum::<usize>(),
        report.seconds,
        args.out.display()
    );
    Ok(())
}
