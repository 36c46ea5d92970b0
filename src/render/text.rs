//! The 2D overlay, drawn on the CPU into the read-back frame: the text panel, labels pinned to
//! world points, the event banner under the panel, the colour bar, the captions (lower-thirds,
//! [`draw_captions`]) and the title and end cards ([`draw_card`]). Glyphs are rasterised with ab_glyph from the embedded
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
        let shown: Vec<_> = overlay.captions.iter().collect();
        draw_captions(img, fonts, &shown, None);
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
    // What the captions keep clear of: the panel and the banner.
    let mut obstacles: Vec<[f32; 4]> = Vec::new();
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
        obstacles.push([pad * 0.5, pad * 0.5, width + 2.0 * pad, panel_h]);
    }
    if let Some(b) = &overlay.banner {
        obstacles.push(draw_banner(img, fonts, size, panel_bottom, b));
    }
    if let Some(bar) = &overlay.color_bar {
        draw_color_bar(img, fonts, size, bar);
    }
    let shown: Vec<_> = overlay.captions.iter().collect();
    draw_captions_clear_of(img, fonts, &shown, overlay.color_bar.as_ref(), &obstacles);
}

/// The banner: an opaque strip in its colour, bold text, just under the panel.
/// Returns the strip's `(x, y, width, height)`.
fn draw_banner(img: &mut RgbaImage, fonts: &Fonts, size: f32, top: f32, b: &Banner) -> [f32; 4] {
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
    [x0, y0, strip_w, strip_h]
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

/// The colour bar's left edge `box_x` and the bar's left edge `x0` (px).
fn color_bar_left(fonts: &Fonts, size: f32, bar: &ColorBar, w: f32) -> (f32, f32) {
    let bar_w = (size * 1.1).round();
    let label_w = text_width(&fonts.regular, size, &tick(bar.max)).max(text_width(
        &fonts.regular,
        size,
        &tick(bar.min),
    ));
    let x0 = w - bar_w - label_w - 2.0 * size;
    let title_w = text_width(&fonts.bold, size, &bar.title);
    ((x0 - 0.6 * size).min(w - title_w - 1.2 * size), x0)
}

fn draw_color_bar(img: &mut RgbaImage, fonts: &Fonts, size: f32, bar: &ColorBar) {
    let (w, h) = (img.width() as f32, img.height() as f32);
    let bar_w = (size * 1.1).round();
    let bar_h = (h * 0.42).round();
    let (box_x, x0) = color_bar_left(fonts, size, bar, w);
    let y0 = h - bar_h - 2.2 * size;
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

/// sRGB of a caption's strip (drawn at [`CAPTION_STRIP_ALPHA`]) and of its text.
pub const CAPTION_STRIP_SRGB: [u8; 3] = [18, 20, 24];
pub const CAPTION_STRIP_ALPHA: f32 = 0.72;
pub const CAPTION_TEXT_SRGB: [u8; 3] = [255, 255, 255];

/// A caption's strip on a `w` x `h` frame: `(x, y, width, height)` in pixels, and the font
/// size its text is drawn at. Lower thirds stack upwards from the bottom edge by row, the top
/// strip downwards from the top edge; lower-right strips end left of the colour bar
/// (`bar_left_px`, the frame's width without one). Text too wide for the room is drawn
/// smaller, down to 0.6 of the size, then cut with an ellipsis.
pub fn caption_rect(
    fonts: &Fonts,
    w: f32,
    h: f32,
    bar_left_px: f32,
    c: &crate::scene::captions::TimedCaption,
) -> ([f32; 4], f32, String) {
    use crate::scenario::video::CaptionPosition as P;
    let size = font_px(h as u32) * 1.2;
    let pad = (size * 0.5).round();
    let margin = (h * 0.04).round().max(2.0);
    let room = match c.position {
        P::LowerRight => bar_left_px - 2.0 * margin,
        _ => w - 2.0 * margin,
    }
    .max(4.0 * size);
    let full = text_width(&fonts.bold, size, &c.text);
    let mut px = size;
    let mut text = c.text.clone();
    if full + 2.0 * pad > room {
        px = (size * (room - 2.0 * pad) / full).max(0.6 * size);
        let chars: Vec<char> = c.text.chars().collect();
        let mut n = chars.len();
        while n > 1 && text_width(&fonts.bold, px, &text) + 2.0 * pad > room {
            n -= 1;
            let kept: String = chars[..n].iter().collect();
            text = format!("{}\u{2026}", kept.trim_end());
        }
    }
    let tw = text_width(&fonts.bold, px, &text);
    let sw = (tw + 2.0 * pad).min(room);
    let sh = (size * 1.6).ceil();
    let step = sh + (0.3 * size).round();
    let x = match c.position {
        P::LowerLeft => margin,
        P::LowerCentre | P::Top => 0.5 * (w - sw),
        P::LowerRight => bar_left_px - margin - sw,
    };
    let y = match c.position {
        P::Top => margin + c.row as f32 * step,
        _ => h - margin - sh - c.row as f32 * step,
    };
    ([x.round(), y.round(), sw.round(), sh], px, text)
}

/// Draws the captions shown on a frame: each a translucent dark strip with bold white text.
/// Frames under [`SMALL_FRAME_PX`] get the strips without words. `bar` is the frame's colour
/// bar, which lower-right captions keep clear of.
pub fn draw_captions(
    img: &mut RgbaImage,
    fonts: &Fonts,
    captions: &[&crate::scene::captions::TimedCaption],
    bar: Option<&ColorBar>,
) {
    draw_captions_clear_of(img, fonts, captions, bar, &[]);
}

fn intersects(a: &[f32; 4], b: &[f32; 4]) -> bool {
    a[0] < b[0] + b[2] && b[0] < a[0] + a[2] && a[1] < b[1] + b[3] && b[1] < a[1] + a[3]
}

/// Where each caption is drawn: [`caption_rect`], then, where the strip would cover one
/// already placed or one of `obstacles` (the panel, the banner), slid right of what it covers
/// when it fits there, else moved a row further from its edge; the same rule as the layout's,
/// in pixels, since strips at two positions can meet when their texts are long.
pub fn placed_caption_rects(
    fonts: &Fonts,
    w: f32,
    h: f32,
    bar_left_px: f32,
    captions: &[&crate::scene::captions::TimedCaption],
    obstacles: &[[f32; 4]],
) -> Vec<([f32; 4], f32, String)> {
    let margin = (h * 0.04).round().max(2.0);
    let mut placed: Vec<([f32; 4], f32, String)> = Vec::with_capacity(captions.len());
    for c in captions {
        let mut c = (*c).clone();
        let mut r = caption_rect(fonts, w, h, bar_left_px, &c);
        for _ in 0..8 {
            let hit = obstacles
                .iter()
                .chain(placed.iter().map(|p| &p.0))
                .filter(|o| intersects(&r.0, o))
                .map(|o| o[0] + o[2])
                .fold(None, |m: Option<f32>, v| Some(m.map_or(v, |m| m.max(v))));
            let Some(right) = hit else { break };
            let slid = [right + margin, r.0[1], r.0[2], r.0[3]];
            let clear = slid[0] + slid[2] <= w - margin
                && !obstacles
                    .iter()
                    .chain(placed.iter().map(|p| &p.0))
                    .any(|o| intersects(&slid, o));
            if clear {
                r.0 = slid;
                break;
            }
            c.row += 1;
            r = caption_rect(fonts, w, h, bar_left_px, &c);
        }
        placed.push(r);
    }
    placed
}

fn draw_captions_clear_of(
    img: &mut RgbaImage,
    fonts: &Fonts,
    captions: &[&crate::scene::captions::TimedCaption],
    bar: Option<&ColorBar>,
    obstacles: &[[f32; 4]],
) {
    let (w, h) = (img.width() as f32, img.height() as f32);
    let bar_left = bar.map_or(w, |b| color_bar_left(fonts, font_px(h as u32), b, w).0);
    for ([x, y, sw, sh], px, text) in
        placed_caption_rects(fonts, w, h, bar_left, captions, obstacles)
    {
        fill_rect(
            img,
            x as i32,
            y as i32,
            sw as i32,
            sh as i32,
            CAPTION_STRIP_SRGB,
            CAPTION_STRIP_ALPHA,
        );
        if img.height() >= SMALL_FRAME_PX {
            let tw = text_width(&fonts.bold, px, &text);
            draw_text(
                img,
                &fonts.bold,
                px,
                x + 0.5 * (sw - tw),
                y + 0.5 * (sh - px * 1.15),
                &text,
                CAPTION_TEXT_SRGB,
                &[],
            );
        }
    }
}

/// Draws a title or end card over a frame: the frame darkened to [`CAPTION_STRIP_SRGB`] at
/// 0.88, the title large and centred a little above the middle, the subtitle lines below.
pub fn draw_card(img: &mut RgbaImage, fonts: &Fonts, card: &crate::scenario::video::Card) {
    let (w, h) = (img.width() as f32, img.height() as f32);
    fill_rect(img, 0, 0, w as i32, h as i32, CAPTION_STRIP_SRGB, 0.88);
    if img.height() < SMALL_FRAME_PX {
        return;
    }
    let size = font_px(h as u32);
    let fit = |font: &FontRef<'_>, want: f32, text: &str| {
        let tw = text_width(font, want, text);
        if tw > 0.9 * w {
            want * 0.9 * w / tw
        } else {
            want
        }
    };
    let big = fit(&fonts.bold, size * 2.6, &card.title);
    let tw = text_width(&fonts.bold, big, &card.title);
    let mut y = 0.40 * h - big;
    draw_text(
        img,
        &fonts.bold,
        big,
        0.5 * (w - tw),
        y,
        &card.title,
        CAPTION_TEXT_SRGB,
        &[],
    );
    y += big * 1.8;
    for line in &card.subtitle {
        let px = fit(&fonts.regular, size * 1.3, line);
        let lw = text_width(&fonts.regular, px, line);
        draw_text(
            img,
            &fonts.regular,
            px,
            0.5 * (w - lw),
            y,
            line,
            [205, 210, 218],
            &[],
        );
        y += px * 1.6;
    }
}
