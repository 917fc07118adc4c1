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

/// A GPU evaluator on the adapter WGPU_BACKEND / WGPU_ADAPTER_NAME select, or `None`: the
/// calling test is skipped and says so (see [`skip`]) — except under DELTASPACE_REQUIRE_GPU=1,
/// where a missing adapter fails the test.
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

/// The adapter gate every GPU test goes through: `Ok` is the GPU; `Err` fails the test under
/// DELTASPACE_REQUIRE_GPU=1, else reports the skip and gives `None`.
#[track_caller]
pub fn or_skip<T, E: std::fmt::Display>(opened: Result<T, E>) -> Option<T> {
    match opened {
        Ok(gpu) => Some(gpu),
        Err(err) => {
            skip(&err.to_string());
            None
        }
    }
}

/// Skips the calling GPU test, visibly: libtest captures the print macros, so the line is
/// written to the process's stderr itself, naming the test (libtest names each test's thread
/// after it) and counting it; the binary's total is printed once at exit. Under
/// DELTASPACE_REQUIRE_GPU=1 it fails the test instead.
#[track_caller]
pub fn skip(reason: &str) {
    if std::env::var("DELTASPACE_REQUIRE_GPU").as_deref() == Ok("1") {
        panic!("DELTASPACE_REQUIRE_GPU=1 but no GPU: {reason}");
    }
    static AT_EXIT: std::sync::Once = std::sync::Once::new();
    AT_EXIT.call_once(|| {
        // SAFETY: `print_skip_summary` is a plain `extern "C"` function that never unwinds.
        unsafe { libc::atexit(print_skip_summary) };
    });
    let thread = std::thread::current();
    let test = thread.name().unwrap_or("<an unnamed thread>");
    if let Some(line) = SKIPS.record(test, reason) {
        let _ = std::io::stderr().lock().write_all(line.as_bytes());
    }
}

static SKIPS: SkipLog = SkipLog::new();

extern "C" fn print_skip_summary() {
    if let Some(line) = SKIPS.summary() {
        let _ = std::io::stderr().lock().write_all(line.as_bytes());
    }
}

/// The GPU tests one binary skipped: each test once, in order, with the first reason given.
pub struct SkipLog {
    state: std::sync::Mutex<SkipState>,
}

struct SkipState {
    tests: Vec<String>,
    reason: Option<String>,
}

impl SkipLog {
    pub const fn new() -> Self {
        Self {
            state: std::sync::Mutex::new(SkipState {
                tests: Vec::new(),
                reason: None,
            }),
        }
    }

    fn state(&self) -> std::sync::MutexGuard<'_, SkipState> {
        self.state
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Records that `test` was skipped for `reason`: the line to print, or `None` when `test`
    /// was recorded already (a test that asks for the GPU twice is one skip).
    pub fn record(&self, test: &str, reason: &str) -> Option<String> {
        let mut state = self.state();
        if state.tests.iter().any(|seen| seen == test) {
            return None;
        }
        state.tests.push(test.to_string());
        state.reason.get_or_insert_with(|| reason.to_string());
        Some(format!(
            "deltaspace: skipped GPU test {} of this binary: {test} ({reason})\n",
            state.tests.len()
        ))
    }

    /// How many tests were skipped.
    pub fn count(&self) -> usize {
        self.state().tests.len()
    }

    /// The line printed at exit, or `None` when no test was skipped.
    pub fn summary(&self) -> Option<String> {
        let state = self.state();
        let reason = state.reason.as_deref()?;
        let count = state.tests.len();
        let tests = if count == 1 { "test" } else { "tests" };
        Some(format!(
            "deltaspace: {count} GPU {tests} of this binary did not run: {reason}\n"
        ))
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
