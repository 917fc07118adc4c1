//! How a sweep dispatch is cut into pieces that each stay within the adapter's per-dimension
//! workgroup limit and a sample budget.

/// Samples per dispatch, so that one dispatch stays well under a driver's watchdog.
const MAX_DISPATCH_SAMPLES: u64 = 1 << 26;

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
