//! Robot descriptions: a small TOML file next to an MJCF (or URDF) model that says which joint is
//! which gait joint (with a sign), the rest pose, the servo model, the control period, the fall rule
//! and the default search space. Loading validates every name against the compiled model.
//!
//! * [`spec`] — the description file as written (joints, servo, fall rule, search space).
//! * [`build`](mod@build) — loading a description and validating it against the compiled model.
//! * [`bundled`] — the robots that ship with tfswalk.
//! * [`check`](mod@check) — verifying a description by kinematics and simulation.
//! * [`init`] — proposing a description for a new model (`tfswalk robot init`).
//! * [`league`] — the league's robots, loaded from the installed `rcsssmj` package.

pub mod build;
pub mod bundled;
pub mod check;
pub mod init;
pub mod league;
pub mod spec;

pub use bundled::{BUNDLED, Bundled};
pub use league::{LEAGUE_PREFIX, league_robots_dir, venv_candidates};
pub use spec::{FallRule, GaitLink, JointSpec, MAY_BE_ABSENT, PsoSettings, RobotSpec, SpaceSpec};

use gait::{GAIT_JOINTS, JointTargets, NUM_GAIT_JOINTS, SearchSpace};
use mujoco_rs::prelude::*;
use std::collections::BTreeMap;
use thiserror::Error;

/// Why a robot could not be loaded.
#[derive(Debug, Error)]
pub enum RobotError {
    /// The description or the model file could not be read.
    #[error("{path}: {msg}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        msg: String,
    },
    /// The TOML is malformed.
    #[error("{path}: {msg}")]
    Toml {
        /// The file.
        path: String,
        /// The parser's message (names the field).
        msg: String,
    },
    /// MuJoCo refused the model.
    #[error("{path}: MuJoCo could not compile the model: {msg}")]
    Compile {
        /// The model file.
        path: String,
        /// MuJoCo's message.
        msg: String,
    },
    /// A name in the description does not exist in the model.
    #[error("{path}: {field}: no {kind} named '{name}' in the model (it has: {available})")]
    UnknownName {
        /// The description file.
        path: String,
        /// The field that names it.
        field: String,
        /// joint, body or actuator.
        kind: &'static str,
        /// The bad name.
        name: String,
        /// The names that exist.
        available: String,
    },
    /// A value is out of range or inconsistent.
    #[error("{path}: {field}: {msg}")]
    Invalid {
        /// The description file.
        path: String,
        /// The field.
        field: String,
        /// What is wrong.
        msg: String,
    },
    /// Neither a bundled robot nor a file.
    #[error("unknown robot '{0}' (bundled: {1}; or give a path to a robot .toml file)")]
    Unknown(String, String),
}

/// One actuated joint of the compiled model.
#[derive(Debug, Clone)]
pub struct Actuated {
    /// Actuator index.
    pub actuator: usize,
    /// The joint's name.
    pub joint: String,
    /// qpos address.
    pub qpos: usize,
    /// qvel address.
    pub dof: usize,
    /// Joint range (lo, hi); (−∞, ∞) when unlimited.
    pub range: (f64, f64),
    /// Rest angle.
    pub rest: f64,
    /// The name a protocol knows it by: the actuator's name less the servo's position suffix
    /// (`lle1` for the league's `lle1_pos`), else the actuator's name.
    pub effector: String,
}

/// A loaded robot: its compiled model and every index the simulation needs.
pub struct Robot {
    /// The description as written.
    pub spec: RobotSpec,
    /// The compiled model (shared by all workers).
    pub model: MjModel,
    /// Torso body id.
    pub torso: usize,
    /// qpos address of the floating base (free joint), if any.
    pub root_qpos: Option<usize>,
    /// Every actuated joint, in actuator order.
    pub actuated: Vec<Actuated>,
    /// For each gait joint (in [`GAIT_JOINTS`] order): its actuated joint, sign and offset; None
    /// for a joint the description lists as `absent`.
    pub gait_map: [Option<GaitLink>; NUM_GAIT_JOINTS],
    /// Simulation steps per control period.
    pub control_steps: usize,
    /// The default search space.
    pub space: SearchSpace,
    /// Where it was loaded from (a bundled name or a path).
    pub origin: String,
    /// Joint name → the name of its `jointpos` sensor (the league reports joints by these).
    pub joint_sensors: BTreeMap<String, String>,
    /// The left and right sole bodies: the bodies of the last ankle joint down each leg.
    pub feet: [usize; 2],
}

impl Robot {
    /// How far the torso moves horizontally (robot frame, m) when the robot goes from its rest
    /// pose to `posture` with its soles where they were: crouching with planted feet shifts the
    /// torso by several centimetres, which is not a failure to hold the posture.
    /// `data` (of this robot's model or a randomized copy) is scratch space: it is reset and left
    /// in the posture.
    pub fn posture_shift<M: mujoco_rs::wrappers::mj_model::traits::ModelType>(
        &self,
        data: &mut MjData<M>,
        posture: &JointTargets,
    ) -> [f64; 2] {
        let at_rest = self.torso_over_feet(data, &self.rest_gait());
        let at_posture = self.torso_over_feet(data, posture);
        [at_posture[0] - at_rest[0], at_posture[1] - at_rest[1]]
    }

    /// Puts the robot in `data` upright at the origin, each actuated joint at its target for the
    /// gait angles `targets` (clamped to its range, the others at rest), and runs the forward
    /// kinematics.
    pub fn pose_at<M: mujoco_rs::wrappers::mj_model::traits::ModelType>(
        &self,
        data: &mut MjData<M>,
        targets: &JointTargets,
    ) {
        self.place(data, 0.0, 0.0, 0.0);
        let mut q = vec![0.0; self.actuated.len()];
        self.model_targets(targets, &mut q);
        for (a, v) in self.actuated.iter().zip(&q) {
            data.qpos_mut()[a.qpos] = v.clamp(a.range.0, a.range.1);
        }
        data.forward_kinematics();
    }

    /// The torso's position relative to the midpoint of the feet (m, world frame = the robot's,
    /// upright at the origin) in the pose of gait angles `targets` ([`Robot::pose_at`]).
    pub fn torso_over_feet<M: mujoco_rs::wrappers::mj_model::traits::ModelType>(
        &self,
        data: &mut MjData<M>,
        targets: &JointTargets,
    ) -> [f64; 3] {
        self.pose_at(data, targets);
        let (t, f, xpos) = (self.torso, self.feet, data.xpos());
        std::array::from_fn(|k| xpos[t][k] - 0.5 * (xpos[f[0]][k] + xpos[f[1]][k]))
    }

    /// Puts the robot in `data` in a pose known from outside (the league server's perception):
    /// each hinge or slide joint at `angle(joint name)` (rad; the model's reference position when
    /// `None`), and the floating base placed so that the torso body is at `pos` with orientation
    /// `quat` (w, x, y, z); runs the forward kinematics, so `data`'s body poses are the pose's.
    pub fn set_pose<M: mujoco_rs::wrappers::mj_model::traits::ModelType>(
        &self,
        data: &mut MjData<M>,
        pos: [f64; 3],
        quat: [f64; 4],
        angle: impl Fn(&str) -> Option<f64>,
    ) {
        let m = &self.model;
        let (types, adr) = (m.jnt_type(), m.jnt_qposadr());
        let qpos0 = m.qpos0().to_vec();
        let qpos = data.qpos_mut();
        qpos.copy_from_slice(&qpos0);
        for j in 0..m.ffi().njnt as usize {
            let movable = matches!(types[j], MjtJoint::mjJNT_HINGE | MjtJoint::mjJNT_SLIDE);
            if let (true, Some(name)) = (movable, m.id_to_name(MjtObjBase::mjOBJ_JOINT, j))
                && let Some(a) = angle(name)
                && a.is_finite()
            {
                qpos[adr[j] as usize] = a;
            }
        }
        let Some(r) = self.root_qpos else {
            data.forward_kinematics();
            return;
        };
        // The torso's pose relative to the floating base, then the base that puts it at `pos`.
        qpos[r..r + 7].copy_from_slice(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        data.forward_kinematics();
        let (rel_p, rel_q) = (data.xpos()[self.torso], data.xquat()[self.torso]);
        let base_q = quat_mul(quat, quat_conj(rel_q));
        let shift = quat_rotate(base_q, rel_p);
        let qpos = data.qpos_mut();
        for k in 0..3 {
            qpos[r + k] = pos[k] - shift[k];
        }
        qpos[r + 3..r + 7].copy_from_slice(&base_q);
        data.forward_kinematics();
    }

    /// The `jointpos` sensor of a joint, if the model has one.
    pub fn joint_sensor(&self, joint: &str) -> Option<&str> {
        self.joint_sensors.get(joint).map(String::as_str)
    }

    /// How much hip roll and ankle roll (rad per rad of hip yaw; `[hip, ankle]` for the left and
    /// the right leg) keep each sole where it is and level when its hip yaw turns, near the pose
    /// `posture`: a hip yaw turns the leg about the thigh, so a bent knee swings the foot sideways
    /// and a pitched hip tilts it. From the robot's kinematics by central differences (the
    /// commanded walk's turning adds them, `gait::omni`). None without both hip yaw joints or when
    /// the rolls cannot move the sole. `data` is scratch space.
    pub fn yaw_roll<M: mujoco_rs::wrappers::mj_model::traits::ModelType>(
        &self,
        data: &mut MjData<M>,
        posture: &JointTargets,
    ) -> Option<[[f64; 2]; 2]> {
        use gait::GaitJoint as J;
        let legs = [
            (J::LeftHipYaw, J::LeftHipRoll, J::LeftAnkleRoll),
            (J::RightHipYaw, J::RightHipRoll, J::RightAnkleRoll),
        ];
        const H: f64 = 1e-3;
        let mut out = [[0.0; 2]; 2];
        for (leg, (yaw, hip, ankle)) in legs.into_iter().enumerate() {
            self.gait_map[yaw.index()]?;
            self.gait_map[hip.index()]?;
            // The sole's sideways position and roll in the torso frame, joint `j` moved by `d`.
            let mut sole = |j: J, d: f64| -> [f64; 2] {
                let mut q = *posture;
                q[j.index()] += d;
                self.pose_at(data, &q);
                let (t, f) = (self.torso, self.feet[leg]);
                let qt = quat_conj(data.xquat()[t]);
                let rel = std::array::from_fn(|k| data.xpos()[f][k] - data.xpos()[t][k]);
                let [w, x, y, z] = quat_mul(qt, data.xquat()[f]);
                let roll = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
                [quat_rotate(qt, rel)[1], roll]
            };
            let diff = |sole: &mut dyn FnMut(J, f64) -> [f64; 2], j: J| {
                let (a, b) = (sole(j, H), sole(j, -H));
                [(a[0] - b[0]) / (2.0 * H), (a[1] - b[1]) / (2.0 * H)]
            };
            let by_yaw = diff(&mut sole, yaw);
            let by_hip = diff(&mut sole, hip);
            let by_ankle = if self.gait_map[ankle.index()].is_some() {
                diff(&mut sole, ankle)
            } else {
                [0.0, 0.0]
            };
            // Solve [by_hip by_ankle]·[ch, ca] = −by_yaw; without an ankle roll, keep the sole
            // where it is (its roll follows).
            let det = by_hip[0] * by_ankle[1] - by_ankle[0] * by_hip[1];
            out[leg] = if det.abs() > 1e-9 {
                [
                    (-by_yaw[0] * by_ankle[1] + by_ankle[0] * by_yaw[1]) / det,
                    (-by_hip[0] * by_yaw[1] + by_yaw[0] * by_hip[1]) / det,
                ]
            } else if by_hip[0].abs() > 1e-9 {
                [-by_yaw[0] / by_hip[0], 0.0]
            } else {
                return None;
            };
        }
        Some(out)
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.spec.name
    }

    /// The rest pose in gait-joint space (0 for an absent joint).
    pub fn rest_gait(&self) -> JointTargets {
        std::array::from_fn(|j| {
            self.gait_map[j].map_or(0.0, |link| link.to_gait(self.actuated[link.index].rest))
        })
    }

    /// Model targets for every actuated joint: gait joints from `gait`, the others at rest.
    pub fn model_targets(&self, gait: &JointTargets, out: &mut [f64]) {
        for (o, a) in out.iter_mut().zip(&self.actuated) {
            *o = a.rest;
        }
        for (link, g) in self.gait_map.iter().zip(gait) {
            if let Some(link) = link {
                out[link.index] = link.to_model(*g);
            }
        }
    }

    /// The gait joints' angles (gait conventions) read from a `qpos` vector (0 for an absent one).
    pub fn gait_angles(&self, qpos: &[f64]) -> JointTargets {
        std::array::from_fn(|j| {
            self.gait_map[j].map_or(0.0, |link| {
                link.to_gait(qpos[self.actuated[link.index].qpos])
            })
        })
    }

    /// Total mass (kg).
    pub fn mass(&self) -> f64 {
        self.model.body_mass().iter().sum()
    }

    /// Each actuated joint's (actuator index, dof address): what the velocity motors drive.
    pub fn drives(&self) -> Vec<(usize, usize)> {
        self.actuated.iter().map(|a| (a.actuator, a.dof)).collect()
    }

    /// Hinge/slide degrees of freedom (excluding a floating base).
    pub fn dof(&self) -> usize {
        let nv = self.model.ffi().nv as usize;
        if self.root_qpos.is_some() { nv - 6 } else { nv }
    }

    /// The height of the highest geom point above the lowest one, standing at rest on straight
    /// legs (m): the robot's standing height.
    pub fn standing_height(&self) -> f64 {
        let mut data = MjData::new(&self.model);
        self.place(&mut data, 0.0, 0.0, 0.0);
        data.forward();
        let spans = geom_spans(&self.model, &data, false);
        let lo = spans.iter().map(|g| g.1).fold(f64::INFINITY, f64::min);
        let hi = spans.iter().map(|g| g.2).fold(f64::NEG_INFINITY, f64::max);
        hi - lo
    }

    /// Resets `data` and places the robot at (x, y) with heading `yaw` (rad), torso at the spawn
    /// height, every actuated joint at its rest angle.
    pub fn place<M: mujoco_rs::wrappers::mj_model::traits::ModelType>(
        &self,
        data: &mut MjData<M>,
        x: f64,
        y: f64,
        yaw: f64,
    ) {
        data.reset();
        let qpos = data.qpos_mut();
        if let Some(r) = self.root_qpos {
            qpos[r] = x;
            qpos[r + 1] = y;
            qpos[r + 2] = self.spec.spawn_height;
            qpos[r + 3] = (yaw / 2.0).cos();
            qpos[r + 4] = 0.0;
            qpos[r + 5] = 0.0;
            qpos[r + 6] = (yaw / 2.0).sin();
        }
        for a in &self.actuated {
            qpos[a.qpos] = a.rest;
        }
    }
}

/// The product a·b of two quaternions (w, x, y, z).
fn quat_mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// The conjugate of a unit quaternion: its inverse.
fn quat_conj(q: [f64; 4]) -> [f64; 4] {
    [q[0], -q[1], -q[2], -q[3]]
}

/// `v` rotated by the unit quaternion `q`.
fn quat_rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let r = quat_mul(quat_mul(q, [0.0, v[0], v[1], v[2]]), quat_conj(q));
    [r[1], r[2], r[3]]
}

/// The vertical extent (world z, m) of each geom on the robot's bodies (not the world's) in
/// `data`: (geom, bottom, top), from each geom's bounding box projected on world z. With
/// `collision_only`, the geoms that collide (contype or conaffinity set), when there are any.
pub fn geom_spans<M: mujoco_rs::wrappers::mj_model::traits::ModelType>(
    model: &MjModel,
    data: &MjData<M>,
    collision_only: bool,
) -> Vec<(usize, f64, f64)> {
    let (aabb, gx, gm, gb) = (
        model.geom_aabb(),
        data.geom_xpos(),
        data.geom_xmat(),
        model.geom_bodyid(),
    );
    let (contype, conaff) = (model.geom_contype(), model.geom_conaffinity());
    let all: Vec<(usize, f64, f64)> = (0..model.ffi().ngeom as usize)
        .filter(|&g| gb[g] != 0)
        .map(|g| {
            let row = &gm[g][6..9];
            let centre = gx[g][2] + (0..3).map(|k| row[k] * aabb[g][k]).sum::<f64>();
            let half: f64 = (0..3).map(|k| (row[k] * aabb[g][3 + k]).abs()).sum();
            (g, centre - half, centre + half)
        })
        .collect();
    if !collision_only {
        return all;
    }
    let colliding: Vec<_> = all
        .iter()
        .filter(|(g, ..)| contype[*g] != 0 || conaff[*g] != 0)
        .copied()
        .collect();
    if colliding.is_empty() { all } else { colliding }
}

/// The body in the subtree of `body` (itself included) whose origin is farthest from `from` in
/// `data`: the hand of an arm whose shoulder is `body`.
pub fn farthest_below<M: mujoco_rs::wrappers::mj_model::traits::ModelType>(
    model: &MjModel,
    data: &MjData<M>,
    body: usize,
    from: [f64; 3],
) -> usize {
    let parent = model.body_parentid();
    let below = |b: usize| {
        let mut x = b;
        while x != 0 && x != body {
            x = parent[x] as usize;
        }
        x == body
    };
    let d2 = |p: [f64; 3]| (0..3).map(|k| (p[k] - from[k]).powi(2)).sum::<f64>();
    (1..model.ffi().nbody as usize)
        .filter(|&b| below(b))
        .max_by(|&a, &b| d2(data.xpos()[a]).total_cmp(&d2(data.xpos()[b])))
        .unwrap_or(body)
}
