//! PNG pictures of floe runs: the thickness field (`thickness.png`), the final phase field
//! with displacement arrows (`phase.png`), the traction ramp (`ramp.png`) and the gallery of
//! several random floes (`gallery.png`, the layout of the paper's figures 3 and 4).
//!
//! The P1 fields are rasterised here, pixel by pixel, by barycentric interpolation on the
//! triangles of any [`Mesh`]; plotters draws the axes, the colour bars and the text with the
//! bundled font of [`crate::plot`]. Every picture is encoded in memory and written
//! atomically, so a reader never sees half an image.

pub use super::gallery::{GalleryColumn, write_gallery_png};
pub use super::ramp::write_ramp_png;
pub use super::raster::Raster;
pub(crate) use super::raster::{bounding_box, clip_segment};
pub(crate) use super::words::length_words;
pub use super::words::{
    Labels, LoadingWords, outcome_label, outcome_words, outcome_words_with, significant,
};
use crate::io::output::{OutputError, write_atomic};
use crate::mesh::Mesh;
use crate::physics::thickness::ThicknessField;
use crate::plot::{self, Area, FONT_FAMILY, diverging, sequential};
use crate::post::fragments::Fragments;
use crate::protocols::RunReport;
use crate::solver::Staggered;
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

pub(crate) fn draw_failure(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Draws with `draw` on a white `size` image and writes it as PNG to `path`.
pub(crate) fn render_png(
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
pub(crate) enum Field {
    Thickness,
    Phase,
}

/// Text sizes of a panel, px.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fonts {
    pub(crate) caption: u32,
    pub(crate) label: u32,
}

/// Displacement arrows per side of the longer floe edge.
pub(crate) const ARROWS_PER_SIDE: usize = 16;

/// Draws one floe (axes in metres, the field rasterised, for the phase field the
/// displacement arrows) into `area`, under the caption lines `caption` (a phase panel gets
/// one more line, the arrows' scale). Returns the pixel rows and the right edge of
/// the plot, in the root's coordinates, so that a colour bar can line up with it.
pub(crate) fn draw_floe_panel(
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
        lines.push(draw_phase_overlays(
            &mut chart, &raster, picture, origin, size,
        )?);
        draw_fragments(&mut chart, picture)?;
    }
    draw_outline(&mut chart, &picture.mesh)?;
    let style = TextStyle::from((FONT_FAMILY, fonts.caption).into_font())
        .pos(Pos::new(HPos::Center, VPos::Top));
    let centre = columns.start - area.get_base_pixel().0 + columns.len() as i32 / 2;
    for (k, line) in lines.iter().enumerate() {
        area.draw_text(line, &style, (centre, 4 + line_px * k as i32))
            .map_err(draw_failure)?;
    }
    Ok((rows, columns.end))
}

/// The chart of a floe panel: metres on both axes.
pub(crate) type FloeChart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Draws over a phase panel the displacement arrows, the thin-ice segments (clipped to the
/// picture of `origin` and `size`, m) and the loads; returns the arrows' legend.
pub(crate) fn draw_phase_overlays(
    chart: &mut FloeChart<'_, '_>,
    raster: &Raster,
    picture: &FloePicture,
    origin: [f64; 2],
    size: [f64; 2],
) -> Result<String, String> {
    let arrows = displacement_arrows(raster, picture, size);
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
    Ok(arrows.legend())
}

/// Draws the fragments' outlines, each in its own colour.
pub(crate) fn draw_fragments(
    chart: &mut FloeChart<'_, '_>,
    picture: &FloePicture,
) -> Result<(), String> {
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
    Ok(())
}

/// Draws the floe's outline (and holes) in black.
pub(crate) fn draw_outline(chart: &mut FloeChart<'_, '_>, mesh: &Mesh) -> Result<(), String> {
    let outline = BLACK.mix(0.7).stroke_width(1);
    for ring in &mesh.topology().boundary_loops {
        let mut path: Vec<(f64, f64)> = ring
            .iter()
            .map(|&k| {
                let x = mesh.nodes()[k];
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
    Ok(())
}

/// Displacement arrows of a picture and the scale they were drawn at.
pub(crate) struct Arrows {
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
pub(crate) fn displacement_arrows(
    raster: &Raster,
    picture: &FloePicture,
    size: [f64; 2],
) -> Arrows {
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
pub(crate) fn arrow_strokes(base: [f64; 2], tip: [f64; 2]) -> [Vec<(f64, f64)>; 2] {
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
pub(crate) fn scientific(x: f64) -> String {
    let text = format!("{x:.1e}");
    text.replace(".0e", "e")
}

/// Draws a vertical colour bar for values in [`lo`, `hi`] over the pixel rows `rows` with its
/// left edge at column `left` (the root's coordinates), five tick labels to its right and
/// `label` above it.
#[allow(clippy::too_many_arguments)]
pub(crate) fn draw_colour_bar(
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
pub(crate) const FIGURE_SIZE: (u32, u32) = (800, 700);

/// Width kept for a colour bar and its labels, px.
pub(crate) const BAR_PX: u32 = 110;

pub(crate) fn single_fonts() -> Fonts {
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
