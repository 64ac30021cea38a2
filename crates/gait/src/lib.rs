//! The paper's truncated-Fourier-series (TFS) walking models as pure functions of time.
//!
//! * [`model`] — the models SM, AM, CM and their parameters, in the paper's order and names, and
//!   XM: CM plus seven extra Fourier terms (this project's, not the paper's; zero terms give CM).
//! * [`space`] — search spaces (Table 1, Table 9, custom) with named bounds and unit-cube mapping.
//! * [`tfs`] — the gait equations (eq. 1, 2, 5, 6; XM's terms added to them), the start-up ramp and
//!   joint targets.
//! * [`file`](mod@file) — gait files (JSON) with optional transfer adjustments.
//! * [`preset`](mod@preset) — the paper's published best parameter sets (Tables 6 and 10).
//! * [`steer`] — heading hold: optional closed-loop steering (this project's, not the paper's).
//! * [`balance`] — balance feedback: ankle and hip corrections from the torso's tilt and rate
//!   (this project's, not the paper's).
//! * [`timing`] — step timing: the pattern's clock sped up or slowed down from foot touchdowns
//!   (this project's).
//! * [`pace`] — the speed servo: the stride adapted to keep a commanded speed (this project's).
//! * [`sidestep`] — the sidestep term: hip rolls that step the walk sideways (this project's).
//! * [`omni`] — the commanded walk: forward, backward, sideways and turning speed set a straight
//!   walk's terms, played under changing commands with rate limits (this project's).
//! * [`template`] — a walk without its parameter values (model, knee, heading hold, start-up).
//! * [`serde_field`] — defaults and skip predicates of the files' optional numeric fields.
//!
//! # Sign conventions (the one place they are defined)
//! Every angle this crate produces is in radians and is a rotation about an axis of the *torso* frame
//! (X forward, Y to the robot's left, Z up), right-hand rule:
//! * **pitch** joints (hip pitch, knee, ankle pitch, shoulder pitch) rotate about +Y. A negative hip
//!   pitch swings the thigh forward (flexion); a positive knee bends the knee (shank backwards); a
//!   positive shoulder pitch swings the arm backwards. So the paper's Oh ∈ [−1.5, 0] crouches forward
//!   and Ok ≥ 0 bends the knees, as its tables imply.
//! * **ankle pitch** keeps the sole parallel to the torso: θa = −(θh + θk) (the three pitch axes are
//!   parallel, so the sole's pitch relative to the torso is the sum θh + θk + θa = 0).
//! * **roll** joints (hip roll, ankle roll) rotate about +X. Roll joints are *mirrored*: for the left
//!   leg a positive hip roll moves the foot outwards (to the left); the right leg's roll is the negated
//!   value, so the same positive constant E makes the mirror-image motion on the right side.
//!   The ankle roll counter-rotates the hip roll of the same leg (θar = −θhr), keeping the sole
//!   parallel to the torso in the coronal plane.
//! * XM's **sway** (Ss, Sc) is added to both hip rolls with the same raw sign (not mirrored), ankle
//!   rolls counter-rotating: both legs lean the same way and the torso moves sideways, upright.
//! * **hip yaw** joints (optional; the commanded walk's turning) rotate the leg about +Z, not
//!   mirrored: positive turns that leg's toes to the robot's left on both sides. The straight
//!   walks hold them at 0.
//! * the **right** side follows its left twin shifted by half a period: f_right(t) = f_left(t + T/2).
//!
//! A robot maps these onto its own joints with one sign per joint (see the `sim` crate's robot files).
//!
//! ```
//! // The paper's best Robonova-I CM walk (Table 6), sampled at t = 2 s.
//! let walk = gait::preset("paper:robonova-cm-pso").unwrap().gait();
//! let targets = walk.targets(2.0);
//! assert_eq!(targets.len(), gait::NUM_GAIT_JOINTS);
//! assert!(targets.iter().all(|q| q.is_finite()));
//! ```

pub mod balance;
pub mod file;
pub mod model;
pub mod omni;
pub mod pace;
pub mod preset;
pub mod serde_field;
pub mod sidestep;
pub mod space;
pub mod steer;
pub mod template;
pub mod tfs;
pub mod timing;

pub use balance::{Balance, BalanceState};
pub use file::{GaitFile, GaitFileError, Transfer};
pub use model::{Model, Param, Params};
pub use pace::{Pace, SpeedServo};
pub use preset::{LEARNED, PAPER_PRESET_KNEE, PRESETS, preset, preset_names};
pub use sidestep::Sidestep;
pub use space::{Bound, ParamError, SearchSpace};
pub use steer::{HeadingFilter, HeadingHold};
pub use template::WalkTemplate;
pub use tfs::{
    GAIT_JOINTS, Gait, GaitJoint, JointTargets, KneeVariant, NUM_GAIT_JOINTS, PAPER_RAMP_STEPS,
    StartUp, WALK_JOINTS, walk_targets,
};
pub use timing::{StepClock, StepTiming};
