//! One module per subcommand, plus the helpers they share.
pub mod bench;
pub mod course;
pub mod evaluate;
pub mod export;
pub mod gait;
pub mod optim;
pub mod optimize;
pub mod protocol;
pub mod push;
pub mod rcss;
pub mod replay;
pub mod report;
pub mod reproduce;
pub mod robot;
pub mod util;
