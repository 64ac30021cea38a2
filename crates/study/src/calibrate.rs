//! Calibration of a robot against the real SimSpark's logs (`data/simspark/`): every log replayed
//! on the robot in the modes of [`sim::simspark::replay`] (our velocity loop on the logged
//! targets; the logged velocities open loop; the loop with the undriven joints held), compared
//! with what SimSpark did, with a chart per log.

use anyhow::{Context, Result};
use report::plot::{Chart, Series, SeriesStyle};
use sim::Robot;
use sim::simspark::{self, Comparison, Log, ReplayMode};
use std::path::{Path, PathBuf};

/// The logs named by `paths`: files as given, folders by their `walk_*.csv` and `step_*.csv`
/// files (sorted by name).
pub fn log_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(p)
                .with_context(|| format!("{}", p.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    let n = f.file_name().map(|n| n.to_string_lossy().to_string());
                    n.is_some_and(|n| {
                        (n.starts_with("walk_") || n.starts_with("step_")) && n.ends_with(".csv")
                    })
                })
                .collect();
            found.sort();
            anyhow::ensure!(
                !found.is_empty(),
                "{}: no walk_*.csv or step_*.csv logs in this folder",
                p.display()
            );
            out.extend(found);
        } else {
            anyhow::ensure!(p.is_file(), "{}: no such log file or folder", p.display());
            out.push(p.clone());
        }
    }
    anyhow::ensure!(!out.is_empty(), "no logs given");
    Ok(out)
}

/// One log's replays, one per mode asked for, and the chart comparing them.
pub struct Calibrated {
    /// The comparisons, one per mode.
    pub comparisons: Vec<Comparison>,
    /// Joint angle (step) or torso path (walk), SimSpark against ours.
    pub chart: Chart,
}

/// Replays one log on `robot` in the given modes (`gain`: the loop gain, else the log's own).
pub fn calibrate_log(
    robot: &Robot,
    path: &Path,
    modes: &[ReplayMode],
    gain: Option<f64>,
) -> Result<Calibrated> {
    let log = Log::read(path)?;
    let mut comparisons = Vec::new();
    let mut series = Vec::new();
    let kind = log.kind();
    let start = log.start()?;
    let rows = &log.rows[start..];
    // The joint a step moves, else (a walk) the torso path.
    let joint = log.step().map(|s| s.joint);
    let t = |i: usize| i as f64 * simspark::CYCLE;
    let theirs: Vec<(f64, f64)> = match joint {
        Some(j) => rows
            .iter()
            .enumerate()
            .map(|(i, r)| (t(i), r.q[j]))
            .collect(),
        None => rows
            .iter()
            .map(|r| (r.torso[0] - rows[0].torso[0], r.torso[1] - rows[0].torso[1]))
            .collect(),
    };
    series.push(Series {
        label: "SimSpark".into(),
        points: theirs,
        style: SeriesStyle::Line,
    });
    if let Some(j) = joint {
        series.push(Series {
            label: "target".into(),
            points: rows
                .iter()
                .enumerate()
                .filter_map(|(i, r)| r.target[j].map(|v| (t(i), v)))
                .collect(),
            style: SeriesStyle::Line,
        });
    }
    for &mode in modes {
        let r = simspark::replay(robot, &log, mode, gain)?;
        let points = match joint {
            Some(j) => r
                .samples
                .iter()
                .enumerate()
                .map(|(i, s)| (t(i), s.q[j]))
                .collect(),
            None => {
                let o = r.samples[0].torso;
                r.samples
                    .iter()
                    .map(|s| (s.torso[0] - o[0], s.torso[1] - o[1]))
                    .collect()
            }
        };
        series.push(Series {
            label: format!("{} ({})", robot.name(), mode.name()),
            points,
            style: SeriesStyle::Line,
        });
        comparisons.push(simspark::compare(&log, &r));
    }
    let chart = match joint {
        Some(j) => Chart {
            title: format!(
                "{} ({}): {}",
                log.name,
                kind.name(),
                simspark::SIMSPARK_JOINTS[j]
            ),
            x_label: "time from the first cycle after landing (s)".into(),
            y_label: "joint angle, SimSpark's sign (rad)".into(),
            series,
            equal_axes: false,
        },
        None => Chart {
            title: format!("{} ({}): torso path", log.name, kind.name()),
            x_label: "x from the start (m)".into(),
            y_label: "y from the start (m)".into(),
            series,
            equal_axes: true,
        },
    };
    Ok(Calibrated { comparisons, chart })
}
