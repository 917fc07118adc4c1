//! Empty-space skipping for the 3D view's ray-march: the volume cut into bricks of
//! [`BRICK_TEXELS`]³ texels, each marked by whether the surface can lie in it. A ray that
//! steps into an unmarked brick jumps to the first of its regular march samples past the
//! brick, so it reads the field only near the surface.
//!
//! The shader puts the march point at texel coordinate `u` in brick `floor(u / B)`; linear
//! filtering there reads the texels within 1 of `u`. A brick is therefore marked from its
//! own texels and a 1-texel apron around them: where none reaches the surface level, no
//! sample inside the brick (or within rounding of its faces) can, and the samples skipped
//! are ones the march would have rejected. The first sample on the surface, and with it
//! every drawn pixel, is the one the march without skipping finds.

use rayon::prelude::*;

/// Texels along each side of a brick.
pub const BRICK_TEXELS: u32 = 4;

/// A brick is marked when a texel of it or of its apron reaches this: below the drawn level
/// (0.5) by far more than the rounding of half floats and of linear filtering.
const MARK_LEVEL: f32 = 0.5 - 1.0 / 64.0;

/// The brick marks: 1 where the surface can lie, 0 where the march may skip, x fastest.
#[derive(Debug, Clone, PartialEq)]
pub struct Bricks {
    pub dims: [u32; 3],
    pub marks: Vec<u8>,
}

/// Marks the bricks of the surface field `surface` (texels of `dims`, x fastest).
pub fn mark_bricks(surface: &[f32], dims: [usize; 3]) -> Bricks {
    let b = BRICK_TEXELS as usize;
    let brick_dims = dims.map(|n| n.div_ceil(b).max(1));
    let [bx, by, bz] = brick_dims;
    let (nx, ny) = (dims[0], dims[1]);
    // The texels of brick `index` along an axis of `n` texels, with the apron, clamped.
    let span = |index: usize, n: usize| (index * b).saturating_sub(1)..((index + 1) * b + 1).min(n);
    let marks: Vec<u8> = (0..bz)
        .into_par_iter()
        .flat_map_iter(|kb| {
            let span = &span;
            (0..by).flat_map(move |jb| {
                (0..bx).map(move |ib| {
                    let reaches = span(kb, dims[2]).any(|k| {
                        span(jb, ny).any(|j| {
                            let row = nx * (j + ny * k);
                            surface[row + span(ib, nx).start..row + span(ib, nx).end]
                                .iter()
                                .any(|&value| value >= MARK_LEVEL)
                        })
                    });
                    reaches as u8
                })
            })
        })
        .collect();
    Bricks {
        dims: brick_dims.map(|n| n as u32),
        marks,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_brick_is_marked_from_its_texels_and_its_apron() {
        // Three bricks along x, one surface texel at x = B: brick 1's first texel and the
        // apron of brick 0; brick 2 is at least a texel away.
        let b = BRICK_TEXELS as usize;
        let dims = [3 * b, 2, 2];
        let mut surface = vec![0.0f32; 3 * b * 4];
        for row in 0..4 {
            surface[row * 3 * b + b] = 0.9;
        }
        let bricks = mark_bricks(&surface, dims);
        assert_eq!(bricks.dims, [3, 1, 1]);
        assert_eq!(bricks.marks, vec![1, 1, 0]);
        // Just below the level marks nothing: the marks can be 0.
        let quiet: Vec<f32> = surface.iter().map(|v| v.min(0.4)).collect();
        assert_eq!(mark_bricks(&quiet, dims).marks, vec![0, 0, 0]);
    }
}
