//! The bundled robots: mass and height against ROBOTS.md, posture holding with and without noise,
//! the ankle rule in forward kinematics, and validation of robot description files.
use gait::{GAIT_JOINTS, Gait, Model, Param, preset};
use mujoco_rs::prelude::*;
use sim::Robot;

/// Each bundled robot with the figures it must match: (name, mass kg, standing height m or None
/// where ROBOTS.md gives none, DOF). T1/K1: their own XML's figures (../shared/notes/RCSSSERVERMJ.md).
const FIGURES: &[(&str, f64, Option<f64>, usize)] = &[
    ("robonova", 1.3, Some(0.31), 16),
    ("nao", 4.607, None, 22),
    ("t1", 31.61, Some(1.167), 23),
    ("k1", 19.67, Some(0.933), 22),
];

/// Loads a bundled robot; the league's (t1, k1) need `scripts/setup-rcss.sh` and fail loudly
/// without it rather than being skipped.
fn load(name: &str) -> Robot {
    Robot::load(name).unwrap_or_else(|e| panic!("loading bundled robot {name}: {e}"))
}

/// A posture each robot holds: its paper preset (Robonova-I, Nao), and for the league's robots
/// the stance that held in the league server (hip −12°, knee 24°, ankle −12°).
fn stance(name: &str) -> Vec<Gait> {
    match name {
        "robonova" => ["paper:robonova-cm-pso", "paper:robonova-am-pso"]
            .iter()
            .map(|p| preset(p).unwrap().gait())
            .collect(),
        "nao" => ["paper:nao-cm-pso", "paper:nao-sm-pso"]
            .iter()
            .map(|p| preset(p).unwrap().gait())
            .collect(),
        _ => {
            let mut p = preset("paper:nao-cm-pso").unwrap();
            p.params.set(Param::Oh, -0.21);
            p.params.set(Param::Ok, 0.42);
            vec![p.gait()]
        }
    }
}

#[test]
fn bundled_robots_match_their_figures_within_5_percent() {
    for &(name, mass, height, dof) in FIGURES {
        let r = load(name);
        assert!(
            (r.mass() - mass).abs() / mass < 0.05,
            "{name} mass {}",
            r.mass()
        );
        if let Some(height) = height {
            let h = r.standing_height();
            assert!((h - height).abs() / height < 0.05, "{name} height {h}");
        }
        assert_eq!(r.dof(), dof, "{name}");
    }
}

#[test]
fn bundled_robots_hold_their_posture_for_10_s_with_and_without_noise() {
    for &(name, ..) in FIGURES {
        let r = load(name);
        for g in stance(name) {
            for noise in [false, true] {
                for seed in 1..=2 {
                    let rep = sim::stand::stand(&r, &g, 10.0, noise, seed);
                    assert!(!rep.fell, "{name} noise={noise} seed={seed}: {rep:?}");
                    assert!(rep.final_height > r.spec.fall.min_height, "{rep:?}");
                }
            }
        }
    }
}

/// Sets the joints kinematically to the gait's targets across a whole cycle and checks that each
/// sole keeps the torso's orientation within 1°, for every robot and every model.
#[test]
fn ankle_rule_keeps_soles_parallel_to_torso_in_forward_kinematics() {
    for &(name, ..) in FIGURES {
        let r = load(name);
        let torso = r.torso;
        // The soles: the bodies the ankle roll joints move.
        let feet = r.feet;
        // SM, AM and CM walks for every robot (the Nao's paper sets have no AM: its CM set read
        // as AM, i.e. without the hip-roll sway).
        let walks: Vec<(String, Gait)> = if r.space.name == "table1" {
            [
                "paper:robonova-sm-ga",
                "paper:robonova-am-pso",
                "paper:robonova-cm-pso",
            ]
            .iter()
            .map(|p| (p.to_string(), preset(p).unwrap().gait()))
            .collect()
        } else {
            let cm = preset("paper:nao-cm-pso").unwrap().gait();
            vec![
                (
                    "paper:nao-sm-pso".into(),
                    preset("paper:nao-sm-pso").unwrap().gait(),
                ),
                (
                    "paper:nao-cm-pso as AM".into(),
                    Gait::new(Model::Am, cm.params),
                ),
                ("paper:nao-cm-pso".into(), cm),
            ]
        };
        let mut data = MjData::new(&r.model);
        for (pname, g) in &walks {
            let t_start = 2.0 * g.period();
            for k in 0..60 {
                let t = t_start + g.period() * k as f64 / 60.0;
                let q = g.targets(t);
                r.place(&mut data, 0.0, 0.0, 0.0);
                for (j, _) in GAIT_JOINTS.iter().enumerate() {
                    let Some(link) = r.gait_map[j] else {
                        continue; // an optional joint (hip yaw) the robot lacks
                    };
                    data.qpos_mut()[r.actuated[link.index].qpos] = link.to_model(q[j]);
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
                        "{name} {pname} t={t:.3}: sole tilted {angle:.3}° from the torso"
                    );
                }
            }
        }
    }
}

fn write_robot(dir: &std::path::Path, joint: &str) -> std::path::PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("robonova.xml"), sim::BUNDLED[0].mjcf.unwrap()).unwrap();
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

/// The league's PD law lives in the model: kp on each `<effector>_pos` actuator (gain kp, bias
/// −kp·q), kd on `<effector>_vel` (gain kd, bias −kd·q̇), from the robot file's gains.
#[test]
fn league_robots_carry_the_servers_pd_gains_and_world() {
    let r = load("t1");
    let id = |n: &str| {
        r.model
            .name_to_id(MjtObjBase::mjOBJ_ACTUATOR, n)
            .unwrap_or_else(|| panic!("actuator {n}"))
    };
    let (gain, bias) = (r.model.actuator_gainprm(), r.model.actuator_biasprm());
    assert_eq!(gain[id("lle1_pos")][0], 150.0);
    assert_eq!(bias[id("lle1_pos")][1], -150.0);
    assert_eq!(gain[id("lle1_vel")][0], 4.0);
    assert_eq!(bias[id("lle1_vel")][2], -4.0);
    assert_eq!(gain[id("lle4_pos")][0], 200.0);
    assert_eq!(gain[id("he1_pos")][0], 40.0, "the default gains");
    assert_eq!(r.model.opt().timestep, 0.005);
    assert_eq!(r.control_steps, 4, "20 ms cycle = 4 substeps");
    assert_eq!(r.actuated.len(), 23, "one controlled actuator per joint");
    assert_eq!(r.actuated[0].effector, "he1");
    assert_eq!(r.joint_sensor("Left_Hip_Pitch"), Some("q_llj1"));
}

#[test]
fn a_robot_file_with_an_impossible_number_is_refused_naming_the_field() {
    let dir = std::env::temp_dir().join(format!("robotnumbers-{}", std::process::id()));
    let path = write_robot(&dir, "l_knee");
    let good = std::fs::read_to_string(&path).unwrap();
    for (from, to, field) in [
        (
            "control_period = ",
            "control_period = inf #",
            "control_period",
        ),
        ("spawn_height = ", "spawn_height = nan #", "spawn_height"),
    ] {
        assert!(good.contains(from), "{from}");
        std::fs::write(&path, good.replacen(from, to, 1)).unwrap();
        let e = Robot::load(path.to_str().unwrap())
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains(field) && e.contains("must be"), "{e}");
    }
}
