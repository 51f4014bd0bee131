//! The run configuration: TOML tables with built-in defaults (the paper's section 3.3 setup),
//! `--set KEY=VALUE` overrides, and validation that names the key, the value and where it came
//! from (file and line, or the override).
//!
//! Every field has a default, so an empty file (or no file) is the paper's setup. After
//! [`Config::resolve`] every optional field holds the value the run will use, so writing the
//! resolved configuration back out reproduces the run exactly.
//!
//! Entry point: [`Config::load`] (a file and `--set`s) or [`Config::from_source_over`] (a
//! command's preset under them). The tables are in [`schema`]; `--set` and the words of
//! errors in `overrides`; reading the files a configuration names in `files`; the checks and
//! warnings in `validate`.

pub use crate::mesh::Diagonal;
pub use crate::physics::material::{
    FractureModel, Lame, PsiForm, Split, SplitMode, ToughnessScaling,
};
pub use crate::physics::thickness::Sampling;
pub use crate::problem::{PhaseBoundary, PhaseMass, Support};
pub use crate::protocols::{Breaking, Search, StartFrom};
pub use crate::solver::{
    Acceleration, ElasticitySolver, InnerTolerance, Irreversibility, PhaseSolver,
};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

mod files;
mod overrides;
pub mod schema;
mod validate;

pub(crate) use files::user_ring;
pub use files::{Contact, parse_contacts, read_grid, read_nodal};
use overrides::{apply_override, blame_key, humanise, merge_tables};
pub use overrides::{find_key_line, shown};
pub use schema::*;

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

/// Where a configuration came from, so that errors can point at it.
#[derive(Debug, Clone, Default)]
pub struct ConfigSource {
    /// The file's name as the user gave it, and its text.
    pub file: Option<(String, String)>,
    /// The `--set` overrides, in order, as given.
    pub overrides: Vec<String>,
}

/// What a library caller gives in memory instead of a file the configuration would name
/// (the Python bindings' meshes and nodal thickness arrays): a mesh for `mesh.kind =
/// "gmsh"` without `file`, nodal values for `thickness.kind = "nodal"` without `file`.
/// They are checked as the files would be.
#[derive(Debug, Clone, Copy, Default)]
pub struct Supplied<'a> {
    pub mesh: Option<&'a crate::mesh::Mesh>,
    /// m, one value per node of the mesh, in its node order.
    pub nodal_thickness: Option<&'a [f64]>,
}

/// The most lines of a random thickness network (`thickness.count`): each line is a band
/// the mesh must resolve, so ten thousand already needs a mesh finer than any machine holds.
pub const MAX_NETWORK_LINES: usize = 10_000;

/// The largest magnitude of a length or coordinate, m (a million kilometres): beyond it,
/// squares of lengths overflow double precision in the geometry.
pub const COORDINATE_LIMIT: f64 = 1e9;

impl ConfigSource {
    /// The name and text of a configuration file (`None` for no file), or an error naming
    /// the file that cannot be read.
    pub fn read_file(path: Option<&Path>) -> Result<Option<(String, String)>, ConfigError> {
        let Some(p) = path else { return Ok(None) };
        let text = crate::io::input::read_text(p, crate::io::input::CONFIG_LIMIT).map_err(|e| {
            ConfigError {
                key: None,
                location: Some(p.display().to_string()),
                message: format!("cannot read the configuration file: {e}"),
            }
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
        Config::from_source_with(source, Supplied::default())
    }

    /// Like [`Config::from_source`], with a mesh or nodal thickness given in memory in
    /// place of the files (see [`Supplied`]); the run then needs the same data
    /// ([`crate::study::experiment::Floe::with_data`]).
    pub fn from_source_with(
        source: &ConfigSource,
        supplied: Supplied<'_>,
    ) -> Result<Config, ConfigError> {
        Config::from_source_over(None, source, supplied)
    }

    /// Like [`Config::from_source_with`], with the keys of `preset` (a command's own
    /// settings, e.g. `floecrack split`'s) in place of the built-in defaults: the file's
    /// keys, then the overrides, come after them, so the user's configuration wins.
    pub fn from_source_over(
        preset: Option<&Config>,
        source: &ConfigSource,
        supplied: Supplied<'_>,
    ) -> Result<Config, ConfigError> {
        let mut table = match preset {
            Some(preset) => toml::Table::try_from(preset)
                .map_err(|e| ConfigError::general(format!("the command's own settings: {e}")))?,
            None => toml::Table::new(),
        };
        if let Some((name, text)) = &source.file {
            // Deserialising the file alone first gives messages with its line numbers.
            toml::from_str::<Config>(text).map_err(|e| ConfigError {
                key: None,
                location: Some(name.clone()),
                message: humanise(e.to_string().trim_end()),
            })?;
            let file = text.parse::<toml::Table>().map_err(|e| ConfigError {
                key: None,
                location: Some(name.clone()),
                message: humanise(e.to_string().trim_end()),
            })?;
            merge_tables(&mut table, file);
            // Some errors (an over-long array) carry no position: find the key to blame.
            if let Some((key, message)) = blame_key(&table) {
                return Err(source.locate(ConfigError::key(&key, message)));
            }
        }
        for o in &source.overrides {
            apply_override(&mut table, o)?;
            if let Err(e) = Config::deserialize(toml::Value::Table(table.clone())) {
                let (key, message) = blame_key(&table).unwrap_or_else(|| {
                    let key = o.split('=').next().unwrap_or_default().trim().to_string();
                    (key, humanise(e.message().trim_end()))
                });
                return Err(source.locate(ConfigError::key(&key, message)));
            }
        }
        let mut config =
            Config::deserialize(toml::Value::Table(table)).map_err(|e| ConfigError {
                key: None,
                location: None,
                message: humanise(e.message()),
            })?;
        let base = source
            .file
            .as_ref()
            .and_then(|(name, _)| Path::new(name).parent().map(Path::to_path_buf))
            .unwrap_or_default();
        config.resolve_files(&base).map_err(|e| source.locate(e))?;
        config.resolve();
        // The floe first: a bad polygon would otherwise show up as a strange default.
        config
            .validate_floe_with(supplied)
            .map_err(|e| source.locate(e))?;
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
        self.loading.tolerance.get_or_insert(self.solver.tolerance);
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
        let [lo, hi] = self.extent();
        self.thickness
            .center
            .unwrap_or([0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])])
    }

    /// The length of a `line` thickness: `thickness.length`, or the floe's height (a
    /// vertical line then spans the floe).
    pub fn line_length(&self) -> f64 {
        let [lo, hi] = self.extent();
        self.thickness.length.unwrap_or(hi[1] - lo[1])
    }

    /// The floe's bounding box [lower-left, upper-right], m: the rectangle, or the box of a
    /// polygon's outline (a Gmsh floe's is known only from its mesh: the rectangle's keys
    /// stand in).
    pub fn extent(&self) -> [[f64; 2]; 2] {
        let f = &self.floe;
        if f.shape == FloeShape::Polygon && !f.outline.is_empty() {
            let mut lo = [f64::INFINITY; 2];
            let mut hi = [f64::NEG_INFINITY; 2];
            for p in &f.outline {
                for c in 0..2 {
                    lo[c] = lo[c].min(p[c]);
                    hi[c] = hi[c].max(p[c]);
                }
            }
            [lo, hi]
        } else {
            [[0.0, 0.0], [f.width, f.height]]
        }
    }

    /// The fragment options of `[fracture]` for a mesh of `cell_size` (m) cells.
    pub fn fragment_options(&self, cell_size: f64) -> crate::post::fragments::FragmentOptions {
        // AT1's crack band is compact, |x| ≤ 2ℓ₀ = 4ℓ either side, twice the 4ℓ across that
        // the defaults assume for AT2's exp(−|x|/(2ℓ)) (docs/model.md, AT1): islands inside it are
        // measured against a band of 2ℓ's.
        let band_length = match self.material.model {
            FractureModel::At2 => self.material.length_scale,
            FractureModel::At1 => 2.0 * self.material.length_scale,
        };
        let mut o = crate::post::fragments::FragmentOptions::for_mesh(cell_size, band_length);
        o.phase_threshold = self.fracture.phase_threshold;
        // Crack interfaces follow mesh edges: a staircase on a slanted crack. Simplifying
        // within one cell of the crack region measures them as lines (shared chains are
        // simplified once, so the pieces still tile the floe).
        o.simplify_tolerance = Some(self.fine_cell_size());
        if let Some(a) = self.fracture.min_fragment_area {
            o.min_fragment_area = a;
        }
        o
    }

    /// The cell size near thin ice and loads: `mesh.fine_cell_size`, by default d_m/2 (four
    /// cells across a thin-ice band's full-depth core), for the structured mesh its cells.
    pub fn fine_cell_size(&self) -> f64 {
        match self.mesh.kind {
            MeshKind::Structured => (self.floe.width / self.mesh.nx.max(1) as f64)
                .max(self.floe.height / self.mesh.ny.max(1) as f64),
            _ => self
                .mesh
                .fine_cell_size
                .unwrap_or(0.5 * self.thickness.mollifier_width)
                .max(f64::MIN_POSITIVE),
        }
    }

    /// The floe's polygon: the outline and holes of a `polygon` floe, or the rectangle's
    /// four corners (edges bottom, right, top, left).
    pub fn floe_polygon(&self) -> Result<crate::geometry::Polygon, ConfigError> {
        let f = &self.floe;
        match f.shape {
            FloeShape::Rectangle => crate::geometry::Polygon::new(
                vec![
                    [0.0, 0.0],
                    [f.width, 0.0],
                    [f.width, f.height],
                    [0.0, f.height],
                ],
                Vec::new(),
            )
            .map_err(|e| ConfigError::key("floe.width", e.to_string())),
            FloeShape::Polygon => crate::geometry::Polygon::new(f.outline.clone(), f.holes.clone())
                .map_err(|e| {
                    use crate::geometry::{GeometryError as G, Ring};
                    let hole = match &e {
                        G::NonFinite { ring, .. }
                        | G::TooFewPoints { ring, .. }
                        | G::ZeroLengthEdge { ring, .. }
                        | G::ZeroArea { ring }
                        | G::SelfIntersection { ring, .. } => match ring {
                            Ring::Hole(h) => Some(*h),
                            Ring::Outline => None,
                        },
                        G::HoleCrossesOutline { hole, .. } | G::HoleOutside { hole, .. } => {
                            Some(*hole)
                        }
                        G::HolesCross { holes, .. } => Some(holes[1]),
                        G::HoleInHole { inner, .. } => Some(*inner),
                        G::GeoJson(_) => None,
                    };
                    let key = match hole {
                        Some(h) => format!("floe.holes[{h}]"),
                        None => "floe.outline".to_string(),
                    };
                    ConfigError::key(&key, e.to_string())
                }),
        }
    }

    /// The names of the floe's boundary patches that the configuration alone determines
    /// (`None` for a Gmsh mesh, whose names are in its file).
    pub fn patch_names(&self) -> Option<Vec<String>> {
        let f = &self.floe;
        match (self.mesh.kind, f.shape) {
            (MeshKind::Gmsh, _) => None,
            (_, FloeShape::Rectangle) => Some(
                [
                    "left", "right", "bottom", "top", "edge-0", "edge-1", "edge-2", "edge-3",
                ]
                .iter()
                .map(|s| s.to_string())
                .filter(|n| self.mesh.kind == MeshKind::Delaunay || !n.starts_with("edge-"))
                .collect(),
            ),
            (_, FloeShape::Polygon) => {
                let mut names: Vec<String> =
                    (0..f.outline.len()).map(|k| format!("edge-{k}")).collect();
                for (h, ring) in f.holes.iter().enumerate() {
                    names.extend((0..ring.len()).map(|k| format!("hole-{h}-edge-{k}")));
                }
                names.extend(f.patches.iter().map(|p| p.name.clone()));
                Some(names)
            }
        }
    }

    /// The configuration as TOML text (every key explicit after [`Config::resolve`]).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
    }
}

/// Writes the resolved configuration to `path` (atomically), with a header saying how to
/// reproduce the run.
pub fn write_config(path: &Path, config: &Config) -> Result<(), crate::io::output::OutputError> {
    let text = format!(
        "# The fully resolved configuration of a floecrack {} run.\n# `floecrack run {}` reproduces it exactly.\n\n{}",
        env!("CARGO_PKG_VERSION"),
        path.file_name()
            .map(|f| f.to_string_lossy())
            .unwrap_or_default(),
        config.to_toml()
    );
    crate::io::output::write_atomic(path, text.as_bytes())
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
    fn the_accelerated_breaking_step_needs_early_stopping() {
        let c = from_text("", &["loading.breaking=accelerated"]).unwrap();
        assert_eq!(c.loading.breaking, Breaking::Accelerated);
        assert_eq!(
            from_text("", &[]).unwrap().loading.breaking,
            Breaking::Plain
        );
        let e = from_text(
            "[loading]\nbreaking = \"accelerated\"\n[solver]\nearly_stop = false\n",
            &[],
        )
        .unwrap_err();
        assert_eq!(e.key.as_deref(), Some("loading.breaking"));
        assert!(e.to_string().contains("early_stop"), "{e}");
        let e = from_text("", &["loading.breaking=fast"]).unwrap_err();
        assert!(e.to_string().contains("loading.breaking"), "{e}");
        // Displacement loading has no breaking step: the key is ignored there.
        assert!(
            from_text(
                "",
                &[
                    "loading.kind=tension",
                    "loading.breaking=accelerated",
                    "solver.early_stop=false"
                ]
            )
            .is_ok()
        );
    }

    #[test]
    fn multigrid_needs_the_structured_mesh_with_even_counts() {
        let c = from_text("", &["solver.elasticity_solver=multigrid"]).unwrap();
        assert_eq!(c.solver.elasticity_solver, ElasticitySolver::Multigrid);
        assert_eq!(
            from_text("", &[]).unwrap().solver.elasticity_solver,
            ElasticitySolver::Reuse
        );
        let e = from_text("", &["solver.elasticity_solver=multigrid", "mesh.nx=41"]).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("solver.elasticity_solver"));
        assert!(e.to_string().contains("even"), "{e}");
        let e = from_text(
            "[solver]\nelasticity_solver = \"multigrid\"\n[mesh]\nkind = \"delaunay\"\n",
            &[],
        )
        .unwrap_err();
        assert_eq!(e.key.as_deref(), Some("solver.elasticity_solver"));
        assert!(e.to_string().contains("structured"), "{e}");
        assert_eq!(e.location.as_deref(), Some("test.toml line 2"));
        let multigrid = "solver.elasticity_solver=multigrid";
        let e = from_text("", &[multigrid, "material.split=spectral"]).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("solver.elasticity_solver"));
        assert!(e.to_string().contains("Newton"), "{e}");
        assert!(
            from_text(
                "",
                &[
                    multigrid,
                    "material.split=spectral",
                    "material.split_mode=hybrid"
                ]
            )
            .is_ok()
        );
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
