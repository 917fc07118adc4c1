//! Structs shared with WGSL. Keep in sync with `shaders/kinematics.wgsl` (Robot) and
//! `shaders/workspace.wgsl` (Grid, SampleRecord, LayerAccum): same field order, 4-byte
//! scalars only, vec3 padded to vec4. The layout tests check sizes and offsets against naga's
//! own layout of the shaders.

use bytemuck::{Pod, Zeroable};

use deltaspace_map::LayerStats;
use deltaspace_model::GridSpec;
use deltaspace_model::Model;

/// WGSL `Robot`.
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
    pub fn new(model: &Model) -> Self {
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

/// WGSL `Grid`: one slab of the map.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GridParams {
    pub origin: [f32; 4],
    pub step: f32,
    pub nx: u32,
    pub ny: u32,
    pub z_begin: u32,
    pub near_type1: f32,
    pub near_type2: f32,
    pub _pad: [u32; 2],
}

/// A grid's first sample as the kernels' `origin: vec4<f32>` (w unused: no vec3 in buffers).
pub fn origin_vec4(grid: &GridSpec) -> [f32; 4] {
    let [x, y, z] = grid.origin;
    [x as f32, y as f32, z as f32, 0.0]
}

impl GridParams {
    pub fn new(grid: &GridSpec, z_begin: u32, near: (f64, f64)) -> Self {
        GridParams {
            origin: origin_vec4(grid),
            step: grid.step as f32,
            nx: grid.nx(),
            ny: grid.ny(),
            z_begin,
            near_type1: near.0 as f32,
            near_type2: near.1 as f32,
            _pad: [0; 2],
        }
    }
}

/// WGSL `LayerAccum`: the per-layer reductions of one dispatch.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
pub struct LayerAccum {
    pub reachable: u32,
    pub min_unreachable_r2_inv: u32,
    pub lci_lo: u32,
    pub lci_hi: u32,
    pub near_type1: u32,
    pub near_type2: u32,
    pub ball_joint_limited: u32,
    pub assembly_mode: u32,
    /// Samples of the layer that ran any kinematics: the summary kernel's tiles that no leg
    /// can reach are skipped. Left 0 by the map kernel, which evaluates every sample.
    pub evaluated: u32,
}

/// Fixed-point scale of the kernel's lci sums (LCI_SCALE in workspace.wgsl).
pub const LCI_SCALE: f64 = 1048576.0;

impl LayerAccum {
    /// The layer's reductions decoded: the 64-bit fixed-point lci sum, and the smallest
    /// unreachable radius from the max of inverted r² bits (0 = none).
    pub fn stats(&self) -> LayerStats {
        let lci_fixed = ((self.lci_hi as u64) << 32) | self.lci_lo as u64;
        LayerStats {
            reachable: self.reachable as u64,
            min_unreachable_radius: (self.min_unreachable_r2_inv != 0)
                .then(|| (f32::from_bits(!self.min_unreachable_r2_inv) as f64).sqrt()),
            lci_sum: lci_fixed as f64 / LCI_SCALE,
            near_type1: self.near_type1 as u64,
            near_type2: self.near_type2 as u64,
            ball_joint_limited: self.ball_joint_limited as u64,
            assembly_mode: self.assembly_mode as u64,
        }
    }
}
