//! A coarse scan of the workspace for the path figure: its bounding box and boundary cells.
//! The CPU reference on a modest grid; the GPU map will supersede it.

use glam::DVec3;

use deltaspace_model::{evaluate, Model};

/// Cells per axis of the 3D scan: enough to show the shape around a path.
pub const SCAN_CELLS: usize = 44;

/// The reachable region's bounding box and boundary cells, from a coarse grid.
pub struct Workspace {
    pub min: DVec3,
    pub max: DVec3,
    pub boundary: Vec<DVec3>,
}

/// Scans a box in `cells`³ steps; returns the reachable cell centres' box and boundary.
pub fn scan(model: &Model, min: DVec3, max: DVec3, cells: usize) -> Option<Workspace> {
    let step = (max - min) / cells as f64;
    let at = |i: usize, j: usize, k: usize| {
        min + step * DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5)
    };
    let index = |i: usize, j: usize, k: usize| (k * cells + j) * cells + i;
    let mut reachable = vec![false; cells * cells * cells];
    for k in 0..cells {
        for j in 0..cells {
            for i in 0..cells {
                reachable[index(i, j, k)] = evaluate(model, at(i, j, k)).reachable;
            }
        }
    }
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    let mut boundary = Vec::new();
    for k in 0..cells {
        for j in 0..cells {
            for i in 0..cells {
                if !reachable[index(i, j, k)] {
                    continue;
                }
                let p = at(i, j, k);
                lo = lo.min(p);
                hi = hi.max(p);
                let edge = [i, j, k].iter().any(|&c| c == 0 || c + 1 == cells);
                let open = edge
                    || !reachable[index(i - 1, j, k)]
                    || !reachable[index(i + 1, j, k)]
                    || !reachable[index(i, j - 1, k)]
                    || !reachable[index(i, j + 1, k)]
                    || !reachable[index(i, j, k - 1)]
                    || !reachable[index(i, j, k + 1)];
                if open {
                    boundary.push(p);
                }
            }
        }
    }
    (lo.x <= hi.x).then_some(Workspace {
        min: lo - step,
        max: hi + step,
        boundary,
    })
}

/// Where the platform centre can possibly be: within a rod length of any sphere centre.
pub fn search_box(model: &Model) -> (DVec3, DVec3) {
    let (stroke_min, stroke_max) = model.stroke();
    let rod = model.geometry.rod_length;
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for leg in 0..3 {
        for q in [stroke_min, stroke_max] {
            let centre = model.sphere_centre(leg, q);
            lo = lo.min(centre - DVec3::splat(rod));
            hi = hi.max(centre + DVec3::splat(rod));
        }
    }
    (lo, hi)
}
