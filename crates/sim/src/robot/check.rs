//! Verifying a robot description by kinematics and simulation (`tfswalk robot check`): one line
//! per check, each saying what was measured.
//!
//! * **timing** — the control period is a whole number of the model's timesteps;
//! * **signs** — moving each gait joint by +0.1 rad through the description moves its limb the way
//!   the gait conventions say (crates/gait): a hip pitch or knee swings the foot backwards, an
//!   ankle pitch tips the toes down, a hip roll moves the foot to the left (+Y, both legs), an
//!   ankle roll lifts the sole's left edge, a shoulder pitch swings the hand backwards;
//! * **ankle rule** — in a crouch with θa = −(θh + θk) and θar = −θhr the soles stay parallel to
//!   the torso;
//! * **spawn height** — placed, the lowest geom is on the floor (within 1 cm);
//! * **standing** — the robot stands 10 s in its rest pose and in a crouch without the fall rule
//!   firing, and the actuators hold the crouch (the torso sinks less than 3 cm below the height
//!   the crouch puts it at);
//! * **fall rule** — it fires for the robot laid on its back, and not while standing.

use super::Robot;
use gait::{GAIT_JOINTS, Gait, Params};
use mujoco_rs::prelude::*;

/// One check's outcome.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CheckLine {
    /// Short name (timing, sign:<gait joint>, ankle rule, spawn height, stand rest, stand
    /// crouch, fall rule).
    pub check: String,
    /// Passed.
    pub ok: bool,
    /// What was measured.
    pub detail: String,
}

fn line(check: impl Into<String>, ok: bool, detail: String) -> CheckLine {
    CheckLine {
        check: check.into(),
        ok,
        detail,
    }
}

/// How each gait joint's +0.1 rad must move its limb, in the torso frame: (what is measured, the
/// measure, the sign the measure's change must have).
fn expected(joint: &str) -> (&'static str, Measure, f64) {
    let part = joint.split_once('_').map_or(joint, |(_, p)| p);
    match part {
        "hip_pitch" | "knee" => ("foot x", Measure::FootX, -1.0),
        "ankle_pitch" => ("sole's forward axis z", Measure::SoleForwardZ, -1.0),
        "hip_roll" => ("foot y", Measure::FootY, 1.0),
        "ankle_roll" => ("sole's left axis z", Measure::SoleLeftZ, 1.0),
        "hip_yaw" => ("sole's forward axis y", Measure::SoleForwardY, 1.0),
        _ => ("hand x", Measure::HandX, -1.0),
    }
}

#[derive(Clone, Copy)]
enum Measure {
    FootX,
    FootY,
    SoleForwardZ,
    SoleForwardY,
    SoleLeftZ,
    HandX,
}

/// Runs every check on `robot`.
pub fn check(robot: &Robot) -> Vec<CheckLine> {
    let m = &robot.model;
    let mut out = Vec::new();
    let dt = m.opt().timestep;
    let steps = robot.spec.control_period / dt;
    out.push(line(
        "timing",
        (steps - steps.round()).abs() < 1e-6 && steps.round() >= 1.0,
        format!(
            "control period {} s = {steps:.3} timesteps of {dt} s",
            robot.spec.control_period
        ),
    ));
    let mut data = MjData::new(m);
    // Kinematics with the torso upright at the origin, in the rest pose plus one gait joint.
    let rest = robot.rest_gait();
    for (g, gj) in GAIT_JOINTS.iter().enumerate() {
        let name = gj.name();
        let left = name.starts_with("left");
        let Some(link) = robot.gait_map[g] else {
            if gj.optional() {
                continue; // a hip yaw the robot does not map: nothing to check
            }
            out.push(line(
                format!("sign {name}"),
                true,
                "absent (the description's `absent`): the robot has no such joint".into(),
            ));
            continue;
        };
        let body = m.jnt_bodyid()[joint_id(robot, link.index)] as usize;
        let (what, measure, want) = expected(name);
        let value = |data: &MjData<&MjModel>| -> f64 {
            let foot = robot.feet[if left { 0 } else { 1 }];
            let t = robot.torso;
            let rel = |p: [f64; 3]| torso_frame(data, t, p);
            match measure {
                Measure::FootX => rel(data.xpos()[foot])[0],
                Measure::FootY => rel(data.xpos()[foot])[1],
                Measure::SoleForwardZ => axis_in_torso(data, t, foot, 0)[2],
                Measure::SoleForwardY => axis_in_torso(data, t, foot, 0)[1],
                Measure::SoleLeftZ => axis_in_torso(data, t, foot, 1)[2],
                Measure::HandX => {
                    rel(data.xpos()[super::farthest_below(m, data, body, data.xpos()[body])])[0]
                }
            }
        };
        robot.pose_at(&mut data, &rest);
        let before = value(&data);
        let mut moved = rest;
        moved[g] += 0.1;
        robot.pose_at(&mut data, &moved);
        let change = value(&data) - before;
        let ok = change * want > 1e-4;
        out.push(line(
            format!("sign {name}"),
            ok,
            format!(
                "+0.1 rad on {} ({}) moves the {what} by {:+.4} (must be {})",
                robot.actuated[link.index].joint,
                if link.sign > 0.0 {
                    "sign +1"
                } else {
                    "sign −1"
                },
                change,
                if want > 0.0 { "> 0" } else { "< 0" }
            ),
        ));
    }
    // The ankle rule in a crouch.
    let crouch = posture(-0.35, 0.7);
    robot.pose_at(&mut data, &rest);
    let level: Vec<[f64; 3]> = robot
        .feet
        .iter()
        .map(|f| axis_in_torso(&data, robot.torso, *f, 2))
        .collect();
    robot.pose_at(&mut data, &crouch.initial_posture());
    let worst = robot
        .feet
        .iter()
        .zip(&level)
        .map(|(f, l)| {
            let a = axis_in_torso(&data, robot.torso, *f, 2);
            (a[0] * l[0] + a[1] * l[1] + a[2] * l[2])
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees()
        })
        .fold(0.0, f64::max);
    out.push(line(
        "ankle rule",
        worst < 2.0,
        format!("in a crouch the soles turn {worst:.2}° against the torso (must be < 2°)"),
    ));
    // Spawn height.
    robot.place(&mut data, 0.0, 0.0, 0.0);
    data.forward();
    let lowest = lowest_geom(robot, &data);
    out.push(line(
        "spawn height",
        lowest.abs() < 0.01,
        format!(
            "placed at spawn_height {} m, the lowest colliding geom's bottom is at {lowest:+.4} m (must be within ±0.01)",
            robot.spec.spawn_height
        ),
    ));
    // How far the crouch lowers the torso over planted feet, by kinematics.
    let drop = robot.torso_over_feet(&mut data, &rest)[2]
        - robot.torso_over_feet(&mut data, &crouch.initial_posture())[2];
    // Standing in the rest pose and in a crouch; the fall rule while standing.
    for (label, gait, lower) in [
        ("stand rest", posture(0.0, 0.0), 0.0),
        ("stand crouch", crouch, drop),
    ] {
        let r = crate::stand::stand(robot, &gait, 10.0, false, 1);
        // Sinking beyond what the posture itself lowers the torso: the actuators give way.
        let sink = r.initial_height - lower - r.final_height;
        let ok = !r.fell && (label == "stand rest" || sink < 0.03);
        out.push(line(
            label,
            ok,
            match r.fall_time {
                Some(t) => format!("the fall rule fired after {t:.2} s"),
                None => format!(
                    "stood 10 s; torso {:.3} → {:.3} m (the posture lowers it {:.3} m; sank {:.3} m \
                     more{}), drift {:.3} m",
                    r.initial_height,
                    r.final_height,
                    lower,
                    sink,
                    if label == "stand crouch" { ", must be < 0.03" } else { "" },
                    r.drift
                ),
            },
        ));
    }
    // The fall rule on a robot lying on its back.
    out.push(lying(robot));
    out
}

/// The model id of actuated joint `index`.
fn joint_id(robot: &Robot, index: usize) -> usize {
    robot.model.actuator_trnid()[robot.actuated[index].actuator][0] as usize
}

/// `p` (world) in the torso's frame.
fn torso_frame(data: &MjData<&MjModel>, torso: usize, p: [f64; 3]) -> [f64; 3] {
    let (o, r) = (data.xpos()[torso], data.xmat()[torso]);
    let d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
    std::array::from_fn(|i| (0..3).map(|k| r[3 * k + i] * d[k]).sum())
}

/// Body `body`'s axis `k` (0 x, 1 y, 2 z) in the torso's frame.
fn axis_in_torso(data: &MjData<&MjModel>, torso: usize, body: usize, k: usize) -> [f64; 3] {
    let b = data.xmat()[body];
    let world = [b[k], b[3 + k], b[6 + k]];
    let r = data.xmat()[torso];
    std::array::from_fn(|i| (0..3).map(|j| r[3 * j + i] * world[j]).sum())
}

/// The lowest point (world z) of the robot's colliding geoms.
fn lowest_geom(robot: &Robot, data: &MjData<&MjModel>) -> f64 {
    super::geom_spans(&robot.model, data, true)
        .iter()
        .map(|g| g.1)
        .fold(f64::INFINITY, f64::min)
}

/// A CM walk with no amplitudes, hip pitch offset `oh` and knee offset `ok` (rad): a posture.
fn posture(oh: f64, ok: f64) -> Gait {
    // Oh, A, B, Ok, C, tau, T, Dp, Dm, E.
    let v = [oh, 0.0, 0.0, ok, 0.0, 0.5, 0.5, 0.0, 0.0, 0.0];
    Gait::new(gait::Model::Cm, Params::from_vector(gait::Model::Cm, &v))
}

/// The fall rule on the robot laid on its back, settled for 1 s without control.
fn lying(robot: &Robot) -> CheckLine {
    let m = &robot.model;
    let mut data = MjData::new(m);
    robot.place(&mut data, 0.0, 0.0, 0.0);
    let Some(r) = robot.root_qpos else {
        return line("fall rule", false, "the model has no floating base".into());
    };
    // On its back: 90° about +Y, the root at a third of its standing height.
    let h = std::f64::consts::FRAC_PI_4;
    let q = data.qpos_mut();
    q[r + 2] = robot.spec.spawn_height / 3.0;
    q[r + 3..r + 7].copy_from_slice(&[h.cos(), 0.0, -h.sin(), 0.0]);
    data.forward();
    for _ in 0..(1.0 / m.opt().timestep) as usize {
        data.step();
    }
    let t = robot.torso;
    let (z, up) = (data.xpos()[t][2], data.xmat()[t][8]);
    let lying_fires = robot.spec.fall.fallen(z, up);
    // Standing, placed: it must not fire.
    robot.place(&mut data, 0.0, 0.0, 0.0);
    data.forward();
    let (zs, ups) = (data.xpos()[t][2], data.xmat()[t][8]);
    let standing_fires = robot.spec.fall.fallen(zs, ups);
    line(
        "fall rule",
        lying_fires && !standing_fires,
        format!(
            "lying on its back (torso z {z:.3} m, up {up:.2}): {}; standing (z {zs:.3} m): {} \
             (min_height {}, min_up {})",
            if lying_fires {
                "fires"
            } else {
                "does NOT fire"
            },
            if standing_fires {
                "FIRES"
            } else {
                "does not fire"
            },
            robot.spec.fall.min_height,
            robot.spec.fall.min_up
        ),
    )
}
