//! The evaluator: bit-identical results for any thread count, noise that makes runs differ,
//! divergence scored as a fall, and the protocol's punishments.
use gait::{Gait, Model, Param, Params, preset};
use sim::{Evaluator, ExperimentConfig, Robot};
use std::sync::Arc;

fn robot() -> Arc<Robot> {
    Arc::new(Robot::load("robonova").unwrap())
}

fn short() -> ExperimentConfig {
    ExperimentConfig {
        walk_s: 3.0,
        ..ExperimentConfig::default()
    }
}

fn candidates() -> Vec<Gait> {
    [
        "paper:robonova-cm-pso",
        "paper:robonova-am-ga",
        "paper:robonova-sm-pso",
    ]
    .iter()
    .map(|n| preset(n).unwrap().gait())
    .chain([Gait::new(
        Model::Am,
        Params::from_vector(Model::Am, &[-0.6, 0.2, 0.2, 1.0, 0.3, 0.3, 0.5, 0.1, 0.1]),
    )])
    .collect()
}

#[test]
fn batch_results_are_bit_identical_for_1_and_2_threads_and_any_order() {
    let r = robot();
    let one = Evaluator::new(r.clone(), short(), 1).evaluate_batch(&candidates(), 7, 100);
    let two = Evaluator::new(r.clone(), short(), 2).evaluate_batch(&candidates(), 7, 100);
    assert_eq!(one, two);
    // Evaluating candidate 2 alone, at its index, gives the same result.
    let c = candidates();
    let alone = Evaluator::new(r, short(), 2).evaluate_batch(&c[2..3], 7, 102);
    assert_eq!(alone[0], one[2]);
}

#[test]
fn runs_of_one_evaluation_differ_by_their_noise_and_the_mean_is_reported() {
    let ev = Evaluator::new(robot(), short(), 0);
    let g = Gait::new(
        Model::Am,
        Params::from_vector(Model::Am, &[-0.6, 0.2, 0.2, 1.0, 0.3, 0.3, 0.5, 0.1, 0.1]),
    );
    let e = &ev.evaluate_batch(&[g], 1, 0)[0];
    assert_eq!(e.runs.len(), 3);
    assert_ne!(e.runs[0].x, e.runs[1].x, "noise must make runs differ");
    let mean = e.runs.iter().map(|r| r.fitness).sum::<f64>() / 3.0;
    assert!((e.fitness - mean).abs() < 1e-12);
    for r in &e.runs {
        let expect = r.x - r.y.abs() + 0.1 * r.time - r.punishment;
        assert!((r.fitness - expect).abs() < 1e-12, "eq. 9");
    }
}

#[test]
fn a_diverging_simulation_is_scored_as_a_fall_not_a_crash() {
    let ev = Evaluator::new(robot(), short(), 1);
    let mut p = preset("paper:robonova-cm-pso").unwrap().params;
    p.set(Param::Oh, f64::NAN);
    let e = &ev.evaluate_batch(&[Gait::new(Model::Cm, p)], 1, 0)[0];
    for r in &e.runs {
        assert!(r.fell || r.unstable, "{r:?}");
        assert!(r.punishment >= 50.0);
        assert!(r.fitness.is_finite());
    }
}

#[test]
fn standing_still_is_punished_as_stayed_in_place() {
    let ev = Evaluator::new(robot(), short(), 0);
    let mut p = preset("paper:robonova-cm-pso").unwrap().params;
    for q in [Param::A, Param::B, Param::C, Param::Dp, Param::Dm, Param::E] {
        p.set(q, 0.0);
    }
    let e = &ev.evaluate_batch(&[Gait::new(Model::Cm, p)], 3, 0)[0];
    for r in &e.runs {
        assert!(!r.fell && !r.unstable, "{r:?}");
        assert!(r.stayed);
        assert_eq!(r.punishment, 60.0);
        assert!((r.time - 3.0).abs() < 1e-9);
    }
}

#[test]
fn domain_randomization_changes_the_outcome_deterministically() {
    let r = robot();
    let mut cfg = short();
    cfg.randomization = Some(Default::default());
    let g = candidates();
    let a = Evaluator::new(r.clone(), cfg.clone(), 1).evaluate_batch(&g[..2], 5, 0);
    let b = Evaluator::new(r.clone(), cfg, 2).evaluate_batch(&g[..2], 5, 0);
    assert_eq!(a, b);
    let plain = Evaluator::new(r, short(), 1).evaluate_batch(&g[..2], 5, 0);
    assert_ne!(a, plain);
}
