//! Shared plotting set-up: a bundled font (so that figures need no system fonts) and the
//! colour maps used across floecrack's PNG figures.

use plotters::style::{FontStyle, RGBColor, register_font};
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
}
