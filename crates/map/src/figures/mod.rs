//! What the figures draw, as the map layer decides it: the metric, the pose, the camera and
//! size, and the trait the GPU layer implements to draw them.

mod layers;
mod metric;
mod pose;

use std::path::{Path, PathBuf};

use deltaspace_model::{GridSpec, Model};

pub use layers::{centre_index, layer_for_z, nearest_index, xy_layers};
pub use metric::{category, data_range, Metric, CATEGORY_NAMES};
pub use pose::{resolve_pose, Pose, PoseRequest};

use crate::{Error, MapArrays, PhaseTime, Progress, Summary};

/// Camera and size of a 3D figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewOptions {
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
    pub size: (u32, u32),
}

/// What to draw, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FigureSettings {
    pub metric: Metric,
    /// z of the XY slice; `None`: the widest disc's layer and the largest cylinder's mid-plane.
    pub z: Option<f64>,
    pub pose: PoseRequest,
    pub view: ViewOptions,
}

/// A full map as its figures draw it: the grid and per-sample arrays, the summary (the layers
/// the slices show and the facts their legends print) and the robot it was computed for.
#[derive(Debug, Clone, Copy)]
pub struct MapToDraw<'a> {
    pub grid: &'a GridSpec,
    pub arrays: &'a MapArrays,
    pub summary: &'a Summary,
    pub model: &'a Model,
}

/// What [`FigureRenderer::map_figures`] drew: the files, in order, and its steps' times
/// (each figure drawn, the PNGs encoded, the files written), which add up to its time.
#[derive(Debug, Clone, Default)]
pub struct DrawnFigures {
    pub paths: Vec<PathBuf>,
    pub phases: Vec<PhaseTime>,
}

/// Draws figures off-screen (deltaspace-gpu implements it on any wgpu adapter).
pub trait FigureRenderer {
    /// Every map figure of `settings` into `out` (slice_xy/xz/yz.png, view3d.png, and
    /// slice_xy_mid.png when the largest cylinder's mid-plane is another layer), its steps
    /// shown to `progress`; returns their paths and how long each step took.
    fn map_figures(
        &self,
        out: &Path,
        map: MapToDraw,
        settings: &FigureSettings,
        progress: &dyn Progress,
    ) -> Result<DrawnFigures, Error>;
    /// The most host memory [`FigureRenderer::map_figures`] adds while it draws a map of
    /// `grid` (see [`crate::MemoryEstimate`]).
    fn host_memory(&self, grid: &GridSpec, settings: &FigureSettings) -> u64;
    /// The robot alone at `pose` into the PNG `path`.
    fn pose_figure(
        &self,
        path: &Path,
        model: &Model,
        pose: &Pose,
        view: &ViewOptions,
    ) -> Result<(), Error>;
}
