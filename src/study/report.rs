//! The report of an ensemble: the paper's figures 5–7 as PNG and `stats.json`, from an
//! ensemble's `results.csv` (and optionally a line-height sweep's `sweep.csv`).
//!
//! Floes that did not break within the traction ramp have no critical load. They are counted
//! (`n_unbroken`) and left out of every statistic of the critical load and of the
//! correlations, and drawn as grey rings where a figure has a place for them.

use crate::io::output::{OutputError, write_atomic};
use crate::plot::{self, Area, FONT_FAMILY, Padding, padded_range, sequential};
use crate::study::ensemble::results::{ResultRow, ResultsTable, TableError};
use crate::study::ensemble::store::Manifest;
use crate::study::ensemble::sweep::read_sweep;
use crate::study::stats::{self, Correlation};
use plotters::prelude::*;
use serde::Serialize;
use std::error::Error;
use std::path::{Path, PathBuf};

/// Why a report could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A table is missing or malformed (bad input, exit status 2).
    #[error(transparent)]
    Table(#[from] TableError),
    /// A figure could not be drawn, or `stats.json` not serialised.
    #[error("{path}: {message}")]
    Write { path: PathBuf, message: String },
    /// A finished file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Other bad input: a damaged `ensemble.json`, an output folder that is a file.
    #[error("{0}")]
    Input(String),
}

impl ReportError {
    /// Whether the error is the user's input (exit status 2).
    pub fn is_input(&self) -> bool {
        matches!(self, ReportError::Table(_) | ReportError::Input(_))
    }
}

/// The percentages of the quantiles in `stats.json`.
pub const QUANTILES: [f64; 7] = [5.0, 10.0, 25.0, 50.0, 75.0, 90.0, 95.0];

/// One quantile of the critical load.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Quantile {
    /// The probability, in percent.
    pub percent: f64,
    /// N/m.
    pub value: f64,
}

/// The distribution of the critical loads (N/m) of the floes that broke.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadSummary {
    pub n: usize,
    pub mean: f64,
    /// Sample standard deviation (divisor n − 1); `null` for one floe.
    pub std: Option<f64>,
    pub min: f64,
    pub max: f64,
    /// Type 7 (linear interpolation between order statistics, as R and NumPy).
    pub quantiles: Vec<Quantile>,
}

/// A correlation with the critical load, or why it is undefined.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CorrelationEntry {
    /// The floes used: those with a critical load (and, for the most vertical segment's
    /// height, with segments).
    pub n: usize,
    /// Pearson's r.
    pub r: Option<f64>,
    /// t = r·√((n − 2)/(1 − r²)).
    pub t: Option<f64>,
    /// Two-sided p-value of the t-test on n − 2 degrees of freedom.
    pub p_value: Option<f64>,
    /// Why r is undefined, when it is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub undefined: Option<String>,
}

impl CorrelationEntry {
    fn of(x: &[f64], y: &[f64]) -> CorrelationEntry {
        match stats::correlation(x, y) {
            Ok(Correlation { n, r, t, p_value }) => CorrelationEntry {
                n,
                r: Some(r),
                t: t.is_finite().then_some(t),
                p_value: Some(p_value),
                undefined: None,
            },
            Err(e) => CorrelationEntry {
                n: x.len(),
                r: None,
                t: None,
                p_value: None,
                undefined: Some(e.to_string()),
            },
        }
    }

    fn describe(&self) -> String {
        match (self.r, self.p_value) {
            (Some(r), Some(p)) => format!("r = {r:.2}, p = {} (n = {})", format_p(p), self.n),
            _ => format!(
                "r undefined: {} (n = {})",
                self.undefined.as_deref().unwrap_or("?"),
                self.n
            ),
        }
    }
}

/// p in the figures' titles: two significant digits, "0 to machine precision" when the
/// tail probability underflows (as the paper reports its r = 0.39).
fn format_p(p: f64) -> String {
    if p == 0.0 {
        "0 (machine precision)".to_string()
    } else if p >= 0.01 {
        format!("{p:.2}")
    } else {
        format!("{p:.1e}")
    }
}

/// The correlations of the critical load.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Correlations {
    /// With the mean thickness (paper: r = 0.39).
    pub mean_thickness: CorrelationEntry,
    /// With α of eq. 14 (paper: r = −0.18, p = 3e-8).
    pub alpha: CorrelationEntry,
    /// With the height H of the most vertical segment (figure 7).
    pub most_vertical_height: CorrelationEntry,
}

/// The change of the critical load when a floe keeps only its most vertical segment
/// (`--variant most-vertical`), over the floes that broke both ways, N/m.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MostVerticalChange {
    /// Floes that broke with all segments and with the most vertical one alone.
    pub n: usize,
    /// Floes that broke with all segments but not with the most vertical one alone.
    pub n_unbroken_alone: usize,
    pub mean: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// Floes whose critical load rose / stayed / fell with only the most vertical segment.
    pub n_increase: usize,
    pub n_equal: usize,
    pub n_decrease: usize,
}

/// Which ensemble the table came from (when its `ensemble.json` was found beside it).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Provenance {
    pub seed: u64,
    /// The ensemble's N; `n` < `samples` for a run still going or interrupted.
    pub samples: u64,
    pub shard: Option<String>,
    pub version: String,
}

/// The contents of `stats.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnsembleStats {
    /// Floes in the table.
    pub n: usize,
    /// Floes that broke.
    pub n_fractured: usize,
    /// Floes without a critical load (the ramp reached `loading.max`).
    pub n_unbroken: usize,
    /// How unbroken floes are treated.
    pub unbroken_floes: &'static str,
    /// The critical load's distribution (`null` when no floe broke).
    pub critical_load: Option<LoadSummary>,
    pub correlations: Correlations,
    /// With `--variant most-vertical` only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub most_vertical_change: Option<MostVerticalChange>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ensemble: Option<Provenance>,
}

/// The statistics of a results table (see the module documentation for unbroken floes).
pub fn statistics(table: &ResultsTable) -> EnsembleStats {
    let broken: Vec<&ResultRow> = table
        .rows
        .iter()
        .filter(|r| r.critical_load.is_some())
        .collect();
    let loads: Vec<f64> = broken.iter().filter_map(|r| r.critical_load).collect();
    let critical_load = (!loads.is_empty()).then(|| {
        let mut sorted = loads.clone();
        sorted.sort_by(f64::total_cmp);
        LoadSummary {
            n: loads.len(),
            mean: stats::mean(&loads),
            std: (loads.len() > 1).then(|| stats::standard_deviation(&loads)),
            min: sorted[0],
            max: sorted[sorted.len() - 1],
            quantiles: QUANTILES
                .iter()
                .map(|&percent| Quantile {
                    percent,
                    value: stats::quantile(&sorted, percent / 100.0),
                })
                .collect(),
        }
    });
    let thickness: Vec<f64> = broken.iter().map(|r| r.mean_thickness).collect();
    let alpha: Vec<f64> = broken.iter().map(|r| r.alpha).collect();
    let (heights, height_loads): (Vec<f64>, Vec<f64>) = broken
        .iter()
        .filter_map(|r| Some((r.most_vertical_height?, r.critical_load?)))
        .unzip();
    let most_vertical_change = table.has_most_vertical.then(|| {
        let changes: Vec<f64> = broken
            .iter()
            .filter_map(|r| Some(r.critical_load_most_vertical? - r.critical_load?))
            .collect();
        let fold = |f: fn(f64, f64) -> f64| changes.iter().copied().reduce(f);
        MostVerticalChange {
            n: changes.len(),
            n_unbroken_alone: broken.len() - changes.len(),
            mean: (!changes.is_empty()).then(|| stats::mean(&changes)),
            min: fold(f64::min),
            max: fold(f64::max),
            n_increase: changes.iter().filter(|&&c| c > 0.0).count(),
            n_equal: changes.iter().filter(|&&c| c == 0.0).count(),
            n_decrease: changes.iter().filter(|&&c| c < 0.0).count(),
        }
    });
    EnsembleStats {
        n: table.rows.len(),
        n_fractured: table.rows.iter().filter(|r| r.fractured).count(),
        n_unbroken: table.rows.len() - broken.len(),
        unbroken_floes: "floes without a critical load (unbroken at loading.max) are counted in \
                         n_unbroken and left out of the critical-load statistics and the correlations",
        critical_load,
        correlations: Correlations {
            mean_thickness: CorrelationEntry::of(&thickness, &loads),
            alpha: CorrelationEntry::of(&alpha, &loads),
            most_vertical_height: CorrelationEntry::of(&heights, &height_loads),
        },
        most_vertical_change,
        ensemble: None,
    }
}

/// What [`write_report`] made.
#[derive(Debug, Clone)]
pub struct ReportOutcome {
    pub stats: EnsembleStats,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// Reads `dir/results.csv` (and `dir/ensemble.json` when present, for the ramp's step and
/// the provenance) and writes the figures and `stats.json` into `out`. With `sweep`, the
/// line-height sweep's curve is drawn into `most_vertical.png`.
pub fn write_report(
    dir: &Path,
    out: &Path,
    sweep: Option<&Path>,
) -> Result<ReportOutcome, ReportError> {
    let table = ResultsTable::read(&dir.join("results.csv"))?;
    let sweep = sweep.map(read_sweep).transpose()?;
    // No manifest: a table from elsewhere, reported without provenance; a manifest that
    // cannot be read is an error, not a silent `"ensemble": null`.
    let manifest = if dir.join("ensemble.json").exists() {
        Some(Manifest::read(dir).map_err(|e| ReportError::Input(e.to_string()))?)
    } else {
        None
    };
    crate::io::output::prepare_dir(out).map_err(|e| ReportError::Input(e.to_string()))?;
    let mut stats = statistics(&table);
    stats.ensemble = manifest.as_ref().map(|m| Provenance {
        seed: m.seed,
        samples: m.samples,
        shard: m.shard.map(|s| s.to_string()),
        version: m.version.clone(),
    });
    let load_step = manifest
        .as_ref()
        .filter(|m| !m.config.loading.kind.is_displacement())
        .map(|m| m.config.loading.step);
    let mut files = Vec::new();
    let mut draw = |name: &str, f: Painter| {
        let path = out.join(name);
        write_png(&path, f)?;
        files.push(path);
        Ok::<(), ReportError>(())
    };
    draw("histogram.png", &|p| histogram(p, &table, load_step))?;
    draw("scatter_thickness_alpha.png", &|p| {
        thickness_alpha(p, &table)
    })?;
    draw("critical_vs_thickness.png", &|p| {
        critical_vs(
            p,
            &table,
            |r| Some(r.mean_thickness),
            "mean thickness (m)",
            &format!(
                "Critical load vs mean thickness: {}",
                stats.correlations.mean_thickness.describe()
            ),
        )
    })?;
    draw("critical_vs_alpha.png", &|p| {
        critical_vs(
            p,
            &table,
            |r| Some(r.alpha),
            "α = mean |sin θ| of the segments",
            &format!(
                "Critical load vs α: {}",
                stats.correlations.alpha.describe()
            ),
        )
    })?;
    draw("most_vertical.png", &|p| {
        most_vertical(p, &table, sweep.as_deref())
    })?;
    let path = out.join("stats.json");
    let write_error = |e: &dyn std::fmt::Display| ReportError::Write {
        path: path.clone(),
        message: e.to_string(),
    };
    let mut text = serde_json::to_string_pretty(&stats).map_err(|e| write_error(&e))?;
    text.push('\n');
    write_atomic(&path, text.as_bytes())?;
    files.push(path);
    Ok(ReportOutcome { stats, files })
}

/// Draws one figure on the white image it is given.
type Painter<'a> = &'a dyn Fn(&Area) -> Result<(), Box<dyn Error>>;

/// Draws a `SIZE` figure with `f` and writes it as PNG to `path` (atomically).
fn write_png(path: &Path, f: Painter) -> Result<(), ReportError> {
    let png = plot::render_png(SIZE, f).map_err(|e| ReportError::Write {
        path: path.to_path_buf(),
        message: format!("cannot draw: {e}"),
    })?;
    write_atomic(path, &png)?;
    Ok(())
}

const SIZE: (u32, u32) = (900, 640);
const KN: f64 = 1e-3;
const GREY: RGBColor = RGBColor(150, 150, 150);
/// The grid lines: light, so that the points stand out.
const MESH: RGBColor = RGBColor(225, 225, 225);

/// The axes' ranges: 5 % beyond the data, or half of max(|v|, 0.001) around a single value.
const PADDING: Padding = Padding {
    fraction: 0.05,
    lone: 0.5,
    floor: 1e-3,
};

fn title_style(size: u32) -> TextStyle<'static> {
    (FONT_FAMILY, size).into_font().into()
}

/// Figure 5: the histogram of the critical loads, one bin per load step of the ramp.
fn histogram(
    root: &Area,
    table: &ResultsTable,
    load_step: Option<f64>,
) -> Result<(), Box<dyn Error>> {
    let loads: Vec<f64> = table.rows.iter().filter_map(|r| r.critical_load).collect();
    let unbroken = table.rows.len() - loads.len();
    // Critical loads are multiples of the ramp's step: centre one bin on each.
    let step = load_step.unwrap_or_else(|| {
        let mut sorted = loads.clone();
        sorted.sort_by(f64::total_cmp);
        sorted
            .windows(2)
            .map(|w| w[1] - w[0])
            .filter(|d| *d > 0.0)
            .fold(f64::INFINITY, f64::min)
            .min(5000.0)
    }) * KN;
    let mut bins: Vec<(f64, usize)> = Vec::new();
    for l in &loads {
        let centre = (l * KN / step).round() * step;
        match bins
            .iter_mut()
            .find(|b| (b.0 - centre).abs() < 1e-9 * step.max(1.0))
        {
            Some(b) => b.1 += 1,
            None => bins.push((centre, 1)),
        }
    }
    let x = padded_range(bins.iter().flat_map(|b| [b.0 - step, b.0 + step]), PADDING);
    let top = bins.iter().map(|b| b.1).max().unwrap_or(1) as u32;
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!(
                "Critical load of {} floes{}",
                loads.len(),
                if unbroken > 0 {
                    format!(" ({unbroken} unbroken at the ramp's maximum, not shown)")
                } else {
                    String::new()
                }
            ),
            title_style(20),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(x, 0u32..top + 1 + top / 10)?;
    chart
        .configure_mesh()
        .x_desc("critical load (kN/m)")
        .y_desc("number of floes")
        .label_style(title_style(15))
        .axis_desc_style(title_style(16))
        .bold_line_style(MESH)
        .light_line_style(WHITE)
        .draw()?;
    chart.draw_series(bins.iter().map(|&(c, n)| {
        Rectangle::new(
            [(c - 0.45 * step, 0), (c + 0.45 * step, n as u32)],
            RGBColor(59, 82, 139).filled(),
        )
    }))?;
    Ok(())
}

/// A marker of a scatter plot: a filled disc of a colour, or a grey ring.
#[derive(Clone, Copy)]
enum Marker {
    Filled(RGBColor),
    Ring,
}

/// A colour bar beside a scatter plot.
struct ColourBar<'a> {
    label: &'a str,
    range: std::ops::Range<f64>,
    map: fn(f64) -> RGBColor,
}

/// The common frame of figures 6 and 7: points, an optional colour bar, an optional red
/// curve and a legend.
struct Scatter<'a> {
    title: String,
    x_label: &'a str,
    y_label: &'a str,
    points: Vec<(f64, f64, Marker)>,
    colour_bar: Option<ColourBar<'a>>,
    curve: Option<(&'a str, Vec<(f64, f64)>)>,
    /// The legend's entry for the rings, when there are any.
    ring_label: &'a str,
}

fn draw_scatter(root: &Area, s: &Scatter) -> Result<(), Box<dyn Error>> {
    let (main, bar_area) =
        root.split_horizontally(SIZE.0 - if s.colour_bar.is_some() { 130 } else { 0 });
    let curve_points = s.curve.iter().flat_map(|c| c.1.iter().copied());
    let x = padded_range(
        s.points
            .iter()
            .map(|p| p.0)
            .chain(curve_points.clone().map(|p| p.0)),
        PADDING,
    );
    let y = padded_range(
        s.points
            .iter()
            .map(|p| p.1)
            .chain(curve_points.map(|p| p.1)),
        PADDING,
    );
    let mut chart = ChartBuilder::on(&main)
        .caption(&s.title, title_style(17))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(65)
        .build_cartesian_2d(x, y)?;
    chart
        .configure_mesh()
        .x_desc(s.x_label)
        .y_desc(s.y_label)
        .label_style(title_style(15))
        .axis_desc_style(title_style(16))
        .bold_line_style(MESH)
        .light_line_style(WHITE)
        .draw()?;
    let rings: Vec<(f64, f64)> = s
        .points
        .iter()
        .filter(|p| matches!(p.2, Marker::Ring))
        .map(|p| (p.0, p.1))
        .collect();
    chart.draw_series(s.points.iter().filter_map(|&(x, y, m)| match m {
        Marker::Filled(c) => Some(Circle::new((x, y), 4, c.filled())),
        Marker::Ring => None,
    }))?;
    let mut legend = false;
    if !rings.is_empty() {
        legend = true;
        chart
            .draw_series(
                rings
                    .iter()
                    .map(|&p| Circle::new(p, 4, GREY.stroke_width(1))),
            )?
            .label(s.ring_label)
            .legend(|(x, y)| Circle::new((x + 10, y), 4, GREY.stroke_width(1)));
    }
    if let Some((label, curve)) = &s.curve {
        legend = true;
        chart
            .draw_series(LineSeries::new(curve.iter().copied(), RED.stroke_width(2)))?
            .label(*label)
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
        chart.draw_series(curve.iter().map(|&p| Circle::new(p, 3, RED.filled())))?;
    }
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(title_style(14))
            .draw()?;
    }
    if let Some(bar) = &s.colour_bar {
        let mut cb = ChartBuilder::on(&bar_area)
            .margin_top(50)
            .margin_bottom(65)
            .margin_right(35)
            .y_label_area_size(75)
            .build_cartesian_2d(0.0..1.0, bar.range.clone())?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(8)
            .set_tick_mark_size(LabelAreaPosition::Left, 6)
            .y_desc(bar.label)
            .label_style(title_style(13))
            .axis_desc_style(title_style(14))
            .draw()?;
        let (lo, hi) = (bar.range.start, bar.range.end);
        let n = 100;
        cb.draw_series((0..n).map(|k| {
            let a = lo + (hi - lo) * k as f64 / n as f64;
            let b = lo + (hi - lo) * (k + 1) as f64 / n as f64;
            let t = (k as f64 + 0.5) / n as f64;
            Rectangle::new([(0.0, a), (1.0, b)], (bar.map)(t).filled())
        }))?;
    }
    Ok(())
}

/// The range of a colour scale: the values' extent (a unit-wide one for a single value).
fn colour_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        0.0..1.0
    } else if hi > lo {
        lo..hi
    } else {
        (lo - 0.5)..(hi + 0.5)
    }
}

fn scale(range: &std::ops::Range<f64>, v: f64) -> f64 {
    (v - range.start) / (range.end - range.start)
}

/// Figure 6a: mean thickness against α, coloured by the critical load.
fn thickness_alpha(root: &Area, table: &ResultsTable) -> Result<(), Box<dyn Error>> {
    let range = colour_range(
        table
            .rows
            .iter()
            .filter_map(|r| r.critical_load)
            .map(|l| l * KN),
    );
    let points = table
        .rows
        .iter()
        .map(|r| {
            let marker = match r.critical_load {
                Some(l) => Marker::Filled(sequential(scale(&range, l * KN))),
                None => Marker::Ring,
            };
            (r.mean_thickness, r.alpha, marker)
        })
        .collect();
    draw_scatter(
        root,
        &Scatter {
            title: format!(
                "Mean thickness and α of {} floes, coloured by critical load",
                table.rows.len()
            ),
            x_label: "mean thickness (m)",
            y_label: "α = mean |sin θ| of the segments",
            points,
            colour_bar: Some(ColourBar {
                label: "critical load (kN/m)",
                range,
                map: sequential,
            }),
            curve: None,
            ring_label: "unbroken (no critical load)",
        },
    )
}

/// Figures 6b and 6c: the critical load against one property of the floes.
fn critical_vs(
    root: &Area,
    table: &ResultsTable,
    property: fn(&ResultRow) -> Option<f64>,
    x_label: &str,
    title: &str,
) -> Result<(), Box<dyn Error>> {
    let points = table
        .rows
        .iter()
        .filter_map(|r| {
            Some((
                property(r)?,
                r.critical_load? * KN,
                Marker::Filled(RGBColor(59, 82, 139)),
            ))
        })
        .collect();
    draw_scatter(
        root,
        &Scatter {
            title: title.to_string(),
            x_label,
            y_label: "critical load (kN/m)",
            points,
            colour_bar: None,
            curve: None,
            ring_label: "",
        },
    )
}

/// Darker for larger changes, as the paper's figure 7.
fn reversed_sequential(t: f64) -> RGBColor {
    sequential(1.0 - t)
}

/// Figure 7: the critical load against the height of the most vertical segment, coloured by
/// the change with only that segment, with the single-line sweep in red.
fn most_vertical(
    root: &Area,
    table: &ResultsTable,
    sweep: Option<&[(f64, Option<f64>)]>,
) -> Result<(), Box<dyn Error>> {
    let change = |r: &ResultRow| Some((r.critical_load_most_vertical? - r.critical_load?) * KN);
    let range = colour_range(table.rows.iter().filter_map(change));
    let points = table
        .rows
        .iter()
        .filter_map(|r| {
            let x = r.most_vertical_height?;
            let y = r.critical_load? * KN;
            let marker = match (table.has_most_vertical, change(r)) {
                (false, _) => Marker::Filled(RGBColor(59, 82, 139)),
                (true, Some(c)) => Marker::Filled(reversed_sequential(scale(&range, c))),
                (true, None) => Marker::Ring,
            };
            Some((x, y, marker))
        })
        .collect();
    let curve = sweep.map(|points| {
        (
            "one vertical spanning line (sweep)",
            points
                .iter()
                .filter_map(|&(h, l)| Some((h, l? * KN)))
                .collect::<Vec<_>>(),
        )
    });
    draw_scatter(
        root,
        &Scatter {
            title: "Critical load vs height of the most vertical segment".to_string(),
            x_label: "height H of the most vertical segment (m)",
            y_label: "critical load (kN/m)",
            points,
            colour_bar: table.has_most_vertical.then_some(ColourBar {
                label: "change with only that segment (kN/m)",
                range,
                map: reversed_sequential,
            }),
            curve,
            ring_label: "unbroken with only that segment",
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(sample: u64, load: Option<f64>, h: f64, alpha: f64) -> ResultRow {
        ResultRow {
            sample,
            critical_load: load,
            fractured: load.is_some(),
            fragments: None,
            crack_length: None,
            mean_thickness: h,
            alpha,
            most_vertical_height: Some(h / 2.0),
            critical_load_most_vertical: load.map(|l| l + 5000.0),
        }
    }

    #[test]
    fn unbroken_floes_are_counted_and_left_out() {
        // Four broken floes with x = (1, 2, 3, 4) and loads (1, 3, 2, 4)·10 kN/m (r = 0.8,
        // p = 1 − r for n = 4), and one unbroken floe that would spoil r if it counted.
        let table = ResultsTable {
            rows: vec![
                row(0, Some(10e3), 1.0, 0.4),
                row(1, Some(30e3), 2.0, 0.1),
                row(2, Some(20e3), 3.0, 0.3),
                row(3, Some(40e3), 4.0, 0.2),
                row(4, None, 100.0, 0.9),
            ],
            has_most_vertical: true,
        };
        let s = statistics(&table);
        assert_eq!((s.n, s.n_fractured, s.n_unbroken), (5, 4, 1));
        let c = &s.correlations.mean_thickness;
        assert_eq!(c.n, 4);
        assert!((c.r.unwrap() - 0.8).abs() < 1e-14);
        assert!((c.p_value.unwrap() - 0.2).abs() < 1e-12);
        // α = (0.4, 0.1, 0.3, 0.2) against (1, 3, 2, 4): deviations (0.15, −0.15, 0.05,
        // −0.05) and (−1.5, 0.5, −0.5, 1.5), Σ = −0.4, Σdα² = 0.05, Σdy² = 5, r = −0.8.
        assert!((s.correlations.alpha.r.unwrap() + 0.8).abs() < 1e-12);
        let load = s.critical_load.unwrap();
        assert_eq!((load.min, load.max, load.mean), (10e3, 40e3, 25e3));
        assert_eq!(load.quantiles[3].percent, 50.0);
        assert_eq!(load.quantiles[3].value, 25e3);
        let mv = s.most_vertical_change.unwrap();
        assert_eq!((mv.n, mv.n_increase, mv.mean), (4, 4, Some(5000.0)));
    }

    #[test]
    fn p_values_print_readably() {
        assert_eq!(format_p(0.2), "0.20");
        assert_eq!(format_p(3.1e-8), "3.1e-8");
        assert_eq!(format_p(0.0), "0 (machine precision)");
    }
}
