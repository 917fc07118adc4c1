//! `deltaspace demo --out outputs`: regenerates the committed gallery from nothing — the
//! igus-delta-360 map at `--step`, its slices and 3D view for three metrics, the robot alone
//! at home, and the map's summary.json; the seed's trajectory (velocities.png, path.png,
//! report.json) and the igus design sweep (heatmap, results.csv, best.toml). No .npy, .vti or
//! per-sample CSV: the gallery stays small.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use super::map::{make_evaluator, snapped_default_box};
use super::render::open_renderer;
use crate::cli::AdapterArg;
use crate::errors::{CommandError, MapError};
use crate::geometry::Geometry;
use crate::grid::GridSpec;
use crate::kinematics::Model;
use crate::output::write_atomic;
use crate::render::{FigureSettings, MapFacts, Metric, PoseRequest, ViewOptions};
use crate::workspace::{compute_map, Backend, MapOptions, Thresholds};

/// The metrics of the gallery: dexterity, speed amplification, and why space is unreachable.
pub const GALLERY_METRICS: [Metric; 3] = [Metric::Lci, Metric::SigmaMax, Metric::Reasons];

#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// The gallery folder (created; files already there are replaced, others kept).
    #[arg(long, default_value = "outputs")]
    pub out: PathBuf,
    /// Grid step of the map, mm.
    #[arg(long, default_value_t = 2.0)]
    pub step: f64,
    #[command(flatten)]
    pub adapter: AdapterArg,
}

pub fn run(args: DemoArgs) -> Result<ExitCode, CommandError> {
    let start = Instant::now();
    if !(args.step.is_finite() && args.step > 0.0) {
        return Err(MapError::BadStep { step: args.step }.into());
    }
    let adapter = args.adapter.adapter.as_deref();
    let renderer = open_renderer(adapter, "demo")?;
    let geometry = Geometry::igus_delta_360();
    let model = Model::new(&geometry)?;
    let grid = GridSpec::from_box(snapped_default_box(&model, args.step), args.step)?;
    let thresholds = Thresholds::default();
    let options = MapOptions {
        thresholds,
        full: true,
        memory_limit_bytes: 4096 << 20,
        progress: false,
    };
    let mut evaluator = make_evaluator(Backend::Auto, adapter)?;
    let map = compute_map(evaluator.as_mut(), &model, &grid, &options)?;
    let summary = map.summary(&model, thresholds, Some(360.0));
    let arrays = map
        .arrays
        .as_ref()
        .ok_or_else(|| CommandError::input("demo", "the map kept no per-sample arrays"))?;
    std::fs::create_dir_all(&args.out).map_err(|err| CommandError::io(args.out.display(), err))?;
    let json = serde_json::to_string_pretty(&summary).expect("plain JSON");
    write_atomic(&args.out.join("summary.json"), |w| writeln!(w, "{json}"))?;
    println!(
        "map: {} samples on {} in {:.2} s",
        summary.samples, summary.adapter, summary.seconds
    );
    let facts = MapFacts::from(&summary);
    let view = ViewOptions {
        azimuth_deg: 30.0,
        elevation_deg: 20.0,
        size: (1200, 900),
    };
    for metric in GALLERY_METRICS {
        let figures_start = Instant::now();
        let settings = FigureSettings {
            metric,
            z: None,
            pose: PoseRequest::Home,
            view,
        };
        let out = args.out.join(metric.name());
        let written = crate::render::write_map_figures(
            &renderer, &out, &grid, arrays, &facts, &model, &settings,
        )?;
        for path in &written {
            println!("wrote {}", path.display());
        }
        println!(
            "  {} figures in {:.1} s",
            metric.name(),
            figures_start.elapsed().as_secs_f64()
        );
    }
    let pose_path = args.out.join("pose_home.png");
    crate::render::write_pose_figure(
        &renderer,
        &pose_path,
        &model,
        PoseRequest::Home,
        "demo",
        &view,
    )?;
    println!("wrote {}", pose_path.display());
    let example = |name: &str| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("examples")
            .join(name)
    };
    copy_run(
        &["traj", "--robot", "igus-delta-360", "--waypoints"],
        &example("seed-pick.toml"),
        &args.out.join("traj"),
        &["velocities.png", "path.png", "report.json"],
    )?;
    copy_run(
        &["sweep", "--backend", "auto", "--spec"],
        &example("sweep-igus.toml"),
        &args.out.join("sweep"),
        &["results.csv", "best.toml"],
    )?;
    println!("demo done in {:.1} s", start.elapsed().as_secs_f64());
    Ok(ExitCode::SUCCESS)
}

/// Runs a deltaspace command on `input` into a temporary folder and copies `keep` (and every
/// PNG it wrote) into `out`, so that the gallery holds the figures and not the bulk data.
fn copy_run(
    command: &[&str],
    input: &std::path::Path,
    out: &std::path::Path,
    keep: &[&str],
) -> Result<(), CommandError> {
    use clap::Parser;
    if !input.exists() {
        return Err(CommandError::input(
            input.display(),
            "the example the gallery needs is missing (run demo from a source checkout)",
        ));
    }
    let scratch = tempfile::tempdir().map_err(|err| CommandError::io("temporary folder", err))?;
    let mut argv: Vec<String> = std::iter::once("deltaspace")
        .chain(command.iter().copied())
        .map(String::from)
        .collect();
    argv.push(input.display().to_string());
    argv.extend(["--out".to_string(), scratch.path().display().to_string()]);
    let cli =
        crate::cli::Cli::try_parse_from(&argv).map_err(|err| CommandError::input("demo", err))?;
    let code = super::run(cli)?;
    if code != ExitCode::SUCCESS {
        return Err(CommandError::input(
            "demo",
            format!("`{}` did not succeed", argv[1..].join(" ")),
        ));
    }
    std::fs::create_dir_all(out).map_err(|err| CommandError::io(out.display(), err))?;
    let mut kept = Vec::new();
    for entry in std::fs::read_dir(scratch.path())
        .map_err(|err| CommandError::io(scratch.path().display(), err))?
    {
        let entry = entry.map_err(|err| CommandError::io(scratch.path().display(), err))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.ends_with(".png") || keep.contains(&name.as_str()) {
            kept.push((name, entry.path()));
        }
    }
    let names: Vec<&str> = kept.iter().map(|(name, _)| name.as_str()).collect();
    for (name, path) in &kept {
        let mut bytes = std::fs::read(path).map_err(|err| CommandError::io(path.display(), err))?;
        if name.ends_with(".json") {
            bytes = gallery_json(&bytes, &names, out);
        }
        crate::output::write_bytes_atomic(&out.join(name), &bytes)?;
        println!("wrote {}", out.join(name).display());
    }
    Ok(())
}

/// A report as the gallery holds it: its `files` list names only the files kept, under `out`
/// (not the temporary folder the command wrote into), and paths inside the source checkout
/// (the examples) are relative to it, so that the committed gallery names no machine's folders.
fn gallery_json(bytes: &[u8], kept: &[&str], out: &std::path::Path) -> Vec<u8> {
    let Ok(serde_json::Value::Object(mut report)) = serde_json::from_slice(bytes) else {
        return bytes.to_vec();
    };
    let checkout = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for (key, value) in report.iter_mut() {
        if let Some(path) = value.as_str() {
            if let Ok(relative) = std::path::Path::new(path).strip_prefix(checkout) {
                *value = relative.display().to_string().into();
            }
        }
        if key == "files" {
            if let Some(files) = value.as_array_mut() {
                files.retain_mut(|file| {
                    let name = file
                        .as_str()
                        .and_then(|f| std::path::Path::new(f).file_name())
                        .and_then(|n| n.to_str())
                        .map(str::to_string);
                    match name {
                        Some(name) if kept.contains(&name.as_str()) => {
                            *file = out.join(name).display().to_string().into();
                            true
                        }
                        _ => false,
                    }
                });
            }
        }
    }
    let mut text = serde_json::to_vec_pretty(&report).expect("plain JSON");
    text.push(b'\n');
    text
}

#[cfg(test)]
mod tests {
    use super::gallery_json;

    #[test]
    fn gallery_reports_name_the_kept_files_under_out() {
        let checkout = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let report = serde_json::json!({
            "waypoints": checkout.join("examples/w.toml").display().to_string(),
            "dt": 0.001,
            "files": ["/tmp/.tmpX/samples.csv", "/tmp/.tmpX/report.json", "/tmp/.tmpX/path.png"],
        });
        let bytes = serde_json::to_vec(&report).unwrap();
        let out = std::path::Path::new("outputs/traj");
        let got: serde_json::Value =
            serde_json::from_slice(&gallery_json(&bytes, &["report.json", "path.png"], out))
                .unwrap();
        assert_eq!(got["waypoints"], "examples/w.toml");
        assert_eq!(got["dt"], 0.001);
        assert_eq!(
            got["files"],
            serde_json::json!(["outputs/traj/report.json", "outputs/traj/path.png"])
        );
        // Not a report: copied as it is.
        assert_eq!(gallery_json(b"[1, 2]", &[], out), b"[1, 2]");
    }
}
