//! Batches evaluated on other machines: the task a worker receives, the worker's side, and a
//! client that hands a run's batches to another program over JSON lines (`tfswalk optimize --dask`
//! runs the Python package's Dask bridge, `python3 -m tfswalk.distributed`).
//!
//! A task is self-contained: the run's config (its file paths made absolute, so a worker on a
//! shared filesystem finds them), the points and the noise index of the first. A worker builds the
//! run's [`Objective`] from the config (once, then cached by whoever drives it) and answers
//! `objective.fitness(batch, seed, first)`. Candidate i's noise comes from index `first + i`
//! whichever worker runs it and with how many threads, so a batch split into chunks over any
//! number of workers gives the same fitness values, bit for bit, as in one process.
//!
//! The JSON-lines protocol of [`External`]: the program first prints one line, `{"ready": {...}}`
//! (anything it wants to report, such as its workers) or `{"error": "..."}`; then, for each request
//! line [`Task`] it reads, it prints one answer line, `{"fitness": [...]}` or `{"error": "..."}`.
//! End of input ends it. Numbers are written with enough digits to round-trip (serde_json's and
//! Python's `json` both do), so nothing is lost on the way.

use crate::config::OptimizeConfig;
use crate::objective::Objective;
use crate::run::{Batches, Study};
use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};

/// One batch to evaluate: the run's config, the points, and the noise index of the first point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// The run's config ([`for_workers`]).
    pub config: OptimizeConfig,
    /// The points, each a vector of the config's model.
    pub batch: Vec<Vec<f64>>,
    /// The noise index of the first point.
    pub first: u64,
}

/// A worker's answer to a [`Task`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Answer {
    /// The fitness of each point, in order.
    Fitness(Vec<f64>),
    /// Why the batch could not be evaluated.
    Error(String),
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

/// `config` as workers receive it: the robot description, protocol, search-space and transfer
/// protocol files named by absolute paths (a bundled robot's name stays a name), and the thread
/// count 0 (each worker uses all its cores; results do not depend on it).
pub fn for_workers(config: &OptimizeConfig) -> OptimizeConfig {
    let mut c = config.clone();
    if Path::new(&c.robot).exists() {
        c.robot = absolute(Path::new(&c.robot)).display().to_string();
    }
    c.space = c.space.as_deref().map(absolute);
    c.protocol.file = c.protocol.file.as_deref().map(absolute);
    if let Some(t) = &mut c.transfer {
        t.protocol = t.protocol.as_deref().map(absolute);
    }
    c.threads = 0;
    c
}

/// The objective a worker evaluates `config`'s batches with, using `threads` threads (0 = one
/// per core).
pub fn objective(config: &OptimizeConfig, threads: usize) -> Result<Objective> {
    let config = OptimizeConfig {
        threads,
        ..config.clone()
    };
    Ok(Study::new(&config)?.objective)
}

/// Checks a batch against a model of `dim` parameters: at least one point, each of `dim` finite
/// numbers. The message names the point and coordinate.
pub fn check_batch(batch: &[Vec<f64>], dim: usize) -> Result<()> {
    for (i, x) in batch.iter().enumerate() {
        if x.len() != dim {
            bail!(
                "point {i} has {} coordinates, the model has {dim} parameters",
                x.len()
            );
        }
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            bail!(
                "point {i}, coordinate {k} = {}: must be a finite number",
                x[k]
            );
        }
    }
    Ok(())
}

/// A program that evaluates batches, spoken to over its standard input and output in JSON lines
/// (see the module's documentation). Dropping it closes its input, which ends it.
pub struct External {
    child: Child,
    input: Option<ChildStdin>,
    output: BufReader<ChildStdout>,
    what: String,
    /// What the program reported when it started (its `ready` line's value).
    pub ready: serde_json::Value,
}

impl External {
    /// Starts `command` and waits for its `ready` line. `what` names it in errors.
    pub fn spawn(mut command: Command, what: &str) -> Result<External> {
        let mut child = command
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .with_context(|| format!("cannot start {what}"))?;
        let input = child.stdin.take();
        let output = BufReader::new(child.stdout.take().expect("a piped stdout"));
        let mut ext = External {
            child,
            input,
            output,
            what: what.to_string(),
            ready: serde_json::Value::Null,
        };
        let line = ext.read_line()?;
        let v: serde_json::Value = serde_json::from_str(&line)
            .with_context(|| format!("{what}: its first line is not JSON: {line}"))?;
        if let Some(e) = v.get("error") {
            bail!("{what}: {}", e.as_str().unwrap_or(&e.to_string()));
        }
        ext.ready = v
            .get("ready")
            .cloned()
            .with_context(|| format!("{what}: its first line is not a ready line: {line}"))?;
        Ok(ext)
    }

    /// The Python package's Dask bridge (`python -m tfswalk.distributed --scheduler ADDRESS`)
    /// with `python` (the `TFSWALK_PYTHON` variable's program, else `python3`).
    pub fn dask(address: &str) -> Result<External> {
        let python = std::env::var("TFSWALK_PYTHON").unwrap_or_else(|_| "python3".into());
        let mut cmd = Command::new(&python);
        cmd.args(["-m", "tfswalk.distributed", "--scheduler", address]);
        External::spawn(
            cmd,
            &format!("the Dask bridge ({python} -m tfswalk.distributed)"),
        )
        .with_context(|| {
            format!(
                "--dask {address}: needs the Python package tfswalk with dask.distributed in \
                     {python} (pip install ./python 'dask[distributed]'; TFSWALK_PYTHON names \
                     another interpreter) and a scheduler at {address}"
            )
        })
    }

    fn read_line(&mut self) -> Result<String> {
        let mut line = String::new();
        let n = self
            .output
            .read_line(&mut line)
            .with_context(|| format!("{}: cannot read its answer", self.what))?;
        if n == 0 {
            let status = self.child.try_wait().ok().flatten();
            bail!(
                "{} ended{} before answering (see its messages above)",
                self.what,
                status.map(|s| format!(" ({s})")).unwrap_or_default()
            );
        }
        Ok(line)
    }

    /// Sends `task` and waits for its answer.
    pub fn evaluate(&mut self, task: &Task) -> Result<Vec<f64>> {
        let mut line = serde_json::to_string(task)?;
        line.push('\n');
        let input = self.input.as_mut().expect("input open until drop");
        input
            .write_all(line.as_bytes())
            .and_then(|_| input.flush())
            .with_context(|| format!("{}: cannot send a batch", self.what))?;
        let answer = self.read_line()?;
        match serde_json::from_str::<Answer>(&answer)
            .with_context(|| format!("{}: an answer that is not JSON: {answer}", self.what))?
        {
            Answer::Fitness(f) if f.len() == task.batch.len() => Ok(f),
            Answer::Fitness(f) => bail!(
                "{}: {} values for a batch of {}",
                self.what,
                f.len(),
                task.batch.len()
            ),
            Answer::Error(e) => bail!("{}: {e}", self.what),
        }
    }
}

impl Drop for External {
    fn drop(&mut self) {
        drop(self.input.take());
        let _ = self.child.wait();
    }
}

impl Batches for External {
    fn fitness(&mut self, study: &Study, batch: &[Vec<f64>], first: u64) -> Result<Vec<f64>> {
        let task = Task {
            config: for_workers(&study.config),
            batch: batch.to_vec(),
            first,
        };
        self.evaluate(&task)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_batch_split_into_chunks_gives_the_same_fitness_bit_for_bit() {
        let config = OptimizeConfig {
            runs: 1,
            ..OptimizeConfig::default()
        };
        let study = Study::new(&config).unwrap();
        let (lo, hi) = study.space.limits(config.walk.model);
        let batch: Vec<Vec<f64>> = (0..4)
            .map(|k| {
                lo.iter()
                    .zip(&hi)
                    .map(|(l, h)| l + (h - l) * (0.2 + 0.15 * k as f64))
                    .collect()
            })
            .collect();
        let whole = study.objective.fitness(&batch, config.seed, 7);
        let worker = objective(&for_workers(&config), 1).unwrap();
        let mut parts = worker.fitness(&batch[..1], config.seed, 7);
        parts.extend(worker.fitness(&batch[1..], config.seed, 8));
        assert_eq!(
            whole.iter().map(|f| f.to_bits()).collect::<Vec<_>>(),
            parts.iter().map(|f| f.to_bits()).collect::<Vec<_>>()
        );
    }

    #[test]
    fn bad_points_are_refused_naming_point_and_coordinate() {
        let e = check_batch(&[vec![0.0; 3], vec![0.0, f64::NAN, 0.0]], 3).unwrap_err();
        assert_eq!(
            e.to_string(),
            "point 1, coordinate 1 = NaN: must be a finite number"
        );
        let e = check_batch(&[vec![0.0; 2]], 3).unwrap_err();
        assert!(e.to_string().contains("point 0 has 2 coordinates"), "{e}");
    }

    #[test]
    fn tasks_round_trip_through_json_exactly() {
        let task = Task {
            config: OptimizeConfig::default(),
            batch: vec![vec![0.1, 1.0 / 3.0, -2.5e-17, f64::MAX]],
            first: 42,
        };
        let back: Task = serde_json::from_str(&serde_json::to_string(&task).unwrap()).unwrap();
        assert_eq!(back, task);
    }
}
