//! Figures: charts drawn with plotters (and, later, GPU-rendered views).

pub mod font;

use std::path::{Path, PathBuf};

use crate::commands::render::FigureArgs;
use crate::errors::CommandError;
use crate::kinematics::Model;
use crate::workspace::{Summary, WorkspaceMap};

/// The figures `map` writes into `out` (slice_xy/xz/yz.png, view3d.png); returns their paths.
// PLACEHOLDER until the renderer lands (rendering helper owns src/render/).
pub fn render_map_figures(
    _out: &Path,
    _map: &WorkspaceMap,
    _summary: &Summary,
    _model: &Model,
    _args: &FigureArgs,
) -> Result<Vec<PathBuf>, CommandError> {
    Ok(Vec::new())
}
