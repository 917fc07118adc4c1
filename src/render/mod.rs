//! Figures, drawn off-screen on the GPU and labelled with plotters: slice maps (XY, XZ, YZ)
//! coloured by a metric, a 3D view of the reachable volume with the robot in it, and the
//! robot alone. Works on any wgpu adapter, Mesa's llvmpipe (Vulkan or GL) included; the
//! same map on the same adapter gives byte-identical PNGs.

pub mod camera;
pub mod colormap;
pub mod distance;
pub mod facts;
pub mod field;
pub mod figure;
pub mod font;
pub mod gpu;
pub mod legend;
pub mod metric;
pub mod robot;
pub mod saved;
pub mod scene;
pub mod shaders;
pub mod slice;
pub mod slice_figure;
pub mod view3d;
pub mod view_figure;

use std::path::{Path, PathBuf};

pub use facts::MapFacts;
pub use gpu::Renderer;
pub use metric::Metric;
pub use robot::PoseRequest;
pub use view_figure::ViewOptions;

use crate::commands::render::FigureArgs;
use crate::errors::CommandError;
use crate::grid::GridSpec;
use crate::kinematics::Model;
use crate::output::write_bytes_atomic;
use crate::workspace::{MapArrays, Summary, WorkspaceMap};
use scene::{centre_index, xy_layers, MapScene};
use slice::Plane;

/// What to draw, validated (see [`FigureArgs::settings`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FigureSettings {
    pub metric: Metric,
    /// z of the XY slice; `None`: the widest disc's layer and the largest cylinder's mid-plane.
    pub z: Option<f64>,
    pub pose: PoseRequest,
    pub view: ViewOptions,
}

/// The figures `map` writes into `out` (slice_xy/xz/yz.png, view3d.png, and slice_xy_mid.png
/// when the largest cylinder's mid-plane is another layer); returns their paths. Without
/// per-sample arrays (`--summary-only`) or without a GPU adapter it writes none and says so
/// on stderr; bad figure options are errors either way. The figures are drawn on the adapter
/// whose name contains `adapter` (the map's `--adapter`), else the environment's choice.
pub fn render_map_figures(
    out: &Path,
    map: &WorkspaceMap,
    summary: &Summary,
    model: &Model,
    args: &FigureArgs,
    adapter: Option<&str>,
) -> Result<Vec<PathBuf>, CommandError> {
    let settings = args.settings()?;
    let facts = MapFacts::from(summary);
    check_settings(&map.grid, &facts, model, &settings)?;
    let Some(arrays) = &map.arrays else {
        eprintln!("note: figures skipped: a --summary-only map has no per-sample arrays to draw");
        return Ok(Vec::new());
    };
    let renderer = match Renderer::new(adapter) {
        Ok(renderer) => renderer,
        Err(err) => {
            eprintln!("note: figures skipped (they are drawn on the GPU): {err}");
            return Ok(Vec::new());
        }
    };
    write_map_figures(&renderer, out, &map.grid, arrays, &facts, model, &settings)
}

/// Refuses a `--z` outside the grid or a `--pose` outside the stroke, before any GPU work.
pub fn check_settings(
    grid: &GridSpec,
    facts: &MapFacts,
    model: &Model,
    settings: &FigureSettings,
) -> Result<(), CommandError> {
    xy_layers(grid, facts, settings.z)?;
    robot::resolve_pose(model, settings.pose, "--pose")?;
    Ok(())
}

/// Draws every map figure into `out` with `renderer`.
pub fn write_map_figures(
    renderer: &Renderer,
    out: &Path,
    grid: &GridSpec,
    arrays: &MapArrays,
    facts: &MapFacts,
    model: &Model,
    settings: &FigureSettings,
) -> Result<Vec<PathBuf>, CommandError> {
    let layers = xy_layers(grid, facts, settings.z)?;
    let pose = robot::resolve_pose(model, settings.pose, "--pose")?;
    let scene = MapScene::new(grid, arrays, facts, model, settings.metric)?;
    std::fs::create_dir_all(out).map_err(|err| CommandError::io(out.display(), err))?;
    let size = settings.view.size;
    let marks: Vec<f64> = layers.iter().map(|&k| grid.layer_z(k)).collect();
    let mut written = Vec::new();
    let mut save = |name: &str, canvas: &figure::Canvas| -> Result<(), CommandError> {
        let path = out.join(name);
        write_bytes_atomic(&path, &canvas.encode_png()?)?;
        written.push(path);
        Ok(())
    };
    for (n, &k) in layers.iter().enumerate() {
        let figure = slice_figure::slice_figure(renderer, &scene, Plane::Xy, k, size, &[])?;
        save(
            if n == 0 {
                "slice_xy.png"
            } else {
                "slice_xy_mid.png"
            },
            &figure.canvas,
        )?;
    }
    let xz = slice_figure::slice_figure(
        renderer,
        &scene,
        Plane::Xz,
        centre_index(grid, 1),
        size,
        &marks,
    )?;
    save("slice_xz.png", &xz.canvas)?;
    let yz = slice_figure::slice_figure(
        renderer,
        &scene,
        Plane::Yz,
        centre_index(grid, 0),
        size,
        &marks,
    )?;
    save("slice_yz.png", &yz.canvas)?;
    let view = view_figure::view_figure(renderer, Some(&scene), model, &pose, &settings.view)?;
    save("view3d.png", &view.canvas)?;
    Ok(written)
}

/// Draws the robot alone at `request` into the PNG `path`.
pub fn write_pose_figure(
    renderer: &Renderer,
    path: &Path,
    model: &Model,
    request: PoseRequest,
    origin: &str,
    view: &ViewOptions,
) -> Result<robot::Pose, CommandError> {
    let pose = robot::resolve_pose(model, request, origin)?;
    let figure = view_figure::view_figure(renderer, None, model, &pose, view)?;
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|err| CommandError::io(parent.display(), err))?;
    }
    write_bytes_atomic(path, &figure.canvas.encode_png()?)?;
    Ok(pose)
}
