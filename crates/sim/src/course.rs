//! Courses: a commanded walk ([`gait::omni`]) played through a script of commands with durations,
//! waypoints reached by a built-in go-to-target controller, or random commands, on any
//! [`Plant`] (the in-process simulation or the league server), with what it measures.
//!
//! A course file (TOML) is a list of steps, each either a command held for a time or a waypoint in
//! the start frame (the torso's position and heading when walking starts: x forward, y left,
//! heading counter-clockwise, rad):
//!
//! ```toml
//! description = "forward, then to a waypoint"
//! [[step]]
//! vx = 0.3          # m/s; vy (m/s) and wz (rad/s) default to 0
//! seconds = 4
//! [[step]]
//! goto = [2.0, 1.0, 1.57]   # x, y (m), heading (rad)
//! timeout = 20              # s (default 30)
//! ```
//!
//! With `relative = true` at the top, the commands are fractions of the walk's range, each
//! component in [−1, 1] (the league's example policy's interface), so one course suits walks of
//! any speed. Or a random course, `[random] seconds = 60, every = 2, seed = 1` (optionally `fraction`, the
//! share of the walk's range drawn from, default 1): a new uniformly drawn command every `every`
//! seconds.

use crate::episode::{Feedback, Plant, Start, act, ticks};
use crate::experiment::{ExperimentConfig, Trajectory};
use crate::noise::uniform;
use crate::robot::Robot;
use gait::omni::{Command, OmniSettings, OmniWalk, Player};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The longest step or course (s).
pub const MAX_SECONDS: f64 = 3600.0;

/// One step of a course.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Step {
    /// Hold `command` for `seconds`.
    Drive {
        /// The command.
        command: Command,
        /// How long (s).
        seconds: f64,
    },
    /// Walk to (x, y) in the start frame and turn to `heading`, within `timeout` seconds.
    Goto {
        /// Target x (m).
        x: f64,
        /// Target y (m).
        y: f64,
        /// Target heading (rad).
        heading: f64,
        /// The most time it may take (s).
        timeout: f64,
    },
}

/// A random course: a new command every `every` seconds for `seconds`, drawn with `seed`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomCourse {
    /// Length (s).
    pub seconds: f64,
    /// Seconds between commands.
    pub every: f64,
    /// Seed of the draws.
    pub seed: u64,
    /// Share of the walk's range the draws come from (0, 1].
    #[serde(default = "gait::serde_field::one")]
    pub fraction: f64,
}

/// A course: its steps, or a random course.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Course {
    /// Free text.
    pub description: Option<String>,
    /// The scripted steps (empty for a random course).
    pub steps: Vec<Step>,
    /// The random course, if it is one.
    pub random: Option<RandomCourse>,
    /// The steps' commands are fractions of the walk's range (each component in [−1, 1], as the
    /// league's example policy takes them), not m/s and rad/s.
    pub relative: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Wire {
    #[serde(default)]
    description: Option<String>,
    #[serde(default)]
    relative: bool,
    #[serde(default)]
    step: Vec<WireStep>,
    #[serde(default)]
    random: Option<RandomCourse>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WireStep {
    vx: Option<f64>,
    vy: Option<f64>,
    wz: Option<f64>,
    seconds: Option<f64>,
    goto: Option<[f64; 3]>,
    timeout: Option<f64>,
}

fn seconds_ok(name: &str, v: f64) -> Result<(), String> {
    if v.is_finite() && v > 0.0 && v <= MAX_SECONDS {
        Ok(())
    } else {
        Err(format!("{name} = {v}: must be in (0, {MAX_SECONDS}] s"))
    }
}

impl Course {
    /// Parses a course file's TOML text; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<Course, String> {
        let wire: Wire =
            toml::from_str(text).map_err(|e| match crate::toml_error_line(text, &e) {
                Some(line) => format!("{file}:{line}: {}", e.message()),
                None => format!("{file}: {}", e.message()),
            })?;
        let err = |i: usize, m: String| format!("{file}: step {}: {m}", i + 1);
        let mut steps = Vec::new();
        for (i, s) in wire.step.iter().enumerate() {
            let drive = s.vx.is_some() || s.vy.is_some() || s.wz.is_some() || s.seconds.is_some();
            match (drive, s.goto) {
                (true, Some(_)) | (false, None) => {
                    return Err(err(
                        i,
                        "give either a command (vx, vy, wz) with seconds, or goto = [x, y, heading]"
                            .into(),
                    ));
                }
                (true, None) => {
                    if s.timeout.is_some() {
                        return Err(err(i, "timeout belongs to a goto step".into()));
                    }
                    let seconds = s
                        .seconds
                        .ok_or_else(|| err(i, "a command step needs seconds".into()))?;
                    seconds_ok("seconds", seconds).map_err(|m| err(i, m))?;
                    let command = Command {
                        vx: s.vx.unwrap_or(0.0),
                        vy: s.vy.unwrap_or(0.0),
                        wz: s.wz.unwrap_or(0.0),
                    };
                    for (n, v) in [("vx", command.vx), ("vy", command.vy), ("wz", command.wz)] {
                        if !v.is_finite() {
                            return Err(err(i, format!("{n} = {v}: must be a finite number")));
                        }
                    }
                    steps.push(Step::Drive { command, seconds });
                }
                (false, Some([x, y, heading])) => {
                    for (n, v) in [("goto x", x), ("goto y", y), ("goto heading", heading)] {
                        if !(v.is_finite() && v.abs() <= 1000.0) {
                            return Err(err(
                                i,
                                format!("{n} = {v}: must be a number in [-1000, 1000]"),
                            ));
                        }
                    }
                    let timeout = s.timeout.unwrap_or(30.0);
                    seconds_ok("timeout", timeout).map_err(|m| err(i, m))?;
                    steps.push(Step::Goto {
                        x,
                        y,
                        heading,
                        timeout,
                    });
                }
            }
        }
        if let Some(r) = &wire.random {
            if !steps.is_empty() {
                return Err(format!(
                    "{file}: a course is either [[step]]s or [random], not both"
                ));
            }
            seconds_ok("random.seconds", r.seconds).map_err(|m| format!("{file}: {m}"))?;
            seconds_ok("random.every", r.every).map_err(|m| format!("{file}: {m}"))?;
            if !(r.fraction.is_finite() && r.fraction > 0.0 && r.fraction <= 1.0) {
                return Err(format!(
                    "{file}: random.fraction = {}: must be in (0, 1]",
                    r.fraction
                ));
            }
        } else if steps.is_empty() {
            return Err(format!("{file}: no steps: give [[step]]s or [random]"));
        }
        let total: f64 = steps.iter().map(|s| s.seconds()).sum();
        if total > MAX_SECONDS {
            return Err(format!(
                "{file}: the steps last up to {total} s: at most {MAX_SECONDS} s"
            ));
        }
        if wire.relative {
            for (i, s) in steps.iter().enumerate() {
                if let Step::Drive { command, .. } = s {
                    for (n, v) in [("vx", command.vx), ("vy", command.vy), ("wz", command.wz)] {
                        if v.abs() > 1.0 {
                            return Err(err(
                                i,
                                format!(
                                    "{n} = {v}: must be in [-1, 1] (relative = true: a fraction of the walk's range)"
                                ),
                            ));
                        }
                    }
                }
            }
        }
        Ok(Course {
            description: wire.description,
            steps,
            random: wire.random,
            relative: wire.relative,
        })
    }

    /// Reads a course file.
    pub fn load(path: &Path) -> Result<Course, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        Course::parse(&path.display().to_string(), &text)
    }

    /// The steps for a walk with `settings`: the scripted steps, their commands checked against
    /// the walk's range, or the random course's draws. `file` names the course in errors.
    pub fn steps_for(&self, settings: &OmniSettings, file: &str) -> Result<Vec<Step>, String> {
        if let Some(r) = &self.random {
            let mut rng = ChaCha8Rng::seed_from_u64(r.seed);
            let n = (r.seconds / r.every).ceil() as usize;
            let g = &settings.range;
            let f = r.fraction;
            return Ok((0..n)
                .map(|k| {
                    let seconds = (r.seconds - k as f64 * r.every).min(r.every);
                    let command = Command {
                        vx: uniform(&mut rng, [-g.backward * f, g.forward * f]),
                        vy: uniform(&mut rng, [-g.lateral * f, g.lateral * f]),
                        wz: uniform(&mut rng, [-g.turn * f, g.turn * f]),
                    };
                    Step::Drive { command, seconds }
                })
                .collect());
        }
        let g = &settings.range;
        let mut steps = self.steps.clone();
        for (i, s) in steps.iter_mut().enumerate() {
            if let Step::Drive { command, .. } = s {
                if self.relative {
                    let c = *command;
                    *command = Command {
                        vx: c.vx * if c.vx >= 0.0 { g.forward } else { g.backward },
                        vy: c.vy * g.lateral,
                        wz: c.wz * g.turn,
                    };
                }
                settings
                    .check_command(*command)
                    .map_err(|m| format!("{file}: step {}: {m}", i + 1))?;
            }
        }
        Ok(steps)
    }
}

impl Step {
    /// Its duration, or its timeout.
    pub fn seconds(&self) -> f64 {
        match *self {
            Step::Drive { seconds, .. } => seconds,
            Step::Goto { timeout, .. } => timeout,
        }
    }
}

pub use crate::goto::{GoTo, Steering, wrap};

/// What one step of a course measured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepResult {
    /// The step.
    pub step: Step,
    /// Seconds it took (a command step: its duration, unless the course ended in it).
    pub seconds: f64,
    /// A command step: the velocity achieved over its second half, (vx, vy, wz) in the frame of
    /// the robot at that half's start.
    pub achieved: Option<[f64; 3]>,
    /// A goto step: whether it reached its waypoint in time.
    pub reached: Option<bool>,
    /// A goto step: distance to its waypoint at its end (m).
    pub position_error: Option<f64>,
    /// A goto step: heading error at its end (rad).
    pub heading_error: Option<f64>,
}

impl StepResult {
    /// A command step's tracking error: achieved − commanded, (vx, vy, wz).
    pub fn tracking_error(&self) -> Option<[f64; 3]> {
        match (self.step, self.achieved) {
            (Step::Drive { command, .. }, Some(a)) => {
                let c = command.to_array();
                Some([a[0] - c[0], a[1] - c[1], a[2] - c[2]])
            }
            _ => None,
        }
    }
}

/// What a course measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CourseResult {
    /// Every step was played (and every waypoint reached) without a fall.
    pub completed: bool,
    /// Seconds walked (until the end, the fall or a missed waypoint).
    pub time: f64,
    /// The robot fell while walking (a diverged simulation counts as a fall).
    pub fell: bool,
    /// It did not hold the initial posture while settling.
    pub unstable: bool,
    /// RMS distance (m) of the path from the planned one: from the path integrating the
    /// commands, or from the waypoints' polyline.
    pub path_rms: f64,
    /// RMS heading error (rad) against the commands' integrated heading (goto steps: against
    /// the waypoint's heading once reached, else the bearing of the leg).
    pub heading_rms: f64,
    /// Each step's measurements, in order (steps not reached are absent).
    pub steps: Vec<StepResult>,
    /// The path walked, (x, y, heading) in the start frame, one per control period.
    pub path: Vec<[f64; 3]>,
    /// The planned path, (x, y) in the start frame.
    pub planned: Vec<[f64; 2]>,
}

/// The distance from `p` to the segment a–b.
fn to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (vx, vy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = vx * vx + vy * vy;
    let u = if len2 > 0.0 {
        (((p[0] - a[0]) * vx + (p[1] - a[1]) * vy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - u * vx).hypot(p[1] - a[1] - u * vy)
}

/// Plays `steps` with `walk` on `plant` (the robot `robot`) under the protocol `cfg`'s noise:
/// placement jitter, settling into the walk's initial posture (P2 when not held), then the
/// steps, each tick's command going through the walk's [`Player`] (rate limits, standing), with
/// actuator noise and the plant's pushes; ends at the last step's end, a fall, or a waypoint
/// missed. `log` receives the torso and joints.
#[allow(clippy::too_many_arguments)]
pub fn run_course<P: Plant>(
    plant: &mut P,
    robot: &Robot,
    walk: &OmniWalk,
    steps: &[Step],
    cfg: &ExperimentConfig,
    goto: &GoTo,
    rng: &mut ChaCha8Rng,
    mut log: Option<&mut Trajectory>,
) -> Result<CourseResult, P::Error> {
    let noise = &cfg.noise;
    let period = plant.period();
    let start = Start::new(plant, &walk.gait, cfg, rng)?;
    let gait = start.gait;
    let rest_gait = robot.rest_gait();
    let mut targets = vec![0.0; robot.actuated.len()];
    let settle_ticks = ticks(cfg.settle_s, period);
    let mut result = CourseResult {
        completed: false,
        time: 0.0,
        fell: false,
        unstable: false,
        path_rms: 0.0,
        heading_rms: 0.0,
        steps: Vec::new(),
        path: Vec::new(),
        planned: vec![[0.0, 0.0]],
    };
    // Settling.
    for tick in 0..settle_ticks {
        let cmd = gait.settling_targets(&rest_gait, tick as f64 * period);
        let sensed = act(
            plant,
            robot,
            &cmd,
            noise.actuator_sd,
            false,
            rng,
            &mut targets,
            log.as_deref_mut().map(|l| &mut l.ctrl),
        )?;
        if sensed.diverged || robot.spec.fall.fallen(sensed.pos[2], sensed.up) {
            result.unstable = true;
            return Ok(result);
        }
    }
    let (p0, q0) = plant.torso()?;
    if start.drifted(p0, cfg) {
        result.unstable = true;
        return Ok(result);
    }
    let yaw0 = gait::steer::yaw_of(q0);
    let (s0, c0) = yaw0.sin_cos();
    let frame = |p: [f64; 3], q: [f64; 4]| -> [f64; 3] {
        let (ex, ey) = (p[0] - p0[0], p[1] - p0[1]);
        [
            c0 * ex + s0 * ey,
            -s0 * ex + c0 * ey,
            wrap(gait::steer::yaw_of(q) - yaw0),
        ]
    };
    let mut steering = Steering::new(gait.period());
    let mut player = Player::new(OmniWalk { gait, ..*walk }).with_control_period(period);
    let mut feedback = Feedback::commanded(&gait, period);
    let mut t = 0.0;
    // The planned pose (commands integrated), and the squared errors.
    let mut plan = [0.0f64; 3];
    let mut unwrapped = 0.0f64;
    let (mut sq_path, mut sq_head, mut samples) = (0.0, 0.0, 0usize);
    let mut last_waypoint = [0.0f64, 0.0];
    let mut pose = [0.0f64; 3];
    'steps: for step in steps {
        let t_start = t;
        let mut half: Option<(f64, [f64; 3], f64)> = None;
        let mut reached = false;
        let duration = step.seconds();
        let ticks = (duration / period + 1e-9).round().max(1.0) as usize;
        for k in 0..ticks {
            let command = match *step {
                Step::Drive { command, .. } => command,
                Step::Goto { x, y, heading, .. } => {
                    let (c, done) = goto.command(&walk.settings, &mut steering, [x, y, heading]);
                    if done {
                        reached = true;
                        break;
                    }
                    c
                }
            };
            // The controller's command is within range by construction; a script's was checked.
            let _ = player.command(command);
            let mut cmd = player.targets(feedback.time(t));
            feedback.correct(&mut cmd);
            let sensed = act(
                plant,
                robot,
                &cmd,
                noise.actuator_sd,
                true,
                rng,
                &mut targets,
                log.as_deref_mut().map(|l| &mut l.ctrl),
            )?;
            t += period;
            feedback.perceived(sensed, true);
            player.heard_heading(gait::steer::yaw_of(sensed.quat));
            let (p, q) = (sensed.pos, sensed.quat);
            if let Some(log) = log.as_deref_mut() {
                log.t.push(cfg.settle_s + t);
                log.torso.push([p[0], p[1], p[2], q[0], q[1], q[2], q[3]]);
                log.joints.push(plant.gait_angles());
            }
            let fallen = sensed.diverged || robot.spec.fall.fallen(p[2], sensed.up);
            if fallen {
                result.fell = true;
                result.time = t;
                result.steps.push(StepResult {
                    step: *step,
                    seconds: t - t_start,
                    achieved: None,
                    reached: matches!(step, Step::Goto { .. }).then_some(false),
                    position_error: None,
                    heading_error: None,
                });
                break 'steps;
            }
            let new = frame(p, q);
            unwrapped += wrap(new[2] - pose[2]);
            pose = new;
            steering.observe(t, pose);
            result.path.push(pose);
            // The plan and the errors.
            match *step {
                Step::Drive { command: c, .. } => {
                    let (s, co) = plan[2].sin_cos();
                    plan[0] += (co * c.vx - s * c.vy) * period;
                    plan[1] += (s * c.vx + co * c.vy) * period;
                    plan[2] += c.wz * period;
                    result.planned.push([plan[0], plan[1]]);
                    sq_path += (pose[0] - plan[0]).powi(2) + (pose[1] - plan[1]).powi(2);
                    sq_head += (unwrapped - plan[2]).powi(2);
                }
                Step::Goto { x, y, .. } => {
                    sq_path += to_segment([pose[0], pose[1]], last_waypoint, [x, y]).powi(2);
                    let bearing = (y - last_waypoint[1]).atan2(x - last_waypoint[0]);
                    sq_head += wrap(pose[2] - bearing).powi(2);
                }
            }
            samples += 1;
            if half.is_none() && k + 1 >= ticks / 2 {
                half = Some((t, pose, unwrapped));
            }
        }
        let seconds = t - t_start;
        let mut r = StepResult {
            step: *step,
            seconds,
            achieved: None,
            reached: None,
            position_error: None,
            heading_error: None,
        };
        match *step {
            Step::Drive { .. } => {
                if let Some((th, ph, uh)) = half
                    && t - th > 0.0
                {
                    let dt = t - th;
                    let (s, c) = ph[2].sin_cos();
                    let (ex, ey) = (pose[0] - ph[0], pose[1] - ph[1]);
                    r.achieved = Some([
                        (c * ex + s * ey) / dt,
                        (-s * ex + c * ey) / dt,
                        (unwrapped - uh) / dt,
                    ]);
                }
                // A waypoint after commands is walked to from where the commands lead.
                last_waypoint = [plan[0], plan[1]];
            }
            Step::Goto { x, y, heading, .. } => {
                r.reached = Some(reached);
                r.position_error = Some((pose[0] - x).hypot(pose[1] - y));
                r.heading_error = Some(wrap(heading - pose[2]));
                last_waypoint = [x, y];
                // Commands after a waypoint are planned from it.
                plan = [x, y, unwrapped + wrap(heading - pose[2])];
                result.planned.push([x, y]);
                if !reached {
                    result.steps.push(r);
                    result.time = t;
                    break 'steps;
                }
            }
        }
        result.steps.push(r);
        result.time = t;
    }
    result.completed = !result.fell
        && result.steps.len() == steps.len()
        && result.steps.iter().all(|s| s.reached != Some(false));
    if samples > 0 {
        result.path_rms = (sq_path / samples as f64).sqrt();
        result.heading_rms = (sq_head / samples as f64).sqrt();
    }
    Ok(result)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::goto::tests::settings;
    use std::f64::consts::PI;

    #[test]
    fn a_course_file_parses_and_bad_fields_are_named() {
        let c = Course::parse(
            "c.toml",
            "[[step]]\nvx = 0.3\nseconds = 2\n[[step]]\ngoto = [1, 2, 0.5]\n",
        )
        .unwrap();
        assert_eq!(c.steps.len(), 2);
        assert!(matches!(c.steps[1], Step::Goto { timeout, .. } if timeout == 30.0));
        let e = Course::parse("c.toml", "[[step]]\nvx = 0.3\nseconds = -2\n").unwrap_err();
        assert_eq!(e, "c.toml: step 1: seconds = -2: must be in (0, 3600] s");
        let e = Course::parse("c.toml", "[[step]]\nvx = 0.3\nsecs = 2\n").unwrap_err();
        assert!(e.starts_with("c.toml:3: unknown field `secs`"), "{e}");
        let e = Course::parse(
            "c.toml",
            "[[step]]\nvx = 0.3\nseconds = 2\ngoto = [0, 0, 0]\n",
        )
        .unwrap_err();
        assert!(e.contains("step 1: give either"), "{e}");
        let c = Course::parse("c.toml", "[[step]]\nvx = 0.9\nseconds = 2\n").unwrap();
        let e = c.steps_for(&settings(), "c.toml").unwrap_err();
        assert_eq!(
            e,
            "c.toml: step 1: vx = 0.9: must be in [-0.2, 0.4] m/s (the walk's range)"
        );
        assert!(Course::parse("c.toml", "description = \"x\"\n").is_err());
        let c = Course::parse(
            "c.toml",
            "relative = true\n[[step]]\nvx = -0.5\nwz = 1\nseconds = 2\n",
        )
        .unwrap();
        let Step::Drive { command, .. } = c.steps_for(&settings(), "c.toml").unwrap()[0] else {
            panic!()
        };
        assert_eq!(command.to_array(), [-0.1, 0.0, 0.6]);
        let e = Course::parse("c.toml", "relative = true\n[[step]]\nvy = 2\nseconds = 2\n")
            .unwrap_err();
        assert!(
            e.starts_with("c.toml: step 1: vy = 2: must be in [-1, 1]"),
            "{e}"
        );
    }

    #[test]
    fn a_random_course_is_seeded_and_within_range() {
        let c = Course::parse("r.toml", "[random]\nseconds = 7\nevery = 2\nseed = 3\n").unwrap();
        let a = c.steps_for(&settings(), "r.toml").unwrap();
        assert_eq!(a, c.steps_for(&settings(), "r.toml").unwrap());
        assert_eq!(a.len(), 4);
        assert_eq!(a.iter().map(|s| s.seconds()).sum::<f64>(), 7.0);
        for s in &a {
            let Step::Drive { command, .. } = s else {
                panic!()
            };
            settings().check_command(*command).unwrap();
        }
    }

    #[test]
    fn distance_to_a_segment() {
        assert_eq!(to_segment([1.0, 1.0], [0.0, 0.0], [2.0, 0.0]), 1.0);
        assert_eq!(to_segment([3.0, 0.0], [0.0, 0.0], [2.0, 0.0]), 1.0);
        assert_eq!(wrap(3.0 * PI), PI);
    }
}
