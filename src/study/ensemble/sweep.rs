//! The red curve of the paper's figure 7: the critical load of a floe with a single thin-ice
//! line against the line's thickness H. By default the line is vertical (90°), through the
//! floe's centre and as long as the floe is high, so it spans the floe.

use super::EnsembleError;
use super::results::{CsvTable, TableError, format_float};
use crate::io::config::{Config, ThicknessKind};
use crate::study::experiment::Floe;
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write;
use std::path::Path;

/// The most points a `--heights` range may have.
pub const MAX_POINTS: usize = 10_000;

/// Parses `start:stop:step` into the values start, start + step, ..., up to stop inclusive
/// (stop is included when it lies within 1e-9 steps of a grid value, so `0:1:0.05` ends at
/// 1). Each value is computed as start + k·step and rounded to 12 significant digits, so
/// that `0:1:0.05` gives 0.15, not 0.15000000000000002. Values must be zero or positive.
pub fn parse_range(spec: &str) -> Result<Vec<f64>, EnsembleError> {
    let bad = |why: String| {
        EnsembleError::Argument(format!(
            "--heights {spec}: {why}; expected START:STOP:STEP in m, e.g. --heights 0:1:0.05"
        ))
    };
    let parts: Vec<&str> = spec.split(':').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(bad(format!("{} parts instead of 3", parts.len())));
    }
    let mut numbers = [0.0; 3];
    for (slot, (part, name)) in numbers
        .iter_mut()
        .zip(parts.iter().zip(["START", "STOP", "STEP"]))
    {
        *slot = part
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(format!("{name} `{part}` is not a finite number")))?;
    }
    let [start, stop, step] = numbers;
    if step <= 0.0 {
        return Err(bad(format!("STEP must be positive, got {step}")));
    }
    if stop < start {
        return Err(bad(format!("STOP {stop} is below START {start}")));
    }
    if start < 0.0 {
        return Err(bad(format!(
            "a thickness cannot be negative, START is {start}"
        )));
    }
    let intervals = ((stop - start) / step + 1e-9).floor();
    if intervals.is_nan() || intervals >= MAX_POINTS as f64 {
        return Err(bad(format!("more than {MAX_POINTS} values")));
    }
    Ok((0..=intervals as usize)
        .map(|k| {
            let v = start + k as f64 * step;
            format!("{v:.11e}").parse::<f64>().unwrap_or(v)
        })
        .collect())
}

/// The configuration of one point: the base with `thickness.kind = "line"` and
/// `thickness.height = height`; the line's angle, centre and length come from the base.
pub fn line_config(base: &Config, height: f64) -> Result<Config, EnsembleError> {
    let mut c = base.clone();
    c.thickness.kind = ThicknessKind::Line;
    c.thickness.height = height;
    // A sweep records critical loads, which settling the crack leaves unchanged.
    c.fracture.settle = false;
    c.resolve();
    c.validate()?;
    Ok(c)
}

/// One point of the sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// H, the thickness along the line, m.
    pub height: f64,
    /// N/m; `None` when the ramp reached `loading.max` unbroken.
    pub critical_load: Option<f64>,
    pub fractured: bool,
    /// ∫h/|Ω|, m.
    pub mean_thickness: f64,
    /// Smallest nodal thickness, m.
    pub min_thickness: f64,
    /// Staggered iterations over all load steps.
    pub iterations: usize,
    /// Wall time, s.
    pub seconds: f64,
    /// The run's warnings (the resolution guard, an unbroken ramp).
    pub warnings: Vec<String>,
}

/// Runs one floe per height, `jobs` at a time (each single-threaded); `on_point` sees each
/// point as it finishes with the number done so far. The points come back in the order of
/// `heights`. Fails, after every point has been tried, when any point failed.
pub fn line_height(
    base: &Config,
    heights: &[f64],
    jobs: usize,
    on_point: &(dyn Fn(&SweepPoint, usize) + Sync),
) -> Result<Vec<SweepPoint>, EnsembleError> {
    if jobs == 0 {
        return Err(EnsembleError::Argument(
            "--jobs must be at least 1, got 0".to_string(),
        ));
    }
    let configs: Vec<Config> = heights
        .iter()
        .map(|&h| line_config(base, h))
        .collect::<Result<_, _>>()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.min(heights.len()).max(1))
        .build()
        .map_err(|e| EnsembleError::Argument(format!("cannot start {jobs} threads: {e}")))?;
    let done = std::sync::atomic::AtomicUsize::new(0);
    let outcomes: Vec<Result<SweepPoint, String>> = pool.install(|| {
        configs
            .par_iter()
            .with_max_len(1)
            .map(|config| {
                let height = config.thickness.height;
                let point = Floe::new(config)
                    .and_then(|mut floe| floe.run(|_, _| {}))
                    .map(|report| SweepPoint {
                        height,
                        critical_load: report.critical_load,
                        fractured: report.fractured,
                        mean_thickness: report.thickness.mean,
                        min_thickness: report.thickness.min,
                        iterations: report.steps.iter().map(|s| s.iterations).sum(),
                        seconds: report.seconds,
                        warnings: report.warnings.clone(),
                    })
                    .map_err(|e| format!("height {height} m: {e}"))?;
                let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                on_point(&point, n);
                Ok(point)
            })
            .collect()
    });
    let failures: Vec<String> = outcomes.iter().filter_map(|o| o.clone().err()).collect();
    if !failures.is_empty() {
        return Err(EnsembleError::Numerical(failures.join("; ")));
    }
    Ok(outcomes.into_iter().filter_map(Result::ok).collect())
}

/// `sweep.csv`: height, critical_load (empty when unbroken), fractured, mean_thickness,
/// min_thickness, iterations, seconds.
pub fn sweep_csv(points: &[SweepPoint]) -> String {
    let mut out = String::from(
        "height,critical_load,fractured,mean_thickness,min_thickness,iterations,seconds\n",
    );
    for p in points {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{}",
            format_float(p.height),
            p.critical_load.map(format_float).unwrap_or_default(),
            p.fractured,
            format_float(p.mean_thickness),
            format_float(p.min_thickness),
            p.iterations,
            format_float(p.seconds)
        );
    }
    out
}

/// A `sweep.csv` read back: (height in m, critical load in N/m or `None`), by height.
pub fn read_sweep(path: &Path) -> Result<Vec<(f64, Option<f64>)>, TableError> {
    let table = CsvTable::read(path)?;
    let heights = table.floats("height")?;
    let loads = table.optional_floats("critical_load")?;
    let mut points: Vec<(f64, Option<f64>)> = heights.into_iter().zip(loads).collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_their_stop() {
        let v = parse_range("0:1:0.05").unwrap();
        assert_eq!(v.len(), 21);
        assert_eq!(v[3], 0.15);
        assert_eq!(v[20], 1.0);
        assert_eq!(parse_range("0.2:0.2:1").unwrap(), vec![0.2]);
        assert_eq!(
            parse_range(" 0 : 0.3 : 0.1 ").unwrap(),
            vec![0.0, 0.1, 0.2, 0.3]
        );
        // A stop between grid values is not reached.
        assert_eq!(parse_range("0:0.25:0.1").unwrap(), vec![0.0, 0.1, 0.2]);
    }

    #[test]
    fn bad_ranges_are_refused() {
        for bad in [
            "",
            "0:1",
            "0:1:0",
            "0:1:-0.1",
            "1:0:0.1",
            "a:1:0.1",
            "0:1:0.1:2",
            "-0.1:1:0.1",
            "0:nan:0.1",
            "0:1e9:1e-9",
            "0:inf:1",
        ] {
            let e = parse_range(bad).unwrap_err();
            assert!(matches!(e, EnsembleError::Argument(_)), "{bad}");
            assert!(e.to_string().contains("START:STOP:STEP"), "{e}");
        }
    }

    #[test]
    fn line_config_sets_the_height() {
        let c = line_config(&Config::paper(), 0.3).unwrap();
        assert_eq!(c.thickness.kind, ThicknessKind::Line);
        assert_eq!(c.thickness.height, 0.3);
        assert_eq!(c.thickness.angle, 90.0);
        assert_eq!(c.thickness.length, Some(1000.0));
        assert_eq!(c.thickness.center, Some([500.0, 500.0]));
    }
}
