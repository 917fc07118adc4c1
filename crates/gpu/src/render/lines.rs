//! One operation applied to every line of a 3-D field along one axis, shared out over
//! rayon's threads. The separable passes of [`super::distance`] (distance transform, blurs)
//! are all of this shape. Each output line is computed from its input line alone, by the
//! same code whatever thread runs it, so the result does not depend on the threads.
//!
//! The operation receives a bundle of `width` parallel lines of `n` samples, sample `m` of
//! line `w` at `m * width + w`: a row along x is one line (width 1), a z layer is the nx
//! lines along y, and the nz rows of one y index form the nx lines along z. So the blurs run
//! over whole rows at a time and the lines need no gathering, except along z, where each
//! bundle is copied out of the layers and back, every write inside a chunk one thread owns.

use rayon::prelude::*;

/// A bundle of parallel lines: `n` samples each, `width` lines, sample `m` of line `w` at
/// `m * width + w`.
pub struct Bundle<'a> {
    pub values: &'a [f32],
    pub n: usize,
    pub width: usize,
}

/// The two buffers of a field's size that the lines along z pass through, kept from pass
/// to pass: a fresh buffer of this size costs a page fault per 4 KiB on its first writes,
/// which was a good part of the field's time.
#[derive(Debug, Default)]
struct Scratch {
    rows: Vec<f32>,
    results: Vec<f32>,
}

/// `op(input bundle, output)` over every line along `axis` of `values` (x fastest, `dims`
/// texels), into `out`, of the same length. The output has the layout of the input bundle.
fn map_lines<F>(
    values: &[f32],
    out: &mut [f32],
    scratch: &mut Scratch,
    dims: [usize; 3],
    axis: usize,
    op: F,
) where
    F: Fn(Bundle, &mut [f32]) + Sync,
{
    let [nx, ny, nz] = dims;
    let layer = nx * ny;
    if values.is_empty() {
        return;
    }
    match axis {
        0 => out
            .par_chunks_mut(nx)
            .zip(values.par_chunks(nx))
            .for_each(|(line_out, values)| {
                op(
                    Bundle {
                        values,
                        n: nx,
                        width: 1,
                    },
                    line_out,
                )
            }),
        1 => out
            .par_chunks_mut(layer)
            .zip(values.par_chunks(layer))
            .for_each(|(layer_out, values)| {
                op(
                    Bundle {
                        values,
                        n: ny,
                        width: nx,
                    },
                    layer_out,
                )
            }),
        _ => {
            let block = nx * nz;
            scratch.rows.resize(values.len(), 0.0);
            scratch.results.resize(values.len(), 0.0);
            // Per y index j, its nz rows: the bundle of the nx lines along z.
            scratch
                .rows
                .par_chunks_mut(block)
                .zip(scratch.results.par_chunks_mut(block))
                .enumerate()
                .for_each(|(j, (rows, results))| {
                    for (k, row) in rows.chunks_mut(nx).enumerate() {
                        row.copy_from_slice(&values[layer * k + nx * j..][..nx]);
                    }
                    let bundle = Bundle {
                        values: rows,
                        n: nz,
                        width: nx,
                    };
                    op(bundle, results);
                });
            let results = &scratch.results;
            out.par_chunks_mut(layer)
                .enumerate()
                .for_each(|(k, layer_out)| {
                    for (j, row_out) in layer_out.chunks_mut(nx).enumerate() {
                        row_out.copy_from_slice(&results[block * j + nx * k..][..nx]);
                    }
                });
        }
    }
}

/// The buffers that passes over a field write into, kept from pass to pass.
#[derive(Debug, Default)]
pub struct Passes {
    spare: Vec<f32>,
    scratch: Scratch,
}

impl Passes {
    /// One pass of `op` over the lines along `axis` of `field`, which then holds its result.
    pub fn pass<F>(&mut self, field: &mut Vec<f32>, dims: [usize; 3], axis: usize, op: F)
    where
        F: Fn(Bundle, &mut [f32]) + Sync,
    {
        self.spare.resize(field.len(), 0.0);
        map_lines(field, &mut self.spare, &mut self.scratch, dims, axis, op);
        std::mem::swap(field, &mut self.spare);
    }
}

/// `line_op(line, out)` on each line of `bundle` in turn, for operations that cannot run
/// over whole rows; through copies when its lines interleave.
pub fn each_line(bundle: Bundle, out: &mut [f32], mut line_op: impl FnMut(&[f32], &mut [f32])) {
    let Bundle { values, n, width } = bundle;
    if width == 1 {
        line_op(values, out);
        return;
    }
    let (mut line, mut result) = (vec![0f32; n], vec![0f32; n]);
    for w in 0..width {
        for (m, value) in line.iter_mut().enumerate() {
            *value = values[m * width + w];
        }
        line_op(&line, &mut result);
        for (m, value) in result.iter().enumerate() {
            out[m * width + w] = *value;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_line_of_every_axis_is_mapped_in_place() {
        let dims = [4, 3, 5];
        let values: Vec<f32> = (0..60).map(|v| v as f32).collect();
        // A running sum along each line: each output depends on the line's order.
        let running = |bundle: Bundle, out: &mut [f32]| {
            for w in 0..bundle.width {
                let mut sum = 0.0;
                for m in 0..bundle.n {
                    sum += bundle.values[m * bundle.width + w];
                    out[m * bundle.width + w] = sum;
                }
            }
        };
        let at = |index: [usize; 3]| index[0] + 4 * (index[1] + 3 * index[2]);
        for axis in 0..3 {
            let mut out = vec![0f32; values.len()];
            map_lines(
                &values,
                &mut out,
                &mut Scratch::default(),
                dims,
                axis,
                running,
            );
            for k in 0..5 {
                for j in 0..3 {
                    for i in 0..4 {
                        let index = [i, j, k];
                        let expected: f32 = (0..=index[axis])
                            .map(|step| {
                                let mut along = index;
                                along[axis] = step;
                                values[at(along)]
                            })
                            .sum();
                        assert_eq!(out[at(index)], expected, "axis {axis} at {index:?}");
                    }
                }
            }
        }
    }
}
