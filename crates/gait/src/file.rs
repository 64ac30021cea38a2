//! Gait files (JSON): a model, its parameters by name with units, and optional transfer
//! adjustments. Reading is strict: a missing, unknown or non-numeric field is an error naming it.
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
use serde_json::{Map, Value, json};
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
    /// Steps (half-periods) of the start-up amplitude ramp (`"startup": {"ramp_steps": N}`); the
    /// paper's 3 when absent. Part of the walk: it is what a robot plays from standing.
    pub ramp_steps: f64,
    /// Free text.
    pub description: Option<String>,
    /// Where the walk came from (command, seed, commit …), free-form JSON.
    pub provenance: Option<Value>,
}

const TOP_FIELDS: [&str; 10] = [
    "model",
    "parameters",
    "units",
    "knee",
    "space",
    "transfer",
    "heading_hold",
    "startup",
    "description",
    "provenance",
];

fn number(map: &Map<String, Value>, key: &str, field: &str) -> Result<f64, GaitFileError> {
    match map.get(key) {
        None => Err(GaitFileError::Missing(field.into())),
        Some(v) => v
            .as_f64()
            .ok_or_else(|| GaitFileError::NotNumber(field.into())),
    }
}

fn string<'a>(v: &'a Value, field: &str) -> Result<&'a str, GaitFileError> {
    v.as_str().ok_or_else(|| GaitFileError::Invalid {
        field: field.into(),
        msg: "expected a string".into(),
    })
}

fn object<'a>(v: &'a Value, field: &str) -> Result<&'a Map<String, Value>, GaitFileError> {
    v.as_object().ok_or_else(|| GaitFileError::Invalid {
        field: field.into(),
        msg: "expected an object".into(),
    })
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
        g.startup.ramp_steps = self.ramp_steps;
        g
    }

    /// The search space named in the file, if any and known.
    pub fn search_space(&self) -> Option<SearchSpace> {
        self.space.as_deref().and_then(SearchSpace::named)
    }

    /// Parses a gait file from JSON text.
    pub fn from_json(text: &str) -> Result<GaitFile, GaitFileError> {
        let v: Value =
            serde_json::from_str(text).map_err(|e| GaitFileError::Json(e.to_string()))?;
        let top = object(&v, "(top level)")?;
        if let Some(k) = top.keys().find(|k| !TOP_FIELDS.contains(&k.as_str())) {
            return Err(GaitFileError::Unknown(k.clone()));
        }
        let model: Model = string(
            top.get("model")
                .ok_or_else(|| GaitFileError::Missing("model".into()))?,
            "model",
        )?
        .parse()
        .map_err(|msg| GaitFileError::Invalid {
            field: "model".into(),
            msg,
        })?;
        let pmap = object(
            top.get("parameters")
                .ok_or_else(|| GaitFileError::Missing("parameters".into()))?,
            "parameters",
        )?;
        if let Some(k) = pmap
            .keys()
            .find(|k| Param::from_name(k).is_none_or(|p| !model.params().contains(&p)))
        {
            return Err(GaitFileError::Unknown(format!("parameters.{k}")));
        }
        let mut params = Params::default();
        for p in model.params() {
            params.set(
                *p,
                number(pmap, p.name(), &format!("parameters.{}", p.name()))?,
            );
        }
        if let Some(units) = top.get("units") {
            let units = object(units, "units")?;
            for (k, u) in units {
                let p = Param::from_name(k)
                    .filter(|p| model.params().contains(p))
                    .ok_or_else(|| GaitFileError::Unknown(format!("units.{k}")))?;
                let u = string(u, &format!("units.{k}"))?;
                if u != p.unit() {
                    return Err(GaitFileError::Invalid {
                        field: format!("units.{k}"),
                        msg: format!("unit '{u}' is not supported (expected '{}')", p.unit()),
                    });
                }
            }
        }
        let knee = match top.get("knee") {
            None => KneeVariant::Paper,
            Some(k) => string(k, "knee")?
                .parse()
                .map_err(|msg| GaitFileError::Invalid {
                    field: "knee".into(),
                    msg,
                })?,
        };
        let space = match top.get("space") {
            None => None,
            Some(s) => {
                let s = string(s, "space")?;
                if SearchSpace::named(s).is_none() {
                    return Err(GaitFileError::Invalid {
                        field: "space".into(),
                        msg: format!("unknown search space '{s}' (expected table1 or table9)"),
                    });
                }
                Some(s.to_string())
            }
        };
        let mut transfer = Transfer::default();
        if let Some(t) = top.get("transfer") {
            let t = object(t, "transfer")?;
            if let Some(k) = t
                .keys()
                .find(|k| !["amplitude_scale", "period"].contains(&k.as_str()))
            {
                return Err(GaitFileError::Unknown(format!("transfer.{k}")));
            }
            if t.contains_key("amplitude_scale") {
                transfer.amplitude_scale =
                    number(t, "amplitude_scale", "transfer.amplitude_scale")?;
            }
            if t.contains_key("period") {
                transfer.period = Some(number(t, "period", "transfer.period")?);
            }
        }
        let heading = match top.get("heading_hold") {
            None => None,
            Some(h) => {
                let h = object(h, "heading_hold")?;
                if let Some(k) = h.keys().find(|k| k.as_str() != "gain") {
                    return Err(GaitFileError::Unknown(format!("heading_hold.{k}")));
                }
                Some(HeadingHold {
                    gain: number(h, "gain", "heading_hold.gain")?,
                })
            }
        };
        let mut ramp_steps = PAPER_RAMP_STEPS;
        if let Some(st) = top.get("startup") {
            let st = object(st, "startup")?;
            if let Some(k) = st.keys().find(|k| k.as_str() != "ramp_steps") {
                return Err(GaitFileError::Unknown(format!("startup.{k}")));
            }
            ramp_steps = number(st, "ramp_steps", "startup.ramp_steps")?;
        }
        let description = top
            .get("description")
            .map(|d| string(d, "description").map(str::to_string))
            .transpose()?;
        let gf = GaitFile {
            model,
            params,
            knee,
            space,
            transfer,
            heading,
            ramp_steps,
            description,
            provenance: top.get("provenance").cloned(),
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

    /// The file as JSON.
    pub fn to_json(&self) -> Value {
        let mut params = Map::new();
        let mut units = Map::new();
        for p in self.model.params() {
            params.insert(p.name().into(), json!(self.params.get(*p)));
            units.insert(p.name().into(), json!(p.unit()));
        }
        let mut top = Map::new();
        top.insert("model".into(), json!(self.model.name()));
        top.insert("parameters".into(), Value::Object(params));
        top.insert("units".into(), Value::Object(units));
        top.insert(
            "knee".into(),
            json!(match self.knee {
                KneeVariant::Paper => "paper",
                KneeVariant::Smooth => "smooth",
            }),
        );
        if let Some(s) = &self.space {
            top.insert("space".into(), json!(s));
        }
        if !self.transfer.is_identity() {
            let mut t = Map::new();
            t.insert(
                "amplitude_scale".into(),
                json!(self.transfer.amplitude_scale),
            );
            if let Some(p) = self.transfer.period {
                t.insert("period".into(), json!(p));
            }
            top.insert("transfer".into(), Value::Object(t));
        }
        if let Some(h) = self.heading {
            top.insert("heading_hold".into(), json!({ "gain": h.gain }));
        }
        if self.ramp_steps != PAPER_RAMP_STEPS {
            top.insert("startup".into(), json!({ "ramp_steps": self.ramp_steps }));
        }
        if let Some(d) = &self.description {
            top.insert("description".into(), json!(d));
        }
        if let Some(p) = &self.provenance {
            top.insert("provenance".into(), p.clone());
        }
        Value::Object(top)
    }

    /// Reads a gait file; errors name the file.
    pub fn load(path: &Path) -> Result<GaitFile, GaitFileError> {
        let text = std::fs::read_to_string(path).map_err(|source| GaitFileError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_json(&text)
    }

    /// Writes the file atomically (temporary file, then rename).
    pub fn save(&self, path: &Path) -> Result<(), GaitFileError> {
        let text = serde_json::to_string_pretty(&self.to_json()).expect("JSON values serialize");
        let tmp = path.with_extension("json.tmp");
        let io = |source| GaitFileError::Io {
            path: path.display().to_string(),
            source,
        };
        std::fs::write(&tmp, text + "\n").map_err(io)?;
        std::fs::rename(&tmp, path).map_err(io)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset;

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
        g.ramp_steps = 6.0;
        g.description = Some("test".into());
        g.provenance = Some(json!({"seed": 3}));
        let back = GaitFile::from_json(&g.to_json().to_string()).unwrap();
        assert_eq!(back, g);
        assert_eq!(back.gait().heading, Some(HeadingHold { gain: 1.5 }));
        assert_eq!(back.gait().startup.ramp_steps, 6.0);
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
