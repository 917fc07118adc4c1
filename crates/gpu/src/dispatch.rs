//! How a sweep dispatch is cut into pieces that each stay within the adapter's per-dimension
//! workgroup limit and a sample budget, and how a dispatch's rows of workgroups are spread
//! over a CPU adapter's threads.

/// Samples per dispatch, so that one dispatch stays well under a driver's watchdog.
const MAX_DISPATCH_SAMPLES: u64 = 1 << 26;

/// The stride of the permutation by which the summary kernel's workgroup row k of `rows`
/// (of layers, or of designs) takes row (k · stride) mod `rows` (`dispatch_row`,
/// shaders/map_summary.wgsl): the first integer coprime with `rows` from the one nearest
/// rows·(√5 − 1)/2 up; 1 (rows in order) for one or two rows, and for 2¹⁶ rows or more, whose
/// product k · stride could leave 32 bits (wgpu's dispatches have at most 65 535).
///
/// llvmpipe cuts a dispatch's workgroups, in their linear order (x, then y, then z), into one
/// contiguous run per thread, and a run's thread takes no other work. In z order the layers
/// of a run lie together, and a workspace's reachable samples are far from evenly spread over
/// z: on the igus map at 2 mm the busier half of the layers holds 1.10–1.15× the average
/// work, and with eight threads one run holds 2.6× it. The golden-ratio stride spreads every
/// run over all the rows (1.01× for two threads, 1.09× for eight, on the same map). The
/// kernel's reductions do not depend on the order of its workgroups, so the results are the
/// same bits. The records kernel keeps its layers in order: its first pass costs every sample
/// the same, so a slab's few layers weigh about alike, and its threads write the columns in
/// long runs (the stride measured no faster there).
pub fn row_stride(rows: u32) -> u32 {
    if rows <= 2 || rows >= 1 << 16 {
        return 1;
    }
    let golden = (rows as f64 * (5f64.sqrt() - 1.0) / 2.0).round() as u32;
    (golden..rows)
        .find(|&stride| gcd(stride, rows) == 1)
        .unwrap_or(1)
}

fn gcd(mut a: u32, mut b: u32) -> u32 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// One dispatch: (first, count) of chunks, layers and designs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Piece {
    pub chunk: (u64, u64),
    pub layer: (u64, u64),
    pub design: (u64, u64),
}

/// Dispatches covering every (design, layer, chunk), each within the per-dimension workgroup
/// limit and (unless one chunk row alone exceeds it) [`MAX_DISPATCH_SAMPLES`].
pub fn pieces(
    chunks: u64,
    chunk_samples: u64,
    layers: u64,
    designs: u64,
    max_dim: u64,
) -> Vec<Piece> {
    let chunk_count = chunks.min(max_dim);
    let row = chunk_count * chunk_samples;
    let design_count = (MAX_DISPATCH_SAMPLES / row).clamp(1, designs.min(max_dim));
    let layer_count = (MAX_DISPATCH_SAMPLES / (row * design_count)).clamp(1, layers.min(max_dim));
    let ranges = |total: u64, count: u64| {
        (0..total.div_ceil(count)).map(move |i| (i * count, count.min(total - i * count)))
    };
    let mut out = Vec::new();
    for design in ranges(designs, design_count) {
        for layer in ranges(layers, layer_count) {
            for chunk in ranges(chunks, chunk_count) {
                out.push(Piece {
                    chunk,
                    layer,
                    design,
                });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `dispatch_row` with `row_stride` visits every row of a dispatch exactly once, for every
    /// row count a dispatch can have, and k · stride never leaves 32 bits.
    #[test]
    fn row_strides_make_permutations() {
        let mut seen = Vec::new();
        for rows in (1..2000).chain([65_534, 65_535, 65_536, 1 << 20]) {
            let stride = row_stride(rows);
            assert!(stride < rows.max(2), "rows {rows} stride {stride}");
            assert!((rows as u64 - 1) * stride as u64 <= u32::MAX as u64);
            seen.clear();
            seen.resize(rows as usize, false);
            for k in 0..rows {
                let row = (k * stride % rows) as usize;
                assert!(!seen[row], "rows {rows}: row {row} twice");
                seen[row] = true;
            }
        }
    }

    /// The share of the busiest thread when llvmpipe's contiguous runs of a dispatch of
    /// `costs.len()` rows go to `threads` threads, the rows taken in `order`, over the mean.
    fn busiest(costs: &[f64], order: impl Fn(u32) -> u32, threads: usize) -> f64 {
        let rows = costs.len();
        let total: f64 = costs.iter().sum();
        (0..threads)
            .map(|t| {
                let (begin, end) = (t * rows / threads, (t + 1) * rows / threads);
                (begin..end)
                    .map(|k| costs[order(k as u32) as usize])
                    .sum::<f64>()
            })
            .fold(0.0, f64::max)
            / (total / threads as f64)
    }

    /// Work piled in a band of the layers (a workspace's reachable volume over z, as on the
    /// igus map) is spread over every run of rows by the stride, and not in z order: the
    /// test fails if the kernels took rows in order.
    #[test]
    fn row_strides_balance_the_threads() {
        for rows in [7u32, 24, 97, 180, 487] {
            let costs: Vec<f64> = (0..rows)
                .map(|k| {
                    let z = (k as f64 + 0.5) / rows as f64;
                    (-((z - 0.42) / 0.15).powi(2)).exp()
                })
                .collect();
            let stride = row_stride(rows);
            for threads in [2usize, 3, 4, 8] {
                if rows < 8 * threads as u32 {
                    continue;
                }
                let spread = busiest(&costs, |k| k * stride % rows, threads);
                let in_order = busiest(&costs, |k| k, threads);
                // Runs of 8 rows cannot sample a band 3.6 rows wide evenly; runs of 32 can.
                let bound = if rows >= 32 * threads as u32 {
                    1.12
                } else {
                    1.25
                };
                assert!(spread < bound, "rows {rows}, {threads} threads: {spread}");
                assert!(in_order > 1.5, "rows {rows}, {threads} threads: {in_order}");
            }
        }
    }

    /// Every (design, layer, tile) is covered exactly once, within the limits.
    #[test]
    fn pieces_cover_everything_once() {
        for (chunks, chunk_samples, layers, designs, max_dim) in [
            (72, 256, 64, 96, 65_535),
            (1 << 14, 256, 5, 3, 65_535),
            (10, 256, 70_000, 2, 65_535),
            (5, 256, 10, 40, 3),
        ] {
            let mut seen = std::collections::HashMap::new();
            for piece in pieces(chunks, chunk_samples, layers, designs, max_dim) {
                assert!(piece.chunk.1 <= max_dim && piece.layer.1 <= max_dim);
                assert!(piece.design.1 <= max_dim);
                for d in piece.design.0..piece.design.0 + piece.design.1 {
                    for l in piece.layer.0..piece.layer.0 + piece.layer.1 {
                        for c in piece.chunk.0..piece.chunk.0 + piece.chunk.1 {
                            *seen.entry((d, l, c)).or_insert(0) += 1;
                        }
                    }
                }
            }
            assert_eq!(seen.len() as u64, chunks * layers * designs);
            assert!(seen.values().all(|&n| n == 1));
        }
    }
}
