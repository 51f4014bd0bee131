//! `floecrack bench`: the cost of one staggered iteration per mesh, and whole-run cases.

use super::Failure;
use floecrack::bench::{Case, bench_case, bench_mesh, case_config};
use floecrack::config::{Config, ConfigSource};
use floecrack::output::write_atomic;
use std::path::PathBuf;

/// Arguments of `floecrack bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Mesh sizes n (an n × n mesh of the 1 km floe), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "100,200,400")]
    pub mesh: Vec<usize>,
    /// Staggered iterations measured per mesh.
    #[arg(long, default_value_t = 10)]
    pub iterations: usize,
    /// Also run these whole cases: uniform-ramp, line-ramp, dfn-tension, or all (repeatable).
    #[arg(long = "case", value_name = "NAME")]
    pub cases: Vec<String>,
    /// Override a configuration key for every measurement, e.g. --set solver.phase_solver=direct.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Also write the figures as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// Runs the benchmark and prints a table.
pub fn run(args: BenchArgs) -> Result<(), Failure> {
    let base = Config::from_source(&ConfigSource {
        file: None,
        overrides: args.overrides.clone(),
    })
    .map_err(|e| Failure::Input(e.to_string()))?;
    if args.mesh.contains(&0) {
        return Err(Failure::Input(
            "--mesh: sizes must be at least 1".to_string(),
        ));
    }
    if args.iterations == 0 {
        return Err(Failure::Input(
            "--iterations must be at least 1".to_string(),
        ));
    }
    let mut cases = Vec::new();
    for name in &args.cases {
        if name == "all" {
            cases.extend(Case::ALL);
        } else {
            cases.push(Case::from_name(name).ok_or_else(|| {
                Failure::Input(format!(
                    "--case {name}: unknown case (expected uniform-ramp, line-ramp, dfn-tension or all)"
                ))
            })?);
        }
    }
    let mut meshes = Vec::new();
    println!(
        "{:>6} {:>9} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>9}",
        "mesh",
        "nodes",
        "el.asm s",
        "el.fact s",
        "el.solve s",
        "ph.asm s",
        "ph.solve s",
        "total s",
        "peak MB"
    );
    for &n in &args.mesh {
        let b = bench_mesh(&base, n, args.iterations)
            .map_err(|e| Failure::Run(format!("mesh {n}: {e}")))?;
        let c = &b.iteration;
        println!(
            "{:>6} {:>9} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>9}",
            format!("{n}²"),
            b.nodes,
            c.elasticity_assembly,
            c.elasticity_factor,
            c.elasticity_solve,
            c.phase_assembly,
            c.phase_solve,
            c.total,
            b.peak_memory_bytes
                .map(|m| format!("{:.0}", m as f64 / 1e6))
                .unwrap_or_else(|| "?".to_string())
        );
        meshes.push(b);
    }
    let mut case_results = Vec::new();
    for case in cases {
        let config =
            case_config(case, &args.overrides).map_err(|e| Failure::Input(e.to_string()))?;
        let r =
            bench_case(case, &config).map_err(|e| Failure::Run(format!("{}: {e}", case.name())))?;
        println!(
            "case {}: {:.2} s, {} iterations in {} load steps, {}",
            r.case,
            r.seconds,
            r.iterations,
            r.load_steps,
            match r.critical_load {
                Some(l) => format!("critical load {:.0} kN/m", l / 1e3),
                None if r.fractured => "fractured".to_string(),
                None => "not fractured".to_string(),
            }
        );
        case_results.push(r);
    }
    if let Some(path) = &args.json {
        let doc = serde_json::json!({
            "version": env!("CARGO_PKG_VERSION"),
            "overrides": args.overrides,
            "meshes": meshes,
            "cases": case_results,
        });
        let text = serde_json::to_string_pretty(&doc).map_err(|e| Failure::Run(e.to_string()))?;
        write_atomic(path, text.as_bytes()).map_err(|e| Failure::Input(e.to_string()))?;
    }
    Ok(())
}
