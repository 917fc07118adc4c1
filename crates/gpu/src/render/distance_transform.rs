//! The exact Euclidean distance transform (Felzenszwalb & Huttenlocher) of a 3-D field, up
//! to [`FAR`]: one pass per axis over every line ([`super::lines`]). Along x, from the seeds
//! themselves, the nearest seed before and after each texel; along y and z, the lower
//! envelope of parabolas. The distances are exact integers (texels²), whatever the threads.

use rayon::prelude::*;

use super::lines::{each_line, Passes};

/// The squared distance (texels²) the transforms count up to; farther is reported as this.
/// The signed fields of [`super::distance`] cap the distance at 20 texels (400 texels²),
/// so this changes nothing they hold, and every value stays an exact integer in an f32.
pub const FAR: f32 = 512.0;

/// The squared distance along one line to the nearest zero of `f` (0 at seeds, up to FAR
/// elsewhere), through the lower envelope of the parabolas rooted at every sample below
/// FAR (one at FAR lies at or above FAR everywhere); at most FAR.
fn squared_distance_line(
    f: &[f32],
    out: &mut [f32],
    roots: &mut Vec<usize>,
    bounds: &mut Vec<f64>,
) {
    roots.clear();
    bounds.clear();
    let key = |q: usize| f[q] as f64 + (q * q) as f64;
    for (q, &value) in f.iter().enumerate() {
        if value >= FAR {
            continue;
        }
        if roots.is_empty() {
            roots.push(q);
            bounds.push(f64::NEG_INFINITY);
            bounds.push(f64::INFINITY);
            continue;
        }
        while let Some(&p) = roots.last() {
            let s = (key(q) - key(p)) / (2.0 * (q - p) as f64);
            if s <= bounds[roots.len() - 1] {
                roots.pop();
                bounds.pop();
            } else {
                let last = bounds.len() - 1;
                bounds[last] = s;
                break;
            }
        }
        roots.push(q);
        bounds.push(f64::INFINITY);
    }
    if roots.is_empty() {
        out.fill(FAR);
        return;
    }
    let mut k = 0;
    for (q, slot) in out.iter_mut().enumerate() {
        while bounds[k + 1] < q as f64 {
            k += 1;
        }
        let p = roots[k];
        let distance = (q as f64 - p as f64).powi(2) + f[p] as f64;
        *slot = distance.min(FAR as f64) as f32;
    }
}

/// The squared distance along one line to its nearest seed (a 0; the others are FAR), at
/// most FAR: the nearer of the last seed before and the first after, found by two sweeps.
fn seed_distance_line(f: &[f32], out: &mut [f32]) {
    let mut last_seed: Option<usize> = None;
    for (q, slot) in out.iter_mut().enumerate() {
        if f[q] == 0.0 {
            last_seed = Some(q);
        }
        *slot = last_seed.map_or(FAR, |p| ((q - p) as f32).powi(2).min(FAR));
    }
    let mut next_seed: Option<usize> = None;
    for (q, slot) in out.iter_mut().enumerate().rev() {
        if f[q] == 0.0 {
            next_seed = Some(q);
        }
        if let Some(p) = next_seed {
            *slot = slot.min(((p - q) as f32).powi(2).min(FAR));
        }
    }
}

/// Squared distance (texels², at most [`FAR`]) from every texel to the nearest texel where
/// `seed` holds; `passes` lends the working buffers.
pub fn squared_distance(seed: &[bool], dims: [usize; 3], passes: &mut Passes) -> Vec<f32> {
    let mut field: Vec<f32> = seed
        .par_iter()
        .map(|&s| if s { 0.0 } else { FAR })
        .collect();
    passes.pass(&mut field, dims, 0, |bundle, out| {
        each_line(bundle, out, seed_distance_line)
    });
    for axis in 1..3 {
        passes.pass(&mut field, dims, axis, |bundle, out| {
            let (mut roots, mut bounds) = (Vec::new(), Vec::new());
            each_line(bundle, out, |line, result| {
                squared_distance_line(line, result, &mut roots, &mut bounds)
            });
        });
    }
    field
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    #[test]
    fn distances_are_euclidean() {
        let dims = [7, 5, 3];
        let mut seed = vec![false; 7 * 5 * 3];
        seed[0] = true; // (0, 0, 0)
        let field = squared_distance(&seed, dims, &mut Passes::default());
        let at = |i: usize, j: usize, k: usize| field[i + 7 * (j + 5 * k)];
        assert_eq!(at(0, 0, 0), 0.0);
        assert_eq!(at(3, 4, 0), 25.0);
        assert_eq!(at(6, 4, 2), 36.0 + 16.0 + 4.0);
        // A second seed takes over where it is nearer.
        seed[6 + 7 * (4 + 5 * 2)] = true;
        let field = squared_distance(&seed, dims, &mut Passes::default());
        assert_eq!(field[5 + 7 * (4 + 5 * 2)], 1.0);
    }

    /// A field of `dims` with a few hundred pseudo-random seeds (distance.rs's tests use it
    /// too).
    pub(in crate::render) fn scattered_seeds(dims: [usize; 3]) -> Vec<bool> {
        let mut state = 0x2545_f491u32;
        (0..dims.iter().product::<usize>())
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                state.is_multiple_of(97)
            })
            .collect()
    }

    #[test]
    fn capped_distances_are_the_exact_ones_up_to_far() {
        let dims = [37, 23, 19];
        let seed = scattered_seeds(dims);
        let seeds: Vec<[usize; 3]> = (0..seed.len())
            .filter(|&t| seed[t])
            .map(|t| [t % 37, (t / 37) % 23, t / (37 * 23)])
            .collect();
        assert!(seeds.len() > 50);
        let field = squared_distance(&seed, dims, &mut Passes::default());
        for (t, &value) in field.iter().enumerate() {
            let at = [t % 37, (t / 37) % 23, t / (37 * 23)];
            let exact = seeds
                .iter()
                .map(|s| {
                    (0..3)
                        .map(|a| (s[a] as f32 - at[a] as f32).powi(2))
                        .sum::<f32>()
                })
                .fold(f32::INFINITY, f32::min);
            assert_eq!(value, exact.min(FAR), "at {at:?}");
        }
        // With no seed at all everything is FAR.
        let none = squared_distance(&vec![false; 37 * 23 * 19], dims, &mut Passes::default());
        assert!(none.iter().all(|&v| v == FAR));
    }
}
