//! The Pod mirrors of the structs the kernels read and write: the robot (the architecture's
//! WGSL part), the map grid (shaders/map_grid.wgsl) and the per-layer accumulators (written
//! from the contract). Same field order, 4-byte scalars only, vec3 padded to vec4; the layout
//! tests (shaders/tests.rs) check sizes and offsets against naga's layout of the shaders.

use bytemuck::{Pod, Zeroable};

use deltaspace_map::contract::{MapDynamics, ACCUM_WORDS};
use deltaspace_map::LayerStats;
use deltaspace_model::{
    Bodies, GridSpec, LinearModel, Masses, Model, RobotMasses, RodModel, GRAVITY_MM_S2,
};

use crate::rotary_params::{RotaryDynamicsParams, RotaryRobotParams};

/// WGSL `Robot` (shaders/kinematics_linear.wgsl).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct RobotParams {
    pub radial: [[f32; 4]; 3],
    pub rail: [[f32; 4]; 3],
    pub home_dir: [[f32; 4]; 3],
    pub pivot_offset: f32,
    pub rod_length: f32,
    pub stroke_min: f32,
    pub stroke_max: f32,
    /// Negative when the robot has no ball-joint cone.
    pub cone_limit_deg: f32,
    /// cos(cone_limit_deg), or −2 (never reached) when there is no cone.
    pub cone_cos: f32,
    pub _pad: [f32; 2],
}

fn vec4(v: glam::DVec3) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, 0.0]
}

impl RobotParams {
    pub fn new(model: &LinearModel) -> Self {
        let geometry = &model.geometry;
        RobotParams {
            radial: model.radial.map(vec4),
            rail: model.rail.map(vec4),
            home_dir: model.home_rod_dir.map(vec4),
            pivot_offset: model.pivot_offset as f32,
            rod_length: geometry.rod_length as f32,
            stroke_min: geometry.stroke_min as f32,
            stroke_max: geometry.stroke_max as f32,
            cone_limit_deg: geometry.ball_joint_cone_deg.map_or(-1.0, |deg| deg as f32),
            cone_cos: geometry
                .ball_joint_cone_deg
                .map_or(-2.0, |deg| deg.to_radians().cos() as f32),
            _pad: [0.0; 2],
        }
    }
}

/// The robot's parameters as its architecture's WGSL part reads them (`Robot`): one
/// [`ROBOT_BYTES`]-byte block per robot.
pub fn robot_block(model: &Model) -> [u8; ROBOT_BYTES] {
    match model {
        Model::Linear(model) => bytemuck::cast(RobotParams::new(model)),
        Model::Rotary(model) => bytemuck::cast(RotaryRobotParams::new(model)),
    }
}

/// A map's dynamics as its architecture's `dynamics` part reads them (`DynamicsParams`):
/// one [`DYNAMICS_PARAMS_BYTES`]-byte block.
pub fn dynamics_block(dynamics: &MapDynamics) -> [u8; DYNAMICS_PARAMS_BYTES] {
    match &dynamics.masses {
        RobotMasses::Linear(masses) => bytemuck::cast(DynamicsParams::new(
            masses,
            RodModel::Exact,
            dynamics.accel_mm_s2,
            dynamics.effort_max,
        )),
        RobotMasses::Rotary(masses) => bytemuck::cast(RotaryDynamicsParams::new(
            masses,
            dynamics.accel_mm_s2,
            dynamics.effort_max,
        )),
    }
}

/// Bytes of a map's dynamics parameters, the same for every architecture.
pub const DYNAMICS_PARAMS_BYTES: usize = size_of::<DynamicsParams>();

// One block size per kind for every architecture: a sweep's array of robot blocks holds
// either, and a map's dynamics uniform is one size.
const _: () = assert!(size_of::<RotaryRobotParams>() == ROBOT_BYTES);
const _: () = assert!(size_of::<RotaryDynamicsParams>() == DYNAMICS_PARAMS_BYTES);

/// Bytes of one robot's parameter block, the same for every architecture (a sweep's robots
/// are an array of them).
pub const ROBOT_BYTES: usize = size_of::<RobotParams>();

/// WGSL `DynamicsParams` (shaders/dynamics_linear.wgsl): the masses as the model's
/// [`Bodies`] assigns them, the worst cases' acceleration bound and the effort limit.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct DynamicsParams {
    pub platform: f32,
    pub pair: f32,
    pub actuated: f32,
    pub gravity: f32,
    pub accel: f32,
    /// Negative without a limit.
    pub effort_max: f32,
    pub _pad: [f32; 2],
}

impl DynamicsParams {
    /// `masses` under `rods`, for accelerations up to `accel` mm/s², with an optional effort
    /// limit (N).
    pub fn new(masses: &Masses, rods: RodModel, accel: f64, effort_max: Option<f64>) -> Self {
        let bodies = Bodies::new(masses, rods, GRAVITY_MM_S2);
        DynamicsParams {
            platform: bodies.platform as f32,
            pair: bodies.pair as f32,
            actuated: (masses.slider_kg + bodies.actuated_extra) as f32,
            gravity: bodies.gravity as f32,
            accel: accel as f32,
            effort_max: effort_max.map_or(-1.0, |limit| limit as f32),
            _pad: [0.0; 2],
        }
    }
}

/// WGSL `MapGrid` (shaders/map_grid.wgsl): the grid of both map kernels' dispatches.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct MapGridParams {
    pub origin: [f32; 4],
    pub step: f32,
    pub nx: u32,
    pub ny: u32,
    pub nz: u32,
    pub z_begin: u32,
    pub group_begin: u32,
    pub design_begin: u32,
    pub tiles_x: u32,
    pub near_type1: f32,
    pub near_type2: f32,
    pub layer_base: u32,
    pub layer_count: u32,
    /// Summary kernel: `dispatch::row_stride` of the dispatch's rows of layers and of designs.
    pub layer_stride: u32,
    pub design_stride: u32,
    /// WGSL rounds the struct up to its vec4's alignment.
    pub _pad: [u32; 2],
}

/// A grid's first sample as the kernels' `origin: vec4<f32>` (w unused: no vec3 in buffers).
pub fn origin_vec4(grid: &GridSpec) -> [f32; 4] {
    let [x, y, z] = grid.origin;
    [x as f32, y as f32, z as f32, 0.0]
}

impl MapGridParams {
    /// `grid` from layer `z_begin` on, with the near-singular thresholds; the summary
    /// kernel's fields (group, design, tiles, readback layers) 0 and its rows in order until
    /// it sets them.
    pub fn new(grid: &GridSpec, z_begin: u32, near: (f64, f64)) -> Self {
        MapGridParams {
            origin: origin_vec4(grid),
            step: grid.step as f32,
            nx: grid.nx(),
            ny: grid.ny(),
            nz: grid.nz(),
            z_begin,
            group_begin: 0,
            design_begin: 0,
            tiles_x: 0,
            near_type1: near.0 as f32,
            near_type2: near.1 as f32,
            layer_base: 0,
            layer_count: 0,
            layer_stride: 1,
            design_stride: 1,
            _pad: [0; 2],
        }
    }
}

/// WGSL `LayerAccum` (written from the contract's `LAYER_REDUCTIONS`): the per-layer
/// reductions of one dispatch, then the summary kernel's evaluated count.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
pub struct LayerAccum {
    pub words: [u32; ACCUM_WORDS],
}

impl LayerAccum {
    /// The layer's reductions decoded as the contract declares them.
    pub fn stats(&self) -> LayerStats {
        LayerStats::from_gpu_words(&self.words)
    }

    /// Samples of the layer that ran any kinematics: the summary kernel's tiles that no leg
    /// can reach are skipped. Left 0 by the records kernel, which evaluates every sample.
    pub fn evaluated(&self) -> u32 {
        self.words[ACCUM_WORDS - 1]
    }
}
