//! Helpers shared by the integration tests that drive the built `tfswalk` binary.
use std::process::{Command, Output};

/// Runs `tfswalk ARGS`.
pub fn tfswalk(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tfswalk"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Runs `tfswalk ARGS`, which must succeed; returns its standard output.
pub fn ok(args: &[&str]) -> String {
    let o = tfswalk(args);
    assert!(
        o.status.success(),
        "tfswalk {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}
