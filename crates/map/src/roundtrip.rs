//! Where f32 degrades: statistics of |FK(IK(p)) − p| over a round-trip map, overall and split
//! by nearness to a singularity and by distance from the z axis.

use serde::{Deserialize, Serialize};

use crate::contract::metric_index;
use crate::MapArrays;
use deltaspace_model::GridSpec;

/// Max and 99.9th percentile of a set of round-trip errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorStats {
    pub samples: u64,
    pub max_mm: f64,
    pub p999_mm: f64,
}

impl ErrorStats {
    fn of(mut values: Vec<f32>) -> Self {
        values.sort_by(f32::total_cmp);
        let pick = |fraction: f64| {
            values
                .get(((values.len() as f64 - 1.0) * fraction).round() as usize)
                .map_or(0.0, |&v| v as f64)
        };
        ErrorStats {
            samples: values.len() as u64,
            max_mm: pick(1.0),
            p999_mm: pick(0.999),
        }
    }
}

/// The `roundtrip` field of summary.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoundTrip {
    pub all: ErrorStats,
    /// Reachable samples where FK of the IK joints found no intersection (f32 at a boundary).
    pub fk_failed: u64,
    pub worst_at_mm: Option<[f64; 3]>,
    pub worst_t1: f64,
    pub worst_t2: f64,
    /// t1 or t2 below the near-singular thresholds.
    pub near_singular: ErrorStats,
    pub regular: ErrorStats,
    /// Farther from the z axis than 3/4 of the farthest reachable sample.
    pub outer: ErrorStats,
    pub inner: ErrorStats,
}

pub fn round_trip(grid: &GridSpec, arrays: &MapArrays, near: (f64, f64)) -> Option<RoundTrip> {
    if arrays.roundtrip_mm.is_empty() {
        return None;
    }
    let [nx, ny, _] = grid.dims.map(|n| n as usize);
    let t1 = arrays.metric(metric_index("t1"));
    let t2 = arrays.metric(metric_index("t2"));
    let position = |index: usize| {
        grid.position(
            (index % nx) as u32,
            ((index / nx) % ny) as u32,
            (index / (nx * ny)) as u32,
        )
    };
    let reachable: Vec<usize> = (0..arrays.reasons.len())
        .filter(|&i| arrays.reasons[i] == 0 && !arrays.roundtrip_mm[i].is_nan())
        .collect();
    let fk_failed = (0..arrays.reasons.len())
        .filter(|&i| arrays.reasons[i] == 0 && arrays.roundtrip_mm[i].is_nan())
        .count() as u64;
    let radius = |i: usize| {
        let p = position(i);
        p[0].hypot(p[1])
    };
    let max_radius = reachable.iter().map(|&i| radius(i)).fold(0.0, f64::max);
    let split = |test: &dyn Fn(usize) -> bool| {
        let (yes, no): (Vec<usize>, Vec<usize>) = reachable.iter().partition(|&&i| test(i));
        let values = |set: Vec<usize>| set.into_iter().map(|i| arrays.roundtrip_mm[i]).collect();
        (ErrorStats::of(values(yes)), ErrorStats::of(values(no)))
    };
    let worst = reachable
        .iter()
        .copied()
        .max_by(|&a, &b| arrays.roundtrip_mm[a].total_cmp(&arrays.roundtrip_mm[b]));
    let (near_singular, regular) = split(&|i| (t1[i] as f64) < near.0 || (t2[i] as f64) < near.1);
    let (outer, inner) = split(&|i| radius(i) > 0.75 * max_radius);
    Some(RoundTrip {
        all: ErrorStats::of(reachable.iter().map(|&i| arrays.roundtrip_mm[i]).collect()),
        fk_failed,
        worst_at_mm: worst.map(position),
        worst_t1: worst.map_or(0.0, |i| t1[i] as f64),
        worst_t2: worst.map_or(0.0, |i| t2[i] as f64),
        near_singular,
        regular,
        outer,
        inner,
    })
}
