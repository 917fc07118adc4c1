//! The dynamics at rest of a list of points on the GPU (`shaders/dynamics_points.wgsl`, with
//! the WGSL twin `shaders/dynamics_linear.wgsl`): each point's [`DynamicsRecord`], NaN where
//! it is not reachable. The f64 reference is `deltaspace_model::rest_affine`.

use deltaspace_map::GpuError;
use deltaspace_model::{Architecture, Model};

use crate::context::{
    bind_group_layout, buffer, buffer_bind_group, compute_pass, pipeline_layout, uniform_for,
    GpuContext, Pipelines, STAGING, STORAGE, UNIFORM,
};
use crate::params::{robot_block, ROBOT_BYTES};
pub use crate::params::{DynamicsParams, DynamicsRecord};
use crate::shaders::{ComputeKernel, DYNAMICS_WORKGROUP};

/// Points one call takes: 16 B in and 20 B out each, 36 MiB at most.
pub const MAX_POINTS: usize = 1 << 20;

pub struct GpuDynamics {
    ctx: GpuContext,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    pipelines: Pipelines<Architecture>,
    robot: wgpu::Buffer,
    params: wgpu::Buffer,
}

impl GpuDynamics {
    pub fn new(ctx: GpuContext) -> Result<Self, GpuError> {
        let device = &ctx.device;
        let uniform = wgpu::BufferBindingType::Uniform;
        let read = wgpu::BufferBindingType::Storage { read_only: true };
        let write = wgpu::BufferBindingType::Storage { read_only: false };
        let layout = bind_group_layout(device, "dynamics", &[uniform, uniform, read, write]);
        let kernel = GpuDynamics {
            pipeline_layout: pipeline_layout(device, "dynamics", &layout),
            pipelines: Pipelines::new(),
            robot: buffer(device, "robot", ROBOT_BYTES as u64, UNIFORM),
            params: uniform_for::<DynamicsParams>(device, "dynamics"),
            layout,
            ctx,
        };
        kernel.ctx.check()?;
        Ok(kernel)
    }

    /// The dynamics at rest of `model` with `params` at every point (mm), in order.
    ///
    /// # Panics
    /// With more than [`MAX_POINTS`] points (callers take them in chunks).
    pub fn at_points(
        &mut self,
        model: &Model,
        params: &DynamicsParams,
        points: &[[f32; 3]],
    ) -> Result<Vec<DynamicsRecord>, GpuError> {
        assert!(
            points.len() <= MAX_POINTS,
            "at most {MAX_POINTS} points per call"
        );
        if points.is_empty() {
            return Ok(Vec::new());
        }
        let device = &self.ctx.device;
        let queue = &self.ctx.queue;
        queue.write_buffer(&self.robot, 0, &robot_block(model));
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(params));
        let padded: Vec<[f32; 4]> = points.iter().map(|&[x, y, z]| [x, y, z, 0.0]).collect();
        let input = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("dynamics points"),
            size: (padded.len() * 16) as u64,
            usage: STORAGE,
            mapped_at_creation: false,
        });
        queue.write_buffer(&input, 0, bytemuck::cast_slice(&padded));
        let out_bytes = (points.len() * size_of::<DynamicsRecord>()) as u64;
        let output = buffer(device, "dynamics out", out_bytes, STORAGE);
        let staging = buffer(device, "dynamics staging", out_bytes, STAGING);
        let bind_group = buffer_bind_group(
            device,
            "dynamics",
            &self.layout,
            &[&self.robot, &self.params, &input, &output],
        );
        let architecture = model.geometry.architecture;
        let (ctx, layout) = (&self.ctx, &self.pipeline_layout);
        let pipeline = self.pipelines.get(architecture, || {
            let kernel = ComputeKernel::DynamicsPoints;
            ctx.compute_pipeline(kernel, architecture, "dynamics", Some(layout), &[])
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        let groups = (points.len() as u64).div_ceil(DYNAMICS_WORKGROUP) as u32;
        compute_pass(&mut encoder, None, pipeline, &bind_group, (groups, 1, 1));
        queue.submit([encoder.finish()]);
        self.ctx
            .read_buffer(&output, &staging, out_bytes, bytemuck::pod_collect_to_vec)
    }
}
