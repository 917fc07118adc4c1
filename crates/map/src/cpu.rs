//! The f64 reference evaluator over rayon: the same grid indices the GPU evaluates.

use rayon::prelude::*;

use deltaspace_model::{evaluate, sphere_intersection, GridSpec, Point};

use crate::contract::{DynamicsRecord, MapDynamics};
use crate::{Evaluator, EvaluatorMemory, LayerStats, MapError, SampleRecord, Slab, SlabRecords};

/// Most samples one CPU slab holds, to bound host memory.
const MAX_SLAB_SAMPLES: u64 = 1 << 24;
/// Samples one batch of a design sweep holds (about a second on two cores).
const CPU_BATCH_SAMPLES: u64 = 1 << 23;

#[derive(Debug, Default)]
pub struct CpuEvaluator;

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

    /// One slab's records (a summary-only map keeps none).
    fn host_memory(&self, grid: &GridSpec, with_samples: bool) -> EvaluatorMemory {
        let slab = self.max_slab_layers(grid, with_samples) as u64 * grid.layer_len();
        EvaluatorMemory {
            during: with_samples as u64 * slab * size_of::<SampleRecord>() as u64,
            after: 0,
        }
    }

    fn evaluate_slab(
        &mut self,
        slab: &Slab,
        records: Option<&mut SlabRecords>,
    ) -> Result<Vec<LayerStats>, MapError> {
        let grid = slab.grid;
        let layer_len = grid.layer_len() as usize;
        let evaluate_layer =
            |k: u32,
             mut out: Option<&mut [SampleRecord]>,
             mut dynamics_out: Option<&mut [DynamicsRecord]>| {
                let mut stats = LayerStats::default();
                for j in 0..grid.ny() {
                    for i in 0..grid.nx() {
                        let p = grid.position(i, j, k);
                        let sample = evaluate(slab.model, Point::from_array(p));
                        stats.add_sample(&sample, p, &slab.thresholds);
                        if let Some(dynamics) = &slab.dynamics {
                            let record = if sample.reachable {
                                let values = dynamics.sample(slab.model, Point::from_array(p));
                                stats.dynamics.add(&values);
                                DynamicsRecord::from_sample(&values)
                            } else {
                                MapDynamics::none()
                            };
                            if let Some(out) = dynamics_out.as_deref_mut() {
                                out[(i + j * grid.nx()) as usize] = record;
                            }
                        }
                        if let Some(out) = out.as_deref_mut() {
                            let mut record = SampleRecord::from_sample(&sample);
                            if slab.roundtrip && sample.reachable {
                                record.set_roundtrip_mm(
                                    match sphere_intersection(slab.model, sample.q) {
                                        Ok(back) => (back - Point::from_array(p)).length() as f32,
                                        Err(_) => -1.0,
                                    },
                                );
                            }
                            out[(i + j * grid.nx()) as usize] = record;
                        }
                    }
                }
                stats
            };
        let layers: Vec<u32> = (slab.z_begin..slab.z_begin + slab.layers).collect();
        let stats = match records {
            Some(out) => {
                let len = layer_len * slab.layers as usize;
                out.samples.clear();
                out.samples.resize(len, SampleRecord::default());
                out.dynamics.clear();
                if slab.dynamics.is_some() {
                    out.dynamics.resize(len, MapDynamics::none());
                    out.samples
                        .par_chunks_mut(layer_len)
                        .zip(out.dynamics.par_chunks_mut(layer_len))
                        .zip(layers.par_iter())
                        .map(|((chunk, dynamics), &k)| {
                            evaluate_layer(k, Some(chunk), Some(dynamics))
                        })
                        .collect()
                } else {
                    out.samples
                        .par_chunks_mut(layer_len)
                        .zip(layers.par_iter())
                        .map(|(chunk, &k)| evaluate_layer(k, Some(chunk), None))
                        .collect()
                }
            }
            None => layers
                .par_iter()
                .map(|&k| evaluate_layer(k, None, None))
                .collect(),
        };
        Ok(stats)
    }
}
