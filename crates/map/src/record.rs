//! The per-sample record: what the evaluators hand to a map for every sample of a full map.

use bytemuck::{Pod, Zeroable};

use deltaspace_model::Sample;

/// One evaluated sample, as both evaluators write it (the GPU kernel in this very layout).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
pub struct SampleRecord {
    pub q: [f32; 3],
    pub reasons: u32,
    pub lci: f32,
    pub sigma_max: f32,
    pub sigma_min: f32,
    pub t1: f32,
    pub t2: f32,
    pub ball_joint_deg: f32,
    /// |FK(IK(p)) − p| of a reachable sample in a round-trip map, mm; −1 where FK found no
    /// intersection; 0 otherwise.
    pub roundtrip_mm: f32,
}

impl SampleRecord {
    /// The f32 record of an f64 reference sample.
    pub fn from_sample(sample: &Sample) -> Self {
        SampleRecord {
            q: sample.q.map(|q| q as f32),
            reasons: sample.reasons as u32,
            lci: sample.lci as f32,
            sigma_max: sample.sigma_max as f32,
            sigma_min: sample.sigma_min as f32,
            t1: sample.t1 as f32,
            t2: sample.t2 as f32,
            ball_joint_deg: sample.ball_joint_deg as f32,
            roundtrip_mm: 0.0,
        }
    }

    pub fn reachable(&self) -> bool {
        self.reasons == 0
    }
}
