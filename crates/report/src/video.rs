//! Video files from RGB frames: an animated GIF (written here, no system library; a palette per
//! frame) or an MP4 (H.264 through an `ffmpeg` on PATH or `$TFSWALK_FFMPEG`). Both are written
//! to a temporary file beside the target and renamed into place when complete, so a failed or
//! interrupted encoding leaves nothing behind.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// Why a video could not be written.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    /// Writing the file failed.
    #[error("{0}: {1}")]
    Io(PathBuf, std::io::Error),
    /// The GIF encoder refused a frame.
    #[error("{0}: GIF encoding: {1}")]
    Gif(PathBuf, String),
    /// No ffmpeg for an MP4.
    #[error(
        "an MP4 needs ffmpeg on PATH or in $TFSWALK_FFMPEG (Debian: apt install ffmpeg); \
         --format gif needs nothing"
    )]
    NoFfmpeg,
    /// ffmpeg failed.
    #[error("{0}: ffmpeg failed ({1})")]
    Ffmpeg(PathBuf, String),
    /// A frame of the wrong size.
    #[error("a frame of {0} bytes for {1}×{2} RGB pixels")]
    Frame(usize, usize, usize),
    /// A size a GIF cannot hold.
    #[error("a GIF is at most 65535 pixels a side, not {0}×{1}")]
    Size(usize, usize),
}

/// A video being written: frames go in one by one, [`Video::finish`] puts the file in place.
pub struct Video {
    path: PathBuf,
    tmp: PathBuf,
    width: usize,
    height: usize,
    fps: f64,
    frames: usize,
    /// The encoder; taken by [`Video::finish`].
    sink: Option<Sink>,
}

enum Sink {
    Gif(Box<gif::Encoder<std::io::BufWriter<std::fs::File>>>),
    Ffmpeg(Child),
}

/// The video formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Animated GIF, looping.
    Gif,
    /// H.264 MP4 (needs ffmpeg).
    Mp4,
}

/// The ffmpeg to use: `$TFSWALK_FFMPEG`, else `ffmpeg` on PATH.
pub fn ffmpeg() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("TFSWALK_FFMPEG") {
        return Some(p.into());
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("ffmpeg"))
        .find(|p| p.is_file())
}

impl Video {
    /// Starts a video of `width × height` frames at `fps` frames per second at `path`.
    pub fn create(
        path: &Path,
        format: Format,
        width: usize,
        height: usize,
        fps: f64,
    ) -> Result<Video, VideoError> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
        let io = |e| VideoError::Io(path.to_path_buf(), e);
        let sink = match format {
            Format::Gif => {
                let (w, h) = (u16::try_from(width), u16::try_from(height));
                let (Ok(w), Ok(h)) = (w, h) else {
                    return Err(VideoError::Size(width, height));
                };
                let file = std::io::BufWriter::new(std::fs::File::create(&tmp).map_err(io)?);
                let mut enc = gif::Encoder::new(file, w, h, &[])
                    .map_err(|e| VideoError::Gif(path.to_path_buf(), e.to_string()))?;
                enc.set_repeat(gif::Repeat::Infinite)
                    .map_err(|e| VideoError::Gif(path.to_path_buf(), e.to_string()))?;
                Sink::Gif(Box::new(enc))
            }
            Format::Mp4 => {
                let bin = ffmpeg().ok_or(VideoError::NoFfmpeg)?;
                let child = Command::new(bin)
                    .args([
                        "-loglevel",
                        "error",
                        "-y",
                        "-f",
                        "rawvideo",
                        "-pix_fmt",
                        "rgb24",
                    ])
                    .args(["-s", &format!("{width}x{height}"), "-r", &format!("{fps}")])
                    .args([
                        "-i", "-", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-f", "mp4",
                    ])
                    .arg(&tmp)
                    .stdin(Stdio::piped())
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .map_err(|e| VideoError::Ffmpeg(path.to_path_buf(), e.to_string()))?;
                Sink::Ffmpeg(child)
            }
        };
        Ok(Video {
            path: path.to_path_buf(),
            tmp,
            width,
            height,
            fps,
            frames: 0,
            sink: Some(sink),
        })
    }

    /// Adds a frame: RGB pixels, rows top to bottom.
    pub fn push(&mut self, rgb: &[u8]) -> Result<(), VideoError> {
        if rgb.len() != self.width * self.height * 3 {
            return Err(VideoError::Frame(rgb.len(), self.width, self.height));
        }
        match self.sink.as_mut().expect("not finished") {
            Sink::Gif(enc) => {
                let mut frame =
                    gif::Frame::from_rgb_speed(self.width as u16, self.height as u16, rgb, 20);
                // Delays in hundredths of a second, rounded so that they add up to the frame times.
                let at = |k: usize| (k as f64 * 100.0 / self.fps).round() as u64;
                frame.delay = (at(self.frames + 1) - at(self.frames)).min(u16::MAX as u64) as u16;
                enc.write_frame(&frame)
                    .map_err(|e| VideoError::Gif(self.path.clone(), e.to_string()))?;
            }
            Sink::Ffmpeg(child) => {
                let stdin = child.stdin.as_mut().expect("piped");
                if let Err(e) = stdin.write_all(rgb) {
                    return Err(VideoError::Ffmpeg(self.path.clone(), e.to_string()));
                }
            }
        }
        self.frames += 1;
        Ok(())
    }

    /// Finishes the file and moves it into place; returns the number of frames.
    pub fn finish(mut self) -> Result<usize, VideoError> {
        match self.sink.take().expect("not finished") {
            Sink::Gif(enc) => {
                let file = enc
                    .into_inner()
                    .map_err(|e| VideoError::Gif(self.path.clone(), e.to_string()))?;
                file.into_inner()
                    .map_err(|e| VideoError::Io(self.path.clone(), e.into_error()))?
                    .sync_all()
                    .map_err(|e| VideoError::Io(self.path.clone(), e))?;
            }
            Sink::Ffmpeg(mut child) => {
                drop(child.stdin.take());
                let out = child
                    .wait_with_output()
                    .map_err(|e| VideoError::Ffmpeg(self.path.clone(), e.to_string()))?;
                if !out.status.success() {
                    let msg = String::from_utf8_lossy(&out.stderr);
                    return Err(VideoError::Ffmpeg(
                        self.path.clone(),
                        msg.lines().last().unwrap_or("no message").to_string(),
                    ));
                }
            }
        }
        std::fs::rename(&self.tmp, &self.path).map_err(|e| VideoError::Io(self.path.clone(), e))?;
        Ok(self.frames)
    }
}

impl Drop for Video {
    fn drop(&mut self) {
        // Unfinished: stop ffmpeg and remove the partial file (after `finish` it was renamed, and
        // a failed `finish` leaves its temporary here too).
        if let Some(Sink::Ffmpeg(child)) = &mut self.sink {
            let _ = child.kill();
            let _ = child.wait();
        }
        let _ = std::fs::remove_file(&self.tmp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gif_has_its_frames_size_and_timing() {
        let dir = std::env::temp_dir().join(format!("report-video-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("v.gif");
        let mut v = Video::create(&path, Format::Gif, 32, 16, 100.0 / 3.0).unwrap();
        for k in 0..5u8 {
            v.push(&vec![k * 40; 32 * 16 * 3]).unwrap();
        }
        assert!(matches!(v.push(&[0; 5]), Err(VideoError::Frame(5, 32, 16))));
        assert_eq!(v.finish().unwrap(), 5);
        let mut d = gif::DecodeOptions::new()
            .read_info(std::fs::File::open(&path).unwrap())
            .unwrap();
        assert_eq!((d.width(), d.height()), (32, 16));
        let mut delays = Vec::new();
        while let Some(f) = d.read_next_frame().unwrap() {
            delays.push(f.delay);
        }
        assert_eq!(delays, [3, 3, 3, 3, 3]);
        // Nothing left beside it.
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        // Dropped unfinished: no file, no temporary.
        let other = dir.join("w.gif");
        let v = Video::create(&other, Format::Gif, 16, 16, 25.0).unwrap();
        drop(v);
        assert!(!other.exists());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
    }
}
