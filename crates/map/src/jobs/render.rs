//! `deltaspace render` (the figures of a saved map folder, redrawn) and `deltaspace pose`
//! (the robot alone).

use std::path::{Path, PathBuf};

use deltaspace_model::Geometry;

use super::file_safe;
use crate::figures::{
    resolve_pose, xy_layers, FigureRenderer, FigureSettings, MapToDraw, Pose, PoseRequest,
    ViewOptions,
};
use crate::output::parent_of;
use crate::{
    choose, load_map_folder, lock_folder, resolve_model, Accelerator, Backend, Error, GpuError,
    InsideFolder, LockMode, Progress,
};

/// The figures are drawn on the GPU: a missing adapter is an error here.
pub(crate) fn renderer(
    adapter: Option<&str>,
    accelerator: &dyn Accelerator,
    origin: &str,
) -> Result<Box<dyn FigureRenderer>, Error> {
    choose(Backend::Gpu, adapter, accelerator)
        .and_then(|chosen| chosen.gpu()?.renderer())
        .map_err(|err: GpuError| {
            let message = match err {
                GpuError::CannotDraw { .. } => err.to_string(),
                err => format!("the figures are drawn on the GPU and none could be opened: {err}"),
            };
            Error::input(origin, message)
        })
}

/// Redraws the figures of the map folder `dir` into `out` (default `dir`), each file
/// atomically, under the folder locks of `crate::swap` (`dir` exclusively when the figures
/// go into it, else shared, and `out` exclusively): no map replaces `dir` meanwhile.
pub fn render_folder(
    dir: &Path,
    out: Option<&Path>,
    settings: &FigureSettings,
    adapter: Option<&str>,
    accelerator: &dyn Accelerator,
    progress: &dyn Progress,
) -> Result<Vec<PathBuf>, Error> {
    let into_dir = match out {
        None => true,
        Some(out) => match (std::fs::canonicalize(dir), std::fs::canonicalize(out)) {
            (Ok(dir), Ok(out)) => dir == out,
            _ => false,
        },
    };
    // A folder that is not there has no lock; loading it says what is wrong.
    let _dir_lock = match std::fs::metadata(dir) {
        Ok(meta) if meta.is_dir() => {
            let mode = if into_dir {
                LockMode::Exclusive
            } else {
                LockMode::Shared
            };
            Some(lock_folder(dir, dir, mode)?)
        }
        _ => None,
    };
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
    match out {
        Some(out) if !into_dir => {
            let folder = InsideFolder::open(out, out, LockMode::Exclusive)?;
            let written = renderer.map_figures(out, map, settings, progress)?;
            folder.finish()?;
            Ok(written.paths)
        }
        _ => Ok(renderer.map_figures(dir, map, settings, progress)?.paths),
    }
}

/// What `pose` drew.
pub struct PoseOutcome {
    pub geometry: Geometry,
    pub pose: Pose,
    pub path: PathBuf,
}

/// Draws `robot` at `request` into `out` (default deltaspace-out/<robot>/pose.png, the
/// name sanitised by [`file_safe`]), holding a shared lock of the folder the PNG sits in.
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
    let renderer = renderer(adapter, accelerator, "the robot figure")?;
    let path = out.map(Path::to_path_buf).unwrap_or_else(|| {
        PathBuf::from("deltaspace-out")
            .join(file_safe(geometry.name()))
            .join("pose.png")
    });
    let holder = parent_of(&path);
    let folder = InsideFolder::open(holder, holder, LockMode::Shared)?;
    renderer.pose_figure(&path, &model, &pose, view)?;
    folder.finish()?;
    Ok(PoseOutcome {
        geometry,
        pose,
        path,
    })
}
