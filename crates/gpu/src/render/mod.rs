//! Figures, drawn off-screen on the GPU and labelled with plotters: slice maps (XY, XZ, YZ)
//! coloured by a metric, a 3D view of the reachable volume with the robot in it, and the
//! robot alone. Works on any wgpu adapter, Mesa's llvmpipe (Vulkan or GL) included; the
//! same map on the same adapter gives byte-identical PNGs.

mod bricks;
mod camera;
pub mod colormap;
mod distance;
mod distance_transform;
mod facts;
mod field;
pub mod figure;
mod files;
mod gpu;
pub(crate) mod labels;
mod legend;
mod lines;
pub(crate) mod robot;
pub mod scene;
pub(crate) mod shaders;
pub mod slice;
pub mod slice_figure;
mod target;
mod tiles;
pub(crate) mod view3d;
pub mod view_figure;

#[cfg(test)]
mod labels_tests;
#[cfg(test)]
mod tests;

use std::path::Path;

use deltaspace_map::figures::{
    centre_index, resolve_pose, xy_layers, DrawnFigures, FigureRenderer, FigureSettings, MapToDraw,
    Pose, ViewOptions,
};
use deltaspace_map::{write_bytes_atomic, Error, PhaseClock, Progress};
use deltaspace_model::{GridSpec, Model};
use files::FileWriter;
use rayon::prelude::*;

pub use facts::MapFacts;
pub use gpu::{can_draw, Renderer};
use scene::MapScene;
use slice::Plane;

/// Host bytes a pixel of the figure size costs while the figures are drawn: the 3D view's
/// supersampled target and its readback (`view3d::SUPERSAMPLE`² RGBA pixels each), the RGB
/// canvas, the PNG encoder's rows.
pub const BYTES_PER_PIXEL: u64 = 40;

/// Host bytes the figures take whatever their size: fonts, pipelines, the colour maps, and
/// the labels drawn so far (at most [`labels::LABEL_CACHE_BYTES`], 1 MiB, within the bound
/// fitted to the peaks measured with it).
pub const FIGURES_FIXED_BYTES: u64 = 24 << 20;
const _: () = assert!(labels::LABEL_CACHE_BYTES <= FIGURES_FIXED_BYTES / 16);

impl FigureRenderer for Renderer {
    fn map_figures(
        &self,
        out: &Path,
        map: MapToDraw,
        settings: &FigureSettings,
        progress: &dyn Progress,
    ) -> Result<DrawnFigures, Error> {
        write_map_figures(self, out, map, settings, progress)
    }

    /// The metric's copy (4 bytes a sample), the 3D view's volume ([`field::BYTES_PER_TEXEL`]
    /// a texel: its build, its texture and the upload), the canvases ([`BYTES_PER_PIXEL`]
    /// a pixel of the figure size) and [`FIGURES_FIXED_BYTES`]. The constants are bounds
    /// fitted to measurements on llvmpipe (CPU maps at 10, 4 and 2 mm, figures of 1200×900 to
    /// 4800×3600, after the 3D view's rework: 39 bytes a pixel, 31 a texel), held by
    /// tests/memory.rs.
    fn host_memory(&self, grid: &GridSpec, settings: &FigureSettings) -> u64 {
        let (width, height) = settings.view.size;
        let texels: u64 = field::field_dims(grid.dims, self.max_texture_3d())
            .1
            .iter()
            .map(|&n| n as u64)
            .product();
        let pixels = width as u64 * height as u64;
        4 * grid.len()
            + field::BYTES_PER_TEXEL * texels
            + BYTES_PER_PIXEL * pixels
            + FIGURES_FIXED_BYTES
    }

    fn pose_figure(
        &self,
        path: &Path,
        model: &Model,
        pose: &Pose,
        view: &ViewOptions,
    ) -> Result<(), Error> {
        let figure = view_figure::view_figure(self, None, model, pose, view)?;
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|err| Error::io(parent.display(), err))?;
        }
        write_bytes_atomic(path, &figure.canvas.encode_png()?).map_err(Error::from)
    }
}

/// Draws every map figure into `out` with `renderer`: the slices, then the 3D view. The
/// slices' PNGs are encoded on every thread while the view's volume is built, and their
/// canvases are freed before the view is drawn; the files are written in order by a thread
/// of their own ([`files::FileWriter`]).
pub fn write_map_figures(
    renderer: &Renderer,
    out: &Path,
    map: MapToDraw,
    settings: &FigureSettings,
    progress: &dyn Progress,
) -> Result<DrawnFigures, Error> {
    let mut clock = PhaseClock::start();
    let MapToDraw {
        grid,
        arrays,
        summary,
        model,
    } = map;
    let layers = xy_layers(grid, summary, settings.z)?;
    let pose = resolve_pose(model, settings.pose, "pose")?;
    let facts = MapFacts::from(summary);
    let scene = MapScene::new(grid, arrays, &facts, model, settings.metric)?;
    std::fs::create_dir_all(out).map_err(|err| Error::io(out.display(), err))?;
    let marks: Vec<f64> = layers.iter().map(|&k| grid.layer_z(k)).collect();
    let mut slices: Vec<(&str, Plane, u32, &[f64])> = Vec::new();
    for (n, &k) in layers.iter().enumerate() {
        let name = if n == 0 {
            "slice_xy.png"
        } else {
            "slice_xy_mid.png"
        };
        slices.push((name, Plane::Xy, k, &[]));
    }
    slices.push(("slice_xz.png", Plane::Xz, centre_index(grid, 1), &marks));
    slices.push(("slice_yz.png", Plane::Yz, centre_index(grid, 0), &marks));
    clock.mark("figures: scene");
    // Steps: each slice, the PNGs with the 3D view's volume, the 3D view, the files.
    progress.start("figures", "steps", slices.len() as u64 + 3);
    let mut step = 0;
    let mut mark = |clock: &mut PhaseClock, name: &str| {
        clock.mark(name);
        step += 1;
        progress.set(step);
    };
    let result = std::thread::scope(|scope| {
        let writer = FileWriter::spawn(scope);
        let drawn = (|| -> Result<(), Error> {
            let mut canvases = Vec::new();
            for &(name, plane, index, marks) in &slices {
                let size = settings.view.size;
                let figure =
                    slice_figure::slice_figure(renderer, &scene, plane, index, size, marks)?;
                canvases.push((name, figure.canvas));
                mark(&mut clock, &format!("figure {name}"));
            }
            let (encoded, field) = rayon::join(
                || {
                    canvases
                        .par_iter()
                        .map(|(_, canvas)| canvas.encode_png())
                        .collect::<Vec<_>>()
                },
                || view_figure::scene_field(renderer, &scene),
            );
            for ((name, _), png) in canvases.iter().zip(encoded) {
                writer.write(out.join(name), png?);
            }
            drop(canvases);
            mark(&mut clock, "figures: slice PNGs and the 3D view's volume");
            let volume = Some((&scene, &field));
            let view = view_figure::view_figure_of(renderer, volume, model, &pose, &settings.view)?;
            drop(field);
            writer.write(out.join("view3d.png"), view.canvas.encode_png()?);
            mark(&mut clock, "figure view3d.png");
            Ok(())
        })();
        // A failed write comes first: the drawing went on after it.
        let written = writer.finish()?;
        mark(&mut clock, "figures: files written");
        drawn.map(|()| written)
    });
    progress.finish();
    Ok(DrawnFigures {
        paths: result?,
        phases: clock.phases().to_vec(),
    })
}
