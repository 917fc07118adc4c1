//! The common grid of a sweep. One dispatch covers many designs only if they share a grid,
//! so the sweep uses one box for all: the union of every valid design's box, snapped to the
//! step (or the spec's `box`). A design's box comes from a coarse f64 scan of its capsule box
//! (see [`deltaspace_model::default_box`]), coarser than `map`'s with a wider margin: the scan of
//! thousands of designs must stay cheap beside the sweep itself, and the GPU kernel skips
//! whole tiles of the box that no design can reach, so a generous box costs little. The box
//! is computed with the f64 reference on the CPU, so both backends share it.

use rayon::prelude::*;

use deltaspace_model::{capsule_box, BoxMm, GridSpec};
use deltaspace_model::{evaluate, Model, Point};

/// Cells per axis of the coarse scan of one design.
pub const SCAN_CELLS: u32 = 24;
/// Margin around the reachable coarse samples, in coarse cells.
const MARGIN_CELLS: f64 = 2.0;

/// A box holding `model`'s workspace, centred on the z axis in x and y; `None` when the
/// coarse scan finds no reachable sample.
pub fn design_box(model: &Model) -> Option<BoxMm> {
    let capsule = capsule_box(model);
    let extent = (0..3)
        .map(|axis| capsule[2 * axis + 1] - capsule[2 * axis])
        .fold(0.0, f64::max);
    let coarse_step = extent / SCAN_CELLS as f64;
    let coarse = GridSpec::from_box(capsule, coarse_step).ok()?;
    let mut found = [f64::INFINITY, f64::NEG_INFINITY].repeat(3);
    for k in 0..coarse.nz() {
        for j in 0..coarse.ny() {
            for i in 0..coarse.nx() {
                let p = coarse.position(i, j, k);
                if evaluate(model, Point::from_array(p)).reachable {
                    for axis in 0..3 {
                        found[2 * axis] = found[2 * axis].min(p[axis]);
                        found[2 * axis + 1] = found[2 * axis + 1].max(p[axis]);
                    }
                }
            }
        }
    }
    if !found[0].is_finite() {
        return None;
    }
    let margin = MARGIN_CELLS * coarse_step;
    let mut tight = [0.0; 6];
    for axis in 0..3 {
        tight[2 * axis] = (found[2 * axis] - margin).max(capsule[2 * axis]);
        tight[2 * axis + 1] = (found[2 * axis + 1] + margin).min(capsule[2 * axis + 1]);
    }
    for axis in 0..2 {
        let half = tight[2 * axis].abs().max(tight[2 * axis + 1].abs());
        tight[2 * axis] = -half;
        tight[2 * axis + 1] = half;
    }
    Some(tight)
}

/// The union of the designs' boxes, snapped outward to multiples of `step` (so that the z
/// axis is a grid node, as in `map`'s default box); `None` when no design reaches anything.
pub fn common_box(models: &[&Model], step: f64) -> Option<BoxMm> {
    let boxes: Vec<BoxMm> = models.par_iter().filter_map(|m| design_box(m)).collect();
    let mut union = *boxes.first()?;
    for bounds in &boxes[1..] {
        for axis in 0..3 {
            union[2 * axis] = union[2 * axis].min(bounds[2 * axis]);
            union[2 * axis + 1] = union[2 * axis + 1].max(bounds[2 * axis + 1]);
        }
    }
    for (index, value) in union.iter_mut().enumerate() {
        let cells = *value / step;
        *value = step
            * if index % 2 == 0 {
                cells.floor()
            } else {
                cells.ceil()
            };
    }
    Some(union)
}
