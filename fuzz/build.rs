//! The fuzz targets link MuJoCo (through sim): embed the fetched library's folder as an rpath, as
//! the workspace's build/rpath.rs does for its binaries.
fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
    }
}
