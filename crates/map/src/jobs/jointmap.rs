//! `deltaspace jointmap`: FK over an N³ joint grid, scattered into the IK map's voxels, and
//! its folder (jointmap.json, hits.npy, hits.vti, jointmap_density.png).

use std::path::{Path, PathBuf};

use deltaspace_model::{check_step, snapped_default_box, GridSpec};

use super::file_safe;
use crate::export::{write_npy, write_vti, ArrayData, GridFrame, NamedArray};
use crate::jointmap::{
    joint_grid, joint_grid_with_step, plot, run_routes, JointMapSummary, Routes,
};
use crate::output::parent_of;
use crate::{
    check_memory, choose, resolve_model, write_atomic, Accelerator, Backend, Error, InsideFolder,
    LockMode, MapError,
};

/// The joint grid: N values per rail, or a spacing in mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointSpacing {
    Steps(u32),
    Step(f64),
}

/// What to map in joint space.
#[derive(Debug, Clone)]
pub struct JointMapRequest {
    pub robot: String,
    pub joints: JointSpacing,
    /// Voxel size, mm (the IK map's step over its default box).
    pub step: f64,
    pub adapter: Option<String>,
    pub near_type2: f64,
    /// Output folder; default deltaspace-out/<robot>/jointmap.
    pub out: Option<PathBuf>,
    pub max_memory_mib: u64,
}

pub struct JointMapOutcome {
    pub summary: JointMapSummary,
    pub out: PathBuf,
}

pub fn run_jointmap(
    request: &JointMapRequest,
    accelerator: &dyn Accelerator,
) -> Result<JointMapOutcome, Error> {
    let near_type2 = request.near_type2;
    if !(near_type2.is_finite() && (0.0..=1.0).contains(&near_type2)) {
        return Err(MapError::bad_parameter("near_type2", near_type2, "[0, 1]").into());
    }
    let (geometry, model) = resolve_model(&request.robot)?;
    let joints = match request.joints {
        JointSpacing::Step(step) => joint_grid_with_step(&model, step)?,
        JointSpacing::Steps(n) => joint_grid(&model, n)?,
    };
    let grid = GridSpec::from_box(
        snapped_default_box(&model, check_step(request.step)?),
        request.step,
    )?;
    let memory_limit_bytes = request.max_memory_mib.saturating_mul(1 << 20);
    check_memory(&grid, true, false, memory_limit_bytes)?;
    let out = request.out.clone().unwrap_or_else(|| {
        PathBuf::from("deltaspace-out")
            .join(file_safe(geometry.name()))
            .join("jointmap")
    });
    // The folder `out` sits in is the robot's: a map run may be replacing it.
    let folder = InsideFolder::open(&out, parent_of(&out), LockMode::Shared)?;
    let chosen = choose(Backend::Gpu, request.adapter.as_deref(), accelerator)?;
    let device = chosen.gpu()?;
    let mut evaluator = device.evaluator()?;
    let mut forward = device.forward()?;
    let routes = run_routes(
        evaluator.as_mut(),
        forward.as_mut(),
        &model,
        joints,
        grid,
        request.near_type2,
        memory_limit_bytes,
    )?;
    write_outputs(&out, &routes)?;
    folder.finish()?;
    Ok(JointMapOutcome {
        summary: routes.summary,
        out,
    })
}

fn write_outputs(out: &Path, routes: &Routes) -> Result<(), Error> {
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
