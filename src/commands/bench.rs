//! `floecrack bench`: the cost of one staggered iteration per mesh, and whole-run cases,
//! optionally beside the paper's plain method measured in the same run.

use super::Failure;
use floecrack::io::config::{Config, ConfigSource};
use floecrack::io::output::write_atomic;
use floecrack::study::bench::{
    Case, CaseBench, MeshBench, PLAIN_METHOD, bench_case, bench_mesh, case_config,
};
use floecrack::study::resources::with_threads;
use std::path::PathBuf;

/// Arguments of `floecrack bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Mesh sizes n (an n × n mesh of the 1 km floe), comma-separated; `--mesh ""` for none.
    #[arg(long, value_delimiter = ',', default_value = "100,200,400")]
    pub mesh: Vec<String>,
    /// Staggered iterations measured per mesh.
    #[arg(long, default_value_t = 10)]
    pub iterations: usize,
    /// Also run these whole cases: uniform-ramp, line-ramp, dfn-tension, ensemble-20, or all
    /// of these (repeatable); and dfn-ramps (the ramps of random floes 1–9, not in all).
    #[arg(long = "case", value_name = "NAME")]
    pub cases: Vec<String>,
    /// Also measure the paper's plain method (direct solves of both systems every iteration,
    /// no acceleration, the full ramp) right after each measurement, and print the ratio.
    #[arg(long)]
    pub baseline: bool,
    /// Override a configuration key for every measurement, e.g. --set solver.phase_solver=direct.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Also run every case with this override added to the --set ones (repeatable), e.g.
    /// --compare loading.breaking=accelerated, right after it, and print the ratios.
    #[arg(long = "compare", value_name = "KEY=VALUE")]
    pub compare: Vec<String>,
    /// Also write the figures as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Threads of each floe's sparse factorisations and triangular solves (the ensemble's
    /// floes keep one each); with more than one, `cpu s` counts the calling thread only.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub threads: usize,
}

/// The measured configuration: the defaults without the settled crack (the benchmark times
/// the paper's ramp; `--set fracture.settle=true` times both), then `overrides`.
fn config_with(overrides: &[String]) -> Result<Config, Failure> {
    let mut all = vec!["fracture.settle=false".to_string()];
    all.extend(overrides.iter().cloned());
    Config::from_source(&ConfigSource {
        file: None,
        overrides: all,
    })
    .map_err(|e| Failure::Input(e.to_string()))
}

fn plain_overrides(overrides: &[String]) -> Vec<String> {
    let mut all = overrides.to_vec();
    all.extend(PLAIN_METHOD.iter().map(|s| s.to_string()));
    all
}

fn print_mesh(label: &str, b: &MeshBench) {
    let c = &b.iteration;
    println!(
        "{:>6} {:>9} {:>9} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>9.4} {:>9.4} {:>8}",
        format!("{}²", b.nx),
        label,
        b.nodes,
        c.elasticity_assembly,
        c.elasticity_factor,
        c.elasticity_solve,
        c.phase_assembly,
        c.phase_solve,
        c.total,
        c.total_cpu,
        b.peak_memory_bytes
            .map(|m| format!("{:.0}", m as f64 / 1e6))
            .unwrap_or_else(|| "?".to_string())
    );
}

fn print_case(label: &str, r: &CaseBench) {
    let kn = |l: Option<f64>| l.map_or("none".to_string(), |l| format!("{:.0}", l / 1e3));
    println!(
        "case {} ({label}): {:.2} s{}, {} iterations{}{}, {}",
        r.case,
        r.seconds,
        r.cpu_seconds
            .map(|c| format!(" ({c:.2} s CPU)"))
            .unwrap_or_default(),
        r.iterations,
        if r.load_steps > 0 {
            // One floe at a time: the staggered iteration's mean cost over the whole run
            // (the per-iteration target's measure; the mesh table's is one ramp step's).
            format!(
                " in {} load steps ({:.3} s per iteration)",
                r.load_steps,
                r.cpu_seconds.unwrap_or(r.seconds) / r.iterations.max(1) as f64
            )
        } else {
            String::new()
        },
        if r.timings.elasticity_factorizations > 0 {
            format!(
                ", {} elasticity factorisations",
                r.timings.elasticity_factorizations
            )
        } else {
            String::new()
        },
        match r.critical_load {
            Some(l) => format!("critical load {:.0} kN/m", l / 1e3),
            None if !r.critical_loads.is_empty() => format!(
                "critical loads {} kN/m",
                r.critical_loads
                    .iter()
                    .map(|&l| kn(l))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            None if r.load_steps == 0 => "floes run in parallel".to_string(),
            None if r.fractured => "fractured".to_string(),
            None => "not fractured".to_string(),
        }
    );
}

/// The ratios of a run `other` to the run `r` of the same case: iterations, factorisations
/// and time (CPU time where both have it).
fn print_ratios(what: &str, r: &CaseBench, other: &CaseBench) {
    let ratio = |a: usize, b: usize| {
        if b > 0 {
            format!("{:.2}", a as f64 / b as f64)
        } else {
            "-".to_string()
        }
    };
    let time = match (other.cpu_seconds, r.cpu_seconds) {
        (Some(o), Some(r)) => format!("{:.2} in CPU time", o / r),
        _ => format!("{:.2} in wall time", other.seconds / r.seconds),
    };
    println!(
        "     {what} / floecrack: iterations {}, factorisations {}, {time}{}",
        ratio(other.iterations, r.iterations),
        ratio(
            other.timings.elasticity_factorizations,
            r.timings.elasticity_factorizations
        ),
        if other.critical_load == r.critical_load && other.critical_loads == r.critical_loads {
            ", the same critical loads"
        } else {
            ", different critical loads"
        }
    );
}

/// Runs the benchmark and prints a table, inside a pool of `--threads` threads.
pub fn run(args: BenchArgs) -> Result<(), Failure> {
    if args.threads == 0 {
        return Err(Failure::Input(
            "--threads must be at least 1, got 0".to_string(),
        ));
    }
    with_threads(args.threads, || run_in_pool(args)).map_err(Failure::Run)?
}

/// The benchmark of [`run`], on the pool it started.
fn run_in_pool(args: BenchArgs) -> Result<(), Failure> {
    let threads = args.threads;
    let base = config_with(&args.overrides)?;
    let plain = config_with(&plain_overrides(&args.overrides))?;
    let (sizes, cases) = parse_sizes_and_cases(&args)?;
    let mut meshes = Vec::new();
    let mut plain_meshes = Vec::new();
    if !sizes.is_empty() {
        println!(
            "{:>6} {:>9} {:>9} {:>10} {:>10} {:>10} {:>10} {:>10} {:>9} {:>9} {:>8}",
            "mesh",
            "method",
            "nodes",
            "el.asm s",
            "el.fact s",
            "el.solve s",
            "ph.asm s",
            "ph.solve s",
            "total s",
            "cpu s",
            "peak MB"
        );
    }
    for &n in &sizes {
        let b = bench_mesh(&base, n, args.iterations, threads)
            .map_err(|e| Failure::Run(format!("mesh {n}: {e}")))?;
        print_mesh("floecrack", &b);
        if args.baseline {
            let p = bench_mesh(&plain, n, args.iterations, threads)
                .map_err(|e| Failure::Run(format!("mesh {n}: {e}")))?;
            print_mesh("plain", &p);
            println!(
                "{:>6} {:>9} one iteration {:.1}× faster ({:.1}× in CPU time)",
                "",
                "",
                p.iteration.total / b.iteration.total,
                p.iteration.total_cpu / b.iteration.total_cpu
            );
            plain_meshes.push(p);
        }
        meshes.push(b);
    }
    let mut case_results = Vec::new();
    let mut plain_cases = Vec::new();
    let mut compared_cases = Vec::new();
    let mut compared_overrides = args.overrides.clone();
    compared_overrides.extend_from_slice(&args.compare);
    if !args.compare.is_empty() {
        // Fail on a bad --compare before any case runs.
        config_with(&compared_overrides)?;
    }
    for case in cases {
        let config =
            case_config(case, &args.overrides).map_err(|e| Failure::Input(e.to_string()))?;
        let r = bench_case(case, &config, threads)
            .map_err(|e| Failure::Run(format!("{}: {e}", case.name())))?;
        print_case("floecrack", &r);
        if args.baseline {
            let config = case_config(case, &plain_overrides(&args.overrides))
                .map_err(|e| Failure::Input(e.to_string()))?;
            let p = bench_case(case, &config, threads)
                .map_err(|e| Failure::Run(format!("{}: {e}", case.name())))?;
            print_case("plain", &p);
            let cpu_ratio = match (p.cpu_seconds, r.cpu_seconds) {
                (Some(p), Some(r)) => format!(" ({:.1}× in CPU time)", p / r),
                _ => String::new(),
            };
            println!("     {:.1}× faster{cpu_ratio}", p.seconds / r.seconds);
            plain_cases.push(p);
        }
        if !args.compare.is_empty() {
            let config = case_config(case, &compared_overrides)
                .map_err(|e| Failure::Input(e.to_string()))?;
            let q = bench_case(case, &config, threads)
                .map_err(|e| Failure::Run(format!("{}: {e}", case.name())))?;
            print_case("compared", &q);
            print_ratios("compared", &r, &q);
            compared_cases.push(q);
        }
        case_results.push(r);
    }
    if let Some(path) = &args.json {
        let doc = serde_json::json!({
            "version": env!("CARGO_PKG_VERSION"),
            "overrides": args.overrides,
            "meshes": meshes,
            "cases": case_results,
            "plain": {"overrides": PLAIN_METHOD, "meshes": plain_meshes, "cases": plain_cases},
            "compared": {"overrides": args.compare, "cases": compared_cases},
        });
        let text = serde_json::to_string_pretty(&doc).map_err(|e| Failure::Run(e.to_string()))?;
        write_atomic(path, text.as_bytes()).map_err(|e| Failure::Input(e.to_string()))?;
    }
    Ok(())
}

/// The mesh sizes (each admitted by the memory check) and the cases `args` asks for.
fn parse_sizes_and_cases(args: &BenchArgs) -> Result<(Vec<usize>, Vec<Case>), Failure> {
    let mut sizes = Vec::new();
    for m in args.mesh.iter().filter(|m| !m.trim().is_empty()) {
        match m.trim().parse::<usize>() {
            Ok(n) if n > 0 => {
                let nodes = (n as u64 + 1).saturating_mul(n as u64 + 1);
                super::check_memory(Some(nodes), 1, &format!("bench --mesh {n}"))?;
                sizes.push(n)
            }
            _ => {
                return Err(Failure::Input(format!(
                    "--mesh: `{m}` is not a mesh size (a whole number of at least 1)"
                )));
            }
        }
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
                    "--case {name}: unknown case (expected uniform-ramp, line-ramp, dfn-tension, ensemble-20, dfn-ramps or all)"
                ))
            })?);
        }
    }
    Ok((sizes, cases))
}
