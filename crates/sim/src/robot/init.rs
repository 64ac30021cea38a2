//! Proposing a robot description for a model tfswalk has never seen (`tfswalk robot init`).
//!
//! The model is compiled (a free joint and a floor added when it lacks them,
//! [`super::build::compile_model`]) and put in its reference pose with the floating base upright at
//! the origin. Then, assuming the robot faces +X with +Z up (MuJoCo's and ROS's convention):
//! * the **feet** are the bodies of the lowest collision geoms, left (+Y) and right (−Y); each
//!   **leg** is the chain of hinge joints from the root body down to its foot;
//! * each joint's **kind** is its axis in the torso frame: about Y a pitch, about X a roll, about
//!   Z a yaw. Down a leg the first pitch joint is the hip pitch, the last the ankle pitch, the one
//!   between them the knee (toe joints, by name, are skipped); the first roll joint is the hip roll,
//!   the last the ankle roll;
//! * the **arms** are the other chains from the root to a body beside the torso; the first pitch
//!   joint of each is its shoulder pitch;
//! * each **sign** follows from the gait conventions (crates/gait: pitch joints rotate about the
//!   torso's +Y, roll joints about +X): +1 when the model joint's axis points that way, −1 when it
//!   points the other way; a shoulder whose arm does not hang down at zero gets the offset that
//!   brings it down;
//! * the **spawn height** puts the lowest geom on the floor with the legs as the model has them;
//!   the fall height is 58 % of it; the **servo** model comes from the actuators.
//!
//! Everything it cannot decide is marked `# CHECK:` in the file with what to check; it never
//! guesses silently. [`super::check`] verifies a description by kinematics and simulation.

use super::RobotError;
use super::build::compile_model;
use gait::{GAIT_JOINTS, NUM_GAIT_JOINTS};
use mujoco_rs::prelude::*;
use std::fmt::Write;
use std::path::Path;

/// One gait joint found in the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Found {
    /// The model joint's name.
    pub joint: String,
    /// +1 or −1.
    pub sign: f64,
    /// Model angle at gait angle zero (rad).
    pub offset: f64,
    /// What to check, when the analysis was not sure.
    pub check: Option<String>,
}

/// A proposed robot description.
#[derive(Debug, Clone)]
pub struct Proposal {
    /// Short name (the model file's stem).
    pub name: String,
    /// The model path as the description names it (relative to the description's folder).
    pub model: String,
    /// The torso (root) body.
    pub torso: String,
    /// Control period (s): a whole number of timesteps near 10 ms.
    pub control_period: f64,
    /// The model's timestep (s).
    pub timestep: f64,
    /// Root height (m) that puts the lowest geom on the floor.
    pub spawn_height: f64,
    /// Torso height (m) below which the robot has fallen.
    pub fall_height: f64,
    /// Each gait joint, in [`GAIT_JOINTS`] order (None: not found).
    pub joints: [Option<Found>; NUM_GAIT_JOINTS],
    /// The `[servo]` table's lines.
    pub servo: Vec<String>,
    /// Rest angles (rad) by model joint: the arms down.
    pub rest: Vec<(String, f64)>,
    /// Leg length (m): hip pitch axis to the sole.
    pub leg_length: f64,
    /// Things to check that belong to no single field.
    pub notes: Vec<String>,
}

/// The Robonova-I's leg length (m), hip pitch axis to sole: Table 1's search space was made for it.
/// (Measured by this module's rule, hip pitch axis to the lowest geom, on robots/robonova.)
const ROBONOVA_LEG: f64 = 0.160;

struct Joint {
    id: usize,
    name: String,
    /// Axis in the torso frame.
    axis: [f64; 3],
    /// Anchor in the world (m).
    anchor: [f64; 3],
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Pitch,
    Roll,
    Yaw,
    Other,
}

/// The smallest component along the torso's Y (X) that makes a joint a pitch (roll): axes up to
/// 37° off, as some robots have hip roll joints tilted 30° (Apptronik's Apollo).
const KIND_MIN: f64 = 0.8;

/// Axes closer than this (14°) to the torso's axis are taken as they are; tilted further, the
/// joint's line in the file says by how much, to check.
const ALIGNED: f64 = 0.97;

fn kind(j: &Joint) -> Kind {
    if j.axis[1].abs() > KIND_MIN {
        Kind::Pitch
    } else if j.axis[0].abs() > KIND_MIN {
        Kind::Roll
    } else if j.axis[2].abs() > KIND_MIN {
        Kind::Yaw
    } else {
        Kind::Other
    }
}

/// A note when a pitch or roll joint's axis is tilted more than [`ALIGNED`] allows: the gait's
/// angle then also turns the limb about another axis.
fn tilted(j: &Joint) -> Option<String> {
    let along = j.axis[0].abs().max(j.axis[1].abs());
    (along < ALIGNED).then(|| {
        format!(
            "its axis ({:.2}, {:.2}, {:.2} in the torso frame) is {:.0}° off the gait's; check \
             that the limb moves as the gait means",
            j.axis[0],
            j.axis[1],
            j.axis[2],
            along.clamp(-1.0, 1.0).acos().to_degrees()
        )
    })
}

/// Analyses the model at `model_path` (MJCF or URDF); `relative` is how the description will name
/// it.
pub fn propose(model_path: &Path, relative: &str) -> Result<Proposal, RobotError> {
    let bad = |msg: String| RobotError::Invalid {
        path: model_path.display().to_string(),
        field: "model".into(),
        msg,
    };
    let (model, added) = compile_model(model_path, None)?;
    let m = &model;
    let mut data = MjData::new(m);
    let (types, qadr) = (m.jnt_type(), m.jnt_qposadr());
    let free = (0..m.ffi().njnt as usize)
        .find(|&j| types[j] == MjtJoint::mjJNT_FREE)
        .ok_or_else(|| bad("no free joint after compiling".into()))?;
    let root = m.jnt_bodyid()[free] as usize;
    let r = qadr[free] as usize;
    data.qpos_mut()[r..r + 7].copy_from_slice(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    data.forward();
    let name_of = |kind, id| {
        m.id_to_name(kind, id)
            .map_or_else(|| format!("#{id}"), str::to_string)
    };
    // Torso frame = the root body's frame (upright at the origin now).
    let tmat = data.xmat()[root];
    let to_torso = |v: [f64; 3]| -> [f64; 3] {
        std::array::from_fn(|i| (0..3).map(|k| tmat[3 * k + i] * v[k]).sum())
    };
    let joints: Vec<Joint> = (0..m.ffi().njnt as usize)
        .filter(|&j| types[j] == MjtJoint::mjJNT_HINGE)
        .map(|j| Joint {
            id: j,
            name: name_of(MjtObjBase::mjOBJ_JOINT, j),
            axis: to_torso(data.xaxis()[j]),
            anchor: data.xanchor()[j],
        })
        .collect();
    // A robot none of whose geoms collide cannot stand: its contacts are elsewhere.
    let (contype, conaff, gbody) = (m.geom_contype(), m.geom_conaffinity(), m.geom_bodyid());
    let collides =
        (0..m.ffi().ngeom as usize).any(|g| gbody[g] != 0 && (contype[g] != 0 || conaff[g] != 0));
    if !collides && m.ffi().npair == 0 {
        return Err(bad(
            "no geom of the robot collides with anything (contype and conaffinity 0 on every \
             geom, no <contact><pair>): its contacts are probably given by a scene file that \
             includes this model (Menagerie's scene.xml): run robot init on that"
                .into(),
        ));
    }
    // Geom extents (world z); the feet are found among the colliding ones.
    let geoms = super::geom_spans(m, &data, false);
    let pool = &super::geom_spans(m, &data, true);
    let (gb, gx) = (m.geom_bodyid(), data.geom_xpos());
    let lowest = pool.iter().map(|g| g.1).fold(f64::INFINITY, f64::min);
    if !lowest.is_finite() {
        return Err(bad("no geoms on the robot's bodies".into()));
    }
    let top = geoms.iter().map(|g| g.2).fold(f64::NEG_INFINITY, f64::max);
    let height = (top - lowest).max(0.05);
    let root_y = data.xpos()[root][1];
    let foot = |left: bool| {
        pool.iter()
            .filter(|(g, bottom, _)| {
                *bottom < lowest + 0.02 * height && ((gx[*g][1] > root_y) == left)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(g, ..)| gb[*g] as usize)
    };
    let (Some(lfoot), Some(rfoot)) = (foot(true), foot(false)) else {
        return Err(bad(
            "could not find two feet: no lowest collision geoms on both sides of the root body \
             (tfswalk expects the robot to face +X, left foot at +Y)"
                .into(),
        ));
    };
    let parent = m.body_parentid();
    let chain = |mut body: usize| -> Vec<&Joint> {
        let mut bodies = Vec::new();
        while body != root && body != 0 {
            bodies.push(body);
            body = parent[body] as usize;
        }
        bodies.reverse();
        let jb = m.jnt_bodyid();
        bodies
            .iter()
            .flat_map(|b| joints.iter().filter(move |j| jb[j.id] as usize == *b))
            .collect()
    };
    let mut found: [Option<Found>; NUM_GAIT_JOINTS] = Default::default();
    let mut notes: Vec<String> = added
        .iter()
        .map(|a| format!("the model lacks {a}: the loader adds it when it loads this description"))
        .collect();
    let idx = |name: &str| {
        GAIT_JOINTS
            .iter()
            .position(|g| g.name() == name)
            .expect("a gait joint")
    };
    let sign = |v: f64| if v >= 0.0 { 1.0 } else { -1.0 };
    let mut leg_length: f64 = 0.0;
    let mut leg_joints = Vec::new();
    let legs = [chain(lfoot), chain(rfoot)];
    for (k, (side, body)) in [("left", lfoot), ("right", rfoot)].into_iter().enumerate() {
        let (leg, other) = (&legs[k], &legs[1 - k]);
        leg_joints.extend(leg.iter().map(|j| j.id));
        let pitches: Vec<&&Joint> = leg
            .iter()
            .filter(|j| kind(j) == Kind::Pitch && !j.name.to_lowercase().contains("toe"))
            .collect();
        let rolls: Vec<&&Joint> = leg.iter().filter(|j| kind(j) == Kind::Roll).collect();
        // The knee: of the pitch joints between the first (hip) and the last (ankle), the one
        // nearest halfway down.
        let knee = pitches.len().checked_sub(1).and_then(|last| {
            let mid = 0.5 * (pitches[0].anchor[2] + pitches[last].anchor[2]);
            pitches.get(1..last)?.iter().copied().min_by(|a, b| {
                (a.anchor[2] - mid)
                    .abs()
                    .total_cmp(&(b.anchor[2] - mid).abs())
            })
        });
        // A single roll joint above the knee is the hip roll of a robot without ankle rolls (the
        // Unitree H1); below it, no hip roll: no walk.
        let no_hip_roll = match (rolls.as_slice(), knee) {
            ([], _) => true,
            ([only], Some(knee)) => only.anchor[2] < knee.anchor[2] - 1e-6,
            _ => false,
        };
        if pitches.len() < 3 || no_hip_roll {
            let axes: Vec<String> = leg
                .iter()
                .map(|j| {
                    format!(
                        "{} ({:.2}, {:.2}, {:.2})",
                        j.name, j.axis[0], j.axis[1], j.axis[2]
                    )
                })
                .collect();
            return Err(bad(format!(
                "the {side} leg ({} joints from the root to body '{}': {}, axes in the torso \
                 frame) has {} pitch and {} roll joints (a pitch turns about the torso's Y, a \
                 roll about its X, each within 37°): a walk needs hip, knee and ankle pitch and \
                 a hip roll (an ankle roll where there is one)",
                leg.len(),
                name_of(MjtObjBase::mjOBJ_BODY, body),
                axes.join(", "),
                pitches.len(),
                rolls.len()
            )));
        }
        let (hip, ankle) = (pitches[0], pitches[pitches.len() - 1]);
        let knee = knee.expect("three pitch joints");
        let extra = |what: &str, n: usize| {
            (n > 0)
                .then(|| format!("the {side} leg has {n} more {what} joints; check which is which"))
        };
        let pitch_note = extra("pitch", pitches.len() - 3);
        let roll_note = extra("roll", rolls.len().saturating_sub(2));
        let mut mapped = vec![
            ("hip_pitch", *hip, pitch_note.clone()),
            ("knee", *knee, pitch_note.clone()),
            ("ankle_pitch", *ankle, pitch_note),
            ("hip_roll", *rolls[0], roll_note.clone()),
        ];
        if rolls.len() >= 2 {
            mapped.push(("ankle_roll", *rolls[rolls.len() - 1], roll_note));
        } else {
            notes.push(format!(
                "the {side} leg has no ankle roll joint (one roll joint, above the knee: the hip \
                 roll): {side}_ankle_roll is absent, the walk's ankle roll dropped; check"
            ));
        }
        // A yaw joint of this leg alone (not a waist both legs hang from) above the knee is the
        // hip yaw (optional: turning uses it where it exists).
        let yaws: Vec<&&Joint> = leg
            .iter()
            .filter(|j| kind(j) == Kind::Yaw && j.anchor[2] > knee.anchor[2] + 1e-6)
            .filter(|j| other.iter().all(|o| o.id != j.id))
            .collect();
        if let [yaw] = yaws.as_slice() {
            mapped.push(("hip_yaw", **yaw, None));
        }
        for (gait, j, note) in mapped {
            let axis = if gait.ends_with("roll") {
                j.axis[0]
            } else if gait.ends_with("yaw") {
                j.axis[2]
            } else {
                j.axis[1]
            };
            found[idx(&format!("{side}_{gait}"))] = Some(Found {
                joint: j.name.clone(),
                sign: sign(axis),
                offset: 0.0,
                check: note
                    .or_else(|| name_disagrees(&j.name, gait, side))
                    .or_else(|| tilted(j)),
            });
        }
        leg_length = leg_length.max(hip.anchor[2] - lowest);
    }
    // Arms: chains to the ends of the other branches, beside the torso.
    let mut rest = Vec::new();
    for (side, left) in [("left", true), ("right", false)] {
        let shoulder = joints
            .iter()
            .filter(|j| !leg_joints.contains(&j.id) && kind(j) == Kind::Pitch)
            .filter(|j| {
                (j.anchor[1] > root_y + 0.02 * height) == left
                    && (j.anchor[1] - root_y).abs() > 0.02 * height
            })
            .min_by_key(|j| chain(m.jnt_bodyid()[j.id] as usize).len());
        let Some(s) = shoulder else {
            notes.push(format!(
                "no {side} shoulder pitch joint found (a pitch joint beside the torso): \
                 {side}_shoulder_pitch is absent; map it in [joints] if the robot has one"
            ));
            continue;
        };
        // The arm's direction at zero: the upper arm's, from the shoulder to the first joint
        // down the arm more than a tenth of the robot's height away (the elbow: a forearm bent
        // at zero, as the G1's, must not count), else to the farthest body below it (the hand).
        let b0 = m.jnt_bodyid()[s.id] as usize;
        let hand = data.xpos()[super::farthest_below(m, &data, b0, s.anchor)];
        let elbow = joints
            .iter()
            .filter(|j| {
                let c = chain(m.jnt_bodyid()[j.id] as usize);
                c.iter().any(|c| c.id == s.id) && dist(j.anchor, s.anchor) > 0.1 * height
            })
            .min_by_key(|j| chain(m.jnt_bodyid()[j.id] as usize).len())
            .map_or(hand, |j| j.anchor);
        let d = to_torso(sub(elbow, s.anchor));
        // The rotation about +Y that takes the arm's direction in the X–Z plane to straight down:
        // the arm's angle from down towards +X.
        let phi = d[0].atan2(-d[2]);
        let sg = sign(s.axis[1]);
        let mut offset = 0.0;
        let mut check = name_disagrees(&s.name, "shoulder_pitch", side);
        // Only an arm in the sagittal plane (not held out sideways) has a pitch offset to find.
        let sagittal = d[0].hypot(d[2]) > 0.7 * dist(elbow, s.anchor);
        if sagittal && phi.abs() > 0.35 {
            // Models are built at right angles: within 0.15 rad of a multiple of π/2, that.
            let quarter = (phi / std::f64::consts::FRAC_PI_2).round() * std::f64::consts::FRAC_PI_2;
            let phi = if (phi - quarter).abs() < 0.15 {
                quarter
            } else {
                phi
            };
            offset = sg * (phi * 1e4).round() / 1e4;
            check = Some(format!(
                "the arm does not hang down at zero ({:.0}° from down): offset {offset:.2} rad \
                 brings it down; check",
                phi.to_degrees()
            ));
            rest.push((s.name.clone(), offset));
        }
        // Arms held out sideways at zero (a T-pose): the shoulder roll that brings them down.
        let lateral = d[1].atan2(-d[2]);
        if lateral.abs() > 0.35
            && let Some(roll) = joints.iter().find(|j| {
                kind(j) == Kind::Roll
                    && chain(m.jnt_bodyid()[j.id] as usize)
                        .iter()
                        .any(|c| c.id == s.id)
            })
        {
            let want = -lateral * sign(roll.axis[0]);
            let (lo, hi) = (m.jnt_range()[roll.id][0], m.jnt_range()[roll.id][1]);
            let v = if m.jnt_limited()[roll.id] {
                want.clamp(lo, hi)
            } else {
                want
            };
            rest.push((roll.name.clone(), (v * 1000.0).round() / 1000.0));
            notes.push(format!(
                "the {side} arm is held out sideways at zero: rest {} = {v:.3} rad brings it \
                 down; check",
                roll.name
            ));
        }
        found[idx(&format!("{side}_shoulder_pitch"))] = Some(Found {
            joint: s.name.clone(),
            sign: sg,
            offset,
            check,
        });
    }
    let timestep = m.opt().timestep;
    let steps = (0.01 / timestep).round().max(1.0);
    let mass: f64 = m.body_mass().iter().sum();
    let servo = servo_lines(m, &found, mass);
    let com = data.subtree_com()[root][2] - lowest;
    notes.extend(ankle_stiffness_note(m, &found, mass, com));
    let name = model_path
        .file_stem()
        .map_or("robot".into(), |s| s.to_string_lossy().into_owned());
    let spawn = data.xpos()[root][2] - lowest;
    Ok(Proposal {
        name,
        model: relative.to_string(),
        torso: name_of(MjtObjBase::mjOBJ_BODY, root),
        control_period: steps * timestep,
        timestep,
        spawn_height: (spawn * 1e4).round() / 1e4,
        fall_height: (0.58 * spawn * 1e3).round() / 1e3,
        joints: found,
        servo,
        rest,
        leg_length,
        notes,
    })
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = sub(a, b);
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

/// A note when a joint's name says something else than its place in the tree.
fn name_disagrees(name: &str, gait: &str, side: &str) -> Option<String> {
    let n = name.to_lowercase();
    let part = gait.split('_').next().expect("a part");
    if let Some(named) = named_side(&n)
        && named != side
    {
        return Some(format!(
            "its name says {named}, its place says {side}; check"
        ));
    }
    let parts = ["hip", "knee", "ankle", "shoulder"];
    let named: Vec<&str> = parts.iter().copied().filter(|p| n.contains(p)).collect();
    (!named.is_empty() && !named.contains(&part)).then(|| {
        format!(
            "its name says {}, its place in the leg or arm says {part}; check",
            named.join("/")
        )
    })
}

/// The side a (lower-case) joint name says: `left`/`right` in it, or an `l`/`r` word (`l_knee`,
/// `knee_l`, `leg_r_knee`).
fn named_side(n: &str) -> Option<&'static str> {
    let words: Vec<&str> = n.split(|c: char| !c.is_ascii_alphanumeric()).collect();
    let has = |w: &str, full: &str| words.contains(&w) || n.contains(full);
    match (has("l", "left"), has("r", "right")) {
        (true, false) => Some("left"),
        (false, true) => Some("right"),
        _ => None,
    }
}

/// A note when the ankles' position actuators are too soft to hold the robot up open loop: an
/// inverted pendulum of mass m with its centre of mass at height h topples unless the ankles
/// together resist a tilt with more than m·g·h N·m/rad (models tuned for a learned policy that
/// balances actively, as Menagerie's Booster T1 with kp 75, are).
fn ankle_stiffness_note(
    m: &MjModel,
    found: &[Option<Found>; NUM_GAIT_JOINTS],
    mass: f64,
    com: f64,
) -> Option<String> {
    let (trn, gain) = (m.actuator_trnid(), m.actuator_gainprm());
    let stiffness = |gait: &str| -> Option<f64> {
        let f = found[GAIT_JOINTS.iter().position(|g| g.name() == gait)?].as_ref()?;
        let j = m.name_to_id(MjtObjBase::mjOBJ_JOINT, &f.joint)?;
        (0..m.ffi().nu as usize)
            .filter(|&a| trn[a][0] as usize == j && position_actuator(m, a))
            .map(|a| gain[a][0])
            .reduce(f64::max)
    };
    let total = stiffness("left_ankle_pitch")? + stiffness("right_ankle_pitch")?;
    let need = mass * 9.81 * com;
    (total < need).then(|| {
        format!(
            "the ankle pitch actuators' stiffness ({total:.0} N·m/rad, both ankles) is below \
             m·g·h = {need:.0} N·m/rad ({mass:.1} kg, centre of mass {com:.2} m up): played open \
             loop the robot topples; the model's gains are likely tuned for a policy that \
             balances actively: raise kp on the leg actuators to the real robot's, or the walk \
             cannot stand"
        )
    })
}

/// Whether actuator `a` is a MuJoCo `<position>`: gain kp, bias [0, −kp, −kv].
fn position_actuator(m: &MjModel, a: usize) -> bool {
    let (gain, bias) = (m.actuator_gainprm()[a], m.actuator_biasprm()[a]);
    gain[0] > 0.0 && bias[1] == -gain[0] && bias[2] <= 0.0
}

/// The `[servo]` lines for the model's actuators on the mapped joints (`mass`: the robot's, kg).
fn servo_lines(m: &MjModel, found: &[Option<Found>; NUM_GAIT_JOINTS], mass: f64) -> Vec<String> {
    let (trn, gain, bias) = (
        m.actuator_trnid(),
        m.actuator_gainprm(),
        m.actuator_biasprm(),
    );
    let mapped: Vec<usize> = found
        .iter()
        .flatten()
        .filter_map(|f| {
            (0..m.ffi().njnt as usize)
                .find(|&j| m.id_to_name(MjtObjBase::mjOBJ_JOINT, j) == Some(f.joint.as_str()))
        })
        .collect();
    let acts: Vec<usize> = (0..m.ffi().nu as usize)
        .filter(|&a| mapped.contains(&(trn[a][0] as usize)))
        .collect();
    // The league's layout: a position, a velocity and a torque actuator on every joint, the
    // torque PD's gains set per joint (`pd`).
    let act_name = |a: usize| {
        m.id_to_name(MjtObjBase::mjOBJ_ACTUATOR, a)
            .unwrap_or("")
            .to_string()
    };
    let is_position = |a: usize| position_actuator(m, a);
    // MuJoCo's <velocity>: bias [0, 0, −kv].
    let is_velocity = |a: usize| bias[a][1] == 0.0 && bias[a][2] < 0.0;
    // <motor>: gain 1, no bias.
    let is_motor = |a: usize| gain[a][0] == 1.0 && bias[a].iter().all(|b| *b == 0.0);
    if acts.len() >= 2 * mapped.len() {
        let suffix = |pick: &dyn Fn(usize) -> bool| {
            acts.iter()
                .find(|&&a| pick(a))
                .and_then(|&a| act_name(a).rfind('_').map(|i| act_name(a)[i..].to_string()))
        };
        if let (Some(p), Some(v)) = (suffix(&is_position), suffix(&is_velocity)) {
            return vec![
                "kind = \"pd\"".into(),
                format!("position_suffix = \"{p}\""),
                format!("velocity_suffix = \"{v}\""),
                format!(
                    "# CHECK: PD gains [kp N·m/rad, kd N·m·s/rad]; these scale with the robot's \
                     {mass:.1} kg; give legs their own in [servo.gains]"
                ),
                format!(
                    "default = [{:.1}, {:.1}]",
                    (5.0 * mass).round(),
                    (0.15 * mass * 10.0).round() / 10.0
                ),
            ];
        }
    }
    let position = acts.iter().filter(|&&a| is_position(a)).count();
    let velocity = acts.iter().filter(|&&a| is_velocity(a)).count();
    if acts.len() < mapped.len() {
        return vec![
            "kind = \"position\"".into(),
            "max_speed = 6.0".into(),
            format!(
                "# CHECK: only {} of the {} mapped joints have an actuator; tfswalk drives each \
                 gait joint through a position (or velocity) actuator: add <position joint=... \
                 kp=...> actuators to the model",
                acts.len(),
                mapped.len()
            ),
        ];
    }
    if position == acts.len() {
        vec![
            "kind = \"position\"".into(),
            "# CHECK: the servo's no-load speed (rad/s); 6 rad/s is typical of hobby servos".into(),
            "max_speed = 6.0".into(),
            "deadband = 0.0".into(),
            "# For a model without actuators (a URDF) the loader adds position actuators of gain kp".into(),
            format!("# (N·m/rad; default 5 × the mass, {:.1}): kp = ...", 5.0 * mass),
        ]
    } else if velocity == acts.len() {
        vec![
            "kind = \"velocity_loop\"".into(),
            "# CHECK: the position loop's gain (1/s) and the joints' top speed (rad/s)".into(),
            "gain = 25.0".into(),
            "max_speed = 6.0".into(),
        ]
    } else if acts.iter().all(|&a| is_motor(a)) {
        // Torque motors: an agent's velocity loop over velocity motors of the motors' force
        // limit (SimSpark's hinges are such motors, driven this way). The strongest motor's:
        // MuJoCo holds each motor's torque within its own control range as well (a knee may
        // have 300 N·m where an ankle has 40, as on the Unitree H1).
        let limit = acts
            .iter()
            .map(|&a| {
                m.actuator_ctrlrange()[a][1]
                    .abs()
                    .min(m.actuator_ctrlrange()[a][0].abs())
            })
            .filter(|f| f.is_finite() && *f > 0.0)
            .fold(f64::NAN, f64::max);
        vec![
            "kind = \"velocity_loop\"".into(),
            "# CHECK: the mapped joints' actuators are torque motors: tfswalk drives them as velocity"
                .into(),
            "# motors of max_force N·m (the strongest motor's control range; each motor is held"
                .into(),
            "# within its own as well) behind a position loop of gain 1/s; check the gain, the top"
                .into(),
            "# speed (rad/s) and the force".into(),
            "gain = 12.0".into(),
            "max_speed = 6.0".into(),
            format!(
                "max_force = {:.1}",
                if limit.is_finite() { limit } else { 5.0 * mass }
            ),
        ]
    } else {
        vec![
            "kind = \"position\"".into(),
            "max_speed = 6.0".into(),
            "# CHECK: the mapped joints' actuators are motors or mixed; tfswalk needs position \
             actuators (<position joint=... kp=...>) or velocity actuators (velocity_loop)"
                .into(),
        ]
    }
}

impl Proposal {
    /// The description file, with `# CHECK:` comments where something must be checked.
    pub fn toml(&self) -> String {
        let mut s = String::new();
        let w = &mut s;
        let _ = writeln!(
            w,
            "# Robot description proposed by `tfswalk robot init` from {}.",
            self.model
        );
        let _ = writeln!(
            w,
            "# Verify it with `tfswalk robot check` after editing anything marked CHECK."
        );
        let _ = writeln!(
            w,
            "# Conventions: the robot faces +X, +Z up, its left at +Y (crates/gait's sign rules)."
        );
        for n in &self.notes {
            let _ = writeln!(w, "# CHECK: {n}");
        }
        let _ = writeln!(w, "name = \"{}\"", self.name);
        let _ = writeln!(w, "model = \"{}\"", self.model);
        let _ = writeln!(w, "source = \"{}\"", self.model);
        let _ = writeln!(w, "torso = \"{}\"", self.torso);
        let _ = writeln!(
            w,
            "# {} timesteps of {} s; CHECK: the rate the real robot's controller runs at",
            (self.control_period / self.timestep).round(),
            self.timestep
        );
        let _ = writeln!(w, "control_period = {}", fmt(self.control_period));
        let scale = (self.leg_length / ROBONOVA_LEG).max(0.1).sqrt();
        let _ = writeln!(
            w,
            "# Table 1 (the Robonova-I's) with the period scaled by √(leg {:.3} m / the Robonova-I's \
             {ROBONOVA_LEG} m) = {scale:.2}: a leg swings like a pendulum of its length",
            self.leg_length
        );
        let t = gait::SearchSpace::table1().bounds[gait::Param::T as usize];
        let _ = writeln!(
            w,
            "search_space = {{ T = [{}, {}] }}",
            fmt(t.lo * scale),
            fmt(t.hi * scale)
        );
        let _ = writeln!(
            w,
            "# The root body's height with the lowest geom on the floor, legs as modelled (m)."
        );
        let _ = writeln!(w, "spawn_height = {}", fmt(self.spawn_height));
        let _ = writeln!(
            w,
            "# `tfswalk optimize` races the last 8 best-so-far walks on fresh trials after its \
             budget\n# (selected_gait.json): a new robot's 3-run fitness is easily fooled by \
             lucky noise;\n# 0 = the paper's protocol alone. `--select N` overrides it."
        );
        let _ = writeln!(w, "select = 8");
        let absent = self.absent();
        if !absent.is_empty() {
            let _ = writeln!(
                w,
                "# Gait joints the robot does not have: their targets are dropped."
            );
            let names: Vec<String> = absent.iter().map(|a| format!("\"{a}\"")).collect();
            let _ = writeln!(w, "absent = [{}]", names.join(", "));
        }
        let _ = writeln!(w, "\n[servo]");
        for l in &self.servo {
            let _ = writeln!(w, "{l}");
        }
        let _ = writeln!(
            w,
            "\n# Fallen: torso below 58 % of its standing height, or tilted more than 60°."
        );
        let _ = writeln!(
            w,
            "[fall]\nmin_height = {}\nmin_up = 0.5",
            fmt(self.fall_height)
        );
        let _ = writeln!(w, "\n[joints]");
        for (g, f) in GAIT_JOINTS.iter().zip(&self.joints) {
            match f {
                Some(f) => {
                    if let Some(c) = &f.check {
                        let _ = writeln!(w, "# CHECK: {}: {c}", g.name());
                    }
                    let offset = if f.offset != 0.0 {
                        format!(", offset = {}", fmt(f.offset))
                    } else {
                        String::new()
                    };
                    let _ = writeln!(
                        w,
                        "{} = {{ joint = \"{}\", sign = {}{offset} }}",
                        g.name(),
                        f.joint,
                        f.sign as i32
                    );
                }
                None if absent.contains(&g.name()) || g.optional() => {}
                None => {
                    let _ = writeln!(w, "# CHECK: {} not found: name the model joint", g.name());
                    let _ = writeln!(w, "# {} = {{ joint = \"?\", sign = 1 }}", g.name());
                }
            }
        }
        let _ = writeln!(
            w,
            "\n# Rest angles (rad) by model joint; the others rest at 0."
        );
        let _ = writeln!(w, "[rest]");
        for (j, v) in &self.rest {
            let _ = writeln!(w, "{j} = {}", fmt(*v));
        }
        s
    }

    /// The gait joints not found that a description may list as `absent` (ankle rolls and
    /// shoulder pitches).
    pub fn absent(&self) -> Vec<&'static str> {
        GAIT_JOINTS
            .iter()
            .zip(&self.joints)
            .filter(|(g, f)| {
                f.is_none() && !g.optional() && super::MAY_BE_ABSENT.contains(&g.name())
            })
            .map(|(g, _)| g.name())
            .collect()
    }

    /// Whether every gait joint was found or may be absent.
    pub fn complete(&self) -> bool {
        let missing = GAIT_JOINTS.iter().zip(&self.joints);
        missing
            .filter(|(g, f)| f.is_none() && !g.optional())
            .count()
            == self.absent().len()
    }
}

/// A number as TOML writes it, without float noise.
fn fmt(v: f64) -> String {
    let r = (v * 1e6).round() / 1e6;
    if r.fract() == 0.0 {
        format!("{r:.1}")
    } else {
        format!("{r}")
    }
}
