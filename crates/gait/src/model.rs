//! The walking models (SM, AM, CM) and their parameters, in the paper's order and names, and XM,
//! this project's extension of CM with extra Fourier terms (not in the paper; zero terms give CM).

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// One constant of the TFS walk. Names and order follow the paper (SPEC.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Param {
    /// Hip pitch offset Oh (rad).
    Oh,
    /// Hip pitch amplitude on the first half-period, A (rad).
    A,
    /// Hip pitch amplitude on the second half-period, B (rad).
    B,
    /// Knee offset Ok (rad).
    Ok,
    /// Knee amplitude C (rad).
    C,
    /// Knee phase τ = t2/T (dimensionless).
    #[serde(rename = "tau")]
    Tau,
    /// Walking period T (s).
    T,
    /// Shoulder swing amplitude D+ on the second half-period (rad).
    Dp,
    /// Shoulder swing amplitude D− on the first half-period (rad).
    Dm,
    /// Hip roll (coronal sway) amplitude E (rad).
    E,
    /// XM only: hip pitch cosine term Hc (rad), θh += Hc·cos(2πt/T). Moves the hip's swing
    /// against the half-period boundaries, so a swing foot can land ahead of the hip.
    Hc,
    /// XM only: hip pitch second-harmonic sine term H2s (rad), θh += H2s·sin(4πt/T).
    H2s,
    /// XM only: hip pitch second-harmonic cosine term H2c (rad), θh += H2c·cos(4πt/T).
    H2c,
    /// XM only: ankle pitch sine term Ps (rad) beyond the parallel-sole rule (push-off).
    Ps,
    /// XM only: ankle pitch cosine term Pc (rad) beyond the parallel-sole rule.
    Pc,
    /// XM only: lateral sway sine term Ss (rad): both hip rolls += Ss·sin(2πt/T), ankle rolls
    /// counter-rotate, so the torso shifts sideways over the stance foot and stays upright.
    Ss,
    /// XM only: lateral sway cosine term Sc (rad).
    Sc,
}

/// Number of parameters of the largest model (XM).
pub const NUM_PARAMS: usize = 17;

/// Every parameter: the paper's ten in its order, then XM's extra terms.
pub const ALL_PARAMS: [Param; NUM_PARAMS] = [
    Param::Oh,
    Param::A,
    Param::B,
    Param::Ok,
    Param::C,
    Param::Tau,
    Param::T,
    Param::Dp,
    Param::Dm,
    Param::E,
    Param::Hc,
    Param::H2s,
    Param::H2c,
    Param::Ps,
    Param::Pc,
    Param::Ss,
    Param::Sc,
];

impl Param {
    /// The parameter's name as written in gait files and tables.
    pub fn name(self) -> &'static str {
        match self {
            Param::Oh => "Oh",
            Param::A => "A",
            Param::B => "B",
            Param::Ok => "Ok",
            Param::C => "C",
            Param::Tau => "tau",
            Param::T => "T",
            Param::Dp => "Dp",
            Param::Dm => "Dm",
            Param::E => "E",
            Param::Hc => "Hc",
            Param::H2s => "H2s",
            Param::H2c => "H2c",
            Param::Ps => "Ps",
            Param::Pc => "Pc",
            Param::Ss => "Ss",
            Param::Sc => "Sc",
        }
    }

    /// The parameter's unit ("rad", "s" or "1").
    pub fn unit(self) -> &'static str {
        match self {
            Param::T => "s",
            Param::Tau => "1",
            _ => "rad",
        }
    }

    /// Whether the start-up ramp scales this parameter: every amplitude (A, B, C, D+, D−, E and
    /// XM's extra terms), i.e. everything but the offsets Oh, Ok, the phase τ and the period T.
    pub fn is_amplitude(self) -> bool {
        !matches!(self, Param::Oh | Param::Ok | Param::Tau | Param::T)
    }

    /// Looks a parameter up by its name (exact, case-sensitive: `Oh`, `tau`, `Dp` …).
    pub fn from_name(name: &str) -> Option<Param> {
        ALL_PARAMS.into_iter().find(|p| p.name() == name)
    }
}

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A walking model: which joints move and so which parameters it has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Model {
    /// Simple model: leg pitch joints only (7 parameters).
    Sm,
    /// SM plus shoulder-pitch arm swing (9 parameters).
    Am,
    /// AM plus hip-roll coronal sway (10 parameters).
    Cm,
    /// Not in the paper: CM plus seven extra Fourier terms (17 parameters) — a hip pitch cosine
    /// and second harmonic, an ankle pitch term beyond the parallel-sole rule, a lateral sway.
    /// With every extra term zero it is exactly CM, so a CM walk is a starting point for it.
    Xm,
}

impl Model {
    /// The model's parameters in the paper's order.
    pub fn params(self) -> &'static [Param] {
        match self {
            Model::Sm => &ALL_PARAMS[..7],
            Model::Am => &ALL_PARAMS[..9],
            Model::Cm => &ALL_PARAMS[..10],
            Model::Xm => &ALL_PARAMS[..],
        }
    }

    /// Whether this model uses parameter `p`. Every model's parameters are a prefix of
    /// [`ALL_PARAMS`] (see [`Model::params`]), so this is an index compare — it runs in the gait's
    /// joint-target function at every control step.
    pub fn has(self, p: Param) -> bool {
        (p as usize) < self.dim()
    }

    /// Whether every parameter of `other` is one of this model's (SM ⊂ AM ⊂ CM ⊂ XM). A walk of
    /// `other` is then a walk of this model with the missing parameters zero, and moves the same.
    pub fn contains(self, other: Model) -> bool {
        other.params().iter().all(|p| self.has(*p))
    }

    /// Number of parameters D.
    pub fn dim(self) -> usize {
        self.params().len()
    }

    /// The model's short name (`sm`, `am`, `cm`).
    pub fn name(self) -> &'static str {
        match self {
            Model::Sm => "sm",
            Model::Am => "am",
            Model::Cm => "cm",
            Model::Xm => "xm",
        }
    }
}

impl fmt::Display for Model {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Model {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "sm" => Ok(Model::Sm),
            "am" => Ok(Model::Am),
            "cm" => Ok(Model::Cm),
            "xm" => Ok(Model::Xm),
            _ => Err(format!(
                "unknown walking model '{s}' (expected sm, am, cm or xm)"
            )),
        }
    }
}

/// A full set of the constants; those a model does not use are zero.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Params {
    /// Values indexed by [`Param`] order (`ALL_PARAMS`).
    pub values: [f64; NUM_PARAMS],
}

impl Params {
    /// Builds the parameters of `model` from a vector in the model's order.
    /// The length is checked by [`crate::SearchSpace::validate`]; here a short vector leaves zeros.
    pub fn from_vector(model: Model, v: &[f64]) -> Params {
        let mut p = Params::default();
        for (param, x) in model.params().iter().zip(v) {
            p.set(*param, *x);
        }
        p
    }

    /// The model's parameters as a vector in the paper's order.
    pub fn to_vector(&self, model: Model) -> Vec<f64> {
        model.params().iter().map(|p| self.get(*p)).collect()
    }

    /// The value of one parameter.
    pub fn get(&self, p: Param) -> f64 {
        self.values[p as usize]
    }

    /// Sets one parameter.
    pub fn set(&mut self, p: Param, v: f64) {
        self.values[p as usize] = v;
    }

    /// A copy with every amplitude (A, B, C, D+, D−, E, XM's terms) multiplied by `factor`; offsets, τ and T
    /// unchanged. Factor 0 gives the walk's initial posture, held still.
    pub fn scale_amplitudes(&self, factor: f64) -> Params {
        let mut out = *self;
        for p in ALL_PARAMS {
            if p.is_amplitude() {
                out.set(p, self.get(p) * factor);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_dimensions_and_order() {
        assert_eq!(Model::Sm.dim(), 7);
        assert_eq!(Model::Am.dim(), 9);
        assert_eq!(Model::Cm.dim(), 10);
        assert_eq!(Model::Xm.dim(), 17);
        assert!(Model::Xm.contains(Model::Cm) && Model::Cm.contains(Model::Sm));
        assert!(!Model::Am.contains(Model::Cm));
        for m in [Model::Sm, Model::Am, Model::Cm, Model::Xm] {
            assert_eq!(m.params(), &ALL_PARAMS[..m.dim()], "{m} is a prefix");
            for p in ALL_PARAMS {
                assert_eq!(m.has(p), m.params().contains(&p), "{m} {p}");
            }
        }
        let names: Vec<_> = Model::Cm.params().iter().map(|p| p.name()).collect();
        assert_eq!(
            names,
            ["Oh", "A", "B", "Ok", "C", "tau", "T", "Dp", "Dm", "E"]
        );
    }

    #[test]
    fn names_round_trip() {
        for p in ALL_PARAMS {
            assert_eq!(Param::from_name(p.name()), Some(p));
        }
        assert_eq!(Param::from_name("oh"), None);
        assert_eq!("CM".parse::<Model>(), Ok(Model::Cm));
        assert_eq!("xm".parse::<Model>(), Ok(Model::Xm));
        assert!("ym".parse::<Model>().is_err());
    }
}
