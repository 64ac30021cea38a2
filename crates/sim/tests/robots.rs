//! The bundled robots: mass and height against ROBOTS.md, posture holding with and without noise,
//! the ankle rule in forward kinematics, and validation of robot description files.
use gait::{GAIT_JOINTS, preset};
use mujoco_rs::prelude::*;
use sim::Robot;

#[test]
fn robonova_mass_and_height_match_robots_md_within_5_percent() {
    let r = Robot::load("robonova").unwrap();
    assert!((r.mass() - 1.3).abs() / 1.3 < 0.05, "mass {}", r.mass());
    let h = r.standing_height();
    assert!((h - 0.31).abs() / 0.31 < 0.05, "height {h}");
    assert_eq!(r.dof(), 16);
}

#[test]
fn robonova_holds_its_posture_for_10_s_with_and_without_noise() {
    let r = Robot::load("robonova").unwrap();
    for name in ["paper:robonova-cm-pso", "paper:robonova-am-pso"] {
        let g = preset(name).unwrap().gait();
        for noise in [false, true] {
            for seed in 1..=3 {
                let rep = sim::stand::stand(&r, &g, 10.0, noise, seed);
                assert!(!rep.fell, "{name} noise={noise} seed={seed}: {rep:?}");
                assert!(rep.final_height > 0.15, "{rep:?}");
            }
        }
    }
}

/// Sets the joints kinematically to the gait's targets across a whole cycle and checks that each
/// sole keeps the torso's orientation within 1°.
#[test]
fn ankle_rule_keeps_soles_parallel_to_torso_in_forward_kinematics() {
    let r = Robot::load("robonova").unwrap();
    let torso = r.torso;
    let feet = [
        r.model
            .name_to_id(MjtObjBase::mjOBJ_BODY, "l_foot")
            .unwrap(),
        r.model
            .name_to_id(MjtObjBase::mjOBJ_BODY, "r_foot")
            .unwrap(),
    ];
    let mut data = MjData::new(&r.model);
    for name in [
        "paper:robonova-cm-pso",
        "paper:robonova-cm-ga",
        "paper:robonova-sm-ga",
    ] {
        let g = preset(name).unwrap().gait();
        let t_start = 2.0 * g.period();
        for k in 0..60 {
            let t = t_start + g.period() * k as f64 / 60.0;
            let q = g.targets(t);
            r.place(&mut data, 0.0, 0.0, 0.0);
            for (j, _) in GAIT_JOINTS.iter().enumerate() {
                let (idx, sign) = r.gait_map[j];
                data.qpos_mut()[r.actuated[idx].qpos] = sign * q[j];
            }
            data.forward();
            let rt = data.xmat()[torso];
            for &f in &feet {
                let rf = data.xmat()[f];
                // Angle between the two frames: trace of R_torsoᵀ R_foot = 1 + 2 cos θ.
                let mut trace = 0.0;
                for i in 0..3 {
                    for c in 0..3 {
                        trace += rt[3 * c + i] * rf[3 * c + i];
                    }
                }
                let angle = ((trace - 1.0) / 2.0).clamp(-1.0, 1.0).acos().to_degrees();
                assert!(
                    angle < 1.0,
                    "{name} t={t:.3}: sole tilted {angle:.3}° from the torso"
                );
            }
        }
    }
}

fn write_robot(dir: &std::path::Path, joint: &str) -> std::path::PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("robonova.xml"), sim::BUNDLED[0].mjcf).unwrap();
    let toml = sim::BUNDLED[0].toml.replace(
        "left_knee = { joint = \"l_knee\"",
        &format!("left_knee = {{ joint = \"{joint}\""),
    );
    let path = dir.join("robot.toml");
    std::fs::write(&path, toml).unwrap();
    path
}

#[test]
fn a_robot_file_works_by_path_and_a_bad_joint_name_is_reported_with_the_names_that_exist() {
    let dir = std::env::temp_dir().join(format!("robotfile-{}", std::process::id()));
    let good = write_robot(&dir.join("good"), "l_knee");
    let r = Robot::load(good.to_str().unwrap()).unwrap();
    assert_eq!(r.name(), "robonova");
    let bad = write_robot(&dir.join("bad"), "l_kneee");
    let e = Robot::load(bad.to_str().unwrap())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("joints.left_knee"), "{e}");
    assert!(e.contains("no joint named 'l_kneee'"), "{e}");
    assert!(
        e.contains("l_knee") && e.contains("r_hip_pitch"),
        "lists the names: {e}"
    );
    let e = Robot::load("no-such-robot").err().unwrap().to_string();
    assert!(e.contains("unknown robot") && e.contains("robonova"), "{e}");
}

#[test]
fn broken_mjcf_and_malformed_toml_are_clear_errors() {
    let dir = std::env::temp_dir().join(format!("robotbroken-{}", std::process::id()));
    let path = write_robot(&dir, "l_knee");
    std::fs::write(
        dir.join("robonova.xml"),
        "<mujoco><worldbody><body></mujoco>",
    )
    .unwrap();
    let e = Robot::load(path.to_str().unwrap())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("could not compile"), "{e}");
    std::fs::write(&path, "name = 3\n").unwrap();
    let e = Robot::load(path.to_str().unwrap())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("robot.toml"), "{e}");
}
