//! Shared by the tests that play a shipped commanded walk in process.
use gait::omni::{OmniFile, OmniWalk};
use sim::course::{CourseResult, GoTo, Step, run_course};
use sim::mujoco_rs::prelude::MjData;
use sim::plant::MujocoPlant;
use sim::{ExperimentConfig, NoiseConfig, Robot};

/// The bundled robot `name` and its shipped commanded walk (robots/<name>/omni.json).
pub fn shipped_omni(name: &str) -> (Robot, OmniWalk) {
    let r = Robot::load(name).unwrap();
    let path = format!(
        "{}/../../robots/{name}/omni.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let file = OmniFile::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
    (r, file.omni_walk())
}

/// Plays the course `steps` with `walk` on `r` in process, noise off, trial 0 of seed 1, with
/// the default go-to controller.
pub fn play(r: &Robot, walk: &OmniWalk, steps: &[Step]) -> CourseResult {
    let cfg = ExperimentConfig {
        noise: NoiseConfig::none(),
        ..ExperimentConfig::default()
    };
    let mut data = MjData::new(&r.model);
    let mut plant = MujocoPlant::new(r, &mut data, &cfg, None);
    let mut rng = sim::noise::stream(1, 0, 0);
    let Ok(res) = run_course(
        &mut plant,
        r,
        walk,
        steps,
        &cfg,
        &GoTo::default(),
        &mut rng,
        None,
    );
    res
}
