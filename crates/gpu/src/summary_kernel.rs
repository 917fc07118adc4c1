//! The batched GPU evaluator of a design sweep: `shaders/sweep.wgsl` over many geometries per
//! dispatch. Robots go in a storage buffer, the design index is the dispatch's z, and only the
//! per-(design, layer) reductions come back — never the samples.

use deltaspace_map::contract::{DynamicsStats, MapDynamics, DYNAMICS_WORDS};
use deltaspace_map::{GpuError, LayerStats, Thresholds};
use deltaspace_model::{Architecture, GridSpec, Model};

use crate::context::{
    bind_group_layout, buffer, buffer_bind_group, compute_pass, pipeline_layout, uniform_for,
    AdapterSummary, GpuContext, PendingRead, Pipelines, STAGING, STORAGE,
};
use crate::dispatch::{pieces, row_stride};
use crate::params::{
    dynamics_block, robot_block, DynamicsParams, LayerAccum, MapGridParams, ROBOT_BYTES,
};
use crate::shaders;

/// The workgroup shape (the TILE_X, LANES_Y, ROWS_PER_LANE and TILES_PER_GROUP overrides of
/// sweep.wgsl): `lanes_x` × `lanes_y` invocations, each taking `rows` rows, so a tile of
/// `lanes_x` × (`lanes_y` · `rows`) samples of one layer; a workgroup takes `tiles_per_group`
/// tiles along x in turn, and with `paired` evaluates a lane's rows two at a time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TileShape {
    pub lanes_x: u32,
    pub lanes_y: u32,
    pub rows: u32,
    pub tiles_per_group: u32,
    pub paired: bool,
}

impl TileShape {
    /// The shape for `adapter`: [`TileShape::for_cpu`] with its SIMD lanes on a CPU adapter,
    /// [`TileShape::GPU`] on any other.
    pub fn for_adapter(adapter: &AdapterSummary) -> Self {
        match adapter.workgroup_lanes() {
            Some(lanes) => TileShape::for_cpu(lanes),
            None => TileShape::GPU,
        }
    }

    /// On a CPU adapter (llvmpipe) a workgroup runs as one SIMD bundle looping over its
    /// invocations, so one bundle of `lanes` lanes ([`AdapterSummary::workgroup_lanes`]: 8 at
    /// llvmpipe's default 256 bits, 16 at 512, where 8 would leave half of each vector idle)
    /// with many rows each amortises the barrier and the atomics best (measured: 2.5× the
    /// samples/s of 16 × 4 × 4), and 32 tiles per workgroup make a tile that the box test
    /// rules out cost only that test (PERFORMANCE.md, item 20); rows go two at a time, so
    /// that the out-of-order core overlaps their singular values (item 22).
    pub fn for_cpu(lanes: u32) -> Self {
        TileShape {
            lanes_x: lanes,
            lanes_y: 1,
            rows: 32,
            tiles_per_group: 32,
            paired: true,
        }
    }

    /// A GPU wants 64 lanes, a workgroup per tile and one row at a time (a pair would make a
    /// lane with an odd row count evaluate its last row twice).
    pub const GPU: TileShape = TileShape {
        lanes_x: 16,
        lanes_y: 4,
        rows: 4,
        tiles_per_group: 1,
        paired: false,
    };

    /// Whether the kernel can run this shape: a bit per row and per tile (at most 32 each, so
    /// a lane sums at most 1024 samples' lci, below 2^32 in 2^-20 fixed point) and no empty
    /// dimension.
    pub fn is_valid(&self) -> bool {
        self.lanes_x > 0
            && self.lanes_y > 0
            && (1..=32).contains(&self.rows)
            && (1..=32).contains(&self.tiles_per_group)
    }

    /// Samples of one tile.
    pub fn samples(&self) -> u64 {
        (self.lanes_x * self.lanes_y * self.rows) as u64
    }

    /// Tiles covering one layer of `grid`: (along x, in all).
    pub fn tiles(&self, grid: &GridSpec) -> (u64, u64) {
        let along_x = (grid.nx() as u64).div_ceil(self.lanes_x as u64);
        let along_y = (grid.ny() as u64).div_ceil((self.lanes_y * self.rows) as u64);
        (along_x, along_x * along_y)
    }

    /// Workgroups covering one layer of `grid`.
    pub fn groups(&self, grid: &GridSpec) -> u64 {
        let (along_x, tiles) = self.tiles(grid);
        along_x.div_ceil(self.tiles_per_group as u64) * (tiles / along_x)
    }
}

struct Buffers {
    designs: u64,
    layers_bytes: u64,
    robots: wgpu::Buffer,
    layers: wgpu::Buffer,
    /// Two, so that one readback can be pending while the next range runs.
    staging: [wgpu::Buffer; 2],
    /// Each (design, layer)'s dynamics extremes (`map --accel`, sweeps with `accel_mm_s2`).
    dyn_layers: wgpu::Buffer,
    dyn_staging: [wgpu::Buffer; 2],
    bind_group: wgpu::BindGroup,
}

/// A range of layers dispatched by [`SummaryKernel::start_layers`], not yet read back.
pub struct PendingLayers {
    read: PendingRead,
    /// The dynamics extremes, where the dispatch evaluated dynamics.
    dynamics: Option<PendingRead>,
    layers: u64,
    layers_bytes: u64,
}

pub struct SummaryKernel {
    ctx: GpuContext,
    tile: TileShape,
    null_kinematics: bool,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    /// By architecture, without and with dynamics, compiled on first use.
    pipelines: Pipelines<(Architecture, bool)>,
    grid: wgpu::Buffer,
    dynamics: wgpu::Buffer,
    buffers: Option<Buffers>,
    /// Samples that ran kinematics (not in a skipped tile) since the last
    /// [`SummaryKernel::take_samples_evaluated`].
    evaluated: u64,
}

impl SummaryKernel {
    pub fn new(ctx: GpuContext) -> Result<Self, GpuError> {
        let tile = TileShape::for_adapter(&ctx.adapter);
        Self::with_tile(ctx, tile)
    }

    /// With a chosen workgroup shape (the results do not depend on it).
    ///
    /// # Panics
    /// If the shape is not [`TileShape::is_valid`].
    pub fn with_tile(ctx: GpuContext, tile: TileShape) -> Result<Self, GpuError> {
        assert!(
            tile.is_valid(),
            "map_summary.wgsl cannot run the workgroup shape {tile:?}"
        );
        Self::build(ctx, tile, false)
    }

    /// The memory floor of `deltaspace bench`: this kernel's dispatch and reductions with no
    /// kinematics (its results are meaningless).
    pub fn memory_floor(ctx: GpuContext) -> Result<Self, GpuError> {
        let tile = TileShape::for_adapter(&ctx.adapter);
        Self::build(ctx, tile, true)
    }

    fn build(ctx: GpuContext, tile: TileShape, null_kinematics: bool) -> Result<Self, GpuError> {
        let layout = bind_group_layout(
            &ctx.device,
            "summary",
            &[
                wgpu::BufferBindingType::Storage { read_only: true },
                wgpu::BufferBindingType::Uniform,
                wgpu::BufferBindingType::Storage { read_only: false },
                wgpu::BufferBindingType::Uniform,
                wgpu::BufferBindingType::Storage { read_only: false },
            ],
        );
        let pipeline_layout = pipeline_layout(&ctx.device, "summary", &layout);
        let grid = uniform_for::<MapGridParams>(&ctx.device, "sweep grid");
        let dynamics = uniform_for::<DynamicsParams>(&ctx.device, "sweep dynamics");
        ctx.check()?;
        Ok(SummaryKernel {
            ctx,
            tile,
            null_kinematics,
            layout,
            pipeline_layout,
            pipelines: Pipelines::new(),
            grid,
            dynamics,
            buffers: None,
            evaluated: 0,
        })
    }

    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// Samples that ran kinematics since the last call: the rest were in tiles that the
    /// kernel's box test skipped. `deltaspace bench` counts the map's flops from it.
    pub fn take_samples_evaluated(&mut self) -> u64 {
        std::mem::take(&mut self.evaluated)
    }

    /// The most designs one readback holds: their robots and per-layer reductions must each
    /// fit in one storage binding.
    fn designs_per_readback(&self, grid: &GridSpec) -> u64 {
        let limits = &self.ctx.limits;
        let binding = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let per_design =
            (grid.nz() as u64 * size_of::<LayerAccum>() as u64).max(ROBOT_BYTES as u64);
        (binding / per_design).max(1)
    }

    fn ensure_buffers(&mut self, designs: u64, layers_bytes: u64) {
        if self
            .buffers
            .as_ref()
            .is_some_and(|b| b.designs >= designs && b.layers_bytes >= layers_bytes)
        {
            return;
        }
        let device = &self.ctx.device;
        // The robots are only written, never copied out.
        let robots = buffer(
            device,
            "sweep robots",
            designs * ROBOT_BYTES as u64,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        );
        let layers = buffer(device, "sweep layers", layers_bytes, STORAGE);
        let staging = || buffer(device, "sweep layers staging", layers_bytes, STAGING);
        // A LayerAccum is larger than a layer's dynamics words: the same capacity holds them.
        let dyn_layers = buffer(device, "sweep dynamics layers", layers_bytes, STORAGE);
        let bind_group = buffer_bind_group(
            device,
            "sweep",
            &self.layout,
            &[&robots, &self.grid, &layers, &self.dynamics, &dyn_layers],
        );
        self.buffers = Some(Buffers {
            designs,
            layers_bytes,
            robots,
            layers,
            staging: [staging(), staging()],
            dyn_layers,
            dyn_staging: [staging(), staging()],
            bind_group,
        });
    }

    /// The per-layer reductions of every model over `grid`, one `Vec` of `nz` layers each.
    pub fn evaluate_batch(
        &mut self,
        models: &[&Model],
        grid: &GridSpec,
        thresholds: Thresholds,
        dynamics: Option<&MapDynamics>,
    ) -> Result<Vec<Vec<LayerStats>>, GpuError> {
        let per_readback = self.designs_per_readback(grid) as usize;
        let mut out = Vec::with_capacity(models.len());
        for part in models.chunks(per_readback) {
            let pending = self.start_layers(part, grid, 0..grid.nz(), thresholds, dynamics, 0)?;
            out.extend(self.finish_layers(pending)?);
        }
        Ok(out)
    }

    /// Queues the dispatches that reduce layers `layers` of `grid` for every model, and the
    /// copy of their reductions into staging buffer `slot` (0 or 1), without waiting
    /// ([`Self::finish_layers`] waits: one `Vec` per model, one entry per layer of the range).
    /// A summary-only map starts its next slab in the other slot before it reads this one
    /// back. The queue runs the two in order, so they may share the robots, grid and layers
    /// buffers.
    pub fn start_layers(
        &mut self,
        models: &[&Model],
        grid: &GridSpec,
        layers: std::ops::Range<u32>,
        thresholds: Thresholds,
        dynamics: Option<&MapDynamics>,
        slot: usize,
    ) -> Result<PendingLayers, GpuError> {
        let designs = models.len() as u64;
        let nz = (layers.end - layers.start) as u64;
        let layers_bytes = designs * nz * size_of::<LayerAccum>() as u64;
        self.ensure_buffers(designs, layers_bytes);
        let architecture = models
            .first()
            .map_or(Architecture::default(), |m| m.architecture());
        if models.iter().any(|m| m.architecture() != architecture) {
            return Err(GpuError::Rejected {
                message: "one summary dispatch holds robots of one architecture".into(),
            });
        }
        let (ctx, layout, tile, null_kinematics) = (
            &self.ctx,
            &self.pipeline_layout,
            self.tile,
            self.null_kinematics,
        );
        let with_dynamics = dynamics.is_some();
        let pipeline = self.pipelines.get((architecture, with_dynamics), || {
            let constants = [
                ("TILE_X", tile.lanes_x as f64),
                ("LANES_Y", tile.lanes_y as f64),
                ("ROWS_PER_LANE", tile.rows as f64),
                ("TILES_PER_GROUP", tile.tiles_per_group as f64),
                ("PAIRED", tile.paired as u32 as f64),
                ("NULL_KINEMATICS", null_kinematics as u32 as f64),
                ("DYNAMICS", with_dynamics as u32 as f64),
            ];
            let kernel = shaders::ComputeKernel::Summary;
            ctx.compute_pipeline(kernel, architecture, "summary", Some(layout), &constants)
        });
        let buffers = self.buffers.as_ref().expect("ensured above");
        let robots: Vec<u8> = models.iter().flat_map(|m| robot_block(m)).collect();
        let queue = &self.ctx.queue;
        let device = &self.ctx.device;
        queue.write_buffer(&buffers.robots, 0, &robots);
        if let Some(dynamics) = dynamics {
            queue.write_buffer(&self.dynamics, 0, &dynamics_block(dynamics));
        }
        let dyn_bytes = designs * nz * 4 * DYNAMICS_WORDS as u64;
        let (tiles_x, _) = self.tile.tiles(grid);
        let mut params = MapGridParams {
            tiles_x: tiles_x as u32,
            layer_base: layers.start,
            layer_count: nz as u32,
            ..MapGridParams::new(grid, 0, (thresholds.near_type1, thresholds.near_type2))
        };
        let pieces = pieces(
            self.tile.groups(grid),
            self.tile.samples() * self.tile.tiles_per_group as u64,
            nz,
            designs,
            self.ctx.limits.max_compute_workgroups_per_dimension as u64,
        );
        let last = pieces.len() - 1;
        let mut submission = None;
        for (index, piece) in pieces.into_iter().enumerate() {
            params.z_begin = layers.start + piece.layer.0 as u32;
            params.group_begin = piece.chunk.0 as u32;
            params.design_begin = piece.design.0 as u32;
            params.layer_stride = row_stride(piece.layer.1 as u32);
            params.design_stride = row_stride(piece.design.1 as u32);
            queue.write_buffer(&self.grid, 0, bytemuck::bytes_of(&params));
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("sweep"),
            });
            if index == 0 {
                encoder.clear_buffer(&buffers.layers, 0, Some(layers_bytes));
                if with_dynamics {
                    encoder.clear_buffer(&buffers.dyn_layers, 0, Some(dyn_bytes));
                }
            }
            compute_pass(
                &mut encoder,
                Some("sweep"),
                pipeline,
                &buffers.bind_group,
                (
                    piece.chunk.1 as u32,
                    piece.layer.1 as u32,
                    piece.design.1 as u32,
                ),
            );
            if index == last {
                encoder.copy_buffer_to_buffer(
                    &buffers.layers,
                    0,
                    &buffers.staging[slot],
                    0,
                    layers_bytes,
                );
                if with_dynamics {
                    encoder.copy_buffer_to_buffer(
                        &buffers.dyn_layers,
                        0,
                        &buffers.dyn_staging[slot],
                        0,
                        dyn_bytes,
                    );
                }
            }
            submission = Some(queue.submit([encoder.finish()]));
            self.ctx.check()?;
        }
        let submission = submission.expect("at least one piece");
        Ok(PendingLayers {
            dynamics: with_dynamics.then(|| {
                PendingRead::new(&buffers.dyn_staging[slot], dyn_bytes, submission.clone())
            }),
            read: PendingRead::new(&buffers.staging[slot], layers_bytes, submission),
            layers: nz,
            layers_bytes,
        })
    }

    /// Waits for a [`Self::start_layers`] and decodes its reductions.
    pub fn finish_layers(
        &mut self,
        pending: PendingLayers,
    ) -> Result<Vec<Vec<LayerStats>>, GpuError> {
        let nz = pending.layers as usize;
        let accums: Vec<LayerAccum> = self
            .ctx
            .finish_read(pending.read, bytemuck::pod_collect_to_vec)?;
        debug_assert_eq!(
            accums.len() * size_of::<LayerAccum>(),
            pending.layers_bytes as usize
        );
        self.evaluated += accums.iter().map(|a| a.evaluated() as u64).sum::<u64>();
        let mut stats: Vec<LayerStats> = accums.iter().map(LayerAccum::stats).collect();
        if let Some(read) = pending.dynamics {
            let words: Vec<u32> = self.ctx.finish_read(read, bytemuck::pod_collect_to_vec)?;
            for (layer, words) in stats.iter_mut().zip(words.chunks(DYNAMICS_WORDS)) {
                layer.dynamics = DynamicsStats::from_gpu_words(words);
            }
        }
        Ok(stats.chunks(nz).map(<[LayerStats]>::to_vec).collect())
    }
}
