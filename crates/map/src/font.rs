//! The one font every figure uses, shipped in `assets/fonts/` (DejaVu Sans, see its
//! licence file there) so that text renders on a fresh machine with no system fonts.

use std::sync::Once;

static REGISTER: Once = Once::new();

/// The family name to pass to plotters' text styles.
pub const FAMILY: &str = "sans-serif";

/// Registers the shipped font with plotters; call before drawing any text. Idempotent.
pub fn ensure_registered() {
    REGISTER.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
        plotters::style::register_font(FAMILY, plotters::style::FontStyle::Normal, bytes)
            .map_err(|_| "invalid font")
            .expect("the shipped DejaVuSans.ttf parses");
    });
}
