//! `tfswalk replay`: one trial of each walk, filmed and written as a self-contained 3D HTML page
//! ([`study::replay`]).

use anyhow::{Result, bail};
use clap::Args;
use report::video::Format as VideoFormat;
use sim::video::Camera;
use std::path::PathBuf;
use study::ReplayConfig;
use study::replay::{write_replay, write_video};

/// `tfswalk replay` flags.
#[derive(Args)]
pub struct ReplayArgs {
    /// The walk to watch: a gait file or preset (e.g. learned:robonova-open). More with --gait.
    pub gait: Option<String>,
    /// More walks, each in its own lane beside the first (e.g. --gait paper:nao-cm-pso
    /// --gait learned:nao).
    #[arg(long = "gait", value_name = "GAIT")]
    pub gaits: Vec<String>,
    /// A bundled robot (robonova, nao, t1, k1) or a robot description .toml.
    #[arg(long, default_value = "robonova")]
    pub robot: String,
    /// Seed of the trial's noise: the replay plays the trial `evaluate --seed S` scores.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Which of that seed's trials (evaluate's trial numbering, from 0).
    #[arg(long, default_value_t = 0)]
    pub trial: u64,
    /// Walking time (s) after the 1.5 s of settling (default: the protocol's 20 s).
    #[arg(long)]
    pub seconds: Option<f64>,
    #[command(flatten)]
    pub protocol: super::protocol::ProtocolArgs,
    /// Frames per second of the recorded poses (5–120).
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    #[command(flatten)]
    pub adjust: super::evaluate::WalkArgs,
    /// Distance between the lanes of several walks (m; default 1.5 × the robot's height).
    #[arg(long, value_name = "M")]
    pub lane_spacing: Option<f64>,
    /// What to write: html (one page that plays in any browser, offline, with orbit controls),
    /// gif or mp4 (a video through MuJoCo's offscreen renderer; mp4 needs ffmpeg). Default: from
    /// --out's extension, else html.
    #[arg(long, value_enum)]
    pub format: Option<ReplayFormat>,
    /// The file to write (default walk.html, walk.gif or walk.mp4).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Video frame width (pixels, even; several walks are tiled side by side).
    #[arg(long, default_value_t = 640)]
    pub width: usize,
    /// Video frame height (pixels, even).
    #[arg(long, default_value_t = 480)]
    pub height: usize,
    /// Print one JSON object (the file, its size, each walk's outcome) on stdout.
    #[arg(long)]
    pub json: bool,
}

/// What `tfswalk replay` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ReplayFormat {
    /// A self-contained HTML page (three.js).
    Html,
    /// An animated GIF.
    Gif,
    /// An H.264 MP4 (through ffmpeg).
    Mp4,
}

impl ReplayFormat {
    /// The video format, for a video.
    fn video(self) -> Option<VideoFormat> {
        match self {
            ReplayFormat::Html => None,
            ReplayFormat::Gif => Some(VideoFormat::Gif),
            ReplayFormat::Mp4 => Some(VideoFormat::Mp4),
        }
    }

    fn extension(self) -> &'static str {
        match self {
            ReplayFormat::Html => "html",
            ReplayFormat::Gif => "gif",
            ReplayFormat::Mp4 => "mp4",
        }
    }
}

impl ReplayArgs {
    /// The format and the file: --format, else --out's extension, else html; --out, else
    /// walk.<format>.
    pub fn output(&self) -> (ReplayFormat, PathBuf) {
        let ext = self
            .out
            .as_ref()
            .and_then(|p| p.extension())
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let format = self.format.unwrap_or(match ext.as_deref() {
            Some("gif") => ReplayFormat::Gif,
            Some("mp4") => ReplayFormat::Mp4,
            _ => ReplayFormat::Html,
        });
        let out = self
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from(format!("walk.{}", format.extension())));
        (format, out)
    }

    /// The replay these flags describe.
    pub fn config(&self) -> ReplayConfig {
        ReplayConfig {
            robot: self.robot.clone(),
            gaits: self.gait.iter().chain(&self.gaits).cloned().collect(),
            seed: self.seed,
            trial: self.trial,
            seconds: self.seconds,
            fps: self.fps,
            protocol: self.protocol.spec(),
            scale: self.adjust.scale,
            period: self.adjust.period,
            ramp_steps: self.adjust.ramp_steps,
            knee: self.adjust.knee,
            allow_out_of_bounds: self.adjust.allow_out_of_bounds,
            lane_spacing: self.lane_spacing,
        }
    }
}

/// Runs `tfswalk replay`.
pub fn run(a: ReplayArgs) -> Result<()> {
    let config = a.config();
    let (format, out) = a.output();
    let camera = Camera {
        width: a.width,
        height: a.height,
        ..Camera::default()
    };
    if format.video().is_some() {
        // Before anything is simulated.
        camera.check()?;
    }
    let r = study::replay(&config)?;
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    let video_frames = match format.video() {
        None => {
            write_replay(&out, &r)?;
            None
        }
        Some(f) => {
            let bar = (!a.json).then(|| {
                let b = indicatif::ProgressBar::new(0).with_style(
                    indicatif::ProgressStyle::with_template(
                        "{msg} [{bar:30}] {pos}/{len} frames, {eta} left",
                    )
                    .expect("a template")
                    .progress_chars("=> "),
                );
                b.set_message(format!("rendering {}", out.display()));
                b
            });
            let n = write_video(&out, f, &r, &camera, |done, total| {
                if let Some(b) = &bar {
                    b.set_length(total as u64);
                    b.set_position(done as u64);
                }
            })?;
            if let Some(b) = bar {
                b.finish_and_clear();
            }
            Some(n)
        }
    };
    let bytes = std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0);
    let doc = &r.doc;
    if a.json {
        let lanes: Vec<_> = doc
            .lanes
            .iter()
            .map(|l| {
                serde_json::json!({
                    "gait": l.label, "frames": l.times.0.len(), "x": l.outcome.x,
                    "y": l.outcome.y, "time": l.outcome.time, "fell": l.outcome.fell,
                    "unstable": l.outcome.unstable, "fitness": l.outcome.fitness,
                })
            })
            .collect();
        println!(
            "{}",
            serde_json::json!({
                "file": out, "format": format.extension(), "bytes": bytes,
                "video_frames": video_frames,
                "width": video_frames.map(|_| a.width * doc.lanes.len()),
                "height": video_frames.map(|_| a.height), "robot": doc.robot, "seed": config.seed,
                "trial": config.trial, "fps": doc.fps, "bodies": doc.bodies.len(), "lanes": lanes,
            })
        );
    } else {
        println!(
            "wrote {} ({:.2} MB): {} on {}, seed {} trial {}, {} bodies at {:.1} fps",
            out.display(),
            bytes as f64 / 1e6,
            config.gaits.join(" vs "),
            doc.robot,
            config.seed,
            config.trial,
            doc.bodies.len(),
            doc.fps
        );
        for l in &doc.lanes {
            let o = &l.outcome;
            let end = if o.unstable {
                "did not hold its posture while settling".to_string()
            } else if o.fell {
                format!("fell after {:.2} s of walking", o.time)
            } else {
                format!("walked {:.1} s without falling", o.time)
            };
            println!(
                "  {}: x {:.2} m, y {:+.2} m, {end} (fitness {:.3}; {} frames)",
                l.label,
                o.x,
                o.y,
                o.fitness,
                l.times.0.len()
            );
        }
    }
    let unsettled = r.unsettled();
    if !unsettled.is_empty() {
        bail!(
            "{} did not hold the initial posture while settling (P2, nothing walked); {} shows it",
            unsettled.join(", "),
            out.display()
        );
    }
    Ok(())
}
