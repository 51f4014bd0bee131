//! What an ensemble records per floe, and its tables: `results.csv` (one row per floe) and
//! `segments.csv` (one row per thin-ice segment), with a reader for `results.csv`.
//!
//! Floats are written in Rust's shortest round-trip form (the fewest digits that read back
//! to the same `f64`), so identical numbers always give identical text and reading a table
//! back gives exactly the numbers that were computed.

use crate::study::experiment::SegmentInfo;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// One thin-ice segment of a floe (angles in degrees, lengths and heights in m).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentRecord {
    pub a: [f64; 2],
    pub b: [f64; 2],
    /// The direction a → b in degrees from the x axis, in [0, 360).
    pub angle: f64,
    pub length: f64,
    /// The thickness H along the segment, m.
    pub height: f64,
}

impl From<&SegmentInfo> for SegmentRecord {
    fn from(s: &SegmentInfo) -> Self {
        SegmentRecord {
            a: s.a,
            b: s.b,
            angle: s.angle,
            length: s.length,
            height: s.height,
        }
    }
}

/// The floe rerun with only its most vertical segment (`--variant most-vertical`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MostVerticalResult {
    /// N/m; `None` when the ramp reached its maximum unbroken.
    pub critical_load: Option<f64>,
    pub fractured: bool,
    pub iterations: usize,
    /// Wall time of this rerun, s.
    pub seconds: f64,
}

/// The result of one floe of an ensemble, as recorded in `floes/<sample>.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FloeResult {
    /// i: the floe's random stream (`thickness.sample`).
    pub sample: u64,
    /// The first traction at which the floe broke, N/m; `None` when the ramp reached
    /// `loading.max` unbroken (or under displacement loading).
    pub critical_load: Option<f64>,
    pub fractured: bool,
    /// The number of pieces of the floe's final state ([`crate::post::fragments`]): 1 for a
    /// floe that did not break. `None` (its `results.csv` field empty) when the final state
    /// is a traction ramp's early-stopped runaway, whose pieces are blobs (the crack was not
    /// settled, `fracture.settle`), and in a record written by a floecrack from before the
    /// column.
    #[serde(default)]
    pub fragments: Option<usize>,
    /// The total length of the cracks of the final state, m: the interfaces between the
    /// pieces and the cracks that stop inside the floe; 0 for a floe without damage below
    /// the phase threshold. `None` like `fragments`.
    #[serde(default)]
    pub crack_length: Option<f64>,
    /// The pieces' areas, m², in the order of [`crate::post::fragments::Fragments::pieces`]
    /// (they tile the floe: their sum is its area); empty where `fragments` is `None`.
    #[serde(default)]
    pub fragment_areas: Vec<f64>,
    /// ∫h/|Ω|, m.
    pub mean_thickness: f64,
    /// Smallest nodal thickness, m.
    pub min_thickness: f64,
    /// α of eq. 14.
    pub alpha: f64,
    /// H of the segment with the largest |sin θ|, m (`None` without segments).
    pub most_vertical_height: Option<f64>,
    /// That segment's |sin θ|.
    pub most_vertical_sin: Option<f64>,
    /// That segment's index in `segments`.
    pub most_vertical_segment: Option<usize>,
    /// Staggered iterations over all load steps.
    pub iterations: usize,
    /// Wall time spent on this sample (with its variant), s: the one value that differs
    /// between repeated runs.
    pub seconds: f64,
    /// The rerun with only the most vertical segment, with `--variant most-vertical`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub most_vertical: Option<MostVerticalResult>,
    /// The run's warnings (non-converged steps, the thickness floor, ...).
    pub warnings: Vec<String>,
    pub segments: Vec<SegmentRecord>,
}

impl FloeResult {
    /// What makes the record one floecrack cannot have written, if anything: a critical load
    /// that is negative or not finite, a critical load on a floe that did not break, a
    /// thickness that is not positive and finite, a negative time.
    pub fn implausible(&self) -> Option<String> {
        if let Some(load) = self.critical_load {
            if !(load.is_finite() && load >= 0.0) {
                return Some(format!("critical_load = {load} is not a traction"));
            }
            if !self.fractured {
                return Some(format!(
                    "critical_load = {load} on a floe with fractured = false"
                ));
            }
        }
        for (name, v) in [
            ("mean_thickness", self.mean_thickness),
            ("min_thickness", self.min_thickness),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Some(format!("{name} = {v} is not a thickness"));
            }
        }
        if !(self.seconds.is_finite() && self.seconds >= 0.0) {
            return Some(format!("seconds = {} is not a duration", self.seconds));
        }
        None
    }
}

/// Formats a float so that it reads back to the same value, in the fewest digits: plain
/// decimals for ordinary magnitudes, exponent notation for very small or large ones.
pub fn format_float(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-5..1e16).contains(&a) || !x.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

fn optional(x: Option<f64>) -> String {
    x.map(format_float).unwrap_or_default()
}

/// The columns of `results.csv`, in order; `critical_load_most_vertical` follows with
/// `--variant most-vertical`.
pub const RESULT_COLUMNS: [&str; 12] = [
    "sample",
    "critical_load",
    "fractured",
    "fragments",
    "crack_length",
    "mean_thickness",
    "min_thickness",
    "alpha",
    "most_vertical_height",
    "most_vertical_sin",
    "iterations",
    "seconds",
];

/// The extra column of `--variant most-vertical`.
pub const MOST_VERTICAL_COLUMN: &str = "critical_load_most_vertical";

/// `results.csv`: a header and one row per floe, in the order given (ascending samples).
pub fn results_csv<'a>(
    results: impl IntoIterator<Item = &'a FloeResult>,
    with_most_vertical: bool,
) -> String {
    let mut out = RESULT_COLUMNS.join(",");
    if with_most_vertical {
        out.push(',');
        out.push_str(MOST_VERTICAL_COLUMN);
    }
    out.push('\n');
    for r in results {
        let _ = write!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            r.sample,
            optional(r.critical_load),
            r.fractured,
            r.fragments.map(|n| n.to_string()).unwrap_or_default(),
            optional(r.crack_length),
            format_float(r.mean_thickness),
            format_float(r.min_thickness),
            format_float(r.alpha),
            optional(r.most_vertical_height),
            optional(r.most_vertical_sin),
            r.iterations,
            format_float(r.seconds)
        );
        if with_most_vertical {
            out.push(',');
            out.push_str(&optional(
                r.most_vertical.as_ref().and_then(|m| m.critical_load),
            ));
        }
        out.push('\n');
    }
    out
}

/// `segments.csv`: one row per segment of every floe (endpoints a, b in m, angle in
/// degrees, length and height in m).
pub fn segments_csv<'a>(results: impl IntoIterator<Item = &'a FloeResult>) -> String {
    let mut out = String::from("sample,segment,a_x,a_y,b_x,b_y,angle_deg,length,height\n");
    for r in results {
        for (k, s) in r.segments.iter().enumerate() {
            let _ = writeln!(
                out,
                "{},{k},{},{},{},{},{},{},{}",
                r.sample,
                format_float(s.a[0]),
                format_float(s.a[1]),
                format_float(s.b[0]),
                format_float(s.b[1]),
                format_float(s.angle),
                format_float(s.length),
                format_float(s.height)
            );
        }
    }
    out
}

/// A malformed table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path}{}: {message}", line.map(|l| format!(" line {l}")).unwrap_or_default())]
pub struct TableError {
    pub path: PathBuf,
    /// 1-based line, when one line is at fault.
    pub line: Option<usize>,
    pub message: String,
}

/// A comma-separated table with a header line (no quoting: floecrack's tables need none).
#[derive(Debug, Clone)]
pub struct CsvTable {
    path: PathBuf,
    columns: HashMap<String, usize>,
    /// (1-based line number, fields).
    rows: Vec<(usize, Vec<String>)>,
}

impl CsvTable {
    /// Reads a table; every row must have as many fields as the header.
    pub fn read(path: &Path) -> Result<CsvTable, TableError> {
        let text = std::fs::read_to_string(path).map_err(|e| TableError {
            path: path.to_path_buf(),
            line: None,
            message: format!("cannot read: {e}"),
        })?;
        CsvTable::parse(path, &text)
    }

    /// Parses a table from text (`path` names it in errors).
    pub fn parse(path: &Path, text: &str) -> Result<CsvTable, TableError> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let Some((_, header)) = lines.next() else {
            return Err(TableError {
                path: path.to_path_buf(),
                line: None,
                message: "the file is empty (no header line)".to_string(),
            });
        };
        let names: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
        let columns = names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), i))
            .collect();
        let mut rows = Vec::new();
        for (n, line) in lines {
            let fields: Vec<String> = line.split(',').map(|c| c.trim().to_string()).collect();
            if fields.len() != names.len() {
                return Err(TableError {
                    path: path.to_path_buf(),
                    line: Some(n + 1),
                    message: format!(
                        "{} fields where the header has {}",
                        fields.len(),
                        names.len()
                    ),
                });
            }
            rows.push((n + 1, fields));
        }
        Ok(CsvTable {
            path: path.to_path_buf(),
            columns,
            rows,
        })
    }

    /// The number of data rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether the table has no data rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Whether the header has this column.
    pub fn has_column(&self, name: &str) -> bool {
        self.columns.contains_key(name)
    }

    fn index(&self, name: &str) -> Result<usize, TableError> {
        self.columns.get(name).copied().ok_or_else(|| TableError {
            path: self.path.clone(),
            line: Some(1),
            message: format!("no column `{name}` in the header"),
        })
    }

    fn field_error(&self, row: usize, name: &str, what: &str) -> TableError {
        let (line, fields) = &self.rows[row];
        let value = self.columns.get(name).map(|&c| fields[c].as_str());
        TableError {
            path: self.path.clone(),
            line: Some(*line),
            message: format!(
                "column `{name}`: `{}` is not {what}",
                value.unwrap_or_default()
            ),
        }
    }

    /// Column `name` as numbers; an empty field is `None`.
    pub fn optional_floats(&self, name: &str) -> Result<Vec<Option<f64>>, TableError> {
        let c = self.index(name)?;
        (0..self.rows.len())
            .map(|r| {
                let v = &self.rows[r].1[c];
                if v.is_empty() {
                    Ok(None)
                } else {
                    v.parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .map(Some)
                        .ok_or_else(|| self.field_error(r, name, "a finite number"))
                }
            })
            .collect()
    }

    /// Column `name` as numbers, none missing.
    pub fn floats(&self, name: &str) -> Result<Vec<f64>, TableError> {
        let values = self.optional_floats(name)?;
        values
            .iter()
            .enumerate()
            .map(|(r, v)| v.ok_or_else(|| self.field_error(r, name, "a number (it is empty)")))
            .collect()
    }

    /// Column `name` as `true`/`false`.
    pub fn booleans(&self, name: &str) -> Result<Vec<bool>, TableError> {
        let c = self.index(name)?;
        (0..self.rows.len())
            .map(|r| match self.rows[r].1[c].as_str() {
                "true" => Ok(true),
                "false" => Ok(false),
                _ => Err(self.field_error(r, name, "`true` or `false`")),
            })
            .collect()
    }

    /// Column `name` as whole numbers; an empty field is `None`.
    pub fn optional_integers(&self, name: &str) -> Result<Vec<Option<u64>>, TableError> {
        let c = self.index(name)?;
        (0..self.rows.len())
            .map(|r| {
                let v = &self.rows[r].1[c];
                if v.is_empty() {
                    Ok(None)
                } else {
                    v.parse::<u64>()
                        .map(Some)
                        .map_err(|_| self.field_error(r, name, "a whole number"))
                }
            })
            .collect()
    }

    /// Column `name` as whole numbers.
    pub fn integers(&self, name: &str) -> Result<Vec<u64>, TableError> {
        let c = self.index(name)?;
        (0..self.rows.len())
            .map(|r| {
                self.rows[r].1[c]
                    .parse::<u64>()
                    .map_err(|_| self.field_error(r, name, "a whole number"))
            })
            .collect()
    }
}

/// One row of `results.csv`, as the report needs it.
#[derive(Debug, Clone, PartialEq)]
pub struct ResultRow {
    pub sample: u64,
    /// N/m; `None` for an unbroken floe.
    pub critical_load: Option<f64>,
    pub fractured: bool,
    /// The pieces of the final state; `None` when the table has no `fragments` column (an
    /// older floecrack) or the field is empty.
    pub fragments: Option<u64>,
    /// Total crack length, m; `None` like `fragments`.
    pub crack_length: Option<f64>,
    pub mean_thickness: f64,
    pub alpha: f64,
    pub most_vertical_height: Option<f64>,
    /// N/m; `None` when the column is absent or the floe with only its most vertical
    /// segment did not break.
    pub critical_load_most_vertical: Option<f64>,
}

/// `results.csv` read back.
#[derive(Debug, Clone, PartialEq)]
pub struct ResultsTable {
    pub rows: Vec<ResultRow>,
    /// Whether the table has the `critical_load_most_vertical` column.
    pub has_most_vertical: bool,
}

impl ResultsTable {
    /// Reads a `results.csv`; the error names the file, line and column at fault.
    pub fn read(path: &Path) -> Result<ResultsTable, TableError> {
        let table = CsvTable::read(path)?;
        let samples = table.integers("sample")?;
        let critical = table.optional_floats("critical_load")?;
        let fractured = table.booleans("fractured")?;
        // Tables written before the fragment columns are read with them unknown.
        let fragments = if table.has_column("fragments") {
            table.optional_integers("fragments")?
        } else {
            vec![None; table.len()]
        };
        let crack_length = if table.has_column("crack_length") {
            table.optional_floats("crack_length")?
        } else {
            vec![None; table.len()]
        };
        let thickness = table.floats("mean_thickness")?;
        let alpha = table.floats("alpha")?;
        let height = table.optional_floats("most_vertical_height")?;
        let has_most_vertical = table.has_column(MOST_VERTICAL_COLUMN);
        let most_vertical = if has_most_vertical {
            table.optional_floats(MOST_VERTICAL_COLUMN)?
        } else {
            vec![None; table.len()]
        };
        let mut seen = std::collections::HashSet::new();
        for (k, s) in samples.iter().enumerate() {
            let error = |message: String| TableError {
                path: path.to_path_buf(),
                line: Some(table.rows[k].0),
                message,
            };
            if !seen.insert(*s) {
                return Err(error(format!("sample {s} appears twice")));
            }
            for (name, value) in [
                ("critical_load", critical[k]),
                (MOST_VERTICAL_COLUMN, most_vertical[k]),
            ] {
                if value.is_some_and(|l| l < 0.0) {
                    return Err(error(format!(
                        "column `{name}`: a critical load cannot be negative, got {}",
                        format_float(value.unwrap_or_default())
                    )));
                }
            }
            if critical[k].is_some() && !fractured[k] {
                return Err(error(
                    "column `critical_load`: a load on a floe with fractured = false; floecrack records a critical load only for a floe that broke".to_string(),
                ));
            }
            if thickness[k] <= 0.0 {
                return Err(error(format!(
                    "column `mean_thickness`: must be positive, got {}",
                    format_float(thickness[k])
                )));
            }
        }
        let rows = (0..table.len())
            .map(|k| ResultRow {
                sample: samples[k],
                critical_load: critical[k],
                fractured: fractured[k],
                fragments: fragments[k],
                crack_length: crack_length[k],
                mean_thickness: thickness[k],
                alpha: alpha[k],
                most_vertical_height: height[k],
                critical_load_most_vertical: most_vertical[k],
            })
            .collect();
        Ok(ResultsTable {
            rows,
            has_most_vertical,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn result(sample: u64, critical: Option<f64>) -> FloeResult {
        FloeResult {
            sample,
            critical_load: critical,
            fractured: critical.is_some(),
            fragments: Some(if critical.is_some() { 2 } else { 1 }),
            crack_length: Some(if critical.is_some() { 1000.0 } else { 0.0 }),
            fragment_areas: if critical.is_some() {
                vec![4e5, 6e5]
            } else {
                vec![1e6]
            },
            mean_thickness: 0.9123456789012345,
            min_thickness: 1e-3,
            alpha: 0.1 + 0.2,
            most_vertical_height: Some(0.25),
            most_vertical_sin: Some(0.99),
            most_vertical_segment: Some(3),
            iterations: 120,
            seconds: 1.5,
            most_vertical: None,
            warnings: vec![],
            segments: vec![SegmentRecord {
                a: [1.0 / 3.0, 2.0],
                b: [3.0, 4.0],
                angle: 45.0,
                length: 2.8284271247461903,
                height: 0.5,
            }],
        }
    }

    #[test]
    fn floats_round_trip_through_text() {
        for x in [
            0.1 + 0.2,
            1.0 / 3.0,
            45000.0,
            1e-7,
            6.02e23,
            -2.5e-300,
            0.0,
            f64::MIN_POSITIVE,
            f64::MAX,
        ] {
            let text = format_float(x);
            assert_eq!(text.parse::<f64>().unwrap(), x, "{text}");
        }
        assert_eq!(format_float(45000.0), "45000");
        assert_eq!(format_float(0.30000000000000004), "0.30000000000000004");
    }

    #[test]
    fn records_round_trip_through_json_exactly() {
        let r = result(3, Some(45000.0));
        let text = serde_json::to_string(&r).unwrap();
        let back: FloeResult = serde_json::from_str(&text).unwrap();
        assert_eq!(back, r);
    }

    #[test]
    fn results_table_reads_what_it_writes() {
        let rows = [result(0, Some(45000.0)), result(1, None)];
        let text = results_csv(&rows, false);
        let mut lines = text.lines();
        assert_eq!(
            lines.next().unwrap(),
            "sample,critical_load,fractured,fragments,crack_length,mean_thickness,min_thickness,alpha,most_vertical_height,most_vertical_sin,iterations,seconds"
        );
        assert_eq!(
            lines.next().unwrap(),
            "0,45000,true,2,1000,0.9123456789012345,0.001,0.30000000000000004,0.25,0.99,120,1.5"
        );
        assert_eq!(
            lines.next().unwrap(),
            "1,,false,1,0,0.9123456789012345,0.001,0.30000000000000004,0.25,0.99,120,1.5"
        );
        let dir = std::env::temp_dir().join(format!("floecrack-results-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("results.csv");
        std::fs::write(&path, &text).unwrap();
        let table = ResultsTable::read(&path).unwrap();
        assert_eq!(table.rows.len(), 2);
        assert_eq!(table.rows[0].critical_load, Some(45000.0));
        assert_eq!(table.rows[1].critical_load, None);
        assert_eq!(table.rows[0].alpha, 0.1 + 0.2);
        assert_eq!(table.rows[0].fragments, Some(2));
        assert_eq!(table.rows[1].crack_length, Some(0.0));
        assert!(!table.has_most_vertical);
        let segments = segments_csv(&rows);
        assert_eq!(
            segments.lines().nth(1).unwrap(),
            "0,0,0.3333333333333333,2,3,4,45,2.8284271247461903,0.5"
        );
        std::fs::write(&path, text.replace("0,45000,true", "0,45k,true")).unwrap();
        let e = ResultsTable::read(&path).unwrap_err();
        assert_eq!(e.line, Some(2));
        assert!(e.message.contains("critical_load"), "{e}");
        std::fs::write(&path, text.replace("1,,false,1", "0,,false,1")).unwrap();
        let e = ResultsTable::read(&path).unwrap_err();
        assert!(e.message.contains("twice"), "{e}");
        std::fs::write(&path, "sample,critical_load\n1,2\n").unwrap();
        let e = ResultsTable::read(&path).unwrap_err();
        assert!(e.message.contains("fractured"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn records_and_tables_from_before_the_fragment_columns_are_read_with_them_unknown() {
        let r = result(4, Some(45000.0));
        let mut json: serde_json::Value = serde_json::to_value(&r).unwrap();
        let object = json.as_object_mut().unwrap();
        for key in ["fragments", "crack_length", "fragment_areas"] {
            assert!(object.remove(key).is_some(), "{key}");
        }
        let back: FloeResult = serde_json::from_value(json).unwrap();
        assert_eq!(back.fragments, None);
        assert_eq!(back.crack_length, None);
        assert!(back.fragment_areas.is_empty());
        // Its row has empty fragment fields, which the reader takes as unknown.
        let text = results_csv([&back], false);
        assert!(
            text.lines().nth(1).unwrap().starts_with("4,45000,true,,,"),
            "{text}"
        );
        let dir = std::env::temp_dir().join(format!("floecrack-old-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("results.csv");
        std::fs::write(&path, &text).unwrap();
        let table = ResultsTable::read(&path).unwrap();
        assert_eq!(table.rows[0].fragments, None);
        assert_eq!(table.rows[0].crack_length, None);
        // A table without the columns at all (ensembles written before they existed, such as
        // the first 312-floe study in docs/paper-study/).
        std::fs::write(
            &path,
            "sample,critical_load,fractured,mean_thickness,min_thickness,alpha,most_vertical_height,most_vertical_sin,iterations,seconds\n0,45000,true,0.9,0.001,0.3,0.25,0.99,120,1.5\n",
        )
        .unwrap();
        let table = ResultsTable::read(&path).unwrap();
        assert_eq!(table.rows[0].critical_load, Some(45000.0));
        assert_eq!(table.rows[0].fragments, None);
        std::fs::write(&path, text.replace("4,45000,true,,", "4,45000,true,two,")).unwrap();
        let e = ResultsTable::read(&path).unwrap_err();
        assert!(e.message.contains("fragments"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
