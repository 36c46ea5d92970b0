//! PNG frames: `frames/frame_00000.png`, fast compression (the default level costs more than
//! the render itself at 720p), written atomically; and the resume check.

use std::path::{Path, PathBuf};

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ImageEncoder, RgbImage, RgbaImage};

use super::{write_atomic, OutputError};

/// The path of frame `index` in `frames_dir`: `frame_00042.png`.
pub fn frame_path(frames_dir: &Path, index: usize) -> PathBuf {
    frames_dir.join(format!("frame_{index:05}.png"))
}

/// The RGB bytes of `img` (the frames are opaque: alpha is dropped), row by row.
fn rgb_bytes(img: &RgbaImage) -> Vec<u8> {
    img.as_raw()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect()
}

/// `img` without its alpha: the pixels a frame's PNG holds.
pub(crate) fn opaque_rgb(img: &RgbaImage) -> RgbImage {
    // The buffer has exactly width * height * 3 bytes, so `from_raw` cannot refuse it.
    RgbImage::from_raw(img.width(), img.height(), rgb_bytes(img))
        .unwrap_or_else(|| RgbImage::new(img.width(), img.height()))
}

/// Encodes `img` as an RGB PNG (the frames are opaque) with fast compression.
pub fn encode(img: &RgbaImage, path: &Path) -> Result<Vec<u8>, OutputError> {
    let rgb = rgb_bytes(img);
    let mut out = Vec::with_capacity(rgb.len() / 3);
    PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Sub)
        .write_image(
            &rgb,
            img.width(),
            img.height(),
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| OutputError::Png {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    Ok(out)
}

/// Writes `img` as a PNG at `path`, atomically.
pub fn write_frame(path: &Path, img: &RgbaImage) -> Result<(), OutputError> {
    write_atomic(path, &encode(img, path)?)
}

/// A frame left by an earlier run, if it is complete and the right size. Frames only ever
/// appear by rename, so a file that exists and decodes is whole.
pub(crate) fn read_complete_frame(path: &Path, width: u32, height: u32) -> Option<RgbaImage> {
    let img = image::open(path).ok()?.to_rgba8();
    (img.width() == width && img.height() == height).then_some(img)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_round_trips_and_wrong_size_or_truncated_does_not_count() {
        let dir = tempfile::tempdir().unwrap();
        let p = frame_path(dir.path(), 7);
        assert!(p.ends_with("frame_00007.png"));
        let img = RgbaImage::from_fn(32, 18, |x, y| {
            image::Rgba([x as u8 * 8, y as u8 * 10, 77, 255])
        });
        write_frame(&p, &img).unwrap();
        assert_eq!(read_complete_frame(&p, 32, 18).as_ref(), Some(&img));
        assert!(read_complete_frame(&p, 64, 18).is_none());
        let bytes = std::fs::read(&p).unwrap();
        std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
        assert!(read_complete_frame(&p, 32, 18).is_none());
    }
}
