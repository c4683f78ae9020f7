//! A spinner on stderr for long solves: elapsed time and what is being solved, ticking while
//! the solver works (drawn only on a terminal; lines printed through it always appear).

use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

/// A ticking spinner showing `message`, or a hidden one when `quiet`.
pub fn spinner(quiet: bool, message: String) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new_spinner();
    bar.set_style(
        ProgressStyle::with_template("{spinner} {elapsed:>4} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    bar.set_message(message);
    bar.enable_steady_tick(Duration::from_millis(250));
    bar
}
