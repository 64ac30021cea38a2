//! A replay (`tfswalk replay`): one trial of each of one or more walks, filmed, written as one
//! self-contained HTML page ([`report::replay`]) that plays them side by side in 3D.
//!
//! Each walk plays the very trial that `tfswalk evaluate --seed S` scores as its trial `trial`
//! (noise stream (S, 0, trial), the same randomization draw, the same protocol), so what a user
//! watches is what the numbers say. Walks are drawn in lanes `lane_spacing` apart; their poses are
//! the simulation's own.

use crate::protocol::ProtocolSpec;
use crate::walks::{load_robot, prepare_walk};
use anyhow::{Result, bail, ensure};
use gait::Gait;
use report::replay::{FORMAT, Lane, Outcome, Packed, ReplayDoc, ReplayGeom, ReplayMesh, VERSION};
use report::video::{Format as VideoFormat, Video};
use serde::{Deserialize, Serialize};
use sim::film::Shape;
use sim::video::{Camera, Painter};
use sim::{Evaluator, ExperimentConfig, Film, Robot, RunResult, Scene, Trajectory};
use std::path::Path;
use std::sync::Arc;

/// The most frames a replay holds, all lanes together.
pub const MAX_FRAMES: f64 = 36_000.0;

/// The frame rates a replay may be filmed at (frames per second).
pub const FPS_RANGE: std::ops::RangeInclusive<f64> = 5.0..=120.0;

/// What to replay.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReplayConfig {
    /// A bundled robot or a robot description .toml.
    pub robot: String,
    /// The walks (presets or gait files), one lane each.
    pub gaits: Vec<String>,
    /// Seed of the trials' noise (as `evaluate --seed`).
    pub seed: u64,
    /// Which trial of that seed (`evaluate`'s trial numbering, from 0).
    pub trial: u64,
    /// Walking time (s); the protocol's (20 s) when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seconds: Option<f64>,
    /// Frames per second ([`FPS_RANGE`]); the rate filmed is the nearest one at or above it that
    /// falls on the robot's control periods.
    pub fps: f64,
    /// The experiment protocol.
    pub protocol: ProtocolSpec,
    /// Multiply every amplitude.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
    /// Override the period T (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period: Option<f64>,
    /// Override the start-up ramp (steps).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ramp_steps: Option<f64>,
    /// Play this knee equation instead of the walks' own.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub knee: Option<gait::KneeVariant>,
    /// Play a walk outside the robot's search space without a warning.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub allow_out_of_bounds: bool,
    /// Distance between lanes (m); 1.5 × the robot's height, at least 0.6 m, when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lane_spacing: Option<f64>,
}

impl Default for ReplayConfig {
    fn default() -> Self {
        ReplayConfig {
            robot: "robonova".into(),
            gaits: vec!["learned:robonova-open".into()],
            seed: 1,
            trial: 0,
            seconds: None,
            fps: 30.0,
            protocol: ProtocolSpec::default(),
            scale: None,
            period: None,
            ramp_steps: None,
            knee: None,
            allow_out_of_bounds: false,
            lane_spacing: None,
        }
    }
}

impl ReplayConfig {
    /// The walks' adjustments.
    pub fn adjustments(&self) -> crate::walks::Adjustments {
        crate::walks::Adjustments {
            scale: self.scale,
            period: self.period,
            ramp_steps: self.ramp_steps,
            knee: self.knee,
            allow_out_of_bounds: self.allow_out_of_bounds,
        }
    }
}

/// A filmed replay.
pub struct Replay {
    /// The document the page embeds.
    pub doc: ReplayDoc,
    /// The robot.
    pub robot: Arc<Robot>,
    /// Each walk's film (with the joint positions a video is drawn from), in lane order.
    pub films: Vec<Film>,
    /// Each walk's trial outcome and trajectory, in lane order.
    pub trials: Vec<(RunResult, Trajectory)>,
    /// Warnings for the user (a walk outside the robot's search space).
    pub warnings: Vec<String>,
}

impl Replay {
    /// The walks that did not hold their initial posture while settling (P2): a replay shows
    /// them, and the command reports them as an error.
    pub fn unsettled(&self) -> Vec<&str> {
        self.doc
            .lanes
            .iter()
            .filter(|l| l.outcome.unstable)
            .map(|l| l.label.as_str())
            .collect()
    }
}

/// Films the replay `config` describes.
pub fn replay(config: &ReplayConfig) -> Result<Replay> {
    ensure!(
        !config.gaits.is_empty(),
        "replay: no walk given (GAIT or --gait)"
    );
    ensure!(
        config.gaits.len() <= 16,
        "replay: {} walks given: at most 16 lanes",
        config.gaits.len()
    );
    ensure!(
        FPS_RANGE.contains(&config.fps),
        "--fps = {:?}: must be in [{}, {}] frames per second",
        config.fps,
        FPS_RANGE.start(),
        FPS_RANGE.end()
    );
    if let Some(s) = config.seconds {
        crate::limits::seconds("--seconds", s, false)?;
    }
    if let Some(w) = config.lane_spacing {
        ensure!(
            w.is_finite() && (0.0..=100.0).contains(&w),
            "--lane-spacing = {w:?}: must be a distance in [0, 100] m"
        );
    }
    let robot = Arc::new(load_robot(&config.robot)?);
    let mut protocol = config.protocol.resolve()?;
    if let Some(s) = config.seconds {
        protocol.walk_s = s;
        protocol
            .check()
            .map_err(|e| anyhow::anyhow!("protocol: {e}"))?;
    }
    // Checked before anything is simulated: a page holds every frame of every lane.
    let frames = (protocol.settle_s + protocol.walk_s) * config.fps * config.gaits.len() as f64;
    ensure!(
        frames <= MAX_FRAMES,
        "--seconds/--fps: {:.0} s at {} fps in {} lane(s) is {frames:.0} frames: a replay holds at \
         most {MAX_FRAMES} (e.g. 10 minutes of one walk at 60 fps)",
        protocol.settle_s + protocol.walk_s,
        config.fps,
        config.gaits.len()
    );
    let mut warnings = Vec::new();
    let gaits = config
        .gaits
        .iter()
        .map(|g| prepare_walk(&robot, g, &config.adjustments(), &mut warnings))
        .collect::<Result<Vec<_>>>()?;
    let walks: Vec<(String, Gait)> = config.gaits.iter().cloned().zip(gaits).collect();
    let mut r = film(
        robot,
        protocol,
        &walks,
        config.seed,
        config.trial,
        config.fps,
        config.lane_spacing,
    )?;
    r.warnings = warnings;
    Ok(r)
}

/// Films trial `trial` of seed `seed` (the trial `evaluate` numbers so) of each walk (label,
/// gait) on `robot` under `protocol`, at `fps` or the nearest rate above it that falls on control
/// periods, in lanes `lane_spacing` apart (1.5 × the robot's height, at least 0.6 m, when absent).
/// The library's way in for callers that hold a resolved protocol (the run report).
pub fn film(
    robot: Arc<Robot>,
    protocol: ExperimentConfig,
    walks: &[(String, Gait)],
    seed: u64,
    trial: u64,
    fps: f64,
    lane_spacing: Option<f64>,
) -> Result<Replay> {
    let scene = Scene::of(&robot.model, robot.torso);
    let period = robot.spec.control_period;
    // The frames fall on control periods: the rate filmed is at least the one asked for.
    let every = sim::film::frame_every(period, fps);
    let settle_s = protocol.settle_s;
    let ev = Evaluator::new(robot.clone(), protocol, 1);
    let trials = walks
        .iter()
        .map(|(label, gait)| {
            let (result, traj, film) = ev.film(&scene, gait, seed, 0, trial, every);
            (label.clone(), result, traj, film)
        })
        .collect();
    assemble(
        robot,
        &scene,
        settle_s,
        period * every as f64,
        trials,
        lane_spacing,
    )
}

/// A replay of trials filmed elsewhere (the league server's, `rcss::evaluate::league_film`):
/// each (label, outcome, trajectory, film) of `robot` showing `scene`, filmed every `frame_s`
/// seconds, settling for `settle_s`, in lanes `lane_spacing` apart (1.5 × the robot's height, at
/// least 0.6 m, when absent).
pub fn assemble(
    robot: Arc<Robot>,
    scene: &Scene,
    settle_s: f64,
    frame_s: f64,
    trials: Vec<(String, RunResult, Trajectory, Film)>,
    lane_spacing: Option<f64>,
) -> Result<Replay> {
    let extent = robot.standing_height();
    let spacing = lane_spacing.unwrap_or((1.5 * extent).max(0.6));
    let (mut lanes, mut runs, mut films) = (Vec::new(), Vec::new(), Vec::new());
    for (i, (label, result, traj, film)) in trials.into_iter().enumerate() {
        let offset = i as f64 * spacing;
        lanes.push(lane(&label, offset, settle_s, &result, &traj, &film));
        runs.push((result, traj));
        films.push(film);
    }
    let doc = document(scene, robot.name(), 1.0 / frame_s, extent, lanes);
    doc.check()?;
    Ok(Replay {
        doc,
        robot,
        films,
        trials: runs,
        warnings: Vec::new(),
    })
}

fn lane(
    label: &str,
    offset: f64,
    settle_s: f64,
    result: &RunResult,
    traj: &Trajectory,
    film: &Film,
) -> Lane {
    // The torso when walking started: the last pose logged while settling (the episode takes its
    // x0, y0 there), else the first frame's.
    let settle_ticks = traj.t.iter().take_while(|t| **t <= settle_s + 1e-9).count();
    let start = match settle_ticks.checked_sub(1).and_then(|k| traj.torso.get(k)) {
        Some(p) => [p[0], p[1]],
        None => [f64::from(film.poses[0]), f64::from(film.poses[1])],
    };
    Lane {
        label: label.to_string(),
        offset: [0.0, offset],
        times: Packed(film.times.clone()),
        poses: Packed(film.poses.clone()),
        walk_start: settle_s,
        start,
        outcome: Outcome {
            x: result.x,
            y: result.y,
            time: result.time,
            fell: result.fell,
            unstable: result.unstable,
            fitness: result.fitness,
        },
    }
}

fn document(scene: &Scene, robot: &str, fps: f64, extent: f64, lanes: Vec<Lane>) -> ReplayDoc {
    let geoms = scene
        .geoms
        .iter()
        .map(|g| {
            let (kind, size, mesh) = match g.shape {
                Shape::Sphere(r) => ("sphere", [r, 0.0, 0.0], None),
                Shape::Capsule(r, h) => ("capsule", [r, h, 0.0], None),
                Shape::Cylinder(r, h) => ("cylinder", [r, h, 0.0], None),
                Shape::Ellipsoid(s) => ("ellipsoid", s, None),
                Shape::Box(s) => ("box", s, None),
                Shape::Mesh(m) => ("mesh", [0.0; 3], Some(m)),
            };
            ReplayGeom {
                body: g.body,
                kind: kind.into(),
                size,
                pos: g.pos,
                quat: g.quat,
                rgba: g.rgba,
                mesh,
            }
        })
        .collect();
    ReplayDoc {
        format: FORMAT.into(),
        version: VERSION,
        robot: robot.to_string(),
        fps,
        extent,
        torso: 0,
        bodies: scene.bodies.iter().map(|(_, n)| n.clone()).collect(),
        geoms,
        meshes: scene
            .meshes
            .iter()
            .map(|m| ReplayMesh {
                vertices: Packed(m.vertices.clone()),
                faces: Packed(m.faces.clone()),
            })
            .collect(),
        lanes,
    }
}

/// Writes the replay's page to `path` atomically; an error names the file.
pub fn write_replay(path: &Path, replay: &Replay) -> Result<()> {
    if path.is_dir() {
        bail!(
            "cannot write the replay to {}: it is a directory",
            path.display()
        );
    }
    crate::write_atomic(path, &replay.doc.html())
}

/// Writes the replay as a video at `path` through MuJoCo's offscreen renderer: each walk seen by
/// `camera`, several walks side by side (a walk that ended holds its last frame), at the film's
/// frame rate. `progress(done, total)` is called after each frame. Returns the frame count.
pub fn write_video(
    path: &Path,
    format: VideoFormat,
    replay: &Replay,
    camera: &Camera,
    mut progress: impl FnMut(usize, usize),
) -> Result<usize> {
    if path.is_dir() {
        bail!(
            "cannot write the video to {}: it is a directory",
            path.display()
        );
    }
    let films: Vec<&Film> = replay.films.iter().collect();
    let mut painter = Painter::new(&replay.robot, camera, &films)?;
    let (w, h, n) = (camera.width, camera.height, films.len());
    let mut video = Video::create(path, format, w * n, h, replay.doc.fps)?;
    let total = films.iter().map(|f| f.frames()).max().unwrap_or(0);
    let mut tiles = vec![0u8; w * n * h * 3];
    for f in 0..total {
        for (i, film) in films.iter().enumerate() {
            let rgb = painter.draw(film, f.min(film.frames() - 1))?;
            for row in 0..h {
                let dst = (row * w * n + i * w) * 3;
                tiles[dst..dst + w * 3].copy_from_slice(&rgb[row * w * 3..(row + 1) * w * 3]);
            }
        }
        video.push(&tiles)?;
        progress(f + 1, total);
    }
    Ok(video.finish()?)
}
