//! Plotters setup shared by every figure: the embedded DejaVu fonts, the figure size, the PNG
//! (drawn into an RGB buffer, encoded by `image`) and the SVG.
//!
//! A figure implements [`Plot`] once, generic over the plotters backend, and draws itself at a
//! [`Scale`]: the SVG at 1 (1200 x 750 px), the PNG at `PNG_SCALE` (2400 x 1500 px, print
//! resolution), so both show the same layout. Fonts come from the binary, never from the system,
//! so the same figure comes out on every machine.

use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontStyle, RGBColor, TextStyle};

use super::FigureError;

/// Logical figure size (SVG pixels).
pub const SIZE_PX: (u32, u32) = (1200, 750);
/// The PNG is drawn at this multiple of [`SIZE_PX`].
pub(crate) const PNG_SCALE: f64 = 2.0;
/// The PNG is anti-aliased by drawing it this many times larger again in each direction and
/// averaging each `SUPERSAMPLE x SUPERSAMPLE` block of pixels into one (a box filter, exact
/// area coverage for an integer factor). plotters' bitmap backend draws lines and shapes
/// without anti-aliasing; the text it draws is anti-aliased already and stays so.
pub(crate) const SUPERSAMPLE: u32 = 2;

/// The font family name the embedded fonts are registered under. `sans-serif` so that an SVG
/// viewer without DejaVu falls back to a similar face.
pub(crate) const FONT: &str = "sans-serif";

static REGULAR: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
static BOLD: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans-Bold.ttf");

/// Registers the embedded fonts with plotters (once per process).
pub(crate) fn ensure_fonts() -> Result<(), FigureError> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, REGULAR)
            .map_err(|_| "embedded DejaVuSans.ttf is not a valid font".to_string())?;
        plotters::style::register_font(FONT, FontStyle::Bold, BOLD)
            .map_err(|_| "embedded DejaVuSans-Bold.ttf is not a valid font".to_string())
    })
    .clone()
    .map_err(FigureError::Draw)
}

/// How much bigger than the logical size a figure is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale(pub f64);

impl Scale {
    /// A length in logical pixels, scaled, as plotters wants it.
    pub fn px(self, logical: f64) -> u32 {
        (logical * self.0).round().max(1.0) as u32
    }

    pub(crate) fn font(self, logical_size: f64) -> TextStyle<'static> {
        (FONT, logical_size * self.0).into_font().into()
    }

    pub(crate) fn bold(self, logical_size: f64) -> TextStyle<'static> {
        (FONT, logical_size * self.0, FontStyle::Bold)
            .into_font()
            .into()
    }

    /// A line style of `logical_width` logical pixels, scaled.
    pub fn stroke(self, color: RGBColor, logical_width: f64) -> ShapeStyle {
        color.stroke_width(self.px(logical_width))
    }
}

/// A figure that can draw itself on any plotters backend.
pub trait Plot {
    /// Draws the figure on `root`, its sizes multiplied by `scale`.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        scale: Scale,
    ) -> Result<(), FigureError>;
}

/// Turns a plotters error into ours.
pub(crate) fn draw_err<E: std::error::Error + Send + Sync>(
    e: plotters::drawing::DrawingAreaErrorKind<E>,
) -> FigureError {
    FigureError::Draw(e.to_string())
}

/// Draws `plot` into an RGB buffer at print resolution, anti-aliased (drawn at
/// [`SUPERSAMPLE`] times the size and box-filtered down), and encodes it as PNG.
pub(crate) fn to_png(plot: &impl Plot) -> Result<Vec<u8>, FigureError> {
    to_png_at(plot, PNG_SCALE, SUPERSAMPLE)
}

/// [`to_png`] at `scale` times [`SIZE_PX`], drawn at `supersample` times that and filtered down
/// (1: not anti-aliased beyond the text). A heat map (axis-aligned flat cells, which gain
/// nothing from either) is drawn at the logical size without supersampling: a sixteenth of the
/// pixels of a print figure, for maps a sweep writes four of.
pub(crate) fn to_png_at(
    plot: &impl Plot,
    scale: f64,
    supersample: u32,
) -> Result<Vec<u8>, FigureError> {
    ensure_fonts()?;
    let k = supersample.max(1);
    let out = Scale(scale);
    let (w, h) = (out.px(SIZE_PX.0 as f64), out.px(SIZE_PX.1 as f64));
    let big = Scale(scale * k as f64);
    let (bw, bh) = (w * k, h * k);
    // Starts white: no `fill` pass over the supersampled buffer.
    let mut rgb = vec![255u8; (bw as usize) * (bh as usize) * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (bw, bh)).into_drawing_area();
        plot.draw(&root, big)?;
        root.present().map_err(draw_err)?;
    }
    let small = downsample(rgb, bw, bh, k)?;
    encode_png(&small, w, h)
}

/// Averages each `k x k` block of an RGB8 image (`w x h`, both multiples of `k`) into one
/// pixel (in sRGB values, as plotters blends). `image`'s thumbnail filter does exactly this for
/// an integer factor (each source pixel counts once, in one target pixel). It is called through
/// the non-generic `DynamicImage` method so that it runs as compiled in `image` (optimised even
/// in a debug build of this crate; a generic call or a loop here takes seconds unoptimised).
pub(crate) fn downsample(rgb: Vec<u8>, w: u32, h: u32, k: u32) -> Result<Vec<u8>, FigureError> {
    if k == 1 {
        return Ok(rgb);
    }
    let img = image::RgbImage::from_raw(w, h, rgb)
        .ok_or_else(|| FigureError::Png(format!("a {w}x{h} buffer of the wrong size")))?;
    Ok(image::DynamicImage::ImageRgb8(img)
        .thumbnail_exact(w / k, h / k)
        .into_rgb8()
        .into_raw())
}

/// Encodes an RGB8 buffer with `image` (fast compression: the figure is mostly flat colour).
pub(crate) fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, FigureError> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::ImageEncoder;
    let mut out = Vec::new();
    PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Adaptive)
        .write_image(rgb, w, h, image::ExtendedColorType::Rgb8)
        .map_err(|e| FigureError::Png(e.to_string()))?;
    Ok(out)
}

/// Draws `plot` as an SVG document at the logical size.
pub fn to_svg(plot: &impl Plot) -> Result<String, FigureError> {
    ensure_fonts()?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE_PX).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        plot.draw(&root, Scale(1.0))?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// Colours (Okabe-Ito, safe for colour-blind readers), one per wheel in `WheelId` order.
pub const WHEEL_COLORS: [RGBColor; 4] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(213, 94, 0),
];
/// Front and rear tire curves.
pub(crate) const TIRE_COLORS: [RGBColor; 2] = [RGBColor(0, 114, 178), RGBColor(0, 158, 115)];
pub(crate) const SECOND_COLOR: RGBColor = RGBColor(204, 121, 167);
pub(crate) const REFERENCE_COLOR: RGBColor = RGBColor(0, 0, 0);
pub(crate) const GRID_COLOR: RGBColor = RGBColor(225, 225, 225);
pub(crate) const LIFT_OFF_FILL: RGBColor = RGBColor(255, 214, 102);
pub(crate) const ROLLOVER_FILL: RGBColor = RGBColor(235, 87, 87);
pub(crate) const IMMOBILISED_FILL: RGBColor = RGBColor(150, 150, 150);
pub(crate) const TEXT_COLOR: RGBColor = RGBColor(30, 30, 30);

/// How a legend entry is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Swatch {
    /// A solid line.
    Line(RGBColor),
    /// A dashed line.
    Dashed(RGBColor),
    /// A filled band with this opacity.
    Band(RGBColor, f64),
    /// A point marker.
    Marker(RGBColor),
}

/// Splits `root` into a title strip, the plot body and a legend column on the right, and draws
/// the title, the subtitle and the legend. Returns the body.
pub fn frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    scale: Scale,
    title: &str,
    subtitle: &str,
    legend: &[(Swatch, String)],
) -> Result<DrawingArea<DB, Shift>, FigureError> {
    let sub_lines: Vec<&str> = subtitle.lines().collect();
    let head_h = 52.0 + 18.0 * sub_lines.len() as f64;
    let (head, rest) = root.split_vertically(scale.px(head_h));
    let (w, _) = head.dim_in_pixel();
    let title_style = scale
        .bold(22.0)
        .color(&TEXT_COLOR)
        .pos(Pos::new(HPos::Center, VPos::Top));
    head.draw_text(title, &title_style, ((w / 2) as i32, scale.px(12.0) as i32))
        .map_err(draw_err)?;
    let sub_style = scale
        .font(14.0)
        .color(&RGBColor(90, 90, 90))
        .pos(Pos::new(HPos::Center, VPos::Top));
    for (i, line) in sub_lines.iter().enumerate() {
        let y = scale.px(44.0 + 18.0 * i as f64) as i32;
        head.draw_text(line, &sub_style, ((w / 2) as i32, y))
            .map_err(draw_err)?;
    }
    let (rw, _) = rest.dim_in_pixel();
    let legend_w = scale.px(250.0);
    let (body, side) = rest.split_horizontally(rw.saturating_sub(legend_w));
    draw_legend(&side, scale, legend)?;
    Ok(body)
}

/// A chart of one quantity against route distance, stacked with others in a column (the route
/// and plan figures): `x` metres by `y`, the axis text "route distance (m)" only on the panel
/// that shows it (`with_x_desc`), four y labels, the figures' grid and ticks.
pub(crate) fn distance_panel<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    s: Scale,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    with_x_desc: bool,
    y_desc: &str,
) -> Result<
    ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    FigureError,
> {
    let mut chart = ChartBuilder::on(area)
        .margin(s.px(4.0))
        .x_label_area_size(s.px(if with_x_desc { 40.0 } else { 18.0 }))
        .y_label_area_size(s.px(70.0))
        .build_cartesian_2d(x, y)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(if with_x_desc {
            "route distance (m)"
        } else {
            ""
        })
        .y_desc(y_desc)
        .y_labels(4)
        .label_style(s.font(11.0))
        .axis_desc_style(s.font(12.0))
        .bold_line_style(GRID_COLOR.stroke_width(s.px(1.0)))
        .light_line_style(TRANSPARENT)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .axis_style(BLACK.stroke_width(s.px(1.0)))
        .draw()
        .map_err(draw_err)?;
    Ok(chart)
}

/// One legend entry per row, top down, in the given column. A label too wide for the column
/// is wrapped at spaces onto further lines under it.
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scale: Scale,
    entries: &[(Swatch, String)],
) -> Result<(), FigureError> {
    let row = scale.px(26.0) as i32;
    let line = scale.px(18.0) as i32;
    let x0 = scale.px(8.0) as i32;
    let sw = scale.px(34.0) as i32;
    let top = scale.px(30.0) as i32;
    let text = scale
        .font(14.0)
        .color(&TEXT_COLOR)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let text_x = x0 + sw + scale.px(8.0) as i32;
    let room = (area.dim_in_pixel().0 as i32 - text_x - scale.px(6.0) as i32).max(1) as u32;
    let mut y = top;
    for (swatch, label) in entries {
        let thick = scale.px(3.0);
        match *swatch {
            Swatch::Line(c) => area.draw(&PathElement::new(
                vec![(x0, y), (x0 + sw, y)],
                c.stroke_width(thick),
            )),
            Swatch::Dashed(c) => area
                .draw(&PathElement::new(
                    vec![(x0, y), (x0 + sw * 2 / 5, y)],
                    c.stroke_width(thick),
                ))
                .and_then(|_| {
                    area.draw(&PathElement::new(
                        vec![(x0 + sw * 3 / 5, y), (x0 + sw, y)],
                        c.stroke_width(thick),
                    ))
                }),
            Swatch::Band(c, alpha) => area.draw(&Rectangle::new(
                [(x0, y - row / 3), (x0 + sw, y + row / 3)],
                c.mix(alpha).filled(),
            )),
            Swatch::Marker(c) => area.draw(&Circle::new(
                (x0 + sw / 2, y),
                scale.px(5.0),
                c.stroke_width(scale.px(2.0)),
            )),
        }
        .map_err(draw_err)?;
        let fits = |s: &str| {
            area.estimate_text_size(s, &text)
                .map_or(true, |(w, _)| w <= room)
        };
        let lines = wrap(label, fits);
        for (i, l) in lines.iter().enumerate() {
            area.draw_text(l, &text, (text_x, y + i as i32 * line))
                .map_err(draw_err)?;
        }
        y += row + (lines.len().max(1) as i32 - 1) * line;
    }
    Ok(())
}

/// Splits `label` at spaces into lines that each `fits` (a single word too long stays whole).
fn wrap(label: &str, fits: impl Fn(&str) -> bool) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in label.split(' ') {
        match lines.last_mut() {
            Some(last) if fits(&format!("{last} {word}")) => {
                last.push(' ');
                last.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// A tick label: at most three decimals, no trailing zeros (`5`, `0.15`, `-15`).
pub(crate) fn tick(v: &f64) -> String {
    crate::units::num::trim_decimals(*v, 3)
}

/// Axis ranges with a little room: `[lo, hi]` padded by `pad` of the span, and never empty.
pub(crate) fn padded(lo: f64, hi: f64, pad: f64) -> (f64, f64) {
    let span = hi - lo;
    if !(span.is_finite()) || span <= 0.0 {
        let m = if lo.is_finite() {
            lo.abs().max(1.0)
        } else {
            1.0
        };
        return (lo - 0.5 * m, lo + 0.5 * m);
    }
    (lo - pad * span, hi + pad * span)
}

/// The half-open runs of `true` in `flags`, as index ranges `[first, last]`.
pub fn runs(flags: &[bool]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, &f) in flags.iter().enumerate() {
        match (f, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push((s, i - 1));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, flags.len() - 1));
    }
    out
}

/// The x extent of run `[a, b]` of samples `xs`: out to halfway towards the neighbours, so a
/// single flagged sample still shows as a band.
pub(crate) fn run_extent(xs: &[f64], (a, b): (usize, usize)) -> (f64, f64) {
    let half = |i: usize, j: usize| 0.5 * (xs[i] + xs[j]);
    let lo = if a > 0 { half(a - 1, a) } else { xs[a] };
    let hi = if b + 1 < xs.len() {
        half(b, b + 1)
    } else {
        xs[b]
    };
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_find_every_stretch() {
        let f = [true, true, false, false, true, false, true];
        assert_eq!(runs(&f), vec![(0, 1), (4, 4), (6, 6)]);
        assert!(runs(&[false, false]).is_empty());
    }

    #[test]
    fn run_extent_reaches_halfway_to_neighbours() {
        let xs = [0.0, 1.0, 2.0, 3.0];
        assert_eq!(run_extent(&xs, (1, 2)), (0.5, 2.5));
        assert_eq!(run_extent(&xs, (0, 3)), (0.0, 3.0));
    }

    #[test]
    fn padded_never_gives_an_empty_range() {
        let (a, b) = padded(2.0, 2.0, 0.05);
        assert!(b > a);
        assert_eq!(padded(0.0, 10.0, 0.1), (-1.0, 11.0));
    }

    #[test]
    fn downsampling_averages_each_block() {
        // 4x2 image, k = 2: a white block and a half-black block.
        let w = [255u8; 3];
        let b = [0u8; 3];
        let img: Vec<u8> = [w, w, b, w, w, w, b, w].concat();
        let half = downsample(img.clone(), 4, 2, 2).unwrap();
        assert_eq!(half.len(), 6);
        assert_eq!(&half[..3], &[255, 255, 255]);
        assert!(half[3..].iter().all(|&v| v == 127 || v == 128), "{half:?}");
        // k = 1 is the identity.
        assert_eq!(downsample(img.clone(), 4, 2, 1).unwrap(), img);
        // A 3x3 block with one black pixel: 8/9 white.
        let mut block = vec![255u8; 27];
        block[12..15].fill(0);
        let one = downsample(block, 3, 3, 3).unwrap();
        assert!(one.iter().all(|&v| (226..=227).contains(&v)), "{one:?}");
    }

    #[test]
    fn legend_labels_wrap_at_spaces() {
        let fits = |s: &str| s.len() <= 12;
        assert_eq!(wrap("short", fits), vec!["short"]);
        assert_eq!(
            wrap("published: Patel, Vantsevich", fits),
            vec!["published:", "Patel,", "Vantsevich"]
        );
        assert_eq!(wrap("a b c d", fits), vec!["a b c d"]);
        assert_eq!(
            wrap("unbreakablelongword x", fits),
            vec!["unbreakablelongword", "x"]
        );
    }

    #[test]
    fn fonts_register() {
        ensure_fonts().unwrap();
    }
}
