//! The paper's published best parameter sets as named presets: Table 6 (Robonova-I in USARSim) and
//! Table 10 (Nao in the RoboCup 3D soccer simulator).

use crate::file::GaitFile;
use crate::model::{Model, Params};
use crate::tfs::KneeVariant;

/// A named preset: name, model, search space, parameters in the model's order, and its source.
pub struct Preset {
    /// The preset's name, e.g. `paper:robonova-cm-pso`.
    pub name: &'static str,
    /// Its model.
    pub model: Model,
    /// The search space its optimization used (`table1` or `table9`).
    pub space: &'static str,
    /// Parameters in the model's order.
    pub values: &'static [f64],
    /// Where the numbers come from.
    pub source: &'static str,
}

/// The knee the paper's presets play: the smooth reading. Played in the real SimSpark from
/// tfswalk's targets, the Table 10 CM set walks 12.06 m in 20 s with it (K = 12 s⁻¹, 0 falls in 5)
/// and falls within a second with eq. 2 as printed at every loop gain tried (data/simspark/).
pub const PAPER_PRESET_KNEE: KneeVariant = KneeVariant::Smooth;

/// Every built-in preset.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "paper:robonova-sm-ga",
        model: Model::Sm,
        space: "table1",
        values: &[-0.69, 0.23, 0.43, 0.98, 0.4, 0.38, 0.1],
        source: "Table 6, SM+GA",
    },
    Preset {
        name: "paper:robonova-am-ga",
        model: Model::Am,
        space: "table1",
        values: &[-1.2, 0.33, 0.37, 1.6, 0.51, 0.25, 0.4, 0.58, 0.14],
        source: "Table 6, AM+GA",
    },
    Preset {
        name: "paper:robonova-cm-ga",
        model: Model::Cm,
        space: "table1",
        values: &[-0.96, 0.37, 0.68, 0.99, 0.76, 0.22, 0.44, 0.58, 0.55, 0.04],
        source: "Table 6, CM+GA",
    },
    Preset {
        name: "paper:robonova-sm-pso",
        model: Model::Sm,
        space: "table1",
        values: &[-0.64, 0.27, 0.35, 0.85, 0.3, 0.39, 0.44],
        source: "Table 6, SM+PSO",
    },
    Preset {
        name: "paper:robonova-am-pso",
        model: Model::Am,
        space: "table1",
        values: &[-0.66, 0.5, 0.56, 0.83, 0.6, 0.38, 0.39, 0.17, 0.57],
        source: "Table 6, AM+PSO",
    },
    Preset {
        name: "paper:robonova-cm-pso",
        model: Model::Cm,
        space: "table1",
        values: &[-0.87, 0.51, 0.7, 1.23, 0.46, 0.34, 0.38, 0.54, 0.39, 0.05],
        source: "Table 6, CM+PSO",
    },
    Preset {
        name: "paper:nao-sm-pso",
        model: Model::Sm,
        space: "table9",
        values: &[-0.032, 0.13, 0.55, 0.60, 0.91, 0.35, 0.14],
        source: "Table 10, SM",
    },
    Preset {
        name: "paper:nao-cm-pso",
        model: Model::Cm,
        space: "table9",
        values: &[-0.10, 0.11, 0.57, 0.66, 0.97, 0.35, 0.18, 0.19, 0.24, 0.06],
        source: "Table 10, CM",
    },
];

/// The best walk this project found for each robot, shipped as `learned:<robot>` presets: gait
/// files (with the command, seed and commit that produced them in `provenance`) kept next to the
/// robot under `robots/<robot>/learned.json`; a walk they replaced keeps a name of its own
/// (`learned:robonova-open`, `learned:t1-open` and `learned:k1-open`, the open-loop walks before
/// the closed-loop ones).
pub const LEARNED: &[(&str, &str)] = &[
    (
        "learned:robonova",
        include_str!("../../../robots/robonova/learned.json"),
    ),
    (
        "learned:robonova-open",
        include_str!("../../../robots/robonova/learned-open.json"),
    ),
    (
        "learned:nao",
        include_str!("../../../robots/nao/learned.json"),
    ),
    (
        "learned:t1",
        include_str!("../../../robots/t1/learned.json"),
    ),
    (
        "learned:t1-open",
        include_str!("../../../robots/t1/learned-open.json"),
    ),
    (
        "learned:k1",
        include_str!("../../../robots/k1/learned.json"),
    ),
    (
        "learned:k1-open",
        include_str!("../../../robots/k1/learned-open.json"),
    ),
];

/// Every preset name: the paper's and the learned ones.
pub fn preset_names() -> Vec<&'static str> {
    PRESETS
        .iter()
        .map(|p| p.name)
        .chain(LEARNED.iter().map(|l| l.0))
        .collect()
}

/// The gait file of a built-in preset, or `None` for an unknown name.
pub fn preset(name: &str) -> Option<GaitFile> {
    if let Some((_, json)) = LEARNED.iter().find(|l| l.0 == name) {
        // Checked by the tests below: a bundled learned walk always parses.
        return Some(GaitFile::from_json(json).expect("a valid bundled learned walk"));
    }
    PRESETS.iter().find(|p| p.name == name).map(|p| {
        let mut g = GaitFile::new(p.model, Params::from_vector(p.model, p.values));
        g.space = Some(p.space.to_string());
        // The knee reading that reproduces the paper in its own simulator (SimSpark, measured:
        // data/simspark/); eq. 2 as printed stays `KneeVariant::Paper`.
        g.knee = PAPER_PRESET_KNEE;
        g.description = Some(format!(
            "{} of Maximo, Colombini & Ribeiro (2017)",
            p.source
        ));
        g
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::SearchSpace;

    #[test]
    fn every_preset_lies_inside_its_table() {
        for p in PRESETS {
            assert_eq!(p.values.len(), p.model.dim(), "{}", p.name);
            let space = SearchSpace::named(p.space).unwrap();
            space
                .validate(p.model, p.values)
                .unwrap_or_else(|e| panic!("{}: {e}", p.name));
            assert!(preset(p.name).is_some());
        }
        assert!(preset("paper:nope").is_none());
        // The presets play the smooth knee; with the printed one they differ in nothing else.
        for p in PRESETS {
            let smooth = preset(p.name).unwrap();
            assert_eq!(smooth.knee, KneeVariant::Smooth, "{}", p.name);
            let mut printed = smooth.clone();
            printed.knee = KneeVariant::Paper;
            let (a, b) = (smooth.gait(), printed.gait());
            assert_eq!(a.params, b.params);
            assert_eq!(a.startup, b.startup);
            let differ = (0..20).any(|i| {
                let t = 2.0 * a.period() + a.period() * i as f64 / 20.0;
                a.targets(t) != b.targets(t)
            });
            assert!(differ, "{}", p.name);
        }
        for (name, _) in LEARNED {
            let g = preset(name).unwrap();
            assert!(g.provenance.is_some(), "{name} records how it was made");
        }
    }
}
