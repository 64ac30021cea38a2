//! `tfswalk gait show|sample`: inspect a walk and sample its joint targets.

use super::util::{load_gait, write_atomic};
use anyhow::Result;
use clap::Subcommand;
use gait::{SearchSpace, WALK_JOINTS};
use std::fmt::Write;
use std::path::PathBuf;

/// Gait subcommands.
#[derive(Subcommand)]
pub enum GaitCmd {
    /// Print a walk's model, parameters (with units) and whether they lie inside the search space.
    Show {
        /// A gait file (JSON) or a preset name (e.g. paper:robonova-cm-pso).
        gait: String,
    },
    /// Write the joint targets (rad) as CSV: `t,left_hip_pitch,...`, time from the start of walking
    /// (after settling), with the start-up amplitude ramp applied.
    Sample {
        /// A gait file (JSON) or a preset name.
        gait: String,
        /// Seconds to sample.
        #[arg(long, default_value_t = 2.0)]
        duration: f64,
        /// Samples per second.
        #[arg(long, default_value_t = 100.0)]
        rate: f64,
        /// Write the CSV here instead of stdout.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// Runs a gait subcommand.
pub fn run(cmd: GaitCmd) -> Result<()> {
    match cmd {
        GaitCmd::Show { gait } => show(&gait),
        GaitCmd::Sample {
            gait,
            duration,
            rate,
            out,
        } => {
            study::limits::seconds("--duration", duration, true)?;
            study::limits::rate("--rate", rate)?;
            let csv = sample_csv(&load_gait(&gait)?.gait(), duration, rate);
            match out {
                Some(path) => write_atomic(&path, &csv),
                None => {
                    print!("{csv}");
                    Ok(())
                }
            }
        }
    }
}

fn show(arg: &str) -> Result<()> {
    let file = load_gait(arg)?;
    println!("gait:   {arg}");
    println!(
        "model:  {} ({} parameters)",
        file.model.name().to_uppercase(),
        file.model.dim()
    );
    println!("knee:   {:?}", file.knee);
    match file.heading {
        Some(h) => println!("steer:  heading hold, gain {} (closed loop)", h.gain),
        None => println!("steer:  none (open loop, as the paper)"),
    }
    if let Some(b) = &file.balance {
        let g = |[kp, kd]: [f64; 2]| format!("kp {kp:.3} kd {kd:.3}");
        println!(
            "balance: ankle pitch {}, hip pitch {}, ankle roll {}, hip roll {}, limit {} rad",
            g(b.ankle_pitch),
            g(b.hip_pitch),
            g(b.ankle_roll),
            g(b.hip_roll),
            b.saturation()
        );
    }
    if let Some(t) = &file.timing {
        println!(
            "timing: step timing, gain {:.3}, limit {} of a period, clearance {} m",
            t.gain,
            t.saturation(),
            t.lift()
        );
    }
    if let Some(p) = &file.pace {
        println!(
            "servo:  speed {} m/s, gain {}, stride in [{}, {}]",
            p.speed, p.gain, p.min, p.max
        );
    }
    println!(
        "ramp:   {} steps ({:.3} s){}",
        file.ramp_steps,
        file.gait().ramp_seconds(),
        if file.ramp_steps == gait::PAPER_RAMP_STEPS {
            " (the paper's)"
        } else {
            ""
        }
    );
    if let Some(d) = &file.description {
        println!("about:  {d}");
    }
    let space = file.search_space();
    println!(
        "{:<6} {:>10} {:<5} {:>18}",
        "param",
        "value",
        "unit",
        format!("bounds ({})", space.as_ref().map_or("none", |s| &s.name))
    );
    for p in file.model.params() {
        let bounds = space.as_ref().map_or(String::from("-"), |s| {
            let b = s.bound(*p);
            format!("[{}, {}]", b.lo, b.hi)
        });
        println!(
            "{:<6} {:>10.4} {:<5} {:>18}",
            p.name(),
            file.params.get(*p),
            p.unit(),
            bounds
        );
    }
    if !file.transfer.is_identity() {
        println!(
            "transfer: amplitude scale {}, period {}",
            file.transfer.amplitude_scale,
            file.transfer
                .period
                .map_or("unchanged".into(), |t| format!("{t} s"))
        );
    }
    let mut spaces: Vec<SearchSpace> = space.into_iter().collect();
    for s in [SearchSpace::table1(), SearchSpace::table9()] {
        if !spaces.iter().any(|x| x.name == s.name) {
            spaces.push(s);
        }
    }
    for space in spaces {
        match space.validate_params(file.model, &file.params) {
            Ok(()) => println!("bounds check ({}): ok", space.name),
            Err(e) => println!("bounds check ({}): {e}", space.name),
        }
    }
    Ok(())
}

/// The CSV text of a gait's targets sampled at `rate` Hz for `duration` s.
pub fn sample_csv(g: &gait::Gait, duration: f64, rate: f64) -> String {
    let mut s = String::from("t");
    for j in WALK_JOINTS {
        s.push(',');
        s.push_str(j.name());
    }
    s.push('\n');
    for (t, q) in g.sample(duration, rate) {
        write!(s, "{t:.6}").unwrap();
        for q in gait::walk_targets(&q) {
            write!(s, ",{q:.6}").unwrap();
        }
        s.push('\n');
    }
    s
}
