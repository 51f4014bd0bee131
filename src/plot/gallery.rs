//! `gallery.png`: several floes side by side, thickness above and phase field below (the
//! layout of the paper's figures 3 and 4).

use super::figures::*;
use crate::plot::FONT_FAMILY;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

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
