//! Shared by the integration tests: the adapter gate and random geometries.
#![allow(
    dead_code,
    reason = "each test binary uses a different part of this module"
)]

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

use deltaspace_gpu::{GpuContext, GpuEvaluator};
use deltaspace_map::sweep::{RunReport, Shard, SweepError, SweepSpec};
use deltaspace_map::{Backend, CpuEvaluator, Evaluator, NoProgress};
use deltaspace_model::{Geometry, Model};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A GPU evaluator on the adapter WGPU_BACKEND / WGPU_ADAPTER_NAME select, or `None` (the test
/// is skipped with a note) — except under DELTASPACE_REQUIRE_GPU=1, where a missing adapter
/// fails the test.
pub fn gpu() -> Option<GpuEvaluator> {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        let dir = std::env::temp_dir().join("deltaspace-xdg");
        let _ = std::fs::create_dir_all(&dir);
        // SAFETY: set before any thread of this test process reads the environment.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", dir) };
    }
    match GpuContext::new(None).and_then(GpuEvaluator::new) {
        Ok(gpu) => {
            eprintln!("GPU adapter: {}", gpu.context().adapter.label());
            Some(gpu)
        }
        Err(err) => {
            if std::env::var("DELTASPACE_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("DELTASPACE_REQUIRE_GPU=1 but no GPU: {err}");
            }
            eprintln!("skipping GPU test: {err}");
            None
        }
    }
}

/// A random valid linear delta: rail angle 0–90°, radii, rod and stroke in proportion.
pub fn random_geometry(rng: &mut ChaCha8Rng, index: usize) -> Geometry {
    let base_radius = rng.random_range(100.0..300.0);
    let effector_radius = rng.random_range(10.0..0.5 * base_radius);
    let rod_length = rng.random_range(1.0..2.5) * base_radius;
    let stroke_min = rng.random_range(-50.0..50.0);
    let stroke_max = stroke_min + rng.random_range(50.0..300.0);
    let spin = rng.random_range(0.0..360.0);
    let jitter = |rng: &mut ChaCha8Rng| rng.random_range(-15.0..15.0);
    Geometry {
        name: format!("random-{index}"),
        base_radius,
        effector_radius,
        rod_length,
        rail_angle_deg: rng.random_range(0.0..=90.0),
        azimuths_deg: [
            spin + jitter(rng),
            spin + 120.0 + jitter(rng),
            spin + 240.0 + jitter(rng),
        ],
        stroke_min,
        stroke_max,
        ball_joint_cone_deg: rng.random_bool(0.3).then(|| rng.random_range(20.0..60.0)),
        ..Geometry::igus_delta_360()
    }
}

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

pub fn igus() -> Model {
    Model::new(&Geometry::igus_delta_360()).unwrap()
}

/// What the binary printed and its exit code.
pub struct Run {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

/// Runs the binary with `args` in `dir` (also its XDG_RUNTIME_DIR), feeding `stdin`.
pub fn run_cli(dir: &Path, args: &[&str], stdin: &str) -> Run {
    let mut child = Command::new(env!("CARGO_BIN_EXE_deltaspace"))
        .args(args)
        .current_dir(dir)
        .env("XDG_RUNTIME_DIR", dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    let output = child.wait_with_output().unwrap();
    Run {
        code: output.status.code(),
        stdout: String::from_utf8(output.stdout).unwrap(),
        stderr: String::from_utf8(output.stderr).unwrap(),
    }
}

/// The small sweep the sweep tests share: 2 rod lengths × 3 base radii at 12 mm.
pub const SWEEP_SPEC: &str = r#"
robot = "igus-delta-360"
step = 12.0
cylinder_diameter = 250.0
batch = 2
[params]
rod_length = [380, 420]
base_radius = { start = 200, stop = 240, step = 20 }
[objective]
maximise = "cylinder_at_diameter.height_mm"
then_maximise = "gci"
[constraints]
gci = ">= 0.15"
"#;

pub fn sweep_spec(text: &str) -> Result<SweepSpec, SweepError> {
    SweepSpec::from_toml_str(text, "test.toml", "test", Path::new("."), 100_000)
}

/// A sweep run as the tests write it: the library's options plus the backend to run on.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub out: std::path::PathBuf,
    pub backend: Backend,
    pub restart: bool,
    pub rerank: bool,
    pub shard: Shard,
    pub max_batches: Option<u64>,
}

pub fn sweep_options(out: &Path, backend: Backend) -> RunOptions {
    RunOptions {
        out: out.to_path_buf(),
        backend,
        restart: false,
        rerank: false,
        shard: Shard::ALL,
        max_batches: None,
    }
}

/// Runs `spec` with `options` on the CPU reference or the test adapter's GPU evaluator.
pub fn run(spec: &SweepSpec, options: &RunOptions) -> Result<RunReport, SweepError> {
    let mut evaluator: Box<dyn Evaluator> = match options.backend {
        Backend::Cpu => Box::new(CpuEvaluator),
        _ => Box::new(gpu().expect("a GPU test checks for an adapter first")),
    };
    let library = deltaspace_map::sweep::RunOptions {
        out: options.out.clone(),
        restart: options.restart,
        rerank: options.rerank,
        shard: options.shard,
        max_batches: options.max_batches,
    };
    deltaspace_map::sweep::run(spec, &library, evaluator.as_mut(), &NoProgress)
}
