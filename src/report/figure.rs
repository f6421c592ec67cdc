//! What every report's figures share: the font and the size. Text is drawn with ab_glyph from
//! the bundled DejaVu Sans (`assets/fonts/DejaVuSans.ttf`, embedded in the binary and
//! registered once as "sans-serif"), so the plots look the same on every machine and need no
//! system fonts.

use std::io;
use std::sync::OnceLock;

use plotters::style::{FontStyle, register_font};

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
/// The family the bundled font is registered as.
pub const FAMILY: &str = "sans-serif";

/// A wide figure's size, pixels.
pub const WIDE: (u32, u32) = (1400, 700);

/// A plotting failure as an I/O error.
pub fn io_error(e: impl std::fmt::Display) -> io::Error {
    io::Error::other(format!("plot: {e}"))
}

/// Register the bundled font (once per process).
pub fn ensure_font() -> io::Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        Err(io_error("the bundled DejaVu Sans font does not load"))
    }
}
