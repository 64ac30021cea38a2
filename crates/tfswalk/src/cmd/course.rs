//! `tfswalk course` (a course played by a commanded walk) and `tfswalk omni learn` (a commanded
//! walk made from a straight one).

use super::protocol::ProtocolArgs;
use anyhow::Result;
use clap::{Args, Subcommand};
use serde_json::json;
use sim::course::Step;
use std::path::PathBuf;
use study::course::{CourseConfig, course, course_chart};

/// `tfswalk course` flags.
#[derive(Args, Clone)]
pub struct CourseArgs {
    /// Robot: a bundled name or a robot description .toml.
    #[arg(long, default_value = "robonova")]
    pub robot: String,
    /// The commanded walk: a preset (omni:<robot>) or an omni walk file (tfswalk omni learn).
    #[arg(long)]
    pub walk: String,
    /// The course file (TOML: [[step]]s of commands with seconds, or goto waypoints; or
    /// [random]); see courses/.
    #[arg(long)]
    pub course: PathBuf,
    /// Trials (each with its own noise: trial r of seed s from stream (s, 0, r)).
    #[arg(long, default_value_t = 1)]
    pub trials: usize,
    /// Seed of the trials' noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Write the X-Y chart of the paths over the planned one here (PATH.png and PATH.svg).
    #[arg(long, value_name = "PATH")]
    pub plot: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub protocol: ProtocolArgs,
}

fn describe(s: &Step) -> String {
    match s {
        Step::Drive {
            command: c,
            seconds,
        } => format!(
            "vx {:+.2} vy {:+.2} wz {:+.2} for {seconds:.1} s",
            c.vx, c.vy, c.wz
        ),
        Step::Goto { x, y, heading, .. } => format!("go to ({x:.2}, {y:.2}) heading {heading:+.2}"),
    }
}

/// Runs `tfswalk course`.
pub fn run(a: CourseArgs) -> Result<()> {
    let config = CourseConfig {
        robot: a.robot.clone(),
        walk: a.walk.clone(),
        course: a.course.clone(),
        trials: a.trials,
        seed: a.seed,
        threads: a.threads,
        protocol: a.protocol.spec(),
    };
    let r = course(&config)?;
    print_course(&a.walk, &a.course, &r, a.json, a.plot.as_deref(), "")
}

/// Prints a course's trials (a summary line and one per step, or one JSON object) and writes its
/// X–Y chart to `plot` if given; `place` names where it was played (" in rcssservermj").
pub fn print_course(
    walk: &str,
    course: &std::path::Path,
    r: &study::course::CourseRun,
    json: bool,
    plot: Option<&std::path::Path>,
    place: &str,
) -> Result<()> {
    let mut files = Vec::new();
    if let Some(base) = plot {
        let title = format!("{walk} on {}{place}: {}", r.robot, course.display());
        files.extend(course_chart(&title, r).write(base)?);
    }
    let s = &r.summary;
    if json {
        println!(
            "{}",
            json!({
                "robot": r.robot, "walk": walk, "course": course, "summary": s,
                "trials": r.results.iter().map(|(t, _)| json!({
                    "completed": t.completed, "time": t.time, "fell": t.fell,
                    "unstable": t.unstable, "path_rms": t.path_rms, "heading_rms": t.heading_rms,
                    "steps": t.steps,
                })).collect::<Vec<_>>(),
                "plots": files,
            })
        );
        return Ok(());
    }
    println!(
        "{walk} on {}{place}, {}: {} trials, {} completed, {} fell; time {}; path RMS {:.3} m, \
         heading RMS {:.3} rad",
        r.robot,
        course.display(),
        s.trials,
        s.completed,
        s.falls,
        s.time_mean.map_or("-".to_string(), |t| format!("{t:.1} s")),
        s.path_rms_mean,
        s.heading_rms_mean
    );
    for (i, st) in s.steps.iter().enumerate() {
        let extra = match (st.achieved, st.tracking_error) {
            (Some(v), Some(e)) => format!(
                "  achieved {:+.2} {:+.2} {:+.2}  |error| {:.2} {:.2} {:.2}",
                v[0], v[1], v[2], e[0], e[1], e[2]
            ),
            _ => String::new(),
        };
        println!(
            "  step {:2}: {:40} done {}/{}{extra}",
            i + 1,
            describe(&st.step),
            st.done,
            s.trials
        );
    }
    for f in files {
        println!("wrote {}", f.display());
    }
    Ok(())
}

/// `tfswalk omni` subcommands.
#[derive(Subcommand)]
pub enum OmniCmd {
    /// Make a commanded walk from a straight one by measurement: the backward stride, the
    /// sidestep's hip roll and the turning stride tried at candidate values (several noisy
    /// trials each), the largest that stays up kept, the speeds measured becoming its range.
    Learn(LearnArgs),
}

/// `tfswalk omni learn` flags.
#[derive(Args, Clone)]
pub struct LearnArgs {
    /// Robot: a bundled name or a robot description .toml.
    #[arg(long, default_value = "robonova")]
    pub robot: String,
    /// The straight walk (a preset or gait file); default learned:<robot>.
    #[arg(long)]
    pub walk: Option<String>,
    /// A learned walk that steps left (a preset or gait file, e.g. from `tfswalk optimize
    /// --command 0,0.3,0 --tune-sidestep`): sideways commands blend to it (its mirror image to
    /// the right) instead of the sidestep's hip roll; its speed, the slower way's, is measured as
    /// the sideways range and it ships inside the omni file (docs/omni.md)
    #[arg(long, value_name = "WALK")]
    pub sideways: Option<String>,
    /// A learned walk that walks backwards (a preset or gait file, e.g. from `tfswalk optimize
    /// --command -0.45,0,0`): backward commands blend to it instead of the backward stride; its
    /// speed, blended in over four seconds, is measured as the backward range and it ships
    /// inside the omni file (docs/omni.md)
    #[arg(long, value_name = "WALK")]
    pub backward: Option<String>,
    /// A learned walk that walks forward faster than the straight walk (a preset or gait file,
    /// e.g. from `tfswalk optimize --init` the straight walk): forward commands above the
    /// straight walk's speed blend to it, measured whole and half blended in; its speed is the
    /// forward range and it ships inside the omni file (docs/omni.md)
    #[arg(long, value_name = "WALK")]
    pub fast: Option<String>,
    /// Heading hold while the walk is not told to turn: rad/s of turning against each rad of
    /// (filtered) heading error, at most a quarter of the turning range (0 to 20; default none).
    /// Measured with and written into the omni walk ("heading_gain"; docs/omni.md)
    #[arg(long, value_name = "K")]
    pub heading_gain: Option<f64>,
    /// The sideways command's acceleration limit, a share of its range per second (0 to 10):
    /// the learned sideways walk's (default 0.25: the full sideways command in four seconds)
    /// or, without --sideways, the sidestep term's, whose hip roll candidates are then measured
    /// blended in at it (default: measured switched on at once, the whole range in a second)
    #[arg(long, value_name = "SHARE")]
    pub sideways_accel: Option<f64>,
    /// The learned backward walk's acceleration limit, a share of its range per second (0 to
    /// 10; default 0.125: the full backward command in eight seconds)
    #[arg(long, value_name = "SHARE")]
    pub backward_accel: Option<f64>,
    /// Turning's acceleration limit, a share of the turning range per second (0 to 10; default
    /// 1: the full turning command in a second)
    #[arg(long, value_name = "SHARE")]
    pub turn_accel: Option<f64>,
    /// The share of the sidestep term's hip roll its ankle roll takes back (0 to 2; default 1:
    /// the sole stays parallel to the torso; less tilts it with the leg): its candidates are
    /// measured so, and it is written into the omni walk ("lateral_ankle"; docs/omni.md). Not
    /// with --sideways, whose learned walk replaces the sidestep term
    #[arg(long, value_name = "SHARE")]
    pub sidestep_ankle: Option<f64>,
    /// The largest sum of a played command's shares of its ranges, |vx|/(forward or backward
    /// range) + |vy|/lateral + |wz|/turn (0 to 3; default none): a command beyond it is played
    /// scaled down to it. Written into the omni walk ("combined"; docs/omni.md)
    #[arg(long, value_name = "SUM")]
    pub combined: Option<f64>,
    /// Trials per candidate.
    #[arg(long, default_value_t = 5)]
    pub trials: usize,
    /// Seconds each candidate's command is held.
    #[arg(long, default_value_t = 8.0)]
    pub seconds: f64,
    /// Seed of the trials' noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Where to write the omni walk file (JSON). Each candidate measured is also appended to a
    /// progress journal beside it (omni.json: omni.progress.jsonl)
    #[arg(long, default_value = "omni.json")]
    pub out: PathBuf,
    /// Continue an interrupted run of the same configuration from its progress journal: the
    /// candidates it measured are read back, the rest measured (the file written is the same
    /// as an uninterrupted run's)
    #[arg(long)]
    pub resume: bool,
    #[command(flatten)]
    pub protocol: ProtocolArgs,
}

/// Runs `tfswalk omni`.
pub fn run_omni(c: OmniCmd) -> Result<()> {
    let OmniCmd::Learn(a) = c;
    let config = study::omni::LearnConfig {
        robot: a.robot.clone(),
        walk: a.walk.clone(),
        sideways: a.sideways.clone(),
        backward: a.backward.clone(),
        fast: a.fast.clone(),
        heading_gain: a.heading_gain,
        sideways_accel: a.sideways_accel,
        backward_accel: a.backward_accel,
        turn_accel: a.turn_accel,
        sidestep_ankle: a.sidestep_ankle,
        combined: a.combined,
        trials: a.trials,
        seconds: a.seconds,
        seed: a.seed,
        threads: a.threads,
        protocol: a.protocol.spec(),
    };
    config.check()?;
    let journal_path = study::omni::Journal::path_for(&a.out);
    let (mut journal, earlier) = if a.resume {
        let (journal, earlier) = study::omni::Journal::resume(&journal_path, &config)?;
        eprintln!(
            "resuming from {}: {} candidates measured before",
            journal_path.display(),
            earlier.len()
        );
        (journal, earlier)
    } else {
        (
            study::omni::Journal::start(&journal_path, &config)?,
            Vec::new(),
        )
    };
    let mut failed = None;
    let (file, _) = study::omni::learn(&config, &earlier, |t, replayed| {
        eprintln!(
            "{:8} {:5.2}: achieved vx {:+.3} vy {:+.3} wz {:+.3}, falls {}/{}{}",
            t.term,
            t.value,
            t.achieved[0],
            t.achieved[1],
            t.achieved[2],
            t.falls,
            a.trials,
            if replayed { " (from the journal)" } else { "" }
        );
        if !replayed
            && failed.is_none()
            && let Err(e) = journal.record(t)
        {
            failed = Some(e);
        }
    })?;

    let text = serde_json::to_string_pretty(&file.to_json())? + "\n";
    study::write_atomic(&a.out, &text)?;
    if let Some(e) = failed {
        eprintln!(
            "warning: the progress journal could not be written ({e}): --resume would measure again"
        );
    }
    let r = file.omni.range;
    let forward = match file.omni.straight_speed {
        Some(v) => format!(
            "{:.3} m/s (the fast walk; the straight walk {v:.3})",
            r.forward
        ),
        None => format!("{:.3} m/s", r.forward),
    };
    println!(
        "wrote {}: forward {forward}, backward {:.3} m/s, sideways {:.3} m/s, turning {:.3} rad/s",
        a.out.display(),
        r.backward,
        r.lateral,
        r.turn
    );
    for (term, v) in [
        ("backward", r.backward),
        ("sideways", r.lateral),
        ("turning", r.turn),
    ] {
        if v == 0.0 {
            eprintln!(
                "note: every {term} candidate fell: the walk has no {term} command (range 0; \
                 such commands are refused)"
            );
        }
    }
    Ok(())
}
