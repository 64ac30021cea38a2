//! The RoboCup 3D league's robots (Booster T1, K1): found in the installed `rcsssmj` package and
//! compiled into the league's world.

use super::RobotError;
use mujoco_rs::prelude::*;
use std::path::{Path, PathBuf};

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
pub(super) fn load_league_model(robot: &str, origin: &str) -> Result<MjModel, RobotError> {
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
