//! The robot description file (TOML), as written: which model joint each gait joint drives, the
//! servo model, the fall rule, the default search space.

use crate::servo::ServoSpec;
use serde::Deserialize;
use std::collections::BTreeMap;

/// Which gait joint drives which model joint.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// The model's joint name.
    pub joint: String,
    /// +1 or −1: the model joint's angle is sign × the gait's angle (gait conventions: see `gait`).
    #[serde(default = "gait::serde_field::one")]
    pub sign: f64,
    /// The model angle (rad) where the gait's angle is zero: model = sign × gait + offset (e.g. a
    /// SimSpark Nao's arms point forward at zero, so its shoulders swing about +π/2).
    #[serde(default)]
    pub offset: f64,
}

/// How one gait joint drives its model joint: model angle = `sign` × gait angle + `offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitLink {
    /// Index into [`super::Robot::actuated`].
    pub index: usize,
    /// +1 or −1.
    pub sign: f64,
    /// Model angle at gait angle zero (rad).
    pub offset: f64,
}

impl GaitLink {
    /// The model joint's angle for a gait angle.
    pub fn to_model(&self, gait_angle: f64) -> f64 {
        self.sign * gait_angle + self.offset
    }

    /// The gait angle of a model joint's angle.
    pub fn to_gait(&self, model_angle: f64) -> f64 {
        self.sign * (model_angle - self.offset)
    }
}

/// The fall rule: fallen when the torso is lower than `min_height` or tilted so far that the z
/// component of its up vector is below `min_up`.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FallRule {
    /// Torso body origin height (m) below which the robot has fallen.
    pub min_height: f64,
    /// Minimum z component of the torso's up axis (cos of the tilt).
    pub min_up: f64,
}

impl FallRule {
    /// Whether a torso at `height` (m) whose up axis has z component `up` has fallen.
    pub fn fallen(&self, height: f64, up: f64) -> bool {
        height < self.min_height || up < self.min_up
    }
}

/// A search space named (`table1`, `table9`) or given as bounds per parameter.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum SpaceSpec {
    /// `table1` or `table9`.
    Named(String),
    /// `{ Oh = [-1, 0], ... }` — parameters not given take Table 1's bounds.
    Bounds(BTreeMap<String, [f64; 2]>),
}

/// The gait joints a description may list as `absent`: a walk is still a walk without them.
/// (The hip yaws are optional too and need not be listed: unmapped, they are absent.)
pub const MAY_BE_ABSENT: [&str; 6] = [
    "left_ankle_roll",
    "right_ankle_roll",
    "left_shoulder_pitch",
    "right_shoulder_pitch",
    "left_hip_yaw",
    "right_hip_yaw",
];

/// The largest `select` a robot description may give (walks raced by the selection stage).
pub const MAX_SELECT: usize = 100;

/// The largest `command_delay` a robot description may give (control periods).
pub const MAX_COMMAND_DELAY: u32 = 10;

/// The robot description file (TOML), as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Short name.
    pub name: String,
    /// MJCF or URDF path, relative to the description file.
    pub model: String,
    /// Where the model comes from.
    #[serde(default)]
    pub source: String,
    /// The body whose pose is the robot's pose.
    pub torso: String,
    /// Control period (s): targets are computed and sent at this rate.
    pub control_period: f64,
    /// Default search space.
    pub search_space: SpaceSpec,
    /// Torso height (m) when standing on straight legs; the robot is placed there.
    pub spawn_height: f64,
    /// Actuation model.
    pub servo: ServoSpec,
    /// Control periods between the perception a command answers and the period it acts in: 0 =
    /// the command computed from the state at the start of a period drives that period; 1 = it
    /// drives the next one (SimSpark applies every velocity command one full cycle late; so does
    /// the league server's default loop). At most [`MAX_COMMAND_DELAY`].
    #[serde(default)]
    pub command_delay: u32,
    /// Fall rule.
    pub fall: FallRule,
    /// Gait joint name → model joint (every gait joint but the optional hip yaws, unless
    /// `absent`).
    pub joints: BTreeMap<String, JointSpec>,
    /// Gait joints the robot does not have (only [`MAY_BE_ABSENT`]: the Unitree H1 has no ankle
    /// roll, some bipeds have no arms): their targets are dropped.
    #[serde(default)]
    pub absent: Vec<String>,
    /// Rest angles (rad) by model joint name; others rest at 0.
    #[serde(default)]
    pub rest: BTreeMap<String, f64>,
    /// The gait (preset name or file) commands use when none is given.
    #[serde(default)]
    pub default_gait: Option<String>,
    /// The selection stage `tfswalk optimize` runs on this robot when `--select` is not given
    /// (0 = none, the paper's protocol; the bundled robots have 0): the last N distinct
    /// best-so-far walks raced on fresh trials. `robot init` proposes 8: a new robot's 3-run
    /// fitness is easily fooled by lucky noise.
    #[serde(default)]
    pub select: usize,
    /// The paper's PSO settings that `optimize --algo pso` uses on this robot: `table2` (the
    /// Robonova-I's, the default) or `table8` (the 3D-soccer Nao's).
    #[serde(default)]
    pub pso: PsoSettings,
}

/// Which of the paper's PSO tables a robot is optimized with (its description's `pso` field).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PsoSettings {
    /// Table 2 (Robonova-I): 20 particles.
    #[default]
    Table2,
    /// Table 8 (3D soccer Nao): 200 particles.
    Table8,
}

impl RobotSpec {
    /// The joints named in a PD servo's `gains` table.
    pub(super) fn servo_gain_joints(&self) -> Vec<String> {
        match &self.servo {
            ServoSpec::Pd { gains, .. } => gains.keys().cloned().collect(),
            _ => Vec::new(),
        }
    }
}

pub(super) fn parse_spec(text: &str, path: &str) -> Result<RobotSpec, super::RobotError> {
    toml::from_str(text).map_err(|e| super::RobotError::Toml {
        path: path.to_string(),
        msg: e.to_string().replace('\n', " "),
    })
}
