//! The GPU evaluator: `shaders/workspace.wgsl` over one slab of z layers per dispatch.
//! Pipelines and buffers are made once and reused across slabs; buffers grow only when a
//! larger slab arrives. A map's slabs are pipelined: slab N+1 is dispatched before slab N is
//! read back, into the other of two staging buffers (but for a full map on a CPU adapter,
//! whose device shares the host's cores with the copy).

use deltaspace_map::contract::{DynamicsRecord, DynamicsStats, MapDynamics, DYNAMICS_WORDS};
use deltaspace_map::{
    sample_words, Evaluator, EvaluatorMemory, GpuError, LayerStats, MapError, Slab, SlabColumns,
    SlabOutput, Thresholds, MAP_SAMPLE_BYTES,
};
use deltaspace_model::{Architecture, GridSpec, Model};

use crate::columns::padded_layer_len;
use crate::context::{
    bind_group_layout, buffer, buffer_bind_group, compute_pass, pipeline_layout, uniform_for,
    AdapterSummary, GpuContext, PendingRead, Pipelines, MAPPED_STORAGE, STAGING, STORAGE, UNIFORM,
};
use crate::params::{
    dynamics_block, robot_block, DynamicsParams, LayerAccum, MapGridParams, ROBOT_BYTES,
};
use crate::shaders;
use crate::summary_kernel::PendingLayers;

/// Samples per workgroup (WORKGROUP of map_records.wgsl).
pub const WORKGROUP: u64 = shaders::RECORDS_WORKGROUP;

/// The map kernel's (LANES, ROWS): invocations per workgroup and the samples each takes in
/// pairs of neighbours, LANES · ROWS = [`WORKGROUP`]. On a CPU adapter (llvmpipe) one SIMD
/// vector of lanes ([`AdapterSummary::simd_lanes`]: 8 at 256 bits, 16 at 512), each taking
/// 16 or 8 pairs, so that the unreachable ones skip the singular values (DESIGN §7);
/// on a GPU an invocation per pair.
pub fn lanes_for_adapter(adapter: &AdapterSummary) -> (u32, u32) {
    match adapter.workgroup_lanes() {
        Some(lanes) => lanes_for_cpu(lanes),
        None => GPU_LANES,
    }
}

/// [`lanes_for_adapter`] of a CPU adapter whose workgroups take `lanes` invocations
/// ([`AdapterSummary::workgroup_lanes`]: 8 or 16, so that ROWS is 32 or 16).
pub fn lanes_for_cpu(lanes: u32) -> (u32, u32) {
    (lanes, WORKGROUP as u32 / lanes)
}

/// [`lanes_for_adapter`] of a GPU: an invocation per pair.
pub const GPU_LANES: (u32, u32) = (WORKGROUP as u32 / 2, 2);

/// Samples one batch of a design sweep holds (about a second on llvmpipe, far less on a GPU).
const GPU_BATCH_SAMPLES: u64 = 1 << 26;
/// Samples per dispatch, so that one dispatch stays well under a driver's watchdog.
const MAX_DISPATCH_SAMPLES: u64 = 1 << 26;
/// Bytes of per-sample values one slab may hold, to bound host and device memory (the device
/// buffer and two staging buffers: 48 MiB at most). Small slabs cost little: every buffer is
/// made once and reused, so a map pays the first touch of its buffers' pages only once
/// (on a CPU adapter a 2 mm map's evaluation and readback took 0.43 s with 128 MiB slabs,
/// 0.30 s with 16 MiB ones, and 290 MiB less memory).
const MAX_SLAB_SAMPLE_BYTES: u64 = 16 << 20;
/// Bytes per sample that slab sizes are counted in: the widest output (the round trip and
/// the joint values), so that a map's slabs and a check's are the same.
const WIDEST_SAMPLE_BYTES: u64 = 4 * sample_words(true, true) as u64;

struct Buffers {
    samples_capacity: u64,
    layers_capacity: u64,
    /// Bytes of the dynamics buffers (64 until a map with dynamics asks for more).
    dynamics_capacity: u64,
    /// The kernel's per-sample values, one per staging slot where the host reads them in
    /// place (`GpuContext::mappable_storage`), else one buffer twice.
    samples: [wgpu::Buffer; 2],
    layers: wgpu::Buffer,
    /// Each sample's dynamics record and each layer's dynamics extremes (`map --accel`).
    dyn_samples: wgpu::Buffer,
    dyn_layers: wgpu::Buffer,
    /// Two of each, so that one slab's readback can be pending while the next one runs.
    samples_staging: [wgpu::Buffer; 2],
    layers_staging: [wgpu::Buffer; 2],
    dyn_samples_staging: [wgpu::Buffer; 2],
    dyn_layers_staging: [wgpu::Buffer; 2],
    /// Made with the buffers, so that a slab creates nothing: one per slot, over its
    /// `samples`.
    bind_group: [wgpu::BindGroup; 2],
}

/// A full-map slab dispatched and copied to staging, not yet read back.
struct PendingSlab {
    samples: PendingRead,
    layers: PendingRead,
    /// The dynamics records and extremes of a map with dynamics.
    dynamics: Option<(PendingRead, PendingRead)>,
    /// Samples of a layer (its words on the device: `padded_layer_len`).
    layer_len: usize,
    /// The kernel wrote the round trip's column (ROUNDTRIP), which comes before the joints'.
    roundtrip: bool,
}

pub struct GpuEvaluator {
    ctx: GpuContext,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    /// Full-map pipelines by architecture, without and with the round trip, without and
    /// with dynamics, without and with the joint values.
    pipelines: Pipelines<(Architecture, bool, bool, bool)>,
    null_kinematics: bool,
    /// The map kernel's (LANES, ROWS).
    lanes: (u32, u32),
    /// Summary-only slabs run the sweep kernel for one design: the same sample positions and
    /// reductions (tests/sweep_kernel.rs checks them bit for bit), with its tile and leg
    /// shortcuts.
    summary: crate::summary_kernel::SummaryKernel,
    robot: wgpu::Buffer,
    grid: wgpu::Buffer,
    dynamics: wgpu::Buffer,
    buffers: Option<Buffers>,
    /// Seconds spent copying slabs' values from staging into their columns.
    readback_seconds: std::cell::Cell<f64>,
}

impl GpuEvaluator {
    pub fn new(ctx: GpuContext) -> Result<Self, GpuError> {
        let lanes = lanes_for_adapter(&ctx.adapter);
        Self::build(ctx, false, lanes)
    }

    /// With a chosen map-kernel shape (LANES, ROWS) (the results do not depend on it).
    ///
    /// # Panics
    /// Unless LANES · ROWS = [`WORKGROUP`] and ROWS is even, 2 ≤ ROWS ≤ 32.
    pub fn with_lanes(ctx: GpuContext, lanes: (u32, u32)) -> Result<Self, GpuError> {
        assert!(
            lanes.0 as u64 * lanes.1 as u64 == WORKGROUP
                && (2..=32).contains(&lanes.1)
                && lanes.1.is_multiple_of(2),
            "map_records.wgsl cannot run LANES, ROWS = {lanes:?}"
        );
        Self::build(ctx, false, lanes)
    }

    /// The memory floor of `deltaspace bench`: this evaluator's dispatch, reductions, writes
    /// and readback with no kinematics (its results are meaningless).
    pub fn memory_floor(ctx: GpuContext) -> Result<Self, GpuError> {
        let lanes = lanes_for_adapter(&ctx.adapter);
        Self::build(ctx, true, lanes)
    }

    fn build(ctx: GpuContext, null_kinematics: bool, lanes: (u32, u32)) -> Result<Self, GpuError> {
        let storage_rw = wgpu::BufferBindingType::Storage { read_only: false };
        let uniform_binding = wgpu::BufferBindingType::Uniform;
        let layout = bind_group_layout(
            &ctx.device,
            "records",
            &[
                uniform_binding,
                uniform_binding,
                storage_rw,
                storage_rw,
                uniform_binding,
                storage_rw,
                storage_rw,
            ],
        );
        let pipeline_layout = pipeline_layout(&ctx.device, "workspace", &layout);
        let summary = if null_kinematics {
            crate::summary_kernel::SummaryKernel::memory_floor(ctx.clone())?
        } else {
            crate::summary_kernel::SummaryKernel::new(ctx.clone())?
        };
        let robot = buffer(&ctx.device, "robot", ROBOT_BYTES as u64, UNIFORM);
        let grid = uniform_for::<MapGridParams>(&ctx.device, "grid");
        let dynamics = uniform_for::<DynamicsParams>(&ctx.device, "dynamics");
        ctx.check()?;
        Ok(GpuEvaluator {
            ctx,
            layout,
            pipeline_layout,
            pipelines: Pipelines::new(),
            null_kinematics,
            lanes,
            summary,
            robot,
            grid,
            dynamics,
            buffers: None,
            readback_seconds: std::cell::Cell::new(0.0),
        })
    }

    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// Samples of summary-only maps that ran kinematics since the last call (the summary
    /// kernel skips tiles that no leg can reach; full maps evaluate every sample).
    pub fn take_summary_samples_evaluated(&mut self) -> u64 {
        self.summary.take_samples_evaluated()
    }

    /// Buffers for a slab of `sample_bytes` records, `layer_bytes` of layer sums and
    /// `dynamics_bytes` of dynamics records and extremes (0 without dynamics: the dynamics
    /// buffers then stay at their 64-byte minimum).
    fn ensure_buffers(&mut self, sample_bytes: u64, layer_bytes: u64, dynamics_bytes: u64) {
        let fits = self.buffers.as_ref().is_some_and(|b| {
            b.samples_capacity >= sample_bytes
                && b.layers_capacity >= layer_bytes
                && b.dynamics_capacity >= dynamics_bytes
        });
        if fits {
            return;
        }
        let (old_samples, old_layers, old_dynamics) =
            self.buffers.as_ref().map_or((0, 0, 0), |b| {
                (b.samples_capacity, b.layers_capacity, b.dynamics_capacity)
            });
        let samples_capacity = sample_bytes.max(old_samples).max(64);
        let layers_capacity = layer_bytes.max(old_layers).max(64);
        let dynamics_capacity = dynamics_bytes.max(old_dynamics).max(64);
        let device = &self.ctx.device;
        let direct = self.ctx.mappable_storage;
        let samples = if direct {
            [0, 1].map(|_| buffer(device, "samples", samples_capacity, MAPPED_STORAGE))
        } else {
            let samples = buffer(device, "samples", samples_capacity, STORAGE);
            [samples.clone(), samples]
        };
        let layers = buffer(device, "layers", layers_capacity, STORAGE);
        let dyn_samples = buffer(device, "dynamics samples", dynamics_capacity, STORAGE);
        let dyn_layers = buffer(device, "dynamics layers", layers_capacity, STORAGE);
        let bind_group = [0, 1].map(|slot| {
            buffer_bind_group(
                device,
                "workspace",
                &self.layout,
                &[
                    &self.robot,
                    &self.grid,
                    &samples[slot],
                    &layers,
                    &self.dynamics,
                    &dyn_samples,
                    &dyn_layers,
                ],
            )
        });
        let staging = |label, size| [0, 1].map(|_| buffer(device, label, size, STAGING));
        // Read in place, the values need no staging (the smallest buffer stands for it).
        let samples_staging_capacity = if direct { 64 } else { samples_capacity };
        self.buffers = Some(Buffers {
            samples_capacity,
            layers_capacity,
            dynamics_capacity,
            samples_staging: staging("samples staging", samples_staging_capacity),
            layers_staging: staging("layers staging", layers_capacity),
            dyn_samples_staging: staging("dynamics samples staging", dynamics_capacity),
            dyn_layers_staging: staging("dynamics layers staging", layers_capacity),
            samples,
            layers,
            dyn_samples,
            dyn_layers,
            bind_group,
        });
    }

    /// Workgroup counts (x, y = layers, z) covering `layer_len` samples per layer.
    fn dispatch_shape(&self, layer_len: u64, layers: u32) -> (u32, u32, u32) {
        let max_dim = self.ctx.limits.max_compute_workgroups_per_dimension as u64;
        let chunks = layer_len.div_ceil(WORKGROUP).max(1);
        let x = chunks.min(max_dim);
        let z = chunks.div_ceil(x);
        (x as u32, layers, z as u32)
    }
}

impl Evaluator for GpuEvaluator {
    fn backend_name(&self) -> &'static str {
        "gpu"
    }

    fn design_batch_samples(&self) -> u64 {
        GPU_BATCH_SAMPLES
    }

    fn readback_seconds(&self) -> f64 {
        self.readback_seconds.get()
    }

    /// Many designs per dispatch: the summary kernel with the robots in a storage buffer.
    fn evaluate_designs(
        &mut self,
        models: &[&Model],
        grid: &GridSpec,
        thresholds: Thresholds,
        dynamics: Option<MapDynamics>,
    ) -> Result<Vec<Vec<LayerStats>>, MapError> {
        Ok(self
            .summary
            .evaluate_batch(models, grid, thresholds, dynamics.as_ref())?)
    }

    fn adapter(&self) -> String {
        self.ctx.adapter.label()
    }

    fn max_slab_layers(&self, grid: &GridSpec, with_samples: bool) -> u32 {
        let layer_len = grid.layer_len().max(1);
        let limits = &self.ctx.limits;
        let mut layers = (MAX_DISPATCH_SAMPLES / layer_len)
            .min(limits.max_compute_workgroups_per_dimension as u64)
            .min(grid.nz() as u64);
        if with_samples {
            let binding = limits
                .max_storage_buffer_binding_size
                .min(limits.max_buffer_size)
                .min(MAX_SLAB_SAMPLE_BYTES);
            layers = layers.min(binding / (padded_layer_len(layer_len) * WIDEST_SAMPLE_BYTES));
        }
        layers.max(1) as u32
    }

    /// A full map: the values buffer and two staging buffers (slabs N and N + 1 in
    /// flight), each a slab's values ([`MAP_SAMPLE_BYTES`] a sample); the staging buffers
    /// are copied straight into the map's arrays. The values buffer is host memory only on
    /// a CPU adapter (llvmpipe, lavapipe), where on Vulkan two values buffers are read in
    /// place instead (`GpuContext::mappable_storage`). A driver may keep the largest buffer after the
    /// evaluator is dropped (Mesa's GL pools it). A summary-only map holds a few kilobytes
    /// of per-layer sums.
    fn host_memory(&self, grid: &GridSpec, with_samples: bool) -> EvaluatorMemory {
        if !with_samples {
            return EvaluatorMemory::default();
        }
        let slab = self.max_slab_layers(grid, true) as u64
            * padded_layer_len(grid.layer_len())
            * MAP_SAMPLE_BYTES;
        // On a CPU adapter the values buffers are host memory too: two read in place, or
        // one beside the two staging buffers.
        let on_host = match (self.ctx.adapter.is_cpu(), self.ctx.mappable_storage) {
            (true, true) => 2,
            (true, false) => 3,
            (false, _) => 2,
        };
        // A driver may keep the largest buffer after it is dropped: Mesa's GL pools it, and
        // on lavapipe the pages stay resident while the figures draw (measured: a Vulkan map
        // with --accel and figures peaked above an estimate that left them out).
        EvaluatorMemory {
            during: on_host * slab,
            after: slab,
        }
    }

    fn evaluate_slab(
        &mut self,
        slab: &Slab,
        out: Option<SlabColumns<'_>>,
    ) -> Result<Vec<LayerStats>, MapError> {
        if let Some(out) = &out {
            out.check(slab)?;
        }
        let pending = self.start(slab, out.is_some(), 0)?;
        Ok(self.finish(pending, out)?)
    }

    fn evaluate_slabs(&mut self, slabs: &[Slab], out: &mut dyn SlabOutput) -> Result<(), MapError> {
        // Slab i runs in staging slot i % 2; slab i + 1 is queued before slab i is waited for,
        // so the device computes it while the host copies slab i into its columns. Not for a
        // full map on a CPU adapter: there the device's threads are the host's cores, so the
        // next slab's kernel would only take them from the copy (on llvmpipe the copy then
        // ran at a fifth of the memcpy bandwidth, and the map was no faster; PERFORMANCE.md).
        let per_sample = out.per_sample();
        let overlap = !(per_sample && self.ctx.adapter.is_cpu());
        let mut pending: Option<(&Slab, Pending)> = None;
        for (index, slab) in slabs.iter().enumerate() {
            if !overlap {
                if let Some(previous) = pending.take() {
                    self.finish_into(previous, out)?;
                }
            }
            let next = self.start(slab, per_sample, index % 2)?;
            if let Some(previous) = pending.replace((slab, next)) {
                self.finish_into(previous, out)?;
            }
        }
        if let Some(last) = pending {
            self.finish_into(last, out)?;
        }
        Ok(())
    }
}

/// One slab in flight: a summary-only one (reductions only) or a full one (with records).
enum Pending {
    Summary(PendingLayers),
    Full(PendingSlab),
}

impl GpuEvaluator {
    fn start(&mut self, slab: &Slab, with_samples: bool, slot: usize) -> Result<Pending, GpuError> {
        Ok(if with_samples {
            Pending::Full(self.start_full(slab, slot)?)
        } else {
            Pending::Summary(self.start_summary(slab, slot)?)
        })
    }

    /// Waits for `slab` and hands it to `out`: its values into the columns `out` gives, then
    /// its layers.
    fn finish_into(
        &mut self,
        (slab, work): (&Slab, Pending),
        out: &mut dyn SlabOutput,
    ) -> Result<(), MapError> {
        let columns = out.columns(slab);
        if let Some(columns) = &columns {
            columns.check(slab)?;
        }
        let stats = self.finish(work, columns)?;
        out.finish(slab, stats)
    }

    /// Waits for a slab; a full one's values go into `out` (given for a full slab).
    fn finish(
        &mut self,
        pending: Pending,
        out: Option<SlabColumns<'_>>,
    ) -> Result<Vec<LayerStats>, GpuError> {
        match (pending, out) {
            (Pending::Summary(layers), _) => self.finish_summary(layers),
            (Pending::Full(slab), Some(out)) => self.finish_full(slab, out),
            (Pending::Full(_), None) => Err(GpuError::Readback {
                message: "a full-map slab was given nowhere to write its values".into(),
            }),
        }
    }
}

impl GpuEvaluator {
    /// A summary-only slab: the sweep kernel for this one design.
    fn start_summary(&mut self, slab: &Slab, slot: usize) -> Result<PendingLayers, GpuError> {
        self.summary.start_layers(
            &[slab.model],
            slab.grid,
            slab.z_begin..slab.z_begin + slab.layers,
            slab.thresholds,
            slab.dynamics.as_ref(),
            slot,
        )
    }

    fn finish_summary(&mut self, pending: PendingLayers) -> Result<Vec<LayerStats>, GpuError> {
        Ok(self.summary.finish_layers(pending)?.swap_remove(0))
    }

    /// Dispatches a full-map slab and its copies into staging slot `slot` (0 or 1).
    fn start_full(&mut self, slab: &Slab, slot: usize) -> Result<PendingSlab, GpuError> {
        let grid = slab.grid;
        let layer_len = grid.layer_len();
        let sample_count = layer_len * slab.layers as u64;
        let sample_bytes =
            padded_layer_len(layer_len) * slab.layers as u64 * 4 * slab.sample_words() as u64;
        let layer_bytes = slab.layers as u64 * size_of::<LayerAccum>() as u64;
        let with_dynamics = slab.dynamics.is_some();
        let dyn_sample_bytes =
            with_dynamics as u64 * sample_count * size_of::<DynamicsRecord>() as u64;
        let dyn_layer_bytes = slab.layers as u64 * 4 * DYNAMICS_WORDS as u64;
        self.ensure_buffers(
            sample_bytes,
            layer_bytes.max(dyn_layer_bytes),
            dyn_sample_bytes,
        );
        let workgroups = self.dispatch_shape(layer_len, slab.layers);
        let key = (
            slab.model.architecture(),
            slab.roundtrip,
            with_dynamics,
            slab.joints,
        );
        let (ctx, layout) = (&self.ctx, &self.pipeline_layout);
        let (null_kinematics, (lanes, rows)) = (self.null_kinematics, self.lanes);
        let pipeline = self.pipelines.get(key, || {
            let (architecture, roundtrip, dynamics, joints) = key;
            let constants = [
                ("ROUNDTRIP", roundtrip as u32 as f64),
                ("JOINTS", joints as u32 as f64),
                ("NULL_KINEMATICS", null_kinematics as u32 as f64),
                ("LANES", lanes as f64),
                ("ROWS", rows as f64),
                ("DYNAMICS", dynamics as u32 as f64),
            ];
            let label = if roundtrip {
                "records + round trip"
            } else {
                "records"
            };
            let kernel = if ctx.int64 {
                shaders::ComputeKernel::RecordsWide
            } else {
                shaders::ComputeKernel::Records
            };
            ctx.compute_pipeline(kernel, architecture, label, Some(layout), &constants)
        });
        let buffers = self.buffers.as_ref().expect("ensured above");
        let queue = &self.ctx.queue;
        queue.write_buffer(&self.robot, 0, &robot_block(slab.model));
        let params = MapGridParams::new(
            grid,
            slab.z_begin,
            (slab.thresholds.near_type1, slab.thresholds.near_type2),
        );
        queue.write_buffer(&self.grid, 0, bytemuck::bytes_of(&params));
        if let Some(dynamics) = &slab.dynamics {
            queue.write_buffer(&self.dynamics, 0, &dynamics_block(dynamics));
        }
        let device = &self.ctx.device;
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("workspace"),
        });
        encoder.clear_buffer(&buffers.layers, 0, Some(layer_bytes));
        if with_dynamics {
            encoder.clear_buffer(&buffers.dyn_layers, 0, Some(dyn_layer_bytes));
        }
        compute_pass(
            &mut encoder,
            Some("workspace"),
            pipeline,
            &buffers.bind_group[slot],
            workgroups,
        );
        // Where the host reads the values: the kernel's own buffer where it can be mapped,
        // else its copy in staging.
        let samples_read = if self.ctx.mappable_storage {
            &buffers.samples[slot]
        } else {
            let staging = &buffers.samples_staging[slot];
            encoder.copy_buffer_to_buffer(&buffers.samples[slot], 0, staging, 0, sample_bytes);
            staging
        };
        let layers_staging = &buffers.layers_staging[slot];
        encoder.copy_buffer_to_buffer(&buffers.layers, 0, layers_staging, 0, layer_bytes);
        let (dyn_samples_staging, dyn_layers_staging) = (
            &buffers.dyn_samples_staging[slot],
            &buffers.dyn_layers_staging[slot],
        );
        if with_dynamics {
            encoder.copy_buffer_to_buffer(
                &buffers.dyn_samples,
                0,
                dyn_samples_staging,
                0,
                dyn_sample_bytes,
            );
            encoder.copy_buffer_to_buffer(
                &buffers.dyn_layers,
                0,
                dyn_layers_staging,
                0,
                dyn_layer_bytes,
            );
        }
        let submission = queue.submit([encoder.finish()]);
        self.ctx.check()?;
        Ok(PendingSlab {
            samples: PendingRead::new(samples_read, sample_bytes, submission.clone()),
            layers: PendingRead::new(layers_staging, layer_bytes, submission.clone()),
            dynamics: with_dynamics.then(|| {
                (
                    PendingRead::new(dyn_samples_staging, dyn_sample_bytes, submission.clone()),
                    PendingRead::new(dyn_layers_staging, dyn_layer_bytes, submission),
                )
            }),
            layer_len: layer_len as usize,
            roundtrip: slab.roundtrip,
        })
    }

    /// Runs `copy` (a readback's copy into the columns), adding its time to the readback's.
    fn timed_readback<R>(&self, copy: impl FnOnce() -> R) -> R {
        let started = std::time::Instant::now();
        let result = copy();
        let seconds = self.readback_seconds.get() + started.elapsed().as_secs_f64();
        self.readback_seconds.set(seconds);
        result
    }

    /// Waits for a full-map slab and copies its values into `out`.
    fn finish_full(
        &self,
        pending: PendingSlab,
        mut out: SlabColumns<'_>,
    ) -> Result<Vec<LayerStats>, GpuError> {
        let accums: Vec<LayerAccum> = self
            .ctx
            .finish_read(pending.layers, bytemuck::pod_collect_to_vec)?;
        let dynamics = std::mem::take(&mut out.dynamics);
        let (layer_len, roundtrip) = (pending.layer_len, pending.roundtrip);
        self.ctx.finish_read(pending.samples, |bytes| {
            self.timed_readback(|| crate::columns::copy_samples(bytes, layer_len, roundtrip, out))
        })?;
        let mut stats: Vec<LayerStats> = accums.iter().map(LayerAccum::stats).collect();
        if let Some((dyn_samples, dyn_layers)) = pending.dynamics {
            let words: Vec<u32> = self
                .ctx
                .finish_read(dyn_layers, bytemuck::pod_collect_to_vec)?;
            for (layer, words) in stats.iter_mut().zip(words.chunks(DYNAMICS_WORDS)) {
                layer.dynamics = DynamicsStats::from_gpu_words(words);
            }
            self.ctx.finish_read(dyn_samples, |bytes| {
                self.timed_readback(|| crate::columns::copy_dynamics(bytes, dynamics))
            })?;
        }
        Ok(stats)
    }
}

#[cfg(test)]
mod tests {
    use super::{lanes_for_adapter, GPU_LANES};
    use crate::summary_kernel::TileShape;
    use crate::AdapterSummary;

    /// The kernels' workgroups are as wide as the vector: half a 512-bit vector idle ran the
    /// summary map no faster than 256 bits (PERFORMANCE.md, "512-bit vectors").
    #[test]
    fn workgroups_follow_the_vector_width() {
        let adapter = AdapterSummary::named;
        let cpu = |bits: u32| adapter(&format!("llvmpipe (LLVM 15.0.6, {bits} bits)"), "Cpu");
        let widths = [128, 256, 512].map(|bits| {
            let cpu = cpu(bits);
            (
                TileShape::for_adapter(&cpu).lanes_x,
                lanes_for_adapter(&cpu),
            )
        });
        assert_eq!(widths, [(8, (8, 32)), (8, (8, 32)), (16, (16, 16))]);
        let gpu = adapter("NVIDIA H100", "DiscreteGpu");
        assert_eq!(TileShape::for_adapter(&gpu), TileShape::GPU);
        assert_eq!(lanes_for_adapter(&gpu), GPU_LANES);
    }
}
