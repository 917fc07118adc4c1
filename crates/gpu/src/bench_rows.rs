//! The rows of `deltaspace bench` and how they are timed: the flops each kernel path costs
//! ([`flops`]), the paths a run's samples took ([`PathCounts`]), a row ([`BenchRun`]) and the
//! timing of one map run after a warm-up (`timed`, `timed_each`, `map_run`).

use serde::Serialize;

use deltaspace_map::contract::{layer_reduction_index, MapDynamics};
use deltaspace_map::{
    compute_map, Evaluator, LayerStats, MapError, MapOptions, NoProgress, Thresholds,
};
use deltaspace_model::{Architecture, GridSpec, Model};

use crate::summary_kernel::TileShape;

/// Flops of each part of the kernels, counted from shaders/kinematics_linear.wgsl,
/// map_summary.wgsl, map_records.wgsl and dynamics_linear.wgsl: an FMA counts 2; an add, multiply, division, sqrt, inverseSqrt or atan2
/// counts 1; compares, selects, abs, min and max count 0. PERFORMANCE.md has the table.
pub mod flops {
    /// The sample's position from its grid indices (3 FMA).
    pub const POSITION: f64 = 6.0;
    /// One leg's root: d, b, c, D, √D and the cancellation-free q.
    pub const LEG_ROOT: f64 = 23.0;
    /// One solved leg's unit rod vector (15) and cone cosine (5).
    pub const LEG_ROD: f64 = 20.0;
    /// 1/L, once per evaluated sample.
    pub const INV_ROD: f64 = 1.0;
    /// Assembly mode: three sphere centres, n_z and det[ρ̂₁ρ̂₂ρ̂₃].
    pub const ASSEMBLY: f64 = 50.0;
    /// The Jacobian's rows ρ̂ᵢ/(ρ̂ᵢ·wᵢ) and t1.
    pub const ROWS: f64 = 24.0;
    /// One-sided Jacobi: SVD_SWEEPS (3) × 3 rotations × 49 (three dot products 15, the
    /// rotation 16, the two column updates 18).
    pub const SVD: f64 = 441.0;
    /// Three column norms and lci.
    pub const NORMS: f64 = 19.0;
    /// The reachable sample's fixed-point lci.
    pub const REDUCTION: f64 = 2.0;
    /// The full map's ball-joint angle: cross 9, length 6, dot 5, atan2 1, degrees 1.
    pub const BALL_JOINT_ANGLE: f64 = 22.0;
    /// r² of an unreachable sample, for the smallest unreachable radius.
    pub const R2: f64 = 3.0;
    /// The summary kernel's box test of each of its workgroup's tiles (3 legs × 106, the
    /// tile's corners 12) and, for a skipped tile, the nearest-sample search (≈ 20): an upper
    /// bound. Every invocation of the workgroup runs it.
    pub const TILE_TEST: f64 = 350.0;
    /// `dynamics_at_rest` of a reachable sample (`map --accel`), as written, a uniform's
    /// arithmetic included (as leg_root's L²): per leg its sphere centre 9, rod 3,
    /// normalisation 9, row ρ/(ρ·w) 8 and ρ̂·w 5 (3 × 34); det 14; rhs_z 3; per leg ρ̂·w 5,
    /// the inverse's row (cross 9, three divisions) 12, μ's gradient 4 + 3 × 13, μ₀ 1, hold
    /// 7, K of the effort 25, g and K of the leg 5 + 23, the four worst cases 8 (3 × 129).
    /// Folding the five values into the extremes takes compares and max only.
    pub const DYNAMICS: f64 = 3.0 * 34.0 + 14.0 + 3.0 + 3.0 * 129.0;

    /// Position and the three legs' roots. Counted once per sample, as the algorithm needs
    /// them. On CPU adapters both kernels evaluate again what their first pass computed for
    /// the samples it passed (the summary kernel the roots, 75 flops; the map kernel the
    /// roots, rods, assembly test and rows, ≈ 210), and a lane with an odd number of such
    /// rows evaluates its last one twice. None of that is counted, so the fraction of the
    /// roofline is not raised by the kernels' own redundancy.
    const ROOTS: f64 = POSITION + 3.0 * LEG_ROOT;
    /// Every solved leg's rod and cone cosine.
    const RODS: f64 = INV_ROD + 3.0 * LEG_ROD;
    const METRICS: f64 = ROWS + SVD + NORMS + REDUCTION;

    /// Summary kernel: a sample that fails a leg stops after the roots.
    pub const SUMMARY_LEG_REJECTED: f64 = ROOTS + R2;
    /// Either kernel: the roots, the rods, then the assembly test fails.
    pub const ASSEMBLY_REJECTED: f64 = ROOTS + RODS + ASSEMBLY + R2;
    /// Summary kernel: the full path of a reachable sample.
    pub const SUMMARY_REACHABLE: f64 = ROOTS + RODS + ASSEMBLY + METRICS;
    /// Summary kernel with dynamics: a reachable sample's full path and its dynamics (the
    /// other paths are the summary's).
    pub const DYNAMICS_REACHABLE: f64 = SUMMARY_REACHABLE + DYNAMICS;
    /// Map kernel: an unreachable sample returns after its legs (an upper bound: a leg
    /// without a root skips its rod).
    pub const FULL_UNREACHABLE: f64 = ROOTS + RODS + R2;
    pub const FULL_REACHABLE: f64 = SUMMARY_REACHABLE + BALL_JOINT_ANGLE;

    /// The rotary (Clavel) delta's summary paths, counted the same way from
    /// shaders/kinematics_rotary.wgsl, evaluate.wgsl, svd.wgsl and map_summary.wgsl (the
    /// position, the SVD, the norms, the reduction and r² are the linear delta's:
    /// [`super::POSITION`] …). Uniform arithmetic is counted as written (as leg_root's L²),
    /// a value the compiler shares between two expressions once, and a negation as 0 (like
    /// abs). Only what the summary map's reductions read is counted: its reductions read
    /// neither q nor the stroke margin, so the root's q (`atan2_precise`, 17, and degrees,
    /// 1, per leg), the reach margin and the ball-joint angle are dead code in that kernel.
    /// PERFORMANCE.md ("Rotary deltas") has the table.
    pub mod rotary {
        use super::{NORMS, POSITION, R2, REDUCTION, SVD};

        /// `atan2_precise`: min/max 1 division; (t − 1)/(t + 1) 3; s² 1; the Cephes
        /// polynomial 9 (three FMA, a multiply, an FMA); + π/4, π/2 − r, π − r 3 (the octant
        /// selects and the sign 0). Every term runs: the reductions are selects.
        pub const ATAN2_PRECISE: f64 = 17.0;
        /// One leg's root as the leg test needs it: d 6, a = d·u 5, K (d·d, L_a², L_b², 2L_a,
        /// the division) 11, a² + z² 3, D 2, √D 1, (X, Y) 6, |(X, Y)| 4, the arm direction
        /// (X, Y)/|(X, Y)| 2, turned by −c 6, Δ by `atan2_precise` 17, and h − |Δ| 1.
        pub const LEG_ROOT: f64 = 47.0 + ATAN2_PRECISE;
        /// One leg's pose at its root (`leg_pose`, every leg, before the reasons): the arm
        /// âᵢ 4, its normal n̂ᵢ 4, the sphere centre 9, ρ 3, the elbow joint's reference 15,
        /// the two cone cosines 2 × 6.
        pub const LEG_POSE: f64 = 47.0;
        /// 1/L_b, once per evaluated sample.
        pub const INV_ROD: f64 = 1.0;
        /// `assembly_slack`: n_z of the sphere centres 9, det[ρ₁ρ₂ρ₃] 14, /L_b² 2.
        pub const ASSEMBLY: f64 = 25.0;
        /// The Jacobian's rows ρ̂ᵢ/(L_a·ρ̂ᵢ·n̂ᵢ) in deg/mm and t1 (per leg ρ̂ 3, ρ̂·n̂ 5, the
        /// scale 2, the row 3), and t2 = |det[ρ̂₁ρ̂₂ρ̂₃]| 14.
        pub const ROWS: f64 = 3.0 * 13.0 + 14.0;
        /// The summary kernel's box test of a tile (`box_fails_leg`, 3 legs × 242: the
        /// shoulder 3, the margin and L_b − margin 2, 8 corners × 22 (the offset 3, t 5, the
        /// in-plane distance 9, the farthest distance 5), the lower bounds 61), the tile's
        /// corners 12 and the nearest-sample search (≈ 20): an upper bound, run by every
        /// invocation of the workgroup.
        pub const TILE_TEST: f64 = 3.0 * 242.0 + 12.0 + 20.0;

        const ROOTS: f64 = POSITION + 3.0 * LEG_ROOT;
        const POSES: f64 = INV_ROD + 3.0 * LEG_POSE;
        const METRICS: f64 = ROWS + SVD + NORMS + REDUCTION;

        /// A sample that fails a leg (no root, or outside the joint range) stops after the
        /// roots.
        pub const SUMMARY_LEG_REJECTED: f64 = ROOTS + R2;
        /// The roots, the poses, then the assembly test fails.
        pub const ASSEMBLY_REJECTED: f64 = ROOTS + POSES + ASSEMBLY + R2;
        /// The full path of a reachable sample.
        pub const SUMMARY_REACHABLE: f64 = ROOTS + POSES + ASSEMBLY + METRICS;
    }
}

/// How many samples of one map took each path.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathCounts {
    pub samples: u64,
    /// Samples that ran any kinematics (all of them for full maps).
    pub evaluated: u64,
    pub reachable: u64,
    /// Unreachable only because of the assembly mode (they run the longest rejected path).
    pub assembly: u64,
}

impl PathCounts {
    /// Flops per sample of a summary-only map run with workgroup shape `tile`, for a robot
    /// without a ball-joint cone (the bench's igus preset): with a cone the kernel takes no
    /// shortcut and every sample is evaluated like the map kernel's. `dynamics`: the map
    /// computes every reachable sample's dynamics too (`--accel`).
    pub fn summary_flops(&self, tile: TileShape, dynamics: bool) -> f64 {
        let rejected = self.evaluated - self.reachable - self.assembly;
        let reachable = if dynamics {
            flops::DYNAMICS_REACHABLE
        } else {
            flops::SUMMARY_REACHABLE
        };
        let total = self.reachable as f64 * reachable
            + self.assembly as f64 * flops::ASSEMBLY_REJECTED
            + rejected as f64 * flops::SUMMARY_LEG_REJECTED;
        let invocations = (tile.lanes_x * tile.lanes_y) as f64;
        total / self.samples as f64 + flops::TILE_TEST * invocations / tile.samples() as f64
    }

    /// [`Self::summary_flops`] for a robot of `architecture`: the rotary delta's paths are
    /// [`flops::rotary`]'s. `None` for a rotary map with dynamics, whose `dynamics_at_rest`
    /// is not counted.
    pub fn summary_flops_for(
        &self,
        architecture: Architecture,
        tile: TileShape,
        dynamics: bool,
    ) -> Option<f64> {
        match architecture {
            Architecture::LinearDelta => Some(self.summary_flops(tile, dynamics)),
            Architecture::RotaryDelta if dynamics => None,
            Architecture::RotaryDelta => {
                let rejected = self.evaluated - self.reachable - self.assembly;
                let total = self.reachable as f64 * flops::rotary::SUMMARY_REACHABLE
                    + self.assembly as f64 * flops::rotary::ASSEMBLY_REJECTED
                    + rejected as f64 * flops::rotary::SUMMARY_LEG_REJECTED;
                let invocations = (tile.lanes_x * tile.lanes_y) as f64;
                Some(
                    total / self.samples as f64
                        + flops::rotary::TILE_TEST * invocations / tile.samples() as f64,
                )
            }
        }
    }

    /// Flops per sample of a CPU summary-only map (the same paths, counted as the GPU's),
    /// whose box test runs once per tile of `tile_samples`.
    pub fn cpu_summary_flops(&self, tile_samples: usize) -> f64 {
        let rejected = self.evaluated - self.reachable - self.assembly;
        let total = self.reachable as f64 * flops::SUMMARY_REACHABLE
            + self.assembly as f64 * flops::ASSEMBLY_REJECTED
            + rejected as f64 * flops::SUMMARY_LEG_REJECTED;
        total / self.samples as f64 + flops::TILE_TEST / tile_samples as f64
    }

    /// Flops per sample of a full map.
    pub fn full_flops(&self) -> f64 {
        let unreachable = self.samples - self.reachable - self.assembly;
        let total = self.reachable as f64 * flops::FULL_REACHABLE
            + self.assembly as f64 * flops::ASSEMBLY_REJECTED
            + unreachable as f64 * flops::FULL_UNREACHABLE;
        total / self.samples as f64
    }
}

/// One row of `bench --json`'s `runs`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchRun {
    /// "summary" | "summary_accel" | "rotary_summary" (the summary-only map of the
    /// irb360-class preset) | "full" | "sweep" | "floor" | "ceiling" | "cpu" (the CPU
    /// summary-only map) | "cpu_full" | "cpu_ceiling".
    pub kind: &'static str,
    pub adapter: String,
    pub backend: String,
    /// For floor runs: the map whose dispatch shape and bytes they reproduce.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shape: Option<&'static str>,
    /// For ceiling runs `samples` counts the chained operations (FMAs for "fma").
    /// For ceiling runs: the chained operation ("fma" is the roofline's ceiling; "div", "sqrt"
    /// and "inverse_sqrt" show what each costs, counted as one flop).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub op: Option<&'static str>,
    pub samples: u64,
    pub median_s: f64,
    pub min_s: f64,
    pub max_s: f64,
    pub samples_per_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flops_per_sample: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roofline_samples_per_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roofline_fraction: Option<f64>,
    /// GPU map runs: the median over repeats of the map's GFLOP/s (flops_per_sample) over
    /// the FMA ceiling's, a dispatch of a quarter of its workgroups timed right after each
    /// repeat on the same adapter. A compute fraction at the moment of each repeat: the
    /// roofline fraction takes the calibration's fastest run, which on a machine whose speed
    /// moves (a VM's second core that comes and goes) may not be the map's machine.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ceiling_beside_fraction: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gflops: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub designs_per_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vs_cpu: Option<f64>,
    /// summary_accel runs: the acceleration bound of the dynamics (mm/s²) and the run's
    /// median time over the kinematics summary run's (the two interleaved).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accel_mm_s2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_vs_summary: Option<f64>,
    /// Map runs: the fractions of the grid that ran kinematics (the summary kernel skips
    /// tiles no leg can reach) and that are reachable, from which flops_per_sample comes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub evaluated_fraction: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reachable_fraction: Option<f64>,
    /// Summary-map runs: samples that ran kinematics per second (samples/s × the evaluated
    /// fraction).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub evaluated_per_s: Option<f64>,
    /// rotary_summary runs: evaluated_per_s over the same adapter's linear summary run's,
    /// and roofline_fraction less the linear run's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vs_linear_per_evaluated: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roofline_fraction_vs_linear: Option<f64>,
    /// GPU full-map runs: the median seconds of the readback (the copy of the slabs' values
    /// from staging into the map's arrays, overlapped with the next slab's dispatch), and its
    /// bytes per second (read and written) over the memcpy floor's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub readback_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub readback_memcpy_fraction: Option<f64>,
    /// Full-map runs: samples/s over the memcpy floor's (a copy of the map's host bytes).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub memcpy_fraction: Option<f64>,
    /// The memcpy floor: GB/s moved, read plus write.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gbytes_per_s: Option<f64>,
    /// The `main` run: its phases (of its median run), s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phases: Option<Vec<deltaspace_map::PhaseTime>>,
}

/// Median, min and max of `times` (s).
pub fn stats(times: &mut [f64]) -> (f64, f64, f64) {
    times.sort_by(f64::total_cmp);
    let n = times.len();
    let median = if n % 2 == 1 {
        times[n / 2]
    } else {
        0.5 * (times[n / 2 - 1] + times[n / 2])
    };
    (median, times[0], times[n - 1])
}

/// Runs `once` after one warm-up, `repeats` times, and returns the row for it.
pub(crate) fn timed(
    kind: &'static str,
    adapter: &str,
    backend: &str,
    samples: u64,
    repeats: usize,
    mut once: impl FnMut() -> Result<f64, MapError>,
) -> Result<BenchRun, MapError> {
    let mut rows = timed_each(
        &[kind],
        adapter,
        backend,
        samples,
        repeats,
        &mut [()],
        |_| once(),
    )?;
    Ok(rows.remove(0))
}

/// Runs `once` on each of `items` (row `kinds[i]`) after one warm-up each, `repeats` times
/// in turn, so that a drift of the machine's speed falls on all of them alike.
pub(crate) fn timed_each<T>(
    kinds: &[&'static str],
    adapter: &str,
    backend: &str,
    samples: u64,
    repeats: usize,
    items: &mut [T],
    mut once: impl FnMut(&mut T) -> Result<f64, MapError>,
) -> Result<Vec<BenchRun>, MapError> {
    for item in items.iter_mut() {
        once(item)?;
    }
    let mut times = vec![Vec::with_capacity(repeats); items.len()];
    for _ in 0..repeats {
        for (item, item_times) in items.iter_mut().zip(&mut times) {
            item_times.push(once(item)?);
        }
    }
    Ok(kinds
        .iter()
        .zip(&mut times)
        .map(|(kind, item_times)| row(kind, adapter, backend, samples, item_times))
        .collect())
}

impl BenchRun {
    /// A row of `samples` samples with no time yet and no derived value.
    pub fn new(kind: &'static str, adapter: &str, backend: &str, samples: u64) -> Self {
        row(kind, adapter, backend, samples, &mut [f64::NAN])
    }
}

/// The row of `times` (s) of `samples` each.
pub(crate) fn row(
    kind: &'static str,
    adapter: &str,
    backend: &str,
    samples: u64,
    times: &mut [f64],
) -> BenchRun {
    let (median_s, min_s, max_s) = stats(times);
    BenchRun {
        kind,
        adapter: adapter.to_string(),
        backend: backend.to_string(),
        shape: None,
        op: None,
        samples,
        median_s,
        min_s,
        max_s,
        samples_per_s: samples as f64 / median_s,
        flops_per_sample: None,
        roofline_samples_per_s: None,
        roofline_fraction: None,
        ceiling_beside_fraction: None,
        gflops: None,
        designs_per_s: None,
        vs_cpu: None,
        accel_mm_s2: None,
        time_vs_summary: None,
        evaluated_fraction: None,
        reachable_fraction: None,
        evaluated_per_s: None,
        vs_linear_per_evaluated: None,
        roofline_fraction_vs_linear: None,
        readback_s: None,
        readback_memcpy_fraction: None,
        memcpy_fraction: None,
        gbytes_per_s: None,
        phases: None,
    }
}

/// (evaluation seconds, readback seconds, path counts) of one map; `evaluated` is filled in
/// by the caller.
pub(crate) fn map_run(
    evaluator: &mut dyn Evaluator,
    model: &Model,
    grid: &GridSpec,
    full: bool,
    dynamics: Option<&MapDynamics>,
) -> Result<(f64, f64, PathCounts), MapError> {
    let options = MapOptions {
        dynamics: dynamics.copied(),
        ..MapOptions::unlimited(Thresholds::default(), full)
    };
    let map = compute_map(evaluator, model, grid, &options, &NoProgress)?;
    let counts = PathCounts {
        samples: grid.len(),
        evaluated: grid.len(),
        reachable: map.layers.iter().map(LayerStats::reachable).sum(),
        assembly: map
            .layers
            .iter()
            .map(|layer| layer.count(ASSEMBLY_MODE))
            .sum(),
    };
    Ok((map.seconds, map.readback_seconds, counts))
}

const ASSEMBLY_MODE: usize = layer_reduction_index("assembly_mode");
