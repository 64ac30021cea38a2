//! `tfswalk omni learn`: an omni walk made from a straight one by measurement. Each term's scale
//! (the backward stride, the sidestep's hip roll, turning's hip yaw amplitude on robots with hip
//! yaw joints, else its differential stride) is tried at
//! a few candidate values, each held as a full command for a few seconds in several noisy trials;
//! the largest value whose trials all stay up gives the term, and the speed measured at it
//! becomes the walk's range (what the full command achieves). The straight walk's own speed is
//! the forward range, or with a learned fast walk (`--fast`) the fast walk's, measured whole.
//!
//! Each candidate measured is appended to a progress journal ([`Journal`]: the configuration on
//! its first line, then one candidate a line), so an interrupted run resumes: the candidates the
//! journal holds are read back instead of measured again, in the order they were measured (the
//! measurements are deterministic, so the run that resumes asks for the same candidates in the
//! same order and writes the same file as one that was never interrupted).

use crate::protocol::ProtocolSpec;
use crate::walks::{load_gait, load_robot};
use anyhow::{Result, bail};
use gait::omni::{Command, OmniFile, OmniSettings, OmniWalk, Range};
use gait::sidestep::MAX_ANKLE;
use serde::{Deserialize, Serialize};
use sim::Evaluator;
use sim::course::{GoTo, Step};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What `omni learn` measures with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LearnConfig {
    /// A bundled robot or a robot description .toml.
    pub robot: String,
    /// The straight walk (preset or gait file); default `learned:<robot>`.
    pub walk: Option<String>,
    /// A learned walk that steps left (preset or gait file; `--sideways`): the walk's sideways
    /// command blends to it instead of the sidestep term's hip roll candidates.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sideways: Option<String>,
    /// A learned walk that walks backwards (preset or gait file; `--backward`): the walk's
    /// backward command blends to it instead of the backward stride's candidates.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub backward: Option<String>,
    /// A learned walk that walks forward faster than the straight walk (preset or gait file;
    /// `--fast`): forward commands above the straight walk's speed blend to it, the forward
    /// range becoming its speed ([`OmniSettings::straight_speed`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fast: Option<String>,
    /// Heading hold while not turning (`--heading-gain`, rad/s per rad; None: none), measured
    /// with and written into the omni walk ([`OmniSettings::heading_gain`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heading_gain: Option<f64>,
    /// The sideways command's acceleration limit (`--sideways-accel`), a share of its range per
    /// second: a learned sideways walk's (None: [`SIDEWAYS_ACCEL`]) or, without one, the sidestep
    /// term's, whose candidates are then measured blended in at it (None: switched on at once,
    /// the whole range in a second).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sideways_accel: Option<f64>,
    /// A learned backward walk's acceleration limit (`--backward-accel`), a share of its range
    /// per second (None: [`BACKWARD_ACCEL`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub backward_accel: Option<f64>,
    /// Turning's acceleration limit (`--turn-accel`), a share of the turning range per second
    /// (None: [`TURN_ACCEL`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turn_accel: Option<f64>,
    /// The share of the sidestep term's hip roll its ankle roll takes back (`--sidestep-ankle`,
    /// in [0, 2]; None: 1), with which its candidates are measured and which is written into the
    /// omni walk ([`OmniSettings::lateral_ankle`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sidestep_ankle: Option<f64>,
    /// The largest sum of a played command's shares of its ranges (`--combined`; None: no
    /// limit), written into the omni walk ([`OmniSettings::combined`]; the measurements, each
    /// along one component, do not use it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub combined: Option<f64>,
    /// Trials per candidate.
    pub trials: usize,
    /// Seconds each candidate's command is held.
    pub seconds: f64,
    /// Seed of the trials' noise.
    pub seed: u64,
    /// Worker threads (0 = one per core).
    pub threads: usize,
    /// The protocol (noise, pushes).
    pub protocol: ProtocolSpec,
}

impl LearnConfig {
    /// Checks the flags' ranges before anything is measured or written; the message names the
    /// flag, its value and the range.
    pub fn check(&self) -> Result<()> {
        crate::limits::trials("--trials", self.trials)?;
        crate::limits::seconds("--seconds", self.seconds, false)?;
        // The omni file's own check of heading_gain, named by its flag.
        OmniSettings {
            heading_gain: self.heading_gain,
            ..unit_settings([[0.0; 2]; 2])
        }
        .check()
        .map_err(|e| anyhow::anyhow!("--heading-gain: {}", e.replace("heading_gain = ", "")))?;
        // --sideways-accel sets the learned sideways walk's or else the sidestep term's.
        for (flag, v) in [
            ("--sideways-accel", self.sideways_accel),
            ("--backward-accel", self.backward_accel),
            ("--turn-accel", self.turn_accel),
        ] {
            let Some(a) = v else { continue };
            if !(a.is_finite() && a > 0.0 && a <= MAX_ACCEL_SHARE) {
                bail!(
                    "{flag} = {a}: must be a share of the range per second in (0, {MAX_ACCEL_SHARE}]"
                );
            }
        }
        if let Some(c) = self.combined
            && !(c.is_finite() && c > 0.0 && c <= 3.0)
        {
            bail!(
                "--combined = {c}: must be a sum of the command's shares of its ranges in (0, 3]"
            );
        }
        if let Some(a) = self.sidestep_ankle
            && !(a.is_finite() && (0.0..=MAX_ANKLE).contains(&a))
        {
            bail!("--sidestep-ankle = {a}: must be a share of the hip roll in [0, {MAX_ANKLE}]");
        }
        if self.sidestep_ankle.is_some() && self.sideways.is_some() {
            bail!(
                "--sidestep-ankle shapes the sidestep term, which a learned sideways walk (--sideways) replaces"
            );
        }
        if self.backward_accel.is_some() && self.backward.is_none() {
            bail!(
                "--backward-accel sets a learned backward walk's acceleration: it needs --backward WALK"
            );
        }
        Ok(())
    }
}

impl Default for LearnConfig {
    fn default() -> Self {
        LearnConfig {
            robot: "robonova".into(),
            walk: None,
            sideways: None,
            backward: None,
            fast: None,
            heading_gain: None,
            sideways_accel: None,
            backward_accel: None,
            turn_accel: None,
            sidestep_ankle: None,
            combined: None,
            trials: 5,
            seconds: 8.0,
            seed: 1,
            threads: 0,
            protocol: ProtocolSpec::default(),
        }
    }
}

/// One candidate measured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Trial {
    /// The term ("forward", "stepping", "stride", "fast_walk", "fast_share", "backward",
    /// "backward_walk", "backward_share", "sideways", "sideways_share", "lateral", "turn_yaw",
    /// "turn", "turn_fast").
    pub term: &'static str,
    /// The candidate scale.
    pub value: f64,
    /// Mean achieved (vx, vy, wz) over the command's second half, of the trials that stayed up.
    pub achieved: [f64; 3],
    /// Trials that fell.
    pub falls: usize,
    /// The stride stepping in place while turning (`turn_yaw` trials).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stride: Option<f64>,
}

/// A candidate measured earlier, as the progress journal holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// The term.
    pub term: String,
    /// The candidate scale.
    pub value: f64,
    /// Mean achieved (vx, vy, wz).
    pub achieved: [f64; 3],
    /// Trials that fell.
    pub falls: usize,
    /// The stride stepping in place while turning.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stride: Option<f64>,
}

impl Measured {
    fn of(t: &Trial) -> Measured {
        Measured {
            term: t.term.into(),
            value: t.value,
            achieved: t.achieved,
            falls: t.falls,
            stride: t.stride,
        }
    }
}

/// The progress journal of one `omni learn` run (JSON lines): the configuration, then each
/// candidate measured, appended and flushed as it is measured.
pub struct Journal {
    path: PathBuf,
    file: std::fs::File,
}

impl Journal {
    /// The journal that belongs to the omni walk file `out`: `out` with the extension
    /// `.progress.jsonl` (`omni.json` → `omni.progress.jsonl`).
    pub fn path_for(out: &Path) -> PathBuf {
        out.with_extension("progress.jsonl")
    }

    /// Starts a journal at `path` for `config` (replacing an old one).
    pub fn start(path: &Path, config: &LearnConfig) -> Result<Journal> {
        let mut file =
            std::fs::File::create(path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        writeln!(file, "{}", serde_json::to_string(&Self::key(config))?)?;
        Ok(Journal {
            path: path.into(),
            file,
        })
    }

    /// Opens the journal at `path` to resume `config`: the candidates it holds (a last line cut
    /// short by an interruption is dropped). Refused when it is missing or was written for
    /// another configuration (the thread count aside: the measurements do not depend on it).
    pub fn resume(path: &Path, config: &LearnConfig) -> Result<(Journal, Vec<Measured>)> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            anyhow::anyhow!(
                "--resume: no progress journal to resume at {} ({e}); run without --resume",
                path.display()
            )
        })?;
        let mut lines = text.split_inclusive('\n');
        let first = lines.next().unwrap_or("");
        let head: serde_json::Value = serde_json::from_str(first.trim_end()).map_err(|_| {
            anyhow::anyhow!("{}: line 1: not an omni learn journal", path.display())
        })?;
        if head != Self::key(config) {
            bail!(
                "--resume: {} was written for another configuration ({head}); run without \
                 --resume to start again",
                path.display()
            );
        }
        let mut kept = format!("{}\n", first.trim_end());
        let mut done = Vec::new();
        for line in lines {
            // A line cut short by an interruption ends what can be read back.
            match serde_json::from_str::<Measured>(line.trim_end()) {
                Ok(m) if line.ends_with('\n') => {
                    done.push(m);
                    kept.push_str(line);
                }
                _ => break,
            }
        }
        crate::write_atomic(path, &kept)?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        Ok((
            Journal {
                path: path.into(),
                file,
            },
            done,
        ))
    }

    /// Appends one candidate.
    pub fn record(&mut self, t: &Trial) -> Result<()> {
        writeln!(self.file, "{}", serde_json::to_string(&Measured::of(t))?)
            .and_then(|_| self.file.flush())
            .map_err(|e| anyhow::anyhow!("{}: {e}", self.path.display()))
    }

    /// What must match for a journal to be resumed: the configuration without its threads.
    fn key(config: &LearnConfig) -> serde_json::Value {
        let mut v = serde_json::to_value(config).expect("plain data");
        if let Some(o) = v.as_object_mut() {
            o.remove("threads");
        }
        v
    }
}

/// Candidate values of each term (the backward ones: b, the negated stride at full backward
/// speed; 0 steps with no swing, which already walks backwards on the robots here).
const BACKWARD: [f64; 5] = [0.6, 0.4, 0.2, 0.1, 0.0];
const LATERAL: [f64; 9] = [0.32, 0.28, 0.24, 0.2, 0.16, 0.12, 0.08, 0.04, 0.02];
const TURN: [f64; 6] = [1.0, 0.75, 0.5, 0.25, 0.15, 0.1];
/// Hip yaw amplitudes (rad) tried for turning, on robots with hip yaw joints.
const TURN_YAW: [f64; 8] = [0.3, 0.25, 0.2, 0.175, 0.15, 0.125, 0.1, 0.05];
/// Strides of stepping in place while turning by hip yaw, besides the walk's own (those above it).
const TURN_STRIDE_ZERO: [f64; 2] = [0.25, 0.5];
/// A learned sideways walk's acceleration limit by default, as a share of its range per second;
/// learned walks are measured blended in at it.
pub const SIDEWAYS_ACCEL: f64 = 0.25;
/// A learned backward walk's acceleration limit by default, as a share of its range per second
/// (the T1's first backward walk stopping from its range in 1.6 s fell in 6 of 10 trials, in
/// 7.6 s in none).
pub const BACKWARD_ACCEL: f64 = 0.125;
/// Turning's acceleration limit by default, as a share of the turning range per second: the
/// whole range in a second. (The Nao turning by its hip yaw-pitch joints fell in 6 of 20
/// trials of `courses/square.toml` in process so, at a quarter of it in none, but its slalom
/// needs the whole: `omni:nao` turns at half, `--turn-accel 0.5`.)
pub const TURN_ACCEL: f64 = 1.0;
/// The largest acceleration limit `--sideways-accel`, `--backward-accel` and `--turn-accel`
/// take (shares of the range per second).
pub const MAX_ACCEL_SHARE: f64 = 10.0;
/// The least backward speed (m/s) a learned backward walk must reach to count.
const MIN_BACKWARD: f64 = 0.02;
/// The least sideways speed (m/s) a sidestep must reach each way to count.
const MIN_SIDESTEP: f64 = 0.02;
/// The least turning rate (rad/s) a turning candidate must reach each way to count.
const MIN_TURN: f64 = 0.02;
/// Strides tried for stepping in place, smallest first (0: no swing).
const STEPPING: [f64; 8] = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7];

/// How a stage measures a candidate: `term`'s `value` under `settings`, held at command `c`.
type Measure<'m> = dyn FnMut(&'static str, f64, OmniSettings, Command) -> Trial + 'm;

/// Measures candidate `value` of `term` (settings `set`) under the full command +1 and then −1
/// along command component `axis`: both, when every trial of each stays up and they move
/// opposite ways, each at least `least` (m/s or rad/s) along it.
fn both_ways(
    measure: &mut Measure,
    term: &'static str,
    value: f64,
    set: OmniSettings,
    axis: usize,
    least: f64,
) -> Option<(Trial, Trial)> {
    let unit = |sign: f64| {
        let mut c = [0.0; 3];
        c[axis] = sign;
        Command::from_array(c)
    };
    let left = measure(term, value, set, unit(1.0));
    if left.falls > 0 || left.achieved[axis].abs() < least {
        return None;
    }
    let right = measure(term, value, set, unit(-1.0));
    (right.falls == 0
        && right.achieved[axis] * left.achieved[axis] < 0.0
        && right.achieved[axis].abs() >= least)
        .then_some((left, right))
}

/// The first of `candidates` (largest first) whose trials all stayed up and moved the right way
/// (`moved`) under `command`, each set into `unit` by `set`; none: the walk has no such command
/// (its range 0).
fn largest(
    measure: &mut Measure,
    unit: OmniSettings,
    term: &'static str,
    candidates: &[f64],
    set: fn(OmniSettings, f64) -> OmniSettings,
    command: [f64; 3],
    moved: fn(&Trial) -> bool,
) -> Option<Trial> {
    candidates.iter().find_map(|&v| {
        let t = measure(term, v, set(unit, v), Command::from_array(command));
        (t.falls == 0 && moved(&t)).then_some(t)
    })
}

/// Provisional settings: every range 1, so a command is its scale.
fn unit_settings(yaw_roll: [[f64; 2]; 2]) -> OmniSettings {
    OmniSettings {
        range: Range {
            forward: 1.0,
            backward: 1.0,
            lateral: 1.0,
            turn: 1.0,
        },
        stride_zero: 0.0,
        backward_stride: 1.0,
        lateral_roll: 0.0,
        turn_stride: 0.0,
        turn_stride_zero: None,
        forward_speeds: None,
        turn_stride_fast: None,
        turn_yaw: 0.0,
        yaw_roll,
        accel: [100.0, 100.0, 100.0],
        backward_speeds: None,
        sideways_speeds: None,
        backward_accel: None,
        heading_gain: None,
        combined: None,
        lateral_ankle: 1.0,
        straight_speed: None,
    }
}

/// Stepping with no swing: its drift sets the stride that steps in place. A robot that falls
/// stepping with no swing (the T1's walks) steps with the smallest stride that stays up. The
/// stride is where the drift crosses zero between that stride and the straight walk's (`fwd`),
/// but never below the smallest that stayed up; `None` when every stride fell.
fn stride_zero(measure: &mut Measure, unit: OmniSettings, fwd: &Trial) -> Option<f64> {
    let still = STEPPING.into_iter().find_map(|z| {
        let t = measure(
            "stepping",
            z,
            OmniSettings {
                stride_zero: z,
                ..unit
            },
            Command {
                vx: 1e-9,
                vy: 0.0,
                wz: 0.0,
            },
        );
        (t.falls == 0).then_some(t)
    })?;
    let (z0, v0, v1) = (still.value, still.achieved[0], fwd.achieved[0]);
    Some(
        (z0 + (1.0 - z0) * (-v0 / (v1 - v0)))
            .max(if z0 > 0.0 { z0 } else { -0.9 })
            .clamp(-0.9, 0.9),
    )
}

/// The forward speed a quarter, half and three quarters of the way from stepping in place to
/// the straight walk's stride: the stride for a forward command follows them (a walk that falls
/// at one of them keeps the affine stride: `None`).
fn forward_speeds(measure: &mut Measure, unit: OmniSettings) -> Option<[f64; 3]> {
    quarter_speeds(measure, "stride", unit, 0, 1.0)
}

/// The speeds along `sign` × command component `axis` (m/s) measured under `sign` × a quarter,
/// half and three quarters of the full command along it as candidates of `term`; `None` when a
/// trial of one of them fell (each is measured).
fn quarter_speeds(
    measure: &mut Measure,
    term: &'static str,
    set: OmniSettings,
    axis: usize,
    sign: f64,
) -> Option<[f64; 3]> {
    let partial: Vec<Trial> = [0.25, 0.5, 0.75]
        .into_iter()
        .map(|u| {
            let mut c = [0.0; 3];
            c[axis] = sign * u;
            measure(term, u, set, Command::from_array(c))
        })
        .collect();
    partial
        .iter()
        .all(|t| t.falls == 0)
        .then(|| [0, 1, 2].map(|k| sign * partial[k].achieved[axis]))
}

/// `unit` with command component `axis` blended in at `share` of its range per second, as a
/// learned walk is measured ([`SIDEWAYS_ACCEL`]).
fn blended_in(unit: OmniSettings, axis: usize, share: f64) -> OmniSettings {
    let mut set = unit;
    set.accel[axis] = share;
    set
}

/// `unit` with the turning measured (`turn`: by hip yaw, term "turn_yaw", or by the
/// differential stride, "turn"; none: as it was), which heading hold turns by while a later
/// stage is measured.
fn with_turning(unit: OmniSettings, turn: Option<Trial>) -> OmniSettings {
    let Some(t) = turn else { return unit };
    let by_yaw = t.term == "turn_yaw";
    OmniSettings {
        range: Range {
            turn: t.achieved[2].abs(),
            ..unit.range
        },
        turn_yaw: if by_yaw { turn_sign(&t) } else { 0.0 },
        turn_stride_zero: if by_yaw { t.stride } else { None },
        turn_stride: if by_yaw { 0.0 } else { turn_sign(&t) },
        ..unit
    }
}

/// Sidestepping: the largest hip roll whose trials all stay up stepping either way and move at
/// least MIN_SIDESTEP each way (opposite ways), at the slower way's speed (a sidestep measured
/// one way only gave the T1 a range of 0.008 m/s whose other way fell in the league server).
fn sidestep(measure: &mut Measure, unit: OmniSettings, blend: Option<f64>) -> Option<Trial> {
    let unit = blend.map_or(unit, |share| blended_in(unit, 1, share));
    LATERAL.into_iter().find_map(|l| {
        let set = OmniSettings {
            lateral_roll: l,
            ..unit
        };
        let (left, right) = both_ways(measure, "lateral", l, set, 1, MIN_SIDESTEP)?;
        let speed = left.achieved[1].abs().min(right.achieved[1].abs());
        let mut t = left;
        t.achieved[1] = speed.copysign(left.achieved[1]);
        Some(t)
    })
}

/// Sidestepping by a learned sideways walk: the full command each way (its mirror image to the
/// right), blended in over four seconds, both staying up and moving at least MIN_SIDESTEP their
/// ways, at the slower way's speed; an error when it falls, barely moves or steps right (learn
/// it with vy > 0).
fn sideways_walk(measure: &mut Measure, unit: OmniSettings, name: &str) -> Result<Trial> {
    // Blended in as the walk will be (a quarter of the range per second, [`Terms::settings`]):
    // the K1's, switched on at once, fell in 10 of 10 trials, blended in over 4 s in none.
    let set = blended_in(unit, 1, SIDEWAYS_ACCEL);
    let left = measure("sideways", 1.0, set, Command::from_array([0.0, 1.0, 0.0]));
    let right = measure("sideways", 1.0, set, Command::from_array([0.0, -1.0, 0.0]));
    let (l, r) = (left.achieved[1], right.achieved[1]);
    if left.falls + right.falls > 0 || l < MIN_SIDESTEP || r > -MIN_SIDESTEP {
        bail!(
            "--sideways {name}: stepping left it moved {l:+.3} m/s ({} trials fell), its mirror \
             image to the right {r:+.3} m/s ({} fell); a sideways walk must step left at least \
             {MIN_SIDESTEP} m/s, its mirror image right, with no falls",
            left.falls,
            right.falls
        );
    }
    let mut t = left;
    t.achieved[1] = l.min(-r);
    Ok(t)
}

/// Walking backwards by a learned backward walk: the full backward command, blended in over four
/// seconds (as a sideways walk; it is played blended in and out at [`BACKWARD_ACCEL`]), staying
/// up and moving backwards at least MIN_BACKWARD; an error otherwise.
fn backward_walk(measure: &mut Measure, unit: OmniSettings, name: &str) -> Result<Trial> {
    let set = blended_in(unit, 0, SIDEWAYS_ACCEL);
    let t = measure(
        "backward_walk",
        1.0,
        set,
        Command::from_array([-1.0, 0.0, 0.0]),
    );
    if t.falls > 0 || t.achieved[0] > -MIN_BACKWARD {
        bail!(
            "--backward {name}: walking backwards it moved {:+.3} m/s ({} trials fell); a \
             backward walk must walk backwards at least {MIN_BACKWARD} m/s with no falls",
            t.achieved[0],
            t.falls
        );
    }
    Ok(t)
}

/// Walking forward faster by a learned fast walk: the straight walk's range doubled, the fast
/// walk blended in above its half (so a command of 1 is the straight walk, 2 the fast walk),
/// held whole and then half blended in (the blend the commands between play); both must stay
/// up, the whole walk faster than the straight walk's `fwd`; an error otherwise.
fn fast_walk(measure: &mut Measure, unit: OmniSettings, fwd: &Trial, name: &str) -> Result<Trial> {
    let set = OmniSettings {
        range: Range {
            forward: 2.0,
            ..unit.range
        },
        straight_speed: Some(1.0),
        ..unit
    };
    let whole = measure("fast_walk", 1.0, set, Command::from_array([2.0, 0.0, 0.0]));
    let (v, straight) = (whole.achieved[0], fwd.achieved[0]);
    if whole.falls > 0 || v <= straight {
        bail!(
            "--fast {name}: it walked {v:+.3} m/s ({} trials fell); a fast walk must walk faster \
             than the straight walk ({straight:.3} m/s) with no falls",
            whole.falls
        );
    }
    let half = measure("fast_share", 0.5, set, Command::from_array([1.5, 0.0, 0.0]));
    if half.falls > 0 {
        bail!(
            "--fast {name}: half blended with the straight walk {} trials fell ({:+.3} m/s): \
             the commands between the two walks' speeds would fall",
            half.falls,
            half.achieved[0]
        );
    }
    Ok(whole)
}

/// The backward speeds (m/s, positive) a quarter, half and three quarters of a learned backward
/// walk's share (blended in as [`backward_walk`] measures it); `None` when one of them falls.
fn backward_speeds(measure: &mut Measure, unit: OmniSettings) -> Option<[f64; 3]> {
    quarter_speeds(
        measure,
        "backward_share",
        blended_in(unit, 0, SIDEWAYS_ACCEL),
        0,
        -1.0,
    )
}

/// The sideways speeds (m/s, positive) a quarter, half and three quarters of a learned sideways
/// walk's share, each the slower of left and right (blended in as [`sideways_walk`] measures
/// it); `None` when one of them falls.
fn sideways_speeds(measure: &mut Measure, unit: OmniSettings) -> Option<[f64; 3]> {
    let set = blended_in(unit, 1, SIDEWAYS_ACCEL);
    let left = quarter_speeds(measure, "sideways_share", set, 1, 1.0);
    let right = quarter_speeds(measure, "sideways_share", set, 1, -1.0);
    let (left, right) = (left?, right?);
    Some([0, 1, 2].map(|k| left[k].min(right[k])))
}

/// Turning by hip yaw: at each stride of stepping while turning (`zero`, then the larger of
/// TURN_STRIDE_ZERO), the largest amplitude whose trials all stay up turning either way; the
/// fastest of those, at the slower way's rate, as turning counter-clockwise (the amplitude's
/// sign the one that turns that way at +1).
fn turn_by_yaw(measure: &mut Measure, unit: OmniSettings, zero: f64) -> Option<Trial> {
    let mut yaw: Option<(Trial, f64)> = None;
    let strides = std::iter::once(zero).chain(TURN_STRIDE_ZERO.into_iter().filter(|z| *z > zero));
    for zw in strides {
        for a in TURN_YAW {
            let set = OmniSettings {
                turn_yaw: a,
                turn_stride_zero: Some(zw),
                ..unit
            };
            let Some((left, right)) = both_ways(measure, "turn_yaw", a, set, 2, MIN_TURN) else {
                continue;
            };
            let rate = left.achieved[2].abs().min(right.achieved[2].abs());
            let slower = if left.achieved[2].abs() == rate {
                left
            } else {
                right
            };
            let sign = slower.achieved[2].signum();
            let ccw = Trial {
                value: a * left.achieved[2].signum(),
                achieved: slower.achieved.map(|v| v * sign),
                ..slower
            };
            if yaw.is_none_or(|(_, r)| rate > r) {
                yaw = Some((ccw, rate));
            }
            break;
        }
    }
    yaw.map(|(t, _)| t)
}

/// A turning term's value signed so that +1 turns counter-clockwise.
fn turn_sign(t: &Trial) -> f64 {
    t.value * t.achieved[2].signum()
}

/// Turning at speed: the in-place terms may turn a walk at full stride another way (the T1's hip
/// yaw turns it the wrong way there), so a robot that turns in place by hip yaw (`yaw`) turns at
/// speed by a differential stride, blended between the two with the stride. A probe of 0.05
/// gives its rate per unit (less the straight walk's own drift, `fwd`); the candidates aim at
/// the in-place rate, then at a half, a quarter and an eighth of it, then the probe's: the first
/// whose trials all stay up either way and turn the right way (turning left faster than turning
/// right); 0 when none does.
fn turn_stride_fast(measure: &mut Measure, unit: OmniSettings, yaw: &Trial, fwd: &Trial) -> f64 {
    let at_speed = |k: f64| OmniSettings {
        turn_yaw: turn_sign(yaw),
        turn_stride_zero: yaw.stride,
        turn_stride_fast: Some(k),
        ..unit
    };
    let probe = measure(
        "turn_fast",
        0.05,
        at_speed(0.05),
        Command::from_array([1.0, 0.0, 1.0]),
    );
    let per_unit = probe.achieved[2] - fwd.achieved[2];
    if probe.falls > 0 || per_unit.abs() < 1e-3 {
        return 0.0;
    }
    let aim = (0.05 * yaw.achieved[2].abs() / per_unit).clamp(-1.0, 1.0);
    // Last, the probe's own stride, which stayed up.
    for k in [aim, aim / 2.0, aim / 4.0, aim / 8.0, 0.05f64.copysign(aim)] {
        let mut turn = |w: f64| {
            let t = measure(
                "turn_fast",
                k,
                at_speed(k),
                Command::from_array([1.0, 0.0, w]),
            );
            (t.falls == 0).then_some(t.achieved[2])
        };
        if let Some(left) = turn(1.0)
            && let Some(right) = turn(-1.0)
            && left > right + 0.02
        {
            return k;
        }
    }
    0.0
}

/// What the stages measured, from which the walk's settings follow.
struct Terms {
    fwd: Trial,
    /// A learned fast walk's measurement (term "fast_walk").
    fast: Option<Trial>,
    zero: f64,
    forward_speeds: Option<[f64; 3]>,
    back: Option<Trial>,
    backward_speeds: Option<[f64; 3]>,
    side: Option<Trial>,
    sideways_speeds: Option<[f64; 3]>,
    /// Turning in place: by hip yaw (term "turn_yaw") or by the differential stride ("turn").
    turn: Option<Trial>,
    turn_stride_fast: Option<f64>,
    heading_gain: Option<f64>,
    combined: Option<f64>,
    /// The sidestep term's ankle share (`--sidestep-ankle`, 1 by default).
    lateral_ankle: f64,
    /// The accelerations of the sideways command (None: a learned sideways walk's
    /// [`SIDEWAYS_ACCEL`], the sidestep term's whole range in a second), the learned backward
    /// walk and turning (shares of their ranges per second).
    accel: (Option<f64>, f64, f64),
}

impl Terms {
    /// The omni settings: a term whose every candidate fell is absent, its range 0 (the walk
    /// refuses such commands).
    fn settings(&self, yaw_roll: [[f64; 2]; 2]) -> OmniSettings {
        let yaw = self.turn.filter(|t| t.term == "turn_yaw");
        let turning = with_turning(unit_settings(yaw_roll), self.turn);
        let straight = self.fwd.achieved[0];
        let range = Range {
            forward: self.fast.map_or(straight, |t| t.achieved[0]),
            backward: self.back.map_or(0.0, |t| -t.achieved[0]),
            lateral: self.side.map_or(0.0, |t| t.achieved[1].abs()),
            turn: self.turn.map_or(0.0, |t| t.achieved[2].abs()),
        };
        let or_one = |v: f64| if v > 0.0 { v } else { 1.0 };
        let learned_sideways = self.side.is_some_and(|t| t.term == "sideways");
        // The sidestep term, when it was measured (a learned sideways walk replaces it).
        let sidestep = self.side.filter(|t| t.term == "lateral");
        let lateral_share = self.accel.0.unwrap_or(if learned_sideways {
            SIDEWAYS_ACCEL
        } else {
            1.0
        });
        OmniSettings {
            range,
            straight_speed: self.fast.map(|_| straight),
            stride_zero: self.zero,
            forward_speeds: self.forward_speeds,
            backward_speeds: self.backward_speeds,
            sideways_speeds: self.sideways_speeds,
            // Without a backward command (or with a backward walk, which steps in place
            // beneath it) the stride never goes below stepping in place.
            backward_stride: self
                .back
                .filter(|t| t.term == "backward")
                .map_or(-self.zero, |t| t.value),
            lateral_roll: sidestep.map_or(0.0, |t| t.value * t.achieved[1].signum()),
            turn_stride: turning.turn_stride,
            turn_yaw: turning.turn_yaw,
            turn_stride_zero: turning.turn_stride_zero,
            turn_stride_fast: self.turn_stride_fast,
            yaw_roll: if yaw.is_some() {
                yaw_roll
            } else {
                [[0.0; 2]; 2]
            },
            // Sideways by the sidestep term: the whole range in a second unless
            // `--sideways-accel` says; turning at `--turn-accel` (by default the whole range in
            // a second); forward and back in four (a fast walk that stops in a second falls:
            // measured on the Nao, courses/mixed.toml fell 10 of 10 from 0.41 m/s with
            // 0.81 m/s², 0 of 6 with 0.2 m/s²). A learned sideways walk steps as fast as a forward one, and stops as
            // slowly: the T1's, stopping from 0.3 m/s in a second, fell in 4 of 5 trials, in
            // four seconds in none.
            accel: [
                straight / 4.0,
                or_one(range.lateral * lateral_share),
                or_one(range.turn * self.accel.2),
            ],
            backward_accel: self
                .back
                .filter(|t| t.term == "backward_walk")
                .map(|_| range.backward * self.accel.1),
            heading_gain: self.heading_gain,
            combined: self.combined,
            lateral_ankle: sidestep.map_or(1.0, |_| self.lateral_ankle),
        }
    }
}

/// The optional flags of `config` as `omni learn` takes them (" --name value" each set).
fn optional_flags(config: &LearnConfig) -> String {
    let num = |v: Option<f64>| v.map(|v| v.to_string());
    [
        ("sideways", config.sideways.clone()),
        ("backward", config.backward.clone()),
        ("fast", config.fast.clone()),
        ("heading-gain", num(config.heading_gain)),
        ("sideways-accel", num(config.sideways_accel)),
        ("backward-accel", num(config.backward_accel)),
        ("turn-accel", num(config.turn_accel)),
        ("sidestep-ankle", num(config.sidestep_ankle)),
        ("combined", num(config.combined)),
    ]
    .into_iter()
    .filter_map(|(name, v)| v.map(|v| format!(" --{name} {v}")))
    .collect()
}

/// Learns an omni walk; `progress` hears of each candidate measured, and whether it was read
/// back from `earlier` (the candidates of an interrupted run, in order: each is used while it is
/// the candidate asked for next) rather than measured.
pub fn learn(
    config: &LearnConfig,
    earlier: &[Measured],
    mut progress: impl FnMut(&Trial, bool),
) -> Result<(OmniFile, Vec<Trial>)> {
    config.check()?;
    let robot = Arc::new(load_robot(&config.robot)?);
    let walk_name = config
        .walk
        .clone()
        .unwrap_or_else(|| format!("learned:{}", robot.name()));
    let base = load_gait(&walk_name)?;
    let sideways = config.sideways.as_deref().map(load_gait).transpose()?;
    let backward = config.backward.as_deref().map(load_gait).transpose()?;
    let fast = config.fast.as_deref().map(load_gait).transpose()?;
    let ev = Evaluator::new(
        robot.clone(),
        config.protocol.resolve_commanded("omni learn")?,
        config.threads,
    );
    // Turning by hip yaw keeps the soles in place and level by the rolls the kinematics give
    // (a robot that would need rolls larger than an omni file takes turns by the differential
    // stride instead).
    let mut scratch = sim::mujoco_rs::prelude::MjData::new(&robot.model);
    let yaw_roll = robot
        .yaw_roll(&mut scratch, &base.gait().initial_posture())
        .filter(|c| {
            c.iter()
                .flatten()
                .all(|v| v.abs() <= gait::omni::MAX_YAW_ROLL)
        });
    let unit = OmniSettings {
        heading_gain: config.heading_gain,
        ..unit_settings(yaw_roll.unwrap_or_default())
    };
    let mut trials = Vec::new();
    let mut replaying = true;
    let mut measure = |term: &'static str, value: f64, settings: OmniSettings, c: Command| {
        let stride = settings.turn_stride_zero;
        if replaying
            && let Some(m) = earlier.get(trials.len())
            && m.term == term
            && m.value == value
            && m.stride == stride
        {
            let t = Trial {
                term,
                value,
                achieved: m.achieved,
                falls: m.falls,
                stride,
            };
            progress(&t, true);
            trials.push(t);
            return t;
        }
        replaying = false;
        let walk = OmniWalk {
            gait: base.gait(),
            settings,
            sideways: sideways.as_ref().map(|w| w.gait()),
            backward: backward.as_ref().map(|w| w.gait()),
            fast: fast.as_ref().map(|w| w.gait()),
        };
        let steps = [Step::Drive {
            command: c,
            seconds: config.seconds,
        }];
        let res = ev.course(&walk, &steps, &GoTo::default(), config.trials, config.seed);
        let up: Vec<[f64; 3]> = res
            .iter()
            .filter(|(r, _)| r.completed)
            .filter_map(|(r, _)| r.steps.first().and_then(|s| s.achieved))
            .collect();
        let n = up.len().max(1) as f64;
        let achieved = [0, 1, 2].map(|k| up.iter().map(|a| a[k]).sum::<f64>() / n);
        let t = Trial {
            term,
            value,
            achieved,
            falls: res.len() - up.len(),
            stride,
        };
        progress(&t, false);
        trials.push(t);
        t
    };
    let fwd = measure("forward", 1.0, unit, Command::from_array([1.0, 0.0, 0.0]));
    if fwd.falls > 0 || fwd.achieved[0] <= 0.0 {
        bail!(
            "{walk_name} does not walk forward steadily on {} ({} of {} trials fell, {:.3} m/s): \
             an omni walk needs a straight walk that does",
            robot.name(),
            fwd.falls,
            config.trials,
            fwd.achieved[0]
        );
    }
    let Some(zero) = stride_zero(&mut measure, unit, &fwd) else {
        bail!(
            "{walk_name} on {}: stepping in place falls at every stride tried ({:?}, {} trials each)",
            robot.name(),
            STEPPING,
            config.trials
        );
    };
    let unit = OmniSettings {
        stride_zero: zero,
        ..unit
    };
    let forward_speeds = forward_speeds(&mut measure, unit);
    let fast_trial = config
        .fast
        .as_deref()
        .map(|name| fast_walk(&mut measure, unit, &fwd, name))
        .transpose()?;
    let back = match &config.backward {
        Some(name) => Some(backward_walk(&mut measure, unit, name)?),
        None => largest(
            &mut measure,
            unit,
            "backward",
            &BACKWARD,
            |s, b| OmniSettings {
                backward_stride: b,
                ..s
            },
            [-1.0, 0.0, 0.0],
            |t| t.achieved[0] < 0.0,
        ),
    };
    let backward_speeds = config
        .backward
        .as_ref()
        .and_then(|_| backward_speeds(&mut measure, unit));
    let side_walk = config
        .sideways
        .as_deref()
        .map(|name| sideways_walk(&mut measure, unit, name))
        .transpose()?;
    let sideways_speeds = config
        .sideways
        .as_ref()
        .and_then(|_| sideways_speeds(&mut measure, unit));
    // Turning: by hip yaw where the robot has hip yaw joints, else (or when every amplitude
    // falls) by the differential stride.
    let yaw = yaw_roll.and_then(|_| turn_by_yaw(&mut measure, unit, zero));
    let turn = yaw.or_else(|| {
        largest(
            &mut measure,
            unit,
            "turn",
            &TURN,
            |s, k| OmniSettings {
                turn_stride: k,
                ..s
            },
            [0.0, 0.0, 1.0],
            |t| t.achieved[2].abs() > 0.02,
        )
    });
    let turn_stride_fast = yaw.map(|y| turn_stride_fast(&mut measure, unit, &y, &fwd));
    // The sidestep term after turning: its hip roll turns the robot as it steps (the K1 by
    // ±0.3 rad/s, the Nao by 0.2), so heading hold (`--heading-gain`) turns against that, by
    // the turning just measured, while its candidates are measured, as it will when the walk
    // plays. (A learned sideways walk, measured before turning, holds its heading itself.)
    let lateral_ankle = config.sidestep_ankle.unwrap_or(1.0);
    let side = side_walk.or_else(|| {
        let unit = OmniSettings {
            lateral_ankle,
            ..with_turning(unit, turn)
        };
        sidestep(&mut measure, unit, config.sideways_accel)
    });
    let terms = Terms {
        fwd,
        fast: fast_trial,
        zero,
        forward_speeds,
        back,
        backward_speeds,
        side,
        sideways_speeds,
        turn,
        turn_stride_fast,
        heading_gain: config.heading_gain,
        combined: config.combined,
        lateral_ankle,
        accel: (
            config.sideways_accel,
            config.backward_accel.unwrap_or(BACKWARD_ACCEL),
            config.turn_accel.unwrap_or(TURN_ACCEL),
        ),
    };
    let settings = terms.settings(unit.yaw_roll);
    settings.check().map_err(anyhow::Error::msg)?;
    let file = OmniFile {
        walk: base,
        omni: settings,
        sideways,
        backward,
        fast,
        description: Some(format!(
            "omni walk of {} on {}: measured by tfswalk omni learn",
            walk_name,
            robot.name()
        )),
        provenance: Some(serde_json::json!({
            "command": format!(
                "tfswalk omni learn --robot {} --walk {walk_name}{} --trials {} --seconds {} --seed {}{}",
                config.robot,
                optional_flags(config),
                config.trials,
                config.seconds,
                config.seed,
                config.protocol.flags()
            ),
            "commit": crate::commit(),
            "config": config,
            "measured": trials,
        })),
    };
    Ok((file, trials))
}
