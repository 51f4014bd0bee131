//! The ice thickness field h(x) in m (docs/model.md, Stochastic thickness): a floe of intact
//! thickness h0 with thin-ice line segments, each mollified into a band.
//!
//! h_i(x) = h0 − (h0 − H_i) exp(−ξ²/(2σ)), ξ = max(0, d_i(x) − d_m), and
//! h(x) = max(h_min, min_i h_i(x)); with no segments h ≡ h0.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The paper's mollifier half-width d_m, m.
pub const PAPER_MOLLIFIER_WIDTH: f64 = 5.0;
/// The paper's mollifier spread σ (as printed: exp(−ξ²/(2σ))).
pub const PAPER_MOLLIFIER_SPREAD: f64 = 5.0;
/// The default thickness floor h_min, m.
pub const DEFAULT_FLOOR: f64 = 1e-3;

/// Where the thickness is sampled (docs/model.md, Discretisation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Sampling {
    /// The nodal P1 interpolant (the authors' code).
    Nodal,
    /// Evaluated at the points of a degree-4 quadrature rule.
    Quadrature,
}

/// The thickness of a floe as a problem takes it: a field evaluated where `sampling` says, or
/// given values at the nodes (m, interpolated linearly on each triangle).
#[derive(Debug, Clone, PartialEq)]
pub enum Thickness {
    Field {
        field: ThicknessField,
        sampling: Sampling,
    },
    Nodal(Vec<f64>),
}

impl Thickness {
    /// A field sampled at the nodes (the paper's choice).
    pub fn nodal_field(field: ThicknessField) -> Thickness {
        Thickness::Field {
            field,
            sampling: Sampling::Nodal,
        }
    }

    /// A uniform thickness `h0`, m.
    pub fn uniform(h0: f64) -> Thickness {
        Thickness::nodal_field(ThicknessField::uniform(h0))
    }
}

/// Why a file of nodal thickness values was refused: the line (1-based) and what.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct NodalValuesError {
    pub line: usize,
    pub message: String,
}

/// Reads nodal thickness values (m, `thickness.kind = "nodal"`): one value a line, in the
/// mesh's node order; blank lines and lines starting with `#` are skipped. Every value must
/// be a finite positive number. Returns each value with its 1-based line.
pub fn parse_nodal_values(text: &str) -> Result<Vec<(usize, f64)>, NodalValuesError> {
    let mut values = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let fail = |message: String| NodalValuesError {
            line: i + 1,
            message,
        };
        let h: f64 = t.parse().map_err(|_| {
            fail(format!(
                "`{t}` is not a number (one thickness value in m a line)"
            ))
        })?;
        if !(h.is_finite() && h > 0.0) {
            return Err(fail(format!(
                "the thickness {t} m of node {} is not a positive finite number",
                values.len()
            )));
        }
        values.push((i + 1, h));
    }
    Ok(values)
}

/// The text of a nodal thickness file that [`parse_nodal_values`] reads back exactly: a
/// comment line, then one value a line (Rust's shortest round-trip form).
pub fn nodal_values_text(values: &[f64]) -> String {
    let mut text = String::from("# thickness h (m) at each mesh node, in the mesh's node order\n");
    for h in values {
        text.push_str(&format!("{h:?}\n"));
    }
    text
}

/// A straight thin-ice feature: endpoints in m, thickness along it in m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Segment {
    pub a: [f64; 2],
    pub b: [f64; 2],
    pub height: f64,
}

impl Segment {
    /// The segment through `center` at `angle_deg` (degrees from the x axis) of `length` m.
    pub fn from_center(center: [f64; 2], angle_deg: f64, length: f64, height: f64) -> Segment {
        let (sin, cos) = angle_deg.to_radians().sin_cos();
        let half = 0.5 * length;
        Segment {
            a: [center[0] - half * cos, center[1] - half * sin],
            b: [center[0] + half * cos, center[1] + half * sin],
            height,
        }
    }

    /// Length in m.
    pub fn length(&self) -> f64 {
        (self.b[0] - self.a[0]).hypot(self.b[1] - self.a[1])
    }

    /// Angle of the direction a → b in degrees, in [0, 360).
    pub fn angle_deg(&self) -> f64 {
        let deg = (self.b[1] - self.a[1])
            .atan2(self.b[0] - self.a[0])
            .to_degrees();
        if deg < 0.0 { deg + 360.0 } else { deg }
    }

    /// |sin θ|: 1 for a segment across the pulling direction (eq. 14).
    pub fn abs_sin(&self) -> f64 {
        let l = self.length();
        if l > 0.0 {
            ((self.b[1] - self.a[1]) / l).abs()
        } else {
            0.0
        }
    }

    /// Euclidean distance from `x` to the segment, m.
    pub fn distance(&self, x: [f64; 2]) -> f64 {
        let d = [self.b[0] - self.a[0], self.b[1] - self.a[1]];
        let r = [x[0] - self.a[0], x[1] - self.a[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        let t = if len2 > 0.0 {
            ((r[0] * d[0] + r[1] * d[1]) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (r[0] - t * d[0]).hypot(r[1] - t * d[1])
    }
}

/// The thickness field of one floe.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThicknessField {
    /// A gridded thickness that replaces h0 (and the segments), m; `None` for the paper's
    /// field. Points outside it have no thickness: the floe must lie inside the grid.
    #[serde(skip)]
    pub grid: Option<std::sync::Arc<crate::physics::grid::Grid>>,
    /// h0, m.
    pub intact: f64,
    /// h_min, m.
    pub floor: f64,
    /// d_m, m.
    pub mollifier_width: f64,
    /// σ (as printed in the paper: exp(−ξ²/(2σ))).
    pub mollifier_spread: f64,
    pub segments: Vec<Segment>,
}

impl ThicknessField {
    /// A floe of uniform thickness `h0`.
    pub fn uniform(h0: f64) -> ThicknessField {
        ThicknessField {
            grid: None,
            intact: h0,
            floor: DEFAULT_FLOOR.min(h0),
            mollifier_width: PAPER_MOLLIFIER_WIDTH,
            mollifier_spread: PAPER_MOLLIFIER_SPREAD,
            segments: Vec::new(),
        }
    }

    /// The thickness before the floor: min over segments of h_i(x) (h0 with none), m.
    pub fn unfloored(&self, x: [f64; 2]) -> f64 {
        if let Some(grid) = &self.grid {
            return grid.at(x).unwrap_or(f64::NAN);
        }
        let mut h = self.intact;
        for s in &self.segments {
            let xi = (s.distance(x) - self.mollifier_width).max(0.0);
            let hi = self.intact
                - (self.intact - s.height) * (-xi * xi / (2.0 * self.mollifier_spread)).exp();
            h = h.min(hi);
        }
        h
    }

    /// h(x) = max(h_min, min_i h_i(x)), m.
    pub fn evaluate(&self, x: [f64; 2]) -> f64 {
        self.unfloored(x).max(self.floor)
    }

    /// α = (1/K) Σ |sin θ_i| (eq. 14); 0 without segments.
    pub fn alpha(&self) -> f64 {
        if self.segments.is_empty() {
            0.0
        } else {
            self.segments.iter().map(Segment::abs_sin).sum::<f64>() / self.segments.len() as f64
        }
    }

    /// The index of the most vertical segment (largest |sin θ|; the first on ties).
    pub fn most_vertical(&self) -> Option<usize> {
        let mut best: Option<(usize, f64)> = None;
        for (i, s) in self.segments.iter().enumerate() {
            let v = s.abs_sin();
            if best.is_none_or(|(_, b)| v > b) {
                best = Some((i, v));
            }
        }
        best.map(|(i, _)| i)
    }
}

/// The distributions of the paper's random network (docs/model.md, Stochastic thickness).
#[derive(Debug, Clone, PartialEq)]
pub struct Network {
    /// The rectangle the centres are drawn in: x range, y range, m.
    pub x_range: [f64; 2],
    pub y_range: [f64; 2],
    /// Number of segments K.
    pub count: usize,
    /// Angles θ in degrees.
    pub angle_range: [f64; 2],
    /// Lengths b in m.
    pub length_range: [f64; 2],
    /// Heights H in m.
    pub height_range: [f64; 2],
}

impl Network {
    /// The `count` segments of member `sample` of the ensemble `seed`: each drawn as c_x, c_y,
    /// θ, b, H, uniformly in their ranges, from `ChaCha8Rng::seed_from_u64(seed)` on stream
    /// `sample`.
    pub fn segments(&self, seed: u64, sample: u64) -> Vec<Segment> {
        self.segments_in(seed, sample, |_| true)
    }

    /// Like [`Network::segments`], with centres uniform in the region where `inside` holds
    /// (within the ranges): a centre outside is redrawn (c_x, c_y again), so a region that
    /// fills the ranges gives the same segments as [`Network::segments`]. After 10 000
    /// rejections in a row the last centre is kept (a region far smaller than its ranges).
    pub fn segments_in(
        &self,
        seed: u64,
        sample: u64,
        inside: impl Fn([f64; 2]) -> bool,
    ) -> Vec<Segment> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(sample);
        let mut uniform = |range: [f64; 2]| range[0] + (range[1] - range[0]) * rng.random::<f64>();
        (0..self.count)
            .map(|_| {
                let mut cx = uniform(self.x_range);
                let mut cy = uniform(self.y_range);
                let mut tries = 0;
                while !inside([cx, cy]) && tries < 10_000 {
                    cx = uniform(self.x_range);
                    cy = uniform(self.y_range);
                    tries += 1;
                }
                let angle = uniform(self.angle_range);
                let length = uniform(self.length_range);
                let height = uniform(self.height_range);
                Segment::from_center([cx, cy], angle, length, height)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mollifier_profile() {
        let field = ThicknessField {
            grid: None,
            intact: 1.0,
            floor: 1e-3,
            mollifier_width: 5.0,
            mollifier_spread: 5.0,
            segments: vec![Segment::from_center([500.0, 500.0], 90.0, 1000.0, 0.2)],
        };
        // Inside the band of half-width d_m the thickness is H exactly.
        assert!((field.evaluate([503.0, 500.0]) - 0.2).abs() < 1e-14);
        // At ξ = 2: h = 1 − 0.8·exp(−4/10).
        let expected = 1.0 - 0.8 * (-0.4f64).exp();
        assert!((field.evaluate([507.0, 100.0]) - expected).abs() < 1e-14);
        // Far away the ice is intact.
        assert!((field.evaluate([700.0, 500.0]) - 1.0).abs() < 1e-14);
    }

    #[test]
    fn floor_and_minimum_over_segments() {
        let field = ThicknessField {
            grid: None,
            intact: 1.0,
            floor: 1e-3,
            mollifier_width: 5.0,
            mollifier_spread: 5.0,
            segments: vec![
                Segment::from_center([500.0, 500.0], 0.0, 400.0, 0.5),
                Segment::from_center([500.0, 500.0], 90.0, 400.0, 0.0),
            ],
        };
        assert_eq!(field.evaluate([500.0, 500.0]), 1e-3);
        assert_eq!(field.unfloored([500.0, 500.0]), 0.0);
        assert!((field.evaluate([600.0, 500.0]) - 0.5).abs() < 1e-14);
        assert_eq!(field.most_vertical(), Some(1));
        assert!((field.alpha() - 0.5).abs() < 1e-15);
    }

    #[test]
    fn nodal_values_round_trip_and_bad_lines_are_named() {
        let values = [1.0, 0.1 + 0.2, 2.5e-3];
        let read = parse_nodal_values(&nodal_values_text(&values)).unwrap();
        assert_eq!(read.iter().map(|v| v.1).collect::<Vec<_>>(), values);
        assert_eq!(read[0].0, 2);
        let e = parse_nodal_values("1\n\n# c\n1.5\noops\n").unwrap_err();
        assert_eq!(e.line, 5);
        assert!(e.message.contains("`oops`"), "{e}");
        for bad in ["-1", "0", "NaN", "inf"] {
            let e = parse_nodal_values(&format!("1\n{bad}\n")).unwrap_err();
            assert_eq!(e.line, 2, "{bad}");
            assert!(
                e.to_string().contains(bad) && e.message.contains("node 1"),
                "{e}"
            );
        }
    }

    #[test]
    fn segment_geometry() {
        let s = Segment::from_center([0.0, 0.0], 210.0, 2.0, 0.0);
        assert!((s.length() - 2.0).abs() < 1e-14);
        assert!((s.angle_deg() - 210.0).abs() < 1e-12);
        assert!((s.abs_sin() - 0.5).abs() < 1e-14);
        // (0, 1) projects inside the segment: its distance is the distance to the line.
        assert!((s.distance([0.0, 1.0]) - 210f64.to_radians().cos().abs()).abs() < 1e-12);
        // (0, 3) projects beyond the end a = (cos 30°, sin 30°).
        assert!((s.distance([0.0, 3.0]) - 7f64.sqrt()).abs() < 1e-12);
    }
}
