use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::cli::MapArgs;
use crate::errors::{CommandError, MapError};
use crate::export::{write_npy, write_vti, ArrayData, GridFrame, NamedArray};
use crate::geometry::Geometry;
use crate::gpu::{GpuContext, GpuEvaluator};
use crate::grid::{default_box, BoxMm, GridSpec};
use crate::kinematics::Model;
use crate::output::write_atomic;
use crate::workspace::{
    compute_map_round_trip, Backend, CpuEvaluator, Evaluator, MapOptions, Summary, Thresholds,
    WorkspaceMap,
};

/// The evaluator `--backend` asks for. `auto` falls back to the CPU and says so on stderr.
pub fn make_evaluator(
    backend: Backend,
    adapter: Option<&str>,
) -> Result<Box<dyn Evaluator>, CommandError> {
    match backend {
        Backend::Cpu => Ok(Box::new(CpuEvaluator)),
        Backend::Gpu => {
            let ctx = GpuContext::new(adapter).map_err(MapError::from)?;
            Ok(Box::new(GpuEvaluator::new(ctx).map_err(MapError::from)?))
        }
        Backend::Auto => match GpuContext::new(adapter).and_then(GpuEvaluator::new) {
            Ok(gpu) => Ok(Box::new(gpu)),
            Err(err) => {
                eprintln!("note: {err}\nnote: using the CPU backend (f64 reference)");
                Ok(Box::new(CpuEvaluator))
            }
        },
    }
}

/// The default box snapped outward to multiples of `step`, so that the z axis is a grid node.
pub fn snapped_default_box(model: &Model, step: f64) -> BoxMm {
    let mut bounds = default_box(model);
    for (index, value) in bounds.iter_mut().enumerate() {
        let cells = *value / step;
        *value = step
            * if index % 2 == 0 {
                cells.floor()
            } else {
                cells.ceil()
            };
    }
    bounds
}

fn validate_args(args: &MapArgs) -> Result<Thresholds, MapError> {
    if let Some(value) = args.cylinder_diameter {
        if !(value.is_finite() && value > 0.0) {
            return Err(MapError::BadDiameter { value });
        }
    }
    for (name, value) in [
        ("near-type1", args.near_type1),
        ("near-type2", args.near_type2),
    ] {
        if !(value.is_finite() && (0.0..=1.0).contains(&value)) {
            return Err(MapError::BadThreshold {
                name,
                value,
                accepted: "[0, 1]",
            });
        }
    }
    Ok(Thresholds {
        near_type1: args.near_type1,
        near_type2: args.near_type2,
    })
}

pub fn run(args: MapArgs) -> Result<ExitCode, CommandError> {
    let geometry = Geometry::resolve(&args.robot.robot)?;
    let model = Model::new(&geometry)?;
    let thresholds = validate_args(&args)?;
    if !(args.step.is_finite() && args.step > 0.0) {
        return Err(MapError::BadStep { step: args.step }.into());
    }
    let bounds = args
        .bounds
        .unwrap_or_else(|| snapped_default_box(&model, args.step));
    let grid = GridSpec::from_box(bounds, args.step)?;
    let full = !args.summary_only;
    let memory_limit_bytes = args.max_memory_mib.saturating_mul(1 << 20);
    crate::workspace::check_memory(&grid, full, memory_limit_bytes)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("deltaspace-out").join(&geometry.name));
    std::fs::create_dir_all(&out).map_err(|err| CommandError::io(out.display(), err))?;
    crate::output::remove_stale_partials(&out);
    let diameter = args
        .cylinder_diameter
        .or((geometry.name == "igus-delta-360").then_some(360.0));

    // Figure options fail before any work: a bad --metric/--size/--pose, or a --z off the grid.
    if !args.no_render {
        let settings = args.render.settings()?;
        crate::render::robot::resolve_pose(&model, settings.pose, "--pose")?;
        if let Some(z) = settings.z {
            let (top, bottom) = (grid.layer_z(0), grid.layer_z(grid.nz() - 1));
            if !(top - 0.5 * grid.step..=bottom + 0.5 * grid.step).contains(&z) {
                return Err(CommandError::input(
                    "--z",
                    format!("{z} mm is outside the grid: accepted {top} … {bottom} mm"),
                ));
            }
        }
    }
    let mut evaluator = make_evaluator(args.backend, args.adapter.adapter.as_deref())?;
    let options = MapOptions {
        thresholds,
        full,
        memory_limit_bytes,
        progress: !args.json && std::io::stderr().is_terminal(),
    };
    let map = compute_map_round_trip(evaluator.as_mut(), &model, &grid, &options, args.roundtrip)?;
    let summary = map.summary(&model, thresholds, diameter);
    write_outputs(&out, &map, &summary)?;
    write_atomic(&out.join("robot.toml"), |w| {
        w.write_all(geometry.to_toml().as_bytes())
    })?;
    if !args.no_render {
        for figure in crate::render::render_map_figures(
            &out,
            &map,
            &summary,
            &model,
            &args.render,
            args.adapter.adapter.as_deref(),
        )? {
            if !args.json {
                println!("wrote {}", figure.display());
            }
        }
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).expect("plain JSON")
        );
    } else {
        print_report(&summary, &out);
    }
    Ok(ExitCode::SUCCESS)
}

/// summary.json, layers.csv and, for a full map, workspace.vti and one .npy per array.
pub fn write_outputs(
    out: &Path,
    map: &WorkspaceMap,
    summary: &Summary,
) -> Result<(), CommandError> {
    let json = serde_json::to_string_pretty(summary).expect("plain JSON");
    write_atomic(&out.join("summary.json"), |w| writeln!(w, "{json}"))?;
    let grid = &map.grid;
    write_atomic(&out.join("layers.csv"), |w| {
        writeln!(
            w,
            "k,z_mm,reachable,disc_diameter_mm,gci,near_type1,near_type2"
        )?;
        for (k, stats) in map.layers.iter().enumerate() {
            let disc = 2.0 * crate::workspace::summary::disc_radius(stats, grid);
            let gci = if stats.reachable > 0 {
                stats.lci_sum / stats.reachable as f64
            } else {
                0.0
            };
            writeln!(
                w,
                "{k},{},{},{disc},{gci},{},{}",
                grid.layer_z(k as u32),
                stats.reachable,
                stats.near_type1,
                stats.near_type2
            )?;
        }
        Ok(())
    })?;
    let Some(arrays) = &map.arrays else {
        return Ok(());
    };
    let dims = grid.dims.map(|n| n as usize);
    let reachable = arrays.reachable();
    let named = [
        NamedArray {
            name: "reachable",
            data: ArrayData::U8(&reachable),
        },
        NamedArray {
            name: "reasons",
            data: ArrayData::U16(&arrays.reasons),
        },
        NamedArray {
            name: "lci",
            data: ArrayData::F32(&arrays.lci),
        },
        NamedArray {
            name: "sigma_max",
            data: ArrayData::F32(&arrays.sigma_max),
        },
        NamedArray {
            name: "t1",
            data: ArrayData::F32(&arrays.t1),
        },
        NamedArray {
            name: "t2",
            data: ArrayData::F32(&arrays.t2),
        },
        NamedArray {
            name: "ball_joint_deg",
            data: ArrayData::F32(&arrays.ball_joint_deg),
        },
    ];
    for array in &named {
        write_npy(&out.join(format!("{}.npy", array.name)), dims, &array.data)?;
    }
    let frame = GridFrame {
        dims,
        origin: grid.origin,
        spacing: [grid.step; 3],
    };
    write_vti(&out.join("workspace.vti"), &frame, &named)
}

fn print_report(s: &Summary, out: &Path) {
    println!(
        "{} on {} ({}): step {} mm, {}×{}×{} = {} samples",
        s.robot, s.backend, s.adapter, s.step_mm, s.dims[0], s.dims[1], s.dims[2], s.samples
    );
    let Some([z_min, z_max]) = s.z_range_mm else {
        println!("the workspace is EMPTY: no grid sample is reachable (check rod_length, the stroke and the radii)");
        println!("wrote {}", out.display());
        return;
    };
    println!(
        "reachable: {} samples = {:.3} L, z {z_min} … {z_max} mm (z down from the base plane)",
        s.reachable, s.volume_l
    );
    if let Some(z) = s.max_disc_z_mm {
        println!(
            "widest centred disc: Ø{:.1} mm at z = {z} mm",
            s.max_disc_diameter_mm
        );
    }
    match &s.cylinder {
        Some(c) => println!(
            "largest centred cylinder: Ø{:.1} mm × {:.1} mm (z {} … {} mm)",
            c.diameter_mm, c.height_mm, c.z_top_mm, c.z_bottom_mm
        ),
        None => println!(
            "largest centred cylinder: none (no two layers share a reachable centred disc)"
        ),
    }
    if let Some(c) = &s.cylinder_at_diameter {
        match (c.z_top_mm, c.z_bottom_mm) {
            (Some(top), Some(bottom)) => println!(
                "centred Ø{} mm cylinder: {:.1} mm tall (z {top} … {bottom} mm)",
                c.diameter_mm, c.height_mm
            ),
            _ => println!(
                "centred Ø{} mm cylinder: none — no layer holds a reachable disc that wide",
                c.diameter_mm
            ),
        }
        if s.robot == "igus-delta-360" {
            println!(
                "igus's \"360 mm working diameter\": the widest reachable section is Ø{:.1} mm; a Ø360 mm cylinder is usable over {:.1} mm of height",
                s.max_disc_diameter_mm, c.height_mm
            );
        }
    }
    println!(
        "GCI (mean lci) {:.4}; near type-1 (t1 < {}): {} samples; near type-2 (t2 < {}): {} samples",
        s.gci, s.thresholds.near_type1, s.near_type1, s.thresholds.near_type2, s.near_type2
    );
    if s.ball_joint_limited > 0 || s.assembly_mode_excluded > 0 {
        println!(
            "refused by the ball-joint cone: {} samples; in the other assembly mode: {} samples",
            s.ball_joint_limited, s.assembly_mode_excluded
        );
    }
    if let Some(r) = &s.roundtrip {
        println!(
            "FK∘IK round trip over {} reachable samples: max {:.3e} mm, 99.9% {:.3e} mm; worst at {:?} mm (t1 {:.3}, t2 {:.3}); {} FK failures",
            r.all.samples, r.all.max_mm, r.all.p999_mm, r.worst_at_mm.unwrap_or_default(), r.worst_t1, r.worst_t2, r.fk_failed
        );
        println!(
            "  near a singularity: max {:.3e} / 99.9% {:.3e} mm ({} samples); elsewhere {:.3e} / {:.3e} mm",
            r.near_singular.max_mm, r.near_singular.p999_mm, r.near_singular.samples, r.regular.max_mm, r.regular.p999_mm
        );
        println!(
            "  outer quarter of the radius: max {:.3e} / 99.9% {:.3e} mm; inner: {:.3e} / {:.3e} mm",
            r.outer.max_mm, r.outer.p999_mm, r.inner.max_mm, r.inner.p999_mm
        );
    }
    println!(
        "{:.3} s, {:.2} M samples/s",
        s.seconds,
        s.samples_per_s / 1e6
    );
    println!("wrote {}", out.display());
}
