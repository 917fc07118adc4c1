//! A full-map slab's readback: the mapped staging words, column by column as
//! `write_class_pair` and `write_values_pair` (map_records.wgsl) wrote them, each layer padded
//! to an even count (`padded_layer_len`), copied once into their destination columns, the
//! slab cut into pieces of a layer that the host's threads copy side by side.

use std::borrow::Cow;

use rayon::prelude::*;

use deltaspace_map::contract::{DynamicsRecord, METRICS};
use deltaspace_map::SlabColumns;

/// The bits of the NaN an array holds where a sample has no value (`f32::NAN`, as the CPU
/// evaluator writes).
const NAN_BITS: u32 = 0x7fc0_0000;
const _: () = assert!(f32::NAN.to_bits() == NAN_BITS);

/// Words of a layer in each of a slab's columns on the device: its samples, and one more
/// where their count is odd, so that every pair of neighbours starts at an even word
/// (map_records.wgsl's `store_pair`; [`copy_samples`] skips the extra word).
pub fn padded_layer_len(layer_len: u64) -> u64 {
    layer_len + (layer_len & 1)
}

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

/// Copies a slab's per-sample words into `out` (all of its columns but the dynamics;
/// checked against the slab, [`SlabColumns::check`]), layers of `layer_len` samples, each
/// [`padded_layer_len`] words on the device: the reason bits narrowed to u16, the metrics
/// defined everywhere and the joint values bit for bit, and the other metrics and the round
/// trip bit for bit where the reason bits are 0 and NaN where they are not (the kernel leaves
/// those words unwritten there, or writes what the host never reads). `roundtrip`: the
/// kernel wrote the round trip's column (pipeline constant ROUNDTRIP), which comes before
/// the joints'.
pub fn copy_samples(bytes: &[u8], layer_len: usize, roundtrip: bool, out: SlabColumns) {
    let words = words(bytes);
    let layer_len = layer_len.max(1);
    let stride = padded_layer_len(layer_len as u64) as usize;
    let n = out.len().div_ceil(layer_len) * stride;
    let column = |c: usize| &words[c * n..(c + 1) * n];
    let roundtrip_column = 1 + METRICS.len();
    let joints_column = roundtrip_column + roundtrip as usize;
    // Pieces of at most PIECE samples, none across a layer's end, each with its first word.
    let pieces: Vec<(usize, SlabColumns)> = out
        .split(layer_len)
        .into_iter()
        .enumerate()
        .flat_map(|(layer, columns)| {
            let pieces = columns.split(PIECE).into_iter().enumerate();
            pieces.map(move |(piece, columns)| (layer * stride + piece * PIECE, columns))
        })
        .collect();
    pieces.into_par_iter().for_each(|(first, mut columns)| {
        let range = first..first + columns.len();
        let reasons = &column(0)[range.clone()];
        for (to, &from) in columns.reasons.iter_mut().zip(reasons) {
            *to = from as u16;
        }
        let copy = |to: &mut [f32], c: usize| {
            to.copy_from_slice(bytemuck::cast_slice(&column(c)[range.clone()]));
        };
        let copy_where_reachable = |to: &mut [f32], c: usize| {
            let from = &column(c)[range.clone()];
            let to: &mut [u32] = bytemuck::cast_slice_mut(to);
            let len = to.len().min(from.len()).min(reasons.len());
            // Branch-free, so that it vectorises: all ones where reachable.
            for i in 0..len {
                let keep = ((reasons[i] == 0) as u32).wrapping_neg();
                to[i] = (from[i] & keep) | (NAN_BITS & !keep);
            }
        };
        for ((index, metric), decl) in columns.metrics.iter_mut().enumerate().zip(METRICS) {
            if decl.everywhere {
                copy(metric, 1 + index);
            } else {
                copy_where_reachable(metric, 1 + index);
            }
        }
        if let Some(roundtrip) = columns.roundtrip.as_mut() {
            copy_where_reachable(roundtrip, roundtrip_column);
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

#[cfg(test)]
#[path = "columns_tests.rs"]
mod tests;
