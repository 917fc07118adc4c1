//! Every kernel composes and validates with naga (no GPU needed), the import step resolves
//! parts once and refuses unknown ones and cycles, the compute kernels' loops are all
//! reviewed, and every struct shared with WGSL has the same size and member offsets on both
//! sides, read from naga's own layout.

use std::mem::{offset_of, size_of};

use deltaspace_map::contract::{
    DynamicsRecord, LayerOp, ACCUM_WORDS, DYNAMICS, LAYER_REDUCTIONS, METRICS,
};
use deltaspace_map::jointmap::FkRecord;
use deltaspace_model::Architecture;

use super::{
    all_kernels, compose, render_sources, rotary_probe_source, ComputeKernel, ImportError,
};
use crate::forward_kernel::JointGridParams;
use crate::params::{DynamicsParams, LayerAccum, MapGridParams, RobotParams};
use crate::render::robot::Primitive;
use crate::render::shaders::Colours;
use crate::render::slice::SliceParams;
use crate::render::view3d::ViewParams;
use crate::rotary_params::RotaryRobotParams;

fn validate(name: &str, source: &str) -> Result<naga::Module, String> {
    validate_with(name, source, naga::valid::Capabilities::empty())
}

/// The capabilities a kernel's device must have: 64-bit integers for the records kernel's
/// wide stores only (`GpuContext::int64`), none for every other.
fn capabilities(kernel_name: &str) -> naga::valid::Capabilities {
    if kernel_name.starts_with(ComputeKernel::RecordsWide.name()) {
        naga::valid::Capabilities::SHADER_INT64
    } else {
        naga::valid::Capabilities::empty()
    }
}

fn validate_with(
    name: &str,
    source: &str,
    capabilities: naga::valid::Capabilities,
) -> Result<naga::Module, String> {
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|err| format!("{name}: {}", err.emit_to_string(source)))?;
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), capabilities)
        .validate(&module)
        .map_err(|err| format!("{name}: {}", err.emit_to_string(source)))?;
    Ok(module)
}

fn kernel(kernel: ComputeKernel) -> naga::Module {
    let source = kernel.source(Architecture::LinearDelta);
    validate_with(kernel.name(), &source, capabilities(kernel.name()))
        .unwrap_or_else(|err| panic!("{err}"))
}

/// (span, [(member, offset)]) of WGSL struct `name`.
fn layout(module: &naga::Module, name: &str) -> (usize, Vec<(String, usize)>) {
    module
        .types
        .iter()
        .find_map(|(_, ty)| match (&ty.name, &ty.inner) {
            (Some(found), naga::TypeInner::Struct { members, span }) if found == name => Some((
                *span as usize,
                members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize))
                    .collect(),
            )),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no struct {name} in the shader"))
}

/// `(name, offset)` of each listed field of a Rust struct, for [`assert_layout`]: the WGSL
/// struct names its members as the Rust one does.
macro_rules! offsets {
    ($ty:ty: $($field:ident),+) => {
        [$((stringify!($field), offset_of!($ty, $field))),+]
    };
}

/// Every member named in `rust` is at the same offset on both sides, and the sizes agree.
fn assert_layout(module: &naga::Module, wgsl: &str, rust_size: usize, rust: &[(&str, usize)]) {
    let (span, members) = layout(module, wgsl);
    assert_eq!(
        span, rust_size,
        "{wgsl}: WGSL size {span} vs Rust {rust_size}"
    );
    for (name, offset) in rust {
        let found = members
            .iter()
            .find(|(member, _)| member == name)
            .map(|m| m.1);
        assert_eq!(found, Some(*offset), "{wgsl}.{name} in {members:?}");
    }
}

#[test]
fn every_kernel_validates() {
    for (name, source) in all_kernels() {
        validate_with(&name, &source, capabilities(&name)).unwrap_or_else(|err| panic!("{err}"));
    }
}

/// The wide records kernel needs 64-bit integers (a device without them gets the other one,
/// which validates without: `every_kernel_validates`).
#[test]
fn only_the_wide_records_kernel_needs_64_bit_integers() {
    let wide = ComputeKernel::RecordsWide.source(Architecture::LinearDelta);
    assert!(validate("wide", &wide).is_err());
    assert!(capabilities(&format!(
        "{} (LinearDelta)",
        ComputeKernel::RecordsWide.name()
    ))
    .contains(naga::valid::Capabilities::SHADER_INT64));
    assert!(capabilities(ComputeKernel::Records.name()).is_empty());
}

#[test]
fn a_broken_shader_is_caught() {
    let compose = |text: &str| compose("t", text, Architecture::LinearDelta, &[]).unwrap();
    let broken = compose("#import kinematics\nfn broken() -> f32 { return undefined_name; }");
    assert!(validate("broken", &broken).is_err());
    let mistyped =
        compose("#import kinematics\nfn mistyped(r: Robot) -> u32 { return r.rod_length; }");
    assert!(
        validate("mistyped", &mistyped).is_err(),
        "returning an f32 as u32 must not validate"
    );
}

#[test]
fn imports_resolve_each_part_once_in_dependency_order() {
    let source = compose(
        "t",
        "#import kinematics\n#import svd\n#import kinematics\nfn own() {}\n",
        Architecture::LinearDelta,
        &[("N", 7)],
    )
    .unwrap();
    assert!(source.starts_with("const N: u32 = 7u;\n"), "{source}");
    assert_eq!(source.matches("fn jacobi_pair(").count(), 1);
    assert_eq!(source.matches("struct Robot {").count(), 1);
    assert_eq!(source.matches("const BALL_JOINT_BITS").count(), 1);
    let svd = source.find("fn jacobi_pair(").unwrap();
    let kinematics = source.find("struct Robot {").unwrap();
    assert!(svd < kinematics && kinematics < source.find("fn own()").unwrap());
    assert!(!source.contains("#import"));
    assert_eq!(
        compose("t", "#import nowhere\n", Architecture::LinearDelta, &[]),
        Err(ImportError::Unknown {
            part: "nowhere".into(),
            by: "t".into()
        })
    );
    assert_eq!(
        compose(
            "kinematics",
            "#import kinematics\n",
            Architecture::LinearDelta,
            &[]
        ),
        Err(ImportError::Cycle {
            part: "kinematics".into()
        })
    );
}

/// Each kernel receives only what it imports: the joint kernel no reductions, the ceiling
/// nothing.
#[test]
fn kernels_receive_only_the_parts_they_import() {
    let source = |k: ComputeKernel| k.source(Architecture::LinearDelta);
    assert!(!source(ComputeKernel::Forward).contains("struct LayerAccum"));
    assert!(!source(ComputeKernel::Forward).contains("var<workgroup> wg_reachable"));
    assert!(!source(ComputeKernel::Ceiling).contains("struct Robot"));
    assert!(!source(ComputeKernel::Summary).contains("struct SampleRecord"));
    for kernel in [ComputeKernel::Records, ComputeKernel::Summary] {
        assert_eq!(source(kernel).matches("fn flush_layer(").count(), 1);
    }
}

/// Every loop header of the compute kernels, each reviewed to have a constant trip count
/// (the safety condition of `GpuContext::compute_module`). A new loop fails this test until
/// it is reviewed and listed here.
const REVIEWED_LOOPS: &[&str] = &[
    "for (var sweep = 0u; sweep < SVD_SWEEPS; sweep++) {",
    "for (var leg = 0u; leg < 3u; leg++) {",
    "for (var k = 0u; k < 3u; k++) {",
    "for (var row = 0u; row < ROWS_PER_LANE; row++) {",
    "for (var k = 0u; k < TILES_PER_GROUP; k++) {",
    "for (var row = 0u; row < ROWS / 2u; row++) {",
    "for (var i = 0u; i < ITERATIONS; i++) {",
    "for (var k = 0u; k < CHUNK_STEPS; k++) {",
    "for (var k = 0u; k < 8u; k++) {",
];

/// Lines of `source` with a loop that is not a reviewed constant-count `for`.
fn unreviewed_loops(source: &str) -> Vec<String> {
    source
        .lines()
        .map(|line| line.split("//").next().unwrap_or("").trim())
        .filter(|code| {
            let words: Vec<&str> = code
                .split(|c: char| !c.is_alphanumeric() && c != '_')
                .collect();
            let is_loop = ["for", "loop", "while"].iter().any(|k| words.contains(k));
            is_loop && !REVIEWED_LOOPS.contains(code)
        })
        .map(str::to_string)
        .collect()
}

#[test]
fn compute_kernels_have_only_reviewed_constant_loops() {
    for &architecture in &Architecture::ALL {
        for kernel in ComputeKernel::ALL {
            let source = kernel.source(architecture);
            let name = kernel.name();
            assert_eq!(unreviewed_loops(&source), Vec::<String>::new(), "{name}");
            assert!(source.contains("for (var"), "{name}: the scan saw no loop");
        }
    }
}

/// The scan catches an unlisted `for`, a `loop` and a `while`, and ignores comments.
#[test]
fn unreviewed_loops_are_found() {
    let source = "for (var k = 0u; k < n; k++) {\n  loop {\n while (x) {\n// loop\n\
                  for (var leg = 0u; leg < 3u; leg++) {";
    assert_eq!(unreviewed_loops(source).len(), 3);
}

#[test]
fn robot_params_layout_matches_wgsl() {
    for kernel in [
        ComputeKernel::Records,
        ComputeKernel::Summary,
        ComputeKernel::Forward,
    ] {
        assert_layout(
            &self::kernel(kernel),
            "Robot",
            size_of::<RobotParams>(),
            &offsets!(RobotParams: radial, rail, home_dir, pivot_offset, rod_length, stroke_min,
                stroke_max, cone_limit_deg, cone_cos),
        );
    }
    assert_eq!(size_of::<RobotParams>(), 176);
}

/// The rotary twin's robot block, read by its test kernel, and that kernel's records.
#[test]
fn rotary_robot_params_layout_matches_wgsl() {
    use crate::rotary_twin_tests::probe::{RotaryProbeForward, RotaryProbeSample};
    let module =
        validate("rotary_probe", &rotary_probe_source()).unwrap_or_else(|err| panic!("{err}"));
    assert_layout(
        &module,
        "RotaryRobot",
        size_of::<RotaryRobotParams>(),
        &offsets!(RotaryRobotParams: radial, home_dir, home_in_arm, pivot_offset,
            upper_arm_length, rod_length, centre_cos, centre_sin, half_range, cone_limit_deg,
            cone_cos),
    );
    assert_eq!(size_of::<RotaryRobotParams>(), size_of::<RobotParams>());
    assert_layout(
        &module,
        "ProbeSample",
        size_of::<RotaryProbeSample>(),
        &[
            ("q0", offset_of!(RotaryProbeSample, q)),
            ("reasons", offset_of!(RotaryProbeSample, reasons)),
            ("reach_margin", offset_of!(RotaryProbeSample, reach_margin)),
        ],
    );
    assert_layout(
        &module,
        "ProbeForward",
        size_of::<RotaryProbeForward>(),
        &[
            ("x", offset_of!(RotaryProbeForward, p)),
            ("t2", offset_of!(RotaryProbeForward, t2)),
            ("status", offset_of!(RotaryProbeForward, status)),
        ],
    );
}

/// One grid header for both map kernels; the summary kernel's `robots` array strides by the
/// Rust struct's size.
#[test]
fn map_grid_layout_matches_wgsl() {
    for kernel in [ComputeKernel::Records, ComputeKernel::Summary] {
        assert_layout(
            &self::kernel(kernel),
            "MapGrid",
            size_of::<MapGridParams>(),
            &offsets!(MapGridParams: origin, step, nx, ny, nz, z_begin, group_begin, design_begin,
                tiles_x, near_type1, near_type2, layer_base, layer_count, layer_stride,
                design_stride),
        );
    }
}

/// The kernel writes the map layer's columns in the map layer's order: the reason bits, each
/// metric of the contract, then the round trip and the joint values, each behind its
/// pipeline constant. The reason bits, a metric defined everywhere and the joint values are
/// written by `write_class_pair` (every pair), every other metric and the round trip by
/// `write_values_pair` (pairs with a reachable sample; the host writes NaN for them where a
/// sample is not, `copy_samples`), a pair's two words in one `store_pair`. (The GPU against
/// CPU tests compare every column's values; this pins the order and where each column is
/// written.)
#[test]
fn the_kernel_writes_the_contracts_columns_in_order() {
    let part = crate::contract_wgsl::record();
    let values = part
        .find("fn write_values_pair(")
        .unwrap_or_else(|| panic!("no write_values_pair in {part}"));
    let (class, values) = part.split_at(values);
    assert!(class.contains("fn write_class_pair("), "{part}");
    assert!(
        class.contains("store_pair(at, s0.reasons, s1.reasons);"),
        "{part}"
    );
    for (index, metric) in METRICS.iter().enumerate() {
        let name = metric.name;
        let target = format!(
            "store_pair({}u * n + at, bitcast<u32>(s0.{name}), bitcast<u32>(s1.{name}));",
            1 + index,
        );
        let (written, other) = if metric.everywhere {
            (class, values)
        } else {
            (values, class)
        };
        assert!(
            written.contains(&target),
            "no column {} ({target}) in {part}",
            1 + index
        );
        assert!(!other.contains(&target), "{target} twice in {part}");
    }
    let roundtrip = 1 + METRICS.len();
    assert!(
        values.contains(&format!("store_pair({roundtrip}u * n + at,")),
        "{part}"
    );
    assert!(
        class.contains(&format!("({roundtrip}u + u32(ROUNDTRIP)) * n + at")),
        "{part}"
    );
    assert_eq!(deltaspace_map::sample_words(true, true), roundtrip + 4);
    // Both stores write the low word at `word`, as the host reads them.
    let narrow = crate::contract_wgsl::record_store(false);
    assert!(narrow.contains("samples[word] = lo;"), "{narrow}");
    assert!(narrow.contains("samples[word + 1u] = hi;"), "{narrow}");
    let wide = crate::contract_wgsl::record_store(true);
    assert!(
        wide.contains("samples[word >> 1u] = u64(lo) | (u64(hi) << 32u);"),
        "{wide}"
    );
    // The kernels that use them validate.
    let _ = kernel(ComputeKernel::Records);
    let _ = kernel(ComputeKernel::RecordsWide);
}

/// Both map kernels' LayerAccum: one word per reduction (two for a sum), then `evaluated`,
/// as the host decodes it.
#[test]
fn layer_accum_layout_matches_the_contract() {
    let mut names = Vec::new();
    for reduction in LAYER_REDUCTIONS {
        match reduction.op {
            LayerOp::SumReachable { .. } => {
                names.push(format!("{}_lo", reduction.name));
                names.push(format!("{}_hi", reduction.name));
            }
            _ => names.push(reduction.name.to_string()),
        }
    }
    names.push("evaluated".into());
    assert_eq!(names.len(), ACCUM_WORDS);
    let expected: Vec<(&str, usize)> = names
        .iter()
        .enumerate()
        .map(|(i, n)| (n.as_str(), 4 * i))
        .collect();
    for kernel in [ComputeKernel::Records, ComputeKernel::Summary] {
        assert_layout(
            &self::kernel(kernel),
            "LayerAccum",
            size_of::<LayerAccum>(),
            &expected,
        );
    }
}

/// The dynamics parameters and the dynamics record of both map kernels are the host's: the
/// record one f32 per value of the contract's DYNAMICS, in order.
#[test]
fn dynamics_layouts_match_wgsl() {
    for kernel in [ComputeKernel::Records, ComputeKernel::Summary] {
        let module = self::kernel(kernel);
        assert_layout(
            &module,
            "DynamicsParams",
            size_of::<DynamicsParams>(),
            &offsets!(DynamicsParams: platform, pair, actuated, gravity, accel, effort_max),
        );
        let fields: Vec<(&str, usize)> = DYNAMICS
            .iter()
            .enumerate()
            .map(|(index, value)| (value.name, 4 * index))
            .collect();
        assert_layout(
            &module,
            "DynamicsSample",
            size_of::<DynamicsRecord>(),
            &fields,
        );
    }
}

#[test]
fn joint_grid_and_fk_record_layouts_match_wgsl() {
    let module = kernel(ComputeKernel::Forward);
    assert_layout(
        &module,
        "JointGrid",
        size_of::<JointGridParams>(),
        &offsets!(JointGridParams: origin, step, nx, ny, nz, q_min, q_step, n, k_begin, vz_begin,
            vz_end, count_classes, near_type2, q_band),
    );
    assert_layout(
        &module,
        "FkRecord",
        size_of::<FkRecord>(),
        &[
            ("x", offset_of!(FkRecord, p)),
            ("y", offset_of!(FkRecord, p) + 4),
            ("z", offset_of!(FkRecord, p) + 8),
            ("status", offset_of!(FkRecord, status)),
        ],
    );
}

#[test]
fn figure_uniforms_match_wgsl() {
    let [(slice_name, slice), (view_name, view)] = render_sources();
    let slice = validate(slice_name, &slice).unwrap();
    assert_layout(
        &slice,
        "SliceParams",
        size_of::<SliceParams>(),
        &offsets!(SliceParams: texels, value_min, categorical, line_px, unreachable, boundary,
            near_outline),
    );
    assert_layout(
        &slice,
        "Colours",
        size_of::<Colours>(),
        &offsets!(Colours: palette),
    );
    let view = validate(view_name, &view).unwrap();
    assert_layout(
        &view,
        "ViewParams",
        size_of::<ViewParams>(),
        &offsets!(ViewParams: flags, look_at, light, volume_dims, march_max, background, ghost,
            primitive_count, primitives),
    );
    assert_layout(
        &view,
        "Primitive",
        size_of::<Primitive>(),
        &offsets!(Primitive: p2, colour),
    );
}

/// A layout test that cannot fail proves nothing: a shifted member and a wrong size are
/// caught.
#[test]
#[should_panic(expected = "ViewParams.ghost")]
fn a_shifted_member_is_caught() {
    let view = validate("view", &render_sources()[1].1).unwrap();
    assert_layout(
        &view,
        "ViewParams",
        size_of::<ViewParams>(),
        &[("ghost", offset_of!(ViewParams, ghost) + 4)],
    );
}

// The simulation kernel's layouts, per architecture.
mod simulate_layouts;
