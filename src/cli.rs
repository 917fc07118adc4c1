//! Command-line arguments (clap). `main.rs` parses these and hands them to
//! [`crate::commands::run`]; nothing here computes anything.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

const FRAME_HELP: &str = "Frame: origin at the centre of the base plane, z points DOWN toward \
the workspace, x and y in the base plane (leg 1 of igus-delta-360 on +y). Lengths in mm, angles \
in degrees, joint values are carriage travel along each rail in mm.";

#[derive(Debug, Parser)]
#[command(name = "deltaspace", version, about = "Workspace maps of delta parallel robots", long_about = FRAME_HELP)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the preset robots; with NAME, print it as a robot TOML file that --robot accepts.
    Robots(RobotsArgs),
    /// Inverse kinematics: platform position X Y Z (mm) → carriage travel q1 q2 q3 (mm).
    #[command(long_about = FRAME_HELP)]
    Ik(IkArgs),
    /// Forward kinematics: carriage travel Q1 Q2 Q3 (mm) → platform position x y z (mm).
    #[command(long_about = FRAME_HELP)]
    Fk(FkArgs),
    /// Time every map path side by side (each GPU adapter, the CPU reference) against a memory
    /// floor and a compute ceiling per adapter; see PERFORMANCE.md.
    Bench(crate::commands::bench::BenchArgs),
    /// List GPU adapters (name, backend, type, key limits) and the one a map would use.
    Info(InfoArgs),
    /// Map the workspace on a grid: reachability, singularities, dexterity, ball-joint angles.
    #[command(long_about = MAP_HELP)]
    Map(MapArgs),
    /// FK over an N³ grid of joint triples, scattered into the IK map's voxels: the joint-space
    /// route to the workspace, cross-checked against the IK map (coverage, fk_outside_ik).
    Jointmap(crate::commands::jointmap::JointMapArgs),
    /// Compare the GPU (f32) and the CPU reference (f64) on the same grid; non-zero exit when out
    /// of tolerance.
    #[command(long_about = CHECK_HELP)]
    Check(CheckArgs),
    /// Re-render the figures of a saved map folder without recomputing it.
    Render(crate::commands::render::RenderArgs),
    /// Draw the robot alone at a pose (joint values or platform position).
    #[command(allow_negative_numbers = true)]
    Pose(crate::commands::render::PoseArgs),
    /// Regenerate the gallery (maps, views, trajectory and sweep figures) into --out.
    Demo(crate::commands::demo::DemoArgs),
    /// Sweep design parameters: many geometries per GPU dispatch, a results table and the best design.
    Sweep(crate::commands::sweep::SweepArgs),
    /// Merge the shards of a sharded sweep into the outputs a single run would write.
    SweepMerge(crate::commands::sweep::SweepMergeArgs),
    /// Plan a moveL/moveJ trajectory through waypoints and check every sample against the robot.
    #[command(long_about = FRAME_HELP)]
    Traj(crate::commands::traj::TrajArgs),
}

const MAP_HELP: &str = "Map the workspace on a regular grid (x fastest, then y, then z). \
Frame: origin at the centre of the base plane, z points DOWN, mm. Writes summary.json, layers.csv, \
workspace.vti (ParaView) and one .npy per array (NumPy, shape (nz, ny, nx)) into --out. \
A sample is reachable when every leg has a real IK root inside [stroke_min, stroke_max], the \
ball-joint cone holds (when set) and the platform is in the home assembly mode.";

const CHECK_HELP: &str = "Evaluate the same grid on the GPU (f32) and with the f64 reference, \
sample by sample. A class (reachable/unreachable) mismatch is allowed only inside the boundary \
band: where moving the point by --band-mm along any axis changes its f64 class. Where both are \
reachable: |Δq| <= --tol-q mm (default 1e-3), |Δlci| <= --tol-lci (default 1e-3), \
|Δσ|/σmax <= --tol-sigma (default 1e-3), compared only where t1 >= --near-type1 (the Jacobian \
rows scale as 1/t1, so f32 error grows without bound toward a type-1 singularity; those samples \
are counted and reported separately). Exit code 1 when out of tolerance.";

/// Comma-separated numbers that may start with '-'.
fn parse_list(text: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .map(|item| {
            item.trim()
                .parse::<f64>()
                .map_err(|_| format!("'{item}' is not a number"))
        })
        .collect()
}

/// `--box x0,x1,y0,y1,z0,z1` in mm.
pub fn parse_box(text: &str) -> Result<[f64; 6], String> {
    let values = parse_list(text)?;
    values.try_into().map_err(|values: Vec<f64>| {
        format!(
            "expected 6 values x0,x1,y0,y1,z0,z1 (mm), got {}",
            values.len()
        )
    })
}

#[derive(Debug, Args)]
pub struct AdapterArg {
    /// Use the GPU adapter whose name contains NAME (case-insensitive); default: WGPU_ADAPTER_NAME,
    /// else wgpu's choice. WGPU_BACKEND=vulkan|gl limits the backends searched.
    #[arg(long)]
    pub adapter: Option<String>,
}

#[derive(Debug, Args)]
pub struct InfoArgs {
    #[command(flatten)]
    pub adapter: AdapterArg,
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct MapArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Grid step in mm (the same on x, y and z).
    #[arg(long, default_value_t = 2.0)]
    pub step: f64,
    /// Grid box x0,x1,y0,y1,z0,z1 in mm; default: derived from the geometry (it contains every
    /// reachable point), centred on the z axis and snapped to the step.
    #[arg(long = "box", value_parser = parse_box, allow_hyphen_values = true)]
    pub bounds: Option<[f64; 6]>,
    #[arg(long, value_enum, default_value = "auto")]
    pub backend: crate::workspace::Backend,
    #[command(flatten)]
    pub adapter: AdapterArg,
    /// Also report the tallest centred cylinder of this diameter (mm). igus-delta-360 defaults
    /// to 360, its advertised working diameter.
    #[arg(long)]
    pub cylinder_diameter: Option<f64>,
    /// Output folder; default deltaspace-out/<robot>.
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Print the summary as JSON (also quiets the progress bar).
    #[arg(long)]
    pub json: bool,
    /// Skip the PNG figures (slice_xy, slice_xz, slice_yz, view3d).
    #[arg(long)]
    pub no_render: bool,
    #[command(flatten)]
    pub render: crate::commands::render::FigureArgs,
    /// Keep only per-layer reductions: no per-sample arrays, no .vti/.npy.
    #[arg(long, conflicts_with = "roundtrip")]
    pub summary_only: bool,
    /// For every reachable sample run FK on its IK joints (on the map's backend: f32 on the
    /// GPU) and record |FK(IK(p)) − p| as the array `roundtrip_mm` and the summary's
    /// `roundtrip` (max, 99.9th percentile, split near singularities and far from the axis).
    #[arg(long)]
    pub roundtrip: bool,
    /// A reachable sample with t1 = min |ρ̂·w| below this counts as near a type-1 singularity.
    #[arg(long, default_value_t = 0.1)]
    pub near_type1: f64,
    /// A reachable sample with t2 = |det[ρ̂₁ ρ̂₂ ρ̂₃]| below this counts as near type 2.
    #[arg(long, default_value_t = 0.1)]
    pub near_type2: f64,
    /// Refuse a full map whose arrays need more host memory than this (MiB).
    #[arg(long, default_value_t = 4096)]
    pub max_memory_mib: u64,
}

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct CheckArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// About this many grid samples over the default box (sets the step).
    #[arg(long, default_value_t = 1_000_000)]
    pub samples: u64,
    /// Grid step in mm; overrides --samples.
    #[arg(long)]
    pub step: Option<f64>,
    #[command(flatten)]
    pub adapter: AdapterArg,
    /// Boundary band half-width, mm.
    #[arg(long, default_value_t = 0.01)]
    pub band_mm: f64,
    /// Largest allowed |Δq|, mm.
    #[arg(long, default_value_t = 1e-3)]
    pub tol_q: f64,
    /// Largest allowed |Δlci|.
    #[arg(long, default_value_t = 1e-3)]
    pub tol_lci: f64,
    /// Largest allowed |Δσ| / σmax (σmax and σmin).
    #[arg(long, default_value_t = 1e-3)]
    pub tol_sigma: f64,
    /// Metrics are compared where t1 >= this.
    #[arg(long, default_value_t = 0.1)]
    pub near_type1: f64,
    /// Also cross-check the FK route: a joint map over the same box and step (coverage,
    /// fk_outside_ik, which must be 0) and GPU FK against the f64 reference per triple.
    #[arg(long)]
    pub fk: bool,
    /// Joint values per rail for --fk (N³ triples).
    #[arg(long, default_value_t = 128)]
    pub fk_steps: u32,
    /// Largest allowed |Δp| of GPU FK where t2 >= 0.1, mm (--fk).
    #[arg(long, default_value_t = 2e-3)]
    pub tol_fk: f64,
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct RobotsArgs {
    /// A preset name (igus-delta-360, kossel-mini).
    pub name: Option<String>,
}

#[derive(Debug, Args)]
pub struct RobotArg {
    /// A preset name (igus-delta-360, kossel-mini) or a path to a robot TOML file.
    #[arg(long, default_value = "igus-delta-360")]
    pub robot: String,
}

#[derive(Debug, Args)]
pub struct BatchArgs {
    /// Batch mode: a CSV file with a header ('-' = stdin). One output row per input row.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Where batch results go ('-' = stdout, the default). Written atomically.
    #[arg(long, requires = "input")]
    pub output: Option<PathBuf>,
    /// Print machine-readable JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct IkArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Platform position x y z in mm (z down from the base plane). Batch input columns: x,y,z.
    #[arg(num_args = 3, value_names = ["X", "Y", "Z"], required_unless_present = "input", conflicts_with = "input")]
    pub point: Vec<f64>,
    #[command(flatten)]
    pub batch: BatchArgs,
}

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct FkArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Carriage travel q1 q2 q3 in mm along each rail. Batch input columns: q1,q2,q3.
    #[arg(num_args = 3, value_names = ["Q1", "Q2", "Q3"], required_unless_present = "input", conflicts_with = "input")]
    pub joints: Vec<f64>,
    #[command(flatten)]
    pub batch: BatchArgs,
}
