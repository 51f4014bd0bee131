//! `ramp.png`: the traction ramp, each load step's reaction and iterations against its load.

use super::figures::*;
use crate::plot::{self, Area, FONT_FAMILY, Padding, padded_range};
use crate::protocols::RunReport;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;
use std::path::Path;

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
pub(crate) const RAMP_PADDING: Padding = Padding {
    fraction: 0.05,
    lone: 0.05,
    floor: 1.0,
};

/// One panel of `ramp.png`: a quantity of each load step against the load L.
pub(crate) struct RampPanel<'a, Y> {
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
pub(crate) fn draw_ramp_panel<Y>(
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
