//! A full-map slab's readback: the mapped staging words, column by column as
//! `write_columns` (map_records.wgsl) wrote them, copied once into their destination columns,
//! the slab cut into pieces that the host's threads copy side by side.

use std::borrow::Cow;

use rayon::prelude::*;

use deltaspace_map::contract::{DynamicsRecord, METRICS};
use deltaspace_map::SlabColumns;

/// Samples of one piece: 64 Ki samples × 13 columns × 4 bytes stay within a core's L2 cache
/// and give two cores dozens of pieces per slab.
const PIECE: usize = 1 << 16;

/// `bytes` as u32 words: the mapped range itself where it is 4-byte aligned (every backend
/// maps at a far coarser alignment), else a copy.
fn words(bytes: &[u8]) -> Cow<'_, [u32]> {
    match bytemuck::try_cast_slice(bytes) {
        Ok(words) => Cow::Borrowed(words),
        Err(_) => Cow::Owned(bytemuck::pod_collect_to_vec(bytes)),
    }
}

/// Copies a slab's `n` samples of per-sample words into `out` (all of its columns but the
/// dynamics; checked against the slab, [`SlabColumns::check`]): the reason bits narrowed to
/// u16, every other column bit for bit. `roundtrip`: the kernel wrote the round trip's column
/// (pipeline constant ROUNDTRIP), which comes before the joints'.
pub fn copy_samples(bytes: &[u8], n: usize, roundtrip: bool, out: SlabColumns) {
    let words = words(bytes);
    let column = |c: usize| &words[c * n..(c + 1) * n];
    let roundtrip_column = 1 + METRICS.len();
    let joints_column = roundtrip_column + roundtrip as usize;
    out.split(PIECE)
        .into_par_iter()
        .enumerate()
        .for_each(|(piece, mut columns)| {
            let first = piece * PIECE;
            let range = first..first + columns.len();
            for (to, &from) in columns.reasons.iter_mut().zip(&column(0)[range.clone()]) {
                *to = from as u16;
            }
            let copy = |to: &mut [f32], c: usize| {
                to.copy_from_slice(bytemuck::cast_slice(&column(c)[range.clone()]));
            };
            for (index, metric) in columns.metrics.iter_mut().enumerate() {
                copy(metric, 1 + index);
            }
            if let Some(roundtrip) = columns.roundtrip.as_mut() {
                copy(roundtrip, roundtrip_column);
            }
            if let Some(joints) = columns.joints.as_mut() {
                for (leg, q) in joints.iter_mut().enumerate() {
                    copy(q, joints_column + leg);
                }
            }
        });
}

/// Copies a slab's dynamics records (one per sample, [`DynamicsRecord`] words) into the
/// dynamics columns.
pub fn copy_dynamics(bytes: &[u8], mut columns: Vec<&mut [f32]>) {
    // Every value's column (`SlabColumns::check`), so that a value's place in a piece is its
    // index in DYNAMICS.
    debug_assert_eq!(columns.len(), deltaspace_map::contract::DYNAMICS.len());
    let words = words(bytes);
    let records: &[DynamicsRecord] = bytemuck::cast_slice(&words);
    let mut pieces: Vec<Vec<&mut [f32]>> = Vec::new();
    for column in columns.iter_mut() {
        for (piece, chunk) in column.chunks_mut(PIECE).enumerate() {
            if pieces.len() <= piece {
                pieces.push(Vec::new());
            }
            pieces[piece].push(chunk);
        }
    }
    pieces
        .into_par_iter()
        .zip(records.par_chunks(PIECE))
        .for_each(|(mut piece, records)| {
            for (value, column) in piece.iter_mut().enumerate() {
                for (to, record) in column.iter_mut().zip(records) {
                    *to = record.value(value);
                }
            }
        });
}
