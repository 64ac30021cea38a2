//! Search spaces: named bounds per parameter (the paper's Table 1 and Table 9, or a robot's own),
//! validation of parameter vectors, and the mapping to and from the unit cube used by optimizers.

use crate::model::{ALL_PARAMS, Model, NUM_PARAMS, Param, Params};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Closed interval [lo, hi] of one parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bound {
    /// Lower limit.
    pub lo: f64,
    /// Upper limit.
    pub hi: f64,
}

/// Why a parameter vector was rejected.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    /// The vector does not have the model's number of parameters.
    #[error("model {model} takes {expected} parameters ({names}), got {got}")]
    WrongLength {
        /// The model.
        model: Model,
        /// Its number of parameters.
        expected: usize,
        /// The vector's length.
        got: usize,
        /// The parameter names, comma-separated.
        names: String,
    },
    /// A value lies outside its bounds (or is not finite).
    #[error("parameter {name} = {value} is outside its bounds [{lo}, {hi}] ({space})")]
    OutOfBounds {
        /// The parameter's name.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// Lower limit.
        lo: f64,
        /// Upper limit.
        hi: f64,
        /// The search space's name.
        space: String,
    },
}

/// Bounds for every constant, with a name (e.g. "table1").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchSpace {
    /// A short name shown in messages ("table1", "table9", a robot's own).
    pub name: String,
    /// Bounds indexed in [`ALL_PARAMS`] order.
    pub bounds: [Bound; NUM_PARAMS],
}

const fn b(lo: f64, hi: f64) -> Bound {
    Bound { lo, hi }
}

/// The bounds of XM's extra terms (Hc, H2s, H2c, Ps, Pc, Ss, Sc) in every built-in space. The paper
/// has none; these are ours: ±0.2 rad for the hip and ankle pitch terms, ±0.1 rad for the sway,
/// each interval centred on 0 (the CM walk).
pub const XM_BOUNDS: [Bound; 7] = [
    b(-0.2, 0.2),
    b(-0.2, 0.2),
    b(-0.2, 0.2),
    b(-0.2, 0.2),
    b(-0.2, 0.2),
    b(-0.1, 0.1),
    b(-0.1, 0.1),
];

/// The paper's ten bounds followed by [`XM_BOUNDS`].
fn with_xm(paper: [Bound; 10]) -> [Bound; NUM_PARAMS] {
    let mut out = [b(0.0, 0.0); NUM_PARAMS];
    out[..10].copy_from_slice(&paper);
    out[10..].copy_from_slice(&XM_BOUNDS);
    out
}

impl SearchSpace {
    /// Sets the bounds of the parameter named `name` (as in gait files: `Oh`, `A`, …, `Sc`) to
    /// [lo, hi]. The message names what is wrong: an unknown parameter or an empty interval.
    pub fn set_bound(&mut self, name: &str, lo: f64, hi: f64) -> Result<(), String> {
        let p = Param::from_name(name).ok_or_else(|| {
            format!(
                "unknown parameter '{name}' (expected one of {})",
                ALL_PARAMS
                    .iter()
                    .map(|p| p.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })?;
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(format!("[{lo}, {hi}] is not an interval (finite lo ≤ hi)"));
        }
        self.bounds[p as usize] = Bound { lo, hi };
        Ok(())
    }

    /// Table 1: the Robonova-I search space (USARSim), plus [`XM_BOUNDS`].
    pub fn table1() -> SearchSpace {
        SearchSpace {
            name: "table1".into(),
            bounds: with_xm([
                b(-1.5, 0.0),
                b(0.01, 1.0),
                b(0.01, 1.0),
                b(0.0, 2.0),
                b(0.0, 1.0),
                b(0.1, 0.9),
                b(0.1, 0.7),
                b(0.0, 0.6),
                b(0.0, 0.6),
                b(0.0, 0.5),
            ]),
        }
    }

    /// Table 9: the Nao search space (RoboCup 3D soccer simulator), plus [`XM_BOUNDS`].
    pub fn table9() -> SearchSpace {
        SearchSpace {
            name: "table9".into(),
            bounds: with_xm([
                b(-1.0, 0.0),
                b(0.01, 1.0),
                b(0.01, 1.0),
                b(0.0, 1.5),
                b(0.0, 1.5),
                b(0.1, 0.9),
                b(0.1, 2.0),
                b(0.0, 1.0),
                b(0.0, 1.0),
                b(0.0, 0.5),
            ]),
        }
    }

    /// Looks a built-in space up by name: `table1` or `table9`.
    pub fn named(name: &str) -> Option<SearchSpace> {
        match name {
            "table1" => Some(Self::table1()),
            "table9" => Some(Self::table9()),
            _ => None,
        }
    }

    /// The bound of one parameter.
    pub fn bound(&self, p: Param) -> Bound {
        self.bounds[p as usize]
    }

    /// Lower and upper limits of `model`'s parameters, in its order.
    pub fn limits(&self, model: Model) -> (Vec<f64>, Vec<f64>) {
        model
            .params()
            .iter()
            .map(|p| (self.bound(*p).lo, self.bound(*p).hi))
            .unzip()
    }

    /// Every parameter of `params` (of `model`) outside its bounds, as "name = value outside
    /// [lo, hi]" (empty when the walk lies inside the space).
    pub fn outside(&self, model: Model, params: &Params) -> Vec<String> {
        model
            .params()
            .iter()
            .filter_map(|p| {
                let x = params.get(*p);
                let Bound { lo, hi } = self.bound(*p);
                (!(x.is_finite() && x >= lo && x <= hi))
                    .then(|| format!("{} = {x} outside [{lo}, {hi}]", p.name()))
            })
            .collect()
    }

    /// Checks that `v` has `model`'s length and every value lies inside its bounds.
    pub fn validate(&self, model: Model, v: &[f64]) -> Result<(), ParamError> {
        if v.len() != model.dim() {
            return Err(ParamError::WrongLength {
                model,
                expected: model.dim(),
                got: v.len(),
                names: model
                    .params()
                    .iter()
                    .map(|p| p.name())
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        }
        for (p, &x) in model.params().iter().zip(v) {
            let Bound { lo, hi } = self.bound(*p);
            if !(x.is_finite() && x >= lo && x <= hi) {
                return Err(ParamError::OutOfBounds {
                    name: p.name(),
                    value: x,
                    lo,
                    hi,
                    space: self.name.clone(),
                });
            }
        }
        Ok(())
    }

    /// Checks a full parameter set for `model` (only the model's parameters are checked).
    pub fn validate_params(&self, model: Model, p: &Params) -> Result<(), ParamError> {
        self.validate(model, &p.to_vector(model))
    }

    /// Maps a vector of `model`'s parameters to the unit cube [0, 1]^D.
    pub fn to_unit(&self, model: Model, v: &[f64]) -> Vec<f64> {
        model
            .params()
            .iter()
            .zip(v)
            .map(|(p, x)| {
                let Bound { lo, hi } = self.bound(*p);
                if hi > lo { (x - lo) / (hi - lo) } else { 0.0 }
            })
            .collect()
    }

    /// Maps a point of the unit cube back to `model`'s parameters (the inverse of [`Self::to_unit`]).
    pub fn from_unit(&self, model: Model, u: &[f64]) -> Vec<f64> {
        model
            .params()
            .iter()
            .zip(u)
            .map(|(p, x)| {
                let Bound { lo, hi } = self.bound(*p);
                lo + x * (hi - lo)
            })
            .collect()
    }

    /// Every parameter with its bound, for display.
    pub fn rows(&self) -> impl Iterator<Item = (Param, Bound)> + '_ {
        ALL_PARAMS.into_iter().map(|p| (p, self.bound(p)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_wrong_length_naming_the_model() {
        let e = SearchSpace::table1()
            .validate(Model::Sm, &[0.0; 6])
            .unwrap_err();
        assert!(matches!(
            e,
            ParamError::WrongLength {
                expected: 7,
                got: 6,
                ..
            }
        ));
        assert!(e.to_string().contains("Oh, A, B, Ok, C, tau, T"));
    }

    #[test]
    fn rejects_out_of_bounds_naming_parameter_value_and_limits() {
        let v = [-0.5, 0.3, 0.3, 1.0, 0.5, 0.4, 0.9];
        let e = SearchSpace::table1().validate(Model::Sm, &v).unwrap_err();
        assert_eq!(
            e,
            ParamError::OutOfBounds {
                name: "T",
                value: 0.9,
                lo: 0.1,
                hi: 0.7,
                space: "table1".into()
            }
        );
        let msg = e.to_string();
        assert!(
            msg.contains("T = 0.9") && msg.contains("[0.1, 0.7]"),
            "{msg}"
        );
        // The same T is fine in Table 9 (T up to 2 s).
        SearchSpace::table9().validate(Model::Sm, &v).unwrap();
        let nan = [-0.5, f64::NAN, 0.3, 1.0, 0.5, 0.4, 0.5];
        assert!(SearchSpace::table1().validate(Model::Sm, &nan).is_err());
    }

    #[test]
    fn unit_cube_round_trip() {
        let s = SearchSpace::table9();
        let v = [-0.3, 0.2, 0.5, 0.7, 1.1, 0.35, 0.4, 0.2, 0.3, 0.05];
        let u = s.to_unit(Model::Cm, &v);
        assert!(u.iter().all(|x| (0.0..=1.0).contains(x)));
        let back = s.from_unit(Model::Cm, &u);
        for (a, b) in v.iter().zip(&back) {
            assert!((a - b).abs() < 1e-12);
        }
        assert_eq!(s.to_unit(Model::Sm, &[-1.0; 7])[0], 0.0);
    }
}
