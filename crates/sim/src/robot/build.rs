//! Loading a robot: its description (a bundled name or a path), its model (MJCF, URDF or a league
//! robot) and the validation of every name in the description against the compiled model.

use super::league::{LEAGUE_PREFIX, load_league_model};
use super::spec::{MAX_SELECT, MAY_BE_ABSENT, RobotSpec, SpaceSpec, parse_spec};
use super::*;
use crate::servo::ServoSpec;
use gait::GaitJoint;
use std::path::{Path, PathBuf};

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
        let kp = match spec.servo {
            ServoSpec::Position { kp, .. } => kp,
            _ => None,
        };
        let (model, _) = compile_model(&model_path, kp)?;
        Robot::build(spec, model, &path.display().to_string())
    }

    /// A robot from a description's text (`origin` names it in errors) over an already compiled
    /// `model`: every field parsed and validated against the model, as [`Robot::load`] does.
    pub fn from_description(text: &str, model: MjModel, origin: &str) -> Result<Robot, RobotError> {
        Robot::build(parse_spec(text, origin)?, model, origin)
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
        if !(spec.control_period.is_finite()
            && spec.control_period > 0.0
            && spec.control_period <= 1.0)
        {
            return Err(invalid(
                "control_period",
                format!("= {:?}: must be a period in (0, 1] s", spec.control_period),
            ));
        }
        if !(spec.spawn_height.is_finite() && spec.spawn_height > 0.0 && spec.spawn_height <= 100.0)
        {
            return Err(invalid(
                "spawn_height",
                format!("= {:?}: must be a height in (0, 100] m", spec.spawn_height),
            ));
        }
        for (f, v) in [
            ("fall.min_height", spec.fall.min_height),
            ("fall.min_up", spec.fall.min_up),
        ] {
            if !v.is_finite() {
                return Err(invalid(f, format!("= {v:?}: must be a finite number")));
            }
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
        if spec.command_delay > super::spec::MAX_COMMAND_DELAY {
            return Err(invalid(
                "command_delay",
                format!(
                    "= {}: must be a whole number of control periods in [0, {}]",
                    spec.command_delay,
                    super::spec::MAX_COMMAND_DELAY
                ),
            ));
        }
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
        if spec.select > MAX_SELECT {
            return Err(invalid(
                "select",
                format!("{} is out of range 0..={MAX_SELECT}", spec.select),
            ));
        }
        for (i, name) in spec.absent.iter().enumerate() {
            let field = format!("absent[{i}]");
            if !MAY_BE_ABSENT.contains(&name.as_str()) {
                return Err(invalid(
                    &field,
                    format!(
                        "'{name}' cannot be absent (only {} can: a walk needs the others)",
                        MAY_BE_ABSENT.join(", ")
                    ),
                ));
            }
            if spec.joints.contains_key(name) {
                return Err(invalid(
                    &field,
                    format!("'{name}' is absent and mapped in [joints] at once"),
                ));
            }
        }
        let mut gait_map = [None; NUM_GAIT_JOINTS];
        for gj in GAIT_JOINTS {
            let field = format!("joints.{}", gj.name());
            // Absent as declared, or an optional joint (the hip yaws) left unmapped.
            if spec.absent.iter().any(|a| a == gj.name())
                || (gj.optional() && !spec.joints.contains_key(gj.name()))
            {
                continue;
            }
            let js = spec.joints.get(gj.name()).ok_or_else(|| {
                invalid(
                    &field,
                    "missing: every gait joint needs a model joint (ankle rolls and shoulder \
                     pitches the robot lacks go in `absent`)"
                        .into(),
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
            gait_map[gj.index()] = Some(GaitLink {
                index: idx,
                sign: js.sign,
                offset: js.offset,
            });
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
        // The sole: the body of whichever ankle joint comes last down the leg (the roll on
        // most robots; the pitch where it follows the roll, as on Apptronik's Apollo, or where
        // there is no roll).
        let body_of = |j: GaitJoint| {
            let link = gait_map[j.index()]?;
            let joint = &actuated[link.index].joint;
            let id = model
                .name_to_id(MjtObjBase::mjOBJ_JOINT, joint)
                .expect("an actuated joint of the model");
            Some(model.jnt_bodyid()[id] as usize)
        };
        let depth = |mut b: usize| {
            let mut n = 0;
            while b != 0 {
                b = model.body_parentid()[b] as usize;
                n += 1;
            }
            n
        };
        let feet = [
            (GaitJoint::LeftAnkleRoll, GaitJoint::LeftAnklePitch),
            (GaitJoint::RightAnkleRoll, GaitJoint::RightAnklePitch),
        ]
        .map(|(roll, pitch)| {
            let p = body_of(pitch).expect("ankle pitches are never absent");
            match body_of(roll) {
                Some(r) if depth(r) >= depth(p) => r,
                _ => p,
            }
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
}

/// Compiles a robot's model file, MJCF or URDF (MuJoCo reads both). A model without a floating
/// base gets a free joint on its root body, one without a ground plane gets a floor, and one
/// without any actuator gets a position actuator on every hinge joint (gain `kp`, else 5 × the
/// robot's mass in kg; critically damped): a URDF has none of the three, and a model exported for
/// a fixed-base simulator often lacks them. Returns the model and what was added. A model that
/// has all three compiles exactly as MuJoCo compiles it.
pub fn compile_model(path: &Path, kp: Option<f64>) -> Result<(MjModel, Vec<String>), RobotError> {
    let folder = path
        .parent()
        .map_or(".".into(), |p| p.display().to_string());
    let err = |e: String| RobotError::Compile {
        path: path.display().to_string(),
        msg: if e.contains("Error opening file") {
            format!(
                "{e} (a missing mesh or include: paths resolve against the model's folder '{folder}' and its meshdir)"
            )
        } else {
            e
        },
    };
    let first = MjModel::from_xml(path);
    if let Ok(model) = &first
        && has_free_joint(model)
        && has_plane(model)
        && model.ffi().nu > 0
    {
        return Ok((first.expect("compiled"), Vec::new()));
    }
    let mut spec = MjSpec::from_xml(path).map_err(|e| err(e.to_string()))?;
    let mut added = Vec::new();
    let free = spec
        .world_body()
        .joint_iter(true)
        .any(|j| j.type_() == MjtJoint::mjJNT_FREE);
    let plane = spec
        .world_body()
        .geom_iter(false)
        .any(|g| g.type_() == MjtGeomBase::mjGEOM_PLANE);
    if !free {
        let world = spec.world_body_mut();
        let mut roots = world.body_iter_mut();
        let root = roots
            .next()
            .ok_or_else(|| err("the model has no body".into()))?;
        if roots.next().is_some() {
            return Err(err(
                "the model has several root bodies and no free joint: tfswalk needs one robot \
                 whose root body floats (add <freejoint/> to it)"
                    .into(),
            ));
        }
        if root.joint_iter(false).next().is_some() {
            return Err(err(
                "the root body has joints but no free joint: tfswalk needs a floating base \
                 (make its first joint <freejoint/>)"
                    .into(),
            ));
        }
        root.add_free_joint();
        added.push("a free joint on the root body".to_string());
    }
    if !plane {
        spec.world_body_mut()
            .add_geom()
            .with_type(MjtGeomBase::mjGEOM_PLANE)
            .with_size([50.0, 50.0, 0.1]);
        added.push("a floor".to_string());
    }
    let model = spec.compile().map_err(|e| err(e.to_string()))?;
    if model.ffi().nu > 0 {
        return Ok((model, added));
    }
    let gain = kp.unwrap_or_else(|| 5.0 * model.body_mass().iter().sum::<f64>());
    let hinges: Vec<String> = spec
        .world_body()
        .joint_iter(true)
        .filter(|j| j.type_() == MjtJoint::mjJNT_HINGE)
        .map(|j| j.name().to_string())
        .collect();
    if hinges.iter().any(String::is_empty) {
        return Err(err(
            "the model has no actuators and unnamed hinge joints: name every joint".into(),
        ));
    }
    for name in &hinges {
        let a = spec.add_actuator().with_trntype(MjtTrn::mjTRN_JOINT);
        a.set_target(name);
        a.set_to_position(mujoco_rs::wrappers::mj_editing::PositionConfig {
            kp: gain,
            inheritrange: 1.0,
            kv: None,
            dampratio: Some(1.0),
            timeconst: None,
        })
        .map_err(|e| err(e.to_string()))?;
    }
    added.push(format!(
        "a position actuator on each of its {} hinge joints (kp {gain:.1} N·m/rad, critically damped)",
        hinges.len()
    ));
    let model = spec.compile().map_err(|e| err(e.to_string()))?;
    Ok((model, added))
}

fn has_free_joint(model: &MjModel) -> bool {
    model.jnt_type().contains(&MjtJoint::mjJNT_FREE)
}

fn has_plane(model: &MjModel) -> bool {
    model.geom_type().contains(&MjtGeomBase::mjGEOM_PLANE)
}
