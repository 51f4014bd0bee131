//! Benchmarks: the cost of one staggered iteration per mesh, and whole runs of standard
//! cases. Wall-clock medians on a shared machine are noisy: compare figures measured in the
//! same run.

use crate::io::config::{Config, ConfigError, ConfigSource, LoadingKind, ThicknessKind};
use crate::solver::{SolverError, Timings};
use crate::study::ensemble::{self, Ensemble, EnsembleError};
use crate::study::experiment::Floe;
use serde::Serialize;
use std::time::Instant;

/// The `--set` overrides that select the paper's plain method: a direct factorisation of
/// both systems every iteration, plain alternation, every load of the ramp, each step to
/// the paper's ϵ = 1e-6 with the plain stop and the fixed inner tolerance, and plain
/// iterations in the breaking step.
pub const PLAIN_METHOD: [&str; 8] = [
    "solver.elasticity_solver=direct",
    "solver.phase_solver=direct",
    "solver.acceleration=none",
    "loading.search=ramp",
    "loading.tolerance=1e-6",
    "loading.rate_aware=false",
    "loading.inner_tolerance=fixed",
    "loading.breaking=plain",
];

/// The median cost of each part of one staggered iteration, seconds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct IterationCost {
    pub elasticity_assembly: f64,
    /// The factorisation time averaged over the iterations (the lagged-factor solver
    /// refactorises only some of them).
    pub elasticity_factor: f64,
    pub elasticity_solve: f64,
    pub phase_assembly: f64,
    pub phase_solve: f64,
    /// Median of the whole iteration.
    pub total: f64,
    /// Median of the whole iteration in CPU time of the thread, which a busy machine
    /// disturbs less than wall-clock time.
    pub total_cpu: f64,
}

/// The figures of one mesh.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshBench {
    pub nx: usize,
    pub ny: usize,
    pub nodes: usize,
    pub iteration: IterationCost,
    /// Iterations measured.
    pub iterations: usize,
    /// Entries of the elasticity and phase-field Cholesky factors.
    pub factor_entries: [usize; 2],
    /// Peak resident memory of the process so far (VmHWM), bytes; `None` where the system
    /// does not report it.
    pub peak_memory_bytes: Option<u64>,
}

/// The median of a list (the mean of the middle two for an even count).
pub fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

/// CPU time consumed by the calling thread, seconds (Linux and other POSIX systems); falls
/// back to 0 where the clock is missing, so only differences of two readings matter.
pub fn thread_cpu_seconds() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid, writable timespec for the duration of the call.
    let status = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    if status == 0 {
        t.tv_sec as f64 + 1e-9 * t.tv_nsec as f64
    } else {
        0.0
    }
}

/// The peak resident set size of this process, bytes (Linux `/proc/self/status`, VmHWM).
pub fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Measures `iterations` staggered iterations of the uniform floe on an `n` × `n` mesh, as
/// in one step of its traction ramp: three untimed iterations at 50 kN/m from the intact
/// state, then the load raised to 55 kN/m and the iterations timed (the phase field moves by
/// 1e-2 … 1e-5 per iteration, as in the ramp's steps). `base` gives every other setting
/// (solver choices included); the factorisations and solves run on `threads` threads of the
/// current rayon pool.
pub fn bench_mesh(
    base: &Config,
    n: usize,
    iterations: usize,
    threads: usize,
) -> Result<MeshBench, SolverError> {
    let mut config = base.clone();
    config.mesh.nx = n;
    config.mesh.ny = n;
    config.thickness.kind = ThicknessKind::Uniform;
    config.loading.kind = LoadingKind::TractionRamp;
    let mut floe = Floe::new(&config)?;
    floe.set_threads(threads);
    let solver = floe.solver_mut();
    solver.set_linear_tolerance_for(config.solver.tolerance);
    // The paper's problem carries the unit traction: the load factor is L in N/m.
    solver.set_load_factor(50e3);
    for _ in 0..3 {
        solver.solve_displacement()?;
        solver.solve_phase()?;
    }
    solver.set_load_factor(55e3);
    let mut parts: [Vec<f64>; 6] = Default::default();
    let mut cpu = Vec::with_capacity(iterations);
    for _ in 0..iterations {
        solver.reset_timings();
        let started = Instant::now();
        let cpu_started = thread_cpu_seconds();
        solver.solve_displacement()?;
        solver.solve_phase()?;
        let total = started.elapsed().as_secs_f64();
        cpu.push(thread_cpu_seconds() - cpu_started);
        let t: Timings = solver.timings();
        for (list, v) in parts.iter_mut().zip([
            t.elasticity_assembly,
            t.elasticity_factor,
            t.elasticity_solve,
            t.phase_assembly,
            t.phase_solve,
            total,
        ]) {
            list.push(v);
        }
    }
    let factor_mean = parts[1].iter().sum::<f64>() / iterations.max(1) as f64;
    let iteration = IterationCost {
        elasticity_assembly: median(&mut parts[0]),
        elasticity_factor: factor_mean,
        elasticity_solve: median(&mut parts[2]),
        phase_assembly: median(&mut parts[3]),
        phase_solve: median(&mut parts[4]),
        total: median(&mut parts[5]),
        total_cpu: median(&mut cpu),
    };
    Ok(MeshBench {
        nx: n,
        ny: n,
        nodes: solver.mesh().node_count(),
        iteration,
        iterations,
        factor_entries: {
            let (e, p) = solver.factor_sizes();
            [e, p]
        },
        peak_memory_bytes: peak_memory_bytes(),
    })
}

/// A standard whole-run case of the benchmark.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    /// The uniform floe's traction ramp (paper section 3.3 setup).
    UniformRamp,
    /// The ramp of a floe with one vertical spanning line of height 0.2 m.
    LineRamp,
    /// A random floe under the paper's tension (eq. 11) that cracks through, to convergence.
    DfnTension,
    /// The traction ramps of 20 random floes, as `floecrack ensemble --samples 20`, with as
    /// many floes at a time as there are cores.
    Ensemble20,
    /// The traction ramps of the random floes of seeds 1–9, one after the other on one
    /// thread (not part of [`Case::ALL`]: about a minute on the paper's mesh).
    DfnRamps,
}

/// The seeds of [`Case::DfnRamps`].
pub const DFN_RAMP_SEEDS: std::ops::RangeInclusive<u64> = 1..=9;

impl Case {
    /// All cases, in the order they are reported.
    pub const ALL: [Case; 4] = [
        Case::UniformRamp,
        Case::LineRamp,
        Case::DfnTension,
        Case::Ensemble20,
    ];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Case::UniformRamp => "uniform-ramp",
            Case::LineRamp => "line-ramp",
            Case::DfnTension => "dfn-tension",
            Case::Ensemble20 => "ensemble-20",
            Case::DfnRamps => "dfn-ramps",
        }
    }

    /// The case called `name`.
    pub fn from_name(name: &str) -> Option<Case> {
        Case::ALL
            .into_iter()
            .chain([Case::DfnRamps])
            .find(|c| c.name() == name)
    }

    /// The `--set` overrides that turn the paper's setup into this case.
    pub fn overrides(self) -> &'static [&'static str] {
        match self {
            Case::UniformRamp => &[],
            Case::LineRamp => &["thickness.kind=line", "thickness.height=0.2"],
            Case::DfnTension => &[
                "thickness.kind=dfn",
                "thickness.seed=1",
                "loading.kind=tension",
            ],
            Case::Ensemble20 => &["thickness.kind=dfn", "thickness.seed=1"],
            Case::DfnRamps => &["thickness.kind=dfn"],
        }
    }
}

/// The figures of one whole run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseBench {
    pub case: &'static str,
    /// Wall-clock time, s.
    pub seconds: f64,
    /// CPU time of the thread that ran it, s (`None` for the parallel ensemble).
    pub cpu_seconds: Option<f64>,
    pub iterations: usize,
    pub load_steps: usize,
    pub fractured: bool,
    /// N/m, traction ramps only.
    pub critical_load: Option<f64>,
    /// N/m, floe by floe, for [`Case::DfnRamps`] (empty otherwise).
    pub critical_loads: Vec<Option<f64>>,
    pub timings: Timings,
}

/// The configuration of a case: the paper's setup without the settled crack (a case times
/// the ramp, which finds the critical load; `fracture.settle=true` among `extra` times both),
/// with the case's overrides, then the caller's.
pub fn case_config(case: Case, extra: &[String]) -> Result<Config, ConfigError> {
    let mut overrides = vec!["fracture.settle=false".to_string()];
    overrides.extend(case.overrides().iter().map(|s| s.to_string()));
    overrides.extend_from_slice(extra);
    Config::from_source(&ConfigSource {
        file: None,
        overrides,
    })
}

/// Runs one case end to end, each floe's factorisations and solves on `threads` threads of
/// the current rayon pool (the ensemble's floes on one thread each).
pub fn bench_case(case: Case, config: &Config, threads: usize) -> Result<CaseBench, BenchError> {
    match case {
        Case::Ensemble20 => return bench_ensemble(config, 20),
        Case::DfnRamps => return bench_floes(config, threads),
        _ => {}
    }
    let started = Instant::now();
    let cpu_started = thread_cpu_seconds();
    let mut floe = Floe::new(config)?;
    floe.set_threads(threads);
    let report = floe.run(|_, _| {})?;
    Ok(CaseBench {
        case: case.name(),
        seconds: started.elapsed().as_secs_f64(),
        cpu_seconds: Some(thread_cpu_seconds() - cpu_started),
        iterations: report.steps.iter().map(|s| s.iterations).sum(),
        load_steps: report.steps.len(),
        fractured: report.fractured,
        critical_load: report.critical_load,
        critical_loads: Vec::new(),
        timings: report.timings,
    })
}

/// Runs the floes of [`Case::DfnRamps`] one after the other; the figures add up over them.
fn bench_floes(config: &Config, threads: usize) -> Result<CaseBench, BenchError> {
    let started = Instant::now();
    let cpu_started = thread_cpu_seconds();
    let mut total = CaseBench {
        case: Case::DfnRamps.name(),
        seconds: 0.0,
        cpu_seconds: None,
        iterations: 0,
        load_steps: 0,
        fractured: true,
        critical_load: None,
        critical_loads: Vec::new(),
        timings: Timings::default(),
    };
    for seed in DFN_RAMP_SEEDS {
        let mut c = config.clone();
        c.thickness.seed = seed;
        let mut floe = Floe::new(&c)?;
        floe.set_threads(threads);
        let report = floe.run(|_, _| {})?;
        total.iterations += report.steps.iter().map(|s| s.iterations).sum::<usize>();
        total.load_steps += report.steps.len();
        total.fractured &= report.fractured;
        total.critical_loads.push(report.critical_load);
        total.timings = total.timings.plus(&report.timings);
    }
    total.seconds = started.elapsed().as_secs_f64();
    total.cpu_seconds = Some(thread_cpu_seconds() - cpu_started);
    Ok(total)
}

/// A failure of a benchmark case.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Solver(#[from] SolverError),
    #[error(transparent)]
    Ensemble(#[from] EnsembleError),
}

/// Runs an ensemble of `samples` floes in a temporary folder with one floe per core and
/// reports its wall time; `iterations` and `timings` add up over the floes.
fn bench_ensemble(config: &Config, samples: u64) -> Result<CaseBench, BenchError> {
    let dir = std::env::temp_dir().join(format!("floecrack-bench-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let ensemble = Ensemble::new(config.clone(), config.thickness.seed, samples, None, None)?;
    let jobs = std::thread::available_parallelism().map_or(1, |n| n.get());
    let started = Instant::now();
    let outcome = ensemble::run(&ensemble, &dir, jobs, &|_| {});
    let seconds = started.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    let outcome = outcome?;
    Ok(CaseBench {
        case: Case::Ensemble20.name(),
        seconds,
        cpu_seconds: None,
        iterations: outcome.results.iter().map(|r| r.iterations).sum(),
        load_steps: 0,
        fractured: outcome.fractured == outcome.results.len(),
        critical_load: None,
        critical_loads: Vec::new(),
        timings: Timings::default(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_time_the_ramp_without_the_settled_crack_unless_told() {
        for case in Case::ALL.into_iter().chain([Case::DfnRamps]) {
            assert!(
                !case_config(case, &[]).unwrap().fracture.settle,
                "{}",
                case.name()
            );
        }
        let told = case_config(Case::UniformRamp, &["fracture.settle=true".to_string()]);
        assert!(told.unwrap().fracture.settle);
    }
}
