//! Gait files (JSON): a model, its parameters by name with units, and optional transfer
//! adjustments. Read and written through serde; reading is strict: a missing, unknown or
//! non-numeric field is an error naming its path.
//!
//! ```json
//! {
//!   "model": "cm",
//!   "parameters": { "Oh": -0.87, "A": 0.51, "B": 0.7, "Ok": 1.23, "C": 0.46, "tau": 0.34,
//!                   "T": 0.38, "Dp": 0.54, "Dm": 0.39, "E": 0.05 },
//!   "units": { "Oh": "rad", "tau": "1", "T": "s", "...": "..." },
//!   "knee": "paper",
//!   "space": "table1",
//!   "transfer": { "amplitude_scale": 0.6, "period": 0.45 },
//!   "startup": { "ramp_steps": 6 },
//!   "description": "free text",
//!   "provenance": { "command": "...", "seed": 1, "commit": "..." }
//! }
//! ```
//! `units`, `knee`, `space`, `transfer`, `startup`, `description` and `provenance` are optional;
//! without `startup` the amplitudes rise over the paper's 3 steps.

use crate::model::{Model, Param, Params};
use crate::space::SearchSpace;
use crate::steer::HeadingHold;
use crate::tfs::{Gait, KneeVariant, PAPER_RAMP_STEPS};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;
use thiserror::Error;

/// Why a gait file could not be read or written.
#[derive(Debug, Error)]
pub enum GaitFileError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The text is not JSON.
    #[error("not valid JSON: {0}")]
    Json(String),
    /// A required field is absent.
    #[error("missing field '{0}'")]
    Missing(String),
    /// A field this format does not have.
    #[error("unknown field '{0}'")]
    Unknown(String),
    /// A field that must be a number is not.
    #[error("field '{0}' is not a number")]
    NotNumber(String),
    /// A field has a value of the wrong kind or out of range.
    #[error("field '{field}': {msg}")]
    Invalid {
        /// The field.
        field: String,
        /// What is wrong.
        msg: String,
    },
}

/// Adjustments made when a walk is carried to another domain (the paper scaled the real robot's
/// amplitudes to 60% and tuned the period by hand).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transfer {
    /// Multiplies every amplitude (A, B, C, D+, D−, E and XM's terms). 1 = unchanged.
    pub amplitude_scale: f64,
    /// Replaces the period T when set (s).
    pub period: Option<f64>,
}

impl Default for Transfer {
    fn default() -> Self {
        Transfer {
            amplitude_scale: 1.0,
            period: None,
        }
    }
}

impl Transfer {
    /// Whether this changes nothing.
    pub fn is_identity(&self) -> bool {
        self.amplitude_scale == 1.0 && self.period.is_none()
    }

    /// The parameters after the adjustment.
    pub fn apply(&self, p: &Params) -> Params {
        let mut out = p.scale_amplitudes(self.amplitude_scale);
        if let Some(t) = self.period {
            out.set(Param::T, t);
        }
        out
    }
}

/// A walk as stored on disk.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitFile {
    /// The walking model.
    pub model: Model,
    /// The nominal parameters (before any transfer adjustment).
    pub params: Params,
    /// The knee equation.
    pub knee: KneeVariant,
    /// The search space the parameters belong to (`table1`, `table9`), if known.
    pub space: Option<String>,
    /// Transfer adjustments.
    pub transfer: Transfer,
    /// Closed-loop heading hold (`"heading_hold": {"gain": K}`); absent: open-loop, as the paper.
    pub heading: Option<HeadingHold>,
    /// Balance feedback (`"balance": {"ankle_pitch": [kp, kd], …}`, [`crate::balance`]); absent:
    /// none, as the paper.
    pub balance: Option<crate::balance::Balance>,
    /// Step timing from foot contact (`"step_timing": {"gain": …}`, [`crate::timing`]); absent:
    /// none, as the paper.
    pub timing: Option<crate::timing::StepTiming>,
    /// The speed servo (`"speed_servo": {"speed": …, "gain": …}`, [`crate::pace`]); absent:
    /// none, as the paper.
    pub pace: Option<crate::pace::SpeedServo>,
    /// The sidestep term (`"sidestep": {"roll": …}`, [`crate::sidestep`]); absent: none, as the
    /// paper.
    pub sidestep: Option<crate::sidestep::Sidestep>,
    /// Steps (half-periods) of the start-up amplitude ramp (`"startup": {"ramp_steps": N}`); the
    /// paper's 3 when absent. Part of the walk: it is what a robot plays from standing.
    pub ramp_steps: f64,
    /// Free text.
    pub description: Option<String>,
    /// Where the walk came from (command, seed, commit …), free-form JSON.
    pub provenance: Option<Value>,
}

/// The file as it is on disk: what serde reads (unknown fields refused) and writes.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Wire {
    #[serde(deserialize_with = "from_name")]
    model: Model,
    parameters: BTreeMap<String, f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    units: Option<BTreeMap<String, String>>,
    #[serde(default, deserialize_with = "from_name")]
    knee: KneeVariant,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    space: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    transfer: Option<WireTransfer>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    heading_hold: Option<HeadingHold>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    balance: Option<crate::balance::Balance>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    step_timing: Option<crate::timing::StepTiming>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    speed_servo: Option<crate::pace::SpeedServo>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sidestep: Option<crate::sidestep::Sidestep>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    startup: Option<WireStartup>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    description: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    provenance: Option<Value>,
}

/// A model or knee by its name as [`std::str::FromStr`] reads it (case-insensitive: "AM", "am").
fn from_name<'de, D, T>(d: D) -> Result<T, D::Error>
where
    D: serde::Deserializer<'de>,
    T: std::str::FromStr<Err = String>,
{
    let name = String::deserialize(d)?;
    name.parse().map_err(serde::de::Error::custom)
}

fn unit_scale() -> f64 {
    1.0
}

/// `"transfer"` on disk.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct WireTransfer {
    #[serde(default = "unit_scale")]
    amplitude_scale: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    period: Option<f64>,
}

/// `"startup"` on disk.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct WireStartup {
    ramp_steps: f64,
}

/// The quoted name in a serde message such as "unknown field `x`, expected …".
fn quoted<'a>(msg: &'a str, prefix: &str) -> Option<&'a str> {
    msg.strip_prefix(prefix)?
        .strip_prefix('`')?
        .split('`')
        .next()
}

/// A serde error at `path` (serde_path_to_error's dotted path) as the error naming that field.
fn field_error(path: &str, e: &serde_json::Error) -> GaitFileError {
    if e.is_syntax() || e.is_eof() {
        return GaitFileError::Json(e.to_string());
    }
    let full = e.to_string();
    let msg = full.split(" at line ").next().unwrap_or(&full).to_string();
    let top = path.is_empty() || path == ".";
    let join = |name: &str| {
        if top {
            name.to_string()
        } else if path == name || path.ends_with(&format!(".{name}")) {
            path.to_string()
        } else {
            format!("{path}.{name}")
        }
    };
    if let Some(name) = quoted(&msg, "missing field ") {
        GaitFileError::Missing(join(name))
    } else if let Some(name) = quoted(&msg, "unknown field ") {
        GaitFileError::Unknown(join(name))
    } else if msg.starts_with("invalid type") && msg.ends_with("expected f64") {
        GaitFileError::NotNumber(path.to_string())
    } else {
        GaitFileError::Invalid {
            field: if top {
                "(top level)".into()
            } else {
                path.to_string()
            },
            msg,
        }
    }
}

impl GaitFile {
    /// A gait file for `model` with nominal parameters and nothing else.
    pub fn new(model: Model, params: Params) -> GaitFile {
        GaitFile {
            model,
            params,
            knee: KneeVariant::Paper,
            space: None,
            transfer: Transfer::default(),
            heading: None,
            balance: None,
            timing: None,
            pace: None,
            sidestep: None,
            ramp_steps: PAPER_RAMP_STEPS,
            description: None,
            provenance: None,
        }
    }

    /// The walk to play: the parameters with the transfer adjustments applied.
    pub fn gait(&self) -> Gait {
        let mut g = Gait::new(self.model, self.transfer.apply(&self.params));
        g.knee = self.knee;
        g.heading = self.heading;
        g.balance = self.balance;
        g.timing = self.timing;
        g.pace = self.pace;
        g.sidestep = self.sidestep;
        g.startup.ramp_steps = self.ramp_steps;
        g
    }

    /// The search space named in the file, if any and known.
    pub fn search_space(&self) -> Option<SearchSpace> {
        self.space.as_deref().and_then(SearchSpace::named)
    }

    /// Parses a gait file from JSON text: serde with unknown fields refused, then the checks
    /// serde cannot make (the model's own parameters, units, a known space, [`GaitFile::check`]).
    /// Every error names the field's path (`parameters.tau`, `startup.ramp_steps`, …).
    pub fn from_json(text: &str) -> Result<GaitFile, GaitFileError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let wire: Wire = serde_path_to_error::deserialize(de)
            .map_err(|e| field_error(&e.path().to_string(), e.inner()))?;
        let model = wire.model;
        if let Some(k) = wire
            .parameters
            .keys()
            .find(|k| Param::from_name(k).is_none_or(|p| !model.params().contains(&p)))
        {
            return Err(GaitFileError::Unknown(format!("parameters.{k}")));
        }
        let mut params = Params::default();
        for p in model.params() {
            let v = wire
                .parameters
                .get(p.name())
                .ok_or_else(|| GaitFileError::Missing(format!("parameters.{}", p.name())))?;
            params.set(*p, *v);
        }
        for (k, u) in wire.units.iter().flatten() {
            let p = Param::from_name(k)
                .filter(|p| model.params().contains(p))
                .ok_or_else(|| GaitFileError::Unknown(format!("units.{k}")))?;
            if u != p.unit() {
                return Err(GaitFileError::Invalid {
                    field: format!("units.{k}"),
                    msg: format!("unit '{u}' is not supported (expected '{}')", p.unit()),
                });
            }
        }
        if let Some(s) = &wire.space
            && SearchSpace::named(s).is_none()
        {
            return Err(GaitFileError::Invalid {
                field: "space".into(),
                msg: format!("unknown search space '{s}' (expected table1 or table9)"),
            });
        }
        let transfer = wire.transfer.map_or_else(Transfer::default, |t| Transfer {
            amplitude_scale: t.amplitude_scale,
            period: t.period,
        });
        let gf = GaitFile {
            model,
            params,
            knee: wire.knee,
            space: wire.space,
            transfer,
            heading: wire.heading_hold,
            balance: wire.balance,
            timing: wire.step_timing,
            pace: wire.speed_servo,
            sidestep: wire.sidestep,
            ramp_steps: wire.startup.map_or(PAPER_RAMP_STEPS, |s| s.ramp_steps),
            description: wire.description,
            provenance: wire.provenance,
        };
        gf.check()?;
        Ok(gf)
    }

    /// Checks the values that make a walk playable: a positive period, τ in [0, 1], a non-negative
    /// amplitude scale, a non-negative ramp, and, where the file names a search space, every
    /// parameter inside it.
    pub fn check(&self) -> Result<(), GaitFileError> {
        let bad = |field: &str, msg: String| {
            Err(GaitFileError::Invalid {
                field: field.into(),
                msg,
            })
        };
        let period = self.params.get(Param::T);
        if !(period.is_finite() && period > 0.0) {
            return bad(
                "parameters.T",
                format!("period must be positive, got {period}"),
            );
        }
        let tau = self.params.get(Param::Tau);
        if !(0.0..=1.0).contains(&tau) {
            return bad(
                "parameters.tau",
                format!("tau must lie in [0, 1], got {tau}"),
            );
        }
        let s = self.transfer.amplitude_scale;
        if !(s.is_finite() && s >= 0.0) {
            return bad(
                "transfer.amplitude_scale",
                format!("must be a non-negative number, got {s}"),
            );
        }
        if let Some(t) = self.transfer.period
            && !(t.is_finite() && t > 0.0)
        {
            return bad("transfer.period", format!("must be positive, got {t}"));
        }
        if let Some(h) = self.heading
            && !h.gain.is_finite()
        {
            return bad(
                "heading_hold.gain",
                format!("must be a finite number, got {}", h.gain),
            );
        }
        let feedback = [
            self.balance.map(|b| b.check()),
            self.timing.map(|t| t.check()),
            self.pace.map(|p| p.check()),
            self.sidestep.map(|s| s.check()),
        ];
        if let Some(Err(e)) = feedback.into_iter().flatten().find(Result::is_err) {
            let (field, msg) = e.split_once(" = ").unwrap_or((&e, ""));
            return bad(field, msg.to_string());
        }
        if !(self.ramp_steps.is_finite() && self.ramp_steps >= 0.0) {
            return bad(
                "startup.ramp_steps",
                format!(
                    "must be a non-negative number of steps (the paper's 3), got {}",
                    self.ramp_steps
                ),
            );
        }
        if let Some(space) = self.search_space() {
            space
                .validate_params(self.model, &self.params)
                .map_err(|e| GaitFileError::Invalid {
                    field: "parameters".into(),
                    msg: e.to_string(),
                })?;
        }
        Ok(())
    }

    /// The file as JSON (what [`GaitFile::save`] writes).
    pub fn to_json(&self) -> Value {
        let ps = self.model.params();
        let wire = Wire {
            model: self.model,
            parameters: ps
                .iter()
                .map(|p| (p.name().into(), self.params.get(*p)))
                .collect(),
            units: Some(
                ps.iter()
                    .map(|p| (p.name().into(), p.unit().into()))
                    .collect(),
            ),
            knee: self.knee,
            space: self.space.clone(),
            transfer: (!self.transfer.is_identity()).then_some(WireTransfer {
                amplitude_scale: self.transfer.amplitude_scale,
                period: self.transfer.period,
            }),
            heading_hold: self.heading,
            balance: self.balance,
            step_timing: self.timing,
            speed_servo: self.pace,
            sidestep: self.sidestep,
            startup: (self.ramp_steps != PAPER_RAMP_STEPS).then_some(WireStartup {
                ramp_steps: self.ramp_steps,
            }),
            description: self.description.clone(),
            provenance: self.provenance.clone(),
        };
        serde_json::to_value(wire).expect("gait files serialize")
    }

    /// Reads a gait file; errors name the file.
    pub fn load(path: &Path) -> Result<GaitFile, GaitFileError> {
        let text = std::fs::read_to_string(path).map_err(|source| GaitFileError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_json(&text)
    }

    /// Writes the file atomically ([`atomic_file::write`]).
    pub fn save(&self, path: &Path) -> Result<(), GaitFileError> {
        let text = serde_json::to_string_pretty(&self.to_json()).expect("JSON values serialize");
        atomic_file::write(path, (text + "\n").as_bytes()).map_err(|source| GaitFileError::Io {
            path: path.display().to_string(),
            source,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset;
    use serde_json::json;

    fn base() -> Value {
        preset("paper:robonova-cm-pso").unwrap().to_json()
    }

    fn err(v: Value) -> String {
        GaitFile::from_json(&v.to_string()).unwrap_err().to_string()
    }

    #[test]
    fn round_trip_keeps_everything() {
        let mut g = preset("paper:nao-cm-pso").unwrap();
        g.transfer = Transfer {
            amplitude_scale: 0.6,
            period: Some(0.25),
        };
        g.knee = KneeVariant::Smooth;
        g.heading = Some(HeadingHold { gain: 1.5 });
        g.balance = Some(crate::Balance {
            ankle_pitch: [0.2, 0.05],
            limit: 0.1,
            ..Default::default()
        });
        g.timing = Some(crate::StepTiming {
            gain: 0.5,
            ..Default::default()
        });
        g.pace = Some(crate::SpeedServo {
            speed: 0.4,
            gain: 0.3,
            ..Default::default()
        });
        g.ramp_steps = 6.0;
        g.description = Some("test".into());
        g.provenance = Some(json!({"seed": 3}));
        let back = GaitFile::from_json(&g.to_json().to_string()).unwrap();
        assert_eq!(back, g);
        assert_eq!(back.gait().timing, g.timing);
        assert_eq!(back.gait().pace, g.pace);
        let mut v = g.to_json();
        v["step_timing"]["gain"] = json!(2.0);
        assert_eq!(
            err(v),
            "field 'step_timing.gain': 2: must be a number in [0, 1] (of the phase error)"
        );
        let mut v = g.to_json();
        v["speed_servo"]["speed"] = json!(-1.0);
        assert!(err(v).starts_with("field 'speed_servo.speed': -1"));
        assert_eq!(back.gait().heading, Some(HeadingHold { gain: 1.5 }));
        assert_eq!(back.gait().startup.ramp_steps, 6.0);
        assert_eq!(back.gait().balance, g.balance);
        let mut v = g.to_json();
        v["balance"]["hip_roll"] = json!([0.1, 99.0]);
        assert_eq!(
            err(v.clone()),
            "field 'balance.hip_roll[1]': 99: must be a number in [-10, 10]"
        );
        v["balance"] = json!({"ankle": [1, 2]});
        assert!(err(v).contains("unknown field 'balance.ankle'"));
        let dir = std::env::temp_dir().join(format!("gaitfile-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("g.json");
        g.save(&path).unwrap();
        assert_eq!(GaitFile::load(&path).unwrap(), g);
        // An XM walk keeps its extra terms.
        g.model = Model::Xm;
        g.params.set(Param::Ps, -0.07);
        g.params.set(Param::Sc, 0.03);
        let back = GaitFile::from_json(&g.to_json().to_string()).unwrap();
        assert_eq!(back, g);
        let e = GaitFile::load(&dir.join("missing.json"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing.json"), "{e}");
    }

    #[test]
    fn transfer_scales_amplitudes_and_overrides_period() {
        let mut g = preset("paper:robonova-am-pso").unwrap();
        g.transfer = Transfer {
            amplitude_scale: 0.6,
            period: Some(0.5),
        };
        let p = g.gait().params;
        assert!((p.get(Param::A) - 0.6 * 0.5).abs() < 1e-12);
        assert!((p.get(Param::Dm) - 0.6 * 0.57).abs() < 1e-12);
        assert_eq!(p.get(Param::Oh), -0.66);
        assert_eq!(p.get(Param::T), 0.5);
    }

    #[test]
    fn every_malformed_field_is_named() {
        let mut v = base();
        v.as_object_mut().unwrap().remove("model");
        assert!(err(v).contains("missing field 'model'"));

        let mut v = base();
        v["parameters"].as_object_mut().unwrap().remove("tau");
        assert!(err(v).contains("missing field 'parameters.tau'"));

        let mut v = base();
        v["parameters"]["Ok"] = json!("1.0");
        assert!(err(v).contains("'parameters.Ok' is not a number"));

        let mut v = base();
        v["parameters"]["Q"] = json!(1.0);
        assert!(err(v).contains("unknown field 'parameters.Q'"));

        let mut v = base();
        v["colour"] = json!("red");
        assert!(err(v).contains("unknown field 'colour'"));

        let mut v = base();
        v["model"] = json!("zm");
        assert!(err(v).contains("field 'model'"));

        // An XM file must give XM's extra terms too.
        let mut v = base();
        v["model"] = json!("xm");
        assert!(err(v).contains("missing field 'parameters.Hc'"));

        let mut v = base();
        v["transfer"] = json!({"amplitude_scale": "big"});
        assert!(err(v).contains("'transfer.amplitude_scale' is not a number"));

        let mut v = base();
        v["startup"] = json!({"ramp": 6});
        assert!(err(v).contains("unknown field 'startup.ramp'"));

        let mut v = base();
        v["startup"] = json!({"ramp_steps": -1.0});
        assert!(err(v).contains("field 'startup.ramp_steps'"));

        let mut v = base();
        v["transfer"] = json!({"scale": 0.5});
        assert!(err(v).contains("unknown field 'transfer.scale'"));

        let mut v = base();
        v["units"]["T"] = json!("ms");
        assert!(err(v).contains("units.T"));

        let mut v = base();
        v["parameters"]["T"] = json!(5.0);
        let e = err(v);
        assert!(e.contains("T = 5") && e.contains("table1"), "{e}");

        let mut v = base();
        v["heading_hold"] = json!({"gain": "high"});
        assert!(err(v).contains("'heading_hold.gain' is not a number"));

        let mut v = base();
        v["heading_hold"] = json!({"gain": 1.0, "filter": 2});
        assert!(err(v).contains("unknown field 'heading_hold.filter'"));

        let mut v = base();
        v["knee"] = json!("wobbly");
        assert!(err(v).contains("field 'knee'"));

        // An SM file may not carry AM's parameters.
        let mut v = preset("paper:robonova-sm-ga").unwrap().to_json();
        v["parameters"]["Dp"] = json!(0.1);
        assert!(err(v).contains("unknown field 'parameters.Dp'"));

        assert!(
            GaitFile::from_json("{not json")
                .unwrap_err()
                .to_string()
                .contains("JSON")
        );
    }
}
