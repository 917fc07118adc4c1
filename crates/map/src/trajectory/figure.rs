//! Shared pieces of the trajectory figures: the drawing-area types and PNG output.

use std::path::Path;

use plotters::prelude::*;

use crate::Error;

pub type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;
pub type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Encodes an RGB buffer as PNG and writes it atomically.
pub fn save_png(path: &Path, width: u32, height: u32, pixels: Vec<u8>) -> Result<(), Error> {
    use image::ImageEncoder;
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image(&pixels, width, height, image::ExtendedColorType::Rgb8)
        .map_err(|err| Error::io(path.display(), err))?;
    crate::write_bytes_atomic(path, &bytes).map_err(Error::from)
}
