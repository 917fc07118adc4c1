//! Smooth fields whose 0.5 level is the workspace surface, from the binary reachability of
//! a map. The exact Euclidean distance transform (Felzenszwalb & Huttenlocher) gives each
//! texel its signed distance to the other class. That distance is nearly linear, so blurring
//! it barely moves the surface while it flattens the layer-by-layer terraces of the grid:
//! lightly for where the surface is, strongly for how it is shaded (its normal), since any
//! terrace left in the normal shows as rings.
//!
//! Every pass is separable and runs line by line on rayon ([`super::lines`]); the distances
//! are exact integers (texels², [`super::distance_transform`]), so the fields do not depend
//! on the threads that compute them.

use rayon::prelude::*;

use super::distance_transform::squared_distance;
use super::lines::{Bundle, Passes};

/// Half-width of the band over which the surface field ramps from 0 to 1, texels.
const BAND: f64 = 4.0;
/// The same for the shading field, whose blur is wider.
const SHADING_BAND: f64 = 10.0;
/// Passes of the [1, 2, 1] blur over the signed distance for the surface.
const SMOOTHING_PASSES: usize = 2;
/// Radius and passes of the box blur for the shading field: σ ≈ 3.5 texels.
const SHADING_BLUR: (usize, usize) = (3, 3);

/// The surface and shading fields: 0.5 half-way between a reachable texel (`occupancy` ≥
/// 0.5) and an unreachable neighbour, ramping linearly toward 1 inside and 0 outside.
pub fn surface_fields(occupancy: &[f32], dims: [usize; 3]) -> (Vec<f32>, Vec<f32>) {
    let mut work = Passes::default();
    let inside: Vec<bool> = occupancy.par_iter().map(|&o| o >= 0.5).collect();
    let outside: Vec<bool> = inside.par_iter().map(|&i| !i).collect();
    // One after the other, each on every thread: two at once would hold both transforms'
    // working buffers.
    let to_outside = squared_distance(&outside, dims, &mut work);
    drop(outside);
    let to_inside = squared_distance(&inside, dims, &mut work);
    let signed = |inside: bool, to_outside: f32, to_inside: f32, cap: f64| {
        let distance = if inside {
            (to_outside as f64).sqrt().min(cap) - 0.5
        } else {
            -((to_inside as f64).sqrt().min(cap) - 0.5)
        };
        distance as f32
    };
    let mut surface: Vec<f32> = (&inside, &to_outside, &to_inside)
        .into_par_iter()
        .map(|(&inside, &to_outside, &to_inside)| signed(inside, to_outside, to_inside, 2.0 * BAND))
        .collect();
    // The shading field takes the place of the distances to the outside.
    let mut shading = to_outside;
    (&mut shading, &inside, &to_inside)
        .into_par_iter()
        .for_each(|(slot, &inside, &to_inside)| {
            *slot = signed(inside, *slot, to_inside, 2.0 * SHADING_BAND);
        });
    drop((inside, to_inside));
    for _ in 0..SMOOTHING_PASSES {
        smooth_in(&mut surface, dims, &mut work);
    }
    for _ in 0..SHADING_BLUR.1 {
        box_blur_in(&mut shading, dims, SHADING_BLUR.0, &mut work);
    }
    let ramp = |field: &mut Vec<f32>, band: f64| {
        field
            .par_iter_mut()
            .for_each(|d| *d = (0.5 + *d as f64 / (2.0 * band)).clamp(0.0, 1.0) as f32);
    };
    ramp(&mut surface, BAND);
    ramp(&mut shading, SHADING_BAND);
    (surface, shading)
}

/// The mean over a (2·radius + 1)-texel window along each axis in turn, edges clamped: a
/// running sum in f64 along each line.
fn box_blur_in(field: &mut Vec<f32>, dims: [usize; 3], radius: usize, work: &mut Passes) {
    let width = (2 * radius + 1) as f64;
    let r = radius as isize;
    for axis in 0..3 {
        work.pass(field, dims, axis, |bundle, out| {
            let Bundle {
                values,
                n,
                width: lines,
            } = bundle;
            let row = |m: isize| &values[m.clamp(0, n as isize - 1) as usize * lines..][..lines];
            let mut sums = vec![0f64; lines];
            for m in -r..=r {
                for (sum, &value) in sums.iter_mut().zip(row(m)) {
                    *sum += value as f64;
                }
            }
            for (m, out_row) in out.chunks_mut(lines).enumerate() {
                let m = m as isize;
                let (entering, leaving) = (row(m + r + 1), row(m - r));
                for (((slot, sum), &enter), &leave) in
                    out_row.iter_mut().zip(&mut sums).zip(entering).zip(leaving)
                {
                    *slot = (*sum / width) as f32;
                    *sum += enter as f64 - leave as f64;
                }
            }
        });
    }
}

/// A [1, 2, 1]/4 blur along each axis (a linear field stays as it is).
#[cfg(test)]
fn smooth(values: &[f32], dims: [usize; 3]) -> Vec<f32> {
    let mut field = values.to_vec();
    smooth_in(&mut field, dims, &mut Passes::default());
    field
}

fn smooth_in(field: &mut Vec<f32>, dims: [usize; 3], work: &mut Passes) {
    for axis in 0..3 {
        work.pass(field, dims, axis, |bundle, out| {
            let Bundle { values, n, width } = bundle;
            if width == 1 {
                let last = n - 1;
                for (i, slot) in out.iter_mut().enumerate() {
                    let before = values[i.saturating_sub(1)];
                    let after = values[(i + 1).min(last)];
                    *slot = 0.25 * before + 0.5 * values[i] + 0.25 * after;
                }
                return;
            }
            let row = |m: usize| &values[m * width..][..width];
            for (m, out_row) in out.chunks_mut(width).enumerate() {
                let (before, here, after) =
                    (row(m.saturating_sub(1)), row(m), row((m + 1).min(n - 1)));
                for (((slot, &b), &h), &a) in out_row.iter_mut().zip(before).zip(here).zip(after) {
                    *slot = 0.25 * b + 0.5 * h + 0.25 * a;
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::distance_transform::tests::scattered_seeds;

    #[test]
    fn the_half_level_lies_between_the_classes() {
        // Reachable for i < 20 along x, far enough from the ends for the widest blur.
        let dims = [40, 3, 3];
        let occupancy: Vec<f32> = (0..360)
            .map(|t| if t % 40 < 20 { 1.0 } else { 0.0 })
            .collect();
        let (surface, shading) = surface_fields(&occupancy, dims);
        for field in [surface, shading] {
            let at = |i: usize| field[i + 40 * (1 + 3)];
            assert!(at(19) > 0.5 && at(20) < 0.5, "{} {}", at(19), at(20));
            assert!(((at(19) + at(20)) / 2.0 - 0.5).abs() < 1e-4);
            assert!(at(18) > at(19) && at(21) < at(20), "it ramps");
        }
    }

    /// The blurs line by line with index arithmetic, as they were written before the passes
    /// ran over whole rows: the row-wise passes must give the same bits.
    fn reference_blur(
        values: &[f32],
        dims: [usize; 3],
        op: &dyn Fn(&[f32], usize) -> f32,
    ) -> Vec<f32> {
        let mut current = values.to_vec();
        let strides = [1, dims[0], dims[0] * dims[1]];
        for axis in 0..3 {
            let mut next = current.clone();
            for start in 0..current.len() {
                if !(start / strides[axis]).is_multiple_of(dims[axis]) {
                    continue;
                }
                let line: Vec<f32> = (0..dims[axis])
                    .map(|i| current[start + i * strides[axis]])
                    .collect();
                for i in 0..dims[axis] {
                    next[start + i * strides[axis]] = op(&line, i);
                }
            }
            current = next;
        }
        current
    }

    #[test]
    fn the_row_wise_blurs_are_the_line_by_line_ones() {
        let dims = [17, 13, 11];
        let values: Vec<f32> = scattered_seeds(dims)
            .iter()
            .enumerate()
            .map(|(t, &s)| if s { 7.5 } else { (t % 29) as f32 * 0.37 - 4.0 })
            .collect();
        let smooth_line = |line: &[f32], i: usize| {
            let before = line[i.saturating_sub(1)];
            let after = line[(i + 1).min(line.len() - 1)];
            0.25 * before + 0.5 * line[i] + 0.25 * after
        };
        assert_eq!(
            smooth(&values, dims),
            reference_blur(&values, dims, &smooth_line)
        );
        let radius = 3isize;
        let box_line = |line: &[f32], i: usize| {
            // The running sum up to i, as the line-by-line blur kept it.
            let n = line.len() as isize;
            let at = |i: isize| line[i.clamp(0, n - 1) as usize] as f64;
            let mut sum: f64 = (-radius..=radius).map(at).sum();
            for m in 0..i as isize {
                sum += at(m + radius + 1) - at(m - radius);
            }
            (sum / 7.0) as f32
        };
        let mut blurred = values.clone();
        box_blur_in(&mut blurred, dims, 3, &mut Passes::default());
        assert_eq!(blurred, reference_blur(&values, dims, &box_line));
        // The comparison can fail: another radius does not match.
        let mut wider = values.clone();
        box_blur_in(&mut wider, dims, 4, &mut Passes::default());
        assert_ne!(wider, reference_blur(&values, dims, &box_line));
    }

    #[test]
    fn smoothing_keeps_a_constant_field() {
        let values = vec![0.7f32; 3 * 4 * 5];
        assert!(smooth(&values, [3, 4, 5])
            .iter()
            .all(|v| (v - 0.7).abs() < 1e-6));
    }
}
