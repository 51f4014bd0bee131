//! `floecrack report`: the paper's figures 5–7 and `stats.json` from an ensemble folder.

use super::Failure;
use floecrack::study::report;
use std::path::PathBuf;

/// Arguments of `floecrack report`.
#[derive(clap::Args)]
pub struct ReportArgs {
    /// An ensemble results folder (it needs results.csv; ensemble.json is used when present).
    pub dir: PathBuf,
    /// A sweep.csv of `floecrack sweep line-height`, drawn in red in most_vertical.png.
    #[arg(long, value_name = "FILE")]
    pub sweep: Option<PathBuf>,
    /// Where to write the figures and stats.json (default: DIR).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Writes the report.
pub fn run(args: ReportArgs) -> Result<(), Failure> {
    let out = args.out.clone().unwrap_or_else(|| args.dir.clone());
    let outcome = report::write_report(&args.dir, &out, args.sweep.as_deref())?;
    let s = &outcome.stats;
    let mut line = format!("{} floes, {} broken", s.n, s.n_fractured);
    if let Some(l) = &s.critical_load {
        let median = l
            .quantiles
            .iter()
            .find(|q| q.percent == 50.0)
            .map_or(f64::NAN, |q| q.value);
        // One decimal for loads of ordinary size; the shortest exponent form beyond.
        let kn = |v: f64| {
            let v = v / 1e3;
            if v.abs() < 1e9 {
                format!("{v:.1}")
            } else {
                floecrack::io::config::shown(v)
            }
        };
        line += &format!(
            "; critical load min {}, median {}, max {}, mean {} kN/m",
            kn(l.min),
            kn(median),
            kn(l.max),
            kn(l.mean)
        );
    }
    for (name, c) in [
        ("mean thickness", &s.correlations.mean_thickness),
        ("alpha", &s.correlations.alpha),
    ] {
        if let (Some(r), Some(p)) = (c.r, c.p_value) {
            line += &format!("; r with {name} {r:.3} (p = {p:.2e})");
        }
    }
    println!("{line}");
    println!("wrote {} files into {}", outcome.files.len(), out.display());
    Ok(())
}
