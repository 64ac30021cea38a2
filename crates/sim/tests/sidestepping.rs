//! Sidestepping: the league robots' and the Nao's shipped commanded walks step sideways at
//! their range, at least the 0.3 m/s of issue 22's goal, either way (in process, noise off).
use gait::omni::Command;
use sim::course::Step;

mod common;
use common::{play, shipped_omni};

/// The goal's sideways speed (m/s).
const GOAL: f64 = 0.3;

#[test]
fn the_league_robots_and_the_nao_sidestep_at_their_range_either_way() {
    for name in ["t1", "k1", "nao"] {
        let (r, walk) = shipped_omni(name);
        let lateral = walk.settings.range.lateral;
        assert!(lateral >= GOAL, "{name}: sideways range {lateral} m/s");
        for side in [1.0, -1.0] {
            // Eight seconds: the command reaches the range in four at its acceleration limit.
            let command = Command {
                vx: 0.0,
                vy: side * lateral,
                wz: 0.0,
            };
            let res = play(
                &r,
                &walk,
                &[Step::Drive {
                    command,
                    seconds: 8.0,
                }],
            );
            assert!(res.completed, "{name} sidestepping {side}: fell");
            let got = res.steps[0].achieved.expect("a second half")[1];
            // Within 20 %: the range was measured with noise (and the league robots' over both
            // of the server's loops), this run has none.
            assert!(
                (got - side * lateral).abs() < 0.2 * lateral,
                "{name}: {:.3} m/s commanded, {got:.3} achieved",
                side * lateral
            );
        }
    }
}
