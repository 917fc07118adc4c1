//! The per-sample record of a full map, as both evaluators write it: the three joint values,
//! the reason bits, one f32 per metric of [`METRICS`] in order, and the round trip. The GPU
//! kernel writes this very layout (its WGSL struct is generated from the same table).

use bytemuck::{Pod, Zeroable};

use deltaspace_model::Sample;

use super::METRICS;

/// u32 words of one record.
pub const RECORD_WORDS: usize = 5 + METRICS.len();
const REASONS: usize = 3;
const FIRST_METRIC: usize = 4;
const ROUNDTRIP: usize = RECORD_WORDS - 1;

/// One evaluated sample.
#[repr(transparent)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct SampleRecord {
    /// [q₁, q₂, q₃, reasons, metrics…, roundtrip_mm]: f32 bits but the reasons.
    pub words: [u32; RECORD_WORDS],
}

impl Default for SampleRecord {
    fn default() -> Self {
        SampleRecord::zeroed()
    }
}

impl SampleRecord {
    /// The f32 record of an f64 reference sample (round trip 0).
    pub fn from_sample(sample: &Sample) -> Self {
        let mut record = SampleRecord::zeroed();
        for (leg, q) in sample.q.iter().enumerate() {
            record.words[leg] = (*q as f32).to_bits();
        }
        record.words[REASONS] = sample.reasons as u32;
        for (index, metric) in METRICS.iter().enumerate() {
            record.words[FIRST_METRIC + index] = ((metric.of)(sample) as f32).to_bits();
        }
        record
    }

    /// Joint values, mm (where a leg has a real root).
    pub fn q(&self) -> [f32; 3] {
        std::array::from_fn(|leg| f32::from_bits(self.words[leg]))
    }

    /// Reason bits; 0 exactly when reachable.
    pub fn reasons(&self) -> u32 {
        self.words[REASONS]
    }

    pub fn reachable(&self) -> bool {
        self.reasons() == 0
    }

    /// Metric `index` of [`METRICS`].
    pub fn metric(&self, index: usize) -> f32 {
        f32::from_bits(self.words[FIRST_METRIC + index])
    }

    /// |FK(IK(p)) − p| of a reachable sample in a round-trip map, mm; −1 where FK found no
    /// intersection; 0 otherwise.
    pub fn roundtrip_mm(&self) -> f32 {
        f32::from_bits(self.words[ROUNDTRIP])
    }

    pub fn set_roundtrip_mm(&mut self, value: f32) {
        self.words[ROUNDTRIP] = value.to_bits();
    }
}
