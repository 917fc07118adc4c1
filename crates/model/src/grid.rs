//! The sample grid of a map: a box, a step and the dims, x fastest, then y, then z.

use crate::errors::GridError;
use crate::limits::MAX_LENGTH_MM;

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

/// The smallest step s with (a/s + 1)(b/s + 1) ≤ `limit` samples in a layer of `widths`
/// (a, b) mm: the positive root of a·b·u² + (a + b)·u + 1 − limit = 0 in u = 1/s.
fn smallest_layer_step((a, b): (f64, f64), limit: f64) -> f64 {
    let (quadratic, linear) = (a * b, a + b);
    let u =
        (-linear + (linear * linear + 4.0 * quadratic * (limit - 1.0)).sqrt()) / (2.0 * quadratic);
    1.0 / u
}

/// The smallest step (rounded up) at which `bounds` holds at most u32::MAX samples along
/// each axis and [`MAX_LAYER_SAMPLES`] in a layer (the box already checked).
fn smallest_step(bounds: BoxMm) -> f64 {
    let width = |axis: usize| bounds[2 * axis + 1] - bounds[2 * axis];
    let along = (0..3).map(|axis| width(axis) / (u32::MAX as f64 - 1.0));
    let layer = smallest_layer_step((width(0), width(1)), MAX_LAYER_SAMPLES as f64);
    rounded_up(along.fold(layer, f64::max))
}

/// `x` rounded up in its fifth significant digit, so that the step printed is accepted.
fn rounded_up(x: f64) -> f64 {
    let scale = 10f64.powi(x.log10().floor() as i32 - 4);
    (x / scale).ceil() * scale * (1.0 + 1e-12)
}

impl GridSpec {
    /// A grid covering `bounds` with `step`; the last sample on each axis is at or before the
    /// upper bound. Refuses a step that is not finite and > 0, and an empty or inverted box.
    pub fn from_box(bounds: BoxMm, step: f64) -> Result<Self, GridError> {
        let step = check_step(step)?;
        let mut dims = [0u32; 3];
        for axis in 0..3 {
            let (lo, hi) = (bounds[2 * axis], bounds[2 * axis + 1]);
            if !(lo.abs() <= MAX_LENGTH_MM && hi.abs() <= MAX_LENGTH_MM && lo < hi) {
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
                    count,
                    limit: u32::MAX as u64,
                    step,
                    min_step: smallest_step(bounds),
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
                count: grid.layer_len() as f64,
                limit: MAX_LAYER_SAMPLES,
                step,
                min_step: smallest_step(bounds),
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

/// `step` if it is a grid step (in (0, 1e6] mm, as box bounds are): the one place that rule
/// lives.
pub fn check_step(step: f64) -> Result<f64, GridError> {
    if step.is_finite() && step > 0.0 && step <= MAX_LENGTH_MM {
        Ok(step)
    } else {
        Err(GridError::BadStep { step })
    }
}
