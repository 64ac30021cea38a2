//! Resolving the command line's names: a GAIT argument (a preset or a gait file), a robot (a
//! bundled name or a description), and the transfer adjustments of `--scale`, `--period` and
//! `--ramp-steps`.

use anyhow::{Context, Result, bail};
use gait::{Gait, GaitFile};
use sim::Robot;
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

/// Loads a robot by bundled name or description path, with the error naming it.
pub fn load_robot(arg: &str) -> Result<Robot> {
    Robot::load(arg).with_context(|| format!("robot '{arg}'"))
}

/// Checks a ramp length (optimize, evaluate, export): a finite number ≥ 0.
pub fn check_ramp_steps(steps: f64) -> Result<()> {
    anyhow::ensure!(
        steps.is_finite() && steps >= 0.0,
        "--ramp-steps = {steps}: must be a number ≥ 0 (the paper's ramp is 3 steps)"
    );
    Ok(())
}

/// Applies the transfer adjustments `scale` (every amplitude ×), `period` (T override) and
/// `ramp_steps` (start-up ramp override) to a walk.
pub fn apply_transfer(
    file: &mut GaitFile,
    scale: Option<f64>,
    period: Option<f64>,
    ramp_steps: Option<f64>,
) -> Result<()> {
    if let Some(s) = scale {
        anyhow::ensure!(
            s.is_finite() && s >= 0.0,
            "--scale = {s}: must be a number ≥ 0"
        );
        file.transfer.amplitude_scale = s;
    }
    if let Some(p) = period {
        anyhow::ensure!(
            p.is_finite() && p > 0.0,
            "--period = {p}: must be a positive number of seconds"
        );
        file.transfer.period = Some(p);
    }
    if let Some(r) = ramp_steps {
        check_ramp_steps(r)?;
        file.ramp_steps = r;
    }
    Ok(())
}

/// How a walk is adjusted before it is played (`evaluate` and `replay`'s `--scale`, `--period`,
/// `--ramp-steps`, `--knee`, `--allow-out-of-bounds`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Adjustments {
    /// Multiply every amplitude.
    pub scale: Option<f64>,
    /// Override the period T (s).
    pub period: Option<f64>,
    /// Override the start-up ramp (steps).
    pub ramp_steps: Option<f64>,
    /// Play this knee equation instead of the walk's own.
    pub knee: Option<gait::KneeVariant>,
    /// No warning for a walk outside the robot's search space.
    pub allow_out_of_bounds: bool,
}

/// The walk `arg` (a preset or a gait file) ready to play on `robot`: loaded, with the
/// adjustments applied. A walk outside the robot's search space adds a warning to `warnings`
/// unless `allow_out_of_bounds` (the shipped presets are exempt: their provenance names the space
/// they were found in). Shared by `evaluate` and `replay`, so both play the same walk.
pub fn prepare_walk(
    robot: &Robot,
    arg: &str,
    adjust: &Adjustments,
    warnings: &mut Vec<String>,
) -> Result<Gait> {
    let mut file = load_gait(arg)?;
    let outside = robot.space.outside(file.model, &file.params);
    if !outside.is_empty() && !adjust.allow_out_of_bounds && gait::preset(arg).is_none() {
        warnings.push(format!(
            "{arg} lies outside {}'s search space ({}): {} (--allow-out-of-bounds silences this)",
            robot.name(),
            robot.space.name,
            outside.join(", ")
        ));
    }
    apply_transfer(&mut file, adjust.scale, adjust.period, adjust.ramp_steps)?;
    if let Some(k) = adjust.knee {
        file.knee = k;
    }
    Ok(file.gait())
}

/// `target` as a path relative to the folder of the file `from` (how a robot description names
/// its model file), or absolute when they share nothing but the root.
pub fn relative_path(target: &Path, from: &Path) -> String {
    let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let (t, f) = (abs(target), abs(from));
    let base = f.parent().unwrap_or(Path::new("/"));
    let (tc, bc): (Vec<_>, Vec<_>) = (t.components().collect(), base.components().collect());
    let common = tc.iter().zip(&bc).take_while(|(a, b)| a == b).count();
    // Sharing only the root: the absolute path reads better.
    if common <= 1 {
        return t.display().to_string();
    }
    let mut out = std::path::PathBuf::new();
    for _ in common..bc.len() {
        out.push("..");
    }
    for c in &tc[common..] {
        out.push(c);
    }
    out.display().to_string()
}
