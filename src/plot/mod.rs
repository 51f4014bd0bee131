//! Shared plotting set-up: a bundled font (so that figures need no system fonts), the
//! colour maps used across floecrack's PNG figures, axis ranges, and the in-memory PNG
//! rendering every figure goes through (the bytes are then written atomically by
//! [`crate::io::output::write_atomic`]).
//!
//! Drawing only, from data: [`figures`] (the floe pictures; entry point
//! [`figures::FloePicture::new`]), [`ramp`], [`gallery`], with [`raster`] and [`words`]
//! beneath them.

pub mod figures;
pub mod gallery;
pub mod ramp;
pub mod raster;
pub mod words;

use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, IntoDrawingArea, WHITE};
use plotters::style::{FontStyle, RGBColor, register_font};
use std::fmt::Display;
use std::ops::Range;
use std::sync::Once;

/// DejaVu Sans, bundled (licence in `assets/fonts/DejaVuSans-LICENSE.txt`).
const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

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

/// The largest magnitude an axis end may have. Plotters computes tick positions from the
/// range's span and magnitude; near f64::MAX the span overflows and with subnormal ends the
/// tick search never ends, so data beyond these bounds is clamped to them (the curve runs
/// along the panel's edge, the picture is still drawn).
pub const AXIS_LIMIT: f64 = 1e150;

/// The smallest relative span of a linear axis: a range narrower than this many times its
/// magnitude is widened as if it held a single value.
const MIN_RELATIVE_SPAN: f64 = 1e-9;

/// The most decades a logarithmic axis spans; smaller values are clamped to its bottom.
const MAX_DECADES: f64 = 12.0;

/// The range of the finite `values` (clamped to ±[`AXIS_LIMIT`]), widened as `padding`
/// says; 0..1 when there are none. The range is never empty, never subnormal and never
/// overflows.
pub fn padded_range(values: impl Iterator<Item = f64>, padding: Padding) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .map(|v| v.clamp(-AXIS_LIMIT, AXIS_LIMIT))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() || !hi.is_finite() {
        return 0.0..1.0;
    }
    let magnitude = lo.abs().max(hi.abs());
    let pad = if hi - lo > MIN_RELATIVE_SPAN * magnitude && hi - lo > 1.0 / AXIS_LIMIT {
        padding.fraction * (hi - lo)
    } else {
        padding.lone * magnitude.max(padding.floor)
    };
    (lo - pad)..(hi + pad)
}

/// A range for a logarithmic axis over the positive finite `values`: a factor 2 beyond each
/// end, at most twelve decades below the largest value and within
/// [1/[`AXIS_LIMIT`], [`AXIS_LIMIT`]]; (1e-6, 1) when there are none.
pub fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| *v > 0.0 && v.is_finite())
        .map(|v| v.clamp(1.0 / AXIS_LIMIT, AXIS_LIMIT))
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (1e-6, 1.0);
    }
    let lo = lo.max(hi * 10f64.powf(-MAX_DECADES));
    (lo / 2.0, hi * 2.0)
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

    #[test]
    fn extreme_data_gives_drawable_ranges() {
        let padding = Padding {
            fraction: 0.05,
            lone: 0.5,
            floor: 1e-3,
        };
        let drawable = |r: Range<f64>| {
            r.start.is_finite()
                && r.end.is_finite()
                && r.end > r.start
                && r.start.abs().max(r.end.abs()) <= 2.0 * AXIS_LIMIT
                && r.end - r.start >= 1e-3 * r.start.abs().max(r.end.abs()).min(1e-3)
        };
        for data in [
            vec![-1e308, 1e308],
            vec![f64::MAX],
            vec![1e-320, 2e-320],
            vec![5e-324],
            vec![1.0, 1.0 + 1e-15],
            vec![f64::NAN, f64::INFINITY, 3.0],
        ] {
            let r = padded_range(data.iter().copied(), padding);
            assert!(drawable(r.clone()), "{data:?} -> {r:?}");
        }
        for data in [
            vec![1e-320, 1.0],
            vec![1e307, 9e307],
            vec![5e-324],
            vec![0.0, -1.0],
        ] {
            let (lo, hi) = log_range(data.iter().copied());
            assert!(
                lo > 0.0 && hi.is_finite() && hi > lo,
                "{data:?} -> {lo}..{hi}"
            );
            assert!(lo >= 0.5 / AXIS_LIMIT && hi <= 2.0 * AXIS_LIMIT);
            assert!(
                (hi / lo).log10() <= MAX_DECADES + 0.61,
                "{data:?} -> {lo}..{hi}"
            );
        }
    }
}
