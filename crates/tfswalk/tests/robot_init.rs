//! `tfswalk robot init` and `robot check`: the bundled robots' descriptions found again from their
//! models, models made for the purpose (renamed joints, flipped axes, mirrored names, a URDF
//! export), and the checks catching a wrong sign, spawn height and fall rule.

mod common;
use common::{ok, tfswalk};
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tfswalk-init-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

/// A description's joint map: (gait joint, model joint, sign, offset), sorted by gait joint.
type JointMap = Vec<(String, String, f64, f64)>;

/// Runs `robot init MODEL --out OUT`; returns (success, stdout + stderr, the joint map written).
fn init(model: &Path, out: &Path) -> (bool, String, JointMap) {
    let o = tfswalk(&[
        "robot",
        "init",
        model.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let map = std::fs::read_to_string(out)
        .ok()
        .and_then(|t| joints(&t))
        .unwrap_or_default();
    (o.status.success(), text, map)
}

/// The [joints] table of a description: (gait joint, model joint, sign, offset), sorted.
fn joints(toml_text: &str) -> Option<JointMap> {
    let v: toml::Value = toml::from_str(toml_text).ok()?;
    let mut out: Vec<_> = v["joints"]
        .as_table()
        .unwrap()
        .iter()
        .map(|(g, j)| {
            let num = |k: &str| {
                j.get(k).map_or(if k == "sign" { 1.0 } else { 0.0 }, |x| {
                    x.as_float().or(x.as_integer().map(|i| i as f64)).unwrap()
                })
            };
            (
                g.clone(),
                j["joint"].as_str().unwrap().to_string(),
                num("sign"),
                num("offset"),
            )
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    Some(out)
}

fn shipped(robot: &str) -> JointMap {
    joints(&std::fs::read_to_string(repo(&format!("robots/{robot}/{robot}.toml"))).unwrap())
        .unwrap()
}

#[test]
fn init_finds_the_bundled_robots_joint_maps_and_signs() {
    let dir = tmp("bundled");
    let league =
        sim::robot::league_robots_dir().expect("the league package (scripts/setup-rcss.sh)");
    for (robot, model) in [
        ("robonova", repo("robots/robonova/robonova.xml")),
        ("nao", repo("robots/nao/nao.xml")),
        ("t1", league.join("T1/robot.xml")),
        ("k1", league.join("K1/robot.xml")),
    ] {
        let (ok, text, map) = init(&model, &dir.join(format!("{robot}.toml")));
        assert!(ok, "{robot}: {text}");
        // The Nao's hip yaw-pitch joints (45° between Z and Y) are no yaws to `robot init`;
        // its shipped description maps them as its hip yaws by hand (docs/omni.md).
        let mut want = shipped(robot);
        if robot == "nao" {
            let all = want.len();
            want.retain(|j| !j.0.ends_with("hip_yaw"));
            assert_eq!(all - want.len(), 2, "the Nao's shipped hip yaws");
        }
        assert_eq!(map.len(), want.len(), "{robot}");
        for (got, want) in map.iter().zip(&want) {
            assert_eq!(got.0, want.0);
            assert_eq!((&got.1, got.2), (&want.1, want.2), "{robot} {}", got.0);
            assert!(
                (got.3 - want.3).abs() < 1e-3,
                "{robot} {} offset {} vs {}",
                got.0,
                got.3,
                want.3
            );
        }
        // The league robots' hip yaws are found too (turning uses them); the others have none.
        let yaws = if robot.ends_with('1') { 2 } else { 0 };
        assert_eq!(map.len(), 12 + yaws, "{robot}");
        assert!(
            text.contains("ok   spawn height") && !text.contains("FAIL"),
            "{robot}: {text}"
        );
    }
}

/// The Robonova-I's MJCF with `edit` applied, written into `dir`.
fn robonova_variant(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let xml = std::fs::read_to_string(repo("robots/robonova/robonova.xml")).unwrap();
    let path = dir.join(format!("{name}.xml"));
    std::fs::write(&path, edit(xml)).unwrap();
    path
}

#[test]
fn init_finds_renamed_flipped_and_mirrored_joints_by_the_kinematic_tree() {
    let dir = tmp("variants");
    let names = [
        "l_hip_roll",
        "l_hip_pitch",
        "l_knee",
        "l_ankle_pitch",
        "l_ankle_roll",
        "l_shoulder_pitch",
        "l_shoulder_roll",
        "l_elbow",
        "r_hip_roll",
        "r_hip_pitch",
        "r_knee",
        "r_ankle_pitch",
        "r_ankle_roll",
        "r_shoulder_pitch",
        "r_shoulder_roll",
        "r_elbow",
    ];
    // Renamed: every joint (and actuator) called j00..j15; the map follows the tree.
    let renamed = robonova_variant(&dir, "renamed", |mut x| {
        for (i, n) in names.iter().enumerate() {
            x = x.replace(&format!("\"{n}\""), &format!("\"j{i:02}\""));
        }
        x
    });
    let (ok, text, map) = init(&renamed, &dir.join("renamed.toml"));
    assert!(ok, "{text}");
    let want: Vec<_> = shipped("robonova")
        .into_iter()
        .map(|(g, j, s, o)| {
            let i = names.iter().position(|n| *n == j).unwrap();
            (g, format!("j{i:02}"), s, o)
        })
        .collect();
    assert_eq!(map, want);
    // Flipped axes: the left knee about −Y and the right hip roll about −X (ranges mirrored).
    let flipped = robonova_variant(&dir, "flipped", |x| {
        x.replace(
            r#"<joint name="l_knee" axis="0 1 0" range="-0.1 1.5708"/>"#,
            r#"<joint name="l_knee" axis="0 -1 0" range="-1.5708 0.1"/>"#,
        )
        .replace(
            r#"<position name="l_knee" joint="l_knee" ctrlrange="-0.1 1.5708"/>"#,
            r#"<position name="l_knee" joint="l_knee" ctrlrange="-1.5708 0.1"/>"#,
        )
        .replace(
            r#"<joint name="r_hip_roll" axis="1 0 0" range="-0.8 0.8"/>"#,
            r#"<joint name="r_hip_roll" axis="-1 0 0" range="-0.8 0.8"/>"#,
        )
    });
    let (ok, text, map) = init(&flipped, &dir.join("flipped.toml"));
    assert!(ok, "{text}");
    let sign = |g: &str| map.iter().find(|m| m.0 == g).unwrap().2;
    assert_eq!(sign("left_knee"), -1.0);
    assert_eq!(sign("right_hip_roll"), -1.0);
    assert_eq!(sign("right_knee"), 1.0);
    // Mirrored names: the left limbs called r_*, the right ones l_*: the map follows the place
    // (left at +Y) and the file says the names disagree.
    let mirrored = robonova_variant(&dir, "mirrored", |x| {
        x.replace("\"l_", "\"TMP_")
            .replace("\"r_", "\"l_")
            .replace("\"TMP_", "\"r_")
    });
    let out = dir.join("mirrored.toml");
    let (ok, text, map) = init(&mirrored, &out);
    assert!(ok, "{text}");
    assert_eq!(map.iter().find(|m| m.0 == "left_knee").unwrap().1, "r_knee");
    let written = std::fs::read_to_string(&out).unwrap();
    assert!(
        written.contains("# CHECK: left_knee: its name says right, its place says left"),
        "{written}"
    );
}

#[test]
fn init_handles_tilted_axes_roll_before_pitch_soft_servos_and_contactless_models() {
    let dir = tmp("designs");
    // Hip roll axes tilted 30° (as Apptronik's Apollo has them): still the hip rolls, each line
    // saying by how much to check; the checks pass.
    let tilted = robonova_variant(&dir, "tilted", |x| {
        x.replace(
            r#"<joint name="l_hip_roll" axis="1 0 0""#,
            r#"<joint name="l_hip_roll" axis="0.866 0 0.5""#,
        )
        .replace(
            r#"<joint name="r_hip_roll" axis="1 0 0""#,
            r#"<joint name="r_hip_roll" axis="0.866 0 -0.5""#,
        )
    });
    let out = dir.join("tilted.toml");
    let (ok, text, map) = init(&tilted, &out);
    assert!(ok && !text.contains("FAIL"), "{text}");
    assert_eq!(map, shipped("robonova"));
    let written = std::fs::read_to_string(&out).unwrap();
    assert!(
        written.contains(
            "# CHECK: left_hip_roll: its axis (0.87, 0.00, 0.50 in the torso frame) is 30° off"
        ),
        "{written}"
    );
    assert!(!written.contains("left_knee: its axis"), "{written}");
    // The ankle roll above the ankle pitch (the sole turns with the pitch joint's body): the
    // checks measure the sole on the last ankle joint's body.
    let swapped = robonova_variant(&dir, "swapped", |x| {
        let (pitch, roll) = (
            r#"<joint name="l_ankle_pitch" axis="0 1 0" range="-1.5708 1.5708"/>"#,
            r#"<joint name="l_ankle_roll" axis="1 0 0" range="-0.8 0.8"/>"#,
        );
        x.replace(pitch, "SWAP")
            .replace(roll, pitch)
            .replace("SWAP", roll)
    });
    let (ok, text, map) = init(&swapped, &dir.join("swapped.toml"));
    assert!(ok && !text.contains("FAIL"), "{text}");
    assert!(text.contains("ok   sign left_ankle_pitch"), "{text}");
    assert_eq!(map, shipped("robonova"));
    // Servos too soft to hold the robot up open loop (gains tuned for a balancing policy): the
    // file says so; the Robonova-I's own (kp 8 on each ankle) are not.
    let soft = robonova_variant(&dir, "soft", |x| {
        x.replace(r#"<position kp="8""#, r#"<position kp="0.5""#)
    });
    let out = dir.join("soft.toml");
    init(&soft, &out);
    let written = std::fs::read_to_string(&out).unwrap();
    assert!(
        written.contains(
            "# CHECK: the ankle pitch actuators' stiffness (1 N·m/rad, both ankles) is below m·g·h"
        ),
        "{written}"
    );
    let out = dir.join("stiff.toml");
    init(&repo("robots/robonova/robonova.xml"), &out);
    assert!(!std::fs::read_to_string(&out).unwrap().contains("stiffness"));
    // No geom that collides (contacts left to a scene file): refused with the reason.
    let contactless = robonova_variant(&dir, "contactless", |x| {
        x.replace(
            r#"contype="1" conaffinity="0" rgba="0.25"#,
            r#"contype="0" conaffinity="0" rgba="0.25"#,
        )
    });
    let (ok, text, _) = init(&contactless, &dir.join("contactless.toml"));
    assert!(
        !ok && text.contains("no geom of the robot collides with anything"),
        "{text}"
    );
}

#[test]
fn robots_without_ankle_rolls_or_arms_get_those_joints_absent() {
    let dir = tmp("absent");
    // No ankle rolls (as the Unitree H1) and no arms: the description lists them as absent, the
    // checks say so, the robot still stands and walks.
    let bare = robonova_variant(&dir, "bare", |x| {
        let mut x = x;
        for side in ["l", "r"] {
            x = x
                .replace(
                    &format!(r#"<joint name="{side}_ankle_roll" axis="1 0 0" range="-0.8 0.8"/>"#),
                    "",
                )
                .replace(
                    &format!(
                        r#"<position name="{side}_ankle_roll" joint="{side}_ankle_roll" ctrlrange="-0.8 0.8"/>"#
                    ),
                    "",
                );
        }
        let arms = x.find("<!-- left arm -->").unwrap();
        let end = x.find("  </worldbody>").unwrap();
        let body_end = x[..end].rfind("</body>").unwrap();
        x.replace_range(arms..body_end, "");
        x.lines()
            .filter(|l| !l.contains("shoulder") && !l.contains("elbow"))
            .collect::<Vec<_>>()
            .join("\n")
    });
    let out = dir.join("bare.toml");
    let (ok, text, map) = init(&bare, &out);
    assert!(ok && !text.contains("FAIL"), "{text}");
    assert!(
        text.contains("left_ankle_roll      absent (CHECK)"),
        "{text}"
    );
    assert!(
        text.contains("ok   sign right_shoulder_pitch  absent (the description's `absent`)"),
        "{text}"
    );
    assert_eq!(map.len(), 8, "{map:?}");
    let written = std::fs::read_to_string(&out).unwrap();
    assert!(
        written.contains(
            r#"absent = ["left_ankle_roll", "left_shoulder_pitch", "right_ankle_roll", "right_shoulder_pitch"]"#
        ),
        "{written}"
    );
    assert!(
        written.contains("the left leg has no ankle roll joint"),
        "{written}"
    );
    let o = tfswalk(&[
        "evaluate",
        "--robot",
        out.to_str().unwrap(),
        "--gait",
        "learned:robonova-open",
        "--trials",
        "2",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Only ankle rolls and shoulder pitches may be absent, and not while mapped.
    for (edit, says) in [
        (
            r#"absent = ["left_knee"]"#,
            "absent[0]: 'left_knee' cannot be absent",
        ),
        (
            r#"absent = ["left_hip_roll"]"#,
            "absent[0]: 'left_hip_roll' cannot be absent",
        ),
    ] {
        let bad = dir.join("bad.toml");
        std::fs::write(
            &bad,
            written.replace(
                r#"absent = ["left_ankle_roll", "left_shoulder_pitch", "right_ankle_roll", "right_shoulder_pitch"]"#,
                edit,
            ),
        )
        .unwrap();
        let o = tfswalk(&["robot", "check", bad.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(says), "{err}");
    }
    let twice = dir.join("twice.toml");
    let shipped = std::fs::read_to_string(repo("robots/robonova/robonova.toml")).unwrap();
    let model = repo("robots/robonova/robonova.xml");
    std::fs::write(
        &twice,
        shipped
            .replace(
                "model = \"robonova.xml\"",
                &format!("model = {:?}", model.to_str().unwrap()),
            )
            .replacen("\n[", "\nabsent = [\"left_ankle_roll\"]\n\n[", 1),
    )
    .unwrap();
    let o = tfswalk(&["robot", "check", twice.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("is absent and mapped in [joints] at once"),
        "{err}"
    );
}

#[test]
fn init_takes_a_urdf_and_the_loader_completes_it() {
    let dir = tmp("urdf");
    let urdf = repo("crates/sim/tests/models/testbiped.urdf");
    let out = dir.join("biped.toml");
    let (ok, text, map) = init(&urdf, &out);
    assert!(ok, "{text}");
    let expect = |g: &str, joint: &str, sign: f64| {
        let m = map.iter().find(|m| m.0 == g).unwrap();
        assert_eq!((m.1.as_str(), m.2), (joint, sign), "{g}");
    };
    expect("left_hip_pitch", "l_hip_pitch_joint", 1.0);
    expect("right_hip_pitch", "r_hip_pitch_joint", -1.0);
    expect("right_knee", "r_knee_joint", -1.0);
    expect("right_ankle_pitch", "r_ankle_pitch_joint", -1.0);
    expect("left_ankle_roll", "l_ankle_roll_joint", 1.0);
    expect("right_shoulder_pitch", "r_shoulder_pitch_joint", 1.0);
    let written = std::fs::read_to_string(&out).unwrap();
    for added in [
        "a free joint",
        "a floor",
        "a position actuator on each of its 14 hinge joints",
    ] {
        assert!(written.contains(added), "{added}: {written}");
    }
    // init ran `robot check` on it: it stands in its rest pose and a crouch, signs verified.
    assert!(
        text.contains("ok   stand crouch") && !text.contains("FAIL"),
        "{text}"
    );
    let o = tfswalk(&["robot", "check", out.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let lines: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(lines.as_array().unwrap().len(), 18);
    // The description asks for the selection stage; `optimize` runs it unless told otherwise.
    assert!(written.contains("\nselect = 8\n"), "{written}");
    let run = |extra: &[&str], out: &str| {
        let out = dir.join(out);
        let (robot, dest) = (dir.join("biped.toml"), out.to_str().unwrap());
        let mut args = vec![
            "optimize",
            "--robot",
            robot.to_str().unwrap(),
            "--evals",
            "40",
            "--runs",
            "1",
            "--report-trials",
            "0",
            "--select-trials",
            "5",
            "--json",
            "--out",
            dest,
        ];
        args.extend_from_slice(extra);
        let o = tfswalk(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    assert!(run(&[], "sel").join("selected_gait.json").exists());
    assert!(
        !run(&["--select", "0"], "nosel")
            .join("selected_gait.json")
            .exists()
    );
}

#[test]
fn bad_models_are_refused_with_the_reason() {
    let dir = tmp("badmodels");
    let mesh = dir.join("mesh.xml");
    std::fs::write(
        &mesh,
        r#"<mujoco><asset><mesh name="foot" file="meshes/foot.stl"/></asset>
<worldbody><body name="torso"><freejoint/><geom type="mesh" mesh="foot"/></body></worldbody></mujoco>"#,
    )
    .unwrap();
    let (ok, text, _) = init(&mesh, &dir.join("a.toml"));
    assert!(!ok && text.contains("meshes/foot.stl"), "{text}");
    let legless = dir.join("legless.xml");
    std::fs::write(
        &legless,
        r#"<mujoco><worldbody><body name="torso" pos="0 0 0.2"><freejoint/><geom type="box" size="0.1 0.1 0.1"/></body></worldbody></mujoco>"#,
    )
    .unwrap();
    let (ok, text, _) = init(&legless, &dir.join("b.toml"));
    assert!(!ok && text.contains("could not find two feet"), "{text}");
    let (ok, text, _) = init(&dir.join("none.xml"), &dir.join("c.toml"));
    assert!(!ok && text.contains("no such model file"), "{text}");
    // An existing description is not replaced unasked.
    std::fs::write(dir.join("keep.toml"), "x").unwrap();
    let (ok, text, _) = init(
        &repo("robots/robonova/robonova.xml"),
        &dir.join("keep.toml"),
    );
    assert!(!ok && text.contains("--force"), "{text}");
    assert_eq!(std::fs::read_to_string(dir.join("keep.toml")).unwrap(), "x");
}

#[test]
fn check_catches_a_wrong_sign_spawn_height_and_fall_rule() {
    let dir = tmp("check");
    let text = std::fs::read_to_string(repo("robots/robonova/robonova.toml")).unwrap();
    let model = repo("robots/robonova/robonova.xml");
    let text = text.replace(
        "model = \"robonova.xml\"",
        &format!("model = \"{}\"", model.display()),
    );
    let run = |name: &str, edited: String| {
        let p = dir.join(format!("{name}.toml"));
        std::fs::write(&p, edited).unwrap();
        let o = tfswalk(&["robot", "check", p.to_str().unwrap()]);
        (
            o.status.success(),
            String::from_utf8_lossy(&o.stdout).into_owned(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let good = dir.join("good.toml");
    std::fs::write(&good, &text).unwrap();
    assert!(ok(&["robot", "check", good.to_str().unwrap()]).contains("ok   fall rule"));
    let (ok, out, err) = run(
        "sign",
        text.replace(
            r#"left_knee = { joint = "l_knee", sign = 1 }"#,
            r#"left_knee = { joint = "l_knee", sign = -1 }"#,
        ),
    );
    assert!(
        !ok && out.contains("FAIL sign left_knee") && err.contains("sign left_knee"),
        "{out}"
    );
    let (ok, out, _) = run(
        "spawn",
        text.replace("spawn_height = 0.225", "spawn_height = 0.26"),
    );
    assert!(!ok && out.contains("FAIL spawn height"), "{out}");
    let (ok, out, _) = run(
        "fall",
        text.replace("min_height = 0.13", "min_height = 0.24"),
    );
    assert!(
        !ok && out.contains("FAIL fall rule") && out.contains("standing (z 0.225 m): FIRES"),
        "{out}"
    );
}

#[test]
fn robot_calibrate_replays_the_shipped_simspark_logs() {
    let plots = tmp("calibrate");
    let out = ok(&[
        "robot",
        "calibrate",
        repo("data/simspark").to_str().unwrap(),
        "--plots",
        plots.to_str().unwrap(),
        "--json",
    ]);
    let rows: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = rows.as_array().unwrap();
    // 14 logs (12 step responses, 2 walks), each played in the three modes.
    assert_eq!(rows.len(), 42, "{out}");
    for r in rows {
        if r["kind"] == "step airborne" && r["mode"] != "open" {
            assert!(r["joint_rms"].as_f64().unwrap() < 0.02, "{r}");
        }
        // The smooth-knee walk stays up its 20 s with the undriven joints held.
        if r["log"] == "walk_cm_smooth_K12.csv" && r["mode"] == "hold" {
            assert!(r["fell_at"].is_null(), "{r}");
        }
    }
    assert!(plots.join("walk_cm_smooth_K12.png").is_file());
    assert!(plots.join("step_standing_K25_left_knee.svg").is_file());
    // A file that is not a log: one line naming it.
    let bad = plots.join("step_bad.csv");
    std::fs::write(&bad, "cycle,t_sim\n1,2\n").unwrap();
    let o = tfswalk(&["robot", "calibrate", bad.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("step_bad.csv: no column"), "{err}");
}
