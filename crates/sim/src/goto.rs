//! The go-to-target controller that walks a commanded walk to a waypoint (x, y, heading), and
//! what it remembers of the walk ([`Steering`]).
//!
//! A walking robot's heading swings with every step (the T1's ±0.25 rad at its full speed), so
//! the controller steers on the heading averaged over the last gait period, with the period's
//! trend added back so that a turning robot is not seen half a period late; the distance covered
//! in that period is its speed. Commands:
//!
//! * **Braking**: the forward speed is at most what lets the robot stop in the distance left,
//!   counting the walk's lag behind its commands τ (`lag_periods` gait periods) and its
//!   deceleration limit a: v·τ + v²/(2a) = d. The T1 at full speed still walks 0.5 m/s a second
//!   after its command reached zero; braking for v²/(2a) alone overshot its waypoints by 0.8 m.
//! * **A walk that sidesteps** (its sidestep covers the position tolerance in [`SIDESTEP_S`]):
//!   beyond `face_beyond` it turns to face the target, and everywhere it walks straight at it,
//!   forward and sideways in one proportion, turning to the waypoint's heading near it.
//! * **A walk that barely sidesteps** (the T1 and the K1 before their learned sideways walks)
//!   faces the target until it is there: no sidestep, forward only while it faces the target
//!   within `walk_within` (slower the farther off), and turns hard only when slow (all of its
//!   turning range below `turn_below` of its forward range, `turn_at_speed` of it at speed):
//!   the T1 turning at its full rate while still walking 0.5 m/s fell. With one factor for
//!   both speeds it crawled (a few cm off its line the sidestep's limit scaled its forward
//!   speed down to centimetres a second).
//! * **Arriving**: within `tolerance` of the position the robot stops and turns to the heading,
//!   and the position counts as reached while it stays within twice the tolerance (turning in
//!   place moves a robot a little; without this the T1 circled its waypoints) — three times for
//!   a walk that barely sidesteps (`hold`), which drifts more turning in place by hip yaw and
//!   cannot step back to the waypoint while it turns.

use gait::omni::{Command, OmniSettings};
use std::collections::VecDeque;

pub use gait::steer::wrap;

/// A walk sidesteps to its targets when its sidestep covers the position tolerance in this many
/// seconds; otherwise it faces each target until it is there.
pub const SIDESTEP_S: f64 = 2.0;

/// The go-to-target controller's gains and tolerances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoTo {
    /// Speed per metre of position error (1/s).
    pub gain: f64,
    /// Turning rate per radian of heading error (1/s).
    pub turn_gain: f64,
    /// Beyond this distance the robot faces the target while it walks (m).
    pub face_beyond: f64,
    /// Position tolerance (m).
    pub tolerance: f64,
    /// Heading tolerance (rad).
    pub heading_tolerance: f64,
    /// A walk that barely sidesteps turns at its full rate only below this share of its
    /// forward range, and near the target not at all above twice it.
    pub turn_below: f64,
    /// A walk that barely sidesteps, facing the target at speed (above twice `turn_below`): the
    /// share of its turning range it may use.
    pub turn_at_speed: f64,
    /// The walk's lag behind its commands, in gait periods, that braking allows for.
    pub lag_periods: f64,
    /// Far from the target, the robot walks forward only while it faces the target within this
    /// angle (rad), at cos(π/2 · error / angle) of its speed; beyond it, it turns first.
    pub walk_within: f64,
    /// A walk that barely sidesteps holds a reached waypoint's position while it stays within
    /// this many tolerances of it (a walk that sidesteps: twice): the K1 drifted 0.35 m turning
    /// 2.4 rad in place at a slalom gate, left twice the tolerance just short of the heading,
    /// and circled the gate instead of finishing its turn.
    pub hold: f64,
}

impl Default for GoTo {
    fn default() -> Self {
        GoTo {
            gain: 1.0,
            turn_gain: 1.5,
            face_beyond: 0.5,
            tolerance: 0.2,
            heading_tolerance: 0.3,
            turn_below: 0.1,
            turn_at_speed: 0.25,
            lag_periods: 3.0,
            walk_within: std::f64::consts::FRAC_PI_4,
            hold: 3.0,
        }
    }
}

/// What the controller remembers of the walk: the poses of the last gait period.
#[derive(Debug, Clone)]
pub struct Steering {
    period: f64,
    /// (t, x, y, unwrapped heading), oldest first, spanning at most one period.
    poses: VecDeque<[f64; 4]>,
    /// The waypoint whose position the robot reached and has not left (by twice the tolerance,
    /// or [`GoTo::hold`] times):
    /// only its heading is left to turn to.
    arrived: Option<[f64; 3]>,
}

impl Steering {
    /// Memory for a walk whose steps repeat every `period` seconds (its gait's period).
    pub fn new(period: f64) -> Steering {
        Steering {
            period: period.max(1e-9),
            poses: VecDeque::new(),
            arrived: None,
        }
    }

    /// The walk's lag: one gait period (s).
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Records the pose (x, y, heading) measured at time `t` (s, increasing).
    pub fn observe(&mut self, t: f64, pose: [f64; 3]) {
        let h = match self.poses.back() {
            Some(last) => last[3] + wrap(pose[2] - last[3]),
            None => pose[2],
        };
        self.poses.push_back([t, pose[0], pose[1], h]);
        while let Some(first) = self.poses.front() {
            if t - first[0] > self.period + 1e-9 {
                self.poses.pop_front();
            } else {
                break;
            }
        }
    }

    /// The pose to steer on: the latest position and the heading averaged over the last period
    /// plus its trend (the last period's turning rate times the average's age), wrapped.
    pub fn pose(&self) -> [f64; 3] {
        let Some(last) = self.poses.back() else {
            return [0.0; 3];
        };
        let n = self.poses.len() as f64;
        let (mt, mh) = self
            .poses
            .iter()
            .fold((0.0, 0.0), |(st, sh), p| (st + p[0] / n, sh + p[3] / n));
        let heading = mh + self.rate() * (last[0] - mt);
        [last[1], last[2], wrap(heading)]
    }

    /// The turning rate over the last period (rad/s; 0 before two poses).
    pub fn rate(&self) -> f64 {
        match (self.poses.front(), self.poses.back()) {
            (Some(a), Some(b)) if b[0] > a[0] => (b[3] - a[3]) / (b[0] - a[0]),
            _ => 0.0,
        }
    }

    /// The speed over the last period (m/s, the distance between its ends over its span; 0
    /// before two poses).
    pub fn speed(&self) -> f64 {
        match (self.poses.front(), self.poses.back()) {
            (Some(a), Some(b)) if b[0] > a[0] => (b[1] - a[1]).hypot(b[2] - a[2]) / (b[0] - a[0]),
            _ => 0.0,
        }
    }
}

impl GoTo {
    /// The command that takes the walk remembered by `steering` to `target` (x, y, heading),
    /// within `settings`' range, and whether the target is reached. Once within `tolerance` of
    /// the target's position the robot only turns to its heading, as long as it stays within
    /// twice the tolerance (`hold` times, for a walk that barely sidesteps: turning in place
    /// moves a robot).
    pub fn command(
        &self,
        settings: &OmniSettings,
        steering: &mut Steering,
        target: [f64; 3],
    ) -> (Command, bool) {
        let pose = steering.pose();
        let dist = (target[0] - pose[0]).hypot(target[1] - pose[1]);
        let hold = if self.sidesteps(settings) {
            2.0
        } else {
            self.hold
        };
        if dist < self.tolerance {
            steering.arrived = Some(target);
        } else if dist > hold * self.tolerance || steering.arrived != Some(target) {
            steering.arrived = None;
        }
        let arrived = steering.arrived.is_some();
        self.command_at(
            settings,
            pose,
            steering.speed(),
            self.lag_periods * steering.period(),
            arrived,
            target,
        )
    }

    /// Whether a walk sidesteps to its targets: SIDESTEP_S of its sidestep cover the position
    /// tolerance.
    fn sidesteps(&self, settings: &OmniSettings) -> bool {
        settings.range.lateral * SIDESTEP_S >= self.tolerance
    }

    /// The command from `pose` (x, y, heading) at `speed` (m/s) for a walk that lags `lag`
    /// seconds behind its commands; `arrived`: the target's position counts as reached.
    pub fn command_at(
        &self,
        settings: &OmniSettings,
        pose: [f64; 3],
        speed: f64,
        lag: f64,
        arrived: bool,
        target: [f64; 3],
    ) -> (Command, bool) {
        let (dx, dy) = (target[0] - pose[0], target[1] - pose[1]);
        let dist = dx.hypot(dy);
        let final_err = wrap(target[2] - pose[2]);
        let at = arrived || dist < self.tolerance;
        if at && final_err.abs() < self.heading_tolerance {
            return (Command::STOP, true);
        }
        let r = &settings.range;
        let (s, c) = pose[2].sin_cos();
        // The error in the robot's frame.
        let (ex, ey) = (c * dx + s * dy, -s * dx + c * dy);
        // A walk sidesteps when SIDESTEP_S of its sidestep cover the position tolerance; one
        // that does not faces the target until it is there.
        let sidesteps = self.sidesteps(settings);
        let facing = !at && (dist > self.face_beyond || !sidesteps);
        let bearing_err = wrap(dy.atan2(dx) - pose[2]);
        let (mut vx, mut vy) = (self.gain * ex, self.gain * ey);
        if at {
            (vx, vy) = (0.0, 0.0);
        }
        // A walk without sidestep or backward commands (range 0) gets none.
        if !sidesteps {
            vy = 0.0;
        }
        if vx < 0.0 && r.backward == 0.0 {
            vx = 0.0;
        }
        // No faster than the robot can stop in the distance left with the walk's deceleration
        // limit a, counting the walk's lag τ: v·τ + v²/(2a) = d.
        let a = settings.accel[0].max(1e-9);
        let brake = a * (-lag + (lag * lag + 2.0 * dist / a).sqrt());
        let lim_x = if vx >= 0.0 { r.forward } else { r.backward };
        let k_x = lim_x.min(brake) / vx.abs().max(1e-12);
        let k = if sidesteps {
            // One factor for both, so the robot walks straight at the target.
            k_x.min(r.lateral / vy.abs().max(1e-12)).min(1.0)
        } else if facing {
            // Forward no faster than it faces the target.
            let facing_share = if bearing_err.abs() < self.walk_within {
                (std::f64::consts::FRAC_PI_2 * bearing_err / self.walk_within).cos()
            } else {
                0.0
            };
            (k_x * facing_share).min(1.0)
        } else {
            k_x.min(1.0)
        };
        // The share of the turning range the robot may use at its speed: near the target all of
        // it below `turn_below` of its forward range and none above twice that (it turns to the
        // waypoint's heading once it has slowed down); facing the target, a walk that sidesteps
        // all of it, one that does not at least `turn_at_speed`.
        let slow = (self.turn_below * r.forward).max(1e-9);
        let share = (2.0 - speed / slow).clamp(0.0, 1.0);
        let (wz, share) = match (facing, sidesteps) {
            (true, true) => (self.turn_gain * bearing_err, 1.0),
            (true, false) => (self.turn_gain * bearing_err, share.max(self.turn_at_speed)),
            (false, true) => (self.turn_gain * final_err, 1.0),
            (false, false) => (self.turn_gain * final_err, share),
        };
        let turn = r.turn * share;
        (
            Command {
                vx: vx * k,
                vy: vy * k,
                wz: wz.clamp(-turn, turn),
            },
            false,
        )
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use gait::omni::Range;

    /// A small walk's settings that sidesteps, for the tests here and the course's.
    pub(crate) fn settings() -> OmniSettings {
        OmniSettings {
            range: Range {
                forward: 0.4,
                backward: 0.2,
                lateral: 0.1,
                turn: 0.6,
            },
            stride_zero: 0.0,
            backward_stride: 1.0,
            lateral_roll: 0.1,
            turn_stride: 0.5,
            turn_stride_zero: None,
            forward_speeds: None,
            turn_stride_fast: None,
            turn_yaw: 0.0,
            yaw_roll: [[0.0; 2]; 2],
            accel: [0.5, 0.5, 2.0],
            backward_speeds: None,
            sideways_speeds: None,
            backward_accel: None,
            heading_gain: None,
            combined: None,
            lateral_ankle: 1.0,
            straight_speed: None,
        }
    }

    /// Runs an ideal robot (moving exactly as commanded, `lag` seconds late) from `pose` to
    /// `target`; the time it took, its final pose and the largest forward command.
    fn drive(g: &GoTo, s: &OmniSettings, target: [f64; 3], lag: f64) -> (f64, [f64; 3], f64) {
        let dt = 0.02;
        let mut steering = Steering::new(0.5);
        let mut pose = [0.0, 0.0, 0.0];
        let mut late = VecDeque::from(vec![Command::STOP; (lag / dt).round() as usize]);
        let mut top: f64 = 0.0;
        for k in 0..5000 {
            steering.observe(k as f64 * dt, pose);
            let (c, done) = g.command(s, &mut steering, target);
            if done {
                return (k as f64 * dt, pose, top);
            }
            s.check_command(c).unwrap();
            top = top.max(c.vx);
            late.push_back(c);
            let c = late.pop_front().unwrap();
            let (sn, cs) = pose[2].sin_cos();
            pose[0] += (cs * c.vx - sn * c.vy) * dt;
            pose[1] += (sn * c.vx + cs * c.vy) * dt;
            pose[2] += c.wz * dt;
        }
        panic!("not reached: {pose:?}");
    }

    #[test]
    fn the_go_to_controller_reaches_a_waypoint_on_an_ideal_robot() {
        let g = GoTo::default();
        let s = settings();
        let mut barely = settings();
        barely.range.lateral = 0.005;
        for target in [[2.0, -1.0, 1.0], [-1.0, 0.5, 3.0], [0.0, 0.6, 0.0]] {
            for (s, lag) in [(&s, 0.0), (&s, 0.3), (&barely, 0.0), (&barely, 0.3)] {
                let (t, pose, top) = drive(&g, s, target, lag);
                assert!(t < 30.0, "{target:?} {lag}: {t}");
                let err = (pose[0] - target[0]).hypot(pose[1] - target[1]);
                assert!(err < g.tolerance, "{target:?} {lag}: {pose:?}");
                // Judged on the period-averaged heading (its trend added back), which runs a
                // little ahead of a turn that slows down.
                let head = wrap(pose[2] - target[2]);
                assert!(
                    head.abs() < 1.1 * g.heading_tolerance,
                    "{target:?} {lag}: {head}"
                );
                assert!(top > 0.0);
            }
        }
    }

    #[test]
    fn a_walk_that_barely_sidesteps_faces_a_target_beside_it() {
        let g = GoTo::default();
        let mut s = settings();
        s.range.lateral = 0.005;
        // 0.4 m to the left: within face_beyond, far beyond what 0.005 m/s covers.
        let (c, done) = g.command_at(&s, [0.0, 0.0, 0.0], 0.0, 0.5, false, [0.0, 0.4, 0.0]);
        assert!(!done);
        assert_eq!(c.vy, 0.0);
        assert!(c.wz > 0.5, "{c:?}");
        // The same target with a walk that sidesteps: it sidesteps.
        let (c, _) = g.command_at(
            &settings(),
            [0.0, 0.0, 0.0],
            0.0,
            0.5,
            false,
            [0.0, 0.4, 0.0],
        );
        assert!(c.vy > 0.05 && c.wz == 0.0, "{c:?}");
    }

    #[test]
    fn a_walk_that_barely_sidesteps_holds_a_reached_waypoint_longer() {
        let g = GoTo::default();
        let target = [1.0, 0.0, -1.5];
        let mut barely = settings();
        barely.range.lateral = 0.005;
        for (s, hold) in [(settings(), 2.0), (barely, g.hold)] {
            // Reached, then drifted away while turning, short of the hold and beyond it.
            for (drift, held) in [(hold - 0.1, true), (hold + 0.1, false)] {
                let mut steering = Steering::new(0.5);
                steering.observe(0.0, [target[0], target[1], 1.0]);
                let _ = g.command(&s, &mut steering, target);
                assert_eq!(steering.arrived, Some(target));
                let away = [target[0] - drift * g.tolerance, target[1], 1.0];
                let mut steering_away = steering.clone();
                steering_away.observe(0.5, away);
                steering_away.observe(1.0, away);
                let (c, _) = g.command(&s, &mut steering_away, target);
                assert_eq!(steering_away.arrived.is_some(), held, "{hold} {drift}");
                // Held: it only turns (clockwise, to −1.5 rad).
                if held {
                    assert!(c.vx == 0.0 && c.vy == 0.0 && c.wz < 0.0, "{c:?}");
                }
            }
        }
    }

    #[test]
    fn the_robot_brakes_for_its_lag_and_turns_once_slow() {
        let g = GoTo::default();
        let mut s = settings();
        s.range.lateral = 0.005;
        s.accel[0] = 0.1;
        let ahead = [1.0, 0.0, 0.0];
        let (now, _) = g.command_at(&s, [0.0; 3], 0.0, 0.0, false, ahead);
        let (late, _) = g.command_at(&s, [0.0; 3], 0.0, 1.0, false, ahead);
        assert!(late.vx < now.vx, "{late:?} {now:?}");
        // At the waypoint, facing away from its heading: turns when slow, not at speed.
        let turn = [0.1, 0.0, 1.5];
        let (slow, _) = g.command_at(&s, [0.0; 3], 0.0, 0.5, false, turn);
        let (fast, _) = g.command_at(&s, [0.0; 3], 0.4, 0.5, false, turn);
        assert_eq!(slow.wz, s.range.turn);
        assert_eq!(fast.wz, 0.0);
    }

    #[test]
    fn the_steering_heading_averages_out_the_steps_sway() {
        // Walking straight at 0.5 m/s with a heading that swings ±0.25 rad once a period.
        let period = 0.6;
        let mut st = Steering::new(period);
        let dt = 0.02;
        for k in 0..200 {
            let t = k as f64 * dt;
            let sway = 0.25 * (2.0 * std::f64::consts::PI * t / period).sin();
            st.observe(t, [0.5 * t, 0.0, 0.3 + sway]);
        }
        let p = st.pose();
        assert!((p[2] - 0.3).abs() < 0.02, "{p:?}");
        assert!((st.speed() - 0.5).abs() < 0.02, "{}", st.speed());
        // Turning at 1 rad/s: the average plus its trend is the heading now.
        let mut st = Steering::new(period);
        for k in 0..200 {
            let t = k as f64 * dt;
            st.observe(t, [0.0, 0.0, wrap(t)]);
        }
        assert!((wrap(st.pose()[2] - wrap(199.0 * dt))).abs() < 1e-9);
        assert!((st.rate() - 1.0).abs() < 1e-9);
    }
}
