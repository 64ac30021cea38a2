//! Helpers shared by the subcommands: the study's resolvers and the one atomic write.

pub use study::walks::load_gait;
pub use study::write_atomic;
