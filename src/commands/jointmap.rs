//! `deltaspace jointmap`: FK over an N³ joint grid, scattered into the IK map's voxels.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use super::map::snapped_default_box;
use crate::cli::{AdapterArg, RobotArg};
use crate::errors::{CommandError, MapError};
use crate::export::{write_npy, write_vti, ArrayData, GridFrame, NamedArray};
use crate::geometry::Geometry;
use crate::gpu::forward::{ForwardEvaluator, JointGrid};
use crate::gpu::{GpuContext, GpuEvaluator};
use crate::grid::GridSpec;
use crate::jointmap::{
    cross_check, joint_grid, joint_grid_with_step, plot, Crossing, JointMapSummary,
};
use crate::kinematics::Model;
use crate::output::write_atomic;
use crate::workspace::{check_memory, compute_map, MapOptions, Thresholds};

#[derive(Debug, clap::Args)]
pub struct JointMapArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Joint values per rail (N ≥ 2): N³ triples over [stroke_min, stroke_max]³.
    #[arg(long, default_value_t = 128, conflicts_with = "joint_step")]
    pub steps: u32,
    /// Spacing of the joint values in mm, instead of --steps.
    #[arg(long)]
    pub joint_step: Option<f64>,
    /// Voxel size in mm (the IK map's step over its default box).
    #[arg(long, default_value_t = 2.0)]
    pub step: f64,
    #[command(flatten)]
    pub adapter: AdapterArg,
    /// Poses with |det[ρ̂₁ ρ̂₂ ρ̂₃]| below this count as near a type-2 singularity.
    #[arg(long, default_value_t = 0.1)]
    pub near_type2: f64,
    /// Output folder; default deltaspace-out/<robot>/jointmap.
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[arg(long)]
    pub json: bool,
    /// Refuse a voxel grid whose arrays need more host memory than this (MiB).
    #[arg(long, default_value_t = 4096)]
    pub max_memory_mib: u64,
}

/// Both routes on one grid: the IK map's reachable voxels and the FK hits.
pub struct Routes {
    pub grid: GridSpec,
    pub joints: JointGrid,
    pub summary: JointMapSummary,
    pub hits: Vec<u32>,
    pub crossing: Crossing,
}

/// Runs the IK map (GPU, full) and the joint map on `grid`, and crosses them.
pub fn run_routes(
    ctx: GpuContext,
    model: &Model,
    joints: JointGrid,
    grid: GridSpec,
    near_type2: f64,
    memory_limit_bytes: u64,
) -> Result<Routes, MapError> {
    let options = MapOptions {
        thresholds: Thresholds::default(),
        full: true,
        memory_limit_bytes,
        progress: false,
    };
    let mut ik = GpuEvaluator::new(ctx.clone())?;
    let ik_map = compute_map(&mut ik, model, &grid, &options)?;
    let arrays = ik_map.arrays.as_ref().expect("a full map");
    let reachable = arrays.reachable();
    // One voxel of Cartesian motion moves a carriage by at most σmax·step.
    let sigma_max = arrays.sigma_max.iter().fold(0.0f32, |a, &b| a.max(b)) as f64;
    let q_band = sigma_max * grid.step;
    drop(ik_map);
    let forward = ForwardEvaluator::new(ctx)?;
    let start = Instant::now();
    let run = forward.run(model, &joints, &grid, (near_type2, q_band), None)?;
    let seconds = start.elapsed().as_secs_f64();
    let crossing = cross_check(&grid, &run.hits, &run.interior_hits, &reachable);
    let (counts, hits) = (run.counts, run.hits);
    let mut summary = JointMapSummary::new(
        &model.geometry.name,
        &forward.adapter(),
        &joints,
        &counts,
        &grid,
        &crossing,
        seconds,
    );
    summary.joint_band_mm = q_band;
    Ok(Routes {
        grid,
        joints,
        summary,
        hits,
        crossing,
    })
}

pub fn run(args: JointMapArgs) -> Result<ExitCode, CommandError> {
    let geometry = Geometry::resolve(&args.robot.robot)?;
    let model = Model::new(&geometry)?;
    let joints = match args.joint_step {
        Some(step) => joint_grid_with_step(&model, step)?,
        None => joint_grid(&model, args.steps)?,
    };
    if !(args.step.is_finite() && args.step > 0.0) {
        return Err(MapError::BadStep { step: args.step }.into());
    }
    let grid = GridSpec::from_box(snapped_default_box(&model, args.step), args.step)?;
    let memory_limit_bytes = args.max_memory_mib.saturating_mul(1 << 20);
    check_memory(&grid, true, memory_limit_bytes)?;
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("deltaspace-out")
            .join(&geometry.name)
            .join("jointmap")
    });
    std::fs::create_dir_all(&out).map_err(|err| CommandError::io(out.display(), err))?;
    crate::output::remove_stale_partials(&out);
    let ctx = GpuContext::new(args.adapter.adapter.as_deref()).map_err(MapError::from)?;
    let routes = run_routes(
        ctx,
        &model,
        joints,
        grid,
        args.near_type2,
        memory_limit_bytes,
    )?;
    write_outputs(&out, &routes)?;
    let s = &routes.summary;
    if args.json {
        println!("{}", serde_json::to_string_pretty(s).expect("plain JSON"));
    } else {
        println!(
            "{} on {}: {}³ = {} joint triples (joint step {:.4} mm) into {}×{}×{} voxels of {} mm",
            s.robot,
            s.adapter,
            s.steps,
            s.triples,
            s.joint_step_mm,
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
            "voxels hit {} of {} IK-reachable: coverage {:.5}; fk_outside_ik {} hits in {} voxels (beyond one boundary cell)",
            s.voxels_hit, s.ik_reachable_voxels, s.coverage, s.fk_outside_ik, s.fk_outside_ik_voxels
        );
        println!(
            "{:.3} s, {:.2} M triples/s; wrote {}",
            s.seconds,
            s.triples_per_s / 1e6,
            out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn write_outputs(out: &Path, routes: &Routes) -> Result<(), CommandError> {
    let json = serde_json::to_string_pretty(&routes.summary).expect("plain JSON");
    write_atomic(&out.join("jointmap.json"), |w| writeln!(w, "{json}"))?;
    let grid = &routes.grid;
    let dims = grid.dims.map(|n| n as usize);
    let data = ArrayData::U32(&routes.hits);
    write_npy(&out.join("hits.npy"), dims, &data)?;
    let frame = GridFrame {
        dims,
        origin: grid.origin,
        spacing: [grid.step; 3],
    };
    write_vti(
        &out.join("hits.vti"),
        &frame,
        &[NamedArray { name: "hits", data }],
    )?;
    let title = format!(
        "{}: FK hits per {} mm voxel, y = 0 section ({}³ joint triples)",
        routes.summary.robot, grid.step, routes.joints.n
    );
    plot::write_density_png(
        &out.join("jointmap_density.png"),
        grid,
        &routes.hits,
        &title,
        (1200, 900),
    )
}
