//! The objective an optimization maximizes: eq. 9 under the run's protocol, optionally averaged
//! with the walk's transferred form (`tfswalk optimize --transfer-scale`).

use gait::WalkTemplate;
use sim::{Evaluator, ExperimentConfig, Robot};
use std::sync::Arc;

/// What one evaluation measures: the walk under the run's protocol and, with
/// `--transfer-scale S`, also its transferred form (amplitudes × S under domain randomization).
/// The fitness is the mean of the legs' eq. 9 scores. The first leg uses the run's seed as it is,
/// so a run without a transfer leg is the paper's protocol, bit for bit.
pub struct Objective {
    /// Each leg: its evaluator and its amplitude scale.
    pub legs: Vec<(Evaluator, f64)>,
    /// The walks searched: model, knee, heading hold, start-up ramp.
    pub walk: WalkTemplate,
}

/// The transfer leg's seed is the run's seed mixed with this constant, so its noise differs.
const TRANSFER_SEED: u64 = 0x7472_616e_7366_6572;

impl Objective {
    /// The run's protocol `exp`, plus, with `transfer = Some((protocol, scale))`, the transfer
    /// leg: the walk with every amplitude × `scale` under `protocol` (see [`Objective::transfer`]).
    pub fn new(
        robot: &Arc<Robot>,
        exp: &ExperimentConfig,
        threads: usize,
        transfer: Option<(ExperimentConfig, f64)>,
        walk: WalkTemplate,
    ) -> Objective {
        let mut legs = vec![(Evaluator::new(robot.clone(), exp.clone(), threads), 1.0)];
        if let Some((protocol, scale)) = transfer {
            legs.push((Evaluator::new(robot.clone(), protocol, threads), scale));
        }
        Objective { legs, walk }
    }

    /// The transfer leg's protocol: `own` (a `--transfer-protocol` file's) if given, else the
    /// run's protocol `exp`; either way with domain randomization on (its own ranges if it has
    /// them) and `exp`'s runs per evaluation.
    pub fn transfer(exp: &ExperimentConfig, own: Option<ExperimentConfig>) -> ExperimentConfig {
        ExperimentConfig {
            runs: exp.runs,
            ..own.unwrap_or_else(|| exp.clone()).randomized()
        }
    }

    /// The walk at point `x` of the search box, its amplitudes × `scale`.
    pub fn gait(&self, x: &[f64], scale: f64) -> gait::Gait {
        Self::gait_of(&self.walk, x, scale)
    }

    /// The walk `walk` at point `x`, its amplitudes × `scale`.
    fn gait_of(walk: &WalkTemplate, x: &[f64], scale: f64) -> gait::Gait {
        let (params, walk) = walk.split(x);
        walk.gait(params.scale_amplitudes(scale))
    }

    /// The noise seed of leg `leg`.
    fn leg_seed(seed: u64, leg: usize) -> u64 {
        if leg == 0 { seed } else { seed ^ TRANSFER_SEED }
    }

    /// The fitness of each point of `batch`; candidate i draws its noise from index `index + i`
    /// (the runner hands the evaluations spent so far).
    pub fn fitness(&self, batch: &[Vec<f64>], seed: u64, index: u64) -> Vec<f64> {
        self.evaluate(&self.walk, batch, seed, index)
            .into_iter()
            .map(|(f, _)| f)
            .collect()
    }

    /// [`Objective::fitness`] of the points of `batch` read as walks of `walk` (the objective's
    /// own or another model's), each with its runs in every leg, leg after leg.
    pub fn evaluate(
        &self,
        walk: &WalkTemplate,
        batch: &[Vec<f64>],
        seed: u64,
        index: u64,
    ) -> Vec<(f64, Vec<sim::RunResult>)> {
        let mut out: Vec<(f64, Vec<sim::RunResult>)> = vec![(0.0, Vec::new()); batch.len()];
        for (leg, (ev, scale)) in self.legs.iter().enumerate() {
            let gaits: Vec<gait::Gait> = batch
                .iter()
                .map(|x| Self::gait_of(walk, x, *scale))
                .collect();
            for (o, e) in
                out.iter_mut()
                    .zip(ev.evaluate_batch(&gaits, Self::leg_seed(seed, leg), index))
            {
                o.0 += e.fitness;
                o.1.extend(e.runs);
            }
        }
        let legs = self.legs.len() as f64;
        out.into_iter().map(|(s, runs)| (s / legs, runs)).collect()
    }

    /// `trials` independent trials of `x` in every leg, one after the other.
    pub fn trials(&self, x: &[f64], trials: usize, seed: u64, index: u64) -> Vec<sim::RunResult> {
        self.legs_trials(x, 0..trials, seed, index).concat()
    }

    /// The trials `runs` (run indices) of `x`, one list per leg: trial r of a leg is the same draw
    /// whatever else is run, so a racing stage can add trials round by round.
    pub fn legs_trials(
        &self,
        x: &[f64],
        runs: std::ops::Range<usize>,
        seed: u64,
        index: u64,
    ) -> Vec<Vec<sim::RunResult>> {
        self.legs
            .iter()
            .enumerate()
            .map(|(leg, (ev, scale))| {
                let g = self.gait(x, *scale);
                ev.trial_range(&g, runs.clone(), Self::leg_seed(seed, leg), index)
                    .into_iter()
                    .map(|r| r.0)
                    .collect()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_transfer_leg_uses_the_protocols_own_randomization() {
        let robot = Arc::new(Robot::load("robonova").unwrap());
        let dr = sim::DomainRandomization {
            friction: [0.95, 1.05],
            ..Default::default()
        };
        let exp = ExperimentConfig {
            randomization: Some(dr),
            ..Default::default()
        };
        let with_transfer = |exp: &ExperimentConfig| {
            let t = Objective::transfer(exp, None);
            Objective::new(
                &robot,
                exp,
                1,
                Some((t, 0.6)),
                WalkTemplate::paper(gait::Model::Am),
            )
        };
        let o = with_transfer(&exp);
        assert_eq!(o.legs.len(), 2);
        assert_eq!(o.legs[1].0.config.randomization, Some(dr));
        assert_eq!(o.legs[1].1, 0.6);
        let plain = with_transfer(&ExperimentConfig::default());
        assert_eq!(plain.legs[0].0.config.randomization, None);
        assert_eq!(
            plain.legs[1].0.config.randomization,
            Some(Default::default())
        );
    }

    #[test]
    fn a_transfer_protocol_replaces_the_runs_own_but_keeps_its_runs() {
        let exp = ExperimentConfig {
            runs: 4,
            ..Default::default()
        };
        let own = ExperimentConfig {
            walk_s: 7.0,
            runs: 9,
            ..Default::default()
        };
        let t = Objective::transfer(&exp, Some(own));
        assert_eq!(t.walk_s, 7.0);
        assert_eq!(t.runs, 4);
        assert_eq!(t.randomization, Some(Default::default()));
        assert_eq!(Objective::transfer(&exp, None).walk_s, exp.walk_s);
    }
}
