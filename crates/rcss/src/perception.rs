//! Perceptions: what the server sends every 20 ms cycle, parsed whatever the field order.

use crate::RcssError;
use crate::sexp::{Sexp, parse_all};
use std::collections::BTreeMap;

/// One cycle's perception. Angles as sent (degrees), positions in metres.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Perception {
    /// `(time (now t))`, s (the server truncates it to 0.01 s: count cycles instead).
    pub time: Option<f64>,
    /// Game time `(GS (t …))`, s.
    pub game_time: Option<f64>,
    /// Play mode `(GS (pm …))`.
    pub play_mode: Option<String>,
    /// Torso position (ground truth, `(pos (n torso_pos) (p x y z))`), m.
    pub torso_pos: Option<[f64; 3]>,
    /// Torso orientation quaternion (w, x, y, z).
    pub torso_quat: Option<[f64; 4]>,
    /// Gyro (deg/s).
    pub gyro: Option<[f64; 3]>,
    /// Accelerometer (m/s²).
    pub acc: Option<[f64; 3]>,
    /// Joint angle (deg) and velocity (deg/s) by *sensor* name (`q_llj1`).
    pub joints: BTreeMap<String, (f64, f64)>,
}

fn vec3(e: &Sexp, field: &str) -> Option<[f64; 3]> {
    let v = e.child(field)?.numbers()?;
    (v.len() == 3).then(|| [v[0], v[1], v[2]])
}

impl Perception {
    /// Parses a perception payload. Unknown expressions (vision, hearing, touch) are skipped;
    /// a payload that is not S-expressions is an error.
    pub fn parse(text: &str) -> Result<Perception, RcssError> {
        let all = parse_all(text).map_err(|e| RcssError::Frame(e.to_string()))?;
        let mut p = Perception::default();
        for e in &all {
            match e.head() {
                Some("time") => {
                    p.time = e
                        .child("now")
                        .and_then(Sexp::numbers)
                        .and_then(|v| v.first().copied());
                }
                Some("GS") => {
                    p.game_time = e
                        .child("t")
                        .and_then(Sexp::numbers)
                        .and_then(|v| v.first().copied());
                    p.play_mode = e.child("pm").and_then(Sexp::value).map(str::to_string);
                }
                Some("pos") => p.torso_pos = vec3(e, "p"),
                Some("quat") => {
                    if let Some(v) = e.child("q").and_then(Sexp::numbers)
                        && v.len() == 4
                    {
                        p.torso_quat = Some([v[0], v[1], v[2], v[3]]);
                    }
                }
                Some("GYR") => p.gyro = vec3(e, "rt"),
                Some("ACC") => p.acc = vec3(e, "a"),
                Some("HJ") => {
                    let name = e.child("n").and_then(Sexp::value);
                    let ax = e.child("ax").and_then(Sexp::numbers);
                    let vx = e.child("vx").and_then(Sexp::numbers);
                    if let (Some(n), Some(ax), Some(vx)) = (name, ax, vx)
                        && let (Some(a), Some(v)) = (ax.first(), vx.first())
                    {
                        p.joints.insert(n.to_string(), (*a, *v));
                    }
                }
                // The compact form `(JS (names …) (axs …) (vxs …))`.
                Some("JS") => {
                    let names = e.child("names").map(|n| n.items()[1..].to_vec());
                    let axs = e.child("axs").and_then(Sexp::numbers);
                    let vxs = e.child("vxs").and_then(Sexp::numbers);
                    if let (Some(names), Some(axs), Some(vxs)) = (names, axs, vxs) {
                        for ((n, a), v) in names.iter().zip(axs).zip(vxs) {
                            if let Some(n) = n.atom() {
                                p.joints.insert(n.to_string(), (a, v));
                            }
                        }
                    }
                }
                _ => {}
            }
        }
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_wire_format_in_any_order() {
        let text = "(time (now 290.51))(GS (t 0.0)(pm BeforeKickOff)(tl TeamA)(sl 0)(sr 0))\
            (quat (n torso_quat) (q 0.999 0.0 -0.002 -0.0))(pos (n torso_pos) (p -2.017 0.0 0.655))\
            (GYR (n torso_gyro) (rt -0.0 -1.16 -0.0))(ACC (n torso_acc) (a 0.01 0.0 9.8))\
            (HJ (n q_hj1)(ax 0.0)(vx -0.0))(HJ (vx 2.5) (n q_llj1) (ax -12.5))\
            (B (pol 3.2 10.0 -5.0))";
        let p = Perception::parse(text).unwrap();
        assert_eq!(p.time, Some(290.51));
        assert_eq!(p.play_mode.as_deref(), Some("BeforeKickOff"));
        assert_eq!(p.torso_pos, Some([-2.017, 0.0, 0.655]));
        assert_eq!(p.gyro, Some([-0.0, -1.16, -0.0]));
        assert_eq!(p.joints["q_llj1"], (-12.5, 2.5));
        assert_eq!(p.torso_quat, Some([0.999, 0.0, -0.002, -0.0]));
        let js = Perception::parse("(JS (names a b) (axs 1 2) (vxs 3 4))").unwrap();
        assert_eq!(js.joints["b"], (2.0, 4.0));
        assert!(Perception::parse("(GS (t 1)").is_err());
    }
}
