//! Build script shared by the packages that link MuJoCo into binaries or tests (mujoco-rs never
//! sets an rpath). It embeds the fetched library's folder, and `$ORIGIN` for a binary shipped beside
//! its library, so that `cargo run`, `cargo test` and the built binary start without
//! LD_LIBRARY_PATH. It also records the git commit (TFSWALK_COMMIT) for the provenance of
//! learned walks, with `-dirty` appended when tracked files differ from that commit (a binary
//! built from uncommitted code must not claim a commit's name).
fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}:$ORIGIN");
    }
    println!("cargo::rerun-if-changed=../../.git/HEAD");
    println!("cargo::rerun-if-changed=../../.git/refs/heads");
    println!("cargo::rerun-if-changed=../../.git/index");
    for tree in ["crates", "robots", "protocols", "build"] {
        println!("cargo::rerun-if-changed=../../{tree}");
    }
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let commit = match git(&["rev-parse", "--short=12", "HEAD"]) {
        None => "unknown".to_string(),
        Some(c) => match git(&["status", "--porcelain", "--untracked-files=no"]) {
            Some(changes) if !changes.is_empty() => format!("{c}-dirty"),
            _ => c,
        },
    };
    println!("cargo::rustc-env=TFSWALK_COMMIT={commit}");
}
