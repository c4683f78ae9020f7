//! One module per subcommand.

pub mod bench;
pub mod branches;
pub mod critical;
pub mod design;
pub mod gradient_study;
pub mod make_target;
pub mod output;
pub mod paper;
pub mod plot;
pub mod simulate;
