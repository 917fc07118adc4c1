//! `copy_samples` against the rule of the map layer's columns (DESIGN §3, "Metrics where
//! unreachable"): the kernel leaves a metric not defined everywhere, and the round trip,
//! unwritten at an unreachable sample, and the copy writes NaN there.

use deltaspace_map::contract::METRICS;
use deltaspace_map::{sample_words, SlabColumns};

use super::{copy_samples, padded_layer_len, PIECE};

/// A word no kernel writes by that rule: what a previous slab may have left in the buffer.
const STALE: u32 = 0x4242_4242;

/// The reason bits of sample `i`: every third one reachable, the others with some bit set.
fn reasons_of(i: usize) -> u32 {
    if i.is_multiple_of(3) {
        0
    } else {
        1 << (i % 13)
    }
}

/// The words of column `c` at sample `i`: stale where the kernel writes nothing.
fn word(c: usize, i: usize, everywhere: bool) -> u32 {
    if c == 0 {
        reasons_of(i)
    } else if everywhere || reasons_of(i) == 0 {
        (1.0 + i as f32 + 0.25 * c as f32).to_bits()
    } else {
        STALE
    }
}

/// What a layer's padding word holds (`padded_layer_len`): a word the copy must never take.
const PADDING: u32 = 0xdead_beef;

#[test]
fn the_copy_writes_nan_where_a_sample_has_no_value_and_every_value_elsewhere() {
    // Across a piece's end, with the round trip and the joint values; layers of an odd
    // length (each padded by a word on the device) and of an even one.
    for layer_len in [PIECE + 123, PIECE + 124] {
        copy_and_check(layer_len, 2);
    }
}

/// A slab of `layers` layers of `layer_len` samples staged as the kernel lays them out,
/// copied, and every word of every column checked.
fn copy_and_check(layer_len: usize, layers: usize) {
    let n = layer_len * layers;
    let stride = padded_layer_len(layer_len as u64) as usize;
    let words = sample_words(true, true);
    let roundtrip_column = 1 + METRICS.len();
    let everywhere = |c: usize| {
        (1..=METRICS.len()).contains(&c) && METRICS[c - 1].everywhere || c > roundtrip_column
    };
    let staged: Vec<u32> = (0..words)
        .flat_map(|c| (0..layers * stride).map(move |w| (c, w)))
        .map(|(c, w)| {
            let (layer, i) = (w / stride, w % stride);
            if i < layer_len {
                word(c, layer * layer_len + i, everywhere(c))
            } else {
                PADDING
            }
        })
        .collect();
    assert_eq!(staged.len() % 2, 0);
    let mut reasons = vec![0u16; n];
    let mut metrics = vec![vec![0f32; n]; METRICS.len()];
    let mut roundtrip = vec![0f32; n];
    let mut joints = [vec![0f32; n], vec![0f32; n], vec![0f32; n]];
    let [q0, q1, q2] = &mut joints;
    let columns = SlabColumns {
        reasons: &mut reasons,
        metrics: metrics.iter_mut().map(Vec::as_mut_slice).collect(),
        roundtrip: Some(&mut roundtrip),
        dynamics: Vec::new(),
        joints: Some([q0, q1, q2]),
    };
    copy_samples(bytemuck::cast_slice(&staged), layer_len, true, columns);
    let expect = |c: usize, i: usize| {
        if everywhere(c) || reasons_of(i) == 0 {
            word(c, i, everywhere(c))
        } else {
            f32::NAN.to_bits()
        }
    };
    let mut nan = 0;
    for i in 0..n {
        assert_eq!(reasons[i] as u32, reasons_of(i), "reasons at {i}");
        for (index, metric) in metrics.iter().enumerate() {
            let c = 1 + index;
            assert_eq!(
                metric[i].to_bits(),
                expect(c, i),
                "{} at {i}",
                METRICS[index].name
            );
            nan += metric[i].is_nan() as usize;
        }
        assert_eq!(
            roundtrip[i].to_bits(),
            expect(roundtrip_column, i),
            "round trip at {i}"
        );
        for (leg, q) in joints.iter().enumerate() {
            let c = roundtrip_column + 1 + leg;
            assert_eq!(q[i].to_bits(), expect(c, i), "joint {leg} at {i}");
        }
    }
    // The rule was exercised: NaN where unreachable for every metric but those defined
    // everywhere.
    let unreachable = (0..n).filter(|&i| reasons_of(i) != 0).count();
    let masked = METRICS.iter().filter(|m| !m.everywhere).count();
    assert!(masked > 0 && masked < METRICS.len());
    assert_eq!(nan, unreachable * masked);
}
