//! Shared by the integration tests: the adapter gate, random geometries, runs of the binary
//! and the small sweep.
#![allow(
    dead_code,
    reason = "each test binary uses a different part of this module"
)]

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};

use deltaspace_gpu::{GpuContext, GpuEvaluator};
use deltaspace_map::sweep::{RunReport, Shard, SweepError, SweepSpec};
use deltaspace_map::{
    Backend, CpuEvaluator, Evaluator, LayerStats, NoProgress, Slab, SlabRecords, Thresholds,
};
use deltaspace_model::{snapped_default_box, step_for_samples, GridSpec, LinearGeometry, Model};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The adapter gate every GPU test goes through, shared with deltaspace-gpu's unit tests:
/// `or_skip(Ok(gpu))` is the GPU; an `Err` fails the test under DELTASPACE_REQUIRE_GPU=1, else
/// reports the skip (named and counted on stderr) and gives `None`.
pub use deltaspace_gpu::test_gpu::or_skip;

/// A GPU evaluator on the adapter WGPU_BACKEND / WGPU_ADAPTER_NAME select, or `None`: the
/// calling test is skipped and says so (see [`or_skip`]) — except under
/// DELTASPACE_REQUIRE_GPU=1, where a missing adapter fails the test.
#[track_caller]
pub fn gpu() -> Option<GpuEvaluator> {
    let gpu = or_skip(GpuContext::new(None).and_then(GpuEvaluator::new))?;
    eprintln!("GPU adapter: {}", gpu.context().adapter.label());
    Some(gpu)
}

/// The test adapter's context, for tests that build their own kernels on it; `None` skips
/// the calling test, as [`gpu`] does.
#[track_caller]
pub fn gpu_ctx() -> Option<GpuContext> {
    let ctx = or_skip(GpuContext::new(None))?;
    eprintln!("GPU adapter: {}", ctx.adapter.label());
    Some(ctx)
}

/// Whether the calling test runs here: an adapter opens. A test that only hands the GPU to a
/// child process gates on this; `false` has reported the skip.
#[track_caller]
pub fn has_gpu() -> bool {
    gpu_ctx().is_some()
}

/// A random valid linear delta: rail angle 0–90°, radii, rod and stroke in proportion.
pub fn random_geometry(rng: &mut ChaCha8Rng, index: usize) -> LinearGeometry {
    let base_radius = rng.random_range(100.0..300.0);
    let effector_radius = rng.random_range(10.0..0.5 * base_radius);
    let rod_length = rng.random_range(1.0..2.5) * base_radius;
    let stroke_min = rng.random_range(-50.0..50.0);
    let stroke_max = stroke_min + rng.random_range(50.0..300.0);
    let spin = rng.random_range(0.0..360.0);
    let jitter = |rng: &mut ChaCha8Rng| rng.random_range(-15.0..15.0);
    LinearGeometry {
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
        ..LinearGeometry::igus_delta_360()
    }
}

/// The random geometries `0..count` of `seed` (see [`random_geometry`]) that assemble into a
/// robot, each with its model; the others are passed over.
pub fn random_robots(seed: u64, count: usize) -> Vec<(LinearGeometry, Model)> {
    let mut rng = rng(seed);
    (0..count)
        .map(|index| random_geometry(&mut rng, index))
        .filter_map(|geometry| Model::new(&geometry).ok().map(|model| (geometry, model)))
        .collect()
}

/// A random mass set: carriages, rods, platform and payload over two orders of magnitude.
pub fn random_masses(rng: &mut ChaCha8Rng) -> deltaspace_model::Masses {
    deltaspace_model::Masses {
        slider_kg: rng.random_range(0.05..2.0),
        rod_kg: rng.random_range(0.005..0.2),
        platform_kg: rng.random_range(0.02..2.0),
        payload_kg: rng.random_range(0.0..3.0),
    }
}

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

pub fn igus() -> Model {
    Model::new(&LinearGeometry::igus_delta_360()).unwrap()
}

/// The binary with `args`, its XDG_RUNTIME_DIR a folder the tests share (Mesa wants one).
pub fn command(args: &[&str]) -> Command {
    let xdg = std::env::temp_dir().join("deltaspace-xdg");
    std::fs::create_dir_all(&xdg).unwrap();
    let mut command = Command::new(env!("CARGO_BIN_EXE_deltaspace"));
    command.args(args).env("XDG_RUNTIME_DIR", xdg);
    command
}

/// Runs the binary with `args` (see [`command`]) to its end.
pub fn deltaspace(args: &[&str]) -> Output {
    command(args).output().expect("the binary runs")
}

/// What a run wrote to stderr, for messages.
pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// The stdout of a run that must have succeeded; a failed one fails the test with its stderr.
#[track_caller]
pub fn ok(output: &Output) -> String {
    assert!(output.status.success(), "failed: {}", stderr(output));
    String::from_utf8(output.stdout.clone()).unwrap()
}

/// What the binary printed and its exit code.
pub struct Run {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

impl Run {
    /// Asserts that the run exited with `code` and that its stderr holds each of `needles`.
    #[track_caller]
    pub fn assert_exit(&self, code: i32, needles: &[&str]) {
        assert_eq!(self.code, Some(code), "{}", self.stderr);
        for needle in needles {
            assert!(self.stderr.contains(needle), "{needle}: {}", self.stderr);
        }
    }
}

/// The binary with `args` in `dir` (also its XDG_RUNTIME_DIR), its output piped and its
/// stdin `stdin`, started.
pub fn spawn_in(dir: &Path, args: &[&str], stdin: Stdio) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_deltaspace"))
        .args(args)
        .current_dir(dir)
        .env("XDG_RUNTIME_DIR", dir)
        .stdin(stdin)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs")
}

/// A `map` that must fail for want of an adapter: one named that no machine has.
pub const MAP_ON_A_MISSING_ADAPTER: [&str; 8] = [
    "map",
    "--backend",
    "gpu",
    "--adapter",
    "no-such-adapter-xyz",
    "--step",
    "12",
    "--summary-only",
];

/// Runs the binary with `args` in `dir` (also its XDG_RUNTIME_DIR), feeding `stdin`.
pub fn run_cli(dir: &Path, args: &[&str], stdin: &str) -> Run {
    let mut child = spawn_in(dir, args, Stdio::piped());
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

/// Parses CSV text into its header and rows (rows may be shorter or longer than the header).
pub fn parse_csv(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_reader(text.as_bytes());
    let header = reader
        .headers()
        .unwrap()
        .iter()
        .map(str::to_string)
        .collect();
    let rows = reader
        .records()
        .map(|record| record.unwrap().iter().map(str::to_string).collect())
        .collect();
    (header, rows)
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

/// About `samples` grid points over the robot's default box.
pub fn grid_of(model: &Model, samples: u64) -> GridSpec {
    let coarse = snapped_default_box(model, 5.0);
    let step = step_for_samples(&coarse, samples);
    GridSpec::from_box(snapped_default_box(model, step), step).unwrap()
}

/// One slab over the whole grid, default thresholds, no round trip or dynamics, with the
/// joint values where `joints`.
pub fn whole_slab<'a>(model: &'a Model, grid: &'a GridSpec, joints: bool) -> Slab<'a> {
    Slab {
        model,
        grid,
        z_begin: 0,
        layers: grid.nz(),
        thresholds: Thresholds::default(),
        roundtrip: false,
        dynamics: None,
        joints,
    }
}

/// The CPU evaluator's layers of one slab over the whole grid: a summary-only map without
/// `records`, a full one (with the joint values where `joints`) into them.
pub fn cpu_slab(
    model: &Model,
    grid: &GridSpec,
    records: Option<&mut SlabRecords>,
    joints: bool,
) -> Vec<LayerStats> {
    let slab = whole_slab(model, grid, joints);
    let columns = records.map(|records| records.columns(&slab));
    CpuEvaluator.evaluate_slab(&slab, columns).unwrap()
}

/// The names of the entries of `dir`, sorted.
pub fn file_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}
