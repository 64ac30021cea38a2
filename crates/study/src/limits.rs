//! The resource limits of the command line and the library's configs, checked before anything is
//! allocated or simulated: durations, sample rates, trial and thread counts. Each check's message
//! names the flag (or field), the value and the range.

use anyhow::{Result, ensure};

/// The longest simulated or sampled span (s): an hour ([`sim::validate::MAX_PHASE_S`]).
pub const MAX_SECONDS: f64 = sim::validate::MAX_PHASE_S;
/// The highest sample or frame rate (per second).
pub const MAX_RATE: f64 = 10_000.0;
/// The most worker threads (0 = one per core).
pub const MAX_THREADS: usize = 1024;
/// The most trials of one evaluation, report or selection stage.
pub const MAX_TRIALS: usize = 100_000;

/// A duration `name` (a flag such as `--seconds`): finite, > 0 (≥ 0 with `zero_ok`), ≤ an hour.
pub fn seconds(name: &str, v: f64, zero_ok: bool) -> Result<()> {
    let low_ok = if zero_ok { v >= 0.0 } else { v > 0.0 };
    ensure!(
        v.is_finite() && low_ok && v <= MAX_SECONDS,
        "{name} = {v:?}: must be a number of seconds in {}0, {MAX_SECONDS}]",
        if zero_ok { "[" } else { "(" }
    );
    Ok(())
}

/// A rate `name` (per second): finite, > 0, ≤ [`MAX_RATE`].
pub fn rate(name: &str, v: f64) -> Result<()> {
    ensure!(
        v.is_finite() && v > 0.0 && v <= MAX_RATE,
        "{name} = {v:?}: must be a rate in (0, {MAX_RATE}] per second"
    );
    Ok(())
}

/// A thread count `name`: 0 (one per core) ..= [`MAX_THREADS`].
pub fn threads(name: &str, n: usize) -> Result<()> {
    ensure!(
        n <= MAX_THREADS,
        "{name} = {n}: must be in 0..={MAX_THREADS} (0 = one per core)"
    );
    Ok(())
}

/// A trial count `name`: 1 ..= [`MAX_TRIALS`].
pub fn trials(name: &str, n: usize) -> Result<()> {
    ensure!(
        (1..=MAX_TRIALS).contains(&n),
        "{name} = {n}: must be in 1..={MAX_TRIALS}"
    );
    Ok(())
}
