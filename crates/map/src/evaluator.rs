//! The evaluator contract: one slab of z layers in, per-layer reductions (and optionally the
//! per-sample values) out. Two implementations: `CpuEvaluator` (the f64 reference over rayon)
//! and deltaspace-gpu's evaluator (WGSL f32); both evaluate exactly the same grid indices.
//!
//! Per-sample values are written column by column straight into their destination
//! ([`SlabColumns`]): a full map's final arrays, or a check's slab buffer. There is no record
//! in between, so a full map copies each value once on its way from the evaluator.

use deltaspace_model::{GridSpec, Model, Sample};

use crate::contract::{DynamicsRecord, MapArrays, MapDynamics, MetricLanes, DYNAMICS, METRICS};
use crate::{LayerStats, MapError, Thresholds};

/// One slab request: layers `z_begin .. z_begin + layers` of `grid`.
#[derive(Debug, Clone, Copy)]
pub struct Slab<'a> {
    pub model: &'a Model,
    pub grid: &'a GridSpec,
    pub z_begin: u32,
    pub layers: u32,
    pub thresholds: Thresholds,
    /// Per-sample values also carry |FK(IK(p)) − p| (full maps only).
    pub roundtrip: bool,
    /// A `map --accel`: each reachable sample's dynamics too (its values, and the layers'
    /// dynamics extremes).
    pub dynamics: Option<MapDynamics>,
    /// Per-sample values also carry the joint values (`check` compares them; no export
    /// does, so a map leaves them out).
    pub joints: bool,
}

impl Slab<'_> {
    /// Samples of the slab.
    pub fn len(&self) -> usize {
        self.grid.layer_len() as usize * self.layers as usize
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The slab's first sample in the grid (x fastest, then y, then z).
    pub fn first_sample(&self) -> usize {
        self.grid.layer_len() as usize * self.z_begin as usize
    }

    /// u32 words per sample of the GPU's per-sample output: the reason bits, one per metric,
    /// and the round trip and the joint values where the slab asks for them.
    pub fn sample_words(&self) -> usize {
        sample_words(self.roundtrip, self.joints)
    }
}

/// u32 words per sample of per-sample output with or without the round trip and the joints.
pub const fn sample_words(roundtrip: bool, joints: bool) -> usize {
    1 + METRICS.len() + roundtrip as usize + 3 * joints as usize
}

/// Bytes per sample of a map's per-sample output as evaluators count it in
/// [`Evaluator::host_memory`]: the widest a map writes (with the round trip; only `check`
/// adds the joint values).
pub const MAP_SAMPLE_BYTES: u64 = 4 * sample_words(true, false) as u64;

/// Where an evaluator writes one slab's per-sample values (x fastest), each slice as long as
/// the slab: the reason bits, every metric of [`METRICS`] (NaN where it has no value: at an
/// unreachable sample, but for a metric defined `everywhere`), and, where the slab asks for
/// them, the round trip (NaN where unreachable or where FK failed), every dynamics value of
/// [`DYNAMICS`] (NaN where unreachable) and the joint values.
pub struct SlabColumns<'a> {
    pub reasons: &'a mut [u16],
    pub metrics: Vec<&'a mut [f32]>,
    pub roundtrip: Option<&'a mut [f32]>,
    pub dynamics: Vec<&'a mut [f32]>,
    pub joints: Option<[&'a mut [f32]; 3]>,
}

impl<'a> SlabColumns<'a> {
    /// Samples in each column.
    pub fn len(&self) -> usize {
        self.reasons.len()
    }

    pub fn is_empty(&self) -> bool {
        self.reasons.is_empty()
    }

    /// Refuses columns that do not fit `slab`: each as long as the slab, one per metric, the
    /// round trip, the dynamics and the joint values exactly where the slab asks for them.
    /// Both evaluators call it before writing anything.
    pub fn check(&self, slab: &Slab) -> Result<(), MapError> {
        let len = slab.len();
        let dynamics = if slab.dynamics.is_some() {
            DYNAMICS.len()
        } else {
            0
        };
        let wrong = |message: String| Err(MapError::Columns { message });
        if self.metrics.len() != METRICS.len() || self.dynamics.len() != dynamics {
            return wrong(format!(
                "{} metric and {} dynamics columns for {} and {dynamics}",
                self.metrics.len(),
                self.dynamics.len(),
                METRICS.len()
            ));
        }
        if self.roundtrip.is_some() != slab.roundtrip || self.joints.is_some() != slab.joints {
            return wrong(
                "the round trip or the joint values given where the slab has none, or the reverse"
                    .into(),
            );
        }
        let lengths = std::iter::once(self.reasons.len())
            .chain(self.metrics.iter().map(|column| column.len()))
            .chain(self.roundtrip.iter().map(|column| column.len()))
            .chain(self.dynamics.iter().map(|column| column.len()))
            .chain(
                self.joints
                    .iter()
                    .flat_map(|q| q.iter().map(|column| column.len())),
            );
        for found in lengths {
            if found != len {
                return wrong(format!("a column of {found} samples for a slab of {len}"));
            }
        }
        Ok(())
    }

    /// Writes sample `index`: its reason bits, its metrics (NaN where it has none) and its
    /// joint values where the columns keep them (the round trip and the dynamics have their
    /// own writers).
    pub fn write_sample(&mut self, index: usize, sample: &Sample) {
        self.reasons[index] = sample.reasons;
        let reachable = sample.reasons == 0;
        // Over the constant table alone (a constant trip count), so that the compiler can
        // unroll it and inline each metric's accessor.
        for (metric, decl) in METRICS.iter().enumerate() {
            self.metrics[metric][index] = if reachable || decl.everywhere {
                (decl.of)(sample) as f32
            } else {
                f32::NAN
            };
        }
        if let Some(joints) = &mut self.joints {
            for (column, q) in joints.iter_mut().zip(sample.q) {
                column[index] = q as f32;
            }
        }
    }

    /// Writes `rows` rows of `width` lanes of `lanes` (and their joint values from `q`, where
    /// the columns keep them), row r from lane `from + r·width`, to samples
    /// `index + r·stride ..`, as [`SlabColumns::write_sample`] would one by one: a column at
    /// a time, its rows one after the other (a tile of the CPU evaluator into its band).
    // Inlined, so that it is compiled for the vectors of its caller (the CPU evaluator's
    // AVX-512 and AVX2 builds).
    #[inline(always)]
    pub fn write_lanes<const N: usize>(
        &mut self,
        [index, stride]: [usize; 2],
        lanes: &MetricLanes<N>,
        q: &[[f64; N]; 3],
        from: usize,
        [rows, width]: [usize; 2],
    ) {
        // Row r: its lanes, then its samples.
        let lanes_of = |row: usize| from + row * width..from + row * width + width;
        let samples_of = |row: usize| index + row * stride..index + row * stride + width;
        for row in 0..rows {
            self.reasons[samples_of(row)].copy_from_slice(&lanes.reasons[lanes_of(row)]);
        }
        // Branch-free, so that it vectorises.
        let any_reachable = lanes.reasons[from..from + rows * width]
            .iter()
            .fold(false, |any, &r| any | (r == 0));
        for ((column, values), decl) in self.metrics.iter_mut().zip(&lanes.values).zip(METRICS) {
            let everywhere = decl.everywhere;
            if !(any_reachable || everywhere) {
                // No value to write (and `values` may hold none: MetricLanes::fill).
                for row in 0..rows {
                    column[samples_of(row)].fill(f32::NAN);
                }
                continue;
            }
            // Every lane first, in one loop across them (NaN through a mask of the bits, so
            // that it holds no branch), then the rows copied.
            let nan = f32::NAN.to_bits();
            let mut converted = [0.0f32; N];
            let lanes_in = from..from + rows * width;
            let (values, reasons) = (&values[lanes_in.clone()], &lanes.reasons[lanes_in]);
            for ((slot, &value), &bits) in converted.iter_mut().zip(values).zip(reasons) {
                let keep = (((bits == 0) | everywhere) as u32).wrapping_neg();
                *slot = f32::from_bits(((value as f32).to_bits() & keep) | (nan & !keep));
            }
            for row in 0..rows {
                let lanes_at = row * width..(row + 1) * width;
                column[samples_of(row)].copy_from_slice(&converted[lanes_at]);
            }
        }
        if let Some(joints) = &mut self.joints {
            for (column, q) in joints.iter_mut().zip(q) {
                for row in 0..rows {
                    let column = &mut column[samples_of(row)];
                    for (slot, &q) in column.iter_mut().zip(&q[lanes_of(row)]) {
                        *slot = q as f32;
                    }
                }
            }
        }
    }

    /// Writes sample `index`'s round trip, mm (`None`: no value, NaN), where the columns
    /// keep one.
    pub fn write_roundtrip(&mut self, index: usize, value: Option<f32>) {
        if let Some(column) = &mut self.roundtrip {
            column[index] = value.unwrap_or(f32::NAN);
        }
    }

    /// Writes sample `index`'s dynamics, where the columns keep them.
    pub fn write_dynamics(&mut self, index: usize, record: &DynamicsRecord) {
        for (value, column) in self.dynamics.iter_mut().enumerate() {
            column[index] = record.value(value);
        }
    }

    /// The columns cut into pieces of `chunk` samples (the last one shorter), in order: e.g.
    /// one per layer, for threads to fill side by side.
    pub fn split(self, chunk: usize) -> Vec<SlabColumns<'a>> {
        fn pieces<T>(slice: &mut [T], chunk: usize) -> std::collections::VecDeque<&mut [T]> {
            slice.chunks_mut(chunk.max(1)).collect()
        }
        let count = self.len().div_ceil(chunk.max(1));
        let mut reasons = pieces(self.reasons, chunk);
        let mut metrics: Vec<_> = self.metrics.into_iter().map(|m| pieces(m, chunk)).collect();
        let mut roundtrip = self.roundtrip.map(|r| pieces(r, chunk));
        let mut dynamics: Vec<_> = self
            .dynamics
            .into_iter()
            .map(|d| pieces(d, chunk))
            .collect();
        let mut joints = self.joints.map(|j| j.map(|q| pieces(q, chunk)));
        let mut take = |column: &mut std::collections::VecDeque<&'a mut [f32]>| {
            column.pop_front().unwrap_or_default()
        };
        let mut out = Vec::with_capacity(count);
        for _ in 0..count {
            out.push(SlabColumns {
                reasons: reasons.pop_front().unwrap_or_default(),
                metrics: metrics.iter_mut().map(&mut take).collect(),
                roundtrip: roundtrip.as_mut().map(&mut take),
                dynamics: dynamics.iter_mut().map(&mut take).collect(),
                joints: joints.as_mut().map(|j| j.each_mut().map(&mut take)),
            });
        }
        out
    }
}

impl MapArrays {
    /// The window of `slab`'s samples in arrays over its whole grid (made by
    /// [`MapArrays::try_zeroed`] with the slab's round trip and dynamics), for its
    /// evaluator to fill. Arrays that do not hold the slab give empty columns, which the
    /// evaluator refuses ([`SlabColumns::check`]).
    pub fn columns(&mut self, slab: &Slab) -> SlabColumns<'_> {
        let range = slab.first_sample()..slab.first_sample() + slab.len();
        fn window<T>(array: &mut [T], range: std::ops::Range<usize>) -> &mut [T] {
            array.get_mut(range).unwrap_or_default()
        }
        SlabColumns {
            reasons: window(&mut self.reasons, range.clone()),
            metrics: self
                .metrics
                .iter_mut()
                .map(|m| window(m, range.clone()))
                .collect(),
            roundtrip: slab
                .roundtrip
                .then(|| window(&mut self.roundtrip_mm, range.clone())),
            dynamics: self
                .dynamics
                .iter_mut()
                .map(|d| window(d, range.clone()))
                .collect(),
            joints: None,
        }
    }
}

/// One slab's per-sample values, owned: what `check` compares and tests look at. The same
/// columns as [`MapArrays`] (NaN in the same places), plus the joint values of a slab that
/// asks for them. Equality compares the floats' bits, as [`MapArrays`]'s does.
#[derive(Debug, Clone, Default)]
pub struct SlabRecords {
    pub arrays: MapArrays,
    /// q₁, q₂, q₃ by sample (empty unless the slab asked for the joints).
    pub joints: [Vec<f32>; 3],
}

impl PartialEq for SlabRecords {
    fn eq(&self, other: &Self) -> bool {
        let bits = |q: &[Vec<f32>; 3]| -> Vec<Vec<u32>> {
            q.iter()
                .map(|column| column.iter().map(|v| v.to_bits()).collect())
                .collect()
        };
        self.arrays == other.arrays && bits(&self.joints) == bits(&other.joints)
    }
}

impl SlabRecords {
    /// Columns as long as `slab`, for an evaluator to fill (their old values are kept where
    /// the length does not change: every value is written).
    pub fn columns(&mut self, slab: &Slab) -> SlabColumns<'_> {
        let len = slab.len();
        let arrays = &mut self.arrays;
        arrays.reasons.resize(len, 0);
        arrays.metrics.resize_with(METRICS.len(), Vec::new);
        let sized = |array: &mut Vec<f32>, wanted: bool| {
            array.resize(if wanted { len } else { 0 }, 0.0);
        };
        for metric in &mut arrays.metrics {
            sized(metric, true);
        }
        sized(&mut arrays.roundtrip_mm, slab.roundtrip);
        arrays.dynamics.resize_with(
            if slab.dynamics.is_some() {
                DYNAMICS.len()
            } else {
                0
            },
            Vec::new,
        );
        for value in &mut arrays.dynamics {
            sized(value, true);
        }
        for q in &mut self.joints {
            sized(q, slab.joints);
        }
        let [q0, q1, q2] = &mut self.joints;
        SlabColumns {
            reasons: &mut arrays.reasons,
            metrics: arrays.metrics.iter_mut().map(Vec::as_mut_slice).collect(),
            roundtrip: slab.roundtrip.then_some(arrays.roundtrip_mm.as_mut_slice()),
            dynamics: arrays.dynamics.iter_mut().map(Vec::as_mut_slice).collect(),
            joints: slab.joints.then_some([q0, q1, q2].map(Vec::as_mut_slice)),
        }
    }

    /// The joint values of sample `index` (0 where the slab did not ask for them).
    pub fn q(&self, index: usize) -> [f32; 3] {
        std::array::from_fn(|leg| self.joints[leg].get(index).copied().unwrap_or(0.0))
    }
}

impl<'a> Slab<'a> {
    /// The whole grid cut into slabs of at most `slab_layers` layers, in z order.
    pub fn cover(
        model: &'a Model,
        grid: &'a GridSpec,
        slab_layers: u32,
        thresholds: Thresholds,
        roundtrip: bool,
        dynamics: Option<MapDynamics>,
    ) -> Vec<Slab<'a>> {
        let mut slabs = Vec::new();
        let mut z_begin = 0;
        while z_begin < grid.nz() {
            let layers = slab_layers.max(1).min(grid.nz() - z_begin);
            slabs.push(Slab {
                model,
                grid,
                z_begin,
                layers,
                thresholds,
                roundtrip,
                dynamics,
                joints: false,
            });
            z_begin += layers;
        }
        slabs
    }
}

/// Host bytes an evaluator holds for one map (records in flight, staging buffers).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EvaluatorMemory {
    /// The most at once while it evaluates.
    pub during: u64,
    /// Still held after the evaluator is dropped (a driver's buffer pool keeps the largest).
    pub after: u64,
}

/// Where [`Evaluator::evaluate_slabs`] puts its results: each slab's per-sample values (when
/// it keeps them) and then its layer reductions.
pub trait SlabOutput {
    /// Whether slabs keep per-sample values (a full map, a check), or only reductions.
    fn per_sample(&self) -> bool;
    /// Where slab `slab`'s values go; `None` (a summary-only output) keeps none.
    fn columns(&mut self, slab: &Slab) -> Option<SlabColumns<'_>>;
    /// Slab `slab` is done: its values are in its columns, and these are its reductions.
    fn finish(&mut self, slab: &Slab, stats: Vec<LayerStats>) -> Result<(), MapError>;
}

/// A summary-only output: the layer reductions of every slab, in order.
#[derive(Debug, Default)]
pub struct LayersOnly {
    pub layers: Vec<LayerStats>,
}

impl SlabOutput for LayersOnly {
    fn per_sample(&self) -> bool {
        false
    }

    fn columns(&mut self, _slab: &Slab) -> Option<SlabColumns<'_>> {
        None
    }

    fn finish(&mut self, _slab: &Slab, stats: Vec<LayerStats>) -> Result<(), MapError> {
        self.layers.extend(stats);
        Ok(())
    }
}

pub trait Evaluator {
    /// "gpu" or "cpu".
    fn backend_name(&self) -> &'static str;
    /// The adapter (GPU) or the thread pool (CPU) that evaluates.
    fn adapter(&self) -> String;
    /// The most layers one slab may hold for this grid.
    fn max_slab_layers(&self, grid: &GridSpec, with_samples: bool) -> u32;
    /// The host memory this evaluator holds for a map of `grid`: at most while it
    /// evaluates, and what it still holds afterwards (see [`crate::MemoryEstimate`]).
    fn host_memory(&self, grid: &GridSpec, with_samples: bool) -> EvaluatorMemory;
    /// Evaluates a slab; with `out`, also writes every sample's values there.
    fn evaluate_slab(
        &mut self,
        slab: &Slab,
        out: Option<SlabColumns<'_>>,
    ) -> Result<Vec<LayerStats>, MapError>;
    /// Evaluates `slabs` in order into `out`. An evaluator may start a slab before the
    /// previous one's results are back (the GPU overlaps slab N+1's dispatch with slab N's
    /// readback); the default runs them one at a time.
    fn evaluate_slabs(&mut self, slabs: &[Slab], out: &mut dyn SlabOutput) -> Result<(), MapError> {
        for slab in slabs {
            let stats = self.evaluate_slab(slab, out.columns(slab))?;
            out.finish(slab, stats)?;
        }
        Ok(())
    }
    /// Seconds spent so far copying per-sample values from the device into their columns
    /// (the readback; 0 for an evaluator that writes them in place, as the CPU does).
    fn readback_seconds(&self) -> f64 {
        0.0
    }
    /// Samples one batch of a design sweep should hold: about a second of work.
    fn design_batch_samples(&self) -> u64;
    /// The per-layer reductions of every model over `grid` (a design sweep: summary-only
    /// maps). The default maps the designs one after another; the GPU runs many designs per
    /// dispatch.
    fn evaluate_designs(
        &mut self,
        models: &[&Model],
        grid: &GridSpec,
        thresholds: Thresholds,
        dynamics: Option<MapDynamics>,
    ) -> Result<Vec<Vec<LayerStats>>, MapError> {
        let slab_layers = self.max_slab_layers(grid, false);
        let mut out = Vec::with_capacity(models.len());
        for model in models {
            let slabs = Slab::cover(model, grid, slab_layers, thresholds, false, dynamics);
            let mut layers = LayersOnly::default();
            self.evaluate_slabs(&slabs, &mut layers)?;
            out.push(layers.layers);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use deltaspace_model::Geometry;

    /// A slab of `layers` layers of a 5 × 2 grid.
    fn with_slab<R>(layers: u32, roundtrip: bool, joints: bool, run: impl FnOnce(&Slab) -> R) -> R {
        let model = Model::new(&Geometry::igus_delta_360()).unwrap();
        let grid = GridSpec::from_box([0.0, 4.0, 0.0, 1.0, 0.0, 9.0], 1.0).unwrap();
        let slab = Slab {
            model: &model,
            grid: &grid,
            z_begin: 2,
            layers,
            thresholds: Thresholds::default(),
            roundtrip,
            dynamics: None,
            joints,
        };
        run(&slab)
    }

    #[test]
    fn split_pieces_cover_the_columns_in_order() {
        with_slab(3, true, true, |slab| {
            let mut records = SlabRecords::default();
            let pieces = records.columns(slab).split(4);
            assert_eq!(
                pieces.iter().map(SlabColumns::len).collect::<Vec<_>>(),
                [4, 4, 4, 4, 4, 4, 4, 2]
            );
            for (piece, mut columns) in pieces.into_iter().enumerate() {
                for at in 0..columns.len() {
                    let index = (piece * 4 + at) as f32;
                    columns.reasons[at] = index as u16;
                    for column in columns.metrics.iter_mut() {
                        column[at] = index;
                    }
                    columns.roundtrip.as_mut().unwrap()[at] = index;
                    for q in columns.joints.as_mut().unwrap().iter_mut() {
                        q[at] = index;
                    }
                }
            }
            let expected: Vec<f32> = (0..30).map(|i| i as f32).collect();
            assert_eq!(records.arrays.reasons, (0..30).collect::<Vec<u16>>());
            assert!(records.arrays.metrics.iter().all(|m| m == &expected));
            assert_eq!(records.arrays.roundtrip_mm, expected);
            assert!(records.joints.iter().all(|q| q == &expected));
        });
    }

    #[test]
    fn a_maps_window_is_its_slabs_samples() {
        with_slab(3, false, false, |slab| {
            let mut arrays = MapArrays::try_zeroed(slab.grid.len() as usize, false, false).unwrap();
            assert_eq!(arrays.len(), 100);
            let columns = arrays.columns(slab);
            assert_eq!((columns.len(), slab.first_sample()), (30, 20));
            assert!(columns.roundtrip.is_none() && columns.joints.is_none());
            columns.reasons.fill(7);
            let written: Vec<usize> = (0..100).filter(|&i| arrays.reasons[i] == 7).collect();
            assert_eq!(written, (20..50).collect::<Vec<_>>());
        });
    }

    #[test]
    fn write_sample_puts_nan_where_a_metric_has_no_value() {
        with_slab(1, true, false, |slab| {
            let mut records = SlabRecords::default();
            let mut columns = records.columns(slab);
            let sample = Sample {
                reasons: 1,
                lci: 0.5,
                reach_margin: -2.0,
                ..Sample::default()
            };
            columns.write_sample(3, &sample);
            columns.write_roundtrip(3, None);
            for (metric, decl) in METRICS.iter().enumerate() {
                let value = records.arrays.metric(metric)[3];
                if decl.everywhere {
                    assert_eq!(value, (decl.of)(&sample) as f32, "{}", decl.name);
                } else {
                    assert!(value.is_nan(), "{}", decl.name);
                }
            }
            assert!(records.arrays.roundtrip_mm[3].is_nan());
        });
    }
}
