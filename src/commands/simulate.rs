//! `deltaspace simulate`: one closed-loop run of a waypoint file, or (`--batch`) many runs
//! of one on the GPU or the CPU.

use std::path::PathBuf;
use std::process::ExitCode;

use deltaspace_map::jobs::{
    run_simulate, run_simulate_batch, BatchRate, SimulateBatchRequest, SimulateRequest,
};
use deltaspace_map::simulation::batch::BatchRunner;
use deltaspace_map::simulation::batch_spec::runs;
use deltaspace_map::simulation::{ControlOverrides, Controller};
use deltaspace_map::trajectory::{Mode, Overrides, Planner};
use deltaspace_map::{choose, Backend};

use crate::args::{parse_backend, AdapterArg};
use crate::errors::CommandError;
use crate::progress::Bar;

/// Exit code when an effort saturated or the run stopped (it left the workspace, or came
/// within t2_min of a type-2 singularity).
pub const EXIT_SATURATED_OR_STOPPED: u8 = 4;

const AFTER_HELP: &str = "\
Plans the waypoint file with traj's planner (see `deltaspace traj --help` for its keys) and \
follows it in closed loop: the plant is the robot's dynamic model ([masses], and [actuators] \
friction), integrated with RK4 in task coordinates; the controller works in joint space. \
The waypoint file's [control] table sets: controller = \"computed-effort\" (the model's \
inverse dynamics of the plan plus PD) | \"pd-gravity\" (PD plus the model's holding effort at \
the commanded pose) | \"none\" (free carriages or arms); kp (N/mm; N·m/deg on a rotary \
delta), kd (N·s/mm; N·m·s/deg) (default: from \
bandwidth_hz = 20 and damping_ratio = 1 on the joint-space mass at the start); dt_s (1e-4 s); \
control_period_s (a multiple of dt_s; default dt_s); encoder_mm (mm, or deg on a rotary delta; \
0: exact); payload_error_kg (plant minus model); model_mass_scale (the model's carriage, rod \
and platform masses over the plant's) and model_slider_scale (the carriage, or a rotary \
delta's arm: its mass and inertias), model_rod_scale, model_platform_scale (one body's \
alone); settle_s (0.2 s after the plan); effort_max_n (N, else [actuators] force_max_n; on a \
rotary delta N·m, else [actuators] torque_max_nm); t2_min \
(0.02); sample_dt_s (1e-3 s). The flags below replace them.

Outputs in --out: samples.csv (commanded and actual positions, velocity, tracking error, \
commanded and actual joints and their errors, efforts F1..F3 in N, saturation flags; on a \
rotary delta the joints in deg and the torques T1..T3 in N·m), \
report.json (tracking error max and rms overall and per segment, final settling error, peak \
efforts, time in saturation and where, energy, a stop's reason), tracking.png, efforts.png.

--batch F.toml runs many variations of one trajectory, one per lane (GPU) or task (CPU): \
waypoints = FILE (relative to F.toml), optional robot, [control] (the base), and [vary] \
payload_kg, payload_error_kg, model_mass_scale, model_slider_scale, model_rod_scale, \
model_platform_scale, kp, kd, effort_max_n as lists or \
{ start, stop, step } (the Cartesian product). Writes results.csv and batch.json; \
--compare-cpu also runs the f64 CPU lanes and reports both rates and the largest differences. \
The GPU kernel runs linear and rotary robots alike (a rotary one in degrees and N·m).

Exit codes: 0 followed without saturating or stopping; 1 bad input (the message names the \
field); 2 bad command line; 4 an effort saturated or the run stopped (it left the workspace \
or came within t2_min of a type-2 singularity); with --batch, 4 where any run did.";

#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
#[command(after_help = AFTER_HELP)]
pub struct SimulateArgs {
    /// A preset name (igus-delta-360, kossel-mini, irb360-class, klipper-rotary-delta) or a
    /// path to a robot TOML file (a linear or a rotary delta).
    #[arg(long, default_value = "igus-delta-360")]
    pub robot: String,
    /// The waypoint file (TOML).
    #[arg(long, required_unless_present = "batch", conflicts_with = "batch")]
    pub waypoints: Option<PathBuf>,
    /// A batch spec (TOML): many runs of one trajectory.
    #[arg(long, value_name = "F.toml")]
    pub batch: Option<PathBuf>,
    /// Output folder [default: deltaspace-out/ROBOT/simulate, or simulate-batch].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run every segment in this mode instead of the file's.
    #[arg(long, value_parser = ["linear", "joint"])]
    pub mode: Option<String>,
    /// Use this planner instead of the file's.
    #[arg(long, value_parser = ["seed", "trapezoid", "scurve"])]
    pub planner: Option<String>,
    /// The trajectory's payload, kg (the controller's model; the plant adds --payload-error).
    #[arg(long, value_name = "KG", conflicts_with = "batch")]
    pub payload: Option<f64>,
    /// The controller.
    #[arg(long, value_parser = ["computed-effort", "pd-gravity", "none"])]
    pub controller: Option<String>,
    /// Proportional gain, N/mm of joint error (N·m/deg on a rotary delta).
    #[arg(long)]
    pub kp: Option<f64>,
    /// Derivative gain, N·s/mm (N·m·s/deg on a rotary delta).
    #[arg(long)]
    pub kd: Option<f64>,
    /// Integration step, s, in [1e-6, 1e-3].
    #[arg(long, value_name = "S")]
    pub step: Option<f64>,
    /// Controller period, s: a whole multiple of the step.
    #[arg(long, value_name = "S")]
    pub control_period: Option<f64>,
    /// Encoder resolution, mm (deg on a rotary delta; 0: exact joints).
    #[arg(long, value_name = "MM|DEG")]
    pub encoder: Option<f64>,
    /// The plant's payload minus the controller model's, kg.
    #[arg(long, value_name = "KG")]
    pub payload_error: Option<f64>,
    /// The controller model's carriage, rod and platform masses over the plant's.
    #[arg(long, value_name = "FACTOR")]
    pub model_mass_scale: Option<f64>,
    /// A further factor on the model's carriage mass alone (a rotary delta's arm: its mass and
    /// inertias).
    #[arg(long, value_name = "FACTOR")]
    pub model_slider_scale: Option<f64>,
    /// A further factor on the model's rod mass alone.
    #[arg(long, value_name = "FACTOR")]
    pub model_rod_scale: Option<f64>,
    /// A further factor on the model's platform mass alone.
    #[arg(long, value_name = "FACTOR")]
    pub model_platform_scale: Option<f64>,
    /// Time simulated after the plan ends, s.
    #[arg(long, value_name = "S")]
    pub settle: Option<f64>,
    /// Effort limit, N, in place of [actuators] force_max_n (N·m and torque_max_nm on a
    /// rotary delta).
    #[arg(long, value_name = "N|NM")]
    pub effort_max: Option<f64>,
    /// The step of samples.csv and the figures, s (a multiple of the control period).
    #[arg(long, value_name = "S", conflicts_with = "batch")]
    pub dt: Option<f64>,
    /// Where a batch runs [default: auto].
    #[arg(long, value_parser = parse_backend)]
    pub backend: Option<Backend>,
    #[command(flatten)]
    pub adapter: AdapterArg,
    /// With --batch on the GPU: also run the f64 CPU lanes, for the rates and differences.
    #[arg(long)]
    pub compare_cpu: bool,
    /// Print report.json (batch.json) to stdout instead of the text summary.
    #[arg(long)]
    pub json: bool,
}

fn rate_line(rate: &BatchRate) -> String {
    format!(
        "{} ({}): {} in {:.3} s, {:.1} runs/s, {:.1} simulated s per wall s",
        rate.backend,
        rate.adapter,
        runs(rate.runs),
        rate.wall_s,
        rate.runs_per_s,
        rate.simulated_s_per_wall_s
    )
}

pub fn run(args: SimulateArgs) -> Result<ExitCode, CommandError> {
    let overrides = Overrides {
        mode: args.mode.as_deref().and_then(Mode::parse),
        planner: args.planner.as_deref().and_then(Planner::parse),
    };
    let control = ControlOverrides {
        controller: args.controller.as_deref().and_then(Controller::parse),
        kp: args.kp,
        kd: args.kd,
        dt_s: args.step,
        control_period_s: args.control_period,
        encoder_mm: args.encoder,
        payload_error_kg: args.payload_error,
        model_mass_scale: args.model_mass_scale,
        model_slider_scale: args.model_slider_scale,
        model_rod_scale: args.model_rod_scale,
        model_platform_scale: args.model_platform_scale,
        settle_s: args.settle,
        effort_max_n: args.effort_max,
        sample_dt_s: args.dt,
    };
    let exit = |clean: bool| {
        if clean {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(EXIT_SATURATED_OR_STOPPED)
        }
    };
    if args.batch.is_none() {
        // A single run is the f64 loop: these choose where a batch runs.
        for (flag, given) in [
            ("--backend", args.backend.is_some()),
            ("--adapter", args.adapter.adapter.is_some()),
            ("--compare-cpu", args.compare_cpu),
        ] {
            if given {
                return Err(CommandError::flag(
                    flag,
                    "given",
                    "only with --batch (a single run is the f64 loop on the CPU)",
                ));
            }
        }
    }
    let backend = args.backend.unwrap_or(Backend::Auto);
    if let Some(spec) = args.batch {
        if args.adapter.adapter.is_some() && backend == Backend::Cpu {
            return Err(CommandError::flag(
                "--adapter",
                args.adapter.adapter.unwrap_or_default(),
                "a GPU adapter, with --backend auto or gpu (--backend cpu opens none)",
            ));
        }
        if args.compare_cpu && backend == Backend::Cpu {
            eprintln!("note: --compare-cpu with --backend cpu: the batch runs on the CPU once");
        }
        let chosen = choose(
            backend,
            args.adapter.adapter.as_deref(),
            &deltaspace_gpu::Wgpu,
        )?;
        if let Some(err) = &chosen.fallback {
            eprintln!("note: no GPU ({err}); the batch runs on the CPU");
        }
        let runner: Box<dyn BatchRunner> = chosen.batch()?;
        let request = SimulateBatchRequest {
            spec,
            robot: args.robot,
            out: args.out,
            overrides,
            control,
            compare_cpu: args.compare_cpu,
        };
        let outcome = run_simulate_batch(&request, runner.as_ref(), &Bar::new(!args.json))?;
        for note in &outcome.notes {
            eprintln!("note: {note}");
        }
        let summary = &outcome.summary;
        if args.json {
            println!("{}", outcome.json);
        } else {
            println!(
                "{}: {} of {} ({} controller, {} steps of {} s); {} saturated, {} stopped",
                summary.robot,
                runs(summary.runs),
                summary.waypoints,
                summary.controller,
                summary.steps,
                summary.step_s,
                summary.saturated_runs,
                summary.stopped_runs
            );
            println!(
                "{} (kernel built in {:.3} s beforehand, not counted)",
                rate_line(&summary.rate),
                summary.prepare_s
            );
            if let Some(cpu) = &summary.cpu_rate {
                println!("{}", rate_line(cpu));
                println!(
                    "{} / cpu: {:.2}× the runs per second",
                    summary.rate.backend,
                    summary.rate.runs_per_s / cpu.runs_per_s.max(1e-12)
                );
            }
            if let Some(d) = &summary.cpu_differences {
                println!(
                    "largest lane differences from the f64 CPU: tracking max {:.2e} mm, rms {:.2e} mm, final {:.2e} mm, effort {:.2e} {}, saturated {:.2e} s, stops differing {}",
                    d.tracking_max_mm, d.tracking_rms_mm, d.final_error_mm, d.effort_max_n,
                    summary.units.as_ref().map_or("N", |units| units.effort), d.saturated_s, d.stops_differ
                );
            }
            println!("wrote {}", summary.files.join(", "));
        }
        return Ok(exit(outcome.clean));
    }
    let request = SimulateRequest {
        robot: args.robot,
        waypoints: args
            .waypoints
            .expect("clap requires --waypoints without --batch"),
        out: args.out,
        overrides,
        payload_kg: args.payload,
        control,
    };
    let outcome = run_simulate(&request, &Bar::new(!args.json))?;
    for note in &outcome.report.notes {
        eprintln!("note: {note}");
    }
    if args.json {
        println!("{}", outcome.json);
    } else {
        print!("{}", outcome.report.summary_text());
        println!("wrote {}", outcome.report.files.join(", "));
    }
    Ok(exit(outcome.report.outcome == "ok"))
}
