//! Shared pieces of the trajectory figures: the drawing-area types, the series key and PNG
//! output.

use std::path::Path;

use plotters::coord::CoordTranslate;
use plotters::prelude::*;

use crate::font::FAMILY;
use crate::Error;

pub type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;
pub type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// The key of `chart`'s labelled series as every trajectory chart draws it: on a pale box with
/// a grey border, at `position`, in `font_px` px type.
pub fn draw_series_key<'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, CT>,
    position: SeriesLabelPosition,
    font_px: u32,
) -> DrawResult {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font((FAMILY, font_px).into_font())
        .draw()?;
    Ok(())
}

/// Draws a `width`×`height` figure with `draw` and writes it to `path` as PNG.
pub fn render_png(
    path: &Path,
    width: u32,
    height: u32,
    draw: impl FnOnce(&Area) -> DrawResult,
) -> Result<(), Error> {
    crate::font::ensure_registered();
    let mut pixels = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        draw(&root).map_err(|err| Error::io(path.display(), err))?;
        root.present()
            .map_err(|err| Error::io(path.display(), err))?;
    }
    save_png(path, width, height, pixels)
}

/// Encodes an RGB buffer as PNG and writes it atomically.
pub fn save_png(path: &Path, width: u32, height: u32, pixels: Vec<u8>) -> Result<(), Error> {
    use image::ImageEncoder;
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image(&pixels, width, height, image::ExtendedColorType::Rgb8)
        .map_err(|err| Error::io(path.display(), err))?;
    crate::write_bytes_atomic(path, &bytes).map_err(Error::from)
}
