//! Smooth fields whose 0.5 level is the workspace surface, from the binary reachability of
//! a map. The exact Euclidean distance transform (Felzenszwalb & Huttenlocher) gives each
//! texel its signed distance to the other class. That distance is nearly linear, so blurring
//! it barely moves the surface while it flattens the layer-by-layer terraces of the grid:
//! lightly for where the surface is, strongly for how it is shaded (its normal), since any
//! terrace left in the normal shows as rings.

/// Half-width of the band over which the surface field ramps from 0 to 1, texels.
const BAND: f64 = 4.0;
/// The same for the shading field, whose blur is wider.
const SHADING_BAND: f64 = 10.0;
/// Passes of the [1, 2, 1] blur over the signed distance for the surface.
const SMOOTHING_PASSES: usize = 2;
/// Radius and passes of the box blur for the shading field: σ ≈ 3.5 texels.
const SHADING_BLUR: (usize, usize) = (3, 3);
/// The squared distance of "no seed on this line yet"; finite, so the arithmetic stays exact.
const FAR: f64 = 1e20;

/// The squared distance along one line to the nearest zero of `f` (0 at seeds, FAR
/// elsewhere), through the lower envelope of parabolas rooted at every sample.
fn squared_distance_line(
    f: &[f64],
    out: &mut [f64],
    roots: &mut Vec<usize>,
    bounds: &mut Vec<f64>,
) {
    roots.clear();
    bounds.clear();
    roots.push(0);
    bounds.push(f64::NEG_INFINITY);
    bounds.push(f64::INFINITY);
    let key = |q: usize| f[q] + (q * q) as f64;
    for q in 1..f.len() {
        let mut s;
        loop {
            let p = *roots.last().expect("one root at least");
            s = (key(q) - key(p)) / (2.0 * (q - p) as f64);
            if s <= bounds[roots.len() - 1] {
                roots.pop();
                bounds.pop();
            } else {
                break;
            }
        }
        let last = bounds.len() - 1;
        bounds[last] = s;
        roots.push(q);
        bounds.push(f64::INFINITY);
    }
    let mut k = 0;
    for (q, slot) in out.iter_mut().enumerate() {
        while bounds[k + 1] < q as f64 {
            k += 1;
        }
        let p = roots[k];
        *slot = (q as f64 - p as f64).powi(2) + f[p];
    }
}

/// Squared distance (texels²) from every texel to the nearest texel where `seed` holds.
pub fn squared_distance(seed: &[bool], dims: [usize; 3]) -> Vec<f64> {
    let mut field: Vec<f64> = seed.iter().map(|&s| if s { 0.0 } else { FAR }).collect();
    let strides = [1, dims[0], dims[0] * dims[1]];
    let longest = dims.iter().copied().max().unwrap_or(0);
    let (mut line, mut out) = (vec![0.0; longest], vec![0.0; longest]);
    let (mut roots, mut bounds) = (Vec::new(), Vec::new());
    for axis in 0..3 {
        let n = dims[axis];
        for start in 0..field.len() {
            if !(start / strides[axis]).is_multiple_of(n) {
                continue;
            }
            for (i, value) in line[..n].iter_mut().enumerate() {
                *value = field[start + i * strides[axis]];
            }
            squared_distance_line(&line[..n], &mut out[..n], &mut roots, &mut bounds);
            for (i, value) in out[..n].iter().enumerate() {
                field[start + i * strides[axis]] = *value;
            }
        }
    }
    field
}

/// The surface and shading fields: 0.5 half-way between a reachable texel (`occupancy` ≥
/// 0.5) and an unreachable neighbour, ramping linearly toward 1 inside and 0 outside.
pub fn surface_fields(occupancy: &[f32], dims: [usize; 3]) -> (Vec<f32>, Vec<f32>) {
    let inside: Vec<bool> = occupancy.iter().map(|&o| o >= 0.5).collect();
    let outside: Vec<bool> = inside.iter().map(|&i| !i).collect();
    let to_outside = squared_distance(&outside, dims);
    let to_inside = squared_distance(&inside, dims);
    let signed = |cap: f64| -> Vec<f32> {
        (0..inside.len())
            .map(|t| {
                let distance = if inside[t] {
                    to_outside[t].sqrt().min(cap) - 0.5
                } else {
                    -(to_inside[t].sqrt().min(cap) - 0.5)
                };
                distance as f32
            })
            .collect()
    };
    let ramp = |field: Vec<f32>, band: f64| -> Vec<f32> {
        field
            .iter()
            .map(|&d| (0.5 + d as f64 / (2.0 * band)).clamp(0.0, 1.0) as f32)
            .collect()
    };
    let mut surface = signed(2.0 * BAND);
    for _ in 0..SMOOTHING_PASSES {
        surface = smooth(&surface, dims);
    }
    let mut shading = signed(2.0 * SHADING_BAND);
    for _ in 0..SHADING_BLUR.1 {
        shading = box_blur(&shading, dims, SHADING_BLUR.0);
    }
    (ramp(surface, BAND), ramp(shading, SHADING_BAND))
}

/// The mean over a (2·radius + 1)-texel window along each axis in turn, edges clamped.
fn box_blur(values: &[f32], dims: [usize; 3], radius: usize) -> Vec<f32> {
    let mut current = values.to_vec();
    let strides = [1, dims[0], dims[0] * dims[1]];
    let width = (2 * radius + 1) as f64;
    let mut line = Vec::new();
    for axis in 0..3 {
        let n = dims[axis];
        let mut next = current.clone();
        for start in 0..current.len() {
            if !(start / strides[axis]).is_multiple_of(n) {
                continue;
            }
            line.clear();
            line.extend((0..n).map(|i| current[start + i * strides[axis]] as f64));
            let at = |i: isize| line[i.clamp(0, n as isize - 1) as usize];
            let mut sum: f64 = (-(radius as isize)..=radius as isize).map(at).sum();
            for i in 0..n {
                next[start + i * strides[axis]] = (sum / width) as f32;
                sum += at(i as isize + radius as isize + 1) - at(i as isize - radius as isize);
            }
        }
        current = next;
    }
    current
}

/// A [1, 2, 1]/4 blur along each axis (a linear field stays as it is).
pub fn smooth(values: &[f32], dims: [usize; 3]) -> Vec<f32> {
    let mut current = values.to_vec();
    let strides = [1, dims[0], dims[0] * dims[1]];
    for axis in 0..3 {
        let mut next = vec![0f32; current.len()];
        for (index, slot) in next.iter_mut().enumerate() {
            let coordinate = (index / strides[axis]) % dims[axis];
            let before = if coordinate > 0 {
                index - strides[axis]
            } else {
                index
            };
            let after = if coordinate + 1 < dims[axis] {
                index + strides[axis]
            } else {
                index
            };
            *slot = 0.25 * current[before] + 0.5 * current[index] + 0.25 * current[after];
        }
        current = next;
    }
    current
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_are_euclidean() {
        let dims = [7, 5, 3];
        let mut seed = vec![false; 7 * 5 * 3];
        seed[0] = true; // (0, 0, 0)
        let field = squared_distance(&seed, dims);
        let at = |i: usize, j: usize, k: usize| field[i + 7 * (j + 5 * k)];
        assert_eq!(at(0, 0, 0), 0.0);
        assert_eq!(at(3, 4, 0), 25.0);
        assert_eq!(at(6, 4, 2), 36.0 + 16.0 + 4.0);
        // A second seed takes over where it is nearer.
        seed[6 + 7 * (4 + 5 * 2)] = true;
        let field = squared_distance(&seed, dims);
        assert_eq!(field[5 + 7 * (4 + 5 * 2)], 1.0);
    }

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

    #[test]
    fn smoothing_keeps_a_constant_field() {
        let values = vec![0.7f32; 3 * 4 * 5];
        assert!(smooth(&values, [3, 4, 5])
            .iter()
            .all(|v| (v - 0.7).abs() < 1e-6));
    }
}
