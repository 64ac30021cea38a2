//! Courses played by a commanded walk in process (`tfswalk course`): the config, the trials,
//! their summary and the X–Y chart of the paths over the planned one; and the omni walks' names
//! (`omni:<robot>` presets and omni walk files).

use crate::protocol::ProtocolSpec;
use crate::walks::load_robot;
use anyhow::{Context, Result, bail};
use gait::omni::OmniFile;
use report::plot::{Chart, Series, SeriesStyle};
use serde::{Deserialize, Serialize};
use sim::course::{Course, CourseResult, GoTo, Step};
use sim::{Evaluator, Trajectory};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The omni walks that ship, by preset name (made by `tfswalk omni learn`; the command is in
/// each file's provenance).
pub const OMNI: &[(&str, &str)] = &[
    ("omni:nao", include_str!("../../../robots/nao/omni.json")),
    ("omni:t1", include_str!("../../../robots/t1/omni.json")),
    ("omni:k1", include_str!("../../../robots/k1/omni.json")),
];

/// Resolves an omni walk: a preset (`omni:<robot>`) or an omni walk file (JSON).
pub fn load_omni(arg: &str) -> Result<OmniFile> {
    if let Some((_, text)) = OMNI.iter().find(|(n, _)| *n == arg) {
        return OmniFile::from_json(text).map_err(|e| anyhow::anyhow!("preset {arg}: {e}"));
    }
    let path = Path::new(arg);
    if !path.exists() {
        let names: Vec<&str> = OMNI.iter().map(|(n, _)| *n).collect();
        bail!(
            "walk '{arg}' is neither an omni walk file nor a preset (presets: {}; `tfswalk omni \
             learn` makes one)",
            if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            }
        );
    }
    let text = std::fs::read_to_string(path).with_context(|| format!("omni walk file {arg}"))?;
    OmniFile::from_json(&text).map_err(|e| anyhow::anyhow!("{arg}: {e}"))
}

/// What `tfswalk course` plays.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CourseConfig {
    /// A bundled robot or a robot description .toml.
    pub robot: String,
    /// The omni walk (preset or file).
    pub walk: String,
    /// The course file.
    pub course: PathBuf,
    /// Trials.
    pub trials: usize,
    /// Seed of the trials' noise (trial r: stream (seed, 0, r)).
    pub seed: u64,
    /// Worker threads (0 = one per core).
    pub threads: usize,
    /// The protocol (noise, pushes; its walk duration is not used: the course sets it).
    pub protocol: ProtocolSpec,
}

impl Default for CourseConfig {
    fn default() -> Self {
        CourseConfig {
            robot: "robonova".into(),
            walk: "omni:robonova".into(),
            course: PathBuf::from("courses/square.toml"),
            trials: 1,
            seed: 1,
            threads: 0,
            protocol: ProtocolSpec::default(),
        }
    }
}

/// One step's figures over the trials that got to it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepSummary {
    /// The step.
    pub step: Step,
    /// Trials that got to its end (or reached its waypoint).
    pub done: usize,
    /// A command step: mean achieved (vx, vy, wz) over its second half.
    pub achieved: Option<[f64; 3]>,
    /// A command step: mean |achieved − commanded| per component.
    pub tracking_error: Option<[f64; 3]>,
}

/// The summary of a course's trials.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CourseSummary {
    /// Trials.
    pub trials: usize,
    /// Trials that completed the course.
    pub completed: usize,
    /// Trials that fell (settling included).
    pub falls: usize,
    /// Mean completion time of the completed trials (s).
    pub time_mean: Option<f64>,
    /// Mean path RMS error (m).
    pub path_rms_mean: f64,
    /// Mean heading RMS error (rad).
    pub heading_rms_mean: f64,
    /// Per step.
    pub steps: Vec<StepSummary>,
}

/// The trials of a course.
pub struct CourseRun {
    /// The robot's name.
    pub robot: String,
    /// The steps played (a random course's draws).
    pub steps: Vec<Step>,
    /// Each trial's result and trajectory.
    pub results: Vec<(CourseResult, Trajectory)>,
    /// Their summary.
    pub summary: CourseSummary,
}

fn mean(v: impl Iterator<Item = f64>) -> Option<f64> {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    (n > 0).then(|| s / n as f64)
}

/// Summarizes course results.
pub fn summarize(steps: &[Step], results: &[CourseResult]) -> CourseSummary {
    let per_step = steps
        .iter()
        .enumerate()
        .map(|(i, step)| {
            let got: Vec<_> = results
                .iter()
                .filter_map(|r| r.steps.get(i))
                .filter(|s| {
                    s.reached != Some(false) && (s.achieved.is_some() || s.reached.is_some())
                })
                .collect();
            let avg3 = |f: &dyn Fn(&sim::course::StepResult) -> Option<[f64; 3]>| {
                let v: Vec<[f64; 3]> = got.iter().filter_map(|s| f(s)).collect();
                (!v.is_empty()).then(|| {
                    [0, 1, 2].map(|k| v.iter().map(|a| a[k]).sum::<f64>() / v.len() as f64)
                })
            };
            let achieved = avg3(&|s| s.achieved);
            let tracking = avg3(&|s| s.tracking_error().map(|e| e.map(f64::abs)));
            StepSummary {
                step: *step,
                done: got.len(),
                achieved,
                tracking_error: tracking,
            }
        })
        .collect();
    CourseSummary {
        trials: results.len(),
        completed: results.iter().filter(|r| r.completed).count(),
        falls: results.iter().filter(|r| r.fell || r.unstable).count(),
        time_mean: mean(results.iter().filter(|r| r.completed).map(|r| r.time)),
        path_rms_mean: mean(results.iter().map(|r| r.path_rms)).unwrap_or(0.0),
        heading_rms_mean: mean(results.iter().map(|r| r.heading_rms)).unwrap_or(0.0),
        steps: per_step,
    }
}

/// A course ready to play: the robot, the commanded walk and the steps (a random course drawn).
pub struct CoursePlan {
    /// The robot.
    pub robot: Arc<sim::Robot>,
    /// The commanded walk.
    pub omni: OmniFile,
    /// The steps.
    pub steps: Vec<Step>,
}

/// Loads what a course needs: the robot `robot`, the walk `walk` (preset or file) and the course
/// file `course`, its commands checked against the walk's range.
pub fn plan(robot: &str, walk: &str, course: &Path) -> Result<CoursePlan> {
    let robot = Arc::new(load_robot(robot)?);
    let omni = load_omni(walk)?;
    let file = course.display().to_string();
    let steps = Course::load(course)
        .and_then(|c| c.steps_for(&omni.omni, &file))
        .map_err(anyhow::Error::msg)?;
    Ok(CoursePlan { robot, omni, steps })
}

impl CourseRun {
    /// The run of `steps` by robot `robot` whose trials gave `results`, summarized.
    pub fn new(
        robot: &str,
        steps: Vec<Step>,
        results: Vec<(CourseResult, Trajectory)>,
    ) -> CourseRun {
        let plain: Vec<CourseResult> = results.iter().map(|r| r.0.clone()).collect();
        CourseRun {
            robot: robot.to_string(),
            summary: summarize(&steps, &plain),
            steps,
            results,
        }
    }
}

/// Plays the course `config` describes.
pub fn course(config: &CourseConfig) -> Result<CourseRun> {
    crate::limits::trials("--trials", config.trials)?;
    crate::limits::threads("--threads", config.threads)?;
    let CoursePlan { robot, omni, steps } = plan(&config.robot, &config.walk, &config.course)?;
    let ev = Evaluator::new(
        robot.clone(),
        config.protocol.resolve_commanded("a course")?,
        config.threads,
    );
    let results = ev.course(
        &omni.omni_walk(),
        &steps,
        &GoTo::default(),
        config.trials,
        config.seed,
    );
    Ok(CourseRun::new(robot.name(), steps, results))
}

/// The X–Y chart of every trial's path (start frame) over the planned path.
pub fn course_chart(title: &str, run: &CourseRun) -> Chart {
    let mut series: Vec<Series> = run
        .results
        .iter()
        .enumerate()
        .map(|(i, (r, _))| Series {
            label: if i == 0 {
                "walked".into()
            } else {
                String::new()
            },
            points: r.path.iter().map(|p| (p[0], p[1])).collect(),
            style: SeriesStyle::Line,
        })
        .collect();
    if let Some((r, _)) = run.results.first() {
        series.insert(
            0,
            Series {
                label: "planned".into(),
                points: r.planned.iter().map(|p| (p[0], p[1])).collect(),
                style: SeriesStyle::Points,
            },
        );
    }
    Chart {
        title: title.into(),
        x_label: "x, forward at the start (m)".into(),
        y_label: "y, left at the start (m)".into(),
        series,
        equal_axes: true,
    }
}
