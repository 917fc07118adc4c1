//! `deltaspace map`: a robot's workspace map, its folder and its figures.

use std::path::PathBuf;

use deltaspace_model::{check_step, snapped_default_box, BoxMm, GridSpec};

use crate::figures::{resolve_pose, xy_layers, FigureSettings, MapToDraw};
use crate::{
    check_memory, choose, compute_map, remove_stale_partials, resolve_model, write_map_folder,
    Accelerator, Backend, Error, MapError, MapOptions, Progress, Summary, Thresholds,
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
    /// Output folder; default deltaspace-out/<robot>.
    pub out: Option<PathBuf>,
    /// Only per-layer reductions: no arrays, no figures.
    pub summary_only: bool,
    pub roundtrip: bool,
    pub thresholds: Thresholds,
    /// Refuse a full map whose arrays need more host memory than this.
    pub max_memory_mib: u64,
    /// The figures to draw; `None`: none.
    pub figures: Option<FigureSettings>,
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

/// Runs a map: validates everything before any work, evaluates on the chosen backend,
/// writes the folder and draws the figures.
pub fn run_map(
    request: &MapRequest,
    accelerator: &dyn Accelerator,
    progress: &dyn Progress,
) -> Result<MapOutcome, Error> {
    let (geometry, model) = resolve_model(&request.robot)?;
    validate_thresholds(request.thresholds)?;
    if let Some(value) = request.cylinder_diameter {
        if !(value.is_finite() && value > 0.0) {
            return Err(MapError::bad_parameter(
                "cylinder_diameter",
                value,
                "a finite diameter > 0 mm",
            )
            .into());
        }
    }
    let bounds = match request.bounds {
        Some(bounds) => bounds,
        None => snapped_default_box(&model, check_step(request.step)?),
    };
    let grid = GridSpec::from_box(bounds, request.step)?;
    let full = !request.summary_only;
    let memory_limit_bytes = request.max_memory_mib.saturating_mul(1 << 20);
    check_memory(&grid, full, memory_limit_bytes)?;
    let out = request
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("deltaspace-out").join(&geometry.name));
    let diameter = request
        .cylinder_diameter
        .or((geometry.name == "igus-delta-360").then_some(360.0));
    // Figure options fail before any work: a bad pose, or a z off the grid.
    if let Some(settings) = &request.figures {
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
    }
    std::fs::create_dir_all(&out).map_err(|err| Error::io(out.display(), err))?;
    remove_stale_partials(&out);
    let mut notes = Vec::new();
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
    };
    let mut evaluator = chosen.evaluator()?;
    let map = compute_map(evaluator.as_mut(), &model, &grid, &options, progress)?;
    let summary = map.summary(&model, request.thresholds, diameter);
    write_map_folder(&out, &map, &summary, &geometry)?;
    let mut figures = Vec::new();
    if let Some(settings) = &request.figures {
        xy_layers(&grid, &summary, settings.z)?;
        match &map.arrays {
            None => notes.push(
                "figures skipped: a summary-only map has no per-sample arrays to draw".into(),
            ),
            Some(arrays) => {
                let renderer = match &chosen.device {
                    Some(device) => device.renderer(),
                    None => choose(Backend::Gpu, request.adapter.as_deref(), accelerator)
                        .and_then(|gpu| gpu.gpu()?.renderer()),
                };
                match renderer {
                    Ok(renderer) => {
                        let map = MapToDraw {
                            grid: &grid,
                            arrays,
                            summary: &summary,
                            model: &model,
                        };
                        figures = renderer.map_figures(&out, map, settings)?;
                    }
                    Err(err) => notes.push(format!(
                        "figures skipped (they are drawn on the GPU): {err}"
                    )),
                }
            }
        }
    }
    Ok(MapOutcome {
        summary,
        out,
        figures,
        notes,
    })
}
