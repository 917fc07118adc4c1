//! The compute-ceiling calibration kernel of `deltaspace bench` (shaders/ceiling.wgsl).

use std::time::Instant;

use deltaspace_model::Architecture;

use super::context::{buffer_bind_group, compute_pass, GpuContext};
use super::shaders::CEILING_ITERATIONS;
use deltaspace_map::GpuError;

/// ITERATIONS of ceiling.wgsl.
/// Operations of one invocation: 4 chains × 4 lanes.
pub const OPS_PER_INVOCATION: u64 = CEILING_ITERATIONS * 4 * 4;
const WORKGROUP: u64 = 256;

/// The operation a ceiling kernel chains (its OP override).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CeilingOp {
    /// The roofline's compute ceiling: an FMA counts 2 flops.
    Fma = 0,
    /// These count 1 flop each, as in the map kernels' counts.
    Div = 1,
    Sqrt = 2,
    InverseSqrt = 3,
}

impl CeilingOp {
    pub const ALL: [CeilingOp; 4] = [Self::Fma, Self::Div, Self::Sqrt, Self::InverseSqrt];

    pub fn name(self) -> &'static str {
        match self {
            Self::Fma => "fma",
            Self::Div => "div",
            Self::Sqrt => "sqrt",
            Self::InverseSqrt => "inverse_sqrt",
        }
    }

    fn flops_per_op(self) -> u64 {
        if self == Self::Fma {
            2
        } else {
            1
        }
    }
}

pub struct Ceiling {
    ctx: GpuContext,
    pipeline: wgpu::ComputePipeline,
    sink: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    workgroups: u32,
    op: CeilingOp,
}

impl Ceiling {
    /// The FMA ceiling kernel of `workgroups` × 256 invocations.
    pub fn new(ctx: GpuContext, workgroups: u32) -> Result<Self, GpuError> {
        Self::with_op(ctx, workgroups, CeilingOp::Fma)
    }

    /// A ceiling kernel chaining `op`.
    pub fn with_op(ctx: GpuContext, workgroups: u32, op: CeilingOp) -> Result<Self, GpuError> {
        let device = &ctx.device;
        let pipeline = ctx.compute_pipeline(
            super::shaders::ComputeKernel::Ceiling,
            Architecture::default(),
            "ceiling",
            None,
            &[
                ("OP", op as u32 as f64),
                ("LANES", ctx.adapter.simd_lanes().unwrap_or(0) as f64),
            ],
        );
        let sink = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ceiling sink"),
            size: workgroups as u64 * WORKGROUP * 16,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let bind_group = buffer_bind_group(
            device,
            "ceiling",
            &pipeline.get_bind_group_layout(0),
            &[&sink],
        );
        ctx.check()?;
        Ok(Ceiling {
            ctx,
            pipeline,
            sink,
            bind_group,
            workgroups,
            op,
        })
    }

    /// Operations chained by one dispatch (FMAs for the FMA ceiling).
    pub fn ops(&self) -> u64 {
        self.workgroups as u64 * WORKGROUP * OPS_PER_INVOCATION
    }

    pub fn flops(&self) -> u64 {
        self.ops() * self.op.flops_per_op()
    }

    /// One timed dispatch, s.
    pub fn run(&self) -> Result<f64, GpuError> {
        let start = Instant::now();
        let mut encoder = self.ctx.device.create_command_encoder(&Default::default());
        compute_pass(
            &mut encoder,
            None,
            &self.pipeline,
            &self.bind_group,
            (self.workgroups, 1, 1),
        );
        self.ctx.queue.submit([encoder.finish()]);
        self.ctx.wait()?;
        let _ = &self.sink;
        Ok(start.elapsed().as_secs_f64())
    }
}
