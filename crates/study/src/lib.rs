//! The tfswalk study as a library: what an optimization and an evaluation *are*, independent of
//! the command line, Python or a cluster that drive them.
//!
//! * [`calibrate`] — a robot replayed against the real SimSpark's logs (`data/simspark/`).
//! * [`course`] — courses played by a commanded (omni) walk, and the omni walks' names.
//! * [`omni`] — `omni learn`: an omni walk made from a straight one by measurement.
//! * [`push`] — push recovery: the largest push a walk survives from each direction.
//! * [`config`] — [`OptimizeConfig`] and [`EvaluateConfig`], serde values with unknown fields
//!   refused and errors naming the bad field's path.
//! * [`protocol`] — the experiment protocol (a file, randomization, pushes).
//! * [`space`] — search-space files (`--space FILE`).
//! * [`objective`] — eq. 9 under the protocol, optionally averaged with the transfer leg.
//! * [`selection`] — the selection stage after the budget.
//! * [`stats`] — Table 11 statistics and the per-trial CSV.
//! * [`run`] — an optimization run, its directory layout, resume rules and provenance.
//! * [`report`] — the report of a run: charts (PNG, SVG) and report.md with the paper's tables.
//! * [`replay`](mod@replay) — walks filmed in one trial each, as a self-contained 3D HTML page.
//! * [`reproduce`] — the paper's study on our models and reproduction.md.
//! * [`remote`] — batches evaluated on other machines (a Dask cluster, a program speaking JSON
//!   lines): the task, the worker's side, the client.
//! * [`evaluate`](mod@evaluate) — N independent trials of one walk.
//! * [`export`] — joint tables and the RoboBASIC program for the real Robonova-I.
//! * [`limits`] — resource limits (durations, rates, trials, threads) checked up front.
//! * [`walks`] — resolving GAIT and robot arguments, transfer adjustments.
//!
//! Optimize a Robonova-I walk in a few lines (a tiny budget here; the paper used 1500):
//!
//! ```
//! use study::{OptimizeConfig, optimize};
//! use std::sync::atomic::AtomicBool;
//!
//! let dir = std::env::temp_dir().join(format!("study-doc-{}", std::process::id()));
//! let config = OptimizeConfig {
//!     evals: 40,
//!     runs: 1,
//!     report_trials: 0,
//!     out: Some(dir),
//!     ..OptimizeConfig::default() // Robonova-I, AM walk, the paper's PSO, seed 1
//! };
//! let outcome = optimize(&config, false, &AtomicBool::new(false), &mut []).unwrap();
//! println!("best fitness {} in {}", outcome.best_fitness, outcome.best_gait_file.display());
//! ```

pub mod calibrate;
pub mod config;
pub mod course;
pub mod evaluate;
pub mod export;
pub mod limits;
pub mod objective;
pub mod omni;
pub mod protocol;
pub mod push;
pub mod remote;
pub mod replay;
pub mod report;
pub mod reproduce;
pub mod run;
pub mod selection;
pub mod space;
pub mod stats;
pub mod walks;

pub use config::{EvaluateConfig, OptimizeConfig, Selection, TransferLeg};
pub use evaluate::{Trials, evaluate};
pub use objective::Objective;
pub use protocol::ProtocolSpec;
pub use replay::{Replay, ReplayConfig, replay};
pub use run::{Batches, Outcome, Study, optimize, optimize_with};
pub use stats::TrialStats;

use std::path::Path;

/// Writes `text` to `path` atomically ([`atomic_file::write`]), the error naming the file.
pub fn write_atomic(path: &Path, text: &str) -> anyhow::Result<()> {
    atomic_file::write(path, text.as_bytes())
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))
}

/// The git commit the binary was built from (`-dirty` when tracked files differed), for
/// provenance.
pub fn commit() -> String {
    option_env!("TFSWALK_COMMIT")
        .unwrap_or("unknown")
        .to_string()
}
