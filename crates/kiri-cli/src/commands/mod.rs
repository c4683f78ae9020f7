//! One module per subcommand, and the helpers they share: input checks, the mesh size
//! check, progress display, output files and plots.

pub mod bench;
pub mod bench_contact_stack;
pub mod bench_instabilities;
pub mod bench_reduced;
pub mod branches;
pub mod critical;
pub mod design;
pub mod gradient_study;
pub mod input;
pub mod make_target;
pub mod modes;
pub mod output;
pub mod paper;
pub mod pipeline;
pub mod plot;
pub mod progress;
pub mod reduced_output;
pub mod simulate;
pub mod size_check;
pub mod speed_error;
pub mod study;
pub mod wave_plot;
