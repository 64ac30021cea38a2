//! Build script shared by the packages that link MuJoCo into binaries or tests (see
//! shared notes: mujoco-rs never sets an rpath). It embeds the fetched library's folder, and
//! `$ORIGIN` for a binary shipped beside its library, so that `cargo run`, `cargo test` and the built
//! binary start without LD_LIBRARY_PATH.
fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}:$ORIGIN");
    }
}
