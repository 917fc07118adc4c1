//! The reductions of one z layer, folded as [`LAYER_REDUCTIONS`] declares: by the CPU
//! evaluator sample by sample, and decoded from the GPU's `LayerAccum` words.

use deltaspace_model::{
    reason_bit, LanePoints, Sample, REASON_ABOVE_STROKE, REASON_BELOW_STROKE, REASON_NO_SOLUTION,
};

use super::decl::{LayerOp, Threshold, Thresholds};
use super::dynamics::DynamicsStats;
use super::lanes::MetricLanes;
use super::{layer_reduction_index, LAYER_REDUCTIONS, METRICS};

/// Values of one layer: one per reduction.
pub const LAYER_VALUES: usize = LAYER_REDUCTIONS.len();

/// u32 words of the GPU's `LayerAccum`: the reductions', then the summary kernel's count of
/// samples it evaluated (the bench's flop count; not a reduction of the contract).
pub const ACCUM_WORDS: usize = {
    let mut words = 1;
    let mut i = 0;
    while i < LAYER_REDUCTIONS.len() {
        words += LAYER_REDUCTIONS[i].op.gpu_words();
        i += 1;
    }
    words
};

/// Fixed-point scale of the GPU's sums (2²⁰ per unit): integer sums are exact and
/// order-independent, so a GCI is deterministic.
pub const SUM_SCALE: f64 = 1048576.0;

const REACHABLE: usize = layer_reduction_index("reachable");
const MIN_UNREACHABLE_R2: usize = layer_reduction_index("min_unreachable_r2");
const LCI_SUM: usize = layer_reduction_index("lci_sum");

/// Every leg's no-solution and stroke bits, which no count of unreachable samples may name.
pub const LEG_FAILURE_BITS: u32 = {
    let mut bits = 0;
    let mut leg = 0;
    while leg < 3 {
        bits |= reason_bit(leg, REASON_NO_SOLUTION)
            | reason_bit(leg, REASON_BELOW_STROKE)
            | reason_bit(leg, REASON_ABOVE_STROKE);
        leg += 1;
    }
    bits as u32
};

const _: () = {
    let mut i = 0;
    while i < LAYER_REDUCTIONS.len() {
        if let LayerOp::CountUnreachableWith { bits } = LAYER_REDUCTIONS[i].op {
            assert!(
                bits & LEG_FAILURE_BITS == 0,
                "a count names a leg's root or stroke bit"
            );
        }
        i += 1;
    }
};

/// The reductions of one z layer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerStats {
    /// In [`LAYER_REDUCTIONS`] order: counts and sums as they are, minima +∞ and maxima −∞
    /// where no sample contributed.
    pub values: [f64; LAYER_VALUES],
    /// The dynamics extremes of a `map --accel` (none otherwise).
    pub dynamics: DynamicsStats,
}

impl Default for LayerStats {
    fn default() -> Self {
        LayerStats {
            values: std::array::from_fn(|i| match LAYER_REDUCTIONS[i].op {
                LayerOp::MinUnreachableR2 | LayerOp::MinReachable { .. } => f64::INFINITY,
                LayerOp::MaxReachable { .. } => f64::NEG_INFINITY,
                _ => 0.0,
            }),
            dynamics: DynamicsStats::default(),
        }
    }
}

/// Lanes folded side by side by [`extreme`].
const EXTREME_LANES: usize = 8;

/// `fold` (f64::min or f64::max) over the `values` whose lanes are reachable (`reachable`)
/// or unreachable (else) by `reasons`, in [`EXTREME_LANES`] independent chains combined in a
/// fixed order, so that the loop vectorises (plain loads, each lane left out as ±∞). The
/// minimum or maximum of a set does not depend on the order it is taken in (a NaN is passed
/// over either way), but for the sign of a zero among equal zeros.
#[inline(always)]
fn extreme(values: &[f64], reasons: &[u16], reachable: bool, fold: fn(f64, f64) -> f64) -> f64 {
    let start = if fold(0.0, 1.0) == 0.0 {
        f64::INFINITY
    } else {
        f64::NEG_INFINITY
    };
    let mut chains = [start; EXTREME_LANES];
    let (mut values, mut reasons) = (
        values.chunks_exact(EXTREME_LANES),
        reasons.chunks_exact(EXTREME_LANES),
    );
    let counted = |value: f64, reasons: u16| {
        if (reasons == 0) == reachable {
            value
        } else {
            start
        }
    };
    for (values, reasons) in (&mut values).zip(&mut reasons) {
        for ((chain, &value), &bits) in chains.iter_mut().zip(values).zip(reasons) {
            *chain = fold(*chain, counted(value, bits));
        }
    }
    for (&value, &bits) in values.remainder().iter().zip(reasons.remainder()) {
        chains[0] = fold(chains[0], counted(value, bits));
    }
    chains.into_iter().fold(start, fold)
}

fn threshold(thresholds: &Thresholds, which: Threshold) -> f64 {
    match which {
        Threshold::NearType1 => thresholds.near_type1,
        Threshold::NearType2 => thresholds.near_type2,
    }
}

impl LayerStats {
    /// Folds one sample at `p` (mm) in.
    // Inlined, so that the loop over the constant table unrolls and each metric's accessor
    // is a known function: the CPU evaluator folds every sample through here.
    #[inline(always)]
    pub fn add_sample(&mut self, sample: &Sample, p: [f64; 3], thresholds: &Thresholds) {
        if !sample.reachable {
            self.add_unreachable(sample.reasons as u32, p[0] * p[0] + p[1] * p[1]);
            return;
        }
        let metric = |index: usize| (METRICS[index].of)(sample);
        // Constant trip count over the constant table: unrolled, each accessor inlined.
        for (index, reduction) in LAYER_REDUCTIONS.iter().enumerate() {
            let value = &mut self.values[index];
            match reduction.op {
                LayerOp::CountReachable => *value += 1.0,
                LayerOp::CountReachableBelow {
                    metric: m,
                    threshold: t,
                } => *value += (metric(m) < threshold(thresholds, t)) as u8 as f64,
                LayerOp::SumReachable { metric: m } => *value += metric(m),
                LayerOp::MinReachable { metric: m } => *value = value.min(metric(m)),
                LayerOp::MaxReachable { metric: m } => *value = value.max(metric(m)),
                LayerOp::CountUnreachableWith { .. } | LayerOp::MinUnreachableR2 => {}
            }
        }
    }

    /// Folds in a batch of samples, the lanes of `lanes` at `points`, as
    /// [`LayerStats::add_sample`] would one lane after the other: each reduction sees the
    /// lanes in order (its sums and extremes are the same bit for bit), but runs as one loop
    /// across the lanes.
    // Inlined, so that it is compiled for the vectors of its caller (the CPU evaluator's
    // AVX-512 and AVX2 builds).
    #[inline(always)]
    pub fn add_lanes<const N: usize>(
        &mut self,
        lanes: &MetricLanes<N>,
        points: &LanePoints<N>,
        thresholds: &Thresholds,
    ) {
        let len = lanes.len.min(points.len).min(N);
        let reasons = &lanes.reasons[..len];
        let metric = |index: usize| &lanes.values[index][..len];
        // Branch-free loops with the value in a register: a count is added as one integer
        // (the sum of as many ones, exactly: counts stay far below 2⁵³); a sum adds +0 where a
        // lane is left out, which changes no sum of metrics in [0, 1], in lane order; an
        // extreme is the same whatever the order (`extreme`).
        //
        // A reduction over reachable lanes changes nothing where none is (it adds 0, +0 or
        // takes an extreme with ±∞), and one over unreachable lanes nothing where every lane
        // is reachable: most tiles are one or the other, so each skips what cannot change.
        let reachable = reasons.iter().map(|&r| (r == 0) as usize).sum::<usize>();
        let (any_reachable, any_unreachable) = (reachable > 0, reachable < len);
        for (index, reduction) in LAYER_REDUCTIONS.iter().enumerate() {
            let value = &mut self.values[index];
            let over_unreachable = matches!(
                reduction.op,
                LayerOp::CountUnreachableWith { .. } | LayerOp::MinUnreachableR2
            );
            let can_change = if over_unreachable {
                any_unreachable
            } else {
                any_reachable
            };
            if !can_change {
                continue;
            }
            match reduction.op {
                LayerOp::CountReachable => *value += reachable as f64,
                LayerOp::CountReachableBelow {
                    metric: m,
                    threshold: t,
                } => {
                    let below = threshold(thresholds, t);
                    *value += reasons
                        .iter()
                        .zip(metric(m))
                        .map(|(&r, &v)| ((r == 0) & (v < below)) as usize)
                        .sum::<usize>() as f64
                }
                LayerOp::SumReachable { metric: m } => {
                    let mut sum = *value;
                    for (&r, &v) in reasons.iter().zip(metric(m)) {
                        sum += if r == 0 { v } else { 0.0 };
                    }
                    *value = sum;
                }
                LayerOp::MinReachable { metric: m } => {
                    *value = value.min(extreme(metric(m), reasons, true, f64::min))
                }
                LayerOp::MaxReachable { metric: m } => {
                    *value = value.max(extreme(metric(m), reasons, true, f64::max))
                }
                LayerOp::CountUnreachableWith { bits } => {
                    *value += reasons
                        .iter()
                        .map(|&r| (r as u32 & bits != 0) as usize)
                        .sum::<usize>() as f64
                }
                LayerOp::MinUnreachableR2 => {
                    let (x, y) = (&points.x, &points.y);
                    let r2: [f64; N] =
                        std::array::from_fn(|lane| x[lane] * x[lane] + y[lane] * y[lane]);
                    *value = value.min(extreme(&r2[..len], reasons, false, f64::min));
                }
            }
        }
    }

    /// Folds in one unreachable sample with reason bits `reasons`, at `r2` = x² + y² (mm²).
    #[inline(always)]
    pub fn add_unreachable(&mut self, reasons: u32, r2: f64) {
        for (value, reduction) in self.values.iter_mut().zip(LAYER_REDUCTIONS) {
            match reduction.op {
                LayerOp::CountUnreachableWith { bits } => {
                    *value += (reasons & bits != 0) as u8 as f64
                }
                LayerOp::MinUnreachableR2 => *value = value.min(r2),
                _ => {}
            }
        }
    }

    /// Folds in samples that all fail a leg's root or stroke and carry no ball-joint bit
    /// (a robot without a cone), the smallest of their x² + y² being `min_r2` (mm²): as
    /// [`LayerOp::CountUnreachableWith`] promises, no count sees such samples, only the
    /// smallest unreachable radius.
    pub fn add_leg_failures(&mut self, min_r2: f64) {
        self.add_unreachable(LEG_FAILURE_BITS, min_r2);
    }

    /// The reductions of two disjoint sets of samples of a layer, combined.
    pub fn combine(mut self, other: &LayerStats) -> LayerStats {
        for ((value, other), reduction) in self
            .values
            .iter_mut()
            .zip(other.values)
            .zip(LAYER_REDUCTIONS)
        {
            *value = match reduction.op {
                LayerOp::MinUnreachableR2 | LayerOp::MinReachable { .. } => value.min(other),
                LayerOp::MaxReachable { .. } => value.max(other),
                _ => *value + other,
            };
        }
        self.dynamics = self.dynamics.combine(&other.dynamics);
        self
    }

    /// Decodes the GPU's `LayerAccum` words ([`ACCUM_WORDS`] of them; the last, the
    /// evaluated count, is not a reduction): counts as they are, the fixed-point sums, and
    /// the extremes from their ordered f32 bits (minima as the max of !bits, maxima as the
    /// max of bits + 1, 0 = none).
    pub fn from_gpu_words(words: &[u32]) -> LayerStats {
        let mut stats = LayerStats::default();
        let mut at = 0;
        for (value, reduction) in stats.values.iter_mut().zip(LAYER_REDUCTIONS) {
            let word = words[at];
            match reduction.op {
                LayerOp::SumReachable { .. } => {
                    let fixed = ((words[at + 1] as u64) << 32) | word as u64;
                    *value = fixed as f64 / SUM_SCALE;
                }
                LayerOp::MinUnreachableR2 | LayerOp::MinReachable { .. } => {
                    if word != 0 {
                        *value = f32::from_bits(!word) as f64;
                    }
                }
                LayerOp::MaxReachable { .. } => {
                    if word != 0 {
                        *value = f32::from_bits(word - 1) as f64;
                    }
                }
                _ => *value = word as f64,
            }
            at += reduction.op.gpu_words();
        }
        stats
    }

    /// The value of reduction `index` ([`layer_reduction_index`]).
    pub fn get(&self, index: usize) -> f64 {
        self.values[index]
    }

    /// The count of reduction `index`.
    pub fn count(&self, index: usize) -> u64 {
        self.values[index] as u64
    }

    /// Reachable samples of the layer.
    pub fn reachable(&self) -> u64 {
        self.count(REACHABLE)
    }

    /// Σ lci over the reachable samples.
    pub fn lci_sum(&self) -> f64 {
        self.values[LCI_SUM]
    }

    /// Distance from the z axis of the closest unreachable sample, mm; `None` if none.
    pub fn min_unreachable_radius(&self) -> Option<f64> {
        let r2 = self.values[MIN_UNREACHABLE_R2];
        r2.is_finite().then(|| r2.sqrt())
    }

    /// Reduction `index` as an extreme: `None` where no reachable sample contributed.
    pub fn extreme(&self, index: usize) -> Option<f64> {
        let value = self.values[index];
        value.is_finite().then_some(value)
    }
}
