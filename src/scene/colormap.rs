//! Perceptual colour maps (viridis default; magma, inferno, plasma, cividis) and what a colour
//! encodes: which solver quantity, in which unit, over which fixed range.
//!
//! Viridis, magma, inferno and plasma are the matplotlib maps sampled at 11 evenly spaced stops
//! (the values d3-scale-chromatic publishes), interpolated linearly in sRGB, which keeps them
//! perceptually ordered to within what an 8-bit video shows. The cividis stops are an
//! approximation read off its published end points and mid-tones (not byte-exact).

use crate::physics::WheelResult;
use crate::scenario::settings::{ColorBy, Colormap};

const VIRIDIS: [u32; 11] = [
    0x440154, 0x482475, 0x414487, 0x355f8d, 0x2a788e, 0x21918c, 0x22a884, 0x44bf70, 0x7ad151,
    0xbddf26, 0xfde725,
];
const MAGMA: [u32; 11] = [
    0x000004, 0x140e36, 0x3b0f70, 0x641a80, 0x8c2981, 0xb73779, 0xde4968, 0xf7705c, 0xfe9f6d,
    0xfecf92, 0xfcfdbf,
];
const INFERNO: [u32; 11] = [
    0x000004, 0x160b39, 0x420a68, 0x6a176e, 0x932667, 0xbc3754, 0xdd513a, 0xf37819, 0xfca50a,
    0xf6d746, 0xfcffa4,
];
const PLASMA: [u32; 11] = [
    0x0d0887, 0x41049d, 0x6a00a8, 0x8f0da4, 0xb12a90, 0xcc4778, 0xe16462, 0xf2844b, 0xfca636,
    0xfcce25, 0xf0f921,
];
const CIVIDIS: [u32; 11] = [
    0x00224e, 0x123570, 0x3b496c, 0x575d6d, 0x707173, 0x8a8779, 0xa59c74, 0xc3b369, 0xe1cc55,
    0xfee838, 0xffea46,
];

fn stops(map: Colormap) -> &'static [u32; 11] {
    match map {
        Colormap::Viridis => &VIRIDIS,
        Colormap::Magma => &MAGMA,
        Colormap::Inferno => &INFERNO,
        Colormap::Plasma => &PLASMA,
        Colormap::Cividis => &CIVIDIS,
    }
}

/// The map's sRGB colour at `t` in 0..1 (clamped; NaN reads as 0).
pub(crate) fn srgb(map: Colormap, t: f64) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let s = stops(map);
    let x = t * (s.len() - 1) as f64;
    let i = (x.floor() as usize).min(s.len() - 2);
    let f = x - i as f64;
    let ch = |c: u32, k: u32| ((c >> (16 - 8 * k)) & 0xff) as f64;
    [0, 1, 2].map(|k| {
        let v = ch(s[i], k) * (1.0 - f) + ch(s[i + 1], k) * f;
        v.round() as u8
    })
}

/// sRGB byte to linear, for vertex colours (the render target does the inverse).
pub(crate) fn srgb_to_linear(c: [u8; 3]) -> [f32; 3] {
    c.map(|v| {
        let v = v as f32 / 255.0;
        if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    })
}

/// Linear to sRGB byte, the render target's own conversion (the inverse of
/// [`srgb_to_linear`]), for tests that predict a stored colour.
#[cfg(test)]
pub(crate) fn linear_to_srgb(c: [f32; 3]) -> [u8; 3] {
    c.map(|v| {
        let s = if v <= 0.003_130_8 {
            12.92 * v
        } else {
            1.055 * v.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0).round() as u8
    })
}

/// The map position (0..1) whose colour has the nearest chromaticity to `rgb`: a way to read
/// back what a lit, shaded pixel encodes, used by the pixel tests.
pub fn position_of(map: Colormap, rgb: [u8; 3]) -> f64 {
    let chroma = |c: [u8; 3]| {
        let s = (c[0] as f64 + c[1] as f64 + c[2] as f64).max(1.0);
        [c[0] as f64 / s, c[1] as f64 / s]
    };
    let target = chroma(rgb);
    (0..=200)
        .map(|k| k as f64 / 200.0)
        .min_by(|a, b| {
            let d = |t: f64| {
                let c = chroma(srgb(map, t));
                (c[0] - target[0]).powi(2) + (c[1] - target[1]).powi(2)
            };
            d(*a).total_cmp(&d(*b))
        })
        .unwrap_or(0.0)
}

/// What a wheel's colour shows: the quantity, its unit for the colour bar, and its value.
pub fn quantity(color_by: ColorBy) -> (&'static str, &'static str, f64) {
    // (label, unit, scale from SI to the unit shown)
    match color_by {
        ColorBy::RollingResistanceN => ("rolling resistance R_x", "kN", 1e-3),
        ColorBy::RollingResistanceCoefficient => ("rolling resistance coefficient f", "-", 1.0),
        ColorBy::SinkageM => ("sinkage z0", "mm", 1e3),
        ColorBy::GroundPressurePa => ("ground pressure p_gr", "kPa", 1e-3),
    }
}

/// The wheel's value of `color_by`, in SI.
pub(crate) fn wheel_value(color_by: ColorBy, wheel: &WheelResult) -> f64 {
    let t = &wheel.tire;
    match color_by {
        ColorBy::RollingResistanceN => t.rolling_resistance_n,
        ColorBy::RollingResistanceCoefficient => t.rolling_resistance_coefficient,
        ColorBy::SinkageM => t.sinkage_m,
        ColorBy::GroundPressurePa => t.ground_pressure_pa,
    }
}

/// A fixed value range (SI) mapped onto the colour map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColorScale {
    /// The quantity the colours show.
    pub color_by: ColorBy,
    /// The colour map.
    pub map: Colormap,
    /// The value (SI unit of `color_by`) drawn at the map's start; finite, below `max_si`.
    pub min_si: f64,
    /// The value (SI unit of `color_by`) drawn at the map's end; finite, above `min_si`.
    pub max_si: f64,
}

impl ColorScale {
    /// A scale over `[min, max]`; a degenerate or reversed range is widened so that every
    /// value still maps to a finite position.
    pub fn new(color_by: ColorBy, map: Colormap, min_si: f64, max_si: f64) -> Self {
        let (lo, hi) = if min_si.is_finite() && max_si.is_finite() && max_si > min_si {
            (min_si, max_si)
        } else {
            let c = if min_si.is_finite() { min_si } else { 0.0 };
            let pad = (c.abs() * 0.05).max(1e-9);
            (c - pad, c + pad)
        };
        Self {
            color_by,
            map,
            min_si: lo,
            max_si: hi,
        }
    }

    /// Where `value_si` falls on the map, 0 at `min_si` to 1 at `max_si`, clamped to 0..1.
    pub fn position(&self, value_si: f64) -> f64 {
        ((value_si - self.min_si) / (self.max_si - self.min_si)).clamp(0.0, 1.0)
    }

    pub(crate) fn srgb(&self, value_si: f64) -> [u8; 3] {
        srgb(self.map, self.position(value_si))
    }

    /// The colour of `value_si`, linear RGB in 0..1 (for vertex colours).
    pub fn linear(&self, value_si: f64) -> [f32; 3] {
        srgb_to_linear(self.srgb(value_si))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_ends_are_matplotlibs() {
        assert_eq!(srgb(Colormap::Viridis, 0.0), [0x44, 0x01, 0x54]);
        assert_eq!(srgb(Colormap::Viridis, 1.0), [0xfd, 0xe7, 0x25]);
        assert_eq!(srgb(Colormap::Viridis, f64::NAN), [0x44, 0x01, 0x54]);
    }

    #[test]
    fn viridis_lightness_increases() {
        let luma = |c: [u8; 3]| 0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64;
        let mut last = -1.0;
        for k in 0..=20 {
            let l = luma(srgb(Colormap::Viridis, k as f64 / 20.0));
            assert!(l > last, "luma not increasing at {k}");
            last = l;
        }
    }

    #[test]
    fn position_of_inverts_the_map_under_dimming() {
        for t in [0.1, 0.4, 0.8] {
            let c = srgb(Colormap::Viridis, t).map(|v| (v as f64 * 0.7) as u8);
            let back = position_of(Colormap::Viridis, c);
            assert!((back - t).abs() < 0.08, "{t} -> {back}");
        }
    }

    #[test]
    fn degenerate_range_is_widened() {
        let s = ColorScale::new(ColorBy::SinkageM, Colormap::Viridis, 0.08, 0.08);
        assert!(s.max_si > s.min_si);
        assert!((s.position(0.08) - 0.5).abs() < 1e-9);
    }
}
