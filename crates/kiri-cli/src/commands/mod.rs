//! One module per subcommand.

pub mod bench;
pub mod output;
pub mod simulate;
