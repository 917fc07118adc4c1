//! The volume texture of the 3D view, built from a full map: per texel the surface field
//! (its 0.5 level is the drawn surface, see [`super::distance`]), the metric, the
//! occupancy and the `reasons` category, as half floats.

use glam::DVec3;

use super::distance::surface_fields;
use deltaspace_map::figures::{category, Metric};
use deltaspace_map::MapArrays;
use deltaspace_model::GridSpec;

/// The most texels of the volume texture; larger maps are averaged over blocks of samples.
const MAX_FIELD_TEXELS: u64 = 1 << 24;

/// The volume texture: per texel [surface field, metric × occupancy, occupancy, category]
/// as f16 bits. Half floats, not 8-bit values, so that the filtered occupancy
/// (the surface's position and normal) and the metric are not quantised to 1/255.
pub struct Field {
    pub dims: [u32; 3],
    pub texels: Vec<[u16; 4]>,
    /// The shading field (its gradient is the surface normal), f16 bits, one per texel.
    pub shading: Vec<u16>,
    /// Position of texel (0, 0, 0) and the distance between texels, mm.
    pub origin: DVec3,
    pub spacing: f64,
    /// The box around every texel whose surface field is not 0, grown by a texel, mm
    /// (empty, low > high, when nothing is reachable).
    pub occupied: (DVec3, DVec3),
}

/// Host bytes one texel of the volume costs at most while the 3D view is drawn, a bound
/// checked by the memory test of `map` (measured: 38 on llvmpipe). Its build holds the
/// occupancy, metric sum, count and category (13), the distance transforms' seeds and f64
/// field (10) and the smoothed and shading fields (8); the result is 10, and the driver's
/// texture and its upload copy 10 each; not all of them live at once.
pub const BYTES_PER_TEXEL: u64 = 44;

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
    let mut occupancy = vec![0f32; tx * ty * tz];
    let mut weighted = vec![0f32; tx * ty * tz];
    let mut counts = vec![0u32; tx * ty * tz];
    let mut categories = vec![0u8; tx * ty * tz];
    let span = if range.1 > range.0 {
        range.1 - range.0
    } else {
        1.0
    };
    let b = block as usize;
    let (nx, ny) = (dims[0] as usize, dims[1] as usize);
    for k in 0..dims[2] as usize {
        for j in 0..ny {
            for i in 0..nx {
                let sample = i + nx * (j + ny * k);
                let texel = i / b + tx * (j / b + ty * (k / b));
                let bits = arrays.reasons[sample];
                counts[texel] += 1;
                if bits == 0 {
                    occupancy[texel] += 1.0;
                    let value = if metric.is_categorical() {
                        0.0
                    } else {
                        ((values[sample] as f64 - range.0) / span).clamp(0.0, 1.0) as f32
                    };
                    weighted[texel] += value;
                } else if categories[texel] == 0 {
                    categories[texel] = category(bits);
                }
            }
        }
    }
    for texel in 0..occupancy.len() {
        let count = counts[texel].max(1) as f32;
        occupancy[texel] /= count;
        weighted[texel] /= count;
    }
    let (smoothed, shading) = surface_fields(&occupancy, [tx, ty, tz]);
    let shading = shading.into_iter().map(f16_bits).collect();
    let texels = (0..occupancy.len())
        .map(|t| {
            [
                f16_bits(smoothed[t]),
                f16_bits(weighted[t]),
                f16_bits(occupancy[t]),
                f16_bits(categories[t] as f32),
            ]
        })
        .collect();
    let half_block = 0.5 * (block - 1) as f64 * grid.step;
    let origin = DVec3::from_array(grid.origin) + DVec3::splat(half_block);
    let spacing = grid.step * block as f64;
    let mut low = DVec3::splat(f64::INFINITY);
    let mut high = DVec3::splat(f64::NEG_INFINITY);
    for (t, value) in smoothed.iter().enumerate() {
        if *value > 0.0 {
            let at = DVec3::new(
                (t % tx) as f64,
                ((t / tx) % ty) as f64,
                (t / (tx * ty)) as f64,
            );
            low = low.min(at);
            high = high.max(at);
        }
    }
    Field {
        dims: reduced,
        texels,
        shading,
        origin,
        spacing,
        occupied: (
            origin + (low - DVec3::ONE) * spacing,
            origin + (high + DVec3::ONE) * spacing,
        ),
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
