//! The font every PNG picture uses (plotters' bitmap backend draws text only with a
//! registered TTF; it panics without one).

use std::sync::Once;

use plotters::style::{register_font, FontStyle};

static FONT: Once = Once::new();

/// Registers DejaVu Sans (shipped in `assets/`, license beside it) as "sans-serif", once.
pub(crate) fn ensure_font() {
    FONT.call_once(|| {
        // The font is a valid TTF compiled into the binary; registration can only fail on
        // a malformed font, which the tests would show.
        let _ = register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../../assets/DejaVuSans.ttf"),
        );
    });
}
