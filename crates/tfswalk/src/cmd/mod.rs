//! One module per subcommand, plus the helpers they share.
pub mod gait;
pub mod optim;
pub mod util;
