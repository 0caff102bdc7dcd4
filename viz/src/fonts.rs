//! The bundled font: DejaVu Sans (assets/fonts, Bitstream Vera licence), registered with
//! plotters as `sans-serif`, so that no picture depends on the fonts of the machine.

use std::sync::Once;

/// DejaVu Sans 2.37, from Debian's fonts-dejavu-core.
pub static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Register the bundled font (once per process).
pub fn register() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, DEJAVU_SANS)
            .unwrap_or_else(|_| panic!("the bundled DejaVu Sans parses"));
    });
}
