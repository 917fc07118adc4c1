//! Joint-space maps: the FK route to the workspace. FK over an N³ grid of joint triples in
//! the stroke box, each pose scattered into the voxels of the IK map's grid; the two routes
//! must describe the same workspace (coverage → 1, nothing outside the IK map).

mod contract;
pub mod plot;

use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use deltaspace_model::{
    ball_joint_angle_deg, fk, rod_vector, FkError, GridSpec, Model, Point, RotaryFkError,
};

use crate::contract::metric_index;
use crate::{compute_map, Evaluator, MapError, MapOptions, NoProgress, Thresholds};
pub use contract::{
    FkCounts, FkRecord, ForwardEvaluator, ForwardRun, JointGrid, COUNT_NEAR_TYPE2,
    COUNT_OUTSIDE_BOX, FK_BALL_JOINT, FK_COUNTS, FK_DEGENERATE, FK_NO_INTERSECTION, FK_OK,
    FK_OTHER_BRANCH,
};

/// Most triples a joint map accepts (N = 2048); beyond, refuse up front.
pub const MAX_TRIPLES: u64 = 1 << 33;

/// An N³ joint grid over the joint range³ (the stroke, or the arm angles); N ≥ 2.
pub fn joint_grid(model: &Model, n: u32) -> Result<JointGrid, MapError> {
    let (stroke_min, stroke_max) = model.joint_range();
    // 2048³ = MAX_TRIPLES.
    if !(2..=2048).contains(&n) {
        return Err(MapError::bad_parameter(
            "steps",
            n,
            "2 ≤ N ≤ 2048 joint values per rail",
        ));
    }
    Ok(JointGrid {
        q_min: stroke_min,
        q_step: (stroke_max - stroke_min) / (n - 1) as f64,
        n,
    })
}

/// The joint grid with about `step` (mm, or degrees on a rotary delta) between joint values.
pub fn joint_grid_with_step(model: &Model, step: f64) -> Result<JointGrid, MapError> {
    let (stroke_min, stroke_max) = model.joint_range();
    let unit = model.architecture().joint_unit();
    if !(step.is_finite() && step > 0.0) {
        return Err(MapError::bad_parameter(
            "joint_step",
            step,
            format!("a finite step > 0 {unit}"),
        ));
    }
    let cells = ((stroke_max - stroke_min) / step).floor();
    if cells < 1.0 {
        return Err(MapError::bad_parameter(
            "joint_step",
            format!(
                "{step} (fewer than 2 joint values in the joint range [{stroke_min}, {stroke_max}] {unit})"
            ),
            format!("a step ≤ {} {unit}", stroke_max - stroke_min),
        ));
    }
    if cells + 1.0 > 2048.0 {
        let range = stroke_max - stroke_min;
        return Err(MapError::bad_parameter(
            "joint_step",
            step,
            format!(
                "a step ≥ {:.4e} {unit}: at most 2048 joint values over the joint range \
                 [{stroke_min}, {stroke_max}] {unit} ({range} {unit}), 2048³ triples",
                range / 2047.0 * (1.0 + 1e-9)
            ),
        ));
    }
    joint_grid(model, cells as u32 + 1)
}

/// The f64 reference of one triple: status (the `FK_*` codes) and pose.
pub fn reference_forward(model: &Model, q: [f64; 3]) -> (u32, Point) {
    match fk(model, q) {
        Ok(p) => {
            // The rotary delta's FK checks its two cones itself (FkError below).
            let over_cone = model.linear().is_some_and(|linear| {
                linear.geometry.ball_joint_cone_deg.is_some_and(|limit| {
                    (0..3).any(|leg| {
                        let rod = rod_vector(linear, leg, p, q[leg]);
                        ball_joint_angle_deg(linear, leg, rod) > limit
                    })
                })
            });
            (if over_cone { FK_BALL_JOINT } else { FK_OK }, p)
        }
        Err(
            FkError::NoIntersection { .. } | FkError::Rotary(RotaryFkError::NoIntersection { .. }),
        ) => (FK_NO_INTERSECTION, Point::ZERO),
        Err(FkError::OtherBranch { .. } | FkError::Rotary(RotaryFkError::OtherBranch { .. })) => {
            (FK_OTHER_BRANCH, Point::ZERO)
        }
        Err(FkError::Rotary(RotaryFkError::BallJointCone { .. })) => (FK_BALL_JOINT, Point::ZERO),
        Err(_) => (FK_DEGENERATE, Point::ZERO),
    }
}

/// The two routes compared voxel by voxel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Crossing {
    /// Voxels with at least one FK hit.
    pub voxels_hit: u64,
    /// Voxels the IK map calls reachable.
    pub ik_reachable: u64,
    /// IK-reachable voxels with at least one FK hit (`voxels_hit` counts the others too).
    pub ik_reachable_hit: u64,
    /// IK-reachable voxels with a hit ÷ IK-reachable voxels.
    pub coverage: f64,
    /// Hits in voxels the IK map calls unreachable and that have no reachable voxel among
    /// their 26 neighbours (beyond one boundary cell), from triples outside the joint band.
    pub fk_outside_ik: u64,
    /// The voxels holding those hits.
    pub fk_outside_ik_voxels: u64,
    /// Hits in unreachable voxels next to the boundary, or from boundary-band triples
    /// (allowed: rounding to the nearest voxel, wedges thinner than a voxel).
    pub hits_in_boundary_band: u64,
}

/// Compares per-voxel FK hits with the IK map's reachable flags (all x fastest on `grid`).
/// `interior_hits` counts only triples deeper than the joint boundary band inside the stroke
/// box: at the workspace's edges, where two stroke limits meet in a wedge thinner than a
/// voxel, a pose on the boundary can lie more than a cell from every reachable grid sample.
pub fn cross_check(
    grid: &GridSpec,
    hits: &[u32],
    interior_hits: &[u32],
    reachable: &[u8],
) -> Crossing {
    let [nx, ny, nz] = grid.dims.map(|n| n as i64);
    let at = |i: i64, j: i64, k: i64| (i + nx * (j + ny * k)) as usize;
    let near_reachable = |i: i64, j: i64, k: i64| {
        (-1..=1).any(|dk| {
            (-1..=1).any(|dj| {
                (-1..=1).any(|di| {
                    let (a, b, c) = (i + di, j + dj, k + dk);
                    (0..nx).contains(&a)
                        && (0..ny).contains(&b)
                        && (0..nz).contains(&c)
                        && reachable[at(a, b, c)] != 0
                })
            })
        })
    };
    let partial = (0..nz)
        .into_par_iter()
        .map(|k| {
            let mut c = [0u64; 6];
            for j in 0..ny {
                for i in 0..nx {
                    let index = at(i, j, k);
                    let hit = hits[index];
                    let ok = reachable[index] != 0;
                    c[0] += (hit > 0) as u64;
                    c[1] += ok as u64;
                    c[2] += (ok && hit > 0) as u64;
                    if hit > 0 && !ok {
                        let interior = interior_hits[index] as u64;
                        if near_reachable(i, j, k) || interior == 0 {
                            c[5] += hit as u64;
                        } else {
                            c[3] += interior;
                            c[5] += hit as u64 - interior;
                            c[4] += 1;
                        }
                    }
                }
            }
            c
        })
        .reduce(|| [0; 6], |a, b| std::array::from_fn(|n| a[n] + b[n]));
    Crossing {
        voxels_hit: partial[0],
        ik_reachable: partial[1],
        ik_reachable_hit: partial[2],
        coverage: if partial[1] > 0 {
            partial[2] as f64 / partial[1] as f64
        } else {
            0.0
        },
        fk_outside_ik: partial[3],
        fk_outside_ik_voxels: partial[4],
        hits_in_boundary_band: partial[5],
    }
}

/// GPU FK against the f64 reference, triple by triple.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct FkComparison {
    pub triples: u64,
    pub class_mismatches: u64,
    /// Mismatches where the f64 pose is within f32 reach of a class boundary.
    pub mismatches_at_boundary: u64,
    /// Max |Δp| over triples that are ok on both sides with t2 ≥ `min_t2`, mm.
    pub max_dp_mm: f64,
    /// Max |Δp| over ok triples nearer type 2 (reported, not held), mm.
    pub max_dp_near_type2_mm: f64,
    pub compared: u64,
}

/// Normalised margin below which an FK class decision is within f32 error.
pub const FK_MARGIN: f64 = 1e-4;

fn at_fk_boundary(model: &Model, q: [f64; 3]) -> bool {
    let rod = model.rod_length();
    let Ok(p) = deltaspace_model::sphere_intersection(model, q) else {
        // No intersection: near the boundary if a tiny rod lengthening would make one.
        let longer = model.with_rods_scaled(1.0 + FK_MARGIN);
        return deltaspace_model::sphere_intersection(&longer, q).is_ok();
    };
    let centres: [Point; 3] = std::array::from_fn(|leg| model.sphere_centre(leg, q[leg]));
    let units = centres.map(|c| (p - c) / rod);
    let branch = (0..3).any(|leg| {
        let tangent = model.joint_tangent(leg, q[leg]).normalize();
        units[leg].dot(tangent).abs() < FK_MARGIN
    });
    let height = units[0].dot(units[1].cross(units[2])).abs() < FK_MARGIN;
    let cone = model.ball_joint_cone_deg().is_some_and(|limit| {
        let cos_limit = limit.to_radians().cos();
        (0..3).any(|leg| {
            model
                .ball_joint_references(leg, q[leg])
                .iter()
                .any(|reference| (units[leg].dot(*reference) - cos_limit).abs() < FK_MARGIN)
        })
    });
    branch || height || cone
}

/// Compares GPU records (i fastest, then j, then k) with the reference.
pub fn compare_forward(
    model: &Model,
    joints: &JointGrid,
    records: &[FkRecord],
    min_t2: f64,
) -> FkComparison {
    let n = joints.n as usize;
    records
        .par_iter()
        .enumerate()
        .map(|(index, record)| {
            let (i, j, k) = (index % n, (index / n) % n, index / (n * n));
            let q = joints.joints(i as u32, j as u32, k as u32);
            let (status, p) = reference_forward(model, q);
            let mut c = FkComparison {
                triples: 1,
                ..FkComparison::default()
            };
            if status != record.status {
                c.class_mismatches = 1;
                c.mismatches_at_boundary = at_fk_boundary(model, q) as u64;
            } else if status == FK_OK {
                let dp = (p - Point::from_array(record.p.map(f64::from))).length();
                let rod = model.rod_length();
                let units: [Point; 3] =
                    std::array::from_fn(|leg| (p - model.sphere_centre(leg, q[leg])) / rod);
                if units[0].dot(units[1].cross(units[2])).abs() >= min_t2 {
                    c.max_dp_mm = dp;
                    c.compared = 1;
                } else {
                    c.max_dp_near_type2_mm = dp;
                }
            }
            c
        })
        .reduce(FkComparison::default, |a, b| FkComparison {
            triples: a.triples + b.triples,
            class_mismatches: a.class_mismatches + b.class_mismatches,
            mismatches_at_boundary: a.mismatches_at_boundary + b.mismatches_at_boundary,
            max_dp_mm: a.max_dp_mm.max(b.max_dp_mm),
            max_dp_near_type2_mm: a.max_dp_near_type2_mm.max(b.max_dp_near_type2_mm),
            compared: a.compared + b.compared,
        })
}

/// What `jointmap.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointMapSummary {
    pub robot: String,
    pub adapter: String,
    pub steps: u32,
    pub joint_step_mm: f64,
    pub triples: u64,
    pub ok: u64,
    pub no_intersection: u64,
    pub near_type2: u64,
    pub degenerate: u64,
    pub other_branch: u64,
    pub ball_joint: u64,
    pub outside_box: u64,
    pub voxel_step_mm: f64,
    pub dims: [u32; 3],
    pub voxels_hit: u64,
    pub ik_reachable_voxels: u64,
    /// The IK-reachable voxels among `voxels_hit`.
    pub ik_reachable_voxels_hit: u64,
    pub coverage: f64,
    pub fk_outside_ik: u64,
    pub fk_outside_ik_voxels: u64,
    pub hits_in_boundary_band: u64,
    /// Joint travel of the boundary band (σmax × voxel step), in `joint_unit` (the `_mm`
    /// names are the linear delta's; on a rotary delta they hold degrees).
    pub joint_band_mm: f64,
    /// The unit of `joint_step_mm` and `joint_band_mm`: "mm", or "deg" on a rotary delta.
    pub joint_unit: &'static str,
    pub seconds: f64,
    pub triples_per_s: f64,
}

impl JointMapSummary {
    pub fn new(
        robot: &str,
        adapter: &str,
        joints: &JointGrid,
        counts: &FkCounts,
        grid: &GridSpec,
        crossing: &Crossing,
        seconds: f64,
    ) -> Self {
        JointMapSummary {
            robot: robot.to_string(),
            adapter: adapter.to_string(),
            steps: joints.n,
            joint_step_mm: joints.q_step,
            triples: joints.triples(),
            ok: counts.ok,
            no_intersection: counts.no_intersection,
            near_type2: counts.near_type2,
            degenerate: counts.degenerate,
            other_branch: counts.other_branch,
            ball_joint: counts.ball_joint,
            outside_box: counts.outside_box,
            voxel_step_mm: grid.step,
            dims: grid.dims,
            voxels_hit: crossing.voxels_hit,
            ik_reachable_voxels: crossing.ik_reachable,
            ik_reachable_voxels_hit: crossing.ik_reachable_hit,
            coverage: crossing.coverage,
            fk_outside_ik: crossing.fk_outside_ik,
            fk_outside_ik_voxels: crossing.fk_outside_ik_voxels,
            hits_in_boundary_band: crossing.hits_in_boundary_band,
            joint_band_mm: 0.0,
            joint_unit: "mm",
            seconds,
            triples_per_s: if seconds > 0.0 {
                joints.triples() as f64 / seconds
            } else {
                0.0
            },
        }
    }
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
    ik: &mut dyn Evaluator,
    forward: &mut dyn ForwardEvaluator,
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
        roundtrip: false,
        dynamics: None,
    };
    let ik_map = compute_map(ik, model, &grid, &options, &NoProgress)?;
    let arrays = ik_map.arrays.as_ref().expect("a full map");
    let reachable = arrays.reachable();
    // One voxel of Cartesian motion moves a carriage by at most σmax·step.
    let sigma_max = arrays
        .metric(metric_index("sigma_max"))
        .iter()
        .fold(0.0f32, |a, &b| a.max(b)) as f64;
    let q_band = sigma_max * grid.step;
    drop(ik_map);
    let start = Instant::now();
    let run = forward.run(model, &joints, &grid, (near_type2, q_band), None)?;
    let seconds = start.elapsed().as_secs_f64();
    let crossing = cross_check(&grid, &run.hits, &run.interior_hits, &reachable);
    let (counts, hits) = (run.counts, run.hits);
    let mut summary = JointMapSummary::new(
        model.name(),
        &forward.adapter(),
        &joints,
        &counts,
        &grid,
        &crossing,
        seconds,
    );
    summary.joint_band_mm = q_band;
    summary.joint_unit = model.architecture().joint_unit();
    Ok(Routes {
        grid,
        joints,
        summary,
        hits,
        crossing,
    })
}
