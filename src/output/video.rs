//! The MP4: H.264 (libx264), yuv420p, `+faststart`, made by an `ffmpeg` child process. Raw
//! RGBA frames go to its stdin from a worker thread, so encoding overlaps rendering; the
//! bounded channel keeps memory flat. The file is written under a temporary name and renamed
//! when ffmpeg has finished cleanly.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{sync_channel, SyncSender};
use std::sync::Arc;
use std::thread::JoinHandle;

use image::RgbaImage;

use super::{io_err, temp_path, OutputError};

pub(crate) struct VideoEncoder {
    tx: Option<SyncSender<Arc<RgbaImage>>>,
    worker: Option<JoinHandle<Result<(), OutputError>>>,
    child: Child,
    tmp: PathBuf,
    path: PathBuf,
}

/// Whether `ffmpeg` can be started.
pub fn ffmpeg_available() -> bool {
    Command::new("ffmpeg")
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

impl VideoEncoder {
    /// Starts ffmpeg writing `path` at `fps` from `width` x `height` RGBA frames.
    pub fn start(path: &Path, width: u32, height: u32, fps: f64) -> Result<Self, OutputError> {
        let tmp = temp_path(path);
        let mut child = Command::new("ffmpeg")
            .args(["-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo"])
            .args(["-pix_fmt", "rgba", "-s", &format!("{width}x{height}")])
            .args(["-framerate", &format!("{fps}"), "-i", "-"])
            // yuv420p needs even sizes.
            .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
            .args(["-c:v", "libx264", "-preset", "ultrafast", "-crf", "20"])
            .args([
                "-pix_fmt",
                "yuv420p",
                "-movflags",
                "+faststart",
                "-f",
                "mp4",
            ])
            .arg(&tmp)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| {
                if e.kind() == std::io::ErrorKind::NotFound {
                    OutputError::FfmpegMissing
                } else {
                    io_err(Path::new("ffmpeg"))(e)
                }
            })?;
        let mut stdin = child.stdin.take().ok_or_else(|| OutputError::Ffmpeg {
            path: path.to_path_buf(),
            status: "no stdin".into(),
            stderr: String::new(),
        })?;
        let (tx, rx) = sync_channel::<Arc<RgbaImage>>(3);
        let p = path.to_path_buf();
        let worker = std::thread::spawn(move || {
            for frame in rx {
                stdin.write_all(frame.as_raw()).map_err(io_err(&p))?;
            }
            Ok(())
        });
        Ok(Self {
            tx: Some(tx),
            worker: Some(worker),
            child,
            tmp,
            path: path.to_path_buf(),
        })
    }

    /// Queues one frame (blocks while the encoder is three frames behind).
    pub fn push(&self, frame: Arc<RgbaImage>) -> Result<(), OutputError> {
        match &self.tx {
            Some(tx) if tx.send(frame).is_ok() => Ok(()),
            // The worker has stopped: `finish` reports why.
            _ => Ok(()),
        }
    }

    /// Closes the stream, waits for ffmpeg and moves the file into place.
    pub fn finish(mut self) -> Result<(), OutputError> {
        drop(self.tx.take());
        let fed = self
            .worker
            .take()
            .map(|w| w.join().unwrap_or(Ok(())))
            .unwrap_or(Ok(()));
        let mut stderr = String::new();
        if let Some(mut s) = self.child.stderr.take() {
            let _ = s.read_to_string(&mut stderr);
        }
        let status = self.child.wait().map_err(io_err(&self.path))?;
        if !status.success() || fed.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
            if let Err(e) = fed {
                if status.success() {
                    return Err(e);
                }
            }
            return Err(OutputError::Ffmpeg {
                path: self.path.clone(),
                status: status.to_string(),
                stderr: stderr.trim().to_string(),
            });
        }
        // The rule of [`super::write_atomic`]: on disk before the name points at it.
        std::fs::File::open(&self.tmp)
            .and_then(|f| f.sync_data())
            .map_err(io_err(&self.tmp))?;
        std::fs::rename(&self.tmp, &self.path).map_err(io_err(&self.path))
    }
}

impl Drop for VideoEncoder {
    fn drop(&mut self) {
        // Abandoned (an error elsewhere): stop ffmpeg and leave no partial file behind.
        if self.tx.is_some() {
            drop(self.tx.take());
            let _ = self.child.kill();
            let _ = self.child.wait();
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}
