//! `tfswalk replay`: one trial of each walk, filmed and written as a self-contained 3D HTML page
//! ([`study::replay`]).

use anyhow::{Result, bail};
use clap::Args;
use std::path::PathBuf;
use study::ReplayConfig;
use study::replay::write_replay;

/// `tfswalk replay` flags.
#[derive(Args)]
pub struct ReplayArgs {
    /// The walk to watch: a gait file or preset (e.g. learned:robonova). More with --gait.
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
    /// Multiply every amplitude (the paper's transfer used 0.6).
    #[arg(long)]
    pub scale: Option<f64>,
    /// Override the period T (s).
    #[arg(long)]
    pub period: Option<f64>,
    /// Override the walk's start-up ramp (steps).
    #[arg(long, value_name = "STEPS")]
    pub ramp_steps: Option<f64>,
    /// Play a walk outside the robot's search space without the warning on stderr.
    #[arg(long)]
    pub allow_out_of_bounds: bool,
    /// Distance between the lanes of several walks (m; default 1.5 × the robot's height).
    #[arg(long, value_name = "M")]
    pub lane_spacing: Option<f64>,
    /// The page to write: one HTML file that plays in any browser, offline.
    #[arg(long, default_value = "walk.html")]
    pub out: PathBuf,
    /// Print one JSON object (the file, its size, each walk's outcome) on stdout.
    #[arg(long)]
    pub json: bool,
}

impl ReplayArgs {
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
            scale: self.scale,
            period: self.period,
            ramp_steps: self.ramp_steps,
            allow_out_of_bounds: self.allow_out_of_bounds,
            lane_spacing: self.lane_spacing,
        }
    }
}

/// Runs `tfswalk replay`.
pub fn run(a: ReplayArgs) -> Result<()> {
    let config = a.config();
    let r = study::replay(&config)?;
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    write_replay(&a.out, &r)?;
    let bytes = std::fs::metadata(&a.out).map(|m| m.len()).unwrap_or(0);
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
                "file": a.out, "bytes": bytes, "robot": doc.robot, "seed": config.seed,
                "trial": config.trial, "fps": doc.fps, "bodies": doc.bodies.len(), "lanes": lanes,
            })
        );
    } else {
        println!(
            "wrote {} ({:.2} MB): {} on {}, seed {} trial {}, {} bodies at {} fps",
            a.out.display(),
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
            a.out.display()
        );
    }
    Ok(())
}
