//! The walking models (SM, AM, CM) and their parameters, in the paper's order and names.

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
}

/// Every parameter, in the paper's order.
pub const ALL_PARAMS: [Param; 10] = [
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

    /// Whether the start-up ramp scales this parameter (the amplitudes A, B, C, D+, D−, E).
    pub fn is_amplitude(self) -> bool {
        matches!(
            self,
            Param::A | Param::B | Param::C | Param::Dp | Param::Dm | Param::E
        )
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
}

impl Model {
    /// The model's parameters in the paper's order.
    pub fn params(self) -> &'static [Param] {
        match self {
            Model::Sm => &ALL_PARAMS[..7],
            Model::Am => &ALL_PARAMS[..9],
            Model::Cm => &ALL_PARAMS[..10],
        }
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
            _ => Err(format!(
                "unknown walking model '{s}' (expected sm, am or cm)"
            )),
        }
    }
}

/// A full set of the ten constants; those a model does not use are zero.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Params {
    /// Values indexed by [`Param`] order (`ALL_PARAMS`).
    pub values: [f64; 10],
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

    /// A copy with every amplitude (A, B, C, D+, D−, E) multiplied by `factor`; offsets, τ and T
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
        assert!("xm".parse::<Model>().is_err());
    }
}
