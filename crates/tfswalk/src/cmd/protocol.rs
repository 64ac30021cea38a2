//! The experiment-protocol flags shared by `evaluate` and `optimize`: a protocol file, domain
//! randomization, pushes off, the command-tracking fitness.

use clap::Args;
use std::path::PathBuf;

/// How each run is set up (the paper's protocol unless changed here).
#[derive(Args, Clone, Debug, Default)]
pub struct ProtocolArgs {
    /// A protocol file (TOML, or JSON if it ends in .json) with any fields of sim's
    /// ExperimentConfig — settle_s, walk_s, punishments, posture_drift, [noise] (pose_xy, yaw_deg,
    /// actuator_sd, push_rate, push_force, push_duration), [randomization] (friction, mass,
    /// com_shift, servo_strength, servo_speed, latency_periods, joint_offset, backlash); the
    /// others keep the paper's defaults. A [randomization] table turns it on.
    #[arg(long, value_name = "FILE")]
    pub protocol: Option<PathBuf>,
    /// Domain randomization in every run (friction, masses, COM, servo strength/speed, latency,
    /// offsets, backlash): the protocol file's ranges, else the defaults in sim::noise.
    #[arg(long)]
    pub randomize: bool,
    /// Turn the random pushes off: the league server cannot push a robot, so T1/K1 walks are
    /// optimized and compared this way.
    #[arg(long)]
    pub no_push: bool,
    /// Score each run by how well it follows this command instead of eq. 9: vx,vy,wz (forward
    /// and left speed m/s, turning rate rad/s, counter-clockwise; e.g. 0,0,0.5 turns in place):
    /// progress along the commanded path − its position error − its heading error (1 m per rad)
    /// + 0.1·Δt − the paper's punishments. See docs/omni.md.
    #[arg(long, value_name = "VX,VY,WZ", value_parser = study::protocol::parse_command, allow_hyphen_values = true)]
    pub command: Option<[f64; 3]>,
}

impl ProtocolArgs {
    /// The protocol these flags name, as the study's value.
    pub fn spec(&self) -> study::ProtocolSpec {
        study::ProtocolSpec {
            file: self.protocol.clone(),
            randomize: self.randomize,
            no_push: self.no_push,
            command: self.command,
        }
    }
}
