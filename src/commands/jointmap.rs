//! `deltaspace jointmap`.

use std::path::PathBuf;
use std::process::ExitCode;

use deltaspace_map::jobs::{run_jointmap, JointMapRequest, JointSpacing};

use super::print_json;
use crate::args::{AdapterArg, RobotArg};
use crate::errors::CommandError;

#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct JointMapArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Joint values per leg (N ≥ 2): N³ triples over the joint range³ ([stroke_min,
    /// stroke_max] or [joint_min_deg, joint_max_deg]).
    #[arg(long, default_value_t = 128, conflicts_with = "joint_step")]
    pub steps: u32,
    /// Spacing of the joint values in mm (degrees on a rotary delta), instead of --steps.
    #[arg(long)]
    pub joint_step: Option<f64>,
    /// Voxel size in mm (the IK map's step over its default box); default as for `map`.
    #[arg(long)]
    pub step: Option<f64>,
    #[command(flatten)]
    pub adapter: AdapterArg,
    /// Poses with |det[ρ̂₁ ρ̂₂ ρ̂₃]| below this count as near a type-2 singularity.
    #[arg(long, default_value_t = 0.1)]
    pub near_type2: f64,
    /// Output folder; default deltaspace-out/<robot>/jointmap (the name made file-safe).
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[arg(long)]
    pub json: bool,
    /// Refuse a voxel grid whose arrays need more host memory than this (MiB).
    #[arg(long, default_value_t = 4096)]
    pub max_memory_mib: u64,
}

pub fn run(args: JointMapArgs) -> Result<ExitCode, CommandError> {
    let request = JointMapRequest {
        robot: args.robot.robot.clone(),
        joints: match args.joint_step {
            Some(step) => JointSpacing::Step(step),
            None => JointSpacing::Steps(args.steps),
        },
        step: args.robot.step_or_default(args.step)?,
        adapter: args.adapter.adapter.clone(),
        near_type2: args.near_type2,
        out: args.out.clone(),
        max_memory_mib: args.max_memory_mib,
    };
    let outcome = run_jointmap(&request, &deltaspace_gpu::Wgpu)?;
    let s = &outcome.summary;
    if args.json {
        print_json(s);
    } else {
        println!(
            "{} on {}: {}³ = {} joint triples (joint step {:.4} {}) into {}×{}×{} voxels of {} mm",
            s.robot,
            s.adapter,
            s.steps,
            s.triples,
            s.joint_step_mm,
            s.joint_unit,
            s.dims[0],
            s.dims[1],
            s.dims[2],
            s.voxel_step_mm
        );
        println!(
            "ok {} (near type 2: {}), no sphere intersection {}, other IK branch {}, ball-joint cone {}, degenerate {}",
            s.ok, s.near_type2, s.no_intersection, s.other_branch, s.ball_joint, s.degenerate
        );
        println!(
            "voxels hit {}, of them {} of the {} IK-reachable: coverage {:.5}; fk_outside_ik {} hits in {} voxels (beyond one boundary cell)",
            s.voxels_hit,
            s.ik_reachable_voxels_hit,
            s.ik_reachable_voxels,
            s.coverage,
            s.fk_outside_ik,
            s.fk_outside_ik_voxels
        );
        println!(
            "{:.3} s, {:.2} M triples/s; wrote {}",
            s.seconds,
            s.triples_per_s / 1e6,
            outcome.out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
