//! A batch's metrics by [`METRICS`] entry, then lane: the table's accessors applied once per
//! lane, so that the per-layer fold ([`super::LayerStats::add_lanes`]) and the column writes
//! (`SlabColumns::write_lanes`) run as plain loops across lanes, which the compiler
//! vectorises, instead of calling an accessor per lane and per use.

use deltaspace_model::LaneSamples;

use super::METRICS;

/// Metrics of the contract.
const METRIC_COUNT: usize = METRICS.len();

/// The metrics of a batch's lanes, `values[metric][lane]` (metrics in [`METRICS`] order), with
/// each lane's reason bits. A metric not defined `everywhere` holds its value at the reachable
/// lanes only: what it holds at an unreachable lane is unspecified (every user masks it by the
/// reasons).
pub struct MetricLanes<const N: usize> {
    pub values: [[f64; N]; METRIC_COUNT],
    pub reasons: [u16; N],
    /// Lanes filled.
    pub len: usize,
}

impl<const N: usize> Default for MetricLanes<N> {
    fn default() -> Self {
        MetricLanes {
            values: [[0.0; N]; METRIC_COUNT],
            reasons: [0; N],
            len: 0,
        }
    }
}

impl<const N: usize> MetricLanes<N> {
    /// Lanes `0..len` of `lanes`, through each metric's accessor: where none is reachable (a
    /// tile outside the workspace), only the metrics defined `everywhere`.
    // Inlined, so that the table's loop unrolls inside the lane loop and each accessor
    // becomes a load.
    #[inline(always)]
    pub fn fill(&mut self, lanes: &LaneSamples<N>, len: usize) {
        let len = len.min(N);
        self.reasons[..len].copy_from_slice(&lanes.reasons[..len]);
        self.len = len;
        // Branch-free, so that it vectorises.
        let every_metric = self.reasons[..len]
            .iter()
            .fold(false, |any, &r| any | (r == 0));
        for lane in 0..len {
            let sample = lanes.sample(lane);
            for (metric, decl) in METRICS.iter().enumerate() {
                if every_metric || decl.everywhere {
                    self.values[metric][lane] = (decl.of)(&sample);
                }
            }
        }
    }
}
