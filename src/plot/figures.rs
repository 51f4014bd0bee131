//! PNG pictures of floe runs: the thickness field (`thickness.png`), the final phase field
//! with displacement arrows (`phase.png`), the traction ramp (`ramp.png`) and the gallery of
//! several random floes (`gallery.png`, the layout of the paper's figures 3 and 4).
//!
//! The P1 fields are rasterised here, pixel by pixel, by barycentric interpolation on the
//! triangles of any [`Mesh`]; plotters draws the axes, the colour bars and the text with the
//! bundled font of [`crate::plot`]. Every picture is encoded in memory and written
//! atomically, so a reader never sees half an image.

use crate::io::output::{OutputError, write_atomic};
use crate::mesh::Mesh;
use crate::physics::thickness::ThicknessField;
use crate::plot::{self, Area, FONT_FAMILY, Padding, diverging, padded_range, sequential};
use crate::post::fragments::Fragments;
use crate::protocols::RunReport;
use crate::solver::Staggered;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// A failure to draw or write a picture.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// plotters could not draw, or the image could not be encoded.
    #[error("cannot draw {path}: {message}")]
    Draw { path: PathBuf, message: String },
    /// The finished image could not be written.
    #[error(transparent)]
    Write(#[from] OutputError),
}

/// For every pixel of a picture of a rectangle of the plane, the triangle of a mesh that
/// covers the pixel's centre and the centre's barycentric coordinates in it.
///
/// Sampling a P1 field through these coordinates reproduces it exactly at the pixel centres
/// (P1 is linear on each triangle). Pixels whose centre no triangle covers stay empty, so a
/// floe of any shape is drawn with its outline.
#[derive(Debug, Clone)]
pub struct Raster {
    width_px: usize,
    height_px: usize,
    origin: [f64; 2],
    size: [f64; 2],
    cover: Vec<Option<(usize, [f64; 3])>>,
}

impl Raster {
    /// The raster of the rectangle with lower-left corner `origin` and side lengths `size`
    /// (m), `width_px` × `height_px` pixels, row 0 at the top (image order).
    pub fn new(
        mesh: &Mesh,
        origin: [f64; 2],
        size: [f64; 2],
        width_px: usize,
        height_px: usize,
    ) -> Raster {
        let mut raster = Raster {
            width_px,
            height_px,
            origin,
            size,
            cover: vec![None; width_px * height_px],
        };
        if width_px == 0 || height_px == 0 {
            return raster;
        }
        let dx = size[0] / width_px as f64;
        let dy = size[1] / height_px as f64;
        // Pixel column i has its centre at x = origin + (i + ½)dx, so the columns whose
        // centres can lie in [lo, hi] are ceil(lo/dx − ½) ..= floor(hi/dx − ½).
        let span = |lo: f64, hi: f64, o: f64, d: f64, n: usize| {
            let first = ((lo - o) / d - 0.5).ceil().max(0.0) as usize;
            let last = ((hi - o) / d - 0.5).floor();
            if last < 0.0 {
                return first..first;
            }
            first..(last as usize + 1).min(n)
        };
        for (t, tri) in mesh.triangles().iter().enumerate() {
            let p = tri.map(|n| mesh.nodes()[n]);
            let (xmin, xmax) = (
                p[0][0].min(p[1][0]).min(p[2][0]),
                p[0][0].max(p[1][0]).max(p[2][0]),
            );
            let (ymin, ymax) = (
                p[0][1].min(p[1][1]).min(p[2][1]),
                p[0][1].max(p[1][1]).max(p[2][1]),
            );
            // Rows count from the top: y = origin + size − (j + ½)dy.
            let top = origin[1] + size[1];
            let rows = span(top - ymax, top - ymin, 0.0, dy, height_px);
            for i in span(xmin, xmax, origin[0], dx, width_px) {
                for j in rows.clone() {
                    let cell = &mut raster.cover[j * width_px + i];
                    if cell.is_some() {
                        continue;
                    }
                    let x = [
                        origin[0] + (i as f64 + 0.5) * dx,
                        top - (j as f64 + 0.5) * dy,
                    ];
                    let b = barycentric(p, x);
                    // Centres on a shared edge belong to whichever triangle comes first;
                    // the tolerance only keeps them from falling through both.
                    if b.iter().all(|&c| c >= -1e-12) {
                        *cell = Some((t, b));
                    }
                }
            }
        }
        raster
    }

    /// The raster of a mesh's bounding box.
    pub fn of_mesh(mesh: &Mesh, width_px: usize, height_px: usize) -> Raster {
        let (origin, size) = bounding_box(mesh);
        Raster::new(mesh, origin, size, width_px, height_px)
    }

    /// Width and height in pixels.
    pub fn dimensions(&self) -> (usize, usize) {
        (self.width_px, self.height_px)
    }

    /// The centre of pixel (column `i`, row `j` from the top), m.
    pub fn pixel_centre(&self, i: usize, j: usize) -> [f64; 2] {
        let dx = self.size[0] / self.width_px as f64;
        let dy = self.size[1] / self.height_px as f64;
        [
            self.origin[0] + (i as f64 + 0.5) * dx,
            self.origin[1] + self.size[1] - (j as f64 + 0.5) * dy,
        ]
    }

    /// The P1 field with nodal values `nodal` at the centre of pixel (`i`, `j`); `None` off
    /// the mesh.
    pub fn value(&self, mesh: &Mesh, nodal: &[f64], i: usize, j: usize) -> Option<f64> {
        self.cover[j * self.width_px + i].map(|(t, b)| {
            let n = mesh.triangles()[t];
            b[0] * nodal[n[0]] + b[1] * nodal[n[1]] + b[2] * nodal[n[2]]
        })
    }

    /// A nodal vector field stored interleaved (v1, v2 per node), at the centre of pixel
    /// (`i`, `j`).
    pub fn vector(&self, mesh: &Mesh, interleaved: &[f64], i: usize, j: usize) -> Option<[f64; 2]> {
        self.cover[j * self.width_px + i].map(|(t, b)| {
            let n = mesh.triangles()[t];
            let c = |k: usize| {
                b[0] * interleaved[2 * n[0] + k]
                    + b[1] * interleaved[2 * n[1] + k]
                    + b[2] * interleaved[2 * n[2] + k]
            };
            [c(0), c(1)]
        })
    }
}

/// Barycentric coordinates of `x` in the triangle `p`.
fn barycentric(p: [[f64; 2]; 3], x: [f64; 2]) -> [f64; 3] {
    let det = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]);
    let b1 =
        ((x[0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (x[1] - p[0][1])) / det;
    let b2 =
        ((p[1][0] - p[0][0]) * (x[1] - p[0][1]) - (x[0] - p[0][0]) * (p[1][1] - p[0][1])) / det;
    [1.0 - b1 - b2, b1, b2]
}

/// Lower-left corner and side lengths of the mesh's bounding box, m.
fn bounding_box(mesh: &Mesh) -> ([f64; 2], [f64; 2]) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in mesh.nodes() {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if mesh.nodes().is_empty() {
        return ([0.0; 2], [1.0; 2]);
    }
    (lo, [hi[0] - lo[0], hi[1] - lo[1]])
}

/// The part of the segment a–b inside the box `origin` + `size` (Liang–Barsky), if any.
fn clip_segment(
    a: [f64; 2],
    b: [f64; 2],
    origin: [f64; 2],
    size: [f64; 2],
) -> Option<([f64; 2], [f64; 2])> {
    let d = [b[0] - a[0], b[1] - a[1]];
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for c in 0..2 {
        let (lo, hi) = (origin[c], origin[c] + size[c]);
        if d[c] == 0.0 {
            if a[c] < lo || a[c] > hi {
                return None;
            }
            continue;
        }
        let (mut u, mut v) = ((lo - a[c]) / d[c], (hi - a[c]) / d[c]);
        if u > v {
            std::mem::swap(&mut u, &mut v);
        }
        t0 = t0.max(u);
        t1 = t1.min(v);
    }
    (t0 <= t1).then(|| {
        (
            [a[0] + t0 * d[0], a[1] + t0 * d[1]],
            [a[0] + t1 * d[0], a[1] + t1 * d[1]],
        )
    })
}

/// The colour of thickness `h` on a floe of intact thickness `intact`: thinner ice brighter,
/// as in the paper's figures (the reversed sequential map, h = 0 bright yellow, h = intact
/// dark).
pub fn thickness_colour(h: f64, intact: f64) -> RGBColor {
    sequential(1.0 - h / intact)
}

/// The colour of phase field value `s`: intact ice (s = 1) almost white, the crack (s ≤ 0)
/// a strong red; `s` is clamped to [0, 1] (the consistent mass lets it overshoot).
pub fn phase_colour(s: f64) -> RGBColor {
    diverging(1.0 - 0.5 * s.clamp(0.0, 1.0))
}

/// What the pictures of one floe show: the final state and the words for the titles.
#[derive(Debug, Clone)]
pub struct FloePicture {
    /// The floe's mesh.
    pub mesh: Mesh,
    /// Nodal thickness h, m.
    pub thickness: Vec<f64>,
    /// The intact thickness h0 (top of the thickness colour bar), m.
    pub intact_thickness: f64,
    /// ∫h / |Ω|, m.
    pub mean_thickness: f64,
    /// The smallest nodal thickness, m.
    pub min_thickness: f64,
    /// Nodal phase field s at the end of the run.
    pub phase: Vec<f64>,
    /// Nodal displacement at the end of the run, interleaved (u1, u2), m.
    pub displacement: Vec<f64>,
    /// The loading and the load, e.g. "tension, D = 5 mm".
    pub loading: String,
    /// The thickness model, e.g. "random network, seed 3".
    pub thickness_model: String,
    /// The result, e.g. "fractured" or "critical load 60 kN/m".
    pub outcome: String,
    /// Whether the fields are those of a traction step whose iterations `solver.early_stop`
    /// ended as soon as the fracture test held (the crack is then still opening).
    pub early_stop: bool,
    /// Whether the fields are those of a settled crack (`fracture.settle`): `Some(separated)`,
    /// whether the settle separated the floe.
    pub settled: Option<bool>,
    /// The outline rings of each fragment, when the floe broke into two or more (drawn in
    /// distinct colours over the phase field), m.
    pub fragments: Vec<Vec<Vec<[f64; 2]>>>,
    /// The thin-ice segments (drawn over the phase field), m.
    pub segments: Vec<[[f64; 2]; 2]>,
    /// The loads as arrows: (point, force direction × relative magnitude in (0, 1]), m.
    pub loads: Vec<([f64; 2], [f64; 2])>,
}

/// The arrows of the loads of `f` (nodal forces, N per dof): at most one per
/// `spacing` m along the boundary, in the direction of the node's force, with lengths
/// relative to the largest.
pub fn load_arrows(mesh: &Mesh, f: &[f64], spacing: f64) -> Vec<([f64; 2], [f64; 2])> {
    let norm = |k: usize| f[2 * k].hypot(f[2 * k + 1]);
    let largest = (0..mesh.node_count()).map(norm).fold(0.0, f64::max);
    if largest <= 0.0 {
        return Vec::new();
    }
    // The strongest first, so that a spread point force is drawn at its peak.
    let mut candidates: Vec<usize> = mesh
        .topology()
        .boundary_loops
        .iter()
        .flatten()
        .copied()
        .filter(|&k| norm(k) > 1e-9 * largest)
        .collect();
    candidates.sort_by(|&a, &b| norm(b).total_cmp(&norm(a)).then(a.cmp(&b)));
    let mut arrows: Vec<([f64; 2], [f64; 2])> = Vec::new();
    for k in candidates {
        let x = mesh.nodes()[k];
        if arrows
            .iter()
            .any(|(p, _)| (p[0] - x[0]).hypot(p[1] - x[1]) < spacing)
        {
            continue;
        }
        arrows.push((x, [f[2 * k] / largest, f[2 * k + 1] / largest]));
    }
    arrows
}

impl FloePicture {
    /// The picture of a finished run: the solver's final state, its `report`, the
    /// `pieces` of that state and the thin-ice segments of `thickness`.
    pub fn new(
        solver: &Staggered,
        labels: &Labels,
        thickness: &ThicknessField,
        report: &RunReport,
        pieces: &Fragments,
    ) -> FloePicture {
        FloePicture {
            mesh: solver.mesh().clone(),
            thickness: solver.elements().nodal_thickness.clone(),
            intact_thickness: labels.intact_thickness,
            mean_thickness: report.thickness.mean,
            min_thickness: report.thickness.min,
            phase: solver.phase_field().to_vec(),
            displacement: solver.displacement().to_vec(),
            loading: labels
                .loading
                .describe(report.steps.last().and_then(|s| s.load)),
            thickness_model: labels.thickness_model.clone(),
            outcome: outcome_label(report),
            early_stop: report.settle.is_empty()
                && report
                    .steps
                    .last()
                    .is_some_and(|s| s.load.is_some() && s.fractured && !s.converged),
            settled: report.settle.last().map(|s| s.fractured),
            fragments: if pieces.pieces.len() > 1 {
                pieces.pieces.iter().map(|p| p.rings.clone()).collect()
            } else {
                Vec::new()
            },
            segments: thickness.segments.iter().map(|s| [s.a, s.b]).collect(),
            loads: {
                let (_, size) = bounding_box(solver.mesh());
                let f = solver.problem().nodal_loads().unwrap_or_default();
                if f.is_empty() {
                    Vec::new()
                } else {
                    load_arrows(solver.mesh(), &f, size[0].max(size[1]) / 24.0)
                }
            },
        }
    }
}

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
fn length_words(metres: f64) -> String {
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

fn draw_failure(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Draws with `draw` on a white `size` image and writes it as PNG to `path`.
fn render_png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Area) -> Result<(), String>,
) -> Result<(), FigureError> {
    let png = plot::render_png(size, draw).map_err(|message| FigureError::Draw {
        path: path.to_path_buf(),
        message,
    })?;
    write_atomic(path, &png)?;
    Ok(())
}

/// Which field a floe panel shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Field {
    Thickness,
    Phase,
}

/// Text sizes of a panel, px.
#[derive(Debug, Clone, Copy)]
struct Fonts {
    caption: u32,
    label: u32,
}

/// Displacement arrows per side of the longer floe edge.
const ARROWS_PER_SIDE: usize = 16;

/// Draws one floe (axes in metres, the field rasterised, for the phase field the
/// displacement arrows) into `area`, under the caption lines `caption` (a phase panel gets
/// one more line, the arrows' scale). Returns the pixel rows and the right edge of
/// the plot, in the root's coordinates, so that a colour bar can line up with it.
fn draw_floe_panel(
    area: &Area,
    picture: &FloePicture,
    field: Field,
    caption: &[String],
    fonts: Fonts,
) -> Result<(Range<i32>, i32), String> {
    let (mut origin, mut size) = bounding_box(&picture.mesh);
    if field == Field::Phase && !picture.loads.is_empty() {
        // Room for the load arrows, which may point out of the floe.
        let pad = 0.1 * size[0].max(size[1]);
        origin = [origin[0] - pad, origin[1] - pad];
        size = [size[0] + 2.0 * pad, size[1] + 2.0 * pad];
    }
    let (width_px, height_px) = area.dim_in_pixel();
    let line_px = fonts.caption as i32 + 6;
    let caption_lines = caption.len() + usize::from(field == Field::Phase);
    let caption_px = line_px * caption_lines as i32 + 4;
    let y_label_px = (fonts.label * 4) as i32 + 8;
    let x_label_px = (fonts.label * 2) as i32 + 14;
    let margin = 8;
    // The plot keeps the floe's aspect ratio: leftover space becomes margin.
    let avail_w = (width_px as i32 - y_label_px - 2 * margin).max(1);
    let avail_h = (height_px as i32 - caption_px - x_label_px - 2 * margin).max(1);
    let aspect = size[0] / size[1];
    let plot_w = (avail_w as f64).min(avail_h as f64 * aspect).max(1.0) as i32;
    let plot_h = ((plot_w as f64 / aspect).round() as i32).clamp(1, avail_h);
    let extra_w = avail_w - plot_w;
    let extra_h = avail_h - plot_h;
    let mut chart = ChartBuilder::on(area)
        .margin_left(margin + extra_w / 2)
        .margin_right(margin + extra_w - extra_w / 2)
        .margin_top(caption_px + margin + extra_h / 2)
        .margin_bottom(margin + extra_h - extra_h / 2)
        .x_label_area_size(x_label_px)
        .y_label_area_size(y_label_px)
        .build_cartesian_2d(
            origin[0]..origin[0] + size[0],
            origin[1]..origin[1] + size[1],
        )
        .map_err(draw_failure)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(3)
        .y_labels(3)
        .x_label_formatter(&|v| significant(*v))
        .y_label_formatter(&|v| significant(*v))
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style((FONT_FAMILY, fonts.label))
        .axis_desc_style((FONT_FAMILY, fonts.label))
        .draw()
        .map_err(draw_failure)?;
    let plot = chart.plotting_area();
    let (columns, rows) = plot.get_pixel_range();
    let raster = Raster::new(&picture.mesh, origin, size, columns.len(), rows.len());
    let pixels = plot.strip_coord_spec();
    let (nx, ny) = raster.dimensions();
    for j in 0..ny {
        for i in 0..nx {
            let colour = match field {
                Field::Thickness => raster
                    .value(&picture.mesh, &picture.thickness, i, j)
                    .map(|h| thickness_colour(h, picture.intact_thickness)),
                Field::Phase => raster
                    .value(&picture.mesh, &picture.phase, i, j)
                    .map(phase_colour),
            };
            if let Some(c) = colour {
                pixels
                    .draw_pixel((i as i32, j as i32), &c)
                    .map_err(draw_failure)?;
            }
        }
    }
    let mut lines: Vec<String> = caption.to_vec();
    if field == Field::Phase {
        let arrows = displacement_arrows(&raster, picture, size);
        let stroke = BLACK.stroke_width(1);
        for (base, tip) in &arrows.arrows {
            chart
                .draw_series(
                    arrow_strokes(*base, *tip)
                        .into_iter()
                        .map(|p| PathElement::new(p, stroke)),
                )
                .map_err(draw_failure)?;
        }
        lines.push(arrows.legend());
        // The thin-ice segments, clipped to the picture.
        let blue = RGBColor(30, 90, 200).mix(0.8).stroke_width(1);
        for seg in &picture.segments {
            if let Some((a, b)) = clip_segment(seg[0], seg[1], origin, size) {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(a[0], a[1]), (b[0], b[1])],
                        blue,
                    )))
                    .map_err(draw_failure)?;
            }
        }
        // The loads: red arrows from their points, a tenth of the floe long at most.
        let red = RGBColor(200, 20, 20).stroke_width(2);
        let reach = 0.1 * size[0].max(size[1]);
        for (base, dir) in &picture.loads {
            let tip = [base[0] + reach * dir[0], base[1] + reach * dir[1]];
            chart
                .draw_series(
                    arrow_strokes(*base, tip)
                        .into_iter()
                        .map(|p| PathElement::new(p, red)),
                )
                .map_err(draw_failure)?;
        }
    }
    // The fragments' outlines, each in its own colour.
    if field == Field::Phase {
        const PALETTE: [RGBColor; 6] = [
            RGBColor(0, 114, 178),
            RGBColor(0, 158, 115),
            RGBColor(213, 94, 0),
            RGBColor(204, 121, 167),
            RGBColor(230, 159, 0),
            RGBColor(86, 180, 233),
        ];
        for (k, rings) in picture.fragments.iter().enumerate() {
            let style = PALETTE[k % PALETTE.len()].stroke_width(2);
            for ring in rings {
                let mut path: Vec<(f64, f64)> = ring.iter().map(|x| (x[0], x[1])).collect();
                if let Some(&first) = path.first() {
                    path.push(first);
                }
                chart
                    .draw_series(std::iter::once(PathElement::new(path, style)))
                    .map_err(draw_failure)?;
            }
        }
    }
    // The floe's outline (and holes) in black.
    let outline = BLACK.mix(0.7).stroke_width(1);
    for ring in &picture.mesh.topology().boundary_loops {
        let mut path: Vec<(f64, f64)> = ring
            .iter()
            .map(|&k| {
                let x = picture.mesh.nodes()[k];
                (x[0], x[1])
            })
            .collect();
        if let Some(&first) = path.first() {
            path.push(first);
        }
        chart
            .draw_series(std::iter::once(PathElement::new(path, outline)))
            .map_err(draw_failure)?;
    }
    let style = TextStyle::from((FONT_FAMILY, fonts.caption).into_font())
        .pos(Pos::new(HPos::Center, VPos::Top));
    let centre = columns.start - area.get_base_pixel().0 + columns.len() as i32 / 2;
    for (k, line) in lines.iter().enumerate() {
        area.draw_text(line, &style, (centre, 4 + line_px * k as i32))
            .map_err(draw_failure)?;
    }
    Ok((rows, columns.end))
}

/// Displacement arrows of a picture and the scale they were drawn at.
struct Arrows {
    /// Base and tip of each arrow, m.
    arrows: Vec<([f64; 2], [f64; 2])>,
    /// Drawn length per metre of displacement.
    scale: f64,
    /// The largest |u| at an arrow's base, m.
    longest: f64,
}

impl Arrows {
    /// The caption line stating the scale.
    fn legend(&self) -> String {
        if self.longest > 0.0 {
            format!(
                "arrows: u \u{d7} {} (longest |u| = {})",
                scientific(self.scale),
                length_words(self.longest)
            )
        } else {
            "arrows: u = 0".to_string()
        }
    }
}

/// The displacement at a regular grid of pixel centres, scaled so that the longest arrow
/// spans 0.9 of the grid spacing: readable whatever the size of u.
fn displacement_arrows(raster: &Raster, picture: &FloePicture, size: [f64; 2]) -> Arrows {
    let (nx, ny) = raster.dimensions();
    let longer = size[0].max(size[1]);
    let spacing = longer / ARROWS_PER_SIDE as f64;
    let count = |side: f64| ((side / spacing).round() as usize).max(1);
    let (ax, ay) = (count(size[0]), count(size[1]));
    let mut samples = Vec::with_capacity(ax * ay);
    for a in 0..ax {
        for b in 0..ay {
            let i = (((a as f64 + 0.5) / ax as f64) * nx as f64) as usize;
            let j = (((b as f64 + 0.5) / ay as f64) * ny as f64) as usize;
            if i >= nx || j >= ny {
                continue;
            }
            if let Some(u) = raster.vector(&picture.mesh, &picture.displacement, i, j) {
                samples.push((raster.pixel_centre(i, j), u));
            }
        }
    }
    let longest = samples
        .iter()
        .map(|(_, u)| u[0].hypot(u[1]))
        .fold(0.0, f64::max);
    let scale = if longest > 0.0 {
        0.9 * spacing / longest
    } else {
        0.0
    };
    let arrows = samples
        .into_iter()
        // Arrows shorter than a twentieth of the spacing would be dots: leave them out.
        .filter(|(_, u)| u[0].hypot(u[1]) * scale > 0.05 * spacing)
        .map(|(x, u)| (x, [x[0] + scale * u[0], x[1] + scale * u[1]]))
        .collect();
    Arrows {
        arrows,
        scale,
        longest,
    }
}

/// The shaft and the two strokes of the head of an arrow from `base` to `tip`, m.
fn arrow_strokes(base: [f64; 2], tip: [f64; 2]) -> [Vec<(f64, f64)>; 2] {
    // The head: two strokes of 0.3 of the arrow's length, turned ±25° from the shaft.
    let back = [0.3 * (base[0] - tip[0]), 0.3 * (base[1] - tip[1])];
    let (c, s) = (25f64.to_radians().cos(), 25f64.to_radians().sin());
    let wing = |sn: f64| {
        (
            tip[0] + back[0] * c - back[1] * sn,
            tip[1] + back[0] * sn + back[1] * c,
        )
    };
    [
        vec![(base[0], base[1]), (tip[0], tip[1])],
        vec![wing(s), (tip[0], tip[1]), wing(-s)],
    ]
}

/// A number as "1.2e4".
fn scientific(x: f64) -> String {
    let text = format!("{x:.1e}");
    text.replace(".0e", "e")
}

/// Draws a vertical colour bar for values in [`lo`, `hi`] over the pixel rows `rows` with its
/// left edge at column `left` (the root's coordinates), five tick labels to its right and
/// `label` above it.
#[allow(clippy::too_many_arguments)]
fn draw_colour_bar(
    root: &Area,
    rows: Range<i32>,
    left: i32,
    (lo, hi): (f64, f64),
    colour: impl Fn(f64) -> RGBColor,
    label: &str,
    fonts: Fonts,
) -> Result<(), String> {
    let width = 18;
    let n = rows.len().max(1) as f64;
    for (k, y) in rows.clone().enumerate() {
        let value = hi - (k as f64 + 0.5) / n * (hi - lo);
        root.draw(&Rectangle::new(
            [(left, y), (left + width, y + 1)],
            colour(value).filled(),
        ))
        .map_err(draw_failure)?;
    }
    root.draw(&Rectangle::new(
        [(left, rows.start), (left + width, rows.end)],
        BLACK.stroke_width(1),
    ))
    .map_err(draw_failure)?;
    let tick_style = TextStyle::from((FONT_FAMILY, fonts.label).into_font())
        .pos(Pos::new(HPos::Left, VPos::Center));
    for k in 0..=4 {
        let value = lo + (hi - lo) * k as f64 / 4.0;
        let y = rows.end - ((value - lo) / (hi - lo) * n).round() as i32;
        let y = y.clamp(rows.start, rows.end - 1);
        root.draw(&PathElement::new(
            vec![(left + width, y), (left + width + 4, y)],
            BLACK.stroke_width(1),
        ))
        .map_err(draw_failure)?;
        root.draw_text(&significant(value), &tick_style, (left + width + 7, y))
            .map_err(draw_failure)?;
    }
    let label_style = TextStyle::from((FONT_FAMILY, fonts.label).into_font())
        .pos(Pos::new(HPos::Left, VPos::Bottom));
    root.draw_text(label, &label_style, (left - 4, rows.start - 6))
        .map_err(draw_failure)?;
    Ok(())
}

/// Pixel size of the single-floe pictures.
const FIGURE_SIZE: (u32, u32) = (800, 700);
/// Width kept for a colour bar and its labels, px.
const BAR_PX: u32 = 110;

fn single_fonts() -> Fonts {
    Fonts {
        caption: 17,
        label: 14,
    }
}

/// `thickness.png`: the thickness field, thinner ice brighter, with its colour bar.
pub fn write_thickness_png(path: &Path, picture: &FloePicture) -> Result<(), FigureError> {
    render_png(path, FIGURE_SIZE, |root| {
        let (panel, bar) = root.split_horizontally(FIGURE_SIZE.0 - BAR_PX);
        let caption = [
            format!("Thickness h: {}", picture.thickness_model),
            format!("loading: {} ({})", picture.loading, picture.outcome),
        ];
        let (rows, _) =
            draw_floe_panel(&panel, picture, Field::Thickness, &caption, single_fonts())?;
        draw_colour_bar(
            root,
            rows,
            bar.get_base_pixel().0 + 10,
            (0.0, picture.intact_thickness),
            |h| thickness_colour(h, picture.intact_thickness),
            "h (m)",
            single_fonts(),
        )
    })
}

/// `phase.png`: the final phase field (crack s ≈ 0 red) with displacement arrows, with its
/// colour bar; the caption states the arrows' scale.
pub fn write_phase_png(path: &Path, picture: &FloePicture) -> Result<(), FigureError> {
    render_png(path, FIGURE_SIZE, |root| {
        let (panel, bar) = root.split_horizontally(FIGURE_SIZE.0 - BAR_PX);
        let mut caption = vec![
            format!("Phase field s: {}, {}", picture.loading, picture.outcome),
            format!("thickness: {}", picture.thickness_model),
        ];
        match picture.settled {
            Some(true) => caption.push(
                "settled crack: the loaded dofs then held and their displacement raised until the floe separated"
                    .to_string(),
            ),
            Some(false) => caption.push(
                "settling: the loaded dofs then held and their displacement raised; the floe did not separate"
                    .to_string(),
            ),
            None => {}
        }
        if picture.early_stop {
            caption.push(
                "state when the fracture test held (early stop): the crack is still opening"
                    .to_string(),
            );
        }
        let (rows, _) = draw_floe_panel(&panel, picture, Field::Phase, &caption, single_fonts())?;
        draw_colour_bar(
            root,
            rows,
            bar.get_base_pixel().0 + 10,
            (0.0, 1.0),
            phase_colour,
            "s",
            single_fonts(),
        )
    })
}

/// `ramp.png` for a traction ramp: min s (top) and max |u| (bottom, logarithmic) against
/// the load L, the critical load marked by a red line; `floe` names the floe in the title
/// (e.g. its thickness model).
pub fn write_ramp_png(path: &Path, report: &RunReport, floe: &str) -> Result<(), FigureError> {
    let points: Vec<(f64, f64, f64)> = report
        .steps
        .iter()
        .filter_map(|s| s.load.map(|l| (l / 1e3, s.min_phase, s.max_displacement)))
        .collect();
    render_png(path, FIGURE_SIZE, |root| {
        let fonts = single_fonts();
        let title = match report.critical_load {
            Some(l) => format!(
                "Traction ramp, {floe}: critical load {} kN/m",
                significant(l / 1e3)
            ),
            None => format!("Traction ramp, {floe}: no complete fracture"),
        };
        let (header, body) = root.split_vertically(36);
        header
            .draw_text(
                &title,
                &TextStyle::from((FONT_FAMILY, fonts.caption).into_font())
                    .pos(Pos::new(HPos::Center, VPos::Top)),
                (FIGURE_SIZE.0 as i32 / 2, 10),
            )
            .map_err(draw_failure)?;
        if points.is_empty() {
            return Ok(());
        }
        let (top, bottom) = body.split_vertically(body.dim_in_pixel().1 / 2);
        let loads = padded_range(points.iter().map(|p| p.0), RAMP_PADDING);
        let critical = report.critical_load.map(|l| l / 1e3);
        let phase = padded_range(points.iter().map(|p| p.1).chain([0.0, 1.0]), RAMP_PADDING);
        draw_ramp_panel(
            &top,
            &loads,
            critical,
            RampPanel {
                y: phase.clone(),
                y_ends: (phase.start, phase.end),
                y_desc: "min s",
                y_ticks: significant,
                points: points
                    .iter()
                    .map(|p| {
                        (
                            p.0.clamp(loads.start, loads.end),
                            p.1.clamp(phase.start, phase.end),
                        )
                    })
                    .collect(),
                legend: false,
            },
        )?;
        let (u_lo, u_hi) = plot::log_range(points.iter().map(|p| p.2));
        draw_ramp_panel(
            &bottom,
            &loads,
            critical,
            RampPanel {
                y: (u_lo..u_hi).log_scale(),
                y_ends: (u_lo, u_hi),
                y_desc: "max |u| (m)",
                y_ticks: scientific,
                points: points
                    .iter()
                    .map(|p| (p.0.clamp(loads.start, loads.end), p.2.clamp(u_lo, u_hi)))
                    .collect(),
                legend: true,
            },
        )
    })
}

/// The load axis of `ramp.png`: 5 % beyond the loads, or of max(|L|, 1 kN/m) around a
/// single one.
const RAMP_PADDING: Padding = Padding {
    fraction: 0.05,
    lone: 0.05,
    floor: 1.0,
};

/// One panel of `ramp.png`: a quantity of each load step against the load L.
struct RampPanel<'a, Y> {
    /// The y axis (a range, or a logarithmic one).
    y: Y,
    /// The ends of the y axis, between which the critical load's line runs.
    y_ends: (f64, f64),
    y_desc: &'a str,
    y_ticks: fn(f64) -> String,
    /// (L in kN/m, the quantity), one per load step.
    points: Vec<(f64, f64)>,
    /// Whether the critical load's line is named in a legend.
    legend: bool,
}

/// Draws `panel` into `area` over the load axis `loads` (kN/m), with the critical load
/// (kN/m) as a red vertical line.
fn draw_ramp_panel<Y>(
    area: &Area,
    loads: &Range<f64>,
    critical: Option<f64>,
    panel: RampPanel<Y>,
) -> Result<(), String>
where
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let fonts = single_fonts();
    let (y_lo, y_hi) = panel.y_ends;
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(loads.clone(), panel.y)
        .map_err(draw_failure)?;
    chart
        .configure_mesh()
        .x_desc("load L (kN/m)")
        .y_desc(panel.y_desc)
        .x_label_formatter(&|v| significant(*v))
        .y_label_formatter(&|v| (panel.y_ticks)(*v))
        .label_style((FONT_FAMILY, fonts.label))
        .axis_desc_style((FONT_FAMILY, fonts.label))
        .draw()
        .map_err(draw_failure)?;
    chart
        .draw_series(LineSeries::new(
            panel.points.iter().copied(),
            BLUE.stroke_width(2),
        ))
        .map_err(draw_failure)?;
    chart
        .draw_series(
            panel
                .points
                .iter()
                .map(|&p| Circle::new(p, 3, BLUE.filled())),
        )
        .map_err(draw_failure)?;
    let Some(l) = critical else {
        return Ok(());
    };
    let line = chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(l, y_lo), (l, y_hi)],
            RED.stroke_width(2),
        )))
        .map_err(draw_failure)?;
    if panel.legend {
        line.label(format!("critical load {} kN/m", significant(l)))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font((FONT_FAMILY, fonts.label))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(draw_failure)?;
    }
    Ok(())
}

/// One column of a gallery: its heading (e.g. "seed 3") and the floe.
#[derive(Debug, Clone, Copy)]
pub struct GalleryColumn<'a> {
    pub heading: &'a str,
    pub picture: &'a FloePicture,
}

/// `gallery.png`, the layout of the paper's figures 3 and 4: one column per floe, the
/// thickness on top and the phase field with displacement arrows below, each row with its
/// colour bar; `title` heads the figure; each panel is `panel_px` pixels square.
pub fn write_gallery_png(
    path: &Path,
    title: &str,
    columns: &[GalleryColumn],
    panel_px: u32,
) -> Result<(), FigureError> {
    let header_px = 44;
    let width = panel_px * columns.len().max(1) as u32 + BAR_PX;
    let height = header_px + 2 * panel_px;
    let fonts = Fonts {
        caption: (panel_px / 26).clamp(11, 17),
        label: (panel_px / 32).clamp(10, 14),
    };
    render_png(path, (width, height), |root| {
        root.draw_text(
            title,
            &TextStyle::from((FONT_FAMILY, fonts.caption + 3).into_font())
                .pos(Pos::new(HPos::Center, VPos::Top)),
            (width as i32 / 2, 12),
        )
        .map_err(draw_failure)?;
        let mut bar_rows = [None, None];
        for (c, column) in columns.iter().enumerate() {
            let x0 = (c as u32 * panel_px) as i32;
            for (r, field) in [Field::Thickness, Field::Phase].into_iter().enumerate() {
                let y0 = header_px as i32 + r as i32 * panel_px as i32;
                let panel = root.clone().shrink((x0, y0), (panel_px, panel_px));
                // Both rows get two caption lines (the phase row's second is the arrow
                // scale), so that their plots have the same size.
                let caption = match field {
                    Field::Thickness => vec![
                        format!("{}: thickness h", column.heading),
                        format!(
                            "mean {} m, min {} m",
                            significant(column.picture.mean_thickness),
                            significant(column.picture.min_thickness)
                        ),
                    ],
                    Field::Phase => {
                        vec![format!("{}: {}", column.heading, column.picture.outcome)]
                    }
                };
                let (rows, _) = draw_floe_panel(&panel, column.picture, field, &caption, fonts)?;
                bar_rows[r] = Some(rows);
            }
        }
        let left = (columns.len() as u32 * panel_px) as i32 + 10;
        let intact = columns
            .first()
            .map(|c| c.picture.intact_thickness)
            .unwrap_or(1.0);
        if let Some(rows) = bar_rows[0].clone() {
            draw_colour_bar(
                root,
                rows,
                left,
                (0.0, intact),
                |h| thickness_colour(h, intact),
                "h (m)",
                fonts,
            )?;
        }
        if let Some(rows) = bar_rows[1].clone() {
            draw_colour_bar(root, rows, left, (0.0, 1.0), phase_colour, "s", fonts)?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::config::Diagonal;

    /// Relative luminance (Rec. 709 weights), 0 to 255.
    fn luminance(c: RGBColor) -> f64 {
        0.2126 * c.0 as f64 + 0.7152 * c.1 as f64 + 0.0722 * c.2 as f64
    }

    #[test]
    fn raster_reproduces_a_linear_field_at_every_pixel_centre() {
        // P1 interpolation is exact for a linear field, so the only error is round-off.
        for diagonal in [Diagonal::Right, Diagonal::Left] {
            let mesh = Mesh::rectangle(300.0, 200.0, 7, 5, diagonal);
            let field = |x: [f64; 2]| 2.0 + 0.01 * x[0] - 0.003 * x[1];
            let nodal: Vec<f64> = mesh.nodes().iter().map(|&x| field(x)).collect();
            let raster = Raster::of_mesh(&mesh, 61, 37);
            assert_eq!(raster.dimensions(), (61, 37));
            for j in 0..37 {
                for i in 0..61 {
                    let x = raster.pixel_centre(i, j);
                    let v = raster.value(&mesh, &nodal, i, j).expect("inside the floe");
                    assert!((v - field(x)).abs() < 1e-12, "pixel ({i}, {j})");
                }
            }
            // Row 0 is the top of the picture.
            assert!(raster.pixel_centre(0, 0)[1] > raster.pixel_centre(0, 36)[1]);
        }
    }

    #[test]
    fn raster_leaves_pixels_off_the_mesh_empty_and_interpolates_vectors() {
        // One triangle, the lower-right half of the unit square: pixels above the diagonal
        // are off the floe.
        let mesh = Mesh::new(
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],
            vec![[0, 1, 2]],
            Vec::new(),
        )
        .expect("a valid triangle");
        let raster = Raster::of_mesh(&mesh, 10, 10);
        let u = [0.0, 0.0, 1.0, 0.0, 1.0, 2.0];
        let mut covered = 0;
        for j in 0..10 {
            for i in 0..10 {
                let x = raster.pixel_centre(i, j);
                match raster.vector(&mesh, &u, i, j) {
                    Some(v) => {
                        covered += 1;
                        assert!(x[1] <= x[0] + 1e-12);
                        // u = (x, 2y) is linear, so reproduced exactly.
                        assert!((v[0] - x[0]).abs() < 1e-12 && (v[1] - 2.0 * x[1]).abs() < 1e-12);
                    }
                    None => assert!(x[1] > x[0]),
                }
            }
        }
        // 10 x 10 pixel centres, those with y <= x: 55 (the diagonal's 10 included).
        assert_eq!(covered, 55);
    }

    #[test]
    fn thinner_ice_is_brighter_and_the_crack_is_red() {
        let steps: Vec<f64> = (0..=10)
            .map(|k| luminance(thickness_colour(k as f64 / 10.0, 1.0)))
            .collect();
        assert!(steps.windows(2).all(|w| w[0] > w[1]), "{steps:?}");
        let crack = phase_colour(0.0);
        assert!(crack.0 > 150 && crack.1 < 60 && crack.2 < 60, "{crack:?}");
        assert!(luminance(phase_colour(1.0)) > 240.0);
        // Overshoot outside [0, 1] (consistent mass) takes the end colours.
        assert_eq!(phase_colour(-0.9), crack);
        assert_eq!(phase_colour(1.2), phase_colour(1.0));
    }

    #[test]
    fn labels_read_like_the_paper() {
        assert_eq!(significant(5.0), "5");
        assert_eq!(significant(0.005 * 1e3), "5");
        assert_eq!(significant(60.0), "60");
        assert_eq!(significant(0.04891), "0.0489");
        assert_eq!(significant(1000.0), "1000");
        assert_eq!(significant(-0.0), "0");
        assert_eq!(significant(-0.25), "-0.25");
        assert_eq!(significant(-1.1e-16), "0");
        assert_eq!(significant(2.5e-5), "0.000025");
        assert_eq!(length_words(5e-3), "5 mm");
        assert_eq!(length_words(2.5), "2.5 m");
        assert_eq!(
            LoadingWords::TractionRamp.describe(Some(60000.0)),
            "traction ramp, L = 60 kN/m"
        );
        let tension = LoadingWords::Displacement {
            name: "tension",
            symbol: "D",
            value: 5e-3,
        };
        assert_eq!(tension.describe(None), "tension, D = 5 mm");
        let shear = LoadingWords::Displacement {
            name: "shear",
            symbol: "u2",
            value: 5e-2,
        };
        assert_eq!(shear.describe(None), "shear, u2 = 50 mm");
        assert_eq!(
            LoadingWords::Loads(3).describe(Some(2.5)),
            "3 loads \u{d7} 2.5"
        );
        assert_eq!(outcome_words(Some(55000.0), true), "critical load 55 kN/m");
        assert_eq!(outcome_words(None, false), "not fractured");
        assert_eq!(
            outcome_words_with(Some(60000.0), true, |kn| format!("{kn:.1}")),
            "critical load 60.0 kN/m"
        );
    }

    #[test]
    fn arrows_are_scaled_so_the_longest_spans_most_of_the_spacing() {
        let mesh = Mesh::rectangle(100.0, 100.0, 4, 4, Diagonal::Right);
        // u = (−1e-3 (1 − x/100), 0): largest at the left edge, zero at the right.
        let displacement: Vec<f64> = mesh
            .nodes()
            .iter()
            .flat_map(|x| [-1e-3 * (1.0 - x[0] / 100.0), 0.0])
            .collect();
        let picture = FloePicture {
            thickness: vec![1.0; mesh.node_count()],
            phase: vec![1.0; mesh.node_count()],
            mesh,
            intact_thickness: 1.0,
            mean_thickness: 1.0,
            min_thickness: 1.0,
            displacement,
            loading: String::new(),
            thickness_model: String::new(),
            outcome: String::new(),
            early_stop: false,
            settled: None,
            fragments: Vec::new(),
            segments: Vec::new(),
            loads: Vec::new(),
        };
        let raster = Raster::of_mesh(&picture.mesh, 160, 160);
        let arrows = displacement_arrows(&raster, &picture, [100.0, 100.0]);
        let spacing = 100.0 / ARROWS_PER_SIDE as f64;
        let longest = arrows
            .arrows
            .iter()
            .map(|(b, t)| (t[0] - b[0]).hypot(t[1] - b[1]))
            .fold(0.0, f64::max);
        assert!((longest - 0.9 * spacing).abs() < 1e-9 * spacing);
        // Every arrow points left (−x), as u does.
        assert!(
            arrows
                .arrows
                .iter()
                .all(|(b, t)| t[0] < b[0] && (t[1] - b[1]).abs() < 1e-12)
        );
        // The leftmost arrows sit at the centre of pixel column 5 (0.5/16 of 160 px), x =
        // 5.5 · 100/160 m, where |u| = 1e-3 · (1 − 0.034375) m = 0.966 mm.
        assert!(
            arrows.legend().contains("longest |u| = 0.966 mm"),
            "{}",
            arrows.legend()
        );
    }
}
