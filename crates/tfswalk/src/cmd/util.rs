//! Helpers shared by the subcommands: resolving gait arguments and writing files.

use anyhow::{Context, Result, bail};
use gait::{GaitFile, Model};
use std::path::Path;

/// Resolves GAIT: a preset name (`paper:…`, `learned:…`) or a gait file path.
pub fn load_gait(arg: &str) -> Result<GaitFile> {
    if let Some(g) = gait::preset(arg) {
        return Ok(g);
    }
    let path = Path::new(arg);
    if !path.exists() {
        let names = gait::preset_names();
        bail!(
            "gait '{arg}' is neither a file nor a preset (presets: {})",
            names.join(", ")
        );
    }
    GaitFile::load(path).with_context(|| format!("gait file {arg}"))
}

/// Writes `text` to `path` atomically (a temporary file beside it, then a rename).
pub fn write_atomic(path: &Path, text: &str) -> Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    std::fs::write(&tmp, text).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))
}

/// Applies the transfer flags `--scale` (every amplitude ×), `--period` (T override) and
/// `--ramp-steps` (start-up ramp override) to a walk.
pub fn apply_transfer(
    file: &mut GaitFile,
    scale: Option<f64>,
    period: Option<f64>,
    ramp_steps: Option<f64>,
) -> Result<()> {
    if let Some(s) = scale {
        anyhow::ensure!(s.is_finite() && s >= 0.0, "--scale must be ≥ 0");
        file.transfer.amplitude_scale = s;
    }
    if let Some(p) = period {
        anyhow::ensure!(p.is_finite() && p > 0.0, "--period must be positive");
        file.transfer.period = Some(p);
    }
    if let Some(r) = ramp_steps {
        check_ramp_steps(r)?;
        file.ramp_steps = r;
    }
    Ok(())
}

/// Checks a `--ramp-steps` value (optimize, evaluate, export): a finite number ≥ 0.
pub fn check_ramp_steps(steps: f64) -> Result<()> {
    anyhow::ensure!(
        steps.is_finite() && steps >= 0.0,
        "--ramp-steps must be ≥ 0 (the paper's ramp is 3 steps)"
    );
    Ok(())
}

/// The columns that end a CSV row describing a walk: one per parameter of `model`, named as in
/// gait files (",Oh,A,…"); history.csv and selection.csv share them.
pub fn param_columns(model: Model) -> String {
    model
        .params()
        .iter()
        .map(|p| format!(",{}", p.name()))
        .collect()
}

/// A walk's parameter vector for those columns (",v1,v2,…", full precision).
pub fn param_values(x: &[f64]) -> String {
    x.iter().map(|v| format!(",{v}")).collect()
}
