//! The 2D overlay, drawn on the CPU into the read-back frame: the text panel, labels pinned to
//! world points, the event banner under the panel, and the colour bar. Glyphs are rasterised with ab_glyph from the embedded
//! DejaVu fonts, so the text is the same on every adapter.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use image::RgbaImage;

use crate::scene::{Banner, Camera, ColorBar, Overlay};

static REGULAR: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static BOLD: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-Bold.ttf");

pub struct Fonts {
    regular: FontRef<'static>,
    bold: FontRef<'static>,
}

impl Fonts {
    pub fn load() -> Result<Self, super::RenderError> {
        let parse = |b: &'static [u8]| {
            FontRef::try_from_slice(b).map_err(|e| super::RenderError::Font(e.to_string()))
        };
        Ok(Self {
            regular: parse(REGULAR)?,
            bold: parse(BOLD)?,
        })
    }

    /// DejaVu Sans.
    pub fn regular(&self) -> &FontRef<'static> {
        &self.regular
    }

    /// DejaVu Sans Bold.
    pub fn bold(&self) -> &FontRef<'static> {
        &self.bold
    }
}

fn blend(img: &mut RgbaImage, x: i32, y: i32, rgb: [u8; 3], alpha: f32) {
    if x < 0 || y < 0 || x >= img.width() as i32 || y >= img.height() as i32 || alpha <= 0.0 {
        return;
    }
    let p = img.get_pixel_mut(x as u32, y as u32);
    let a = alpha.min(1.0);
    for k in 0..3 {
        p.0[k] = (p.0[k] as f32 * (1.0 - a) + rgb[k] as f32 * a).round() as u8;
    }
}

fn fill_rect(img: &mut RgbaImage, x0: i32, y0: i32, w: i32, h: i32, rgb: [u8; 3], alpha: f32) {
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            blend(img, x, y, rgb, alpha);
        }
    }
}

/// Width of `text` in pixels at `size_px`.
pub fn text_width(font: &FontRef<'_>, size_px: f32, text: &str) -> f32 {
    let f = font.as_scaled(PxScale::from(size_px));
    let mut w = 0.0;
    let mut last = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(prev) = last {
            w += f.kern(prev, id);
        }
        w += f.h_advance(id);
        last = Some(id);
    }
    w
}

/// Draws `text` with its top-left corner at `(x, y)`; `\t` jumps to the next tab stop.
#[allow(clippy::too_many_arguments)]
pub fn draw_text(
    img: &mut RgbaImage,
    font: &FontRef<'_>,
    size_px: f32,
    x: f32,
    y: f32,
    text: &str,
    rgb: [u8; 3],
    tab_px: &[f32],
) {
    let f = font.as_scaled(PxScale::from(size_px));
    let baseline = y + f.ascent();
    let mut pen = x;
    let mut last = None;
    let mut tab = 0;
    for c in text.chars() {
        if c == '\t' {
            pen = x + tab_px.get(tab).copied().unwrap_or(pen - x + size_px);
            tab += 1;
            last = None;
            continue;
        }
        let id = f.glyph_id(c);
        if let Some(prev) = last {
            pen += f.kern(prev, id);
        }
        let glyph =
            id.with_scale_and_position(PxScale::from(size_px), ab_glyph::point(pen, baseline));
        pen += f.h_advance(id);
        last = Some(id);
        if let Some(outline) = font.outline_glyph(glyph) {
            let b = outline.px_bounds();
            outline.draw(|gx, gy, cov| {
                blend(
                    img,
                    b.min.x as i32 + gx as i32,
                    b.min.y as i32 + gy as i32,
                    rgb,
                    cov,
                );
            });
        }
    }
}

/// Text with a dark halo, readable on any background.
#[allow(clippy::too_many_arguments)]
fn draw_text_halo(
    img: &mut RgbaImage,
    font: &FontRef<'_>,
    size: f32,
    x: f32,
    y: f32,
    text: &str,
    rgb: [u8; 3],
) {
    for (dx, dy) in [(-1.0, 0.0), (1.0, 0.0), (0.0, -1.0), (0.0, 1.0)] {
        draw_text(img, font, size, x + dx, y + dy, text, [0, 0, 0], &[]);
    }
    draw_text(img, font, size, x, y, text, rgb, &[]);
}

/// Frames shorter than this get no text (it would cover the picture): the colour bar only.
pub const SMALL_FRAME_PX: u32 = 240;

fn draw_bar_only(img: &mut RgbaImage, bar: &ColorBar) {
    let (w, h) = (img.width() as i32, img.height() as i32);
    let bar_w = (w / 40).max(3);
    let bar_h = h * 2 / 5;
    let (x0, y0) = (w - 2 * bar_w, h - bar_h - bar_w);
    let n = bar.samples.len().max(1);
    for row in 0..bar_h {
        let t = 1.0 - row as f32 / (bar_h - 1).max(1) as f32;
        let c = bar.samples[((t * (n - 1) as f32).round() as usize).min(n - 1)];
        fill_rect(img, x0, y0 + row, bar_w, 1, c, 1.0);
    }
}

/// Font size for a frame height: legible at 720p, still something at 144p.
pub fn font_px(height: u32) -> f32 {
    (height as f32 / 46.0).clamp(9.0, 40.0)
}

/// Draws the whole overlay onto a read-back frame.
pub fn draw_overlay(img: &mut RgbaImage, fonts: &Fonts, overlay: &Overlay, camera: &Camera) {
    let (w, h) = (img.width(), img.height());
    let size = font_px(h);
    if h < SMALL_FRAME_PX {
        // Too small for words: only the colour bar, without its labels, and the banner's strip.
        if let Some(bar) = &overlay.color_bar {
            draw_bar_only(img, bar);
        }
        if let Some(b) = &overlay.banner {
            fill_rect(img, 0, 0, w as i32, (h as i32 / 14).max(3), b.rgb, 1.0);
        }
        return;
    }
    for l in &overlay.labels {
        if let Some((px, py)) = camera.project(l.at_world, w, h) {
            let tw = text_width(&fonts.bold, size, &l.text);
            draw_text_halo(
                img,
                &fonts.bold,
                size,
                px - 0.5 * tw,
                py - size,
                &l.text,
                l.rgb,
            );
        }
    }
    let mut panel_bottom = 0.0;
    if !overlay.panel.is_empty() {
        let line_h = (size * 1.3).ceil();
        let pad = (size * 0.6).round();
        let tabs: Vec<f32> = [7.5, 12.5, 17.5, 22.0, 26.5, 31.0]
            .iter()
            .map(|t| t * size)
            .collect();
        let width = overlay
            .panel
            .iter()
            .map(|l| {
                let font = if l.bold { &fonts.bold } else { &fonts.regular };
                if l.text.contains('\t') {
                    tabs[tabs.len() - 1] + 4.0 * size
                } else {
                    text_width(font, size, &l.text)
                }
            })
            .fold(0.0f32, f32::max);
        let panel_h = line_h * overlay.panel.len() as f32 + 2.0 * pad;
        fill_rect(
            img,
            (pad * 0.5) as i32,
            (pad * 0.5) as i32,
            (width + 2.0 * pad) as i32,
            panel_h as i32,
            [18, 20, 24],
            0.72,
        );
        for (k, l) in overlay.panel.iter().enumerate() {
            let font = if l.bold { &fonts.bold } else { &fonts.regular };
            let y = pad * 0.5 + pad + k as f32 * line_h;
            draw_text(img, font, size, pad * 1.5, y, &l.text, l.rgb, &tabs);
        }
        panel_bottom = pad * 0.5 + panel_h;
    }
    if let Some(b) = &overlay.banner {
        draw_banner(img, fonts, size, panel_bottom, b);
    }
    if let Some(bar) = &overlay.color_bar {
        draw_color_bar(img, fonts, size, bar);
    }
}

/// The banner: an opaque strip in its colour, bold text, just under the panel.
fn draw_banner(img: &mut RgbaImage, fonts: &Fonts, size: f32, top: f32, b: &Banner) {
    let big = size * 1.25;
    let pad = (size * 0.6).round();
    let tw = text_width(&fonts.bold, big, &b.text);
    let strip_w = (tw + 2.0 * pad).min(img.width() as f32 - pad);
    let strip_h = (big * 1.6).ceil();
    let (x0, y0) = (pad * 0.5, top + pad * 0.5);
    fill_rect(
        img,
        x0 as i32,
        y0 as i32,
        strip_w as i32,
        strip_h as i32,
        b.rgb,
        1.0,
    );
    draw_text(
        img,
        &fonts.bold,
        big,
        x0 + pad,
        y0 + 0.3 * big,
        &b.text,
        b.text_rgb,
        &[],
    );
}

fn tick(v: f64) -> String {
    let a = v.abs();
    if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else if a >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.3}")
    }
}

fn draw_color_bar(img: &mut RgbaImage, fonts: &Fonts, size: f32, bar: &ColorBar) {
    let (w, h) = (img.width() as f32, img.height() as f32);
    let bar_w = (size * 1.1).round();
    let bar_h = (h * 0.42).round();
    let label_w = text_width(&fonts.regular, size, &tick(bar.max)).max(text_width(
        &fonts.regular,
        size,
        &tick(bar.min),
    ));
    let x0 = w - bar_w - label_w - 2.0 * size;
    let y0 = h - bar_h - 2.2 * size;
    let title_w = text_width(&fonts.bold, size, &bar.title);
    let box_x = (x0 - 0.6 * size).min(w - title_w - 1.2 * size);
    fill_rect(
        img,
        box_x as i32,
        (y0 - 2.0 * size) as i32,
        (w - box_x - 0.4 * size) as i32,
        (bar_h + 3.6 * size) as i32,
        [18, 20, 24],
        0.72,
    );
    draw_text(
        img,
        &fonts.bold,
        size,
        box_x + 0.5 * size,
        y0 - 1.7 * size,
        &bar.title,
        [255, 255, 255],
        &[],
    );
    let n = bar.samples.len().max(1);
    for row in 0..bar_h as i32 {
        let t = 1.0 - row as f32 / (bar_h - 1.0).max(1.0);
        let c = bar.samples[((t * (n - 1) as f32).round() as usize).min(n - 1)];
        fill_rect(img, x0 as i32, y0 as i32 + row, bar_w as i32, 1, c, 1.0);
    }
    for k in 0..=4 {
        let t = k as f64 / 4.0;
        let v = bar.min + (bar.max - bar.min) * t;
        let y = y0 + bar_h * (1.0 - t as f32);
        fill_rect(
            img,
            (x0 + bar_w) as i32,
            y as i32,
            (0.4 * size) as i32,
            1,
            [255, 255, 255],
            1.0,
        );
        draw_text(
            img,
            &fonts.regular,
            size,
            x0 + bar_w + 0.6 * size,
            y - 0.55 * size,
            &tick(v),
            [255, 255, 255],
            &[],
        );
    }
}
