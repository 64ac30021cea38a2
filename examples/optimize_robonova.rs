//! Optimize a Robonova-I walk from Rust: the paper's AM walk with its PSO, written to a run
//! directory exactly as `tfswalk optimize` writes it. `cargo run --release --example
//! optimize_robonova -- [EVALS] [DIR]` (defaults: 1500 evaluations, runs/example-robonova).
use std::sync::atomic::AtomicBool;
use study::{OptimizeConfig, optimize};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let evals = args.next().map_or(Ok(1500), |a| a.parse())?;
    let out = args
        .next()
        .unwrap_or_else(|| "runs/example-robonova".into());
    let config = OptimizeConfig {
        robot: "robonova".into(),
        walk: gait::WalkTemplate::paper(gait::Model::Am),
        evals,
        out: Some(out.into()),
        report_trials: 0,
        ..OptimizeConfig::default() // the paper's PSO (Table 2), 3 runs per evaluation, seed 1
    };
    let stop = AtomicBool::new(false); // set it from a Ctrl-C handler to stop cleanly
    let o = optimize(&config, false, &stop, &mut [])?;
    println!(
        "best fitness {:.3} after {} evaluations",
        o.best_fitness, o.evaluations
    );
    println!("best walk: {}", o.best_gait_file.display());
    Ok(())
}
