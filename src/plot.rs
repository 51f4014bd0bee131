//! Shared plotting set-up: a bundled font (so that figures need no system fonts), the
//! colour maps used across floecrack's PNG figures, axis ranges, and the in-memory PNG
//! rendering every figure goes through (the bytes are then written atomically by
//! [`crate::output::write_atomic`]).

use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, IntoDrawingArea, WHITE};
use plotters::style::{FontStyle, RGBColor, register_font};
use std::fmt::Display;
use std::ops::Range;
use std::sync::Once;

/// DejaVu Sans, bundled (licence in `assets/fonts/DejaVuSans-LICENSE.txt`).
const FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// The family name figures use for text.
pub const FONT_FAMILY: &str = "sans-serif";

/// Registers the bundled font with plotters; call before drawing text (cheap after the first
/// call).
pub fn ensure_font() {
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        // The bundled font is valid TrueType; a failure here would only lose text.
        let _ = register_font(FONT_FAMILY, FontStyle::Normal, FONT);
        let _ = register_font(FONT_FAMILY, FontStyle::Bold, FONT);
    });
}

/// A drawing area over an in-memory RGB image.
pub type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Draws with `draw` on a white image of `size` px (width, height) and encodes it as PNG;
/// an error is the message of whatever failed (drawing or encoding).
pub fn render_png<E: Display>(
    size: (u32, u32),
    draw: impl FnOnce(&Area) -> Result<(), E>,
) -> Result<Vec<u8>, String> {
    ensure_font();
    let mut rgb = vec![255u8; 3 * size.0 as usize * size.1 as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        draw(&root).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    encode_png(&rgb, size)
}

/// The RGB pixels `rgb` (row by row from the top) as PNG, at the best compression.
fn encode_png(rgb: &[u8], (width, height): (u32, u32)) -> Result<Vec<u8>, String> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Best);
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(rgb).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())?;
    Ok(bytes)
}

/// How far an axis range reaches beyond its data (see [`padded_range`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Padding {
    /// The fraction of the data's span added at each end.
    pub fraction: f64,
    /// Around data of a single value v, the range reaches `lone · max(|v|, floor)` to each
    /// side (so that it is never empty).
    pub lone: f64,
    /// See `lone`.
    pub floor: f64,
}

/// The range of the finite `values`, widened as `padding` says; 0..1 when there are none.
pub fn padded_range(values: impl Iterator<Item = f64>, padding: Padding) -> Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return 0.0..1.0;
    }
    let pad = if hi > lo {
        padding.fraction * (hi - lo)
    } else {
        padding.lone * lo.abs().max(padding.floor)
    };
    (lo - pad)..(hi + pad)
}

/// A perceptually ordered colour map from dark blue (0) through white-ish to dark red (1),
/// for signed or two-sided quantities; `t` is clamped to [0, 1].
pub fn diverging(t: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [33.0, 102.0, 172.0]),
        (0.25, [103.0, 169.0, 207.0]),
        (0.5, [247.0, 247.0, 247.0]),
        (0.75, [239.0, 138.0, 98.0]),
        (1.0, [178.0, 24.0, 43.0]),
    ];
    interpolate(&STOPS, t)
}

/// A sequential colour map from dark (0) to bright (1), after viridis; `t` is clamped.
pub fn sequential(t: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [68.0, 1.0, 84.0]),
        (0.25, [59.0, 82.0, 139.0]),
        (0.5, [33.0, 145.0, 140.0]),
        (0.75, [94.0, 201.0, 98.0]),
        (1.0, [253.0, 231.0, 37.0]),
    ];
    interpolate(&STOPS, t)
}

fn interpolate(stops: &[(f64, [f64; 3])], t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let k = stops
        .windows(2)
        .position(|w| t <= w[1].0)
        .unwrap_or(stops.len() - 2);
    let (t0, c0) = stops[k];
    let (t1, c1) = stops[k + 1];
    let f = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
    let mix = |i: usize| (c0[i] + f * (c1[i] - c0[i])).round() as u8;
    RGBColor(mix(0), mix(1), mix(2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_maps_hit_their_ends() {
        assert_eq!(sequential(0.0), RGBColor(68, 1, 84));
        assert_eq!(sequential(1.0), RGBColor(253, 231, 37));
        assert_eq!(diverging(0.5), RGBColor(247, 247, 247));
        assert_eq!(diverging(-3.0), diverging(0.0));
        assert_eq!(sequential(f64::NAN), sequential(0.0));
    }

    #[test]
    fn padded_ranges_are_never_empty() {
        let padding = Padding {
            fraction: 0.05,
            lone: 0.5,
            floor: 1e-3,
        };
        // 5 % of the span 10 at each end.
        assert_eq!(padded_range([10.0, 20.0].into_iter(), padding), 9.5..20.5);
        // A lone value: half of |v| to each side, or of the floor near 0.
        assert_eq!(padded_range([4.0].into_iter(), padding), 2.0..6.0);
        assert_eq!(padded_range([0.0].into_iter(), padding), -5e-4..5e-4);
        assert_eq!(padded_range(std::iter::empty(), padding), 0.0..1.0);
    }
}
