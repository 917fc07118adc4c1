//! The FK route's contract, shared by the GPU kernel and the f64 reference: the joint grid,
//! the status codes, the per-triple record and the class counts.

use bytemuck::{Pod, Zeroable};
use deltaspace_model::{GridSpec, Model};

use crate::GpuError;

/// WGSL `FkRecord`: one triple's pose and status (the `FK_*` codes of kinematics.wgsl).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
pub struct FkRecord {
    pub p: [f32; 3],
    pub status: u32,
}

/// Status codes of FK (`forward()` in the WGSL kinematics part), also indices into the
/// kernel's class counts.
pub const FK_OK: u32 = 0;
pub const FK_NO_INTERSECTION: u32 = 1;
pub const FK_DEGENERATE: u32 = 2;
pub const FK_OTHER_BRANCH: u32 = 3;
pub const FK_BALL_JOINT: u32 = 4;
/// Indices of the kernel's class counts after the status codes: near type 2 and outside the
/// voxel box (both among `FK_OK`), and the number of counters.
pub const COUNT_NEAR_TYPE2: usize = 5;
pub const COUNT_OUTSIDE_BOX: usize = 6;
pub const FK_COUNTS: usize = 8;

/// The class counts of a joint map (the `counts` buffer of forward.wgsl).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct FkCounts {
    pub ok: u64,
    pub no_intersection: u64,
    pub degenerate: u64,
    pub other_branch: u64,
    pub ball_joint: u64,
    /// Among `ok`: |det[ρ̂₁ ρ̂₂ ρ̂₃]| below the threshold.
    pub near_type2: u64,
    /// Among `ok`: poses outside the voxel box.
    pub outside_box: u64,
}

impl FkCounts {
    pub fn add(&mut self, raw: &[u32; FK_COUNTS]) {
        let count = |index: usize| raw[index] as u64;
        self.ok += count(FK_OK as usize);
        self.no_intersection += count(FK_NO_INTERSECTION as usize);
        self.degenerate += count(FK_DEGENERATE as usize);
        self.other_branch += count(FK_OTHER_BRANCH as usize);
        self.ball_joint += count(FK_BALL_JOINT as usize);
        self.near_type2 += count(COUNT_NEAR_TYPE2);
        self.outside_box += count(COUNT_OUTSIDE_BOX);
    }
}

/// An N³ grid of joint triples over the stroke: q = q_min + q_step·(i, j, k).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointGrid {
    pub q_min: f64,
    pub q_step: f64,
    pub n: u32,
}

impl JointGrid {
    pub fn triples(&self) -> u64 {
        (self.n as u64).pow(3)
    }

    pub fn joints(&self, i: u32, j: u32, k: u32) -> [f64; 3] {
        [i, j, k].map(|index| self.q_min + self.q_step * index as f64)
    }
}

/// What [`ForwardEvaluator::run`] returns; hit arrays are x fastest over the voxel grid.
pub struct ForwardRun {
    pub counts: FkCounts,
    pub hits: Vec<u32>,
    pub interior_hits: Vec<u32>,
}

/// FK over a joint grid, scattered into a voxel grid (the GPU kernel implements it).
pub trait ForwardEvaluator {
    /// The adapter that evaluates.
    fn adapter(&self) -> String;
    /// Runs FK over every triple of `joints`: the class counts, the hit count of every voxel
    /// (x fastest), the same counting only triples at least `q_band` mm inside the stroke box,
    /// and, if asked, each triple's pose and status (i fastest, then j, then k).
    fn run(
        &mut self,
        model: &Model,
        joints: &JointGrid,
        voxels: &GridSpec,
        thresholds: (f64, f64),
        points: Option<&mut Vec<FkRecord>>,
    ) -> Result<ForwardRun, GpuError>;
}
