//! The sample grid of a map: a box, a step and the dims, x fastest, then y, then z.

use crate::errors::GridError;
use crate::kinematics::{evaluate, Model};

/// An axis-aligned box in mm: `[x0, x1, y0, y1, z0, z1]`, inclusive.
pub type BoxMm = [f64; 6];

/// Samples at `origin + step·(i, j, k)` for `i < nx, j < ny, k < nz`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSpec {
    /// Position of sample (0, 0, 0), mm.
    pub origin: [f64; 3],
    /// Spacing in mm, the same on every axis.
    pub step: f64,
    /// Sample counts (nx, ny, nz).
    pub dims: [u32; 3],
}

/// Beyond this many samples per layer a layer index no longer fits the GPU's u32 arithmetic.
pub const MAX_LAYER_SAMPLES: u64 = 1 << 31;

impl GridSpec {
    /// A grid covering `bounds` with `step`; the last sample on each axis is at or before the
    /// upper bound. Refuses a step that is not finite and > 0, and an empty or inverted box.
    pub fn from_box(bounds: BoxMm, step: f64) -> Result<Self, GridError> {
        let step = check_step(step)?;
        let mut dims = [0u32; 3];
        for axis in 0..3 {
            let (lo, hi) = (bounds[2 * axis], bounds[2 * axis + 1]);
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(GridError::BadBox {
                    axis: ["x", "y", "z"][axis],
                    low: lo,
                    high: hi,
                });
            }
            // The tiny slack keeps a bound that is an exact multiple of the step inside.
            let count = ((hi - lo) / step * (1.0 + 1e-12)).floor() + 1.0;
            if count > u32::MAX as f64 {
                return Err(GridError::TooManySamples {
                    what: "samples along one axis",
                    count: count as u64,
                    limit: u32::MAX as u64,
                });
            }
            dims[axis] = count as u32;
        }
        let grid = GridSpec {
            origin: [bounds[0], bounds[2], bounds[4]],
            step,
            dims,
        };
        if grid.layer_len() > MAX_LAYER_SAMPLES {
            return Err(GridError::TooManySamples {
                what: "samples in one z layer",
                count: grid.layer_len(),
                limit: MAX_LAYER_SAMPLES,
            });
        }
        Ok(grid)
    }

    pub fn nx(&self) -> u32 {
        self.dims[0]
    }
    pub fn ny(&self) -> u32 {
        self.dims[1]
    }
    pub fn nz(&self) -> u32 {
        self.dims[2]
    }

    /// Samples in one z layer.
    pub fn layer_len(&self) -> u64 {
        self.dims[0] as u64 * self.dims[1] as u64
    }

    pub fn len(&self) -> u64 {
        self.layer_len() * self.dims[2] as u64
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Position of sample (i, j, k), mm.
    pub fn position(&self, i: u32, j: u32, k: u32) -> [f64; 3] {
        [
            self.origin[0] + self.step * i as f64,
            self.origin[1] + self.step * j as f64,
            self.origin[2] + self.step * k as f64,
        ]
    }

    /// z of layer k, mm.
    pub fn layer_z(&self, k: u32) -> f64 {
        self.origin[2] + self.step * k as f64
    }

    /// The box spanned by the samples.
    pub fn bounds(&self) -> BoxMm {
        let last = self.position(self.nx() - 1, self.ny() - 1, self.nz() - 1);
        [
            self.origin[0],
            last[0],
            self.origin[1],
            last[1],
            self.origin[2],
            last[2],
        ]
    }

    /// Radius of the largest centred (x = y = 0) disc inside the box's xy extent, mm.
    pub fn inscribed_radius(&self) -> f64 {
        let b = self.bounds();
        [-b[0], b[1], -b[2], b[3]]
            .into_iter()
            .fold(f64::INFINITY, f64::min)
            .max(0.0)
    }
}

/// `step` if it is a grid step (finite and > 0 mm): the one place that rule lives.
pub fn check_step(step: f64) -> Result<f64, GridError> {
    if step.is_finite() && step > 0.0 {
        Ok(step)
    } else {
        Err(GridError::BadStep { step })
    }
}

/// `bounds` snapped outward to multiples of `step`, so that the z axis is a grid node.
pub fn snap_box(mut bounds: BoxMm, step: f64) -> BoxMm {
    for (index, value) in bounds.iter_mut().enumerate() {
        let cells = *value / step;
        *value = step
            * if index % 2 == 0 {
                cells.floor()
            } else {
                cells.ceil()
            };
    }
    bounds
}

/// The default box snapped outward to multiples of `step` (see [`snap_box`]).
pub fn snapped_default_box(model: &Model, step: f64) -> BoxMm {
    snap_box(default_box(model), step)
}

/// A step giving about `samples` samples over `bounds`.
pub fn step_for_samples(bounds: &BoxMm, samples: u64) -> f64 {
    let volume = (bounds[1] - bounds[0]) * (bounds[3] - bounds[2]) * (bounds[5] - bounds[4]);
    (volume / samples.max(1) as f64).cbrt()
}

/// A box that provably contains every reachable point: leg i's platform point lies within
/// rod_length of the segment of its sphere centres over the stroke, so inside that capsule's
/// bounding box; the reachable set lies in the intersection of the three.
pub fn capsule_box(model: &Model) -> BoxMm {
    let (stroke_min, stroke_max) = model.stroke();
    let rod = model.geometry.rod_length;
    let mut bounds = [f64::NEG_INFINITY, f64::INFINITY].repeat(3);
    for leg in 0..3 {
        let a = model.sphere_centre(leg, stroke_min).to_array();
        let b = model.sphere_centre(leg, stroke_max).to_array();
        for axis in 0..3 {
            bounds[2 * axis] = bounds[2 * axis].max(a[axis].min(b[axis]) - rod);
            bounds[2 * axis + 1] = bounds[2 * axis + 1].min(a[axis].max(b[axis]) + rod);
        }
    }
    [
        bounds[0], bounds[1], bounds[2], bounds[3], bounds[4], bounds[5],
    ]
}

/// Cells per axis of the coarse scan that tightens the capsule box.
const TIGHTEN_CELLS: u32 = 96;
/// Cells per side of the face scans that grow a tightened box back over thin features
/// (workspace tips and cusps) that the coarse scan stepped over.
const FACE_CELLS: u32 = 400;

/// The default map box: the capsule box, tightened to the reachable samples of a coarse f64
/// scan and grown by two coarse cells on every side; then every face on which a finer scan
/// still finds a reachable sample moves out by a coarse cell until none does (never beyond
/// the capsule box, which provably contains the workspace). The tests check on presets and
/// random geometries that a fine map has no reachable sample on the faces of this box.
/// Returns the capsule box itself when the coarse scan finds nothing.
pub fn default_box(model: &Model) -> BoxMm {
    let capsule = capsule_box(model);
    let extent = (0..3)
        .map(|axis| capsule[2 * axis + 1] - capsule[2 * axis])
        .fold(0.0, f64::max);
    let coarse_step = extent / TIGHTEN_CELLS as f64;
    let Ok(coarse) = GridSpec::from_box(capsule, coarse_step) else {
        return capsule;
    };
    let mut found = [f64::INFINITY, f64::NEG_INFINITY].repeat(3);
    let mut any = false;
    for k in 0..coarse.nz() {
        for j in 0..coarse.ny() {
            for i in 0..coarse.nx() {
                let p = coarse.position(i, j, k);
                if evaluate(model, glam::DVec3::from_array(p)).reachable {
                    any = true;
                    for axis in 0..3 {
                        found[2 * axis] = found[2 * axis].min(p[axis]);
                        found[2 * axis + 1] = found[2 * axis + 1].max(p[axis]);
                    }
                }
            }
        }
    }
    if !any {
        return capsule;
    }
    let margin = 2.0 * coarse_step;
    // The reachable set can touch the capsule box (a rod lying along an axis, D = 0), so the
    // limit a face may grow to is the capsule box plus the same margin.
    let mut limit = capsule;
    for axis in 0..3 {
        limit[2 * axis] -= margin;
        limit[2 * axis + 1] += margin;
    }
    let capsule = limit;
    let mut tight = [0.0; 6];
    for axis in 0..3 {
        tight[2 * axis] = (found[2 * axis] - margin).max(capsule[2 * axis]);
        tight[2 * axis + 1] = (found[2 * axis + 1] + margin).min(capsule[2 * axis + 1]);
    }
    // Centre x and y on the axis so that centred discs are not clipped by an off-centre box.
    for axis in 0..2 {
        let half = tight[2 * axis].abs().max(tight[2 * axis + 1].abs());
        tight[2 * axis] = -half;
        tight[2 * axis + 1] = half;
    }
    grow_faces(model, tight, capsule, coarse_step)
}

/// Moves out each face of `bounds` that has a reachable sample on a fine scan of it.
fn grow_faces(model: &Model, mut bounds: BoxMm, capsule: BoxMm, coarse_step: f64) -> BoxMm {
    for _ in 0..4 * TIGHTEN_CELLS {
        let mut grown = false;
        for face in 0..6 {
            let at_limit = if face % 2 == 0 {
                bounds[face] <= capsule[face]
            } else {
                bounds[face] >= capsule[face]
            };
            if !at_limit && face_has_reachable(model, &bounds, face) {
                let outward = if face % 2 == 0 {
                    -coarse_step
                } else {
                    coarse_step
                };
                bounds[face] += outward;
                grown = true;
            }
        }
        if !grown {
            break;
        }
    }
    bounds
}

fn face_has_reachable(model: &Model, bounds: &BoxMm, face: usize) -> bool {
    use rayon::prelude::*;
    let axis = face / 2;
    let (u, v) = match axis {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    };
    let at = bounds[face];
    let span = |a: usize| (bounds[2 * a], bounds[2 * a + 1] - bounds[2 * a]);
    let ((u0, du), (v0, dv)) = (span(u), span(v));
    (0..=FACE_CELLS).into_par_iter().any(|i| {
        (0..=FACE_CELLS).any(|j| {
            let mut p = [0.0; 3];
            p[axis] = at;
            p[u] = u0 + du * i as f64 / FACE_CELLS as f64;
            p[v] = v0 + dv * j as f64 / FACE_CELLS as f64;
            evaluate(model, glam::DVec3::from_array(p)).reachable
        })
    })
}
