//! Every WGSL kernel parses and validates with naga (no GPU needed), and every struct shared
//! with WGSL has the same size and member offsets on both sides, read from naga's own layout.

use deltaspace_gpu::shaders;
use deltaspace_gpu::{GridParams, LayerAccum, RobotParams, SweepGridParams};
use deltaspace_map::SampleRecord;
use std::mem::{offset_of, size_of};

fn parse(name: &str, source: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|err| panic!("{name}: {}", err.emit_to_string(source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .unwrap_or_else(|err| panic!("{name}: {}", err.emit_to_string(source)));
    module
}

/// (span, [(member, offset)]) of WGSL struct `name`.
fn layout(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
    for (_, ty) in module.types.iter() {
        if ty.name.as_deref() == Some(name) {
            if let naga::TypeInner::Struct { members, span } = &ty.inner {
                let members = members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                    .collect();
                return (*span, members);
            }
        }
    }
    panic!("no struct {name} in the shader");
}

fn assert_layout(module: &naga::Module, wgsl: &str, rust_size: usize, rust: &[(&str, usize)]) {
    let (span, members) = layout(module, wgsl);
    assert_eq!(
        span as usize, rust_size,
        "{wgsl}: WGSL size {span} vs Rust {rust_size}"
    );
    for (name, offset) in rust {
        let wgsl_offset = members
            .iter()
            .find(|(member, _)| member == name)
            .unwrap_or_else(|| panic!("{wgsl} has no member {name}: {members:?}"))
            .1;
        assert_eq!(wgsl_offset as usize, *offset, "{wgsl}.{name}");
    }
}

#[test]
fn every_kernel_validates() {
    for (name, source) in shaders::all_kernels() {
        parse(name, &source);
    }
}

#[test]
fn a_broken_shader_is_caught() {
    let broken = shaders::compose("fn broken() -> f32 { return undefined_name; }");
    assert!(naga::front::wgsl::parse_str(&broken).is_err());
    let mistyped = shaders::compose("fn mistyped(r: Robot) -> u32 { return r.rod_length; }");
    let parsed = naga::front::wgsl::parse_str(&mistyped);
    let invalid = match parsed {
        Err(_) => true,
        Ok(module) => naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .is_err(),
    };
    assert!(invalid, "returning an f32 as u32 must not validate");
}

#[test]
fn robot_params_layout_matches_wgsl() {
    let module = parse("workspace", &shaders::compose(shaders::WORKSPACE));
    assert_layout(
        &module,
        "Robot",
        size_of::<RobotParams>(),
        &[
            ("radial", offset_of!(RobotParams, radial)),
            ("rail", offset_of!(RobotParams, rail)),
            ("home_dir", offset_of!(RobotParams, home_dir)),
            ("pivot_offset", offset_of!(RobotParams, pivot_offset)),
            ("rod_length", offset_of!(RobotParams, rod_length)),
            ("stroke_min", offset_of!(RobotParams, stroke_min)),
            ("stroke_max", offset_of!(RobotParams, stroke_max)),
            ("cone_limit_deg", offset_of!(RobotParams, cone_limit_deg)),
            ("cone_cos", offset_of!(RobotParams, cone_cos)),
        ],
    );
    assert_eq!(size_of::<RobotParams>(), 176);
}

#[test]
fn grid_params_layout_matches_wgsl() {
    let module = parse("workspace", &shaders::compose(shaders::WORKSPACE));
    assert_layout(
        &module,
        "Grid",
        size_of::<GridParams>(),
        &[
            ("origin", offset_of!(GridParams, origin)),
            ("step", offset_of!(GridParams, step)),
            ("nx", offset_of!(GridParams, nx)),
            ("ny", offset_of!(GridParams, ny)),
            ("z_begin", offset_of!(GridParams, z_begin)),
            ("near_type1", offset_of!(GridParams, near_type1)),
            ("near_type2", offset_of!(GridParams, near_type2)),
        ],
    );
    assert_eq!(size_of::<GridParams>(), 48);
}

/// The sweep kernel's grid, and its `robots` array, whose stride is the Rust struct's size.
#[test]
fn sweep_grid_params_layout_matches_wgsl() {
    let module = parse("sweep", &shaders::compose(deltaspace_gpu::SUMMARY_SOURCE));
    assert_layout(
        &module,
        "SweepGrid",
        size_of::<SweepGridParams>(),
        &[
            ("origin", offset_of!(SweepGridParams, origin)),
            ("step", offset_of!(SweepGridParams, step)),
            ("nx", offset_of!(SweepGridParams, nx)),
            ("ny", offset_of!(SweepGridParams, ny)),
            ("nz", offset_of!(SweepGridParams, nz)),
            ("z_begin", offset_of!(SweepGridParams, z_begin)),
            ("group_begin", offset_of!(SweepGridParams, group_begin)),
            ("design_begin", offset_of!(SweepGridParams, design_begin)),
            ("tiles_x", offset_of!(SweepGridParams, tiles_x)),
            ("near_type1", offset_of!(SweepGridParams, near_type1)),
            ("near_type2", offset_of!(SweepGridParams, near_type2)),
            ("layer_base", offset_of!(SweepGridParams, layer_base)),
            ("layer_count", offset_of!(SweepGridParams, layer_count)),
        ],
    );
    let (robot_span, _) = layout(&module, "Robot");
    assert_eq!(robot_span as usize, size_of::<RobotParams>());
}

#[test]
fn sample_and_layer_records_match_wgsl() {
    let module = parse("workspace", &shaders::compose(shaders::WORKSPACE));
    assert_layout(
        &module,
        "SampleRecord",
        size_of::<SampleRecord>(),
        &[
            ("q0", offset_of!(SampleRecord, q)),
            ("q1", offset_of!(SampleRecord, q) + 4),
            ("q2", offset_of!(SampleRecord, q) + 8),
            ("reasons", offset_of!(SampleRecord, reasons)),
            ("lci", offset_of!(SampleRecord, lci)),
            ("sigma_max", offset_of!(SampleRecord, sigma_max)),
            ("sigma_min", offset_of!(SampleRecord, sigma_min)),
            ("t1", offset_of!(SampleRecord, t1)),
            ("t2", offset_of!(SampleRecord, t2)),
            ("ball_joint_deg", offset_of!(SampleRecord, ball_joint_deg)),
            ("roundtrip_mm", offset_of!(SampleRecord, roundtrip_mm)),
        ],
    );
    // LayerAccum is kinematics.wgsl's: the same layout in both map kernels' modules.
    let sweep = parse("sweep", &shaders::compose(deltaspace_gpu::SUMMARY_SOURCE));
    for module in [&module, &sweep] {
        assert_layout(
            module,
            "LayerAccum",
            size_of::<LayerAccum>(),
            &[
                ("reachable", offset_of!(LayerAccum, reachable)),
                (
                    "min_unreachable_r2_inv",
                    offset_of!(LayerAccum, min_unreachable_r2_inv),
                ),
                ("lci_lo", offset_of!(LayerAccum, lci_lo)),
                ("lci_hi", offset_of!(LayerAccum, lci_hi)),
                ("near_type1", offset_of!(LayerAccum, near_type1)),
                ("near_type2", offset_of!(LayerAccum, near_type2)),
                (
                    "ball_joint_limited",
                    offset_of!(LayerAccum, ball_joint_limited),
                ),
                ("assembly_mode", offset_of!(LayerAccum, assembly_mode)),
                ("evaluated", offset_of!(LayerAccum, evaluated)),
            ],
        );
    }
}

/// The reason bits the kernel uses are the reference's.
#[test]
fn reason_constants_match_the_reference() {
    use deltaspace_model::*;
    let source = shaders::KINEMATICS;
    let constant = |name: &str| -> u32 {
        let line = source
            .lines()
            .find(|line| line.starts_with(&format!("const {name}: u32 = ")))
            .unwrap_or_else(|| panic!("no const {name}"));
        line.split('=')
            .nth(1)
            .unwrap()
            .trim()
            .trim_end_matches(';')
            .trim_end_matches('u')
            .parse()
            .unwrap()
    };
    assert_eq!(constant("REASON_NO_SOLUTION"), REASON_NO_SOLUTION);
    assert_eq!(constant("REASON_BELOW_STROKE"), REASON_BELOW_STROKE);
    assert_eq!(constant("REASON_ABOVE_STROKE"), REASON_ABOVE_STROKE);
    assert_eq!(constant("REASON_BALL_JOINT"), REASON_BALL_JOINT);
    assert_eq!(
        constant("REASON_ASSEMBLY_MODE_BIT"),
        REASON_ASSEMBLY_MODE_BIT as u32
    );
    let ball: u16 = (0..3)
        .map(|leg| reason_bit(leg, REASON_BALL_JOINT))
        .fold(0, |a, b| a | b);
    assert_eq!(constant("BALL_JOINT_BITS"), ball as u32);
}
