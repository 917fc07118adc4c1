//! `deltaspace demo --out outputs`: regenerates the committed gallery from nothing — the
//! igus-delta-360 map at `step` with its dynamics at 2 g, its slices and 3D view for seven
//! metrics (three of the kinematics, four of the dynamics), the robot alone
//! at home, and the map's summary.json; the seed's trajectory (velocities.png, forces.png,
//! path.png, report.json), four closed-loop simulations of it (simulate/: tracking.png,
//! efforts.png, report.json), the igus design sweep (heatmap, results.csv, best.toml) and
//! the picture of the workspace mesh (mesh/mesh.png); and the rotary presets
//! (outputs/rotary/, `demo_rotary`). No .npy, .vti, mesh or per-sample CSV: the gallery
//! stays small.

use std::path::PathBuf;
use std::time::Instant;

use deltaspace_model::{check_step, snapped_default_box, Geometry, GridSpec, Model};

use super::gallery_files::{
    copy_kept, draw_map, gallery_sweep, gallery_traj, require_example, GALLERY_VIEW,
};
use super::{renderer, run_simulate, SimulateRequest};
use crate::contract::dynamics_index;
use crate::figures::{resolve_pose, MapToDraw, Metric, PoseRequest};
use crate::mesh::{write_meshes, MeshFormat, MeshRequest};
use crate::simulation::ControlOverrides;
use crate::trajectory::Overrides;
use crate::{
    choose, compute_map, peak_rss_mib, write_map_summary, Accelerator, Backend, Error, MapOptions,
    NoProgress, Thresholds,
};

/// The metrics of the gallery: dexterity, speed amplification, why space is unreachable,
/// and the dynamics at 2 g ([`GALLERY_ACCEL_MM_S2`]): the holding force, the worst force and
/// the worst leg tension and compression.
pub const GALLERY_METRICS: [Metric; 7] = [
    Metric::named("lci"),
    Metric::named("sigma_max"),
    Metric::Reasons,
    Metric::Dynamics(dynamics_index("effort_hold")),
    Metric::Dynamics(dynamics_index("effort_worst")),
    Metric::Dynamics(dynamics_index("leg_tension_worst")),
    Metric::Dynamics(dynamics_index("leg_compression_worst")),
];

/// The acceleration bound of the gallery's dynamics: 2 g, a pick-and-place rate.
pub const GALLERY_ACCEL_MM_S2: f64 = 19620.0;

/// Where the gallery goes and what it is made from.
#[derive(Debug, Clone)]
pub struct DemoRequest {
    /// The gallery folder (created; files already there are replaced, others kept).
    pub out: PathBuf,
    /// Grid step of the map, mm.
    pub step: f64,
    pub adapter: Option<String>,
    /// The source checkout: its examples/ hold the trajectory and the sweep, and the
    /// gallery's reports name paths relative to it.
    pub checkout: PathBuf,
}

/// Writes the gallery, telling `log` each file and timing as it goes.
pub fn run_demo(
    request: &DemoRequest,
    accelerator: &dyn Accelerator,
    log: &mut dyn FnMut(String),
) -> Result<(), Error> {
    let start = Instant::now();
    let step = check_step(request.step)?;
    let adapter = request.adapter.as_deref();
    let renderer = renderer(adapter, accelerator, "demo")?;
    let geometry = Geometry::igus_delta_360();
    let model = Model::new(&geometry)?;
    let grid = GridSpec::from_box(snapped_default_box(&model, step), step)?;
    let thresholds = Thresholds::default();
    let options = MapOptions {
        thresholds,
        full: true,
        memory_limit_bytes: 4096 << 20,
        roundtrip: false,
        dynamics: super::forces::map_dynamics(
            &geometry,
            Some(GALLERY_ACCEL_MM_S2),
            None,
            super::forces::MAP_DYNAMICS_NAMES,
        )?,
    };
    let mut evaluator = choose(Backend::Auto, adapter, accelerator)?.evaluator()?;
    let map = compute_map(evaluator.as_mut(), &model, &grid, &options, &NoProgress)?;
    let diameter = geometry
        .preset_facts()
        .and_then(|facts| facts.advertised_working_diameter_mm);
    drop(evaluator);
    let mut summary = map.summary(&model, thresholds, diameter);
    let arrays = map
        .arrays
        .as_ref()
        .ok_or_else(|| Error::input("demo", "the map kept no per-sample arrays"))?;
    let map_to_draw = MapToDraw {
        grid: &grid,
        arrays,
        summary: &summary,
        model: &model,
    };
    crate::output::create_folder(&request.out)
        .map_err(|err| Error::io(request.out.display(), err))?;
    log(format!(
        "map: {} samples on {} in {:.2} s",
        summary.samples, summary.adapter, summary.seconds
    ));
    let view = GALLERY_VIEW;
    for metric in GALLERY_METRICS {
        let figures_start = Instant::now();
        let out = request.out.join(metric.name());
        draw_map(renderer.as_ref(), &out, map_to_draw, metric, log)?;
        log(format!(
            "  {} figures in {:.1} s",
            metric.name(),
            figures_start.elapsed().as_secs_f64()
        ));
    }
    // The summary after its figures, as `map` writes it: the run's time and peak hold them.
    summary.run.total_seconds = start.elapsed().as_secs_f64();
    summary.run.peak_rss_mib = peak_rss_mib();
    write_map_summary(&request.out, &summary)?;
    log(format!(
        "wrote {}",
        request.out.join("summary.json").display()
    ));
    // The workspace mesh's picture (mesh/mesh.png), not the mesh itself: the gallery stays
    // small.
    let mesh_dir = tempfile::tempdir().map_err(|err| Error::io("temporary folder", err))?;
    let mesh_request = MeshRequest {
        formats: vec![MeshFormat::Stl],
        colour: Metric::named("lci"),
        picture: true,
        memory_limit_bytes: options.memory_limit_bytes,
        ..MeshRequest::default()
    };
    write_meshes(mesh_dir.path(), &grid, arrays, &summary, &mesh_request)?;
    copy_kept(
        mesh_dir.path(),
        &request.out.join("mesh"),
        &[],
        &request.checkout,
        log,
    )?;
    let pose_path = request.out.join("pose_home.png");
    let pose = resolve_pose(&model, PoseRequest::Home, "demo")?;
    renderer.pose_figure(&pose_path, &model, &pose, &view)?;
    log(format!("wrote {}", pose_path.display()));
    let example = |name: &str| request.checkout.join("examples").join(name);
    let scratch = || tempfile::tempdir().map_err(|err| Error::io("temporary folder", err));
    gallery_traj(
        "igus-delta-360",
        "seed-pick.toml",
        &request.out.join("traj"),
        &request.checkout,
        log,
    )?;
    // The README's "Simulation": the seed's example, the same move at 2 g, at 2 g under an
    // assumed 6 N effort limit (the preset cites none), and at 2 g with 0.5 kg the
    // controller does not know about.
    let simulations: [(&str, &str, ControlOverrides); 4] = [
        ("seed", "seed-pick.toml", ControlOverrides::default()),
        ("2g", "seed-pick-2g.toml", ControlOverrides::default()),
        (
            "2g-limit-6n",
            "seed-pick-2g.toml",
            ControlOverrides {
                effort_max_n: Some(6.0),
                ..ControlOverrides::default()
            },
        ),
        (
            "2g-unknown-payload",
            "seed-pick-2g.toml",
            ControlOverrides {
                payload_error_kg: Some(0.5),
                ..ControlOverrides::default()
            },
        ),
    ];
    for (name, file, control) in simulations {
        let sim_dir = scratch()?;
        let waypoints = example(file);
        require_example(&waypoints)?;
        run_simulate(
            &SimulateRequest {
                robot: "igus-delta-360".into(),
                waypoints,
                out: Some(sim_dir.path().to_path_buf()),
                overrides: Overrides::default(),
                payload_kg: None,
                control,
            },
            &NoProgress,
        )?;
        copy_kept(
            sim_dir.path(),
            &request.out.join("simulate").join(name),
            &["tracking.png", "efforts.png", "report.json"],
            &request.checkout,
            log,
        )?;
    }
    gallery_sweep(
        "sweep-igus.toml",
        &request.out.join("sweep"),
        &request.checkout,
        adapter,
        accelerator,
        log,
    )?;
    super::demo_rotary::rotary_gallery(
        &request.out,
        &request.checkout,
        adapter,
        renderer.as_ref(),
        accelerator,
        log,
    )?;
    log(format!(
        "demo done in {:.1} s",
        start.elapsed().as_secs_f64()
    ));
    Ok(())
}
