//! `tfswalk push`: the largest push a walk survives from the front, the back and each side.

use super::protocol::ProtocolArgs;
use anyhow::Result;
use clap::Args;
use study::push::{PushConfig, push};

/// `tfswalk push` flags.
#[derive(Args)]
pub struct PushArgs {
    /// A bundled robot (robonova, nao, t1, k1) or a robot description .toml.
    #[arg(long, default_value = "robonova")]
    robot: String,
    /// A gait file or preset (e.g. learned:robonova-open; a gait file with "balance" plays its
    /// feedback).
    #[arg(long)]
    gait: String,
    /// Trials per impulse; the figure is the largest impulse all of them survive.
    #[arg(long, default_value_t = 10)]
    trials: usize,
    /// Seed of the trials' noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// How long each push lasts (s): a constant force of impulse / duration.
    #[arg(long, default_value_t = 0.1)]
    duration: f64,
    /// Seconds walked after the push (a fall within them counts).
    #[arg(long, default_value_t = 3.0)]
    after: f64,
    /// Bisection steps after the doubling that brackets the largest impulse.
    #[arg(long, default_value_t = 6)]
    steps: usize,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Keep the protocol's random pushes on as well (default: off, so only the measured push
    /// acts).
    #[arg(long)]
    random_pushes: bool,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    protocol: ProtocolArgs,
}

/// Runs `tfswalk push`.
pub fn run(a: PushArgs) -> Result<()> {
    let mut protocol = a.protocol.spec();
    protocol.no_push = !a.random_pushes;
    let config = PushConfig {
        robot: a.robot.clone(),
        gait: a.gait.clone(),
        trials: a.trials,
        seed: a.seed,
        threads: a.threads,
        duration: a.duration,
        after: a.after,
        steps: a.steps,
        protocol,
    };
    let r = push(&config, |from, impulse, falls| {
        eprintln!(
            "from the {from:5} {impulse:8.3} N·s: falls {falls}/{}",
            a.trials
        )
    })?;
    if a.json {
        println!("{}", serde_json::to_string(&r)?);
        return Ok(());
    }
    println!(
        "{} on {}: the largest push survived in {} of {} trials ({} s, at the left leg's \
         mid-stance {:.2} s into the walk)",
        a.gait, r.robot, a.trials, a.trials, a.duration, r.at
    );
    for p in &r.results {
        println!(
            "  from the {:5}  {:7.3} N·s  ({:.3} m/s of the whole robot; {:.3} N·s threw one)",
            p.from, p.impulse, p.delta_v, p.failed_at
        );
    }
    Ok(())
}
