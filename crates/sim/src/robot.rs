//! Robot descriptions: a small TOML file next to an MJCF (or URDF) model that says which joint is
//! which gait joint (with a sign), the rest pose, the servo model, the control period, the fall rule
//! and the default search space. Loading validates every name against the compiled model.

use crate::servo::ServoSpec;
use gait::{GAIT_JOINTS, GaitJoint, JointTargets, NUM_GAIT_JOINTS, SearchSpace};
use mujoco_rs::prelude::*;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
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

/// Which gait joint drives which model joint.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// The model's joint name.
    pub joint: String,
    /// +1 or −1: the model joint's angle is sign × the gait's angle (gait conventions: see `gait`).
    #[serde(default = "one")]
    pub sign: f64,
    /// The model angle (rad) where the gait's angle is zero: model = sign × gait + offset (e.g. a
    /// SimSpark Nao's arms point forward at zero, so its shoulders swing about +π/2).
    #[serde(default)]
    pub offset: f64,
}

/// How one gait joint drives its model joint: model angle = `sign` × gait angle + `offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitLink {
    /// Index into [`Robot::actuated`].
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

fn one() -> f64 {
    1.0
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
    /// Fall rule.
    pub fall: FallRule,
    /// Gait joint name → model joint.
    pub joints: BTreeMap<String, JointSpec>,
    /// Rest angles (rad) by model joint name; others rest at 0.
    #[serde(default)]
    pub rest: BTreeMap<String, f64>,
    /// The gait (preset name or file) commands use when none is given.
    #[serde(default)]
    pub default_gait: Option<String>,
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
    /// For each gait joint (in [`GAIT_JOINTS`] order): its actuated joint, sign and offset.
    pub gait_map: [GaitLink; NUM_GAIT_JOINTS],
    /// Simulation steps per control period.
    pub control_steps: usize,
    /// The default search space.
    pub space: SearchSpace,
    /// Where it was loaded from (a bundled name or a path).
    pub origin: String,
    /// Joint name → the name of its `jointpos` sensor (the league reports joints by these).
    pub joint_sensors: BTreeMap<String, String>,
    /// The left and right sole bodies: the bodies the ankle roll joints move.
    pub feet: [usize; 2],
}

/// A robot that ships with tfswalk: name, description text, model text.
pub struct Bundled {
    /// Name used by `--robot`.
    pub name: &'static str,
    /// The description (TOML).
    pub toml: &'static str,
    /// The MJCF, or None when the description's `model` names a league robot (`rcsssmj:T1`),
    /// which is loaded from the installed `rcsssmj` package instead of being copied.
    pub mjcf: Option<&'static str>,
}

/// The bundled robots, embedded in the binary (T1 and K1 by reference to the league package).
pub const BUNDLED: &[Bundled] = &[
    Bundled {
        name: "robonova",
        toml: include_str!("../../../robots/robonova/robonova.toml"),
        mjcf: Some(include_str!("../../../robots/robonova/robonova.xml")),
    },
    Bundled {
        name: "nao",
        toml: include_str!("../../../robots/nao/nao.toml"),
        mjcf: Some(include_str!("../../../robots/nao/nao.xml")),
    },
    Bundled {
        name: "t1",
        toml: include_str!("../../../robots/t1/t1.toml"),
        mjcf: None,
    },
    Bundled {
        name: "k1",
        toml: include_str!("../../../robots/k1/k1.toml"),
        mjcf: None,
    },
];

/// The prefix of a `model` field that names a robot of the league's `rcsssmj` package.
pub const LEAGUE_PREFIX: &str = "rcsssmj:";

/// The world the league server puts its robots in (rcsssmj 0.2.1's `world.xml` and server):
/// timestep 0.005 s (the 20 ms cycle is 4 of them), MuJoCo's default Euler integrator and Newton
/// solver, air density and viscosity, a flat pitch with MuJoCo's default friction.
const LEAGUE_WORLD_OPTION: &str = r#"<option timestep="0.005" density="1.2" viscosity="0.00002"/>"#;
const LEAGUE_FLOOR: &str = r#"<geom name="pitch" type="plane" size="32 24 40"/>"#;

/// The `rcsssmj` package's robot folder: `$TFSWALK_RCSSSMJ` if set (the folder holding `T1/`,
/// `K1/`), else the `rcsssmj/resources/robots` folder of the first venv of [`venv_candidates`]
/// that has it.
pub fn league_robots_dir() -> Result<PathBuf, String> {
    if let Ok(dir) = std::env::var("TFSWALK_RCSSSMJ") {
        return Ok(PathBuf::from(dir));
    }
    let venvs = venv_candidates();
    for venv in &venvs {
        let Ok(libs) = std::fs::read_dir(venv.join("lib")) else {
            continue;
        };
        for lib in libs.flatten() {
            let dir = lib.path().join("site-packages/rcsssmj/resources/robots");
            if dir.is_dir() {
                return Ok(dir);
            }
        }
    }
    Err(format!(
        "the league package rcsssmj is not installed (looked in {}); run scripts/setup-rcss.sh, \
         or set TFSWALK_VENV to a venv with rcsssmj==0.2.1, or TFSWALK_RCSSSMJ to its robots folder",
        venvs
            .iter()
            .map(|v| v.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    ))
}

/// The venvs where the league package may be installed, in this order: `$TFSWALK_VENV`; a `.venv`
/// folder in the current directory or the nearest of its parents that has one (a checkout where
/// `scripts/setup-rcss.sh` installed it, from anywhere inside it); a `.venv` beside the running
/// program or in the nearest of its parents (a binary built in a checkout's `target/`). Nothing is
/// baked in at build time.
pub fn venv_candidates() -> Vec<PathBuf> {
    let mut venvs: Vec<PathBuf> = Vec::new();
    if let Ok(v) = std::env::var("TFSWALK_VENV") {
        venvs.push(v.into());
    }
    let nearest = |start: Option<PathBuf>| {
        start.and_then(|dir| {
            dir.ancestors()
                .map(|d| d.join(".venv"))
                .find(|v| v.is_dir())
        })
    };
    let here = nearest(std::env::current_dir().ok());
    let exe = nearest(
        std::env::current_exe()
            .ok()
            .and_then(|e| e.parent().map(Path::to_path_buf)),
    );
    for v in [here, exe].into_iter().flatten() {
        if !venvs.contains(&v) {
            venvs.push(v);
        }
    }
    if venvs.is_empty() {
        venvs.push(".venv".into());
    }
    venvs
}

/// Compiles a league robot (`T1`, `K1`) from the installed package into the league's world.
fn load_league_model(robot: &str, origin: &str) -> Result<MjModel, RobotError> {
    let dir = league_robots_dir().map_err(|msg| RobotError::Io {
        path: origin.to_string(),
        msg,
    })?;
    let path = dir.join(robot).join("robot.xml");
    let text = std::fs::read_to_string(&path).map_err(|e| RobotError::Io {
        path: path.display().to_string(),
        msg: format!("{e} (field 'model' = {LEAGUE_PREFIX}{robot})"),
    })?;
    let xml = league_world(&text, &dir.join(robot)).ok_or_else(|| RobotError::Compile {
        path: path.display().to_string(),
        msg: "no <worldbody> element".into(),
    })?;
    MjModel::from_xml_string(&xml).map_err(|e| RobotError::Compile {
        path: path.display().to_string(),
        msg: e.to_string(),
    })
}

/// The robot's XML with the league's world options and floor added and its mesh folder made
/// absolute (a model compiled from a string has no folder of its own).
fn league_world(robot_xml: &str, robot_dir: &Path) -> Option<String> {
    let meshdir = robot_dir.join("meshes");
    let mut xml = robot_xml.replace(
        r#"meshdir="meshes/""#,
        &format!(r#"meshdir="{}/""#, meshdir.display()),
    );
    let wb = xml.find("<worldbody>")?;
    xml.insert_str(wb + "<worldbody>".len(), LEAGUE_FLOOR);
    xml.insert_str(wb, LEAGUE_WORLD_OPTION);
    Some(xml)
}

fn names(model: &MjModel, kind: MjtObjBase, n: usize) -> Vec<String> {
    (0..n)
        .filter_map(|i| model.id_to_name(kind, i).map(str::to_string))
        .collect()
}

impl Robot {
    /// Loads a bundled robot by name, or a robot description file by path.
    pub fn load(name_or_path: &str) -> Result<Robot, RobotError> {
        if let Some(b) = BUNDLED.iter().find(|b| b.name == name_or_path) {
            let spec = parse_spec(b.toml, b.name)?;
            let model = match b.mjcf {
                Some(mjcf) => MjModel::from_xml_string(mjcf).map_err(|e| RobotError::Compile {
                    path: format!("{} (bundled)", b.name),
                    msg: e.to_string(),
                })?,
                None => load_league_model(
                    spec.model
                        .strip_prefix(LEAGUE_PREFIX)
                        .unwrap_or(&spec.model),
                    b.name,
                )?,
            };
            return Robot::build(spec, model, b.name);
        }
        let path = Path::new(name_or_path);
        if !path.exists() {
            let bundled: Vec<_> = BUNDLED.iter().map(|b| b.name).collect();
            return Err(RobotError::Unknown(
                name_or_path.to_string(),
                bundled.join(", "),
            ));
        }
        let text = std::fs::read_to_string(path).map_err(|e| RobotError::Io {
            path: path.display().to_string(),
            msg: e.to_string(),
        })?;
        let spec = parse_spec(&text, &path.display().to_string())?;
        if let Some(league) = spec.model.strip_prefix(LEAGUE_PREFIX) {
            let model = load_league_model(league, &path.display().to_string())?;
            return Robot::build(spec, model, &path.display().to_string());
        }
        let model_path: PathBuf = path.parent().unwrap_or(Path::new(".")).join(&spec.model);
        if !model_path.exists() {
            return Err(RobotError::Io {
                path: model_path.display().to_string(),
                msg: "model file not found (field 'model')".into(),
            });
        }
        let model = MjModel::from_xml(&model_path).map_err(|e| RobotError::Compile {
            path: model_path.display().to_string(),
            msg: e.to_string(),
        })?;
        Robot::build(spec, model, &path.display().to_string())
    }

    fn build(spec: RobotSpec, mut model: MjModel, origin: &str) -> Result<Robot, RobotError> {
        let path = origin.to_string();
        let invalid = |field: &str, msg: String| RobotError::Invalid {
            path: path.clone(),
            field: field.into(),
            msg,
        };
        let ffi = model.ffi();
        let (njnt, nbody, nu) = (ffi.njnt as usize, ffi.nbody as usize, ffi.nu as usize);
        let unknown = |field: String, kind: &'static str, name: &str, all: Vec<String>| {
            RobotError::UnknownName {
                path: path.clone(),
                field,
                kind,
                name: name.to_string(),
                available: all.join(", "),
            }
        };
        let torso = model
            .name_to_id(MjtObjBase::mjOBJ_BODY, &spec.torso)
            .ok_or_else(|| {
                unknown(
                    "torso".into(),
                    "body",
                    &spec.torso,
                    names(&model, MjtObjBase::mjOBJ_BODY, nbody),
                )
            })?;
        if spec.control_period.is_nan() || spec.control_period <= 0.0 {
            return Err(invalid(
                "control_period",
                format!("must be positive, got {}", spec.control_period),
            ));
        }
        let dt = model.opt().timestep;
        let control_steps = (spec.control_period / dt).round().max(1.0) as usize;
        let space = match &spec.search_space {
            SpaceSpec::Named(n) => SearchSpace::named(n).ok_or_else(|| {
                invalid(
                    "search_space",
                    format!("unknown space '{n}' (expected table1, table9 or a table of bounds)"),
                )
            })?,
            SpaceSpec::Bounds(map) => {
                let mut s = SearchSpace::table1();
                s.name = format!("{} bounds", spec.name);
                for (k, [lo, hi]) in map {
                    s.set_bound(k, *lo, *hi)
                        .map_err(|m| invalid(&format!("search_space.{k}"), m))?;
                }
                s
            }
        };
        // Root free joint.
        let jnt_type = model.jnt_type();
        let qposadr = model.jnt_qposadr();
        let dofadr = model.jnt_dofadr();
        let root_qpos = (0..njnt)
            .find(|&j| jnt_type[j] == MjtJoint::mjJNT_FREE)
            .map(|j| qposadr[j] as usize);
        // Actuated joints.
        let trnid = model.actuator_trnid();
        let jnt_range = model.jnt_range();
        let limited = model.jnt_limited();
        spec.servo.check().map_err(|m| invalid("servo", m))?;
        let (pos_suffix, vel_suffix) = match &spec.servo {
            ServoSpec::Pd {
                position_suffix,
                velocity_suffix,
                ..
            } => (Some(position_suffix.clone()), Some(velocity_suffix.clone())),
            _ => (None, None),
        };
        let actuator_names = names(&model, MjtObjBase::mjOBJ_ACTUATOR, nu);
        let mut actuated = Vec::with_capacity(nu);
        let mut gains: Vec<(usize, usize, f64)> = Vec::new();
        for a in 0..nu {
            let j = trnid[a][0];
            if j < 0 || j as usize >= njnt {
                return Err(invalid(
                    "model",
                    format!("actuator {a} does not drive a joint"),
                ));
            }
            let j = j as usize;
            let jname = model
                .id_to_name(MjtObjBase::mjOBJ_JOINT, j)
                .unwrap_or("")
                .to_string();
            let aname = model
                .id_to_name(MjtObjBase::mjOBJ_ACTUATOR, a)
                .unwrap_or("")
                .to_string();
            let effector = match &pos_suffix {
                Some(suffix) => {
                    if vel_suffix
                        .as_ref()
                        .is_some_and(|v| aname.ends_with(v.as_str()))
                    {
                        let [_, kd] = spec.servo.pd_gains(&jname).expect("pd servo");
                        gains.push((a, 2, kd));
                        continue;
                    }
                    match aname.strip_suffix(suffix.as_str()) {
                        Some(e) => {
                            let [kp, _] = spec.servo.pd_gains(&jname).expect("pd servo");
                            gains.push((a, 1, kp));
                            e.to_string()
                        }
                        None => continue,
                    }
                }
                None => aname.clone(),
            };
            let range = if limited[j] {
                (jnt_range[j][0], jnt_range[j][1])
            } else {
                (f64::NEG_INFINITY, f64::INFINITY)
            };
            actuated.push(Actuated {
                actuator: a,
                rest: spec.rest.get(&jname).copied().unwrap_or(0.0),
                joint: jname,
                qpos: qposadr[j] as usize,
                dof: dofadr[j] as usize,
                range,
                effector,
            });
        }
        if let Some(suffix) = &pos_suffix
            && actuated.is_empty()
        {
            return Err(invalid(
                "servo.position_suffix",
                format!(
                    "no actuator name ends with '{suffix}' (actuators: {})",
                    actuator_names.join(", ")
                ),
            ));
        }
        for name in spec.servo_gain_joints() {
            if !actuated.iter().any(|a| a.joint == name) {
                return Err(unknown(
                    format!("servo.gains.{name}"),
                    "actuated joint",
                    &name,
                    actuated.iter().map(|a| a.joint.clone()).collect(),
                ));
            }
        }
        // The league's PD: gain kp on the position actuator (bias −kp·q), kd on the velocity one
        // (bias −kd·q̇); MuJoCo evaluates them at every physics step, as the server does.
        // SAFETY: only gain values are written; sizes and addresses are untouched.
        unsafe {
            let gainprm = model.actuator_gainprm_mut();
            for &(a, _, g) in &gains {
                gainprm[a][0] = g;
            }
        }
        let biasprm = model.actuator_biasprm_mut();
        for &(a, k, g) in &gains {
            biasprm[a][k] = -g;
        }
        let joint_names = || names(&model, MjtObjBase::mjOBJ_JOINT, njnt);
        for name in spec.rest.keys() {
            if !actuated.iter().any(|a| &a.joint == name) {
                return Err(unknown(
                    format!("rest.{name}"),
                    "actuated joint",
                    name,
                    actuated.iter().map(|a| a.joint.clone()).collect(),
                ));
            }
        }
        for key in spec.joints.keys() {
            if GaitJoint::from_name(key).is_none() {
                return Err(invalid(
                    &format!("joints.{key}"),
                    format!(
                        "not a gait joint (expected one of {})",
                        GAIT_JOINTS.map(|j| j.name()).join(", ")
                    ),
                ));
            }
        }
        let mut gait_map = [GaitLink {
            index: 0,
            sign: 1.0,
            offset: 0.0,
        }; NUM_GAIT_JOINTS];
        for gj in GAIT_JOINTS {
            let field = format!("joints.{}", gj.name());
            let js = spec.joints.get(gj.name()).ok_or_else(|| {
                invalid(
                    &field,
                    "missing: every gait joint needs a model joint".into(),
                )
            })?;
            if model
                .name_to_id(MjtObjBase::mjOBJ_JOINT, &js.joint)
                .is_none()
            {
                return Err(unknown(field, "joint", &js.joint, joint_names()));
            }
            let idx = actuated
                .iter()
                .position(|a| a.joint == js.joint)
                .ok_or_else(|| invalid(&field, format!("joint '{}' has no actuator", js.joint)))?;
            if js.sign != 1.0 && js.sign != -1.0 {
                return Err(invalid(
                    &format!("{field}.sign"),
                    format!("must be 1 or -1, got {}", js.sign),
                ));
            }
            if !js.offset.is_finite() {
                return Err(invalid(&format!("{field}.offset"), "must be finite".into()));
            }
            gait_map[gj.index()] = GaitLink {
                index: idx,
                sign: js.sign,
                offset: js.offset,
            };
        }
        if !(spec.fall.min_up >= -1.0 && spec.fall.min_up <= 1.0) {
            return Err(invalid("fall.min_up", "must lie in [-1, 1]".into()));
        }
        let mut joint_sensors = BTreeMap::new();
        let (stype, sobj) = (model.sensor_type(), model.sensor_objid());
        for sid in 0..model.ffi().nsensor as usize {
            if stype[sid] == MjtSensor::mjSENS_JOINTPOS
                && let (Some(sname), Some(jname)) = (
                    model.id_to_name(MjtObjBase::mjOBJ_SENSOR, sid),
                    model.id_to_name(MjtObjBase::mjOBJ_JOINT, sobj[sid] as usize),
                )
            {
                joint_sensors.insert(jname.to_string(), sname.to_string());
            }
        }
        let feet = [GaitJoint::LeftAnkleRoll, GaitJoint::RightAnkleRoll].map(|j| {
            let joint = &actuated[gait_map[j.index()].index].joint;
            let id = model
                .name_to_id(MjtObjBase::mjOBJ_JOINT, joint)
                .expect("an actuated joint of the model");
            model.jnt_bodyid()[id] as usize
        });
        Ok(Robot {
            feet,
            joint_sensors,
            spec,
            model,
            torso,
            root_qpos,
            actuated,
            gait_map,
            control_steps,
            space,
            origin: origin.to_string(),
        })
    }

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
        let feet = self.feet;
        let mut rel = |targets: &JointTargets| {
            self.place(data, 0.0, 0.0, 0.0);
            let mut q = vec![0.0; self.actuated.len()];
            self.model_targets(targets, &mut q);
            for (a, v) in self.actuated.iter().zip(&q) {
                data.qpos_mut()[a.qpos] = v.clamp(a.range.0, a.range.1);
            }
            data.forward();
            let (t, xpos) = (self.torso, data.xpos());
            [0, 1].map(|k| xpos[t][k] - 0.5 * (xpos[feet[0]][k] + xpos[feet[1]][k]))
        };
        let at_rest = rel(&self.rest_gait());
        let at_posture = rel(posture);
        [at_posture[0] - at_rest[0], at_posture[1] - at_rest[1]]
    }

    /// The `jointpos` sensor of a joint, if the model has one.
    pub fn joint_sensor(&self, joint: &str) -> Option<&str> {
        self.joint_sensors.get(joint).map(String::as_str)
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.spec.name
    }

    /// The rest pose in gait-joint space.
    pub fn rest_gait(&self) -> JointTargets {
        std::array::from_fn(|j| {
            let link = self.gait_map[j];
            link.to_gait(self.actuated[link.index].rest)
        })
    }

    /// Model targets for every actuated joint: gait joints from `gait`, the others at rest.
    pub fn model_targets(&self, gait: &JointTargets, out: &mut [f64]) {
        for (o, a) in out.iter_mut().zip(&self.actuated) {
            *o = a.rest;
        }
        for (link, g) in self.gait_map.iter().zip(gait) {
            out[link.index] = link.to_model(*g);
        }
    }

    /// The gait joints' angles (gait conventions) read from a `qpos` vector.
    pub fn gait_angles(&self, qpos: &[f64]) -> JointTargets {
        std::array::from_fn(|j| {
            let link = self.gait_map[j];
            link.to_gait(qpos[self.actuated[link.index].qpos])
        })
    }

    /// Total mass (kg).
    pub fn mass(&self) -> f64 {
        self.model.body_mass().iter().sum()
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
        // Each geom's bounding box (centre and half-sizes in its own frame) projected on world z.
        let aabb = self.model.geom_aabb();
        let xpos = data.geom_xpos();
        let xmat = data.geom_xmat();
        let bodies = self.model.geom_bodyid();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for g in 0..self.model.ffi().ngeom as usize {
            if bodies[g] == 0 {
                continue;
            }
            let row = &xmat[g][6..9];
            let centre = xpos[g][2] + (0..3).map(|k| row[k] * aabb[g][k]).sum::<f64>();
            let half: f64 = (0..3).map(|k| (row[k] * aabb[g][3 + k]).abs()).sum();
            lo = lo.min(centre - half);
            hi = hi.max(centre + half);
        }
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

impl RobotSpec {
    /// The joints named in a PD servo's `gains` table.
    fn servo_gain_joints(&self) -> Vec<String> {
        match &self.servo {
            ServoSpec::Pd { gains, .. } => gains.keys().cloned().collect(),
            _ => Vec::new(),
        }
    }
}

fn parse_spec(text: &str, path: &str) -> Result<RobotSpec, RobotError> {
    toml::from_str(text).map_err(|e| RobotError::Toml {
        path: path.to_string(),
        msg: e.to_string().replace('\n', " "),
    })
}
