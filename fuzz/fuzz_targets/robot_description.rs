//! Robot descriptions: any text is either a robot (validated against the Robonova-I's compiled
//! model) or an error naming the field; never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;
use sim::mujoco_rs::prelude::MjModel;
use std::sync::OnceLock;

fn model() -> &'static MjModel {
    static MODEL: OnceLock<MjModel> = OnceLock::new();
    MODEL.get_or_init(|| sim::Robot::load("robonova").expect("robonova").model)
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(robot) = sim::Robot::from_description(text, model().clone(), "fuzz.toml") {
        assert!(robot.spec.control_period.is_finite() && robot.spec.control_period > 0.0);
        assert!(robot.spec.spawn_height.is_finite());
        assert!(robot.control_steps >= 1);
    }
});
