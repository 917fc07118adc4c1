//! The WGSL sources: parts written once (shaders/*.wgsl, and the contract's parts written
//! from the map layer's tables) and the kernels that import them. A line `#import NAME`
//! stands for part NAME and everything it imports, each part included once, before the
//! importing text; `kinematics`, `dynamics` and `motion` are the robot's architecture's parts. `cargo
//! test` validates every composed kernel with naga.

use deltaspace_model::Architecture;

use crate::contract_wgsl;

const SVD: &str = include_str!("../../../shaders/svd.wgsl");
const EVALUATE: &str = include_str!("../../../shaders/evaluate.wgsl");
const SPHERES: &str = include_str!("../../../shaders/spheres.wgsl");
const KINEMATICS_LINEAR: &str = include_str!("../../../shaders/kinematics_linear.wgsl");
const KINEMATICS_ROTARY: &str = include_str!("../../../shaders/kinematics_rotary.wgsl");
const DYNAMICS_LINEAR: &str = include_str!("../../../shaders/dynamics_linear.wgsl");
const DYNAMICS_ROTARY: &str = include_str!("../../../shaders/dynamics_rotary.wgsl");
const DYNAMICS_WORST: &str = include_str!("../../../shaders/dynamics_worst.wgsl");
const DYNAMICS_MOTION: &str = include_str!("../../../shaders/dynamics_motion.wgsl");
const RODS: &str = include_str!("../../../shaders/rods.wgsl");
const MOTION_LINEAR: &str = include_str!("../../../shaders/motion_linear.wgsl");
const MOTION_ROTARY: &str = include_str!("../../../shaders/motion_rotary.wgsl");
const MAP_GRID: &str = include_str!("../../../shaders/map_grid.wgsl");
const FLOOR: &str = include_str!("../../../shaders/floor.wgsl");
const MAP_RECORDS: &str = include_str!("../../../shaders/map_records.wgsl");
const MAP_SUMMARY: &str = include_str!("../../../shaders/map_summary.wgsl");
const JOINT_FORWARD: &str = include_str!("../../../shaders/joint_forward.wgsl");
const CEILING: &str = include_str!("../../../shaders/ceiling.wgsl");
const SIMULATE: &str = include_str!("../../../shaders/simulate.wgsl");
const RENDER_COMMON: &str = include_str!("../../../shaders/render_common.wgsl");
const RENDER_SLICE: &str = include_str!("../../../shaders/render_slice.wgsl");
const RENDER_SHAPES: &str = include_str!("../../../shaders/render_shapes.wgsl");
const RENDER_VIEW3D: &str = include_str!("../../../shaders/render_view3d.wgsl");

/// Samples per workgroup of the records kernel.
pub const RECORDS_WORKGROUP: u64 = 256;
/// Joint triples per workgroup of the joint kernel.
pub const FORWARD_WORKGROUP: u64 = 256;
/// Chained steps of one invocation of the bench's compute ceiling.
pub const CEILING_ITERATIONS: u64 = 1024;
/// Integration steps one dispatch of the simulation kernel runs per lane (the last
/// dispatch's lanes break out after the final step).
pub const SIMULATE_CHUNK_STEPS: u64 = 128;
/// A simulation lane's status as the kernel writes it (its `STOP_*` constants).
pub const STOP_RUNNING: u32 = 0;
pub const STOP_DONE: u32 = 1;
pub const STOP_LEFT_WORKSPACE: u32 = 2;
pub const STOP_NEAR_TYPE_TWO: u32 = 3;
pub const STOP_DYNAMICS: u32 = 4;
/// The simulation kernel's controller codes (its `CONTROLLER_*` constants).
pub const CONTROLLER_PD_GRAVITY: u32 = 0;
pub const CONTROLLER_COMPUTED_EFFORT: u32 = 1;
pub const CONTROLLER_NONE: u32 = 2;

/// The source of part `name` for `architecture`, if there is one.
fn part(name: &str, architecture: Architecture) -> Option<String> {
    Some(match name {
        "constants" => contract_wgsl::constants(),
        "sample" => contract_wgsl::sample(),
        "record" => contract_wgsl::record(),
        "reductions" => contract_wgsl::reductions(),
        "dynamics_record" => contract_wgsl::dynamics_record(),
        "dynamics_reductions" => contract_wgsl::dynamics_reductions(),
        "svd" => SVD.into(),
        "evaluate" => EVALUATE.into(),
        "spheres" => SPHERES.into(),
        "kinematics" => match architecture {
            Architecture::LinearDelta => KINEMATICS_LINEAR.into(),
            Architecture::RotaryDelta => KINEMATICS_ROTARY.into(),
        },
        "dynamics" => match architecture {
            Architecture::LinearDelta => DYNAMICS_LINEAR.into(),
            Architecture::RotaryDelta => DYNAMICS_ROTARY.into(),
        },
        "dynamics_worst" => DYNAMICS_WORST.into(),
        "rods" => RODS.into(),
        "motion" => match architecture {
            Architecture::LinearDelta => MOTION_LINEAR.into(),
            Architecture::RotaryDelta => MOTION_ROTARY.into(),
        },
        "dynamics_motion" => DYNAMICS_MOTION.into(),
        "map_grid" => MAP_GRID.into(),
        "floor" => FLOOR.into(),
        "render_common" => RENDER_COMMON.into(),
        "render_shapes" => RENDER_SHAPES.into(),
        _ => return None,
    })
}

/// Why a source cannot be composed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ImportError {
    Unknown { part: String, by: String },
    Cycle { part: String },
}

/// `source` with every `#import` resolved: the imported parts (depth first, each once) and
/// then the source's own lines. `constants` are written first as `const NAME: u32 = V;`.
pub fn compose(
    name: &str,
    source: &str,
    architecture: Architecture,
    constants: &[(&str, u32)],
) -> Result<String, ImportError> {
    let mut out = contract_wgsl::u32_constants(constants);
    let mut included = Vec::new();
    let mut open = vec![name.to_string()];
    include(
        source,
        name,
        architecture,
        &mut out,
        &mut included,
        &mut open,
    )?;
    Ok(out)
}

fn include(
    source: &str,
    name: &str,
    architecture: Architecture,
    out: &mut String,
    included: &mut Vec<String>,
    open: &mut Vec<String>,
) -> Result<(), ImportError> {
    let mut body = String::new();
    for line in source.lines() {
        let Some(import) = line.trim().strip_prefix("#import ") else {
            body.push_str(line);
            body.push('\n');
            continue;
        };
        let import = import.trim();
        if open.iter().any(|part| part == import) {
            return Err(ImportError::Cycle {
                part: import.to_string(),
            });
        }
        if included.iter().any(|part| part == import) {
            continue;
        }
        let text = part(import, architecture).ok_or_else(|| ImportError::Unknown {
            part: import.to_string(),
            by: name.to_string(),
        })?;
        open.push(import.to_string());
        include(&text, import, architecture, out, included, open)?;
        open.pop();
        included.push(import.to_string());
    }
    out.push_str(&body);
    Ok(())
}

/// The crate's compute kernels, which [`super::GpuContext::compute_module`] builds without
/// forced loop bounding: only these sources can reach it, and the test below reviews their
/// loops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ComputeKernel {
    /// A full map: every sample's values (records_kernel.rs), written a u32 at a time.
    Records,
    /// The same with a u64 a store (a device with 64-bit integers, `GpuContext::int64`).
    RecordsWide,
    /// Per-layer reductions only, of one design or many (summary_kernel.rs).
    Summary,
    /// FK over a joint grid (forward_kernel.rs).
    Forward,
    /// The bench's compute ceiling (ceiling.rs).
    Ceiling,
    /// The closed-loop simulation batch, one lane per invocation (simulate_kernel.rs).
    Simulate,
}

impl ComputeKernel {
    #[cfg(test)]
    pub const ALL: [ComputeKernel; 6] = [
        Self::Records,
        Self::RecordsWide,
        Self::Summary,
        Self::Forward,
        Self::Ceiling,
        Self::Simulate,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Self::Records => "map_records",
            Self::RecordsWide => "map_records (u64 stores)",
            Self::Summary => "map_summary",
            Self::Forward => "joint_forward",
            Self::Ceiling => "ceiling",
            Self::Simulate => "simulate",
        }
    }

    /// The kernel's source for `architecture` (every kernel is built for every
    /// architecture), its host constants written in front.
    pub fn source(self, architecture: Architecture) -> String {
        let simulate = [
            ("CHUNK_STEPS", SIMULATE_CHUNK_STEPS as u32),
            ("STOP_RUNNING", STOP_RUNNING),
            ("STOP_DONE", STOP_DONE),
            ("STOP_LEFT_WORKSPACE", STOP_LEFT_WORKSPACE),
            ("STOP_NEAR_TYPE_TWO", STOP_NEAR_TYPE_TWO),
            ("STOP_DYNAMICS", STOP_DYNAMICS),
            ("CONTROLLER_PD_GRAVITY", CONTROLLER_PD_GRAVITY),
            ("CONTROLLER_COMPUTED_EFFORT", CONTROLLER_COMPUTED_EFFORT),
            ("CONTROLLER_NONE", CONTROLLER_NONE),
        ];
        let records = |wide| contract_wgsl::record_store(wide) + MAP_RECORDS;
        let (text, constants): (String, &[(&str, u32)]) = match self {
            Self::Records => (records(false), &[("WORKGROUP", RECORDS_WORKGROUP as u32)]),
            Self::RecordsWide => (records(true), &[("WORKGROUP", RECORDS_WORKGROUP as u32)]),
            Self::Summary => (MAP_SUMMARY.into(), &[]),
            Self::Forward => (
                JOINT_FORWARD.into(),
                &[("WORKGROUP", FORWARD_WORKGROUP as u32)],
            ),
            Self::Ceiling => (CEILING.into(), &[("ITERATIONS", CEILING_ITERATIONS as u32)]),
            Self::Simulate => (SIMULATE.into(), &simulate),
        };
        compose(self.name(), &text, architecture, constants).unwrap_or_else(|err| {
            panic!(
                "{}: the crate's own WGSL does not compose: {err:?}",
                self.name()
            )
        })
    }
}

/// The figure shaders' sources: the slice and the 3D view.
pub fn render_sources() -> [(&'static str, String); 2] {
    let compose = |name, text| {
        compose(name, text, Architecture::LinearDelta, &[])
            .unwrap_or_else(|err| panic!("{name}: the crate's own WGSL does not compose: {err:?}"))
    };
    [
        ("render_slice", compose("render_slice", RENDER_SLICE)),
        ("render_view3d", compose("render_view3d", RENDER_VIEW3D)),
    ]
}

/// The rotary twin's test kernel (shaders/rotary_probe.wgsl; its host is
/// rotary_twin_tests/probe.rs).
#[cfg(test)]
pub fn rotary_probe_source() -> String {
    const ROTARY_PROBE: &str = include_str!("../../../shaders/rotary_probe.wgsl");
    compose("rotary_probe", ROTARY_PROBE, Architecture::RotaryDelta, &[]).unwrap_or_else(|err| {
        panic!("rotary_probe: the crate's own WGSL does not compose: {err:?}")
    })
}

#[cfg(test)]
/// Every kernel the crate builds, by name, for every architecture, and the rotary twin's
/// test kernel (for validation).
pub fn all_kernels() -> Vec<(String, String)> {
    let mut kernels: Vec<(String, String)> = Architecture::ALL
        .iter()
        .flat_map(|&architecture| {
            ComputeKernel::ALL.iter().map(move |kernel| {
                (
                    format!("{} ({architecture:?})", kernel.name()),
                    kernel.source(architecture),
                )
            })
        })
        .collect();
    kernels.extend(render_sources().map(|(name, source)| (name.to_string(), source)));
    kernels.push(("rotary_probe".to_string(), rotary_probe_source()));
    kernels
}

#[cfg(test)]
mod tests;
