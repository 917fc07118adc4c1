//! The evaluation contract that the CPU and the GPU share (DESIGN §3), declared once in this
//! file. Everything else derives from these two tables: the per-sample columns (the
//! arrays here, the WGSL that writes them in deltaspace-gpu) and their exports, the figure
//! metrics, the per-layer reductions (the CPU evaluator's, both GPU kernels' WGSL
//! and their decoders), the summary's metric extremes, the sweep's fields and `check`'s
//! GPU-vs-CPU tolerances.
//!
//! A new per-sample metric is a field of `Sample` in the f64 reference
//! (crates/model/src/kinematics.rs) and of `Sample` in the WGSL twin
//! (shaders/kinematics_linear.wgsl), and one entry of [`METRICS`] here; a summary extreme of
//! it is one entry of [`LAYER_REDUCTIONS`].

mod arrays;
mod decl;
mod dynamics;
mod lanes;
mod layer;

pub use arrays::{ArrayDecl, ArrayKind, ArraySource, MapArrays, ZeroedError, ARRAYS};
pub use decl::{Check, LayerOp, LayerReduction, MetricDecl, Threshold, Thresholds};
pub use dynamics::{
    dynamics_index, DynamicsDecl, DynamicsRecord, DynamicsStats, Extreme, MapDynamics, DYNAMICS,
    DYNAMICS_WORDS,
};
pub use lanes::MetricLanes;
pub use layer::{LayerStats, ACCUM_WORDS, LAYER_VALUES, LEG_FAILURE_BITS, SUM_SCALE};

use deltaspace_model::{REASON_ASSEMBLY_MODE_BIT, REASON_BALL_JOINT};

/// The per-sample metrics, in column order (after the reason bits).
/// `name` is also the field of `Sample` on both sides.
pub const METRICS: &[MetricDecl] = &[
    MetricDecl {
        name: "lci",
        label: "lci = 1/κ(J)",
        unit: "",
        rotary: None,
        of: |s| s.lci,
        export: true,
        figure: true,
        check: Check::Absolute(1e-3),
        everywhere: false,
    },
    MetricDecl {
        name: "sigma_max",
        label: "σmax of J (joint mm per mm)",
        unit: "mm/mm",
        rotary: Some(("σmax of J (joint deg per mm)", "deg/mm")),
        of: |s| s.sigma_max,
        export: true,
        figure: true,
        check: Check::RelativeToSigmaMax(1e-3),
        everywhere: false,
    },
    MetricDecl {
        name: "sigma_min",
        label: "σmin of J (joint mm per mm)",
        unit: "mm/mm",
        rotary: Some(("σmin of J (joint deg per mm)", "deg/mm")),
        of: |s| s.sigma_min,
        export: true,
        figure: true,
        check: Check::RelativeToSigmaMax(1e-3),
        everywhere: false,
    },
    MetricDecl {
        name: "t1",
        label: "t1: distance to a type-1 singularity",
        unit: "",
        rotary: None,
        of: |s| s.t1,
        export: true,
        figure: true,
        check: Check::Report,
        everywhere: false,
    },
    MetricDecl {
        name: "t2",
        label: "t2: distance to a type-2 singularity",
        unit: "",
        rotary: None,
        of: |s| s.t2,
        export: true,
        figure: true,
        check: Check::Report,
        everywhere: false,
    },
    MetricDecl {
        name: "ball_joint_deg",
        label: "ball-joint angle (deg)",
        unit: "deg",
        rotary: None,
        of: |s| s.ball_joint_deg,
        export: true,
        figure: true,
        check: Check::Report,
        everywhere: false,
    },
    MetricDecl {
        name: "stroke_margin",
        label: "stroke margin: nearest joint limit (mm)",
        unit: "mm",
        rotary: Some(("joint margin: nearest joint limit (deg)", "deg")),
        of: |s| s.stroke_margin,
        export: true,
        figure: true,
        check: Check::Absolute(1e-3),
        everywhere: false,
    },
    MetricDecl {
        name: "reach_margin",
        label: "reach margin: slack to the workspace boundary (mm)",
        unit: "mm",
        rotary: None,
        of: |s| s.reach_margin,
        export: true,
        figure: true,
        check: Check::Absolute(REACH_MARGIN_TOLERANCE_MM),
        everywhere: true,
    },
];

/// `check`'s bound on the reach margin, mm (f32 near a leg's D = 0, where the root's √D
/// amplifies D's rounding, is what it allows for).
pub const REACH_MARGIN_TOLERANCE_MM: f64 = 1e-2;

/// Every leg's ball-joint reason bit.
const BALL_JOINT_BITS: u32 =
    (1 << REASON_BALL_JOINT) | (1 << (4 + REASON_BALL_JOINT)) | (1 << (8 + REASON_BALL_JOINT));

/// The per-layer reductions, in the order of the GPU's `LayerAccum` words.
pub const LAYER_REDUCTIONS: &[LayerReduction] = &[
    LayerReduction {
        name: "reachable",
        op: LayerOp::CountReachable,
    },
    LayerReduction {
        name: "min_unreachable_r2",
        op: LayerOp::MinUnreachableR2,
    },
    LayerReduction {
        name: "lci_sum",
        op: LayerOp::SumReachable {
            metric: metric_index("lci"),
        },
    },
    LayerReduction {
        name: "near_type1",
        op: LayerOp::CountReachableBelow {
            metric: metric_index("t1"),
            threshold: Threshold::NearType1,
        },
    },
    LayerReduction {
        name: "near_type2",
        op: LayerOp::CountReachableBelow {
            metric: metric_index("t2"),
            threshold: Threshold::NearType2,
        },
    },
    LayerReduction {
        name: "ball_joint_limited",
        op: LayerOp::CountUnreachableWith {
            bits: BALL_JOINT_BITS,
        },
    },
    LayerReduction {
        name: "assembly_mode",
        op: LayerOp::CountUnreachableWith {
            bits: REASON_ASSEMBLY_MODE_BIT as u32,
        },
    },
    LayerReduction {
        name: "sigma_min_min",
        op: LayerOp::MinReachable {
            metric: metric_index("sigma_min"),
        },
    },
];

/// The index of metric `name` in [`METRICS`]; a name that is not there fails to compile
/// where it is used in a constant.
pub const fn metric_index(name: &str) -> usize {
    let mut i = 0;
    while i < METRICS.len() {
        if decl::same(METRICS[i].name, name) {
            return i;
        }
        i += 1;
    }
    panic!("no such metric in METRICS")
}

/// The index of reduction `name` in [`LAYER_REDUCTIONS`] (compile-time checked like
/// [`metric_index`]).
pub const fn layer_reduction_index(name: &str) -> usize {
    let mut i = 0;
    while i < LAYER_REDUCTIONS.len() {
        if decl::same(LAYER_REDUCTIONS[i].name, name) {
            return i;
        }
        i += 1;
    }
    panic!("no such reduction in LAYER_REDUCTIONS")
}
