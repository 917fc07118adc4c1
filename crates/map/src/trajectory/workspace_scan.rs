//! A coarse scan of the workspace for the path figure: its bounding box and boundary cells,
//! from the one coarse scan of the model layer ([`ReachScan`]).

use glam::DVec3;

use deltaspace_model::{Model, ReachScan};

/// Cells per axis of the 3D scan: enough to show the shape around a path.
pub const SCAN_CELLS: usize = 44;

/// The reachable region's bounding box and boundary cells, from a coarse grid.
pub struct Workspace {
    pub min: DVec3,
    pub max: DVec3,
    pub boundary: Vec<DVec3>,
}

/// Scans the box [min, max] in `cells`³ cells; returns the reachable cell centres' box,
/// grown by a cell, and the boundary cells.
pub fn scan(model: &Model, min: DVec3, max: DVec3, cells: usize) -> Option<Workspace> {
    let scan = ReachScan::cells(model, min, max, cells);
    let bounds = scan.reachable_bounds()?;
    let lo = DVec3::new(bounds[0], bounds[2], bounds[4]);
    let hi = DVec3::new(bounds[1], bounds[3], bounds[5]);
    Some(Workspace {
        min: lo - scan.step,
        max: hi + scan.step,
        boundary: scan.boundary(),
    })
}
