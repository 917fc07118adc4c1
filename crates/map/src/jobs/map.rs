//! `deltaspace map`: a robot's workspace map, its folder and its figures.

use std::path::{Path, PathBuf};

use deltaspace_model::{check_step, snapped_default_box, BoxMm, GridSpec, Model, MAX_LENGTH_MM};

use super::file_safe;
use super::forces::{map_dynamics, MAP_DYNAMICS_NAMES};
use crate::export::ArrayFiles;
use crate::figures::{resolve_pose, xy_layers, FigureSettings, MapToDraw, Metric};
use crate::folder::grid_frame;
use crate::mesh::{write_meshes, MeshRequest};
use crate::workspace::dynamics_kept;
use crate::{
    check_memory, choose, compute_map_into, peak_rss_mib, resolve_model, write_map_folder,
    write_map_summary, Accelerator, Backend, Error, MapError, MapFolder, MapOptions,
    MemoryEstimate, PhaseClock, Progress, Summary, Thresholds,
};

/// What to map, as the command line gives it.
#[derive(Debug, Clone)]
pub struct MapRequest {
    /// A preset name or a robot file.
    pub robot: String,
    /// Grid step, mm.
    pub step: f64,
    /// The grid box; default: the robot's default box snapped to the step.
    pub bounds: Option<BoxMm>,
    pub backend: Backend,
    pub adapter: Option<String>,
    /// Also the tallest centred cylinder of this diameter, mm.
    pub cylinder_diameter: Option<f64>,
    /// Output folder; default deltaspace-out/<robot> (the name sanitised by [`file_safe`]).
    /// Replaced as a whole (see `crate::swap`): absent, empty or a deltaspace folder only.
    pub out: Option<PathBuf>,
    /// Only per-layer reductions: no arrays, no figures.
    pub summary_only: bool,
    pub roundtrip: bool,
    pub thresholds: Thresholds,
    /// Refuse a full map whose arrays need more host memory than this.
    pub max_memory_mib: u64,
    /// The figures' settings, checked before any work whether or not they are drawn.
    pub figures: FigureSettings,
    /// Draw the figures (`--no-render` clears it).
    pub draw: bool,
    /// `--accel`: the dynamics arrays and extremes for accelerations up to this, mm/s².
    pub accel: Option<f64>,
    /// `--payload`, kg, over the robot's `[masses] payload_kg` (only with `accel`).
    pub payload: Option<f64>,
    /// `--area` (and `--area-fit`): the tallest prism of a footprint in the workspace.
    pub area: Option<crate::area::AreaRequest>,
    /// `--mesh`: boundary meshes for CAD and viewers (none when it names no format).
    pub mesh: MeshRequest,
    /// `--firmware`: the values to set in that firmware, from this map.
    pub firmware: Option<crate::firmware::FirmwareRequest>,
}

/// What a map run produced.
pub struct MapOutcome {
    pub summary: Summary,
    pub out: PathBuf,
    /// The figures written.
    pub figures: Vec<PathBuf>,
    /// What a person should know (a CPU fallback, skipped figures).
    pub notes: Vec<String>,
}

/// Checks the thresholds and the diameter of a map request.
pub fn validate_thresholds(thresholds: Thresholds) -> Result<(), MapError> {
    for (name, value) in [
        ("near_type1", thresholds.near_type1),
        ("near_type2", thresholds.near_type2),
    ] {
        if !(value.is_finite() && (0.0..=1.0).contains(&value)) {
            return Err(MapError::bad_parameter(name, value, "[0, 1]"));
        }
    }
    Ok(())
}

/// Runs a map: validates everything before any work, locks the output folder, evaluates on
/// the chosen backend, writes the new folder and its figures beside the old one and swaps
/// them (`crate::swap`): a reader sees the old map or the new one, never a mix.
pub fn run_map(
    request: &MapRequest,
    accelerator: &dyn Accelerator,
    progress: &dyn Progress,
) -> Result<MapOutcome, Error> {
    let mut clock = PhaseClock::start();
    let (geometry, model) = resolve_model(&request.robot)?;
    validate_thresholds(request.thresholds)?;
    if let Some(value) = request.cylinder_diameter {
        if !(value.is_finite() && value > 0.0 && value <= MAX_LENGTH_MM) {
            return Err(MapError::bad_parameter(
                "cylinder_diameter",
                value,
                format!("a diameter in (0, {MAX_LENGTH_MM:e}] mm"),
            )
            .into());
        }
    }
    let bounds = match request.bounds {
        Some(bounds) => bounds,
        None => snapped_default_box(&model, check_step(request.step)?),
    };
    let grid = GridSpec::from_box(bounds, request.step)?;
    crate::area::check_request(request.area.as_ref(), request.summary_only)?;
    let mut firmware = request.firmware.map(|f| f.check(&grid)).transpose()?;
    if let (Some(plan), Model::Rotary(rotary)) = (&mut firmware, &model) {
        match plan.firmware {
            // Klipper's rotary_delta has no print_radius: its move bound's radius is the
            // arms' (max_xy of rotary_delta.py), and the map tells where that disc holds
            // (DESIGN §11.2).
            crate::firmware::Firmware::Klipper => {
                let klipper = deltaspace_model::KlipperRotaryConfig::of_geometry(
                    &rotary.geometry,
                    plan.bed_z,
                    0.0,
                    0.0,
                );
                plan.bound_radius = Some(klipper.bound().max_xy);
            }
            // RRF's M669 K10 takes a print radius (B) and M208's Z limits, as a linear delta's
            // M665 B; the geometry goes into the M669 line, the bearings at the bed's height.
            crate::firmware::Firmware::Reprap => {
                plan.reprap_rotary = Some(crate::firmware::ReprapRotaryConfig::of_geometry(
                    &rotary.geometry,
                    plan.bed_z,
                )?);
            }
            crate::firmware::Firmware::Marlin => {
                return Err(Error::input(
                    "firmware",
                    "--firmware marlin writes a linear delta printer's settings; for a \
                     rotary-delta robot only --firmware klipper (rotary_delta) or --firmware \
                     reprap (M669 K10) is written",
                ));
            }
        }
    }
    let dynamics = map_dynamics(
        &geometry,
        request.accel,
        request.payload,
        MAP_DYNAMICS_NAMES,
    )?;
    if !request.mesh.formats.is_empty() {
        if request.summary_only {
            return Err(Error::input(
                "--mesh",
                "a summary-only map has no per-sample reach margin to contour: drop --summary-only",
            ));
        }
        crate::mesh::files::validate(&request.mesh, dynamics.is_some())?;
    } else if request.mesh.region.is_some() || request.mesh.z_up {
        return Err(Error::input(
            "--mesh",
            "--mesh-where and --z-up shape the meshes: name a format with --mesh stl|glb|vtp",
        ));
    }
    let full = !request.summary_only;
    let memory_limit_bytes = request.max_memory_mib.saturating_mul(1 << 20);
    // The arrays alone over the limit: refused before any device opens (the whole run is
    // held to it below, once they have).
    check_memory(&grid, full, dynamics.is_some(), memory_limit_bytes)?;
    let out = request
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("deltaspace-out").join(file_safe(geometry.name())));
    // A preset's advertised working diameter, for the preset's very geometry only.
    let diameter = request.cylinder_diameter.or(geometry
        .preset_facts()
        .and_then(|facts| facts.advertised_working_diameter_mm));
    // Figure options fail before any work, drawn or not: a bad pose, a z off the grid, or a
    // metric the map will not have.
    let settings = &request.figures;
    resolve_pose(&model, settings.pose, "pose")?;
    if let Some(z) = settings.z {
        let (top, bottom) = (grid.layer_z(0), grid.layer_z(grid.nz() - 1));
        if !(top - 0.5 * grid.step..=bottom + 0.5 * grid.step).contains(&z) {
            return Err(Error::input(
                "z",
                format!("{z} mm is outside the grid: accepted {top} … {bottom} mm"),
            ));
        }
    }
    if let Metric::Dynamics(index) = settings.metric {
        let why = match &dynamics {
            None => Some("the dynamics arrays need map --accel"),
            Some(d) if !dynamics_kept(d, index) => {
                Some("it is of an effort limit: the robot's [actuators] force_max_n")
            }
            Some(_) => None,
        };
        if let Some(why) = why {
            return Err(Error::input(
                "metric",
                format!(
                    "{}: accepted a metric this map will have ({why})",
                    settings.metric.name()
                ),
            ));
        }
    }
    // From here until the swap no other run writes `out`; a failure removes what it made.
    let folder = MapFolder::open(&out)?;
    clock.mark("set-up");
    let mut notes = Vec::new();
    // A --box whose far bounds are off the step's grid: say where its last samples lie.
    if let Some(bounds) = request.bounds {
        let last = grid.bounds();
        let moved: Vec<String> = (0..3)
            .filter(|&axis| (bounds[2 * axis + 1] - last[2 * axis + 1]).abs() > 1e-9 * grid.step)
            .map(|axis| {
                let name = ["x1", "y1", "z1"][axis];
                format!("{name} {} → {}", bounds[2 * axis + 1], last[2 * axis + 1])
            })
            .collect();
        if !moved.is_empty() {
            notes.push(format!(
                "--box: the last samples lie on the {} mm grid from x0, y0, z0: {}",
                grid.step,
                moved.join(", ")
            ));
        }
    }
    let chosen = choose(request.backend, request.adapter.as_deref(), accelerator)?;
    if let Some(err) = &chosen.fallback {
        notes.push(format!("{err}"));
        notes.push("using the CPU backend (f64 reference)".into());
    }
    let options = MapOptions {
        thresholds: request.thresholds,
        full,
        memory_limit_bytes,
        roundtrip: request.roundtrip,
        dynamics,
    };
    // The figures' renderer opens before the estimate, so that its device counts in it.
    let drawing = match (request.draw, full) {
        (true, true) => Some((
            settings,
            match &chosen.device {
                Some(device) => device.renderer(),
                None => choose(Backend::Gpu, request.adapter.as_deref(), accelerator)
                    .and_then(|gpu| gpu.gpu()?.renderer()),
            },
        )),
        (true, false) => {
            notes.push(
                "figures skipped: a summary-only map has no per-sample arrays to draw".into(),
            );
            None
        }
        (false, _) => None,
    };
    let mut evaluator = chosen.evaluator()?;
    let figure_bytes = match &drawing {
        Some((settings, Ok(renderer))) => renderer.host_memory(&grid, settings),
        _ => 0,
    };
    let estimate = MemoryEstimate::new(&grid, &options, evaluator.as_ref(), figure_bytes);
    estimate.check(memory_limit_bytes)?;
    // The new folder, beside the old one: a full map's exports fill there slab by slab.
    let staging = folder.stage()?;
    let new = staging.path().to_path_buf();
    let mut exports = match full {
        true => Some(ArrayFiles::create(
            &new,
            &grid_frame(&grid),
            &options.exported_arrays(),
        )?),
        false => None,
    };
    clock.mark("adapter");
    let map = compute_map_into(
        evaluator.as_mut(),
        &model,
        &grid,
        &options,
        progress,
        exports.as_mut(),
    )?;
    // The evaluator's slabs go before the figures' volume comes.
    drop(evaluator);
    // The streamed exports' writes are their own phase, inside the evaluation's wall time.
    clock.mark_with_parts(
        "evaluation",
        &[
            ("readback", map.readback_seconds),
            ("exports: slabs", map.export_seconds),
        ],
    );
    let mut summary = map.summary(&model, request.thresholds, diameter);
    if let Some(area) = &request.area {
        summary.area = Some(crate::area::fit_area(&grid, map.arrays.as_ref(), area)?);
    }
    if let Some(plan) = &firmware {
        summary.firmware = Some(crate::firmware::firmware_settings(
            plan,
            &map.layers,
            &grid,
        )?);
    }
    clock.mark("summary");
    write_map_folder(&new, &map, &summary, &geometry, exports, progress)?;
    clock.mark("exports: rest");
    if let Some(arrays) = map
        .arrays
        .as_ref()
        .filter(|_| !request.mesh.formats.is_empty())
    {
        summary.meshes = write_meshes(&new, &grid, arrays, &summary, &request.mesh)?;
        for mesh in summary.meshes.iter().filter(|mesh| mesh.triangles == 0) {
            notes.push(format!(
                "the {} mesh is empty ({}): no file written",
                mesh.name,
                match &mesh.condition {
                    Some(condition) => format!("no reachable sample meets {condition}"),
                    None => "no sample is reachable".into(),
                }
            ));
        }
        clock.mark("meshes");
    }
    let mut figures = Vec::new();
    if let (Some((settings, renderer)), Some(arrays)) = (drawing, &map.arrays) {
        xy_layers(&grid, &summary, settings.z)?;
        match renderer {
            Ok(renderer) => {
                let map = MapToDraw {
                    grid: &grid,
                    arrays,
                    summary: &summary,
                    model: &model,
                };
                let drawn = renderer.map_figures(&new, map, settings, progress)?;
                clock.mark_parts(&drawn.phases, "figures: rest");
                figures = drawn.paths;
            }
            // An adapter the user named is a requirement, for the figures too.
            Err(err) if err.is_unmet_request() => return Err(err.into()),
            Err(err) => {
                notes.push(format!(
                    "figures skipped (they are drawn on the GPU): {err}"
                ));
                clock.mark("figures");
            }
        }
    }
    // The run's whole time and memory, arrays and figures included, and the estimate.
    summary.run.total_seconds = clock.total_seconds();
    summary.run.phases = clock.phases().to_vec();
    summary.run.peak_rss_mib = peak_rss_mib();
    let mesh_estimates = summary
        .meshes
        .iter()
        .filter_map(|mesh| mesh.estimated_peak_mib);
    summary.run.estimated_peak_mib = Some(mesh_estimates.fold(estimate.peak_mib(), f64::max));
    write_map_summary(&new, &summary)?;
    folder.replace(staging)?;
    // The figures' paths in the folder as it is now.
    let figures = figures
        .iter()
        .map(|path| renamed(path, &new, &out))
        .collect();
    Ok(MapOutcome {
        summary,
        out,
        figures,
        notes,
    })
}

/// `path`, written under `from`, as it is named under `to`.
fn renamed(path: &Path, from: &Path, to: &Path) -> PathBuf {
    match path.strip_prefix(from) {
        Ok(rest) => to.join(rest),
        Err(_) => path.to_path_buf(),
    }
}
