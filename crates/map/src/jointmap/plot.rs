//! The hit-density figure of a joint map: the XZ section at y = 0, log-scaled counts.

use std::path::Path;

use plotters::prelude::*;

use crate::font;
use crate::write_bytes_atomic;
use crate::Error;
use deltaspace_model::GridSpec;

/// Draws hits (x fastest) on the section nearest y = 0 into a PNG at `path`.
pub fn write_density_png(
    path: &Path,
    grid: &GridSpec,
    hits: &[u32],
    title: &str,
    size: (u32, u32),
) -> Result<(), Error> {
    font::ensure_registered();
    let [nx, ny, nz] = grid.dims;
    let j = ((-grid.origin[1] / grid.step).round().max(0.0) as u32).min(ny - 1);
    let section: Vec<u32> = (0..nz)
        .flat_map(|k| (0..nx).map(move |i| (i, k)))
        .map(|(i, k)| hits[(i + nx * (j + ny * k)) as usize])
        .collect();
    let max_log = section
        .iter()
        .map(|&h| ((h as f64) + 1.0).log10())
        .fold(0.0, f64::max)
        .max(1e-9);
    let bounds = grid.bounds();
    let mut pixels = vec![0u8; (size.0 * size.1 * 3) as usize];
    let draw = |pixels: &mut [u8]| -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::with_buffer(pixels, size).into_drawing_area();
        root.fill(&WHITE)?;
        let (plot, bar) = root.split_horizontally(size.0 - 140);
        let mut chart = ChartBuilder::on(&plot)
            .caption(title, (font::FAMILY, 22))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(64)
            .build_cartesian_2d(bounds[0]..bounds[1], bounds[5]..bounds[4])?;
        chart
            .configure_mesh()
            .x_desc("x (mm)")
            .y_desc("z (mm, down from the base plane)")
            .label_style((font::FAMILY, 14))
            .draw()?;
        let half = grid.step / 2.0;
        chart.draw_series(section.iter().enumerate().filter(|(_, &h)| h > 0).map(
            |(index, &h)| {
                let (i, k) = (index as u32 % nx, index as u32 / nx);
                let [x, _, z] = grid.position(i, j, k);
                let value = ((h as f64) + 1.0).log10() / max_log;
                Rectangle::new(
                    [(x - half, z - half), (x + half, z + half)],
                    ViridisRGB::get_color(value).filled(),
                )
            },
        ))?;
        let mut legend = ChartBuilder::on(&bar)
            .margin_top(48)
            .margin_bottom(60)
            .margin_right(12)
            .y_label_area_size(60)
            .caption("hits", (font::FAMILY, 16))
            .build_cartesian_2d(0.0..1.0, 0.0..max_log)?;
        legend
            .configure_mesh()
            .disable_x_mesh()
            .disable_x_axis()
            .y_desc("log10(1 + hits per voxel)")
            .label_style((font::FAMILY, 13))
            .draw()?;
        let steps = 128;
        legend.draw_series((0..steps).map(|s| {
            let a = max_log * s as f64 / steps as f64;
            let b = max_log * (s + 1) as f64 / steps as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                ViridisRGB::get_color(a / max_log).filled(),
            )
        }))?;
        root.present()?;
        Ok(())
    };
    draw(&mut pixels)
        .map_err(|err| Error::input(path.display(), format!("drawing failed: {err}")))?;
    let image =
        image::RgbImage::from_raw(size.0, size.1, pixels).expect("buffer of the image's size");
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|err| Error::io(path.display(), err))?;
    write_bytes_atomic(path, &png).map_err(Error::from)
}
