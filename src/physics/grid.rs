//! Gridded thickness, as it comes from imagery or a sea-ice model: values h (m) at the nodes
//! of a regular grid, interpolated bilinearly. Read from a CSV of `x, y, h` rows covering a
//! regular grid (any order, a header line allowed) or from an ESRI ASCII raster (`ncols`,
//! `nrows`, `xllcorner`/`xllcenter`, `yllcorner`/`yllcenter`, `cellsize`, optional
//! `NODATA_value`, then rows from north to south; a cell's value sits at its centre). A
//! point whose interpolation needs a NODATA value or lies outside the grid has no thickness.

/// A regular grid of thickness values.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// The first node (smallest x and y), m.
    pub origin: [f64; 2],
    /// The spacing in x and y, m.
    pub spacing: [f64; 2],
    /// Nodes in x and y.
    pub size: [usize; 2],
    /// Values (m) row by row from the smallest y, `None` for NODATA.
    pub values: Vec<Option<f64>>,
}

/// Why a grid file was refused: the line (1-based, 0 for the whole file) and what.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", if *line > 0 { format!("line {line}: ") } else { String::new() })]
pub struct GridError {
    pub line: usize,
    pub message: String,
}

fn fail(line: usize, message: impl Into<String>) -> GridError {
    GridError {
        line,
        message: message.into(),
    }
}

impl Grid {
    /// The thickness at `x`, m, by bilinear interpolation; `None` outside the grid or next to
    /// a NODATA value.
    pub fn at(&self, x: [f64; 2]) -> Option<f64> {
        let mut cell = [0usize; 2];
        let mut frac = [0.0; 2];
        for c in 0..2 {
            let n = self.size[c];
            let t = (x[c] - self.origin[c]) / self.spacing[c];
            let last = (n - 1) as f64;
            // Points on the last line of nodes, up to round-off, belong to the last cell.
            let t = if t > last && t < last + 1e-9 { last } else { t };
            if !(t >= -1e-9 && t <= last) {
                return None;
            }
            let t = t.max(0.0);
            let i = (t.floor() as usize).min(n.saturating_sub(2));
            cell[c] = i;
            frac[c] = if n > 1 { t - i as f64 } else { 0.0 };
        }
        let value = |i: usize, j: usize| -> Option<f64> {
            let i = i.min(self.size[0] - 1);
            let j = j.min(self.size[1] - 1);
            self.values[j * self.size[0] + i]
        };
        let [i, j] = cell;
        let [fx, fy] = frac;
        // A corner of zero weight may be NODATA (a point on a node or an edge of the grid).
        let mut total = 0.0;
        for (di, dj, w) in [
            (0, 0, (1.0 - fx) * (1.0 - fy)),
            (1, 0, fx * (1.0 - fy)),
            (0, 1, (1.0 - fx) * fy),
            (1, 1, fx * fy),
        ] {
            if w > 0.0 {
                total += w * value(i + di, j + dj)?;
            }
        }
        Some(total)
    }

    /// Reads a grid file: an ESRI ASCII raster when its first word is `ncols`, else a CSV.
    pub fn parse(text: &str) -> Result<Grid, GridError> {
        let first = text
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty() && !l.starts_with('#'))
            .unwrap_or("");
        if first.to_ascii_lowercase().starts_with("ncols") {
            Grid::from_esri_ascii(text)
        } else {
            Grid::from_csv(text)
        }
    }

    /// Reads `x, y, h` rows on a regular grid.
    pub fn from_csv(text: &str) -> Result<Grid, GridError> {
        let mut rows: Vec<(usize, [f64; 3])> = Vec::new();
        let mut first = true;
        for (i, line) in text.lines().enumerate() {
            let t = line.trim();
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = t.split(',').map(str::trim).collect();
            let numbers: Vec<Option<f64>> = fields.iter().map(|f| f.parse().ok()).collect();
            if first && numbers.iter().any(Option::is_none) {
                first = false;
                continue;
            }
            first = false;
            if fields.len() != 3 {
                return Err(fail(
                    i + 1,
                    format!("{} columns, expected 3 (x, y, h)", fields.len()),
                ));
            }
            let mut v = [0.0; 3];
            for (c, n) in numbers.iter().enumerate() {
                match n {
                    Some(x) if x.is_finite() => v[c] = *x,
                    _ => {
                        return Err(fail(
                            i + 1,
                            format!("column {} (`{}`) is not a finite number", c + 1, fields[c]),
                        ));
                    }
                }
            }
            if v[2] <= 0.0 {
                return Err(fail(
                    i + 1,
                    format!("the thickness h = {} must be positive", v[2]),
                ));
            }
            rows.push((i + 1, v));
        }
        if rows.is_empty() {
            return Err(fail(0, "has no rows"));
        }
        let axis = |c: usize| -> Vec<f64> {
            let mut v: Vec<f64> = rows.iter().map(|r| r.1[c]).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        };
        let (xs, ys) = (axis(0), axis(1));
        if xs.len() < 2 || ys.len() < 2 {
            return Err(fail(
                0,
                "needs at least two distinct x and two distinct y values",
            ));
        }
        let spacing_of = |v: &[f64], name: &str| -> Result<f64, GridError> {
            let h = (v[v.len() - 1] - v[0]) / (v.len() - 1) as f64;
            for w in v.windows(2) {
                if ((w[1] - w[0]) - h).abs() > 1e-6 * h {
                    return Err(fail(
                        0,
                        format!(
                            "the {name} values are not evenly spaced: {} then {} (a gap of {}, expected {h})",
                            w[0],
                            w[1],
                            w[1] - w[0]
                        ),
                    ));
                }
            }
            Ok(h)
        };
        let spacing = [spacing_of(&xs, "x")?, spacing_of(&ys, "y")?];
        let size = [xs.len(), ys.len()];
        let mut values = vec![None; size[0] * size[1]];
        for (line, v) in &rows {
            let i = ((v[0] - xs[0]) / spacing[0]).round() as usize;
            let j = ((v[1] - ys[0]) / spacing[1]).round() as usize;
            let slot = &mut values[j * size[0] + i];
            if slot.is_some() {
                return Err(fail(
                    *line,
                    format!("the point ({}, {}) is given twice", v[0], v[1]),
                ));
            }
            *slot = Some(v[2]);
        }
        if let Some(k) = values.iter().position(Option::is_none) {
            let (i, j) = (k % size[0], k / size[0]);
            return Err(fail(
                0,
                format!(
                    "the grid point ({}, {}) is missing (a {} × {} grid needs every point)",
                    xs[i], ys[j], size[0], size[1]
                ),
            ));
        }
        Ok(Grid {
            origin: [xs[0], ys[0]],
            spacing,
            size,
            values,
        })
    }

    /// Reads an ESRI ASCII raster.
    pub fn from_esri_ascii(text: &str) -> Result<Grid, GridError> {
        let mut header: Vec<(String, f64, usize)> = Vec::new();
        let mut data: Vec<(usize, &str)> = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let t = line.trim();
            if t.is_empty() {
                continue;
            }
            let mut words = t.split_whitespace();
            let first = words.next().unwrap_or("");
            if data.is_empty()
                && first
                    .chars()
                    .next()
                    .is_some_and(|c| c.is_ascii_alphabetic())
            {
                let value = words
                    .next()
                    .and_then(|w| w.parse::<f64>().ok())
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| fail(i + 1, format!("`{first}` needs a number")))?;
                header.push((first.to_ascii_lowercase(), value, i + 1));
            } else {
                data.push((i + 1, t));
            }
        }
        let get = |name: &str| header.iter().find(|h| h.0 == name).map(|h| (h.1, h.2));
        let need =
            |name: &str| get(name).ok_or_else(|| fail(0, format!("the header has no `{name}`")));
        let (ncols, l1) = need("ncols")?;
        let (nrows, l2) = need("nrows")?;
        let (cell, l3) = need("cellsize")?;
        for (v, l, n) in [(ncols, l1, "ncols"), (nrows, l2, "nrows")] {
            if !(v >= 1.0 && v.fract() == 0.0 && v <= 1e8) {
                return Err(fail(
                    l,
                    format!("`{n}` must be a whole number ≥ 1, got {v}"),
                ));
            }
        }
        if cell <= 0.0 {
            return Err(fail(l3, format!("`cellsize` must be positive, got {cell}")));
        }
        let (ncols, nrows) = (ncols as usize, nrows as usize);
        let corner = |axis: &str| -> Result<f64, GridError> {
            match (
                get(&format!("{axis}llcenter")),
                get(&format!("{axis}llcorner")),
            ) {
                (Some((c, _)), _) => Ok(c),
                (None, Some((c, _))) => Ok(c + 0.5 * cell),
                _ => Err(fail(
                    0,
                    format!("the header has neither `{axis}llcorner` nor `{axis}llcenter`"),
                )),
            }
        };
        let origin = [corner("x")?, corner("y")?];
        let nodata = get("nodata_value").map(|h| h.0);
        if data.len() != nrows {
            return Err(fail(
                0,
                format!("{} data rows, the header says nrows = {nrows}", data.len()),
            ));
        }
        let mut values = vec![None; ncols * nrows];
        for (r, (line, row)) in data.iter().enumerate() {
            let words: Vec<&str> = row.split_whitespace().collect();
            if words.len() != ncols {
                return Err(fail(
                    *line,
                    format!("{} values, the header says ncols = {ncols}", words.len()),
                ));
            }
            // Rows run from north to south: row r is grid row nrows − 1 − r.
            let j = nrows - 1 - r;
            for (i, w) in words.iter().enumerate() {
                let v: f64 = w
                    .parse()
                    .ok()
                    .filter(|v: &f64| v.is_finite())
                    .ok_or_else(|| {
                        fail(
                            *line,
                            format!("value {} (`{w}`) is not a finite number", i + 1),
                        )
                    })?;
                if nodata == Some(v) {
                    continue;
                }
                if v <= 0.0 {
                    return Err(fail(
                        *line,
                        format!("value {}: the thickness {v} must be positive", i + 1),
                    ));
                }
                values[j * ncols + i] = Some(v);
            }
        }
        Ok(Grid {
            origin,
            spacing: [cell, cell],
            size: [ncols, nrows],
            values,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_interpolation_is_exact_for_bilinear_fields() {
        // h = 1 + 0.01x + 0.02y + 1e-4xy on a 3 × 4 grid of 10 m spacing.
        let h = |x: f64, y: f64| 1.0 + 0.01 * x + 0.02 * y + 1e-4 * x * y;
        let mut text = String::from("x,y,h\n");
        for j in 0..4 {
            for i in 0..3 {
                let (x, y) = (10.0 * i as f64, 10.0 * j as f64);
                text.push_str(&format!("{x},{y},{}\n", h(x, y)));
            }
        }
        let g = Grid::from_csv(&text).expect("a regular grid");
        for p in [[0.0, 0.0], [3.7, 21.2], [20.0, 30.0], [15.0, 5.0]] {
            let v = g.at(p).expect("inside");
            assert!((v - h(p[0], p[1])).abs() < 1e-12, "{p:?}");
        }
        assert_eq!(g.at([20.1, 5.0]), None);
        assert_eq!(g.at([-0.1, 5.0]), None);
    }

    #[test]
    fn esri_rasters_put_values_at_cell_centres_north_first() {
        let text = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\nNODATA_value -9999\n0.5 0.6\n0.7 -9999\n";
        let g = Grid::from_esri_ascii(text).expect("a raster");
        assert_eq!(g.origin, [5.0, 5.0]);
        // The last row is the south: (5, 5) has 0.7.
        assert_eq!(g.at([5.0, 5.0]), Some(0.7));
        assert_eq!(g.at([5.0, 15.0]), Some(0.5));
        // Next to the NODATA cell (15, 5) there is no thickness.
        assert_eq!(g.at([10.0, 10.0]), None);
    }

    #[test]
    fn bad_grids_are_refused_naming_the_line() {
        let e = Grid::from_csv("0,0,1\n10,0,1\n0,10,x\n10,10,1\n").expect_err("bad number");
        assert_eq!(e.line, 3);
        let e = Grid::from_csv("0,0,1\n10,0,1\n0,10,1\n").expect_err("missing point");
        assert!(e.message.contains("missing"), "{e}");
        let e = Grid::from_csv("0,0,1\n10,0,1\n25,0,1\n0,10,1\n10,10,1\n25,10,1\n")
            .expect_err("uneven");
        assert!(e.message.contains("evenly"), "{e}");
        let e = Grid::from_esri_ascii(
            "ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n",
        )
        .expect_err("too many values");
        assert_eq!(e.line, 6);
    }
}
