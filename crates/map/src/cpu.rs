//! The f64 reference evaluator over rayon: the same grid indices the GPU evaluates.

use rayon::prelude::*;

use super::evaluator::{Evaluator, LayerStats, Slab};
use crate::errors::MapError;
use crate::SampleRecord;
use deltaspace_model::GridSpec;
use deltaspace_model::{
    evaluate, reason_bit, sphere_intersection, Point, REASON_ASSEMBLY_MODE_BIT, REASON_BALL_JOINT,
};

/// Most samples one CPU slab holds, to bound host memory.
const MAX_SLAB_SAMPLES: u64 = 1 << 24;
/// Samples one batch of a design sweep holds (about a second on two cores).
const CPU_BATCH_SAMPLES: u64 = 1 << 23;

#[derive(Debug, Default)]
pub struct CpuEvaluator;

fn ball_joint_bits() -> u16 {
    (0..3)
        .map(|leg| reason_bit(leg, REASON_BALL_JOINT))
        .fold(0, |a, b| a | b)
}

impl Evaluator for CpuEvaluator {
    fn backend_name(&self) -> &'static str {
        "cpu"
    }

    fn adapter(&self) -> String {
        format!(
            "f64 reference, rayon × {} threads",
            rayon::current_num_threads()
        )
    }

    fn design_batch_samples(&self) -> u64 {
        CPU_BATCH_SAMPLES
    }

    fn max_slab_layers(&self, grid: &GridSpec, _with_samples: bool) -> u32 {
        (MAX_SLAB_SAMPLES / grid.layer_len().max(1)).clamp(1, grid.nz() as u64) as u32
    }

    fn evaluate_slab(
        &mut self,
        slab: &Slab,
        samples: Option<&mut Vec<SampleRecord>>,
    ) -> Result<Vec<LayerStats>, MapError> {
        let grid = slab.grid;
        let layer_len = grid.layer_len() as usize;
        let ball_bits = ball_joint_bits();
        let evaluate_layer = |k: u32, mut out: Option<&mut [SampleRecord]>| {
            let mut stats = LayerStats::default();
            let mut min_r2 = f64::INFINITY;
            for j in 0..grid.ny() {
                for i in 0..grid.nx() {
                    let p = grid.position(i, j, k);
                    let sample = evaluate(slab.model, Point::from_array(p));
                    if sample.reachable {
                        stats.reachable += 1;
                        stats.lci_sum += sample.lci;
                        stats.near_type1 += (sample.t1 < slab.thresholds.near_type1) as u64;
                        stats.near_type2 += (sample.t2 < slab.thresholds.near_type2) as u64;
                    } else {
                        min_r2 = min_r2.min(p[0] * p[0] + p[1] * p[1]);
                        stats.ball_joint_limited += (sample.reasons & ball_bits != 0) as u64;
                        stats.assembly_mode +=
                            (sample.reasons & REASON_ASSEMBLY_MODE_BIT != 0) as u64;
                    }
                    if let Some(out) = out.as_deref_mut() {
                        let mut record = SampleRecord::from_sample(&sample);
                        if slab.roundtrip && sample.reachable {
                            record.roundtrip_mm = match sphere_intersection(slab.model, sample.q) {
                                Ok(back) => (back - Point::from_array(p)).length() as f32,
                                Err(_) => -1.0,
                            };
                        }
                        out[(i + j * grid.nx()) as usize] = record;
                    }
                }
            }
            stats.min_unreachable_radius = min_r2.is_finite().then(|| min_r2.sqrt());
            stats
        };
        let layers: Vec<u32> = (slab.z_begin..slab.z_begin + slab.layers).collect();
        let stats = match samples {
            Some(out) => {
                out.clear();
                out.resize(layer_len * slab.layers as usize, SampleRecord::default());
                out.par_chunks_mut(layer_len)
                    .zip(layers.par_iter())
                    .map(|(chunk, &k)| evaluate_layer(k, Some(chunk)))
                    .collect()
            }
            None => layers
                .par_iter()
                .map(|&k| evaluate_layer(k, None))
                .collect(),
        };
        Ok(stats)
    }
}
