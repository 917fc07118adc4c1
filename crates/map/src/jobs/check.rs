//! `deltaspace check`: the GPU (f32) against the f64 reference on the same grid, and with
//! `fk` the FK route too.

use deltaspace_model::{check_step, default_box, snap_box, step_for_samples, BoxMm, GridSpec};

use super::forces::{map_dynamics, MAP_DYNAMICS_NAMES};
use crate::contract::MapDynamics;
use crate::jointmap::{compare_forward, joint_grid, run_routes, FkComparison, JointMapSummary};
use crate::{
    check_grid, choose, resolve_model, Accelerator, Backend, CheckReport, Error, MapError,
    Tolerances,
};

/// What to check.
#[derive(Debug, Clone)]
pub struct CheckRequest {
    pub robot: String,
    /// About this many samples over the default box (sets the step).
    pub samples: u64,
    /// The step, mm, instead of `samples`.
    pub step: Option<f64>,
    pub adapter: Option<String>,
    pub tolerances: Tolerances,
    /// The FK route too.
    pub fk: bool,
    /// Joint values per rail of the FK route.
    pub fk_steps: u32,
    /// The largest |Δp| of GPU FK, mm.
    pub tol_fk: f64,
    /// Compare the dynamics arrays too at this acceleration bound (mm/s²); `None`: at
    /// [`CHECK_ACCEL_MM_S2`] where the robot has `[masses]`, else not.
    pub accel: Option<f64>,
    /// Leave the dynamics out.
    pub no_dynamics: bool,
}

/// The acceleration bound `check` compares the dynamics at by default: 2 g.
pub const CHECK_ACCEL_MM_S2: f64 = 19620.0;

/// The FK route's results.
pub struct FkCheck {
    pub jointmap: JointMapSummary,
    pub comparison: FkComparison,
    pub tol_fk: f64,
}

/// What a check found.
pub struct CheckOutcome {
    pub robot: String,
    /// The unit of the joint values and of `tol_q`: "mm", or "deg" on a rotary delta (the
    /// report's `_mm` names are the linear delta's).
    pub joint_unit: &'static str,
    pub adapter: String,
    pub step: f64,
    pub grid: GridSpec,
    pub report: CheckReport,
    /// The dynamics compared, if any.
    pub dynamics: Option<MapDynamics>,
    pub fk: Option<FkCheck>,
    /// Every bound held.
    pub pass: bool,
}

/// The most samples a check compares: both maps are evaluated slab by slab, but one layer's
/// records must fit a GPU storage binding (128 MiB on llvmpipe), and 2e8 samples keep a layer
/// of any preset's default box near a fifth of that (and take a minute on the CPU reference).
pub const MAX_CHECK_SAMPLES: u64 = 200_000_000;

/// The samples of a check's grid at `step` (the default box `unsnapped` snapped to it), as a
/// float: the grid's own count, or the product of the axes' where no grid can be laid out.
pub fn samples_at(unsnapped: BoxMm, step: f64) -> f64 {
    let bounds = snap_box(unsnapped, step);
    match GridSpec::from_box(bounds, step) {
        Ok(grid) => grid.len() as f64,
        Err(_) => (0..3)
            .map(|axis| ((bounds[2 * axis + 1] - bounds[2 * axis]) / step).floor() + 1.0)
            .product(),
    }
}

/// The smallest step, to 1e-4 mm and rounded up, whose grid over `unsnapped` holds at most
/// [`MAX_CHECK_SAMPLES`].
pub fn smallest_step(unsnapped: BoxMm) -> f64 {
    let mut smallest = step_for_samples(&unsnapped, MAX_CHECK_SAMPLES);
    while samples_at(unsnapped, smallest) > MAX_CHECK_SAMPLES as f64 {
        smallest *= 1.0 + 1e-4;
    }
    (smallest * 1e4).ceil() / 1e4
}

pub fn run_check(
    request: &CheckRequest,
    accelerator: &dyn Accelerator,
) -> Result<CheckOutcome, Error> {
    let (geometry, model) = resolve_model(&request.robot)?;
    let tol = &request.tolerances;
    tol.validate()?;
    // Every value is checked, also one that this run does not use (--samples beside --step,
    // the FK bounds without --fk).
    if !(1..=MAX_CHECK_SAMPLES).contains(&request.samples) {
        return Err(MapError::bad_parameter(
            "samples",
            request.samples,
            format!("1 ≤ N ≤ {MAX_CHECK_SAMPLES:.0e} samples"),
        )
        .into());
    }
    if !(2..=2048).contains(&request.fk_steps) {
        return Err(MapError::bad_parameter(
            "fk_steps",
            request.fk_steps,
            "2 ≤ N ≤ 2048 joint values per rail",
        )
        .into());
    }
    let tol_fk = request.tol_fk;
    if !(tol_fk.is_finite() && tol_fk >= 0.0) {
        return Err(MapError::bad_parameter("tol_fk", tol_fk, "a finite bound >= 0 mm").into());
    }
    let unsnapped = default_box(&model);
    let step = check_step(match request.step {
        Some(step) => step,
        None => step_for_samples(&unsnapped, request.samples),
    })?;
    let bounds = snap_box(unsnapped, step);
    // Counted before the grid is laid out, so that a step too fine for a check is refused as
    // such, not as one too fine for a grid.
    let count = samples_at(unsnapped, step);
    if count > MAX_CHECK_SAMPLES as f64 {
        let count = if count.is_finite() {
            format!("{count:.3e}")
        } else {
            "more than 1.8e308".into()
        };
        return Err(MapError::bad_parameter(
            "step",
            step,
            format!(
                "a step ≥ {} mm: {count} samples over the default box, more than the \
                 {MAX_CHECK_SAMPLES:.0e} a check takes",
                smallest_step(unsnapped)
            ),
        )
        .into());
    }
    let grid = GridSpec::from_box(bounds, step)?;
    let dynamics = match (request.no_dynamics, request.accel, geometry.has_masses()) {
        (true, _, _) => None,
        (false, Some(accel), _) => map_dynamics(&geometry, Some(accel), None, MAP_DYNAMICS_NAMES)?,
        (false, None, true) => {
            map_dynamics(&geometry, Some(CHECK_ACCEL_MM_S2), None, MAP_DYNAMICS_NAMES)?
        }
        (false, None, false) => None,
    };
    let chosen = choose(Backend::Gpu, request.adapter.as_deref(), accelerator)?;
    let device = chosen.gpu()?;
    let mut evaluator = device.evaluator()?;
    let adapter = device.label();
    let report = check_grid(evaluator.as_mut(), &model, &model, &grid, dynamics, tol)?;
    let mut pass = report.passes(tol);
    let fk = match request.fk {
        false => None,
        true => {
            let steps = request.fk_steps;
            let mut forward = device.forward()?;
            let routes = run_routes(
                evaluator.as_mut(),
                forward.as_mut(),
                &model,
                joint_grid(&model, steps)?,
                grid,
                0.1,
                u64::MAX,
            )?;
            let compared_joints = joint_grid(&model, steps.min(128))?;
            let mut points = Vec::new();
            forward.run(
                &model,
                &compared_joints,
                &grid,
                (0.1, 0.0),
                Some(&mut points),
            )?;
            let comparison = compare_forward(&model, &compared_joints, &points, 0.1);
            pass &= routes.summary.fk_outside_ik == 0
                && comparison.class_mismatches == comparison.mismatches_at_boundary
                && comparison.max_dp_mm <= tol_fk;
            Some(FkCheck {
                jointmap: routes.summary,
                comparison,
                tol_fk,
            })
        }
    };
    Ok(CheckOutcome {
        robot: geometry.name().to_string(),
        joint_unit: geometry.architecture().joint_unit(),
        adapter,
        step,
        grid,
        report,
        dynamics,
        fk,
        pass,
    })
}

#[cfg(test)]
mod tests {
    use super::{samples_at, smallest_step, MAX_CHECK_SAMPLES};
    use deltaspace_model::{default_box, Geometry, Model, PRESET_NAMES};

    /// The smallest step a refusal names is accepted: its grid holds at most the limit, and
    /// a tenth less holds more.
    #[test]
    fn the_step_a_refusal_names_fits() {
        let limit = MAX_CHECK_SAMPLES as f64;
        for name in PRESET_NAMES {
            let model = Model::new(&Geometry::preset(name).unwrap()).unwrap();
            let unsnapped = default_box(&model);
            let printed = smallest_step(unsnapped);
            assert!(samples_at(unsnapped, printed) <= limit, "{name}");
            assert!(samples_at(unsnapped, 0.9 * printed) > limit, "{name}");
        }
    }
}
