//! The WGSL parts that the map layer's contract declares (crates/map/src/contract): written
//! here from its tables, so that the kernels and the host cannot drift apart.
//! - `constants`: the reason bits, the FK status codes and the class counts' indices, the
//!   fixed-point scale;
//! - `record`: `write_class_pair` and `write_values_pair`, a pair of full-map samples' values
//!   column by column (and `record_store`, the records kernel's binding they write);
//! - `reductions`: `LayerAccum`, a lane's `Sums`, the workgroup's sums and the one flush of
//!   both map kernels.

use std::fmt::Write;

use deltaspace_map::contract::{
    Extreme, LayerOp, Threshold, ACCUM_WORDS, DYNAMICS, LAYER_REDUCTIONS, METRICS, SUM_SCALE,
};
use deltaspace_map::jointmap::{
    COUNT_NEAR_TYPE2, COUNT_OUTSIDE_BOX, FK_BALL_JOINT, FK_COUNTS, FK_DEGENERATE,
    FK_NO_INTERSECTION, FK_OK, FK_OTHER_BRANCH,
};
use deltaspace_model::{
    REASON_ABOVE_STROKE, REASON_ASSEMBLY_MODE_BIT, REASON_BALL_JOINT, REASON_BELOW_STROKE,
    REASON_NO_SOLUTION,
};

/// `const NAME: u32 = VALUEu;` lines.
pub fn u32_constants(constants: &[(&str, u32)]) -> String {
    constants
        .iter()
        .map(|(name, value)| format!("const {name}: u32 = {value}u;\n"))
        .collect()
}

/// The `constants` part.
pub fn constants() -> String {
    let ball_joint_bits = (0..3).fold(0, |bits, leg| bits | 1 << (4 * leg + REASON_BALL_JOINT));
    let mut out = String::from(
        "// Written from crates/model (reason bits) and crates/map (FK codes, counts, scale).\n",
    );
    out += &u32_constants(&[
        ("REASON_NO_SOLUTION", REASON_NO_SOLUTION),
        ("REASON_BELOW_STROKE", REASON_BELOW_STROKE),
        ("REASON_ABOVE_STROKE", REASON_ABOVE_STROKE),
        ("REASON_BALL_JOINT", REASON_BALL_JOINT),
        ("REASON_ASSEMBLY_MODE_BIT", REASON_ASSEMBLY_MODE_BIT as u32),
        ("BALL_JOINT_BITS", ball_joint_bits),
        ("FK_OK", FK_OK),
        ("FK_NO_INTERSECTION", FK_NO_INTERSECTION),
        ("FK_DEGENERATE", FK_DEGENERATE),
        ("FK_OTHER_BRANCH", FK_OTHER_BRANCH),
        ("FK_BALL_JOINT", FK_BALL_JOINT),
        ("COUNT_NEAR_TYPE2", COUNT_NEAR_TYPE2 as u32),
        ("COUNT_OUTSIDE_BOX", COUNT_OUTSIDE_BOX as u32),
        ("FK_COUNTS", FK_COUNTS as u32),
    ]);
    let _ = writeln!(out, "const SUM_SCALE: f32 = {SUM_SCALE:.1};");
    out
}

/// The `sample` part: `Sample`, one evaluated sample as every architecture's kinematics part
/// returns it (the joint values, the reason bits, then each metric of [`METRICS`] by name, as
/// the f64 `Sample`), and `reason_bit`. The units are the architecture's (DESIGN §3, §11).
pub fn sample() -> String {
    let mut out = String::from(
        "// Written from crates/map/src/contract (METRICS): one evaluated sample, by name.
         struct Sample {
    // Joint values where the leg has a root, 0 where not.
             q: vec3<f32>,
    reasons: u32,
",
    );
    for metric in METRICS {
        let _ = writeln!(out, "    {}: f32,", metric.name);
    }
    out += "}

fn reason_bit(leg: u32, kind: u32) -> u32 {
    return 1u << (4u * leg + kind);
}
";
    out
}

/// The `record` part: `write_class_pair` and `write_values_pair`, which write a pair of
/// full-map samples' values into the kernel's `samples` words column by column, as the map
/// layer's arrays hold them ([`deltaspace_map::SlabColumns`]): the reason bits, each metric
/// of [`METRICS`], the round trip (pipeline constant ROUNDTRIP) and the joint values (JOINTS,
/// for `check`). A slab is [`deltaspace_map::sample_words`] columns of `n` words, each layer
/// a run of its samples padded to an even count, so that the host copies each column into
/// its array in one pass (`columns::copy_samples`).
///
/// The samples go in pairs of neighbours (words `at` and `at + 1`, `at` even), each column's
/// two words in one store (`store_pair`, [`record_store`]): on llvmpipe each store is a loop
/// over the SIMD lanes, and a 64-bit one writes both words in one trip. `write_class_pair`
/// writes what every sample has: the reason bits, the metrics defined `everywhere` and the
/// joint values; `write_values_pair` the other metrics and the round trip, which only a
/// reachable sample has. The host writes NaN for those where the reason bits are not 0 as it
/// copies, so the words the kernel leaves (or writes for an unreachable sample of a pair
/// whose other one is reachable) are never read.
pub fn record() -> String {
    let mut out = String::from(
        "// Written from crates/map/src/contract: a pair of full-map samples' values, a column
         // of the slab's `n` words each, in the order of the host's arrays.
",
    );
    let _ = writeln!(out, "const NAN_BITS: u32 = {:#x}u;", f32::NAN.to_bits());
    out += "
         // What every sample of the pair at `at` of `n` has: its reason bits, the metrics
         // defined everywhere and the joint values.
         fn write_class_pair(at: u32, n: u32, s0: Sample, s1: Sample) {
             store_pair(at, s0.reasons, s1.reasons);
";
    let column_line = |index: usize| {
        let name = METRICS[index].name;
        format!(
            "store_pair({}u * n + at, bitcast<u32>(s0.{name}), bitcast<u32>(s1.{name}));",
            1 + index,
        )
    };
    for (index, metric) in METRICS.iter().enumerate() {
        if metric.everywhere {
            let _ = writeln!(out, "    {}", column_line(index));
        }
    }
    let next = 1 + METRICS.len();
    let _ = write!(
        out,
        "    if (JOINTS) {{
                 let first = ({next}u + u32(ROUNDTRIP)) * n + at;
                 store_pair(first, bitcast<u32>(s0.q.x), bitcast<u32>(s1.q.x));
                 store_pair(first + n, bitcast<u32>(s0.q.y), bitcast<u32>(s1.q.y));
                 store_pair(first + 2u * n, bitcast<u32>(s0.q.z), bitcast<u32>(s1.q.z));
    }}
}}

         // The rest of the pair at `at` of `n`, one of them reachable (the host writes NaN
         // for these where the reason bits are not 0); a round trip < 0 where FK failed
         // (then NaN).
         fn write_values_pair(at: u32, n: u32, s0: Sample, s1: Sample, roundtrip0: f32,
                              roundtrip1: f32) {{
"
    );
    for (index, metric) in METRICS.iter().enumerate() {
        if !metric.everywhere {
            let _ = writeln!(out, "    {}", column_line(index));
        }
    }
    let _ = write!(
        out,
        "    if (ROUNDTRIP) {{
                 store_pair({next}u * n + at,
                     select(NAN_BITS, bitcast<u32>(roundtrip0), roundtrip0 >= 0.0),
                     select(NAN_BITS, bitcast<u32>(roundtrip1), roundtrip1 >= 0.0));
    }}
}}
"
    );
    debug_assert_eq!(deltaspace_map::sample_words(true, true), next + 4);
    out
}

/// The records kernel's `samples` binding and `store_pair(word, lo, hi)`, which writes words
/// `word` (even) and `word + 1`: with `wide` (a device with 64-bit integers,
/// [`crate::GpuContext::int64`]) a u64 a pair, in one store, the low word first as the host
/// reads them (little-endian); else two u32 stores.
pub fn record_store(wide: bool) -> String {
    let (element, body) = if wide {
        ("u64", "samples[word >> 1u] = u64(lo) | (u64(hi) << 32u);")
    } else {
        ("u32", "samples[word] = lo;\n    samples[word + 1u] = hi;")
    };
    format!(
        "// The slab's per-sample values, column by column (the `record` part).
@group(0) @binding(2) var<storage, read_write> samples: array<{element}>;

// Words `word` (even) and `word + 1` of `samples`.
fn store_pair(word: u32, lo: u32, hi: u32) {{
    {body}
}}
"
    )
}

fn threshold(which: Threshold) -> &'static str {
    match which {
        Threshold::NearType1 => "near_type1",
        Threshold::NearType2 => "near_type2",
    }
}

/// Does `op` fold reachable samples (else unreachable ones)?
fn over_reachable(op: &LayerOp) -> bool {
    !matches!(
        op,
        LayerOp::MinUnreachableR2 | LayerOp::CountUnreachableWith { .. }
    )
}

/// The `reductions` part. A lane folds its samples into `Sums` (`add_sample`, and
/// `add_leg_failure` for a sample known to fail a leg), the lanes into the workgroup's sums
/// (`add_to_workgroup`), and one invocation flushes those into the layer's `LayerAccum` of
/// the kernel's `layers` array (`flush_layer`), skipping atomics that would change nothing.
/// Minima are the max of !bits, maxima the max of bits + 1 (0 = none), sums 2⁻²⁰ fixed point
/// in a low and a high word.
pub fn reductions() -> String {
    let mut accum = String::from(
        "// Written from crates/map/src/contract (LAYER_REDUCTIONS).\nstruct LayerAccum {\n",
    );
    let mut sums = String::from("// One lane's sums.\nstruct Sums {\n");
    let mut workgroup = String::new();
    let mut reset = String::from("// Zeroes the workgroup sums; one invocation, then workgroupBarrier().\nfn reset_workgroup_sums() {\n");
    let mut reachable = String::new();
    let mut unreachable = String::new();
    let mut lane_reachable = String::new();
    let mut lane_unreachable = String::new();
    let mut flush_reachable = String::new();
    let mut flush_unreachable = String::new();
    for reduction in LAYER_REDUCTIONS {
        let name = reduction.name;
        let op = reduction.op;
        let _ = writeln!(sums, "    {name}: u32,");
        let _ = writeln!(workgroup, "var<workgroup> wg_{name}: atomic<u32>;");
        let _ = writeln!(reset, "    atomicStore(&wg_{name}, 0u);");
        if let LayerOp::SumReachable { .. } = op {
            let _ = writeln!(
                accum,
                "    {name}_lo: atomic<u32>,\n    {name}_hi: atomic<u32>,"
            );
            let _ = writeln!(workgroup, "var<workgroup> wg_{name}_hi: atomic<u32>;");
            let _ = writeln!(reset, "    atomicStore(&wg_{name}_hi, 0u);");
        } else {
            let _ = writeln!(accum, "    {name}: atomic<u32>,");
        }
        let update = match op {
            LayerOp::CountReachable => format!("(*sums).{name} += 1u;"),
            LayerOp::CountReachableBelow {
                metric,
                threshold: t,
            } => format!(
                "(*sums).{name} += select(0u, 1u, s.{} < {});",
                METRICS[metric].name,
                threshold(t)
            ),
            LayerOp::CountUnreachableWith { bits } => {
                format!("(*sums).{name} += select(0u, 1u, (s.reasons & {bits}u) != 0u);")
            }
            LayerOp::SumReachable { metric } => format!(
                "(*sums).{name} += u32(round(s.{} * SUM_SCALE));",
                METRICS[metric].name
            ),
            LayerOp::MinUnreachableR2 => {
                format!("(*sums).{name} = max((*sums).{name}, ~bitcast<u32>(dot(p.xy, p.xy)));")
            }
            LayerOp::MinReachable { metric } => format!(
                "(*sums).{name} = max((*sums).{name}, ~bitcast<u32>(s.{}));",
                METRICS[metric].name
            ),
            LayerOp::MaxReachable { metric } => format!(
                "(*sums).{name} = max((*sums).{name}, bitcast<u32>(s.{}) + 1u);",
                METRICS[metric].name
            ),
        };
        let to_workgroup = match op {
            LayerOp::SumReachable { .. } => format!(
                "let old_{name} = atomicAdd(&wg_{name}, sums.{name});\n        if (old_{name} + sums.{name} < old_{name}) {{\n            atomicAdd(&wg_{name}_hi, 1u);\n        }}"
            ),
            LayerOp::MinUnreachableR2 | LayerOp::MinReachable { .. } | LayerOp::MaxReachable { .. } => {
                format!("atomicMax(&wg_{name}, sums.{name});")
            }
            _ => format!("atomicAdd(&wg_{name}, sums.{name});"),
        };
        let flush = match op {
            LayerOp::SumReachable { .. } => format!(
                "let {name} = atomicLoad(&wg_{name});\n        let old_{name} = atomicAdd(&(*acc).{name}_lo, {name});\n        atomicAdd(&(*acc).{name}_hi, atomicLoad(&wg_{name}_hi) + select(0u, 1u, old_{name} + {name} < old_{name}));"
            ),
            LayerOp::MinUnreachableR2 | LayerOp::MinReachable { .. } | LayerOp::MaxReachable { .. } => format!(
                "let {name} = atomicLoad(&wg_{name});\n        if ({name} > atomicLoad(&(*acc).{name})) {{\n            atomicMax(&(*acc).{name}, {name});\n        }}"
            ),
            _ => format!(
                "let {name} = atomicLoad(&wg_{name});\n        if ({name} != 0u) {{\n            atomicAdd(&(*acc).{name}, {name});\n        }}"
            ),
        };
        let (lane, group, layer) = if over_reachable(&op) {
            (&mut lane_reachable, &mut reachable, &mut flush_reachable)
        } else {
            (
                &mut lane_unreachable,
                &mut unreachable,
                &mut flush_unreachable,
            )
        };
        let _ = writeln!(lane, "        {update}");
        let _ = writeln!(group, "        {to_workgroup}");
        let _ = writeln!(layer, "        {flush}");
    }
    accum += "    // Samples that ran any kinematics (the summary kernel's tiles no leg reaches are\n    // skipped; `deltaspace bench` counts flops from it). Not a reduction of the contract.\n    evaluated: atomic<u32>,\n}\n";
    debug_assert_eq!(accum.matches("atomic<u32>").count(), ACCUM_WORDS);
    sums += "}\n";
    reset += "}\n";
    let reachable_count = LAYER_REDUCTIONS
        .iter()
        .find(|r| r.op == LayerOp::CountReachable)
        .expect("the contract counts reachable samples")
        .name;
    let unreachable_r2 = LAYER_REDUCTIONS
        .iter()
        .find(|r| r.op == LayerOp::MinUnreachableR2)
        .expect("the contract keeps the smallest unreachable radius")
        .name;
    format!(
        "{accum}\n{sums}\n// The workgroup's sums, flushed to a LayerAccum by one invocation.\n{workgroup}\n{reset}
// Folds sample `s` at `p` into a lane's sums (a lane's sums stay below 2^32).
fn add_sample(sums: ptr<function, Sums>, s: Sample, p: vec3<f32>, near_type1: f32, near_type2: f32) {{
    if (s.reasons == 0u) {{
{lane_reachable}    }} else {{
{lane_unreachable}    }}
}}

// Folds a sample at `p` known to fail a leg's root or stroke (no ball-joint or assembly bit can
// then be set): only its radius counts.
fn add_leg_failure(sums: ptr<function, Sums>, p: vec3<f32>) {{
    (*sums).{unreachable_r2} = max((*sums).{unreachable_r2}, ~bitcast<u32>(dot(p.xy, p.xy)));
}}

// Adds a lane's sums to the workgroup's; then workgroupBarrier() before `flush_layer`.
fn add_to_workgroup(sums: Sums) {{
    if (sums.{reachable_count} != 0u) {{
{reachable}    }}
    if (sums.{unreachable_r2} != 0u) {{
{unreachable}    }}
}}

// One invocation adds the workgroup's sums (and `evaluated`) to layers[layer], skipping
// atomics that would change nothing.
fn flush_layer(layer: u32, evaluated: u32) {{
    let acc = &layers[layer];
    if (atomicLoad(&wg_{reachable_count}) != 0u) {{
{flush_reachable}    }}
    {{
{flush_unreachable}    }}
    if (evaluated != 0u) {{
        atomicAdd(&(*acc).evaluated, evaluated);
    }}
}}
"
    )
}

/// The `dynamics_record` part: `DynamicsSample`, one sample's dynamics in the contract's
/// [`DYNAMICS`] order (the host's `DynamicsRecord`), and its NaN record.
pub fn dynamics_record() -> String {
    let mut out = String::from(
        "// Written from crates/map/src/contract (DYNAMICS): one sample's dynamics, N and mm/s².\nstruct DynamicsSample {\n",
    );
    for value in DYNAMICS {
        let _ = writeln!(out, "    {}: f32,", value.name);
    }
    out += "}\n\n// The record of a sample without dynamics (unreachable): NaN throughout.\nfn dynamics_none() -> DynamicsSample {\n    let nan = bitcast<f32>(0x7fc00000u);\n    return DynamicsSample(";
    out += &vec!["nan"; DYNAMICS.len()].join(", ");
    out += ");\n}\n";
    out
}

/// The `dynamics_reductions` part: a layer's dynamics extremes (`DynamicsAccum`, maxima as
/// bits + 1, minima as !bits, 0 = none; NaN values skipped), a lane's (`DynamicsSums`,
/// `add_dynamics`), the workgroup's, and the flush into the kernel's `dyn_layers`.
pub fn dynamics_reductions() -> String {
    let mut accum = String::from(
        "// Written from crates/map/src/contract (DYNAMICS).\nstruct DynamicsAccum {\n",
    );
    let mut sums = String::from("struct DynamicsSums {\n");
    let mut workgroup = String::new();
    let mut reset = String::from("fn reset_dynamics_sums() {\n");
    let mut add = String::new();
    let mut to_workgroup = String::new();
    let mut flush = String::new();
    for value in DYNAMICS {
        let name = value.name;
        let _ = writeln!(accum, "    {name}: atomic<u32>,");
        let _ = writeln!(sums, "    {name}: u32,");
        let _ = writeln!(workgroup, "var<workgroup> wg_dyn_{name}: atomic<u32>;");
        let _ = writeln!(reset, "    atomicStore(&wg_dyn_{name}, 0u);");
        let bits = match value.extreme {
            Extreme::Max => format!("bitcast<u32>(d.{name}) + 1u"),
            Extreme::Min => format!("~bitcast<u32>(d.{name})"),
        };
        let _ = writeln!(
            add,
            "    if (d.{name} == d.{name}) {{\n        (*sums).{name} = max((*sums).{name}, {bits});\n    }}"
        );
        let _ = writeln!(to_workgroup, "    atomicMax(&wg_dyn_{name}, sums.{name});");
        let _ = writeln!(
            flush,
            "    let {name} = atomicLoad(&wg_dyn_{name});\n    if ({name} > atomicLoad(&(*acc).{name})) {{\n        atomicMax(&(*acc).{name}, {name});\n    }}"
        );
    }
    format!(
        "{accum}}}\n\n// One lane's dynamics extremes.\n{sums}}}\n\n{workgroup}\n// Zeroes the workgroup's; one invocation, then workgroupBarrier().\n{reset}}}\n
// Folds a reachable sample's dynamics into a lane's extremes.
fn add_dynamics(sums: ptr<function, DynamicsSums>, d: DynamicsSample) {{
{add}}}

// Adds a lane's extremes to the workgroup's; then workgroupBarrier() before the flush.
fn dynamics_to_workgroup(sums: DynamicsSums) {{
{to_workgroup}}}

// One invocation adds the workgroup's extremes to dyn_layers[layer].
fn flush_dynamics(layer: u32) {{
    let acc = &dyn_layers[layer];
{flush}}}
"
    )
}
