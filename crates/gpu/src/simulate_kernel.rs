//! The GPU twin of the closed-loop simulation batch (`simulate --batch`, DESIGN §9) for
//! either architecture: `shaders/simulate.wgsl`, one lane per invocation, [`SIMULATE_CHUNK_STEPS`] steps
//! per dispatch, every lane's state kept on the device between dispatches and read back
//! once. Its f64 reference is the map layer's `CpuBatch` (crates/map/src/simulation/run.rs
//! `simulate` per lane). Device memory is the command table (64 bytes per half step) plus
//! each lane's parameters and state (`LaneParams`, `LaneState`: a few hundred bytes).

use std::sync::Mutex;

use deltaspace_map::simulation::batch::{BatchProblem, BatchRunner, LaneResult};
use deltaspace_map::{Error, GpuError, MapError, Progress};
use deltaspace_model::{Architecture, Model};

use crate::context::{
    bind_group_layout, buffer, buffer_bind_group, compute_pass, pipeline_layout, uniform_for,
    GpuContext, Pipelines, STAGING, STORAGE, UNIFORM,
};
use crate::params::{robot_block, ROBOT_BYTES};
use crate::shaders::{ComputeKernel, SIMULATE_CHUNK_STEPS};
use crate::simulate_params::{CommandPoint, LaneParams, LaneState, SimParams};

/// Dispatches recorded per submission; the host waits for the device every
/// [`SUBMITS_PER_WAIT`] submissions, so that the queue stays short.
const DISPATCHES_PER_SUBMIT: u64 = 16;
const SUBMITS_PER_WAIT: u64 = 8;

/// Runs every lane of a [`BatchProblem`] on one GPU context.
pub struct GpuBatch {
    ctx: GpuContext,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    /// By architecture, compiled on first use (`BatchRunner::run` takes `&self`).
    pipelines: Mutex<Pipelines<Architecture>>,
    /// Invocations per workgroup: one SIMD vector on a CPU adapter
    /// ([`crate::AdapterSummary::workgroup_lanes`]), else 64.
    workgroup: u32,
    params: wgpu::Buffer,
    robot: wgpu::Buffer,
}

impl GpuBatch {
    /// The kernel for `architecture`, built on first use.
    fn pipeline<'p>(
        &self,
        pipelines: &'p mut Pipelines<Architecture>,
        architecture: Architecture,
    ) -> &'p wgpu::ComputePipeline {
        pipelines.get(architecture, || {
            let constants = [("WORKGROUP", self.workgroup as f64)];
            self.ctx.compute_pipeline(
                ComputeKernel::Simulate,
                architecture,
                "simulate",
                Some(&self.pipeline_layout),
                &constants,
            )
        })
    }

    /// The batch runner of `ctx`, as [`crate::GpuEvaluator::new`] makes the map evaluator.
    pub fn new(ctx: GpuContext) -> Result<Self, GpuError> {
        let read = wgpu::BufferBindingType::Storage { read_only: true };
        let uniform = wgpu::BufferBindingType::Uniform;
        let rw = wgpu::BufferBindingType::Storage { read_only: false };
        let layout =
            bind_group_layout(&ctx.device, "simulate", &[uniform, uniform, read, read, rw]);
        let workgroup = ctx.adapter.workgroup_lanes().unwrap_or(64);
        let batch = GpuBatch {
            pipeline_layout: pipeline_layout(&ctx.device, "simulate", &layout),
            layout,
            pipelines: Mutex::new(Pipelines::new()),
            workgroup,
            params: uniform_for::<SimParams>(&ctx.device, "simulate params"),
            robot: buffer(&ctx.device, "robot", ROBOT_BYTES as u64, UNIFORM),
            ctx,
        };
        batch.ctx.check()?;
        Ok(batch)
    }

    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// The problem's refusals before anything is uploaded: a table that is not its steps',
    /// and buffers or dispatches beyond the adapter's limits, each named with its cause.
    fn check(&self, problem: &BatchProblem) -> Result<(), MapError> {
        let entries = problem.table.points.len() as u64;
        if problem.steps >= u32::MAX as u64 || entries != 2 * problem.steps + 1 {
            return Err(MapError::bad_parameter(
                "table",
                format!("{entries} command entries for {} steps", problem.steps),
                "2·steps + 1 entries (CommandTable::new for the problem's steps), steps < 2^32 − 1",
            ));
        }
        if problem.table.h != problem.dt {
            return Err(MapError::bad_parameter(
                "table",
                format!(
                    "a table of step {} s for dt = {} s",
                    problem.table.h, problem.dt
                ),
                "the table of the problem's own step (CommandTable::new with dt)",
            ));
        }
        if problem.steps_per_control == 0 {
            return Err(MapError::bad_parameter(
                "steps_per_control",
                0,
                "at least 1",
            ));
        }
        let limits = &self.ctx.limits;
        let binding = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let adapter = self.ctx.adapter.label();
        let lanes = problem.lanes.len() as u64;
        let table_bytes = entries * size_of::<CommandPoint>() as u64;
        if table_bytes > binding {
            return Err(MapError::bad_parameter(
                "steps",
                problem.steps,
                format!(
                    "a command table within one storage binding of {adapter}: its {entries} \
                     entries need {table_bytes} bytes, over the adapter's \
                     max_storage_buffer_binding_size / max_buffer_size of {binding}; use a \
                     larger step or a shorter trajectory"
                ),
            ));
        }
        let state_bytes = lanes * size_of::<LaneState>() as u64;
        let groups = lanes.div_ceil(self.workgroup as u64);
        let max_groups = limits.max_compute_workgroups_per_dimension as u64;
        if state_bytes > binding || groups > max_groups {
            let most =
                (binding / size_of::<LaneState>() as u64).min(max_groups * self.workgroup as u64);
            return Err(MapError::bad_parameter(
                "lanes",
                lanes,
                format!(
                    "at most {most} lanes on {adapter} (its lane states in one storage \
                     binding of {binding} bytes, {} lanes per workgroup, at most {max_groups} \
                     workgroups); split the batch",
                    self.workgroup
                ),
            ));
        }
        Ok(())
    }
}

impl BatchRunner for GpuBatch {
    fn backend_name(&self) -> &'static str {
        "gpu"
    }

    fn adapter(&self) -> String {
        format!("{} (f32)", self.ctx.adapter.label())
    }

    fn prepare(&self, model: &Model) -> Result<(), Error> {
        let mut pipelines = self.pipelines.lock().unwrap_or_else(|err| err.into_inner());
        self.pipeline(&mut pipelines, model.architecture());
        Ok(self.ctx.check()?)
    }

    fn run_reporting(
        &self,
        model: &Model,
        problem: &BatchProblem,
        progress: &dyn Progress,
    ) -> Result<Vec<LaneResult>, Error> {
        self.prepare(model)?;
        self.check(problem)?;
        if problem.lanes.is_empty() {
            return Ok(Vec::new());
        }
        let device = &self.ctx.device;
        let queue = &self.ctx.queue;
        let table: Vec<CommandPoint> = problem.table.points.iter().map(CommandPoint::new).collect();
        let architecture = model.architecture();
        let lanes: Vec<LaneParams> = problem
            .lanes
            .iter()
            .map(|spec| LaneParams::new(spec, architecture))
            .collect();
        let start = LaneState::start(&problem.table.points[0]);
        let states = vec![start; lanes.len()];
        let table_bytes: &[u8] = bytemuck::cast_slice(&table);
        let state_bytes: &[u8] = bytemuck::cast_slice(&states);
        let table_buffer = buffer(device, "command table", table_bytes.len() as u64, STORAGE);
        let lane_buffer = buffer(
            device,
            "lanes",
            (lanes.len() * size_of::<LaneParams>()) as u64,
            STORAGE,
        );
        let state_buffer = buffer(device, "lane states", state_bytes.len() as u64, STORAGE);
        let staging = buffer(
            device,
            "lane states staging",
            state_bytes.len() as u64,
            STAGING,
        );
        queue.write_buffer(
            &self.params,
            0,
            bytemuck::bytes_of(&SimParams::new(problem)),
        );
        queue.write_buffer(&self.robot, 0, &robot_block(model));
        queue.write_buffer(&table_buffer, 0, table_bytes);
        queue.write_buffer(&lane_buffer, 0, bytemuck::cast_slice(&lanes));
        queue.write_buffer(&state_buffer, 0, state_bytes);
        let bind_group = buffer_bind_group(
            device,
            "simulate",
            &self.layout,
            &[
                &self.params,
                &self.robot,
                &table_buffer,
                &lane_buffer,
                &state_buffer,
            ],
        );
        let mut pipelines = self.pipelines.lock().unwrap_or_else(|err| err.into_inner());
        let pipeline = self.pipeline(&mut pipelines, model.architecture());
        self.ctx.check()?;
        // Steps 0 ..= steps, CHUNK_STEPS per dispatch.
        let dispatches = (problem.steps + 1).div_ceil(SIMULATE_CHUNK_STEPS);
        let groups = (lanes.len() as u64).div_ceil(self.workgroup as u64) as u32;
        let mut done = 0;
        let mut submits = 0;
        // Progress in integration steps, as far as the submitted work has been waited for.
        progress.start("simulating", "steps", problem.steps + 1);
        while done < dispatches {
            let count = DISPATCHES_PER_SUBMIT.min(dispatches - done);
            let mut encoder = device.create_command_encoder(&Default::default());
            for _ in 0..count {
                compute_pass(&mut encoder, None, pipeline, &bind_group, (groups, 1, 1));
            }
            queue.submit([encoder.finish()]);
            done += count;
            submits += 1;
            if submits % SUBMITS_PER_WAIT == 0 {
                let waited = self.ctx.wait();
                if waited.is_err() {
                    progress.finish();
                }
                waited?;
                progress.set((done * SIMULATE_CHUNK_STEPS).min(problem.steps + 1));
            }
        }
        progress.finish();
        let finished: Vec<LaneState> = self.ctx.read_buffer(
            &state_buffer,
            &staging,
            state_bytes.len() as u64,
            bytemuck::pod_collect_to_vec,
        )?;
        finished
            .iter()
            .enumerate()
            .map(|(lane, state)| {
                state.result(problem.dt).ok_or_else(|| {
                    Error::from(GpuError::Readback {
                        message: format!(
                            "simulation lane {lane} stopped at step {} of {} with status {}: \
                             the kernel did not run every step",
                            state.step, problem.steps, state.status
                        ),
                    })
                })
            })
            .collect()
    }
}
