//! MuJoCo's messages go to `tracing`, not to a MUJOCO_LOG.TXT in the current folder (its own test
//! binary: the handler and the working directory are process globals).

use sim::mujoco_rs::wrappers::mj_logging::log_warning;

#[test]
fn mujoco_warnings_leave_no_log_file_once_routed() {
    let dir = std::env::temp_dir().join(format!("sim-mjlog-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::env::set_current_dir(&dir).unwrap();
    let log = dir.join("MUJOCO_LOG.TXT");
    // MuJoCo's default: the warning lands in the current folder.
    log_warning("a warning before routing");
    assert!(
        log.exists(),
        "MuJoCo's default handler writes MUJOCO_LOG.TXT"
    );
    std::fs::remove_file(&log).unwrap();
    // SAFETY: this test binary runs this one test; no other thread uses MuJoCo.
    unsafe { sim::route_mujoco_log() };
    log_warning("a warning after routing");
    assert!(!log.exists(), "routed, MuJoCo writes no log file");
}
