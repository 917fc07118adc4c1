//! `deltaspace render` (the figures of a saved map folder, redrawn) and `deltaspace pose`
//! (the robot alone).

use std::path::{Path, PathBuf};

use deltaspace_model::Geometry;

use crate::figures::{
    resolve_pose, xy_layers, FigureRenderer, FigureSettings, MapToDraw, Pose, PoseRequest,
    ViewOptions,
};
use crate::{choose, load_map_folder, resolve_model, Accelerator, Backend, Error, GpuError};

/// The figures are drawn on the GPU: a missing adapter is an error here.
pub(crate) fn renderer(
    adapter: Option<&str>,
    accelerator: &dyn Accelerator,
    origin: &str,
) -> Result<Box<dyn FigureRenderer>, Error> {
    choose(Backend::Gpu, adapter, accelerator)
        .and_then(|chosen| chosen.gpu()?.renderer())
        .map_err(|err: GpuError| {
            Error::input(
                origin,
                format!("the figures are drawn on the GPU and none could be opened: {err}"),
            )
        })
}

/// Redraws the figures of the map folder `dir` into `out` (default `dir`).
pub fn render_folder(
    dir: &Path,
    out: Option<&Path>,
    settings: &FigureSettings,
    adapter: Option<&str>,
    accelerator: &dyn Accelerator,
) -> Result<Vec<PathBuf>, Error> {
    let saved = load_map_folder(dir)?;
    xy_layers(&saved.grid, &saved.summary, settings.z)?;
    resolve_pose(&saved.model, settings.pose, "pose")?;
    let renderer = renderer(adapter, accelerator, "render")?;
    let map = MapToDraw {
        grid: &saved.grid,
        arrays: &saved.arrays,
        summary: &saved.summary,
        model: &saved.model,
    };
    renderer.map_figures(out.unwrap_or(dir), map, settings)
}

/// What `pose` drew.
pub struct PoseOutcome {
    pub geometry: Geometry,
    pub pose: Pose,
    pub path: PathBuf,
}

/// Draws `robot` at `request` into `out` (default deltaspace-out/<robot>/pose.png).
pub fn draw_pose(
    robot: &str,
    request: PoseRequest,
    origin: &str,
    out: Option<&Path>,
    view: &ViewOptions,
    adapter: Option<&str>,
    accelerator: &dyn Accelerator,
) -> Result<PoseOutcome, Error> {
    let (geometry, model) = resolve_model(robot)?;
    let pose = resolve_pose(&model, request, origin)?;
    let renderer = renderer(adapter, accelerator, "pose")?;
    let path = out.map(Path::to_path_buf).unwrap_or_else(|| {
        PathBuf::from("deltaspace-out")
            .join(&geometry.name)
            .join("pose.png")
    });
    renderer.pose_figure(&path, &model, &pose, view)?;
    Ok(PoseOutcome {
        geometry,
        pose,
        path,
    })
}
