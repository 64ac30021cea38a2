//! Helpers shared by the subcommands: the study's resolvers and the one atomic write.

pub use study::walks::{apply_transfer, load_gait};
pub use study::write_atomic;
