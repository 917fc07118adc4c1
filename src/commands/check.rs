use std::process::ExitCode;

use serde_json::json;

use super::map::snapped_default_box;
use crate::cli::CheckArgs;
use crate::errors::{CommandError, MapError};
use crate::geometry::Geometry;
use crate::gpu::{GpuContext, GpuEvaluator};
use crate::grid::GridSpec;
use crate::kinematics::Model;
use crate::workspace::compare::{compare_slab, CheckReport, Tolerances};
use crate::workspace::{Evaluator, Slab, Thresholds};

/// A step giving about `samples` samples over `bounds`.
pub fn step_for_samples(bounds: &[f64; 6], samples: u64) -> f64 {
    let volume = (bounds[1] - bounds[0]) * (bounds[3] - bounds[2]) * (bounds[5] - bounds[4]);
    (volume / samples.max(1) as f64).cbrt()
}

/// Runs the GPU over `grid` slab by slab and compares every sample with the f64 reference.
pub fn check_grid(
    gpu: &mut GpuEvaluator,
    gpu_model: &Model,
    reference: &Model,
    grid: &GridSpec,
    tol: &Tolerances,
) -> Result<CheckReport, MapError> {
    let slab_layers = gpu.max_slab_layers(grid, true);
    let mut report = CheckReport::default();
    let mut records = Vec::new();
    let mut z_begin = 0;
    while z_begin < grid.nz() {
        let layers = slab_layers.min(grid.nz() - z_begin);
        let slab = Slab {
            model: gpu_model,
            grid,
            z_begin,
            layers,
            thresholds: Thresholds::default(),
            roundtrip: false,
        };
        gpu.evaluate_slab(&slab, Some(&mut records))?;
        report = report.merge(compare_slab(reference, grid, z_begin, &records, tol));
        z_begin += layers;
    }
    Ok(report)
}

pub fn run(args: CheckArgs) -> Result<ExitCode, CommandError> {
    let geometry = Geometry::resolve(&args.robot.robot)?;
    let model = Model::new(&geometry)?;
    let tol = Tolerances {
        band_mm: args.band_mm,
        q_mm: args.tol_q,
        lci: args.tol_lci,
        sigma_rel: args.tol_sigma,
        near_type1: args.near_type1,
    };
    let coarse = crate::grid::default_box(&model);
    let step = args
        .step
        .unwrap_or_else(|| step_for_samples(&coarse, args.samples));
    if !(step.is_finite() && step > 0.0) {
        return Err(MapError::BadStep { step }.into());
    }
    let grid = GridSpec::from_box(snapped_default_box(&model, step), step)?;
    let ctx = GpuContext::new(args.adapter.adapter.as_deref()).map_err(MapError::from)?;
    let mut gpu = GpuEvaluator::new(ctx).map_err(MapError::from)?;
    let adapter = gpu.adapter();
    let report = check_grid(&mut gpu, &model, &model, &grid, &tol)?;
    let mut pass = report.passes(&tol);
    let fk = if args.fk {
        let routes = super::jointmap::run_routes(
            gpu.context().clone(),
            &model,
            crate::jointmap::joint_grid(&model, args.fk_steps)?,
            grid,
            0.1,
            u64::MAX,
        )?;
        let forward = crate::gpu::forward::ForwardEvaluator::new(gpu.context().clone())
            .map_err(MapError::from)?;
        let compared_joints = crate::jointmap::joint_grid(&model, args.fk_steps.min(128))?;
        let mut points = Vec::new();
        forward
            .run(
                &model,
                &compared_joints,
                &grid,
                (0.1, 0.0),
                Some(&mut points),
            )
            .map_err(MapError::from)?;
        let comparison = crate::jointmap::compare_forward(&model, &compared_joints, &points, 0.1);
        pass &= routes.summary.fk_outside_ik == 0
            && comparison.class_mismatches == comparison.mismatches_at_boundary
            && comparison.max_dp_mm <= args.tol_fk;
        Some((routes.summary, comparison))
    } else {
        None
    };
    if args.json {
        let value = json!({
            "robot": geometry.name, "adapter": adapter, "step_mm": step, "dims": grid.dims,
            "tolerances": tol, "report": report, "pass": pass,
            "fk": fk.as_ref().map(|(summary, comparison)| json!({"jointmap": summary, "gpu_vs_cpu": comparison})),
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&value).expect("plain JSON")
        );
    } else {
        println!(
            "{} on {adapter}: {} samples (step {step:.4} mm), GPU f32 vs CPU f64",
            geometry.name, report.samples
        );
        println!(
            "reachable: cpu {}, gpu {}",
            report.reachable_cpu, report.reachable_gpu
        );
        println!(
            "class mismatches: {} ({} inside the {} mm boundary band, {} outside)",
            report.class_mismatches,
            report.mismatches_in_band,
            tol.band_mm,
            report.mismatches_outside_band
        );
        println!(
            "over {} samples with t1 >= {}: max |Δq| = {:.3e} mm (tol {:.0e}), max |Δlci| = {:.3e} (tol {:.0e}), max |Δσ|/σmax = {:.3e} (tol {:.0e}), max |Δt1| = {:.2e}, |Δt2| = {:.2e}, |Δball| = {:.2e}°",
            report.metrics_compared, tol.near_type1, report.max_dq_mm, tol.q_mm, report.max_dlci, tol.lci,
            report.max_dsigma_rel, tol.sigma_rel, report.max_dt1, report.max_dt2, report.max_dball_joint_deg
        );
        println!(
            "{} samples nearer type 1 (t1 < {}), reported only: max |Δq| = {:.3e} mm",
            report.near_type1_skipped, tol.near_type1, report.max_dq_near_type1_mm
        );
        if let Some((s, c)) = &fk {
            println!(
                "FK route ({}³ triples): coverage {:.5} of {} IK-reachable voxels; fk_outside_ik {} (must be 0)",
                s.steps, s.coverage, s.ik_reachable_voxels, s.fk_outside_ik
            );
            println!(
                "GPU FK vs f64 over {} triples: {} class mismatches ({} at a boundary), max |Δp| = {:.3e} mm where t2 >= 0.1 (tol {:.0e}), {:.3e} mm nearer type 2",
                c.triples, c.class_mismatches, c.mismatches_at_boundary, c.max_dp_mm, args.tol_fk, c.max_dp_near_type2_mm
            );
        }
        println!(
            "{}",
            if pass {
                "PASS"
            } else {
                "FAIL: out of tolerance"
            }
        );
    }
    Ok(if pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
