//! `tfswalk`: the command line. Each subcommand lives in its own module under `cmd/`.

mod cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Model-free humanoid walking: truncated-Fourier-series (TFS) gaits tuned by black-box optimizers
/// in MuJoCo (Maximo, Colombini & Ribeiro, 2017).
#[derive(Parser)]
#[command(name = "tfswalk", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Inspect and sample walking models (gait files or presets such as paper:robonova-cm-pso).
    #[command(subcommand)]
    Gait(cmd::gait::GaitCmd),
    /// Run an optimizer on a standard test function (sphere, rosenbrock, rastrigin, ellipsoid).
    #[command(subcommand)]
    Optim(cmd::optim::OptimCmd),
    /// List the bundled robots (name, DOF, mass, standing height, source).
    Robots,
    /// Bring your own robot: propose a description for an MJCF/URDF model (init) and verify one
    /// (check).
    #[command(subcommand)]
    Robot(cmd::robot::RobotCmd),
    /// Simulate a robot holding a walk's initial posture; report whether and when it fell.
    Stand(cmd::robot::StandArgs),
    /// Evaluate a walk over N independent noisy 20 s trials (the paper's Table 11 protocol).
    Evaluate(cmd::evaluate::EvaluateArgs),
    /// Optimize a walk (the main job): PSO, GA or CMA-ES over the robot's search space, with
    /// checkpoints every generation and --resume.
    Optimize(Box<cmd::optimize::OptimizeArgs>),
    /// Measure simulation throughput: bare mj_step against the full evaluator, and evaluations
    /// per second with 1 and all threads.
    Bench(cmd::bench::BenchArgs),
    /// Watch a walk: film one trial (the one `evaluate --seed S` scores) and write one
    /// self-contained HTML page that plays it in 3D in any browser, offline; several walks side by
    /// side with --gait.
    Replay(cmd::replay::ReplayArgs),
    /// Plot and tabulate an optimization run: convergence, joint and X-Y trajectories (PNG and
    /// SVG), report.md with Tables 5, 6 and 11.
    Report(cmd::report::ReportArgs),
    /// Export a walk: joint tables (CSV, JSON) or a RoboBASIC program for the real Robonova-I,
    /// with the paper's transfer adjustments (--scale 0.6, --period).
    Export(cmd::export::ExportArgs),
    /// Reproduce the paper's study on our models (six Robonova-I and two Nao optimizations, 50-trial
    /// evaluations, reproduction.md with our numbers beside the paper's); --quick for a small one.
    Reproduce(cmd::reproduce::ReproduceArgs),
    /// Play a course with a commanded (omnidirectional) walk: commands with durations, waypoints
    /// or random commands; completion, path and heading error, tracking per step, falls.
    Course(cmd::course::CourseArgs),
    /// Commanded (omnidirectional) walks: learn one from a straight walk.
    #[command(subcommand)]
    Omni(cmd::course::OmniCmd),
    /// Push recovery: the largest push (N·s) a walk survives in every trial, from the front, the
    /// back and each side, at the left leg's mid-stance.
    Push(cmd::push::PushArgs),
    /// Play and measure walks inside the RoboCup 3D league's server (rcssservermj; T1 and K1).
    #[command(subcommand)]
    Rcss(cmd::rcss::RcssCmd),
}

/// A reader that closes the pipe early (`tfswalk gait show X | head`) makes `println!` panic with
/// "Broken pipe"; exit quietly instead, with the shell's status for a SIGPIPE death (128 + 13), as
/// the Unix tools do. Every other panic keeps the default report.
fn quiet_on_closed_stdout() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let msg = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.contains("failed printing to stdout") && msg.contains("Broken pipe") {
            std::process::exit(141);
        }
        default(info)
    }));
}

fn main() -> ExitCode {
    quiet_on_closed_stdout();
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn")),
        )
        .with_writer(std::io::stderr)
        .init();
    // SAFETY: no thread has been started yet.
    unsafe { sim::route_mujoco_log() };
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Gait(c) => cmd::gait::run(c),
        Command::Optim(c) => cmd::optim::run(c),
        Command::Robots => cmd::robot::list(),
        Command::Robot(c) => cmd::robot::run(c),
        Command::Stand(a) => cmd::robot::stand(a),
        Command::Evaluate(a) => cmd::evaluate::run(a),
        Command::Optimize(a) => cmd::optimize::run(*a),
        Command::Bench(a) => cmd::bench::run(a),
        Command::Course(a) => cmd::course::run(a),
        Command::Omni(c) => cmd::course::run_omni(c),
        Command::Push(a) => cmd::push::run(a),
        Command::Rcss(c) => cmd::rcss::run(c),
        Command::Replay(a) => cmd::replay::run(a),
        Command::Report(a) => cmd::report::run(a),
        Command::Export(a) => cmd::export::run(a),
        Command::Reproduce(a) => cmd::reproduce::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
