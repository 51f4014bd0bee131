//! The input files a configuration names (a GeoJSON floe, a contacts CSV, a thickness grid
//! or nodal values), read once when it is loaded ([`Config::resolve_files`]) so that the
//! resolved configuration stands alone.

use super::*;

impl Config {
    /// Reads the input files a configuration names, relative to `base` (the configuration
    /// file's folder; the working folder for `--set`), into the configuration itself: a
    /// GeoJSON floe into `floe.outline` and `floe.holes`, a contacts CSV into `force` loads
    /// (each with its file and line), so that the resolved configuration stands alone. Paths
    /// kept (the mesh file) are made absolute. Default force widths are filled in.
    pub fn resolve_files(&mut self, base: &Path) -> Result<(), ConfigError> {
        let absolute = |name: &str| -> String {
            let p = Path::new(name);
            let joined = if p.is_absolute() {
                p.to_path_buf()
            } else {
                base.join(p)
            };
            std::path::absolute(&joined)
                .unwrap_or(joined)
                .display()
                .to_string()
        };
        if let Some(file) = self.floe.file.clone() {
            let path = absolute(&file);
            let text = crate::io::input::read_text(
                std::path::Path::new(&path),
                crate::io::input::DATA_LIMIT,
            )
            .map_err(|e| ConfigError::key("floe.file", format!("cannot read `{path}`: {e}")))?;
            let value: serde_json::Value = serde_json::from_str(&text)
                .map_err(|e| ConfigError::key("floe.file", format!("`{path}` is not JSON: {e}")))?;
            let polygon = crate::geometry::Polygon::from_geojson(&value)
                .map_err(|e| ConfigError::key("floe.file", format!("`{path}`: {e}")))?;
            self.floe.shape = FloeShape::Polygon;
            self.floe.outline = user_ring(&polygon, crate::geometry::Ring::Outline);
            self.floe.holes = (0..polygon.holes().len())
                .map(|h| user_ring(&polygon, crate::geometry::Ring::Hole(h)))
                .collect();
            self.floe.file = Some(path);
        }
        if let Some(file) = self.mesh.file.clone() {
            self.mesh.file = Some(absolute(&file));
        }
        if let Some(file) = self.thickness.file.clone() {
            let path = absolute(&file);
            if self.thickness.kind == ThicknessKind::Nodal {
                read_nodal(&path)?;
            } else {
                read_grid(&path)?;
            }
            self.thickness.file = Some(path);
        }
        let default_width = 2.0 * self.fine_cell_size();
        let mut loads = Vec::with_capacity(self.loads.len());
        for (k, load) in std::mem::take(&mut self.loads).into_iter().enumerate() {
            if load.kind != LoadKind::Contacts {
                let mut load = load;
                if load.kind == LoadKind::Force && load.width.is_none() {
                    load.width = Some(default_width);
                }
                loads.push(load);
                continue;
            }
            let key = format!("loads[{k}].file");
            let Some(file) = &load.file else {
                return Err(ConfigError::key(&key, "a `contacts` load needs `file`"));
            };
            let path = absolute(file);
            let text = crate::io::input::read_text(
                std::path::Path::new(&path),
                crate::io::input::DATA_LIMIT,
            )
            .map_err(|e| ConfigError::key(&key, format!("cannot read `{path}`: {e}")))?;
            let width = load.width.unwrap_or(default_width);
            for contact in parse_contacts(&path, &text).map_err(|m| ConfigError {
                key: Some(key.clone()),
                location: Some(path.clone()),
                message: m,
            })? {
                loads.push(LoadConfig {
                    kind: LoadKind::Force,
                    at: Some(contact.0),
                    force: Some(contact.1),
                    width: Some(width),
                    contact: Some(contact.2),
                    ..LoadConfig::empty(LoadKind::Force)
                });
            }
        }
        self.loads = loads;
        Ok(())
    }
}

/// Reads a thickness grid file, with errors naming `thickness.file`, the file and the line.
pub fn read_grid(path: &str) -> Result<crate::physics::grid::Grid, ConfigError> {
    let text =
        crate::io::input::read_text(std::path::Path::new(path), crate::io::input::DATA_LIMIT)
            .map_err(|e| {
                ConfigError::key("thickness.file", format!("cannot read `{path}`: {e}"))
            })?;
    crate::physics::grid::Grid::parse(&text).map_err(|e| ConfigError {
        key: Some("thickness.file".to_string()),
        location: Some(path.to_string()),
        message: e.to_string(),
    })
}

/// Reads a file of nodal thickness values (`thickness.kind = "nodal"`), with errors naming
/// `thickness.file`, the file and the line; each value with its line.
pub fn read_nodal(path: &str) -> Result<Vec<(usize, f64)>, ConfigError> {
    let text =
        crate::io::input::read_text(std::path::Path::new(path), crate::io::input::DATA_LIMIT)
            .map_err(|e| {
                ConfigError::key("thickness.file", format!("cannot read `{path}`: {e}"))
            })?;
    crate::physics::thickness::parse_nodal_values(&text).map_err(|e| ConfigError {
        key: Some("thickness.file".to_string()),
        location: Some(format!("{path} line {}", e.line)),
        message: e.message,
    })
}

/// A contact read from a CSV file: the point (m), the force (N) and its record.
pub type Contact = ([f64; 2], [f64; 2], ContactRecord);

/// The rows of a contacts CSV file: `other_id, Fx, Fy, px, py, torque, overlap` (N, m),
/// comma-separated; blank lines and lines starting with `#` are skipped, and a first line
/// that is not numbers is a header.
pub fn parse_contacts(name: &str, text: &str) -> Result<Vec<Contact>, String> {
    const COLUMNS: [&str; 7] = ["other_id", "Fx", "Fy", "px", "py", "torque", "overlap"];
    let mut rows = Vec::new();
    let mut first = true;
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = trimmed.split(',').map(str::trim).collect();
        let numbers: Vec<Option<f64>> = fields.iter().map(|f| f.parse::<f64>().ok()).collect();
        if first && numbers.iter().any(Option::is_none) {
            first = false;
            continue;
        }
        first = false;
        if fields.len() != COLUMNS.len() {
            return Err(format!(
                "line {line_no}: {} columns, expected 7 ({})",
                fields.len(),
                COLUMNS.join(", ")
            ));
        }
        let mut v = [0.0; 7];
        for (c, (field, number)) in fields.iter().zip(&numbers).enumerate() {
            match number {
                Some(x) if x.is_finite() => v[c] = *x,
                _ => {
                    return Err(format!(
                        "line {line_no}, column {} ({}): `{field}` is not a finite number",
                        c + 1,
                        COLUMNS[c]
                    ));
                }
            }
        }
        rows.push((
            [v[3], v[4]],
            [v[1], v[2]],
            ContactRecord {
                file: name.to_string(),
                line: line_no,
                other_id: v[0],
                torque: v[5],
                overlap: v[6],
            },
        ));
    }
    if rows.is_empty() {
        return Err("has no contact rows".to_string());
    }
    Ok(rows)
}

/// A ring of `polygon` in the order its caller gave it (the polygon stores the outline
/// counter-clockwise and the holes clockwise, keeping vertex 0 first).
pub(crate) fn user_ring(
    polygon: &crate::geometry::Polygon,
    ring: crate::geometry::Ring,
) -> Vec<[f64; 2]> {
    let mut r = polygon.ring(ring).to_vec();
    if polygon.was_reversed(ring) {
        r[1..].reverse();
    }
    r
}
