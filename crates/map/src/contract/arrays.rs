//! The per-sample arrays of a full map, and the one table of them that the NumPy writer, the
//! VTK writer and the folder reader all use.

use super::{SampleRecord, METRICS};

/// Records taken column by column at a time: 4096 × 48 bytes stay in a core's L2 cache.
const COLUMN_CHUNK: usize = 4096;

/// The per-sample arrays of a full map, x fastest, then y, then z.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MapArrays {
    /// Reason bits; a sample is reachable exactly when its reasons are 0.
    pub reasons: Vec<u16>,
    /// One array per metric of [`METRICS`], in order (empty where a saved folder lacks it).
    pub metrics: Vec<Vec<f32>>,
    /// |FK(IK(p)) − p| in mm (−1 where FK failed); empty unless the map is a round trip.
    pub roundtrip_mm: Vec<f32>,
}

impl MapArrays {
    /// Arrays with room for `samples` samples.
    pub fn with_capacity(samples: usize) -> Self {
        MapArrays {
            reasons: Vec::with_capacity(samples),
            metrics: METRICS
                .iter()
                .map(|_| Vec::with_capacity(samples))
                .collect(),
            roundtrip_mm: Vec::new(),
        }
    }

    /// Appends `records`; with `roundtrip`, their round-trip errors too.
    pub fn push(&mut self, records: &[SampleRecord], roundtrip: bool) {
        self.metrics.resize_with(METRICS.len(), Vec::new);
        self.reasons
            .extend(records.iter().map(|record| record.reasons() as u16));
        // Column by column over chunks that stay in cache: one pass over the records' memory.
        for chunk in records.chunks(COLUMN_CHUNK) {
            for (index, array) in self.metrics.iter_mut().enumerate() {
                array.extend(chunk.iter().map(|record| record.metric(index)));
            }
        }
        if roundtrip {
            self.roundtrip_mm
                .extend(records.iter().map(SampleRecord::roundtrip_mm));
        }
    }

    /// Metric `index` of [`METRICS`] at every sample (empty if the arrays lack it).
    pub fn metric(&self, index: usize) -> &[f32] {
        self.metrics.get(index).map_or(&[], Vec::as_slice)
    }

    /// 1 where reachable, else 0.
    pub fn reachable(&self) -> Vec<u8> {
        self.reasons.iter().map(|&r| (r == 0) as u8).collect()
    }
}

/// The element type of an exported array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArrayKind {
    U8,
    U16,
    F32,
}

/// Where an exported array's values come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArraySource {
    /// 1 where reachable (derived from the reasons; not read back).
    Reachable,
    Reasons,
    /// Metric `index` of [`METRICS`].
    Metric(usize),
    /// The round trip (round-trip maps only).
    RoundTrip,
}

/// One exported per-sample array: its name (`NAME.npy`, the VTK array), type and source.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ArrayDecl {
    pub name: &'static str,
    pub kind: ArrayKind,
    pub source: ArraySource,
}

/// Every array a full map exports, in file order: `reachable`, `reasons`, each exported
/// metric, and `roundtrip_mm`.
pub const ARRAYS: &[ArrayDecl] = &{
    const N: usize = 3 + exported_metrics();
    let mut out = [ArrayDecl {
        name: "reachable",
        kind: ArrayKind::U8,
        source: ArraySource::Reachable,
    }; N];
    out[1] = ArrayDecl {
        name: "reasons",
        kind: ArrayKind::U16,
        source: ArraySource::Reasons,
    };
    let mut at = 2;
    let mut index = 0;
    while index < METRICS.len() {
        if METRICS[index].export {
            out[at] = ArrayDecl {
                name: METRICS[index].name,
                kind: ArrayKind::F32,
                source: ArraySource::Metric(index),
            };
            at += 1;
        }
        index += 1;
    }
    out[at] = ArrayDecl {
        name: "roundtrip_mm",
        kind: ArrayKind::F32,
        source: ArraySource::RoundTrip,
    };
    out
};

const fn exported_metrics() -> usize {
    let mut count = 0;
    let mut index = 0;
    while index < METRICS.len() {
        count += METRICS[index].export as usize;
        index += 1;
    }
    count
}
