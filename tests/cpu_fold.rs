//! The CPU evaluator folds and writes a tile's lanes a column at a time
//! (`LayerStats::add_lanes`, `SlabColumns::write_lanes`): held here to the sample-by-sample
//! forms it replaced (`add_sample` / `add_unreachable`, `write_sample`), bit for bit, over
//! random batches with reachable and unreachable lanes (and batches wholly one or the
//! other), NaN metrics and partial batches; and shown to fail when a lane is moved.

use deltaspace_map::contract::{LayerStats, MetricLanes, Thresholds, METRICS};
use deltaspace_map::SlabColumns;
use deltaspace_model::{
    reason_bit, LanePoints, LaneSamples, REASON_ASSEMBLY_MODE_BIT, REASON_BALL_JOINT,
    REASON_BELOW_STROKE, REASON_NO_SOLUTION,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const N: usize = 128;

/// A random batch of `len` lanes: about 40 % reachable, the rest with one or two real
/// reason bits; metrics in their ranges, now and then NaN or an exact 0.
fn batch(rng: &mut ChaCha8Rng, len: usize) -> (LaneSamples<N>, LanePoints<N>) {
    let mut lanes = LaneSamples::<N>::default();
    let mut points = LanePoints::<N>::default();
    let bits = [
        reason_bit(0, REASON_NO_SOLUTION),
        reason_bit(1, REASON_BELOW_STROKE),
        reason_bit(2, REASON_BALL_JOINT),
        REASON_ASSEMBLY_MODE_BIT,
    ];
    for lane in 0..len {
        points.push([
            rng.random_range(-300.0..300.0),
            rng.random_range(-300.0..300.0),
            rng.random_range(-600.0..-100.0),
        ]);
        lanes.reasons[lane] = if rng.random_bool(0.4) {
            0
        } else {
            bits[rng.random_range(0..4)]
                | if rng.random_bool(0.2) {
                    bits[rng.random_range(0..4)]
                } else {
                    0
                }
        };
        let mut value = |lo: f64, hi: f64| match rng.random_range(0..40) {
            0 => f64::NAN,
            1 => 0.0,
            _ => rng.random_range(lo..hi),
        };
        lanes.lci[lane] = value(0.0, 1.0);
        lanes.sigma_max[lane] = value(0.5, 3.0);
        lanes.sigma_min[lane] = value(0.0, 0.5);
        lanes.t1[lane] = value(0.0, 1.0);
        lanes.t2[lane] = value(0.0, 1.0);
        lanes.ball_joint_deg[lane] = value(0.0, 60.0);
        lanes.stroke_margin[lane] = value(0.0, 70.0);
        lanes.reach_margin[lane] = value(-50.0, 50.0);
        for leg in 0..3 {
            lanes.q[leg][lane] = value(0.0, 150.0);
        }
    }
    (lanes, points)
}

/// The fold as the evaluator did it before, one lane after the other.
fn fold_by_sample(
    lanes: &LaneSamples<N>,
    points: &LanePoints<N>,
    thresholds: &Thresholds,
) -> LayerStats {
    let mut stats = LayerStats::default();
    for lane in 0..points.len {
        let p = [points.x[lane], points.y[lane], points.z[lane]];
        let sample = lanes.sample(lane);
        if sample.reachable {
            stats.add_sample(&sample, p, thresholds);
        } else {
            stats.add_unreachable(sample.reasons as u32, p[0] * p[0] + p[1] * p[1]);
        }
    }
    stats
}

fn fold_by_lanes(
    lanes: &LaneSamples<N>,
    points: &LanePoints<N>,
    thresholds: &Thresholds,
) -> LayerStats {
    let mut metrics = MetricLanes::<N>::default();
    metrics.fill(lanes, points.len);
    let mut stats = LayerStats::default();
    stats.add_lanes(&metrics, points, thresholds);
    stats
}

fn bits(stats: &LayerStats) -> Vec<u64> {
    stats.values.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn the_lane_fold_is_the_sample_fold_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(20261224);
    let thresholds = Thresholds::default();
    for round in 0..400 {
        let len = if round % 4 == 0 {
            rng.random_range(1..N)
        } else {
            N
        };
        let (mut lanes, points) = batch(&mut rng, len);
        // Every fifth batch wholly reachable or wholly not, as most tiles are (the fold skips
        // the reductions that cannot change there).
        match round % 10 {
            3 => lanes.reasons.fill(0),
            8 => {
                for reasons in &mut lanes.reasons {
                    *reasons |= REASON_ASSEMBLY_MODE_BIT;
                }
            }
            _ => {}
        }
        // Two batches into one layer, as tiles are.
        let (more, more_points) = batch(&mut rng, N);
        let mut by_sample = fold_by_sample(&lanes, &points, &thresholds);
        by_sample = by_sample.combine(&fold_by_sample(&more, &more_points, &thresholds));
        let mut by_lanes = fold_by_lanes(&lanes, &points, &thresholds);
        by_lanes = by_lanes.combine(&fold_by_lanes(&more, &more_points, &thresholds));
        assert_eq!(bits(&by_lanes), bits(&by_sample), "round {round}");
    }
}

#[test]
fn the_fold_comparison_sees_a_lane_that_changes_class() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let thresholds = Thresholds::default();
    let (mut lanes, points) = batch(&mut rng, N);
    let lane = (0..N)
        .find(|&lane| lanes.reasons[lane] == 0 && lanes.lci[lane] > 0.0)
        .unwrap();
    let before = fold_by_sample(&lanes, &points, &thresholds);
    lanes.reasons[lane] = REASON_ASSEMBLY_MODE_BIT;
    assert_ne!(
        bits(&fold_by_lanes(&lanes, &points, &thresholds)),
        bits(&before)
    );
}

/// Writes `rows` rows of `width` lanes (row r from lane r·width) into columns of
/// `rows × stride` samples, with `write_lanes` (its lanes from `shift`) or lane by lane with
/// `write_sample`.
fn written(
    lanes: &LaneSamples<N>,
    rows: usize,
    width: usize,
    stride: usize,
    by_lanes: bool,
    shift: usize,
) -> (Vec<u16>, Vec<Vec<u32>>) {
    let len = rows * stride;
    let mut reasons = vec![7u16; len];
    let mut metrics = vec![vec![0.5f32; len]; METRICS.len()];
    let mut joints = [vec![0.25f32; len], vec![0.25f32; len], vec![0.25f32; len]];
    {
        let [q0, q1, q2] = &mut joints;
        let mut columns = SlabColumns {
            reasons: &mut reasons,
            metrics: metrics.iter_mut().map(Vec::as_mut_slice).collect(),
            roundtrip: None,
            dynamics: Vec::new(),
            joints: Some([q0.as_mut_slice(), q1.as_mut_slice(), q2.as_mut_slice()]),
        };
        let mut metric_lanes = MetricLanes::<N>::default();
        metric_lanes.fill(lanes, N);
        if by_lanes {
            let shape = [rows, width];
            columns.write_lanes([3, stride], &metric_lanes, &lanes.q, shift, shape);
        } else {
            for row in 0..rows {
                for at in 0..width {
                    columns.write_sample(row * stride + 3 + at, &lanes.sample(row * width + at));
                }
            }
        }
    }
    let floats = metrics
        .iter()
        .chain(joints.iter())
        .map(|column| column.iter().map(|v| v.to_bits()).collect())
        .collect();
    (reasons, floats)
}

#[test]
fn lane_writes_are_sample_writes_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for (rows, width) in [(8, 16), (3, 5), (1, 1), (5, 13)] {
        let (lanes, _) = batch(&mut rng, N);
        let stride = width + 9;
        assert_eq!(
            written(&lanes, rows, width, stride, true, 0),
            written(&lanes, rows, width, stride, false, 0),
            "{rows} rows of {width}"
        );
    }
}

#[test]
fn the_write_comparison_sees_lanes_one_off() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let (lanes, _) = batch(&mut rng, N);
    assert_ne!(
        written(&lanes, 4, 16, 20, true, 1),
        written(&lanes, 4, 16, 20, false, 0)
    );
}
