//! Calibration against the real SimSpark: read the per-cycle logs measured there (`data/simspark/`,
//! its README documents every column, frame and sign) and replay their commands on a robot of ours.
//!
//! A log holds, for every 20 ms agent cycle, the perception (22 joint angles, torso pose from the
//! monitor, gyro, foot forces) and the agent's reply (a velocity per hinge, the target it aimed at).
//! [`replay`] puts our model in the log's state where the robot stands (or hangs in the air) after
//! landing, then plays the log cycle by cycle, in one of two modes ([`ReplayMode`]):
//!
//! * `loop` — our servo's velocity loop on the log's *targets*, v = K·(q* − q) from our own joint
//!   angles, clamped, acting one cycle late as SimSpark does (`command_delay`): the whole
//!   actuation chain, as a walk plays it;
//! * `open` — the log's *velocities* as recorded, open loop: the bare motor.
//!
//! and compares the joint angles, the torso's path and height ([`Comparison`]); for a step
//! response it reports the overshoot and settling time of both simulators ([`StepFigures`]).
//!
//! SimSpark's joints (`hj1`, `laj1`, …, `rlj6`) map to the model's actuators by effector name
//! (`he1`, `lae1`, …, `rle6`, the names SimSpark's effectors have and our Nao's actuators carry),
//! with signs derived from the joints' axes: [`SIMSPARK_AXES`] are SimSpark's at its zero pose
//! (torso frame x right, y forward, z up), compared with the model's own.

use crate::robot::Robot;
use crate::servo::ServoSpec;
use mujoco_rs::prelude::*;
use std::collections::VecDeque;
use std::fmt;
use std::path::Path;

/// SimSpark's 22 hinge joints in the logs' column order.
pub const SIMSPARK_JOINTS: [&str; 22] = [
    "hj1", "hj2", "laj1", "laj2", "laj3", "laj4", "raj1", "raj2", "raj3", "raj4", "llj1", "llj2",
    "llj3", "llj4", "llj5", "llj6", "rlj1", "rlj2", "rlj3", "rlj4", "rlj5", "rlj6",
];

const H: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// Each SimSpark joint's axis at the zero pose (arms pointing forward), in SimSpark's torso frame
/// (x right, y forward, z up), from the data README (`nao.rsg`).
pub const SIMSPARK_AXES: [[f64; 3]; 22] = [
    [0.0, 0.0, 1.0], // hj1 head yaw
    [1.0, 0.0, 0.0], // hj2 head pitch
    [1.0, 0.0, 0.0], // laj1 shoulder pitch
    [0.0, 0.0, 1.0], // laj2 shoulder roll
    [0.0, 1.0, 0.0], // laj3 elbow yaw
    [0.0, 0.0, 1.0], // laj4 elbow roll
    [1.0, 0.0, 0.0], // raj1
    [0.0, 0.0, 1.0], // raj2
    [0.0, 1.0, 0.0], // raj3
    [0.0, 0.0, 1.0], // raj4
    [-H, 0.0, -H],   // llj1 hip yaw-pitch
    [0.0, 1.0, 0.0], // llj2 hip roll
    [1.0, 0.0, 0.0], // llj3 hip pitch
    [1.0, 0.0, 0.0], // llj4 knee
    [1.0, 0.0, 0.0], // llj5 ankle pitch
    [0.0, 1.0, 0.0], // llj6 ankle roll
    [-H, 0.0, H],    // rlj1
    [0.0, 1.0, 0.0], // rlj2
    [1.0, 0.0, 0.0], // rlj3
    [1.0, 0.0, 0.0], // rlj4
    [1.0, 0.0, 0.0], // rlj5
    [0.0, 1.0, 0.0], // rlj6
];

/// SimSpark's agent cycle (s): one perception, one command.
pub const CYCLE: f64 = 0.02;

/// A log could not be read, or does not fit the robot.
#[derive(Debug, Clone, PartialEq)]
pub struct LogError(pub String);

impl fmt::Display for LogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for LogError {}

/// One agent cycle of a log.
#[derive(Debug, Clone)]
pub struct Row {
    /// Server time (s).
    pub t_sim: f64,
    /// The phase: `init`, `land`, `settle`, `walk`, `hold`, `step`, `back`, `hold2`, ...
    pub phase: String,
    /// Perceived joint angles (rad, SimSpark's signs), [`SIMSPARK_JOINTS`] order.
    pub q: [f64; 22],
    /// Velocities sent this cycle (rad/s, after the clamp).
    pub v: [f64; 22],
    /// Targets (rad, SimSpark's signs); `None` for joints not driven (v = 0).
    pub target: [Option<f64>; 22],
    /// Torso centre (world, m).
    pub torso: [f64; 3],
    /// The torso's right, forward and up axes in world coordinates.
    pub axes: [[f64; 3]; 3],
    /// Gyro (deg/s, SimSpark torso frame).
    pub gyro: [f64; 3],
}

/// A per-cycle log of the real SimSpark.
#[derive(Debug, Clone)]
pub struct Log {
    /// The file's name (without folders).
    pub name: String,
    /// Its rows, one per cycle.
    pub rows: Vec<Row>,
}

impl Log {
    /// Reads a log CSV (`walk_*.csv`, `step_*.csv` of `data/simspark/`).
    pub fn read(path: &Path) -> Result<Log, LogError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| LogError(format!("{}: {e}", path.display())))?;
        let name = path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into(),
        );
        Log::parse(&text, &name)
    }

    /// Parses a log's text; `name` names it in errors.
    pub fn parse(text: &str, name: &str) -> Result<Log, LogError> {
        let mut lines = text.lines();
        let header: Vec<&str> = lines
            .next()
            .ok_or_else(|| LogError(format!("{name}: empty file")))?
            .split(',')
            .collect();
        let col = |c: String| {
            header.iter().position(|h| *h == c).ok_or_else(|| {
                LogError(format!(
                    "{name}: no column '{c}' (a SimSpark log: see data/simspark/README.txt)"
                ))
            })
        };
        let joint_cols = |prefix: &str| -> Result<Vec<usize>, LogError> {
            SIMSPARK_JOINTS
                .iter()
                .map(|j| {
                    let j = if prefix == "v_" {
                        effector(j)
                    } else {
                        j.to_string()
                    };
                    col(format!("{prefix}{j}"))
                })
                .collect()
        };
        let (qc, vc, tc) = (joint_cols("q_")?, joint_cols("v_")?, joint_cols("tgt_")?);
        let three = |p: &str, s: [&str; 3]| -> Result<[usize; 3], LogError> {
            Ok([
                col(format!("{p}{}", s[0]))?,
                col(format!("{p}{}", s[1]))?,
                col(format!("{p}{}", s[2]))?,
            ])
        };
        let torso = three("torso_", ["x", "y", "z"])?;
        let w = ["wx", "wy", "wz"];
        let axes = [
            three("torso_right_", w)?,
            three("torso_fwd_", w)?,
            three("torso_up_", w)?,
        ];
        let gyro = three("gyr_", ["x", "y", "z"])?;
        let (t_col, phase_col) = (col("t_sim".into())?, col("phase".into())?);
        let mut rows = Vec::new();
        for (i, line) in lines.enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let cells: Vec<&str> = line.split(',').collect();
            let at = |c: usize| -> Result<f64, LogError> {
                let cell = cells.get(c).copied().unwrap_or("");
                let v: f64 = cell.trim().parse().map_err(|_| {
                    LogError(format!(
                        "{name}: line {}: column '{}': '{cell}' is not a number",
                        i + 2,
                        header[c]
                    ))
                })?;
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(LogError(format!(
                        "{name}: line {}: column '{}' = {v}: not finite",
                        i + 2,
                        header[c]
                    )))
                }
            };
            let opt = |c: usize| -> Result<Option<f64>, LogError> {
                match cells.get(c).map(|s| s.trim()) {
                    None | Some("") => Ok(None),
                    Some(_) => at(c).map(Some),
                }
            };
            let mut row = Row {
                t_sim: at(t_col)?,
                phase: cells.get(phase_col).unwrap_or(&"").trim().to_string(),
                q: [0.0; 22],
                v: [0.0; 22],
                target: [None; 22],
                torso: [0.0; 3],
                axes: [[0.0; 3]; 3],
                gyro: [0.0; 3],
            };
            for j in 0..22 {
                row.q[j] = at(qc[j])?;
                row.v[j] = at(vc[j])?;
                row.target[j] = opt(tc[j])?;
            }
            for k in 0..3 {
                row.torso[k] = at(torso[k])?;
                row.gyro[k] = at(gyro[k])?;
                for a in 0..3 {
                    row.axes[a][k] = at(axes[a][k])?;
                }
            }
            rows.push(row);
        }
        let log = Log {
            name: name.to_string(),
            rows,
        };
        log.start()?;
        Ok(log)
    }

    /// The first row after landing (the first whose phase is neither `init` nor `land`): where
    /// the replay starts, with the robot at rest on the ground or hanging in the air.
    pub fn start(&self) -> Result<usize, LogError> {
        let k = self
            .rows
            .iter()
            .position(|r| r.phase != "init" && r.phase != "land")
            .ok_or_else(|| LogError(format!("{}: no row after the 'land' phase", self.name)))?;
        if k == 0 || self.rows.len() < k + 2 {
            return Err(LogError(format!(
                "{}: the replay needs a cycle before the first one after landing, and one after it",
                self.name
            )));
        }
        Ok(k)
    }

    /// The single-joint step of a step-response log (None for a walk or a log without one).
    pub fn step(&self) -> Option<Step> {
        if self.kind() == LogKind::Walk {
            return None;
        }
        let s = self.rows.iter().position(|r| r.phase == "step")?;
        let n = self.rows[s..]
            .iter()
            .take_while(|r| r.phase == "step")
            .count();
        let (before, at) = (&self.rows[s.checked_sub(1)?], &self.rows[s]);
        (0..22).find_map(|j| {
            let (from, to) = (before.target[j]?, at.target[j]?);
            ((to - from).abs() > 1e-6).then_some(Step {
                joint: j,
                row: s,
                rows: n,
                from,
                to,
            })
        })
    }

    /// What the log records: a walk, or a single-joint step standing or airborne.
    pub fn kind(&self) -> LogKind {
        if self.rows.iter().any(|r| r.phase == "walk") {
            LogKind::Walk
        } else if self.rows.iter().any(|r| r.phase == "step") {
            let k = self.start().unwrap_or(0);
            if self.rows[k].torso[2] > 2.0 {
                LogKind::StepAirborne
            } else {
                LogKind::StepStanding
            }
        } else {
            LogKind::Other
        }
    }

    /// The agent's loop gain K (1/s) the log was made with: the median of v / (q* − q) over the
    /// cycles whose command was neither clamped nor tiny.
    pub fn gain(&self, max_speed: f64) -> Option<f64> {
        let mut ks: Vec<f64> = self
            .rows
            .iter()
            .flat_map(|r| {
                (0..22).filter_map(move |j| {
                    let e = r.target[j]? - r.q[j];
                    (e.abs() > 0.01 && r.v[j].abs() < 0.95 * max_speed).then(|| r.v[j] / e)
                })
            })
            .collect();
        if ks.is_empty() {
            return None;
        }
        ks.sort_by(f64::total_cmp);
        Some(ks[ks.len() / 2])
    }
}

/// A step-response log's step: one joint's target moved from `from` to `to` for `rows` cycles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The joint, an index into [`SIMSPARK_JOINTS`].
    pub joint: usize,
    /// The step's first row.
    pub row: usize,
    /// Its length in rows (the `step` phase).
    pub rows: usize,
    /// The target before (rad, SimSpark's sign).
    pub from: f64,
    /// The target during the step.
    pub to: f64,
}

/// What a log records.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogKind {
    /// A walk (`walk` phase).
    Walk,
    /// A single-joint step response with the robot standing.
    StepStanding,
    /// A single-joint step response in free fall: actuator and delay alone.
    StepAirborne,
    /// Anything else.
    Other,
}

impl LogKind {
    /// `walk`, `step standing`, `step airborne`, `other`.
    pub fn name(self) -> &'static str {
        match self {
            LogKind::Walk => "walk",
            LogKind::StepStanding => "step standing",
            LogKind::StepAirborne => "step airborne",
            LogKind::Other => "other",
        }
    }
}

/// A SimSpark joint's effector (`llj4` → `lle4`).
pub fn effector(joint: &str) -> String {
    joint.replacen('j', "e", 1)
}

/// Which commands a replay plays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReplayMode {
    /// Our velocity loop on the log's targets (the whole actuation chain).
    Loop,
    /// The log's velocities, open loop (the bare motor).
    Open,
    /// As [`ReplayMode::Loop`], with the joints the log leaves undriven (v = 0, no target: the
    /// Nao's hip yaw-pitch and arms in the walk logs) held by the same loop at their angle of the
    /// start row, as our evaluator holds the joints a walk does not move.
    Hold,
}

impl ReplayMode {
    /// `loop` or `open`.
    pub fn name(self) -> &'static str {
        match self {
            ReplayMode::Loop => "loop",
            ReplayMode::Open => "open",
            ReplayMode::Hold => "hold",
        }
    }
}

/// How a SimSpark joint drives one of the model's actuators.
#[derive(Debug, Clone, Copy)]
struct Link {
    /// Index into [`Robot::actuated`].
    actuated: usize,
    /// Model angle = sign × SimSpark angle.
    sign: f64,
}

/// The links of [`SIMSPARK_JOINTS`] to the robot's actuators, signs from the axes.
fn links(robot: &Robot) -> Result<[Link; 22], LogError> {
    let m = &robot.model;
    let mut data = MjData::new(m);
    robot.set_pose(&mut data, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.0], |_| {
        Some(0.0)
    });
    let mut out = [Link {
        actuated: 0,
        sign: 1.0,
    }; 22];
    for (j, name) in SIMSPARK_JOINTS.iter().enumerate() {
        let eff = effector(name);
        let a = robot
            .actuated
            .iter()
            .position(|a| a.effector == eff)
            .ok_or_else(|| {
                LogError(format!(
                    "robot '{}' has no actuator named '{eff}' (SimSpark's effector of {name}); the \
                 calibration maps SimSpark's joints by effector name",
                    robot.name()
                ))
            })?;
        let jid = m
            .name_to_id(MjtObjBase::mjOBJ_JOINT, &robot.actuated[a].joint)
            .expect("an actuated joint exists");
        let ours = data.xaxis()[jid];
        let [xs, ys, zs] = SIMSPARK_AXES[j];
        // SimSpark (x right, y forward) to ours (x forward, y left).
        let theirs = [ys, -xs, zs];
        let dot: f64 = (0..3).map(|k| ours[k] * theirs[k]).sum();
        if dot.abs() < 0.9 {
            return Err(LogError(format!(
                "robot '{}': joint '{}' (axis {ours:?} at the zero pose) is not along SimSpark's \
                 {name} axis {theirs:?}",
                robot.name(),
                robot.actuated[a].joint
            )));
        }
        out[j] = Link {
            actuated: a,
            sign: dot.signum(),
        };
    }
    Ok(out)
}

/// The unit quaternion (w, x, y, z) of a rotation matrix given by its columns.
fn quat_of_columns(c: [[f64; 3]; 3]) -> [f64; 4] {
    // m[i][j] = column j, row i.
    let m = |i: usize, j: usize| c[j][i];
    let tr = m(0, 0) + m(1, 1) + m(2, 2);
    let q = if tr > 0.0 {
        let s = (tr + 1.0).sqrt() * 2.0;
        [
            0.25 * s,
            (m(2, 1) - m(1, 2)) / s,
            (m(0, 2) - m(2, 0)) / s,
            (m(1, 0) - m(0, 1)) / s,
        ]
    } else if m(0, 0) > m(1, 1) && m(0, 0) > m(2, 2) {
        let s = (1.0 + m(0, 0) - m(1, 1) - m(2, 2)).sqrt() * 2.0;
        [
            (m(2, 1) - m(1, 2)) / s,
            0.25 * s,
            (m(0, 1) + m(1, 0)) / s,
            (m(0, 2) + m(2, 0)) / s,
        ]
    } else if m(1, 1) > m(2, 2) {
        let s = (1.0 + m(1, 1) - m(0, 0) - m(2, 2)).sqrt() * 2.0;
        [
            (m(0, 2) - m(2, 0)) / s,
            (m(0, 1) + m(1, 0)) / s,
            0.25 * s,
            (m(1, 2) + m(2, 1)) / s,
        ]
    } else {
        let s = (1.0 + m(2, 2) - m(0, 0) - m(1, 1)).sqrt() * 2.0;
        [
            (m(1, 0) - m(0, 1)) / s,
            (m(0, 2) + m(2, 0)) / s,
            (m(1, 2) + m(2, 1)) / s,
            0.25 * s,
        ]
    };
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    q.map(|v| v / n)
}

/// Our torso's rotation (columns x forward, y left, z up) from a row's SimSpark axes.
fn torso_columns(r: &Row) -> [[f64; 3]; 3] {
    let [right, fwd, up] = r.axes;
    [fwd, right.map(|v| -v), up]
}

/// One simulated cycle of a replay on our model.
#[derive(Debug, Clone)]
pub struct Sample {
    /// Joint angles (rad, SimSpark's signs), [`SIMSPARK_JOINTS`] order.
    pub q: [f64; 22],
    /// Torso centre (world, m).
    pub torso: [f64; 3],
    /// Whether the robot's fall rule says fallen.
    pub fallen: bool,
}

/// A replay: our model's state at each row from the start on (index 0 = the log's start row).
#[derive(Debug, Clone)]
pub struct Replay {
    /// The log's row where the replay starts.
    pub start: usize,
    /// Commands played.
    pub mode: ReplayMode,
    /// The loop gain used (1/s).
    pub gain: f64,
    /// Our state at rows `start`, `start + 1`, ...
    pub samples: Vec<Sample>,
}

/// Replays `log` on `robot` (a `velocity_loop` robot whose actuators carry SimSpark's effector
/// names), from its first row after landing to its end. `gain` is the loop gain for
/// [`ReplayMode::Loop`] (None: the log's own, [`Log::gain`]); the clamp is the robot's `max_speed`
/// and the delay its `command_delay`.
pub fn replay(
    robot: &Robot,
    log: &Log,
    mode: ReplayMode,
    gain: Option<f64>,
) -> Result<Replay, LogError> {
    let ServoSpec::VelocityLoop {
        max_speed,
        gain: robot_gain,
        max_force,
    } = robot.spec.servo
    else {
        return Err(LogError(format!(
            "robot '{}': the calibration replays SimSpark's velocity commands, so it needs a \
             velocity_loop servo",
            robot.name()
        )));
    };
    if (robot.spec.control_period - CYCLE).abs() > 1e-9 {
        return Err(LogError(format!(
            "robot '{}': control_period = {} s; SimSpark's logs have {CYCLE} s cycles",
            robot.name(),
            robot.spec.control_period
        )));
    }
    let links = links(robot)?;
    let gain = gain.or_else(|| log.gain(max_speed)).unwrap_or(robot_gain);
    let k0 = log.start()?;
    let (prev, first) = (&log.rows[k0 - 1], &log.rows[k0]);
    let mut data = MjData::new(&robot.model);
    // Joint angles of the start row; the floating base at the row's torso pose.
    let angle_of = |name: &str| {
        links
            .iter()
            .zip(0..22)
            .find(|(l, _)| robot.actuated[l.actuated].joint == name)
            .map(|(l, j)| l.sign * first.q[j])
    };
    robot.set_pose(
        &mut data,
        first.torso,
        quat_of_columns(torso_columns(first)),
        angle_of,
    );
    let airborne = log.kind() == LogKind::StepAirborne;
    if !airborne && let Some(r) = robot.root_qpos {
        // On the ground: soles on the floor as our contact has them (the monitor's heights come in
        // steps of 5 mm, and our contact is not ODE's).
        data.forward();
        let bottom = crate::robot::geom_spans(&robot.model, &data, true)
            .iter()
            .map(|g| g.1)
            .fold(f64::INFINITY, f64::min);
        if bottom.is_finite() {
            data.qpos_mut()[r + 2] -= bottom;
        }
    }
    // Velocities: each joint moves at the command that acts in the coming step (sent a cycle
    // before); the torso turning at the gyro's rate and, in the air, falling at the speed the
    // monitor measured (on the ground it rests: the monitor's 5 mm steps make its differences
    // noise).
    {
        let qvel = data.qvel_mut();
        qvel.iter_mut().for_each(|v| *v = 0.0);
        for (j, l) in links.iter().enumerate() {
            qvel[robot.actuated[l.actuated].dof] = l.sign * prev.v[j];
        }
        if let Some(r) = robot.root_qpos {
            let dof = robot.model.jnt_dofadr()[robot
                .model
                .jnt_qposadr()
                .iter()
                .position(|&a| a as usize == r)
                .expect("the root joint")] as usize;
            if airborne {
                for k in 0..3 {
                    qvel[dof + k] = (first.torso[k] - prev.torso[k]) / CYCLE;
                }
            }
            let g = first.gyro.map(f64::to_radians);
            // Gyro in SimSpark's torso frame (x right, y forward) to ours (x forward, y left).
            qvel[dof + 3] = g[1];
            qvel[dof + 4] = -g[0];
            qvel[dof + 5] = g[2];
        }
    }
    data.forward();
    let sample = |data: &MjData<&MjModel>| {
        let qpos = data.qpos();
        let t = robot.torso;
        Sample {
            q: std::array::from_fn(|j| {
                links[j].sign * qpos[robot.actuated[links[j].actuated].qpos]
            }),
            torso: data.xpos()[t],
            fallen: robot.spec.fall.fallen(data.xpos()[t][2], data.xmat()[t][8]),
        }
    };
    let mut samples = vec![sample(&data)];
    let held = samples[0].q;
    let delay = robot.spec.command_delay as usize;
    // Commands in flight: the ones the log sent in the cycles before the start.
    let mut queue: VecDeque<[f64; 22]> = (0..delay)
        .map(|d| log.rows[k0.saturating_sub(delay - d)].v)
        .collect();
    let mut motors = crate::servo::VelocityMotors::default();
    let drives = robot.drives();
    let mut velocity = vec![0.0; robot.actuated.len()];
    for k in k0..log.rows.len() - 1 {
        let row = &log.rows[k];
        let now = samples.last().expect("a sample").q;
        let command: [f64; 22] = match mode {
            ReplayMode::Open => row.v,
            ReplayMode::Loop | ReplayMode::Hold => std::array::from_fn(|j| {
                let target = match (row.target[j], mode) {
                    (Some(t), _) => t,
                    (None, ReplayMode::Hold) => held[j],
                    (None, _) => return 0.0,
                };
                (gain * (target - now[j])).clamp(-max_speed, max_speed)
            }),
        };
        queue.push_back(command);
        let acting = queue.pop_front().expect("a command");
        velocity.iter_mut().for_each(|v| *v = 0.0);
        for (j, l) in links.iter().enumerate() {
            velocity[l.actuated] = l.sign * acting[j];
        }
        motors.drive(
            &mut data,
            &drives,
            &velocity,
            max_force,
            robot.control_steps,
        );
        if data.qpos().iter().any(|v| !v.is_finite()) {
            return Err(LogError(format!(
                "{}: the simulation diverged at row {}",
                log.name,
                k + 1
            )));
        }
        samples.push(sample(&data));
    }
    Ok(Replay {
        start: k0,
        mode,
        gain,
        samples,
    })
}

/// Overshoot and settling of one step response.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StepFigures {
    /// Largest excursion past the new target, % of the step.
    pub overshoot_pct: f64,
    /// Time from the step until the angle stays within 5 % of the step of the target (s); the
    /// phase's length when it never does.
    pub settling_s: f64,
}

/// How a replay compares with the log.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Comparison {
    /// The log's file name.
    pub log: String,
    /// `walk`, `step standing`, `step airborne`.
    pub kind: String,
    /// `loop` or `open`.
    pub mode: String,
    /// The loop gain (1/s).
    pub gain: f64,
    /// Cycles compared.
    pub cycles: usize,
    /// The joints compared: the stepped one for a step response, the driven ones for a walk.
    pub joints: Vec<String>,
    /// RMS of our angle minus SimSpark's over those joints and cycles (rad).
    pub joint_rms: f64,
    /// The step response's figures in SimSpark and ours (step responses only).
    pub step: Option<[StepFigures; 2]>,
    /// RMS of the torso's horizontal position error, both paths from their start (m).
    pub path_rms: f64,
    /// The torso's final displacement (x, y, m, world) in SimSpark and ours.
    pub displacement: [[f64; 2]; 2],
    /// RMS of the torso height error (m).
    pub height_rms: f64,
    /// The time (s from the start row) our model fell by its fall rule, if it did.
    pub fell_at: Option<f64>,
    /// Whether SimSpark's robot stayed up to the end of the log (its own rule: torso above 0.25 m,
    /// tilt below 60°).
    pub simspark_upright: bool,
}

fn rms(it: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for e in it {
        s += e * e;
        n += 1;
    }
    if n == 0 { 0.0 } else { (s / n as f64).sqrt() }
}

fn step_figures(q: impl Iterator<Item = f64>, from: f64, to: f64) -> StepFigures {
    let size = to - from;
    let qs: Vec<f64> = q.collect();
    let over = qs
        .iter()
        .map(|&v| (v - to) * size.signum())
        .fold(0.0, f64::max);
    let within = |v: f64| (v - to).abs() <= 0.05 * size.abs();
    let last_out = qs.iter().rposition(|&v| !within(v));
    StepFigures {
        overshoot_pct: 100.0 * over / size.abs(),
        settling_s: last_out.map_or(0.0, |i| (i + 1) as f64 * CYCLE),
    }
}

/// Compares a replay with its log.
pub fn compare(log: &Log, replay: &Replay) -> Comparison {
    let k0 = replay.start;
    let rows = &log.rows[k0..k0 + replay.samples.len()];
    let kind = log.kind();
    let (joints, step): (Vec<usize>, _) = match log.step() {
        Some(st) => {
            let j = st.joint;
            let range =
                st.row.saturating_sub(k0)..(st.row + st.rows).saturating_sub(k0).min(rows.len());
            let theirs = step_figures(rows[range.clone()].iter().map(|r| r.q[j]), st.from, st.to);
            let ours = step_figures(replay.samples[range].iter().map(|s| s.q[j]), st.from, st.to);
            (vec![j], Some([theirs, ours]))
        }
        _ => (
            (0..22)
                .filter(|&j| rows.iter().any(|r| r.target[j].is_some()))
                .collect(),
            None,
        ),
    };
    let joint_rms = rms(rows
        .iter()
        .zip(&replay.samples)
        .flat_map(|(r, s)| joints.iter().map(move |&j| s.q[j] - r.q[j])));
    let (t0, o0) = (rows[0].torso, replay.samples[0].torso);
    let path_rms = rms(rows.iter().zip(&replay.samples).map(|(r, s)| {
        let d = [
            (s.torso[0] - o0[0]) - (r.torso[0] - t0[0]),
            (s.torso[1] - o0[1]) - (r.torso[1] - t0[1]),
        ];
        (d[0] * d[0] + d[1] * d[1]).sqrt()
    }));
    let height_rms = rms(rows
        .iter()
        .zip(&replay.samples)
        .map(|(r, s)| s.torso[2] - r.torso[2]));
    let (rl, sl) = (
        rows.last().expect("rows"),
        replay.samples.last().expect("samples"),
    );
    let fell_at = replay
        .samples
        .iter()
        .position(|s| s.fallen)
        .map(|i| i as f64 * CYCLE);
    let airborne = kind == LogKind::StepAirborne;
    let simspark_upright = airborne
        || rows
            .iter()
            .all(|r| r.torso[2] >= 0.25 && r.axes[2][2] >= 0.5);
    Comparison {
        log: log.name.clone(),
        kind: kind.name().into(),
        mode: replay.mode.name().into(),
        gain: replay.gain,
        cycles: replay.samples.len(),
        joints: joints
            .iter()
            .map(|&j| SIMSPARK_JOINTS[j].to_string())
            .collect(),
        joint_rms,
        step,
        path_rms,
        displacement: [
            [rl.torso[0] - t0[0], rl.torso[1] - t0[1]],
            [sl.torso[0] - o0[0], sl.torso[1] - o0[1]],
        ],
        height_rms,
        fell_at: if airborne { None } else { fell_at },
        simspark_upright,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn effectors_and_quaternions() {
        assert_eq!(effector("llj4"), "lle4");
        assert_eq!(effector("hj1"), "he1");
        let id = quat_of_columns([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        assert!((id[0] - 1.0).abs() < 1e-12);
        // 90° about z: x -> y, y -> -x.
        let q = quat_of_columns([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
        assert!(
            (q[0] - H).abs() < 1e-12 && (q[3] - H).abs() < 1e-12,
            "{q:?}"
        );
    }

    #[test]
    fn step_figures_measure_overshoot_and_settling() {
        // 0 -> 1 in 0.5, then 1.2, then at 1: 20 % overshoot, settled after the third sample.
        let f = step_figures([0.5, 1.2, 1.0, 1.0].into_iter(), 0.0, 1.0);
        assert!((f.overshoot_pct - 20.0).abs() < 1e-9);
        assert!((f.settling_s - 2.0 * CYCLE).abs() < 1e-12);
    }

    #[test]
    fn a_bad_cell_names_its_line_and_column() {
        let header = std::iter::once("cycle,t_sim,t_walk,phase".to_string())
            .chain(SIMSPARK_JOINTS.iter().map(|j| format!("q_{j}")))
            .collect::<Vec<_>>()
            .join(",");
        let e = Log::parse(&format!("{header}\n"), "x.csv").unwrap_err();
        assert!(e.0.contains("x.csv: no column 'v_he1'"), "{e}");
    }
}
