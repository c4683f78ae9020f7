//! One module per subcommand.

pub mod bench;
pub mod critical;
pub mod output;
pub mod simulate;
