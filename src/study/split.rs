//! `floecrack split`: the discrete-element model's question — does this floe break under
//! these contact forces, and into which pieces? — built in code from a polygon and a table of
//! contacts ([`SplitFloe`], [`Contact`]), with the split's own settings as a preset
//! configuration ([`split_preset`]) over which the user's file and `--set`s go
//! ([`split_config`]). The command line and the Python bindings both call [`split_config`];
//! neither writes a temporary file.

use crate::geometry::Polygon;
use crate::io::config::{
    Config, ConfigError, ConfigSource, Contact, ContactRecord, FloeShape, FractureTest, LoadConfig,
    LoadKind, LoadingKind, MeshKind, Supplied, Support, parse_contacts,
};
use crate::physics::material::{Split, SplitMode};
use std::path::Path;

/// The floe of a split: its outline (m), the GeoJSON feature's `id` (each piece's `parent`)
/// and its `thickness` property (m), if any.
#[derive(Debug, Clone, PartialEq)]
pub struct SplitFloe {
    pub polygon: Polygon,
    pub id: Option<serde_json::Value>,
    pub thickness: Option<f64>,
}

/// How a split runs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SplitOptions {
    /// The width of boundary each contact force is spread over, m (`None`: two fine cells).
    pub width: Option<f64>,
    /// Raise the load factor past 1 until the floe breaks (the critical load factor).
    pub ramp: bool,
}

impl SplitFloe {
    /// The floe of a GeoJSON Polygon, Feature or FeatureCollection with one polygon;
    /// `name` (the file's) is named in errors.
    pub fn from_geojson(value: &serde_json::Value, name: &str) -> Result<SplitFloe, ConfigError> {
        let (polygon, info) = Polygon::from_geojson_feature(value)
            .map_err(|e| ConfigError::general(format!("the floe `{name}`: {e}")))?;
        let thickness = match info.properties.get("thickness") {
            None => None,
            Some(h) => Some(h.as_f64().filter(|h| h.is_finite() && *h > 0.0).ok_or_else(
                || {
                    ConfigError::general(format!(
                        "the floe `{name}`: its `thickness` property must be a positive number, got {h}"
                    ))
                },
            )?),
        };
        Ok(SplitFloe {
            polygon,
            id: info.id,
            thickness,
        })
    }

    /// The floe of the GeoJSON file at `path`.
    pub fn read(path: &Path) -> Result<SplitFloe, ConfigError> {
        let name = path.display().to_string();
        let text = crate::io::input::read_text(path, crate::io::input::DATA_LIMIT)
            .map_err(|e| ConfigError::general(format!("cannot read the floe `{name}`: {e}")))?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| ConfigError::general(format!("the floe `{name}` is not JSON: {e}")))?;
        SplitFloe::from_geojson(&value, &name)
    }
}

/// The contacts of the DEM's CSV file at `path` (rows `other_id, Fx, Fy, px, py, torque,
/// overlap`); each records the file (its absolute path) and line.
pub fn read_contacts(path: &Path) -> Result<Vec<Contact>, ConfigError> {
    let name = std::path::absolute(path)
        .unwrap_or_else(|_| path.to_path_buf())
        .display()
        .to_string();
    let text = crate::io::input::read_text(path, crate::io::input::DATA_LIMIT)
        .map_err(|e| ConfigError::general(format!("cannot read the contacts `{name}`: {e}")))?;
    parse_contacts(&name, &text).map_err(|m| ConfigError {
        key: None,
        location: Some(name.clone()),
        message: m,
    })
}

/// The contacts of rows `other_id, Fx, Fy, px, py, torque, overlap` given in memory (the
/// Python bindings' (n, 7) array); `name` stands for the file in each contact's record,
/// row k (0-based) for its line k + 1. Every number must be finite.
pub fn contacts_from_rows(name: &str, rows: &[[f64; 7]]) -> Result<Vec<Contact>, ConfigError> {
    if rows.is_empty() {
        return Err(ConfigError::general(format!("{name}: has no contact rows")));
    }
    rows.iter()
        .enumerate()
        .map(|(k, r)| {
            if let Some(c) = r.iter().position(|v| !v.is_finite()) {
                return Err(ConfigError::general(format!(
                    "{name}: row {k}, column {c}: {} is not a finite number",
                    r[c]
                )));
            }
            Ok((
                [r[3], r[4]],
                [r[1], r[2]],
                ContactRecord {
                    file: name.to_string(),
                    line: k + 1,
                    other_id: r[0],
                    torque: r[5],
                    overlap: r[6],
                },
            ))
        })
        .collect()
}

/// The split's own settings as a configuration: the floe as a polygon meshed by Delaunay,
/// free, loaded by the contact forces (each spread over `options.width` of boundary), the
/// load factor raised from 0.1 in steps of 0.1 to 1 (or, with `options.ramp`, searched up
/// to 100 by `loading.search = "geometric"`: doubled from 0.1 while it holds, then bisected
/// to `loading.bracket_tolerance`), broken when it makes two fragments, its crack settled; the feature's
/// thickness as `thickness.value`; the full spectral split (`material.split = "spectral"`,
/// `split_mode = "full"`), under which a pressed floe splits across its loading direction
/// as the Brazilian test does, where the paper's model (`material.split = "none"`) crushes
/// it at the contacts (docs/model.md, The split's model).
pub fn split_preset(floe: &SplitFloe, contacts: &[Contact], options: &SplitOptions) -> Config {
    let mut config = Config::default();
    config.floe.shape = FloeShape::Polygon;
    config.floe.outline =
        crate::io::config::user_ring(&floe.polygon, crate::geometry::Ring::Outline);
    config.floe.holes = (0..floe.polygon.holes().len())
        .map(|h| crate::io::config::user_ring(&floe.polygon, crate::geometry::Ring::Hole(h)))
        .collect();
    config.mesh.kind = MeshKind::Delaunay;
    config.boundary.support = Support::Free;
    config.loads = contacts
        .iter()
        .map(|(at, force, record)| LoadConfig {
            at: Some(*at),
            force: Some(*force),
            width: options.width,
            contact: Some(record.clone()),
            ..LoadConfig::empty(LoadKind::Force)
        })
        .collect();
    config.loading.kind = LoadingKind::TractionRamp;
    config.loading.start = 0.1;
    config.loading.step = 0.1;
    config.loading.max = if options.ramp { 100.0 } else { 1.0 };
    if options.ramp {
        // The critical factor to 1 % in a few probes, not a ramp of a thousand steps.
        config.loading.search = crate::io::config::Search::Geometric;
    }
    config.fracture.test = FractureTest::Fragments;
    config.fracture.settle = true;
    config.material.split = Split::Spectral;
    config.material.split_mode = SplitMode::Full;
    if let Some(h) = floe.thickness {
        config.thickness.value = h;
    }
    config
}

/// The configuration of a split: [`split_preset`], then the user's file and `--set`s of
/// `user` over it, resolved and validated.
pub fn split_config(
    floe: &SplitFloe,
    contacts: &[Contact],
    options: &SplitOptions,
    user: &ConfigSource,
) -> Result<Config, ConfigError> {
    // The contacts are the split's loads: a user's `[[loads]]` would silently replace them.
    let file_loads = user.file.as_ref().is_some_and(|(_, text)| {
        text.parse::<toml::Table>()
            .is_ok_and(|t| t.contains_key("loads"))
    });
    let set_loads = user.overrides.iter().find(|o| {
        o.split('=')
            .next()
            .is_some_and(|k| k.trim().starts_with("loads"))
    });
    if file_loads || set_loads.is_some() {
        let mut error = ConfigError::key(
            "loads",
            "a split's loads are its contacts (--contacts); give no [[loads]]",
        );
        error.location = match (set_loads, &user.file) {
            (Some(o), _) => Some(format!("--set {o}")),
            (None, Some((name, _))) => Some(name.clone()),
            (None, None) => None,
        };
        return Err(error);
    }
    let preset = split_preset(floe, contacts, options);
    Config::from_source_over(Some(&preset), user, Supplied::default())
}
