//! `tfswalk bench`: simulated seconds per CPU second of a bare `mj_step` loop and of the full
//! evaluator, their ratio, and evaluations per second with 1 and with all threads.

use super::robot::load_robot;
use anyhow::Result;
use clap::Args;
use serde_json::json;
use std::sync::Arc;

/// `tfswalk bench` flags.
#[derive(Args)]
pub struct BenchArgs {
    /// A bundled robot (robonova, nao, t1, k1) or a robot description .toml.
    #[arg(long, default_value = "robonova")]
    robot: String,
    /// Batch size for the evaluations-per-second figures.
    #[arg(long, default_value_t = 8)]
    batch: usize,
    /// Timing repetitions (the fastest of each loop is kept).
    #[arg(long, default_value_t = 5)]
    repeats: usize,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// Runs `tfswalk bench`. The walk measured is the robot's default gait with zero amplitudes
/// (holding its initial posture), so that no run ends early and every run costs the full 21.5 s;
/// the bare loop replays the very controls the evaluator applied (see `sim::bench::throughput`).
pub fn run(a: BenchArgs) -> Result<()> {
    anyhow::ensure!(a.batch > 0, "--batch must be at least 1");
    let robot = Arc::new(load_robot(&a.robot)?);
    let mut g = super::util::load_gait(super::robot::default_gait(&robot))?.gait();
    g.params = g.params.scale_amplitudes(0.0);
    let t = sim::bench::throughput(robot.clone(), &g, 3, a.repeats);
    let (bare, evaluator) = (t.bare, t.evaluator);
    let one = sim::bench::evals_per_second(robot.clone(), &g, a.batch, 1);
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let all = sim::bench::evals_per_second(robot.clone(), &g, a.batch, threads);
    let v = json!({
        "robot": robot.name(),
        "bare_sim_s_per_cpu_s": bare,
        "evaluator_sim_s_per_cpu_s": evaluator,
        "overhead_ratio": evaluator / bare,
        "evals_per_s_1_thread": one,
        "evals_per_s_all_threads": all,
        "threads": threads,
    });
    if a.json {
        println!("{v}");
    } else {
        println!("robot {}", robot.name());
        println!("  bare mj_step loop   {bare:8.1} simulated s per CPU s");
        println!(
            "  full evaluator      {evaluator:8.1} simulated s per CPU s (ratio {:.3})",
            evaluator / bare
        );
        println!(
            "  evaluations/s       {one:8.2} (1 thread)  {all:.2} ({threads} threads, speed-up {:.2}x)",
            all / one
        );
        let paper_s =
            1500.0 * 3.0 * 21.5 / (evaluator * threads as f64 * (all / one) / threads as f64);
        println!(
            "  paper protocol (1500 evals x 3 runs x 21.5 s) at this rate: about {:.0} s wall",
            paper_s
        );
    }
    Ok(())
}
