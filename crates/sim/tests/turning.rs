//! Turning by hip yaw: the rolls the kinematics give keep a sole in place and level while its
//! hip yaw turns, and the league robots' and the Nao's commanded walks turn in place at their
//! range either way (in process, noise off).
use gait::GaitJoint;
use gait::omni::Command;
use sim::Robot;
use sim::course::Step;
use sim::mujoco_rs::prelude::MjData;

mod common;
use common::{play, shipped_omni};

/// The left sole's sideways position (m) and roll (rad) in the torso frame in pose `q`.
fn left_sole(
    r: &Robot,
    data: &mut MjData<&sim::mujoco_rs::prelude::MjModel>,
    q: &gait::JointTargets,
) -> [f64; 2] {
    r.pose_at(data, q);
    let (t, f) = (r.torso, r.feet[0]);
    let (pt, pf) = (data.xpos()[t], data.xpos()[f]);
    let [w, x, y, z] = data.xquat()[f];
    // Upright torso at the origin with no turn: the world frame is the torso's.
    assert!((data.xquat()[t][0] - 1.0).abs() < 1e-9);
    let roll = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
    [pf[1] - pt[1], roll]
}

#[test]
fn the_rolls_keep_the_sole_in_place_and_level_as_the_hip_yaw_turns() {
    for name in ["t1", "k1"] {
        let r = Robot::load(name).unwrap();
        let mut data = MjData::new(&r.model);
        let posture = gait::preset(&format!("learned:{name}"))
            .unwrap()
            .gait()
            .initial_posture();
        let [[hip, ankle], right] = r.yaw_roll(&mut data, &posture).expect("hip yaws");
        // The legs are mirror images: the same rolls per rad of yaw on both.
        assert!((right[0] - hip).abs() < 1e-6 && (right[1] - ankle).abs() < 1e-6);
        let base = left_sole(&r, &mut data, &posture);
        let turned = |comp: bool| {
            let mut q = posture;
            q[GaitJoint::LeftHipYaw.index()] += 0.1;
            if comp {
                q[GaitJoint::LeftHipRoll.index()] += hip * 0.1;
                q[GaitJoint::LeftAnkleRoll.index()] += ankle * 0.1;
            }
            q
        };
        let bare = left_sole(&r, &mut data, &turned(false));
        let kept = left_sole(&r, &mut data, &turned(true));
        // Uncompensated the crouched leg swings its sole sideways by centimetres and tilts it.
        assert!(
            (bare[0] - base[0]).abs() > 0.01,
            "{name}: {bare:?} {base:?}"
        );
        assert!(
            (bare[1] - base[1]).abs() > 0.02,
            "{name}: {bare:?} {base:?}"
        );
        assert!(
            (kept[0] - base[0]).abs() < 0.002,
            "{name}: {kept:?} {base:?}"
        );
        assert!(
            (kept[1] - base[1]).abs() < 0.005,
            "{name}: {kept:?} {base:?}"
        );
    }
    // Robots without hip yaw joints turn by the differential stride; the Nao's hip yaw-pitch
    // joints are mapped as its hip yaws.
    let rolls = |name: &str| {
        let r = Robot::load(name).unwrap();
        let mut data = MjData::new(&r.model);
        r.yaw_roll(&mut data, &r.rest_gait())
    };
    assert!(rolls("robonova").is_none());
    assert!(rolls("nao").is_some());
}

#[test]
fn the_league_robots_and_the_nao_turn_in_place_at_their_range_either_way() {
    // The Nao by its hip yaw-pitch joints, mapped as hip yaws (robots/nao/nao.toml).
    for name in ["t1", "k1", "nao"] {
        let (r, walk) = shipped_omni(name);
        assert!(walk.settings.turn_yaw != 0.0, "{name} turns by hip yaw");
        for wz in [1.0, -1.0] {
            let command = Command {
                vx: 0.0,
                vy: 0.0,
                wz,
            };
            let res = play(
                &r,
                &walk,
                &[Step::Drive {
                    command,
                    seconds: 6.0,
                }],
            );
            assert!(res.completed, "{name} turning {wz}: fell");
            let got = res.steps[0].achieved.expect("a second half")[2];
            // Within 20 %: the range was measured over both of the server's loops (with and
            // without a cycle of delay), this run has none.
            assert!(
                (got - wz).abs() < 0.2,
                "{name}: {wz} rad/s commanded, {got:.3} achieved"
            );
        }
    }
}
