//! Build script shared by the packages that link MuJoCo into binaries or tests (mujoco-rs never
//! sets an rpath). It embeds the fetched library's folder, and `$ORIGIN` for a binary shipped beside
//! its library, so that `cargo run`, `cargo test` and the built binary start without
//! LD_LIBRARY_PATH. It also records the git commit (TFSWALK_COMMIT) for the provenance of
//! learned walks.
fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}:$ORIGIN");
    }
    println!("cargo::rerun-if-changed=../../.git/HEAD");
    println!("cargo::rerun-if-changed=../../.git/refs/heads");
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    println!("cargo::rustc-env=TFSWALK_COMMIT={commit}");
}
