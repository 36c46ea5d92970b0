//! Two renders of the same route side by side in one video: the fixed travel pose on the left,
//! the planned boom schedule on the right (`boomsim plan --side-by-side`), each half under a
//! strip with its name and the running totals read from its own frame records: distance,
//! rolling-resistance work so far, the smallest stability margin so far, and the hazard events
//! so far. Nothing is solved here; the renders' records carry every number shown.
//!
//! The two renders must have the same frame size and count (the same scenario with another
//! `[animation]`: the same route, fps and `[render]`), so frame `k` of both shows the same
//! moment on the same route.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use image::RgbaImage;

use super::frames_data::FrameRecord;
use super::job::{render_scenario_records, JobError, JobOptions, Progress, RenderRecords};
use super::png;
use super::video::VideoEncoder;
use super::OutputError;
use crate::render::text::{draw_text, font_px, Fonts};
use crate::scenario::Scenario;

/// Why two renders could not be put side by side.
#[derive(Debug, thiserror::Error)]
pub enum SideBySideError {
    /// The renders differ in size, frame rate or frame count.
    #[error("the two renders differ in {what}: {left} (left) and {right} (right); render both from the same scenario and [render] settings")]
    Mismatch {
        /// What differs.
        what: &'static str,
        /// The left render's value.
        left: String,
        /// The right render's value.
        right: String,
    },
    /// A frame PNG could not be read.
    #[error("frame {frame} of the {side} render could not be read back from {path}")]
    MissingFrame {
        /// `left` or `right`.
        side: &'static str,
        /// The frame, from 0.
        frame: usize,
        /// Its file.
        path: PathBuf,
    },
    /// Writing the video or its frames failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Rendering a half failed.
    #[error(transparent)]
    Render(#[from] JobError),
    /// The fonts could not be loaded; the reason.
    #[error("the fonts could not be loaded: {0}")]
    Fonts(String),
}

/// One half of the video: a title and the render it shows.
pub struct Half<'a> {
    /// The title drawn over the half.
    pub title: &'a str,
    /// The render's output folder (its `frames/` are read back).
    pub out_dir: &'a Path,
    /// The render's records.
    pub records: &'a RenderRecords,
}

/// The running totals of one half at one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Totals {
    /// Distance driven so far, m.
    pub route_distance_m: f64,
    /// Sum of the total rolling resistance times the distance driven in each frame (J).
    pub rolling_resistance_work_j: f64,
    /// The smallest stability margin so far (m).
    pub least_stability_margin_m: f64,
    /// Hazard events so far.
    pub hazard_events: usize,
}

/// The running totals over `frames`, one per frame: the work of frame `k` is its total rolling
/// resistance times the distance from frame `k - 1` (the truck's resistance where it now is).
pub fn running_totals(frames: &[FrameRecord]) -> Vec<Totals> {
    let mut out = Vec::with_capacity(frames.len());
    let mut work_j = 0.0;
    let mut least = f64::INFINITY;
    let mut hazards = 0;
    let mut last_m = None;
    for f in frames {
        let s_m = f.route.as_ref().map_or(0.0, |r| r.route_distance_m);
        if let Some(prev) = last_m {
            work_j += f.solve.total_rolling_resistance_n * (s_m - prev);
        }
        last_m = Some(s_m);
        least = least.min(f.solve.stability_margin_m);
        hazards += f.events.iter().filter(|e| e.hazard).count();
        out.push(Totals {
            route_distance_m: s_m,
            rolling_resistance_work_j: work_j,
            least_stability_margin_m: least,
            hazard_events: hazards,
        });
    }
    out
}

/// The strip's text for one half at one frame.
pub(crate) fn strip_text(title: &str, t: &Totals) -> [String; 2] {
    [
        title.to_string(),
        format!(
            "{:.1} m   R_x work {:.1} kJ   least margin {:.2} m   hazards {}",
            t.route_distance_m,
            t.rolling_resistance_work_j * 1e-3,
            t.least_stability_margin_m,
            t.hazard_events
        ),
    ]
}

/// Writes `video_path`: `left` and `right` side by side, frame by frame, with their strips.
/// Returns the path written.
pub(crate) fn write_side_by_side(
    left: &Half<'_>,
    right: &Half<'_>,
    video_path: &Path,
    progress: Progress<'_>,
) -> Result<PathBuf, SideBySideError> {
    let (l, r) = (&left.records.run, &right.records.run);
    let same = |what: &'static str, a: String, b: String| {
        if a == b {
            Ok(())
        } else {
            Err(SideBySideError::Mismatch {
                what,
                left: a,
                right: b,
            })
        }
    };
    same(
        "frame size",
        format!("{} x {} px", l.width_px, l.height_px),
        format!("{} x {} px", r.width_px, r.height_px),
    )?;
    same(
        "frame range",
        format!("{}..{}", l.frames_first, l.frames_end),
        format!("{}..{}", r.frames_first, r.frames_end),
    )?;
    same("fps", l.fps.to_string(), r.fps.to_string())?;
    let (w, h) = (l.width_px, l.height_px);
    let fonts = Fonts::load().map_err(|e| SideBySideError::Fonts(e.to_string()))?;
    let totals = [
        running_totals(&left.records.frames),
        running_totals(&right.records.frames),
    ];
    super::preflight(&[video_path.to_path_buf()])?;
    let video = VideoEncoder::start(video_path, 2 * w, h, l.fps)?;
    let total = l.frames_end - l.frames_first;
    progress.report(0, total);
    for (k, frame) in (l.frames_first..l.frames_end).enumerate() {
        let mut halves = Vec::with_capacity(2);
        for (half, name) in [(left, "left"), (right, "right")] {
            let path = png::frame_path(&half.out_dir.join("frames"), frame);
            let img = png::read_complete_frame(&path, w, h).ok_or_else(|| {
                SideBySideError::MissingFrame {
                    side: name,
                    frame,
                    path: path.clone(),
                }
            })?;
            halves.push(img);
        }
        let strips = [left, right].map(|half| half.title);
        let t = [totals[0].get(k), totals[1].get(k)];
        let out = compose_frame(&halves[0], &halves[1], &fonts, strips, t);
        video.push(Arc::new(out))?;
        progress.report(k + 1, total);
    }
    video.finish()?;
    Ok(video_path.to_path_buf())
}

/// What [`render_side_by_side`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct SideBySideFiles {
    /// The fixed pose's render (frames, data, no video of its own).
    pub fixed_dir: PathBuf,
    /// The plan's render.
    pub planned_dir: PathBuf,
    /// `side-by-side.mp4`.
    pub video: PathBuf,
}

/// Renders `planned` into `out_dir/planned` and `fixed` into `out_dir/fixed` (frames and data,
/// as `render` writes them, without their own videos) with `opts`' adapter, limit and progress,
/// the plan over `opts`' frame range and the fixed pose over the same frames (where the fixed
/// scenario's animation goes on after the plan's, that part is not compared), then puts them
/// side by side in `out_dir/side-by-side.mp4`.
pub fn render_side_by_side(
    fixed: &Scenario,
    planned: &Scenario,
    out_dir: &Path,
    opts: &JobOptions<'_>,
) -> Result<SideBySideFiles, SideBySideError> {
    let fixed_dir = out_dir.join("fixed");
    let planned_dir = out_dir.join("planned");
    let video = out_dir.join("side-by-side.mp4");
    super::preflight(std::slice::from_ref(&video))?;
    let render = |sc: &Scenario, dir: &Path, frames| {
        let mut o = JobOptions::new(dir);
        o.frames = frames;
        o.adapter = opts.adapter;
        o.video = false;
        o.max_frames = opts.max_frames;
        o.progress = opts.progress;
        render_scenario_records(sc, &o)
    };
    // The plan covers the route; the fixed scenario may go on after it (a set-up at the end),
    // so the fixed render stops where the plan's does.
    let right = render(planned, &planned_dir, opts.frames)?;
    let range = Some((right.run.frames_first, Some(right.run.frames_end)));
    let left = render(fixed, &fixed_dir, range)?;
    write_side_by_side(
        &Half {
            title: "fixed travel pose",
            out_dir: &fixed_dir,
            records: &left,
        },
        &Half {
            title: "planned boom schedule",
            out_dir: &planned_dir,
            records: &right,
        },
        &video,
        opts.progress,
    )?;
    Ok(SideBySideFiles {
        fixed_dir,
        planned_dir,
        video,
    })
}

/// One frame of the video: `left` and `right` (the same size) side by side, each with its
/// strip (title and totals) along its bottom when its totals are known.
pub(crate) fn compose_frame(
    left: &RgbaImage,
    right: &RgbaImage,
    fonts: &Fonts,
    titles: [&str; 2],
    totals: [Option<&Totals>; 2],
) -> RgbaImage {
    let (w, h) = left.dimensions();
    let mut out = RgbaImage::from_pixel(2 * w, h, image::Rgba([0, 0, 0, 255]));
    for (side, img) in [left, right].into_iter().enumerate() {
        let x0 = side as u32 * w;
        image::imageops::replace(&mut out, img, i64::from(x0), 0);
        if let Some(t) = totals[side] {
            draw_strip(&mut out, fonts, x0, w, h, &strip_text(titles[side], t));
        }
    }
    out
}

/// A dark strip along the bottom of one half with two lines of text.
fn draw_strip(img: &mut RgbaImage, fonts: &Fonts, x0: u32, w: u32, h: u32, lines: &[String; 2]) {
    let size = font_px(h);
    let line_h = (size * 1.35).ceil() as u32;
    let strip_h = (2 * line_h + line_h / 2).min(h);
    let y0 = h - strip_h;
    for y in y0..h {
        for x in x0..x0 + w {
            let p = img.get_pixel_mut(x, y);
            for c in &mut p.0[..3] {
                *c = (f32::from(*c) * 0.3).round() as u8;
            }
        }
    }
    let pad = size * 0.6;
    let mut y = y0 as f32 + line_h as f32 * 0.25;
    for (i, text) in lines.iter().enumerate() {
        let (font, rgb) = if i == 0 {
            (fonts.bold(), [255, 255, 255])
        } else {
            (fonts.regular(), [225, 225, 225])
        };
        draw_text(img, font, size, x0 as f32 + pad, y, text, rgb, &[]);
        y += line_h as f32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_half_keeps_its_pixels_above_its_strip() {
        let fonts = Fonts::load().unwrap();
        let left = RgbaImage::from_pixel(320, 180, image::Rgba([200, 10, 10, 255]));
        let right = RgbaImage::from_pixel(320, 180, image::Rgba([10, 10, 200, 255]));
        let t = Totals {
            route_distance_m: 1.0,
            rolling_resistance_work_j: 1.0,
            least_stability_margin_m: 1.0,
            hazard_events: 0,
        };
        let out = compose_frame(&left, &right, &fonts, ["a", "b"], [Some(&t), None]);
        assert_eq!(out.dimensions(), (640, 180));
        assert_eq!(out.get_pixel(5, 0).0, [200, 10, 10, 255]);
        assert_eq!(out.get_pixel(325, 0).0, [10, 10, 200, 255]);
        // The left half has a darkened strip at the bottom; the right, without totals, none.
        assert_eq!(out.get_pixel(1, 179).0, [60, 3, 3, 255]);
        assert_eq!(out.get_pixel(1, 100).0, [200, 10, 10, 255]);
        assert_eq!(out.get_pixel(639, 179).0, [10, 10, 200, 255]);
    }

    #[test]
    fn the_strip_names_the_totals_in_their_units() {
        let t = Totals {
            route_distance_m: 12.34,
            rolling_resistance_work_j: 4567.0,
            least_stability_margin_m: 0.456,
            hazard_events: 2,
        };
        let [title, line] = strip_text("planned", &t);
        assert_eq!(title, "planned");
        assert_eq!(
            line,
            "12.3 m   R_x work 4.6 kJ   least margin 0.46 m   hazards 2"
        );
    }
}
