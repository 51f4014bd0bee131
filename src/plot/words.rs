//! The words of the pictures' titles: what a study names its loading and thickness
//! ([`Labels`], [`LoadingWords`]), outcomes and numbers to a few significant digits.

use crate::protocols::RunReport;

/// The words of a floe's pictures, from its study: the intact thickness (top of the
/// thickness colour bar, m), the loading and the thickness model.
#[derive(Debug, Clone, PartialEq)]
pub struct Labels {
    pub intact_thickness: f64,
    pub loading: LoadingWords,
    /// E.g. "random network, seed 3".
    pub thickness_model: String,
}

/// A run's loading, as its pictures and progress lines name it.
#[derive(Debug, Clone, PartialEq)]
pub enum LoadingWords {
    /// This many loads on any part of the boundary, scaled by a load factor.
    Loads(usize),
    /// A prescribed displacement of the paper's left edge: its name ("tension"), symbol
    /// ("D", or "u2": the paper's D̄ written out, since the text renderer cannot place a
    /// combining macron) and value (m).
    Displacement {
        name: &'static str,
        symbol: &'static str,
        value: f64,
    },
    /// The paper's traction ramp on the left edge (the load factor is L in N/m).
    TractionRamp,
}

impl LoadingWords {
    /// The loading and its load in words: "tension, D = 5 mm", "shear, u2 = 50 mm",
    /// "traction ramp, L = 60 kN/m", "3 loads × 2.5" (`load` is the last load factor of a
    /// ramp, if any).
    pub fn describe(&self, load: Option<f64>) -> String {
        match *self {
            LoadingWords::Loads(n) => {
                let what = if n == 1 {
                    "1 load".to_string()
                } else {
                    format!("{n} loads")
                };
                match load {
                    Some(factor) => format!("{what} \u{d7} {}", significant(factor)),
                    None => what,
                }
            }
            LoadingWords::Displacement {
                name,
                symbol,
                value,
            } => format!("{name}, {symbol} = {}", length_words(value)),
            LoadingWords::TractionRamp => match load {
                Some(l) => format!("traction ramp, L = {} kN/m", significant(l / 1e3)),
                None => "traction ramp".to_string(),
            },
        }
    }

    /// The load of one step in words, for progress lines: "load factor 2.5",
    /// "L = 60.0 kN/m", or the displacement loading's name.
    pub fn step(&self, load: Option<f64>) -> String {
        match (load, self) {
            (Some(l), LoadingWords::Loads(_)) => format!("load factor {l}"),
            (Some(l), _) => format!("L = {:.1} kN/m", l / 1e3),
            (None, LoadingWords::Displacement { name, .. }) => name.to_string(),
            (None, LoadingWords::Loads(_)) => "loads".to_string(),
            (None, LoadingWords::TractionRamp) => "traction-ramp".to_string(),
        }
    }
}

/// The result of a run in words.
pub fn outcome_label(report: &RunReport) -> String {
    match report.critical_load_factor {
        Some(factor) => format!("critical load factor {}", significant(factor)),
        None => outcome_words(report.critical_load, report.fractured),
    }
}

/// "critical load 60 kN/m" (`critical_load` in N/m), "fractured" or "not fractured".
pub fn outcome_words(critical_load: Option<f64>, fractured: bool) -> String {
    outcome_words_with(critical_load, fractured, significant)
}

/// [`outcome_words`] with the critical load in kN/m written by `kn_per_m`, e.g. to one
/// decimal ("critical load 60.0 kN/m", as `floecrack run` prints it).
pub fn outcome_words_with(
    critical_load: Option<f64>,
    fractured: bool,
    kn_per_m: impl Fn(f64) -> String,
) -> String {
    match (critical_load, fractured) {
        (Some(l), _) => format!("critical load {} kN/m", kn_per_m(l / 1e3)),
        (None, true) => "fractured".to_string(),
        (None, false) => "not fractured".to_string(),
    }
}

/// A length in the unit that reads best: "5 mm", "50 mm", "1.2 m".
pub(crate) fn length_words(metres: f64) -> String {
    if metres.abs() < 1.0 {
        format!("{} mm", significant(metres * 1e3))
    } else {
        format!("{} m", significant(metres))
    }
}

/// A number with at most three significant digits and no trailing zeros.
pub fn significant(x: f64) -> String {
    if x == 0.0 {
        // Also for −0, which would print as "-0".
        return "0".to_string();
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    // At most six decimals: axis ticks computed in floating point land on values like
    // −1.1e-16 for 0, which then print as 0.
    let digits = (2 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
    let text = format!("{x:.digits$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    if text == "-0" { "0".to_string() } else { text }
}
