//! `tfswalk robots` and `tfswalk stand`.

use super::util::load_gait;
use anyhow::{Context, Result};
use clap::Args;
use sim::{BUNDLED, Robot};

/// The gait a robot uses when none is given: its description's `default_gait`, else the paper's
/// CM walk for its search space.
pub fn default_gait(robot: &Robot) -> &str {
    if let Some(g) = &robot.spec.default_gait {
        return g;
    }
    match robot.space.name.as_str() {
        "table9" => "paper:nao-cm-pso",
        _ => "paper:robonova-cm-pso",
    }
}

pub use study::walks::load_robot;

/// Lists the bundled robots.
pub fn list() -> Result<()> {
    println!(
        "{:<10} {:>4} {:>9} {:>10}  source",
        "name", "DOF", "mass(kg)", "height(m)"
    );
    let mut missing = None;
    for b in BUNDLED {
        match Robot::load(b.name) {
            Ok(r) => println!(
                "{:<10} {:>4} {:>9.3} {:>10.3}  {}",
                b.name,
                r.dof(),
                r.mass(),
                r.standing_height(),
                r.spec.source
            ),
            // The league's robots need the rcsssmj package; list them anyway, saying why not.
            Err(e) if b.mjcf.is_none() => {
                println!(
                    "{:<10} {:>4} {:>9} {:>10}  not installed",
                    b.name, "-", "-", "-"
                );
                missing = Some(e);
            }
            Err(e) => return Err(e).with_context(|| format!("bundled robot '{}'", b.name)),
        }
    }
    if let Some(e) = missing {
        println!("({e})");
    }
    println!("(a robot description .toml path works wherever a name does)");
    Ok(())
}

/// `tfswalk stand` flags.
#[derive(Args)]
pub struct StandArgs {
    /// A bundled robot (robonova, nao, t1, k1) or a robot description .toml.
    #[arg(long, default_value = "robonova")]
    robot: String,
    /// Seconds to simulate (the 1.5 s settling included).
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    /// The walk whose initial posture to hold (default: the robot's paper CM preset).
    #[arg(long)]
    gait: Option<String>,
    /// Turn the evaluation noise on (pose jitter, actuator noise, pushes).
    #[arg(long)]
    noise: bool,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// Runs `tfswalk stand`.
pub fn stand(a: StandArgs) -> Result<()> {
    study::limits::seconds("--seconds", a.seconds, false)?;
    let robot = load_robot(&a.robot)?;
    let gait = load_gait(a.gait.as_deref().unwrap_or(default_gait(&robot)))?.gait();
    let r = sim::stand::stand(&robot, &gait, a.seconds, a.noise, a.seed);
    if a.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        match r.fall_time {
            Some(t) => println!("{}: FELL after {t:.2} s", r.robot),
            None => println!("{}: stood for {:.1} s without falling", r.robot, r.seconds),
        }
        println!(
            "torso height: start {:.3} m, end {:.3} m, lowest {:.3} m; drift {:.3} m{}",
            r.initial_height,
            r.final_height,
            r.min_height,
            r.drift,
            if r.noise { " (noise on)" } else { "" }
        );
    }
    Ok(())
}
