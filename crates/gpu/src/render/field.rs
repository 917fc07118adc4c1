//! The volume texture of the 3D view, built from a full map: per texel the surface field
//! (its 0.5 level is the drawn surface, see [`super::distance`]), the metric, the
//! occupancy and the shading field as half floats, the `reasons` category as a byte, and
//! the bricks the ray-march may skip. Built on every thread, each texel by the same
//! arithmetic in the same order whatever the threads.

use glam::DVec3;
use rayon::prelude::*;

use super::bricks::{mark_bricks, Bricks};
use super::distance::surface_fields;
use deltaspace_map::figures::{category, Metric};
use deltaspace_map::MapArrays;
use deltaspace_model::GridSpec;

/// The most texels of the volume texture; larger maps are averaged over blocks of samples.
const MAX_FIELD_TEXELS: u64 = 1 << 24;

/// The volume texture: per texel [surface field, metric × occupancy, occupancy, shading
/// field (its gradient is the surface normal)] as f16 bits. Half floats, not 8-bit values,
/// so that the filtered occupancy (the surface's position and normal) and the metric are
/// not quantised to 1/255. One texture, so that the shader samples it with one call.
#[derive(Debug, Clone)]
pub struct Field {
    pub dims: [u32; 3],
    pub texels: Vec<[u16; 4]>,
    /// The `reasons` category of each texel (read unfiltered).
    pub categories: Vec<u8>,
    /// Position of texel (0, 0, 0) and the distance between texels, mm.
    pub origin: DVec3,
    pub spacing: f64,
    /// The box around every texel whose surface field is not 0, grown by a texel, mm
    /// (empty, low > high, when nothing is reachable).
    pub occupied: (DVec3, DVec3),
    /// Where the ray-march may skip (see [`super::bricks`]).
    pub bricks: Bricks,
}

/// Host bytes one texel of the volume costs at most while the 3D view is drawn, a bound
/// checked by the memory test of `map` (measured on llvmpipe: 38 before the field was
/// built on every thread, 31 after). Its build holds the occupancy, metric sum and category (9), the
/// distance transforms' seeds (2), their two f32 results (8) and the passes' three working
/// buffers (12), then the smoothed and shading fields (8); the result is 9, and the
/// driver's texture and its upload copy 9 each; not all of them live at once.
pub const BYTES_PER_TEXEL: u64 = 34;

/// The block of samples one texel averages, and the texture's dimensions: the smallest block
/// that keeps every side within `max_side` and the texels within [`MAX_FIELD_TEXELS`].
pub fn field_dims(dims: [u32; 3], max_side: u32) -> (u32, [u32; 3]) {
    let mut block = 1u32;
    while dims.iter().any(|&n| n.div_ceil(block) > max_side)
        || dims
            .iter()
            .map(|&n| n.div_ceil(block) as u64)
            .product::<u64>()
            > MAX_FIELD_TEXELS
    {
        block += 1;
    }
    (block, dims.map(|n| n.div_ceil(block)))
}

/// Builds the volume texture from a map; `values` is the metric, mapped through `range`.
pub fn build_field(
    grid: &GridSpec,
    arrays: &MapArrays,
    values: &[f32],
    metric: Metric,
    range: (f64, f64),
    max_side: u32,
) -> Field {
    let dims = grid.dims;
    let (block, reduced) = field_dims(dims, max_side);
    let [tx, ty, tz] = reduced.map(|n| n as usize);
    let texel_count = tx * ty * tz;
    let mut occupancy = vec![0f32; texel_count];
    let mut weighted = vec![0f32; texel_count];
    let mut categories = vec![0u8; texel_count];
    let span = if range.1 > range.0 {
        range.1 - range.0
    } else {
        1.0
    };
    let b = block as usize;
    let [nx, ny, nz] = dims.map(|n| n as usize);
    let layer = tx * ty;
    // One texel layer per task: the samples of its block of grid layers, in grid order, so
    // each texel sums its samples in the same order whatever the threads.
    occupancy
        .par_chunks_mut(layer)
        .zip(weighted.par_chunks_mut(layer))
        .zip(categories.par_chunks_mut(layer))
        .enumerate()
        .for_each(|(kz, ((occupancy, weighted), categories))| {
            let mut counts = vec![0u32; layer];
            let categorical = metric.is_categorical();
            let column: Vec<usize> = (0..nx).map(|i| i / b).collect();
            for k in kz * b..((kz + 1) * b).min(nz) {
                for j in 0..ny {
                    let row = nx * (j + ny * k);
                    let texel_row = tx * (j / b);
                    let reasons = &arrays.reasons[row..row + nx];
                    let values = &values[row..row + nx];
                    for ((&bits, &value), &column) in reasons.iter().zip(values).zip(&column) {
                        let texel = texel_row + column;
                        counts[texel] += 1;
                        if bits == 0 {
                            occupancy[texel] += 1.0;
                            if !categorical {
                                weighted[texel] +=
                                    ((value as f64 - range.0) / span).clamp(0.0, 1.0) as f32;
                            }
                        } else if categories[texel] == 0 {
                            categories[texel] = category(bits);
                        }
                    }
                }
            }
            for ((occupancy, weighted), count) in
                occupancy.iter_mut().zip(weighted.iter_mut()).zip(&counts)
            {
                let count = (*count).max(1) as f32;
                *occupancy /= count;
                *weighted /= count;
            }
        });
    let (smoothed, shading) = surface_fields(&occupancy, [tx, ty, tz]);
    let bricks = mark_bricks(&smoothed, [tx, ty, tz]);
    let texels = (&smoothed, &weighted, &occupancy, &shading)
        .into_par_iter()
        .map(|(&surface, &weighted, &occupancy, &shading)| {
            [
                f16_bits(surface),
                f16_bits(weighted),
                f16_bits(occupancy),
                f16_bits(shading),
            ]
        })
        .collect();
    let half_block = 0.5 * (block - 1) as f64 * grid.step;
    let origin = DVec3::from_array(grid.origin) + DVec3::splat(half_block);
    let spacing = grid.step * block as f64;
    // The box of the texels the surface field reaches, in texels (exact: order-free).
    let (low, high) = smoothed
        .par_chunks(tx)
        .enumerate()
        .filter_map(|(row, values)| {
            let first = values.iter().position(|&v| v > 0.0)?;
            let last = values.iter().rposition(|&v| v > 0.0)?;
            let (j, k) = ((row % ty) as f64, (row / ty) as f64);
            Some((
                DVec3::new(first as f64, j, k),
                DVec3::new(last as f64, j, k),
            ))
        })
        .reduce(
            || (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |a, b| (a.0.min(b.0), a.1.max(b.1)),
        );
    Field {
        dims: reduced,
        texels,
        categories,
        origin,
        spacing,
        occupied: (
            origin + (low - DVec3::ONE) * spacing,
            origin + (high + DVec3::ONE) * spacing,
        ),
        bricks,
    }
}

/// The IEEE half-float bits nearest to `value` (finite values; overflow gives infinity).
pub fn f16_bits(value: f32) -> u16 {
    let bits = value.to_bits();
    let sign = ((bits >> 16) & 0x8000) as u16;
    let exponent = ((bits >> 23) & 0xff) as i32 - 127 + 15;
    let mantissa = bits & 0x7f_ffff;
    if exponent >= 31 {
        return sign | 0x7c00;
    }
    if exponent <= 0 {
        if exponent < -10 {
            return sign;
        }
        let full = mantissa | 0x80_0000;
        let shift = (14 - exponent) as u32;
        let rounding = (full >> (shift - 1)) & 1;
        return sign | ((full >> shift) + rounding) as u16;
    }
    let rounding = (mantissa >> 12) & 1;
    // A carry out of the mantissa correctly bumps the exponent.
    (sign | ((exponent as u16) << 10) | (mantissa >> 13) as u16) + rounding as u16
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_floats_round_to_nearest() {
        assert_eq!(f16_bits(0.0), 0);
        assert_eq!(f16_bits(1.0), 0x3c00);
        assert_eq!(f16_bits(0.5), 0x3800);
        assert_eq!(f16_bits(5.0), 0x4500);
        assert_eq!(f16_bits(1.0 / 3.0), 0x3555);
        assert_eq!(f16_bits(2f32.powi(-24)), 1);
        assert_eq!(f16_bits(-2.0), 0xc000);
    }
}
