//! The host of shaders/rotary_probe.wgsl: one dispatch per robot and input list, each entry
//! point's output read back whole. Test-only; the map kernels will reach the twin through
//! `#import kinematics` once the architecture enum has the rotary delta.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use deltaspace_map::GpuError;
use deltaspace_model::RotaryModel;

use crate::context::{
    bind_group_layout, buffer, buffer_bind_group, compute_pass, pipeline_layout, uniform_for,
    GpuContext, STAGING, STORAGE, UNIFORM,
};
use crate::rotary_params::RotaryRobotParams;
use crate::shaders::rotary_probe_source;

const WORKGROUP: usize = 64;

/// WGSL `ProbeSample`: the twin's `Sample`, field by field (units in kinematics_rotary.wgsl).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct RotaryProbeSample {
    pub q: [f32; 3],
    pub reasons: u32,
    pub lci: f32,
    pub sigma_max: f32,
    pub sigma_min: f32,
    pub t1: f32,
    pub t2: f32,
    pub ball_joint_deg: f32,
    pub stroke_margin: f32,
    pub reach_margin: f32,
}

/// WGSL `ProbeForward`: FK's pose, |det| and status code (FK_*).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct RotaryProbeForward {
    pub p: [f32; 3],
    pub t2: f32,
    pub status: u32,
    pub _pad: [u32; 3],
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct ProbeParams {
    count: u32,
    _pad: [u32; 3],
}

/// How `evaluate_points` evaluates: `evaluate` or `evaluate_pair`, full or as the summary does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variant {
    pub paired: bool,
    pub full: bool,
}

impl Variant {
    pub const FULL: Variant = Variant {
        paired: false,
        full: true,
    };
}

pub struct RotaryProbe {
    pub ctx: GpuContext,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
}

/// Which entry point, and the binding its output is in.
#[derive(Clone, Copy)]
enum Entry {
    Evaluate(Variant),
    Forward,
    Boxes,
}

impl RotaryProbe {
    pub fn new(ctx: GpuContext) -> Self {
        let device = &ctx.device;
        let uniform = wgpu::BufferBindingType::Uniform;
        let read = wgpu::BufferBindingType::Storage { read_only: true };
        let rw = wgpu::BufferBindingType::Storage { read_only: false };
        let layout = bind_group_layout(
            device,
            "rotary probe",
            &[uniform, uniform, read, rw, rw, rw],
        );
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("rotary_probe"),
            source: wgpu::ShaderSource::Wgsl(rotary_probe_source().into()),
        });
        RotaryProbe {
            pipeline_layout: pipeline_layout(device, "rotary probe", &layout),
            layout,
            module,
            ctx,
        }
    }

    /// The twin's sample at each point.
    pub fn evaluate(
        &self,
        model: &RotaryModel,
        points: &[Vec3],
        variant: Variant,
    ) -> Result<Vec<RotaryProbeSample>, GpuError> {
        let inputs: Vec<[f32; 4]> = points.iter().map(|p| p.extend(0.0).to_array()).collect();
        self.run(model, Entry::Evaluate(variant), &inputs, points.len())
    }

    /// The twin's FK of each joint triple (degrees).
    pub fn forward(
        &self,
        model: &RotaryModel,
        joints_deg: &[Vec3],
    ) -> Result<Vec<RotaryProbeForward>, GpuError> {
        let inputs: Vec<[f32; 4]> = joints_deg
            .iter()
            .map(|q| q.extend(0.0).to_array())
            .collect();
        self.run(model, Entry::Forward, &inputs, joints_deg.len())
    }

    /// Per box (lo, hi), bit `leg` set where `box_fails_leg` holds.
    pub fn box_tests(
        &self,
        model: &RotaryModel,
        boxes: &[(Vec3, Vec3)],
    ) -> Result<Vec<u32>, GpuError> {
        let inputs: Vec<[f32; 4]> = boxes
            .iter()
            .flat_map(|(lo, hi)| [lo.extend(0.0).to_array(), hi.extend(0.0).to_array()])
            .collect();
        self.run(model, Entry::Boxes, &inputs, boxes.len())
    }

    fn run<T: Pod>(
        &self,
        model: &RotaryModel,
        entry: Entry,
        inputs: &[[f32; 4]],
        count: usize,
    ) -> Result<Vec<T>, GpuError> {
        let (device, queue) = (&self.ctx.device, &self.ctx.queue);
        let groups = count.div_ceil(WORKGROUP);
        assert!(groups as u32 <= self.ctx.limits.max_compute_workgroups_per_dimension);
        let (name, constants) = match entry {
            Entry::Evaluate(variant) => (
                "evaluate_points",
                vec![
                    ("PAIRED", variant.paired as u32 as f64),
                    ("FULL", variant.full as u32 as f64),
                ],
            ),
            Entry::Forward => ("forward_triples", Vec::new()),
            Entry::Boxes => ("box_tests", Vec::new()),
        };
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(name),
            layout: Some(&self.pipeline_layout),
            module: &self.module,
            entry_point: Some(name),
            compilation_options: wgpu::PipelineCompilationOptions {
                constants: &constants,
                ..Default::default()
            },
            cache: None,
        });
        let out_bytes = (count * size_of::<T>()) as u64;
        let sized = |size| buffer(device, name, size, STORAGE);
        let robot = uniform_for::<RotaryRobotParams>(device, "rotary robot");
        let params = buffer(
            device,
            "probe params",
            size_of::<ProbeParams>() as u64,
            UNIFORM,
        );
        let input = sized(size_of_val(inputs) as u64);
        let outputs: [wgpu::Buffer; 3] = std::array::from_fn(|binding| {
            let used = matches!(
                (binding, entry),
                (0, Entry::Evaluate(_)) | (1, Entry::Forward) | (2, Entry::Boxes)
            );
            sized(if used { out_bytes } else { 64 })
        });
        let output = &outputs[match entry {
            Entry::Evaluate(_) => 0,
            Entry::Forward => 1,
            Entry::Boxes => 2,
        }];
        let robot_params = RotaryRobotParams::new(model);
        queue.write_buffer(&robot, 0, bytemuck::bytes_of(&robot_params));
        let probe_params = ProbeParams {
            count: count as u32,
            _pad: [0; 3],
        };
        queue.write_buffer(&params, 0, bytemuck::bytes_of(&probe_params));
        queue.write_buffer(&input, 0, bytemuck::cast_slice(inputs));
        let bind_group = buffer_bind_group(
            device,
            name,
            &self.layout,
            &[
                &robot,
                &params,
                &input,
                &outputs[0],
                &outputs[1],
                &outputs[2],
            ],
        );
        let mut encoder = device.create_command_encoder(&Default::default());
        compute_pass(
            &mut encoder,
            Some(name),
            &pipeline,
            &bind_group,
            (groups as u32, 1, 1),
        );
        queue.submit([encoder.finish()]);
        let staging = buffer(device, "probe staging", out_bytes, STAGING);
        self.ctx
            .read_buffer(output, &staging, out_bytes, bytemuck::pod_collect_to_vec)
    }
}
