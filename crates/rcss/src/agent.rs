//! A league player that walks as it is told: a robot joined to a running server, playing a
//! commanded (omnidirectional) walk under orders — a command (vx, vy, ωz) or a waypoint reached by
//! the built-in go-to-target controller — and reporting its ground-truth state every cycle. This
//! is what `tfswalk rcss agent` runs between a team's own soccer logic (JSON lines on standard
//! input) and the server.
//!
//! ```no_run
//! # fn main() -> Result<(), rcss::RcssError> {
//! use rcss::agent::{Agent, Order};
//! let robot = sim::Robot::load("t1").unwrap();
//! let walk = gait::omni::OmniFile::from_json(&std::fs::read_to_string("omni.json").unwrap())
//!     .unwrap()
//!     .omni_walk();
//! let setup = rcss::TrialSetup { unum: 3, ..Default::default() };
//! let mut agent = Agent::join(&robot, &walk, "127.0.0.1:60000", "127.0.0.1:60001", setup, [-5.0, 0.0, 0.0])?;
//! agent.order(Order::Command(gait::omni::Command { vx: 0.3, vy: 0.0, wz: 0.0 })).unwrap();
//! for _ in 0..250 {
//!     let state = agent.cycle()?; // 20 ms
//!     println!("{}", state.to_json());
//! }
//! agent.close();
//! # Ok(())
//! # }
//! ```

use crate::RcssError;
use crate::trial::{CYCLE, Session, TrialSetup, up_z};
use gait::omni::{Command, OmniWalk, Player};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use sim::course::{GoTo, Steering};
use sim::episode::{Feedback, act, ticks};
use sim::robot::Robot;

/// What the player is told to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Order {
    /// Walk with this command (the zero command stops and stands).
    Command(Command),
    /// Walk to (x, y) m, field frame, and turn to `heading` rad there, then stand.
    Goto([f64; 3]),
}

impl Order {
    /// Parses one input line: `{"vx": 0.5, "vy": 0.0, "wz": 0.3}` (absent components 0) or
    /// `{"goto": [x, y, heading]}`. The error says what was expected.
    pub fn from_json(line: &str) -> Result<Order, String> {
        let v: serde_json::Value =
            serde_json::from_str(line).map_err(|e| format!("not JSON ({e}): {}", line.trim()))?;
        let obj = v
            .as_object()
            .ok_or_else(|| format!("expected a JSON object, got {}", line.trim()))?;
        if let Some(g) = obj.get("goto") {
            if obj.len() > 1 {
                return Err("\"goto\" goes alone: {\"goto\": [x, y, heading]}".into());
            }
            let p: Vec<f64> = g
                .as_array()
                .map(|a| a.iter().filter_map(serde_json::Value::as_f64).collect())
                .unwrap_or_default();
            if p.len() != 3 || g.as_array().is_some_and(|a| a.len() != 3) {
                return Err(format!("goto = {g}: expected [x, y, heading] (m, m, rad)"));
            }
            return Ok(Order::Goto([p[0], p[1], p[2]]));
        }
        let mut c = [0.0; 3];
        for (key, value) in obj {
            let i = match key.as_str() {
                "vx" => 0,
                "vy" => 1,
                "wz" => 2,
                other => {
                    return Err(format!(
                        "unknown key '{other}': expected vx, vy, wz (m/s, m/s, rad/s) or goto"
                    ));
                }
            };
            c[i] = value
                .as_f64()
                .ok_or_else(|| format!("{key} = {value}: must be a number"))?;
        }
        Ok(Order::Command(Command::from_array(c)))
    }
}

/// The player's state after a cycle: the server's ground truth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct State {
    /// Seconds since the player joined (cycles × 20 ms).
    pub t: f64,
    /// Torso position (m, field frame).
    pub x: f64,
    /// Torso position (m, field frame).
    pub y: f64,
    /// Torso heading (rad, counter-clockwise from +x).
    pub heading: f64,
    /// The robot's fall rule fires.
    pub fallen: bool,
    /// The command being played (after the rate limits): vx, vy, ωz.
    pub command: [f64; 3],
    /// `settling` (moving into the walk's posture), `command`, `goto` (walking to a waypoint) or
    /// `reached` (at the last waypoint, standing).
    pub mode: &'static str,
}

impl State {
    /// One JSON line.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("plain data")
    }
}

/// A robot in a running server, walking a commanded walk under orders.
pub struct Agent<'r> {
    session: Session<'r>,
    /// Plays the walk (with the league protocol's settling).
    player: Player,
    rest: gait::JointTargets,
    goto: GoTo,
    steering: Steering,
    goal: Option<[f64; 3]>,
    reached: bool,
    targets: Vec<f64>,
    rng: ChaCha8Rng,
    ticks: usize,
    settle_ticks: usize,
    feedback: Feedback,
}

/// Seconds the player takes to move from its rest pose into the walk's initial posture after it
/// is placed (the protocol's settling).
pub const SETTLE_S: f64 = 1.5;

impl<'r> Agent<'r> {
    /// Joins the server (agent port `agent_addr`, monitor port `monitor_addr`) as player
    /// `setup.unum` of team `setup.team`, placed through the monitor at `start` (x, y m, heading
    /// rad, field frame), standing; the first cycles move it into the walk's posture.
    pub fn join(
        robot: &'r Robot,
        walk: &OmniWalk,
        agent_addr: &str,
        monitor_addr: &str,
        setup: TrialSetup,
        start: [f64; 3],
    ) -> Result<Agent<'r>, RcssError> {
        walk.settings.check().map_err(RcssError::Robot)?;
        let team = setup.team.clone();
        let mut session = Session::open(robot, agent_addr, monitor_addr, setup)?;
        session.put(&team, [start[0], start[1]], start[2].to_degrees())?;
        let mut gait = walk.gait;
        gait.startup.settle_s = SETTLE_S;
        gait.startup.move_s = gait.startup.move_s.min(SETTLE_S);
        Ok(Agent {
            session,
            player: Player::new(OmniWalk { gait, ..*walk }).with_control_period(CYCLE),
            rest: robot.rest_gait(),
            goto: GoTo::default(),
            steering: Steering::new(gait.period()),
            goal: None,
            reached: false,
            targets: vec![0.0; robot.actuated.len()],
            rng: ChaCha8Rng::seed_from_u64(0),
            ticks: 0,
            settle_ticks: ticks(SETTLE_S, CYCLE),
            feedback: Feedback::commanded(&gait, CYCLE),
        })
    }

    /// Takes an order from now on. A command outside the walk's range is refused (the previous
    /// order kept), the message naming the component and the range.
    pub fn order(&mut self, order: Order) -> Result<(), String> {
        match order {
            Order::Command(c) => {
                self.player.command(c)?;
                self.goal = None;
            }
            Order::Goto(g) => {
                if !g.iter().all(|v| v.is_finite()) {
                    return Err(format!("goto = {g:?}: every coordinate must be a number"));
                }
                self.goal = Some(g);
            }
        }
        self.reached = false;
        Ok(())
    }

    /// Whether the player has stopped: standing in its posture under the zero command.
    pub fn standing(&self) -> bool {
        self.ticks >= self.settle_ticks
            && self.goal.is_none()
            && self.player.target().is_stop()
            && self.player.active().is_stop()
            && self.player.amplitude() == 0.0
    }

    /// One 20 ms cycle: the targets of the settling or of the walk under the current order,
    /// sent; the perception that answers them read. A fallen robot keeps its targets (the walk
    /// has no get-up motion).
    pub fn cycle(&mut self) -> Result<State, RcssError> {
        let robot = self.session.robot();
        let settling = self.ticks < self.settle_ticks;
        let cmd = if settling {
            self.player
                .walk()
                .gait
                .settling_targets(&self.rest, self.ticks as f64 * CYCLE)
        } else {
            if let Some(goal) = self.goal {
                // The steering has seen every cycle since joining (the settling ones at least).
                let settings = &self.player.walk().settings;
                let (c, done) = self.goto.command(settings, &mut self.steering, goal);
                let c = if done { Command::STOP } else { c };
                // The controller's command is within range by construction.
                let _ = self.player.command(c);
                if done {
                    self.goal = None;
                    self.reached = true;
                }
            }
            let t = (self.ticks - self.settle_ticks) as f64 * CYCLE;
            let mut cmd = self.player.targets(self.feedback.time(t));
            self.feedback.correct(&mut cmd);
            cmd
        };
        let sensed = act(
            &mut self.session,
            robot,
            &cmd,
            0.0,
            !settling,
            &mut self.rng,
            &mut self.targets,
            None,
        )?;
        self.ticks += 1;
        if !settling {
            self.feedback.perceived(sensed, true);
            self.player.heard_heading(gait::steer::yaw_of(sensed.quat));
        }
        let (p, q) = (sensed.pos, sensed.quat);
        let (t, heading) = (self.ticks as f64 * CYCLE, gait::steer::yaw_of(q));
        self.steering.observe(t, [p[0], p[1], heading]);
        Ok(State {
            t,
            x: p[0],
            y: p[1],
            heading,
            fallen: robot.spec.fall.fallen(p[2], up_z(q)),
            command: self.player.active().to_array(),
            mode: if settling {
                "settling"
            } else if self.goal.is_some() {
                "goto"
            } else if self.reached {
                "reached"
            } else {
                "command"
            },
        })
    }

    /// Disconnects without crashing the server.
    pub fn close(self) {
        self.session.close();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_parse_and_bad_lines_say_what_was_expected() {
        assert_eq!(
            Order::from_json(r#"{"vx":0.5,"vy":0.0,"wz":0.3}"#).unwrap(),
            Order::Command(Command {
                vx: 0.5,
                vy: 0.0,
                wz: 0.3
            })
        );
        assert_eq!(
            Order::from_json(r#"{"wz":-1}"#).unwrap(),
            Order::Command(Command {
                vx: 0.0,
                vy: 0.0,
                wz: -1.0
            })
        );
        assert_eq!(
            Order::from_json(r#"{"goto":[1, -2.5, 0.5]}"#).unwrap(),
            Order::Goto([1.0, -2.5, 0.5])
        );
        assert_eq!(
            Order::from_json(r#"{"vx":"fast"}"#).unwrap_err(),
            "vx = \"fast\": must be a number"
        );
        assert!(
            Order::from_json(r#"{"speed":1}"#)
                .unwrap_err()
                .starts_with("unknown key 'speed'")
        );
        assert!(
            Order::from_json(r#"{"goto":[1,2]}"#)
                .unwrap_err()
                .contains("expected [x, y, heading]")
        );
        assert!(
            Order::from_json("vx=1")
                .unwrap_err()
                .starts_with("not JSON")
        );
        assert!(Order::from_json("[1,2,3]").is_err());
    }
}
