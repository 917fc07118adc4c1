//! The common grid of a sweep. One dispatch covers many designs only if they share a grid,
//! so the sweep uses one box for all: the union of every valid design's box
//! ([`design_box`], a coarse f64 scan on the CPU, so both backends share it), snapped to the
//! step (or the spec's `box`).

use rayon::prelude::*;

use deltaspace_model::{design_box, snap_box, BoxMm, Model};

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
    Some(snap_box(union, step))
}
