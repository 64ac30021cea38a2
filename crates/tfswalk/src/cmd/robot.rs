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

/// `tfswalk robot` subcommands.
#[derive(clap::Subcommand)]
pub enum RobotCmd {
    /// Propose a robot description for an MJCF or URDF humanoid: the gait joints and their signs
    /// from the kinematic tree, the torso, spawn and fall heights, the servo model, a rest pose and
    /// a search space; what it could not decide is marked `# CHECK:`. Runs `robot check` on it.
    Init(InitArgs),
    /// Verify a robot description by kinematics and simulation: joint signs, the ankle rule, the
    /// spawn height, standing in the rest pose and a crouch, the fall rule, the control period.
    Check(CheckArgs),
    /// Replay the real SimSpark's per-cycle logs (data/simspark/: step responses standing and
    /// airborne, walks) on a robot and compare: joint-angle RMS error, the step responses'
    /// overshoot and settling, the walk's torso path and height, falls. Each log is played three
    /// times: `loop` (the robot's velocity loop on the logged targets, with its command delay; the
    /// joints the log leaves undriven at v = 0), `open` (the logged velocities as sent) and `hold`
    /// (as `loop`, the undriven joints held at their start angle by the loop, as a walk plays them).
    Calibrate(CalibrateArgs),
}

/// `tfswalk robot calibrate` flags.
#[derive(Args)]
pub struct CalibrateArgs {
    /// Log files, or folders whose walk_*.csv and step_*.csv files to replay.
    #[arg(default_value = "data/simspark")]
    pub logs: Vec<std::path::PathBuf>,
    /// A velocity-loop robot whose actuators carry SimSpark's effector names.
    #[arg(long, default_value = "nao")]
    pub robot: String,
    /// The loop gain K (1/s) of the `loop` replays (default: each log's own, estimated from its
    /// commands).
    #[arg(long)]
    pub gain: Option<f64>,
    /// Write one chart per log (PNG and SVG) into this folder.
    #[arg(long)]
    pub plots: Option<std::path::PathBuf>,
    /// Print one JSON array of comparisons.
    #[arg(long)]
    pub json: bool,
}

/// `tfswalk robot init` flags.
#[derive(Args)]
pub struct InitArgs {
    /// The model: an MJCF (.xml) or URDF (.urdf) file.
    pub model: std::path::PathBuf,
    /// The description to write.
    #[arg(long, default_value = "robot.toml")]
    pub out: std::path::PathBuf,
    /// Replace an existing file at --out.
    #[arg(long)]
    pub force: bool,
}

/// `tfswalk robot check` flags.
#[derive(Args)]
pub struct CheckArgs {
    /// A robot description .toml (or a bundled robot's name).
    pub robot: String,
    /// Print one JSON array of {check, ok, detail}.
    #[arg(long)]
    pub json: bool,
}

/// Runs `tfswalk robot …`.
pub fn run(c: RobotCmd) -> Result<()> {
    match c {
        RobotCmd::Init(a) => init(a),
        RobotCmd::Check(a) => {
            let robot = load_robot(&a.robot)?;
            report_checks(&robot, a.json)
        }
        RobotCmd::Calibrate(a) => calibrate(a),
    }
}

fn calibrate(a: CalibrateArgs) -> Result<()> {
    use sim::simspark::ReplayMode;
    if let Some(g) = a.gain {
        anyhow::ensure!(
            g.is_finite() && g > 0.0 && g <= 1000.0,
            "--gain = {g}: must be a loop gain in (0, 1000] 1/s"
        );
    }
    let robot = load_robot(&a.robot)?;
    let files = study::calibrate::log_files(&a.logs)?;
    if let Some(dir) = &a.plots {
        std::fs::create_dir_all(dir).with_context(|| format!("{}", dir.display()))?;
    }
    let mut all = Vec::new();
    if !a.json {
        println!(
            "{:<38} {:<14} {:<4} {:>5} {:>10} {:>17} {:>17} {:>8} {:>8}  fell",
            "log",
            "kind",
            "mode",
            "K",
            "RMS (rad)",
            "overshoot % S/us",
            "settle s S/us",
            "path m",
            "z m"
        );
    }
    for f in files {
        let c = study::calibrate::calibrate_log(
            &robot,
            &f,
            &[ReplayMode::Loop, ReplayMode::Open, ReplayMode::Hold],
            a.gain,
        )?;
        if let Some(dir) = &a.plots {
            let stem = f
                .file_stem()
                .map_or("log".into(), |s| s.to_string_lossy().to_string());
            c.chart.write(&dir.join(stem))?;
        }
        for r in &c.comparisons {
            if !a.json {
                let (over, settle) = match r.step {
                    Some([s, o]) => (
                        format!("{:.1} / {:.1}", s.overshoot_pct, o.overshoot_pct),
                        format!("{:.2} / {:.2}", s.settling_s, o.settling_s),
                    ),
                    None => ("-".into(), "-".into()),
                };
                // In free fall the torso's path is gravity's (and SimSpark's 20 ms integration of
                // it), not the robot's.
                let (path, z) = if r.kind == "step airborne" {
                    ("-".to_string(), "-".to_string())
                } else {
                    (format!("{:.3}", r.path_rms), format!("{:.4}", r.height_rms))
                };
                println!(
                    "{:<38} {:<14} {:<4} {:>5.1} {:>10.4} {:>17} {:>17} {:>8} {:>8}  {}",
                    r.log,
                    r.kind,
                    r.mode,
                    r.gain,
                    r.joint_rms,
                    over,
                    settle,
                    path,
                    z,
                    match r.fell_at {
                        Some(t) => format!("at {t:.2} s"),
                        None => "no".into(),
                    }
                );
            }
        }
        all.extend(c.comparisons);
    }
    if a.json {
        println!("{}", serde_json::to_string(&all)?);
    }
    Ok(())
}

fn init(a: InitArgs) -> Result<()> {
    anyhow::ensure!(
        a.model.is_file(),
        "{}: no such model file (an MJCF .xml or a URDF .urdf)",
        a.model.display()
    );
    if a.out.exists() && !a.force {
        anyhow::bail!(
            "{} exists: choose another --out, or --force to replace it",
            a.out.display()
        );
    }
    let relative = study::walks::relative_path(&a.model, &a.out);
    let p = sim::robot::init::propose(&a.model, &relative)
        .with_context(|| format!("robot init {}", a.model.display()))?;
    let text = p.toml();
    study::write_atomic(&a.out, &text)?;
    println!(
        "wrote {} (robot '{}', model {})",
        a.out.display(),
        p.name,
        relative
    );
    for (g, f) in gait::GAIT_JOINTS.iter().zip(&p.joints) {
        match f {
            Some(f) => println!(
                "  {:<20} {:<24} sign {:+}{}{}",
                g.name(),
                f.joint,
                f.sign as i32,
                if f.offset != 0.0 {
                    format!(", offset {:.2}", f.offset)
                } else {
                    String::new()
                },
                if f.check.is_some() { "  (CHECK)" } else { "" }
            ),
            None if p.absent().contains(&g.name()) => {
                println!("  {:<20} absent (CHECK)", g.name())
            }
            None => println!("  {:<20} NOT FOUND (CHECK)", g.name()),
        }
    }
    let checks = text.matches("# CHECK").count();
    println!(
        "  {checks} item(s) marked '# CHECK:' in {}",
        a.out.display()
    );
    if !p.complete() {
        anyhow::bail!(
            "some gait joints were not found: name them in {} ([joints]), then run `tfswalk robot check {}`",
            a.out.display(),
            a.out.display()
        );
    }
    let robot = load_robot(&a.out.display().to_string())?;
    println!("robot check {}:", a.out.display());
    report_checks(&robot, false)
}

/// Prints `robot check`'s lines; fails when any check fails.
fn report_checks(robot: &Robot, json: bool) -> Result<()> {
    let lines = sim::robot::check::check(robot);
    if json {
        println!("{}", serde_json::to_string(&lines)?);
    } else {
        for l in &lines {
            println!(
                "  {} {:<26} {}",
                if l.ok { "ok  " } else { "FAIL" },
                l.check,
                l.detail
            );
        }
    }
    let failed: Vec<&str> = lines
        .iter()
        .filter(|l| !l.ok)
        .map(|l| l.check.as_str())
        .collect();
    if !failed.is_empty() {
        anyhow::bail!(
            "{} of {} checks failed: {}",
            failed.len(),
            lines.len(),
            failed.join(", ")
        );
    }
    Ok(())
}
