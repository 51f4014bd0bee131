//! The run configuration: TOML tables with built-in defaults (the paper's section 3.3 setup),
//! `--set KEY=VALUE` overrides, and validation that names the key, the value and where it came
//! from (file and line, or the override).
//!
//! Every field has a default, so an empty file (or no file) is the paper's setup. After
//! [`Config::resolve`] every optional field holds the value the run will use, so writing the
//! resolved configuration back out reproduces the run exactly.

pub use crate::material::{Lame, PsiForm};
pub use crate::mesh::Diagonal;
pub use crate::problem::{PhaseBoundary, PhaseMass};
pub use crate::protocols::{Search, StartFrom};
pub use crate::solver::{Acceleration, ElasticitySolver, PhaseSolver};
pub use crate::thickness::Sampling;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

/// What was wrong with the input, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// The dotted key at fault (`mesh.nx`), when one key is to blame.
    pub key: Option<String>,
    /// Where the value came from: `config.toml line 4`, `--set mesh.nx=0`, or a default.
    pub location: Option<String>,
    /// What is wrong, with the value.
    pub message: String,
}

impl ConfigError {
    /// An error about one key.
    pub fn key(key: &str, message: impl Into<String>) -> Self {
        ConfigError {
            key: Some(key.to_string()),
            location: None,
            message: message.into(),
        }
    }

    /// An error not tied to a single key.
    pub fn general(message: impl Into<String>) -> Self {
        ConfigError {
            key: None,
            location: None,
            message: message.into(),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(location) = &self.location {
            write!(f, "{location}: ")?;
        }
        if let Some(key) = &self.key {
            write!(f, "`{key}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for ConfigError {}

/// The whole configuration of one floe run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    pub floe: FloeConfig,
    pub mesh: MeshConfig,
    pub material: MaterialConfig,
    pub thickness: ThicknessConfig,
    pub boundary: BoundaryConfig,
    pub loading: LoadingConfig,
    pub solver: SolverConfig,
    pub fracture: FractureConfig,
}

/// The floe's rectangle, in metres; its lower-left corner is the origin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FloeConfig {
    pub width: f64,
    pub height: f64,
}

impl Default for FloeConfig {
    fn default() -> Self {
        FloeConfig {
            width: 1000.0,
            height: 1000.0,
        }
    }
}

/// The structured mesh: `nx` × `ny` squares, each split in two triangles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MeshConfig {
    pub nx: usize,
    pub ny: usize,
    pub diagonal: Diagonal,
}

impl Default for MeshConfig {
    fn default() -> Self {
        MeshConfig {
            nx: 200,
            ny: 200,
            diagonal: Diagonal::Right,
        }
    }
}

/// Elastic and fracture constants (MODEL.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaterialConfig {
    /// E in Pa.
    pub youngs_modulus: f64,
    /// ν, dimensionless.
    pub poisson_ratio: f64,
    /// G in J/m² (energy per metre of crack for the 1 m reference thickness).
    pub toughness: f64,
    /// ℓ in m.
    pub length_scale: f64,
    /// η, dimensionless residual stiffness.
    pub residual_stiffness: f64,
    pub lame: Lame,
    pub psi: PsiForm,
}

impl Default for MaterialConfig {
    fn default() -> Self {
        use crate::material::*;
        MaterialConfig {
            youngs_modulus: PAPER_YOUNGS_MODULUS,
            poisson_ratio: PAPER_POISSON_RATIO,
            toughness: PAPER_TOUGHNESS,
            length_scale: PAPER_LENGTH_SCALE,
            residual_stiffness: PAPER_RESIDUAL_STIFFNESS,
            lame: Lame::Paper,
            psi: PsiForm::Consistent,
        }
    }
}

impl From<&MaterialConfig> for crate::material::Material {
    /// The material a `[material]` table describes.
    fn from(m: &MaterialConfig) -> Self {
        let mut material =
            crate::material::Material::new(m.youngs_modulus, m.poisson_ratio, m.lame);
        material.toughness = m.toughness;
        material.length_scale = m.length_scale;
        material.residual_stiffness = m.residual_stiffness;
        material.psi = m.psi;
        material
    }
}

/// Which thickness model (MODEL.md, Stochastic thickness).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ThicknessKind {
    Uniform,
    Line,
    Dfn,
    Segments,
}

/// One explicit thin-ice segment: endpoints in metres, thickness along it in metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentConfig {
    pub a: [f64; 2],
    pub b: [f64; 2],
    pub height: f64,
}

/// The thickness field. Keys that belong to another `kind` are kept but not used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ThicknessConfig {
    pub kind: ThicknessKind,
    /// Intact thickness h0 in m.
    pub value: f64,
    /// Floor h_min in m.
    pub floor: f64,
    /// d_m in m: the half-width of the band at the full thin-ice height.
    pub mollifier_width: f64,
    /// σ of exp(−ξ²/(2σ)) (as printed in the paper, not squared).
    pub mollifier_spread: f64,
    pub sampling: Sampling,
    /// `line`: thickness along the line, in m.
    pub height: f64,
    /// `line`: centre in m (default: the floe's centre).
    pub center: Option<[f64; 2]>,
    /// `line`: angle in degrees from the x axis (90 = vertical).
    pub angle: f64,
    /// `line`: length in m (default: the floe's height, so a vertical line spans the floe).
    pub length: Option<f64>,
    /// `dfn`: number of segments K.
    pub count: usize,
    /// `dfn`: the seed of the random stream.
    pub seed: u64,
    /// `dfn`: the member of an ensemble (the ChaCha stream); 0 for a single floe.
    pub sample: u64,
    /// `dfn`: range of segment lengths in m.
    pub length_range: [f64; 2],
    /// `dfn`: range of segment heights in m (default: [0, value]).
    pub height_range: Option<[f64; 2]>,
    /// `dfn`: range of angles in degrees.
    pub angle_range: [f64; 2],
    /// `segments`: the explicit list.
    pub segments: Vec<SegmentConfig>,
}

impl Default for ThicknessConfig {
    fn default() -> Self {
        ThicknessConfig {
            kind: ThicknessKind::Uniform,
            value: 1.0,
            floor: crate::thickness::DEFAULT_FLOOR,
            mollifier_width: crate::thickness::PAPER_MOLLIFIER_WIDTH,
            mollifier_spread: crate::thickness::PAPER_MOLLIFIER_SPREAD,
            sampling: Sampling::Nodal,
            height: 0.2,
            center: None,
            angle: 90.0,
            length: None,
            count: 10,
            seed: 1,
            sample: 0,
            length_range: [500.0, 1500.0],
            height_range: None,
            angle_range: [0.0, 360.0],
            segments: Vec::new(),
        }
    }
}

/// Right-edge condition (MODEL.md, Boundary conditions).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RightEdge {
    /// u = 0 (the paper).
    Clamped,
    /// u1 = 0 on the edge, u2 = 0 at its lowest node only.
    Roller,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BoundaryConfig {
    pub right: RightEdge,
}

impl Default for BoundaryConfig {
    fn default() -> Self {
        BoundaryConfig {
            right: RightEdge::Clamped,
        }
    }
}

/// The load on the left edge (MODEL.md, Boundary conditions).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LoadingKind {
    /// u1 = −D (eq. 11, the edge moves away from the floe).
    Tension,
    /// u1 = +D.
    Compression,
    /// u2 = D̄ (eq. 12).
    Shear,
    /// A pulling traction L along −e1, raised in steps until fracture (eq. 13, section 3.3).
    TractionRamp,
}

impl LoadingKind {
    /// Whether the left edge is displacement-controlled.
    pub fn is_displacement(self) -> bool {
        !matches!(self, LoadingKind::TractionRamp)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LoadingConfig {
    pub kind: LoadingKind,
    /// Prescribed displacement magnitude in m (default 5e-3, or 5e-2 for shear).
    pub displacement: Option<f64>,
    /// First traction of the ramp, N/m.
    pub start: f64,
    /// Traction increment, N/m.
    pub step: f64,
    /// Last traction tried, N/m.
    pub max: f64,
    /// How the critical load is searched for among the ramp's loads.
    pub search: Search,
}

impl Default for LoadingConfig {
    fn default() -> Self {
        let ramp = crate::protocols::RampOptions::default();
        LoadingConfig {
            kind: LoadingKind::TractionRamp,
            displacement: None,
            start: ramp.start,
            step: ramp.step,
            max: ramp.max,
            search: ramp.search,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverConfig {
    /// ϵ: stop when max|s − s_prev| < ϵ.
    pub tolerance: f64,
    /// N: the most staggered iterations per load step.
    pub max_iterations: usize,
    pub start: StartFrom,
    /// Under traction control, end a load step's iterations as soon as the fracture test holds.
    pub early_stop: bool,
    pub phase_bc: PhaseBoundary,
    pub phase_mass: PhaseMass,
    /// How the elasticity system of each iteration is solved.
    pub elasticity_solver: ElasticitySolver,
    /// How the phase-field system of each iteration is solved.
    pub phase_solver: PhaseSolver,
    /// Acceleration of the staggered fixed-point iteration.
    pub acceleration: Acceleration,
    /// Anderson acceleration: the number of past iterations it combines.
    pub anderson_depth: usize,
}

impl Default for SolverConfig {
    fn default() -> Self {
        let ramp = crate::protocols::RampOptions::default();
        let model = crate::problem::ModelOptions::default();
        let solver = crate::solver::SolverOptions::default();
        SolverConfig {
            tolerance: ramp.criteria.tolerance,
            max_iterations: ramp.criteria.max_iterations,
            start: ramp.start_from,
            early_stop: ramp.early_stop,
            phase_bc: model.phase_boundary,
            phase_mass: model.phase_mass,
            elasticity_solver: solver.elasticity,
            phase_solver: solver.phase,
            acceleration: solver.acceleration,
            anderson_depth: solver.anderson_depth,
        }
    }
}

/// The tests of complete fracture (MODEL.md, Critical stress).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FractureConfig {
    /// s*: fracture needs min s below this.
    pub min_phase: f64,
    /// Traction loading: fracture needs max |u| above this, in m.
    pub min_displacement: f64,
    /// Displacement loading: fracture needs the reaction below this fraction of the intact one.
    pub residual_fraction: f64,
}

impl Default for FractureConfig {
    fn default() -> Self {
        let traction = crate::protocols::RampOptions::default().fracture;
        let displacement = crate::protocols::DisplacementFracture::default();
        FractureConfig {
            min_phase: traction.min_phase,
            min_displacement: traction.min_displacement,
            residual_fraction: displacement.residual_fraction,
        }
    }
}

/// Where a configuration came from, so that errors can point at it.
#[derive(Debug, Clone, Default)]
pub struct ConfigSource {
    /// The file's name as the user gave it, and its text.
    pub file: Option<(String, String)>,
    /// The `--set` overrides, in order, as given.
    pub overrides: Vec<String>,
}

impl ConfigSource {
    /// The name and text of a configuration file (`None` for no file), or an error naming
    /// the file that cannot be read.
    pub fn read_file(path: Option<&Path>) -> Result<Option<(String, String)>, ConfigError> {
        let Some(p) = path else { return Ok(None) };
        let text = std::fs::read_to_string(p).map_err(|e| ConfigError {
            key: None,
            location: Some(p.display().to_string()),
            message: format!("cannot read the configuration file: {e}"),
        })?;
        Ok(Some((p.display().to_string(), text)))
    }

    /// Points an error at the override or the file line that set its key.
    fn locate(&self, mut error: ConfigError) -> ConfigError {
        if error.location.is_some() {
            return error;
        }
        if let Some(key) = &error.key {
            let base = key.split('[').next().unwrap_or(key);
            if let Some(o) = self
                .overrides
                .iter()
                .rev()
                .find(|o| o.split('=').next().map(str::trim) == Some(base))
            {
                error.location = Some(format!("--set {o}"));
            } else if let Some((name, text)) = &self.file {
                error.location = Some(match find_key_line(text, key) {
                    Some(line) => format!("{name} line {line}"),
                    None => format!("{name} (default value)"),
                });
            } else {
                error.location = Some("built-in default".to_string());
            }
        }
        error
    }
}

impl Config {
    /// The paper's section 3.3 setup (every default).
    pub fn paper() -> Self {
        Config::default()
    }

    /// Reads a configuration file (or the defaults when `path` is `None`), applies the
    /// `--set` overrides, resolves the defaults that depend on other keys and validates it.
    pub fn load(path: Option<&Path>, overrides: &[String]) -> Result<Config, ConfigError> {
        let source = ConfigSource {
            file: ConfigSource::read_file(path)?,
            overrides: overrides.to_vec(),
        };
        Config::from_source(&source)
    }

    /// Like [`Config::load`], from text already in memory.
    pub fn from_source(source: &ConfigSource) -> Result<Config, ConfigError> {
        let mut table = toml::Table::new();
        if let Some((name, text)) = &source.file {
            // Deserialising the file alone first gives messages with its line numbers.
            toml::from_str::<Config>(text).map_err(|e| ConfigError {
                key: None,
                location: Some(name.clone()),
                message: e.to_string().trim_end().to_string(),
            })?;
            table = text.parse::<toml::Table>().map_err(|e| ConfigError {
                key: None,
                location: Some(name.clone()),
                message: e.to_string().trim_end().to_string(),
            })?;
        }
        for o in &source.overrides {
            apply_override(&mut table, o)?;
            Config::deserialize(toml::Value::Table(table.clone())).map_err(|e| ConfigError {
                key: o.split('=').next().map(|k| k.trim().to_string()),
                location: Some(format!("--set {o}")),
                message: e.message().trim_end().to_string(),
            })?;
        }
        let mut config =
            Config::deserialize(toml::Value::Table(table)).map_err(|e| ConfigError {
                key: None,
                location: None,
                message: e.message().to_string(),
            })?;
        config.resolve();
        config.validate().map_err(|e| source.locate(e))?;
        Ok(config)
    }

    /// Fills every optional key with the value the run will use.
    pub fn resolve(&mut self) {
        let (center, length) = (self.line_center(), self.line_length());
        let t = &mut self.thickness;
        t.center.get_or_insert(center);
        t.length.get_or_insert(length);
        t.height_range.get_or_insert([0.0, t.value]);
        self.loading.displacement = Some(self.displacement());
    }

    /// The prescribed displacement magnitude D in m: `loading.displacement`, or by default
    /// 5e-3 m (5e-2 m for shear), the paper's D and D̄.
    pub fn displacement(&self) -> f64 {
        self.loading
            .displacement
            .unwrap_or(match self.loading.kind {
                LoadingKind::Shear => 5e-2,
                _ => 5e-3,
            })
    }

    /// The centre of a `line` thickness: `thickness.center`, or the floe's centre.
    pub fn line_center(&self) -> [f64; 2] {
        self.thickness
            .center
            .unwrap_or([self.floe.width / 2.0, self.floe.height / 2.0])
    }

    /// The length of a `line` thickness: `thickness.length`, or the floe's height (a
    /// vertical line then spans the floe).
    pub fn line_length(&self) -> f64 {
        self.thickness.length.unwrap_or(self.floe.height)
    }

    /// Checks ranges; the error names the key and the value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        fn positive(key: &str, v: f64) -> Result<(), ConfigError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ConfigError::key(
                    key,
                    format!("must be a positive number, got {v}"),
                ))
            }
        }
        fn non_negative(key: &str, v: f64) -> Result<(), ConfigError> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(ConfigError::key(
                    key,
                    format!("must be zero or positive, got {v}"),
                ))
            }
        }
        fn finite(key: &str, v: f64) -> Result<(), ConfigError> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(ConfigError::key(
                    key,
                    format!("must be a finite number, got {v}"),
                ))
            }
        }
        fn range(key: &str, r: [f64; 2], min: f64) -> Result<(), ConfigError> {
            if r[0].is_finite() && r[1].is_finite() && r[0] >= min && r[1] >= r[0] {
                Ok(())
            } else {
                Err(ConfigError::key(
                    key,
                    format!(
                        "must be [low, high] with {min} <= low <= high, got [{}, {}]",
                        r[0], r[1]
                    ),
                ))
            }
        }
        positive("floe.width", self.floe.width)?;
        positive("floe.height", self.floe.height)?;
        if self.mesh.nx == 0 {
            return Err(ConfigError::key("mesh.nx", "must be at least 1, got 0"));
        }
        if self.mesh.ny == 0 {
            return Err(ConfigError::key("mesh.ny", "must be at least 1, got 0"));
        }
        let nodes = (self.mesh.nx as u128 + 1) * (self.mesh.ny as u128 + 1);
        if nodes > u32::MAX as u128 / 4 {
            return Err(ConfigError::key(
                "mesh.nx",
                format!(
                    "mesh {} x {} is too large ({nodes} nodes)",
                    self.mesh.nx, self.mesh.ny
                ),
            ));
        }
        let m = &self.material;
        positive("material.youngs_modulus", m.youngs_modulus)?;
        let nu = m.poisson_ratio;
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(ConfigError::key(
                "material.poisson_ratio",
                format!("must lie in (-1, 0.5), got {nu}"),
            ));
        }
        positive("material.toughness", m.toughness)?;
        positive("material.length_scale", m.length_scale)?;
        positive("material.residual_stiffness", m.residual_stiffness)?;
        if m.residual_stiffness >= 1.0 {
            return Err(ConfigError::key(
                "material.residual_stiffness",
                format!("must be much smaller than 1, got {}", m.residual_stiffness),
            ));
        }
        let t = &self.thickness;
        positive("thickness.value", t.value)?;
        positive("thickness.floor", t.floor)?;
        if t.floor > t.value {
            return Err(ConfigError::key(
                "thickness.floor",
                format!(
                    "must not exceed the intact thickness thickness.value = {}, got {}",
                    t.value, t.floor
                ),
            ));
        }
        non_negative("thickness.mollifier_width", t.mollifier_width)?;
        positive("thickness.mollifier_spread", t.mollifier_spread)?;
        // Every key is checked whatever the kind, so that a later `--set thickness.kind=...`
        // never meets a value that was silently wrong.
        non_negative("thickness.height", t.height)?;
        finite("thickness.angle", t.angle)?;
        if let Some(c) = t.center {
            finite("thickness.center", c[0])?;
            finite("thickness.center", c[1])?;
        }
        if let Some(l) = t.length {
            positive("thickness.length", l)?;
        }
        range("thickness.length_range", t.length_range, 0.0)?;
        if let Some(r) = t.height_range {
            range("thickness.height_range", r, 0.0)?;
        }
        range("thickness.angle_range", t.angle_range, f64::NEG_INFINITY)?;
        for (i, s) in t.segments.iter().enumerate() {
            let key = format!("thickness.segments[{i}]");
            for v in [s.a[0], s.a[1]] {
                finite(&format!("{key}.a"), v)?;
            }
            for v in [s.b[0], s.b[1]] {
                finite(&format!("{key}.b"), v)?;
            }
            non_negative(&format!("{key}.height"), s.height)?;
        }
        if t.kind == ThicknessKind::Segments && t.segments.is_empty() {
            return Err(ConfigError::key(
                "thickness.segments",
                "kind = \"segments\" needs at least one [[thickness.segments]] entry",
            ));
        }
        let l = &self.loading;
        if l.kind.is_displacement() {
            positive("loading.displacement", self.displacement())?;
        } else {
            non_negative("loading.start", l.start)?;
            positive("loading.step", l.step)?;
            finite("loading.max", l.max)?;
            if l.max < l.start {
                return Err(ConfigError::key(
                    "loading.max",
                    format!(
                        "must be at least loading.start = {}, got {}",
                        l.start, l.max
                    ),
                ));
            }
            let steps = ((l.max - l.start) / l.step).floor() + 1.0;
            if steps > 1e6 {
                return Err(ConfigError::key(
                    "loading.step",
                    format!("gives {steps} load steps; at most 1e6 are allowed"),
                ));
            }
        }
        let s = &self.solver;
        positive("solver.tolerance", s.tolerance)?;
        if s.max_iterations == 0 {
            return Err(ConfigError::key(
                "solver.max_iterations",
                "must be at least 1, got 0",
            ));
        }
        if !(1..=20).contains(&s.anderson_depth) {
            return Err(ConfigError::key(
                "solver.anderson_depth",
                format!("must lie in 1..=20, got {}", s.anderson_depth),
            ));
        }
        let f = &self.fracture;
        if !(f.min_phase > 0.0 && f.min_phase < 1.0) {
            return Err(ConfigError::key(
                "fracture.min_phase",
                format!("must lie in (0, 1), got {}", f.min_phase),
            ));
        }
        positive("fracture.min_displacement", f.min_displacement)?;
        if !(f.residual_fraction > 0.0 && f.residual_fraction < 1.0) {
            return Err(ConfigError::key(
                "fracture.residual_fraction",
                format!("must lie in (0, 1), got {}", f.residual_fraction),
            ));
        }
        Ok(())
    }

    /// The configuration as TOML text (every key explicit after [`Config::resolve`]).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
    }
}

/// Applies one `KEY=VALUE` override to a TOML table. The value is read as a TOML value
/// (`10`, `0.5`, `true`, `[1, 2]`, `"text"`); anything else is taken as a bare string.
fn apply_override(table: &mut toml::Table, assignment: &str) -> Result<(), ConfigError> {
    let bad = |message: String| ConfigError {
        key: None,
        location: Some(format!("--set {assignment}")),
        message,
    };
    let (key, value) = assignment
        .split_once('=')
        .ok_or_else(|| bad("expected KEY=VALUE, e.g. --set mesh.nx=100".to_string()))?;
    let key = key.trim();
    let value = value.trim();
    let parts: Vec<&str> = key.split('.').collect();
    if key.is_empty() || parts.iter().any(|p| p.is_empty()) {
        return Err(bad(format!("`{key}` is not a dotted key such as mesh.nx")));
    }
    let parsed = format!("v = {value}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()));
    let mut current = table;
    for part in &parts[..parts.len() - 1] {
        let entry = current
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        current = match entry {
            toml::Value::Table(t) => t,
            _ => return Err(bad(format!("`{part}` in `{key}` is not a table"))),
        };
    }
    current.insert(parts[parts.len() - 1].to_string(), parsed);
    Ok(())
}

/// The 1-based line on which a dotted key (`mesh.nx`, `thickness.segments[1].height`) is
/// set in a TOML text, found by following `[table]` headers and `key =` lines.
pub fn find_key_line(text: &str, dotted: &str) -> Option<usize> {
    // Split `thickness.segments[1].height` into the table path and the array index.
    let (path, index, leaf) = match dotted.find('[') {
        Some(open) => {
            let close = dotted.find(']')?;
            let index: usize = dotted[open + 1..close].parse().ok()?;
            let leaf = dotted[close + 1..].trim_start_matches('.');
            (&dotted[..open], Some(index), leaf)
        }
        None => {
            let (table, leaf) = dotted.rsplit_once('.').unwrap_or(("", dotted));
            (table, None, leaf)
        }
    };
    let mut table = String::new();
    let mut array_count: usize = 0;
    let mut in_wanted = path.is_empty() && index.is_none();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if let Some(name) = line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
            table = name.trim().to_string();
            if Some(table.as_str()) == Some(path) && index.is_some() {
                in_wanted = index == Some(array_count);
                array_count += 1;
            } else {
                in_wanted = false;
            }
            continue;
        }
        if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            table = name.trim().to_string();
            in_wanted = index.is_none() && table == path;
            continue;
        }
        if let Some((k, _)) = line.split_once('=') {
            let k = k.trim().trim_matches('"');
            if leaf.is_empty() && in_wanted {
                return Some(n + 1);
            }
            if in_wanted && k == leaf {
                return Some(n + 1);
            }
            // Dotted keys written in a parent table: `mesh.nx = 10` at the top level.
            if index.is_none() {
                let full = if table.is_empty() {
                    k.to_string()
                } else {
                    format!("{table}.{k}")
                };
                if full == dotted {
                    return Some(n + 1);
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_text(text: &str, overrides: &[&str]) -> Result<Config, ConfigError> {
        Config::from_source(&ConfigSource {
            file: Some(("test.toml".to_string(), text.to_string())),
            overrides: overrides.iter().map(|s| s.to_string()).collect(),
        })
    }

    #[test]
    fn empty_file_is_the_paper_setup() {
        let c = from_text("", &[]).expect("defaults are valid");
        assert_eq!(c.mesh.nx, 200);
        assert_eq!(c.loading.kind, LoadingKind::TractionRamp);
        assert_eq!(c.thickness.center, Some([500.0, 500.0]));
        assert_eq!(c.loading.displacement, Some(5e-3));
    }

    #[test]
    fn overrides_replace_file_values_and_resolve_defaults() {
        let c = from_text("[mesh]\nnx = 10\n", &["mesh.nx=20", "loading.kind=shear"]).unwrap();
        assert_eq!(c.mesh.nx, 20);
        assert_eq!(c.loading.kind, LoadingKind::Shear);
        assert_eq!(c.loading.displacement, Some(5e-2));
    }

    #[test]
    fn errors_name_the_key_and_line() {
        let e = from_text("[mesh]\nnx = 0\n", &[]).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("mesh.nx"));
        assert_eq!(e.location.as_deref(), Some("test.toml line 2"));
        let e = from_text("", &["material.poisson_ratio=0.5"]).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("material.poisson_ratio"));
        assert!(e.to_string().contains("--set material.poisson_ratio=0.5"));
        let e = from_text("[mesh]\nnxx = 3\n", &[]).unwrap_err();
        assert!(e.to_string().contains("nxx"), "{e}");
        assert!(e.to_string().contains("line 2"), "{e}");
        let e = from_text("", &["mesh.nx=abc"]).unwrap_err();
        assert!(e.to_string().contains("mesh.nx"), "{e}");
    }

    #[test]
    fn resolved_config_round_trips() {
        let c = from_text("", &["thickness.kind=dfn", "thickness.seed=7"]).unwrap();
        let again = from_text(&c.to_toml(), &[]).unwrap();
        assert_eq!(c, again);
    }

    #[test]
    fn key_lines_follow_tables_and_arrays() {
        let text = "a = 1\n[mesh]\nnx = 3\n[[thickness.segments]]\nheight = 1\n[[thickness.segments]]\nheight = 2\n";
        assert_eq!(find_key_line(text, "mesh.nx"), Some(3));
        assert_eq!(find_key_line(text, "thickness.segments[1].height"), Some(7));
        assert_eq!(find_key_line(text, "mesh.ny"), None);
    }
}
