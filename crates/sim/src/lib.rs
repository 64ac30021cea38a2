//! MuJoCo simulation for tfswalk.
//!
//! * [`robot`] — robot description files (TOML + MJCF/URDF), validation against the compiled model,
//!   the bundled robots.
//! * [`servo`] — actuation models: hobby position servos (speed limit, deadband) and SimSpark's
//!   velocity loop.
//! * [`noise`] — seeded per-candidate, per-run noise streams and domain randomization.
//! * [`experiment`] — the paper's protocol settings, a run's outcome and its fitness (eq. 9).
//! * [`episode`] — the one walk task (settle, ramp, heading hold, fall rule, eq. 9) over a [`episode::Plant`].
//! * [`plant`] — the in-process MuJoCo plant (servo model, latency, backlash, pushes).
//! * [`randomization`] — a run's domain-randomization draw.
//! * [`course`] — courses for a commanded walk: scripted commands, waypoints, random commands.
//! * [`goto`] — the go-to-target controller that walks to a waypoint, steering on the heading
//!   averaged over a gait period.
//! * [`film`] — a trial filmed for a replay: the visible geometry and the bodies' poses.
//! * [`video`] — a filmed trial drawn again by MuJoCo's offscreen renderer, frame by frame.
//! * [`batch`] — parallel batch evaluation over all cores, bit-identical for any thread count.
//! * [`stand`] — holding the initial posture (the `stand` command).
//! * [`validate`] — the valid range of every protocol field.
//!
//! ```
//! use std::sync::Arc;
//! // Three noisy 20 s trials of the learned Robonova-I walk, on every core.
//! let robot = Arc::new(sim::Robot::load("robonova").unwrap());
//! let walk = gait::preset("learned:robonova-open").unwrap().gait();
//! let ev = sim::Evaluator::new(robot, sim::ExperimentConfig::default(), 0);
//! let trials = ev.trials(&walk, 3, 1, 0);
//! assert!(trials.iter().all(|(r, _)| !r.fell && r.x > 5.0));
//! ```

pub mod batch;
pub mod bench;
pub mod course;
pub mod episode;
pub mod experiment;
pub mod film;
pub mod goto;
pub mod noise;
pub mod plant;
pub mod randomization;
pub mod robot;
pub mod servo;
pub mod simspark;
pub mod stand;
pub mod tracking;
pub mod validate;
pub mod video;

pub use batch::Evaluator;
pub use experiment::{DrDraw, Evaluation, ExperimentConfig, RunResult, Trajectory};
pub use film::{Film, Scene};
/// The MuJoCo bindings this crate is built on, for dependents that hold simulation state.
pub use mujoco_rs;
pub use noise::{DomainRandomization, NoiseConfig};
pub use robot::{BUNDLED, PsoSettings, Robot, RobotError};

/// Sends MuJoCo's own messages (warnings such as a diverging simulation's) to `tracing` (errors
/// and warnings at their level, information at debug), target `mujoco`, instead of MuJoCo's
/// default of printing them and appending them to a `MUJOCO_LOG.TXT` in whatever folder the
/// program runs in. The CLI calls it first thing.
///
/// # Safety
/// MuJoCo's handler is a process global: call this before any other thread uses MuJoCo.
pub unsafe fn route_mujoco_log() {
    fn to_tracing(m: &mujoco_rs::wrappers::mj_logging::MjLogMessage) {
        use mujoco_rs::wrappers::mj_logging::MjtLogLevel;
        let text = match m.body() {
            Some(body) => format!("{}: {body}", m.subject()),
            None => m.subject().to_string(),
        };
        match m.level() {
            MjtLogLevel::mjLOG_ERROR => tracing::error!(target: "mujoco", "{text}"),
            MjtLogLevel::mjLOG_WARNING => tracing::warn!(target: "mujoco", "{text}"),
            // Information (compile timings and the like): only when asked for.
            _ => tracing::debug!(target: "mujoco", "{text}"),
        }
    }
    // SAFETY: the caller guarantees no other thread uses MuJoCo yet.
    unsafe { mujoco_rs::logging::set_log_handler(to_tracing) };
}

/// The 1-based line of `text` that the TOML parse error `e` points at, if it points anywhere:
/// how every TOML file the project reads (robot descriptions aside) names the line of an error.
pub fn toml_error_line(text: &str, e: &toml::de::Error) -> Option<usize> {
    e.span()
        .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1)
}
