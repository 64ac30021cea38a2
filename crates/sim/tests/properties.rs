//! Property tests (proptest): any protocol the validator accepts simulates without NaN and ends
//! within its declared duration; any walk inside the search space scores a finite fitness; the
//! validator refuses what is out of range instead of simulating it.

use proptest::prelude::*;
use sim::{DomainRandomization, Evaluator, ExperimentConfig, NoiseConfig, Robot};
use std::sync::{Arc, OnceLock};

fn robot() -> Arc<Robot> {
    static ROBOT: OnceLock<Arc<Robot>> = OnceLock::new();
    ROBOT
        .get_or_init(|| Arc::new(Robot::load("robonova").unwrap()))
        .clone()
}

/// Protocols with short phases, noise and randomization anywhere in (and a little beyond) their
/// documented ranges.
fn protocol() -> impl Strategy<Value = ExperimentConfig> {
    (
        (0.0f64..0.6, 0.01f64..0.8, 1usize..3),
        (-0.01f64..0.05, -1.0f64..20.0, -0.01f64..0.1),
        (0.0f64..5.0, 0.0f64..0.5, 0.0f64..0.3, 0.01f64..0.5),
        proptest::option::of((0.3f64..1.5, 0.3f64..1.5, 0u32..4, 0.0f64..0.05)),
    )
        .prop_map(
            |((settle, walk, runs), (pose, yaw, sd), (rate, force, dur, drift), dr)| {
                ExperimentConfig {
                    settle_s: settle,
                    walk_s: walk,
                    runs,
                    posture_drift: drift,
                    noise: NoiseConfig {
                        pose_xy: pose,
                        yaw_deg: yaw,
                        actuator_sd: sd,
                        push_rate: rate,
                        push_force: force,
                        push_duration: dur,
                    },
                    randomization: dr.map(|(lo, hi, latency, offset)| DomainRandomization {
                        friction: [lo.min(hi), lo.max(hi)],
                        latency_periods: latency,
                        joint_offset: offset,
                        ..DomainRandomization::default()
                    }),
                    ..ExperimentConfig::default()
                }
            },
        )
}

/// A point of the Robonova-I's search space for a CM walk (unit-cube coordinates).
fn walk() -> impl Strategy<Value = gait::Gait> {
    proptest::collection::vec(0.0f64..=1.0, 10).prop_map(|u| {
        let space = robot().space.clone();
        let x = space.from_unit(gait::Model::Cm, &u);
        gait::Gait::new(
            gait::Model::Cm,
            gait::Params::from_vector(gait::Model::Cm, &x),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn an_accepted_protocol_simulates_finitely_within_its_duration(cfg in protocol(), g in walk(), seed in 0u64..1000) {
        if cfg.check().is_err() {
            // Refused: nothing is simulated. The out-of-range draws land here.
            return Ok(());
        }
        let (walk_s, runs) = (cfg.walk_s, cfg.runs);
        let ev = Evaluator::new(robot(), cfg, 1);
        let e = &ev.evaluate_batch(&[g], seed, 0)[0];
        prop_assert_eq!(e.runs.len(), runs);
        prop_assert!(e.fitness.is_finite());
        for r in &e.runs {
            prop_assert!(r.x.is_finite() && r.y.is_finite() && r.fitness.is_finite(), "{:?}", r);
            prop_assert!(r.time >= 0.0 && r.time <= walk_s + 1e-9, "walked {} of {}", r.time, walk_s);
        }
    }

    #[test]
    fn out_of_range_numbers_are_refused(v in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(-1.0), Just(1e300)]) {
        let bad = [
            ExperimentConfig { walk_s: v, ..ExperimentConfig::default() },
            ExperimentConfig { settle_s: v, ..ExperimentConfig::default() },
            ExperimentConfig { noise: NoiseConfig { actuator_sd: v, ..NoiseConfig::default() }, ..ExperimentConfig::default() },
            ExperimentConfig { noise: NoiseConfig { push_rate: v, ..NoiseConfig::default() }, ..ExperimentConfig::default() },
        ];
        for cfg in bad {
            prop_assert!(cfg.check().is_err(), "{v} accepted");
        }
    }
}
