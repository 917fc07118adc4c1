//! The reference written over lanes (`evaluate_lanes`, the CPU evaluator's tiles and tile
//! skip) against the scalar reference as it was before, kept here as the oracle: classes,
//! reason bits and counts identical, the f64 metrics and sums to 1e-12 relative, over random
//! geometries with and without ball-joint cones. And a CPU map is the same bit for bit on 1
//! and on 2 threads. Each comparison is also run against a perturbed oracle, to show that it
//! can fail.

mod common;

use common::{cpu_slab, grid_of};

use deltaspace_map::contract::{LayerOp, LAYER_REDUCTIONS};
use deltaspace_map::{LayerStats, SlabRecords, Thresholds};
use deltaspace_model::{
    evaluate, evaluate_lanes, GridSpec, LaneNeeds, LanePoints, LaneSamples, Model, Point, Sample,
};

/// The scalar reference before the lanes, verbatim but for names.
mod cpu_oracle;
use cpu_oracle as oracle;

const RELATIVE: f64 = 1e-12;

/// |a − b| ≤ 1e-12 · max(|b|, scale).
fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= RELATIVE * b.abs().max(scale) || (a.is_nan() && b.is_nan())
}

/// What differs between `found` and the oracle's `expected` at one point (empty if nothing):
/// the class and reason bits exactly, the joint values, the singular values (relative to
/// σmax), lci, t1 and t2 (in [0, 1]) and the other metrics (relative, mm or degrees) to 1e-12.
fn differences(found: &Sample, expected: &Sample, rod_length: f64) -> Vec<String> {
    let mut out = Vec::new();
    if found.reachable != expected.reachable || found.reasons != expected.reasons {
        out.push(format!(
            "class {} {:#x} vs {} {:#x}",
            found.reachable, found.reasons, expected.reachable, expected.reasons
        ));
        return out;
    }
    let mut check = |name: &str, a: f64, b: f64, scale: f64| {
        if !close(a, b, scale) {
            out.push(format!("{name} {a:e} vs {b:e}"));
        }
    };
    for leg in 0..3 {
        check("q", found.q[leg], expected.q[leg], rod_length);
    }
    check(
        "reach_margin",
        found.reach_margin,
        expected.reach_margin,
        1.0,
    );
    let sigma = expected.sigma_max;
    check("sigma_max", found.sigma_max, expected.sigma_max, sigma);
    check("sigma_min", found.sigma_min, expected.sigma_min, sigma);
    for (name, a, b) in [
        ("lci", found.lci, expected.lci),
        ("t1", found.t1, expected.t1),
        ("t2", found.t2, expected.t2),
    ] {
        check(name, a, b, 1.0);
    }
    check(
        "ball_joint_deg",
        found.ball_joint_deg,
        expected.ball_joint_deg,
        1.0,
    );
    check(
        "stroke_margin",
        found.stroke_margin,
        expected.stroke_margin,
        1.0,
    );
    out
}

fn grid_points(grid: &GridSpec) -> Vec<[f64; 3]> {
    let mut points = Vec::with_capacity(grid.len() as usize);
    for k in 0..grid.nz() {
        for j in 0..grid.ny() {
            for i in 0..grid.nx() {
                points.push(grid.position(i, j, k));
            }
        }
    }
    points
}

/// Random robots, at least `cones` of them with a ball-joint cone and as many without.
fn robots() -> Vec<Model> {
    let robots: Vec<Model> = common::random_robots(2026, 40)
        .into_iter()
        .map(|(_, model)| model)
        .collect();
    let with_cone = robots
        .iter()
        .filter(|m| m.ball_joint_cone_deg().is_some())
        .count();
    assert!(
        with_cone >= 4 && robots.len() - with_cone >= 4,
        "{with_cone} of {}",
        robots.len()
    );
    robots
}

/// Mismatches of `evaluate` and of 64-lane batches against `oracle_model`'s oracle.
fn point_mismatches(model: &Model, oracle_model: &Model, points: &[[f64; 3]]) -> Vec<String> {
    let mut out = Vec::new();
    let rod = model.rod_length();
    for chunk in points.chunks(64) {
        let mut lanes = LanePoints::<64>::default();
        for p in chunk {
            lanes.push(*p);
        }
        let mut batch = LaneSamples::default();
        evaluate_lanes(model, &lanes, LaneNeeds::ALL, &mut batch);
        for (lane, p) in chunk.iter().enumerate() {
            let expected = oracle::evaluate(oracle_model, Point::from_array(*p));
            for (what, found) in [
                ("evaluate", evaluate(model, Point::from_array(*p))),
                ("lanes", batch.sample(lane)),
            ] {
                for difference in differences(&found, &expected, rod) {
                    out.push(format!("{what} at {p:?}: {difference}"));
                }
            }
        }
    }
    out
}

#[test]
fn lanes_match_the_scalar_oracle() {
    let mut reachable = [0u64; 2];
    for model in robots() {
        let grid = grid_of(&model, 30_000);
        let points = grid_points(&grid);
        let mismatches = point_mismatches(&model, &model, &points);
        assert!(
            mismatches.is_empty(),
            "{:?}: {:#?}",
            model.geometry(),
            &mismatches[..mismatches.len().min(10)]
        );
        let cone = model.ball_joint_cone_deg().is_some() as usize;
        reachable[cone] += points
            .iter()
            .filter(|p| evaluate(&model, Point::from_array(**p)).reachable)
            .count() as u64;
    }
    // Both kinds of robot had reachable samples to compare metrics at.
    assert!(reachable.iter().all(|&count| count > 1000), "{reachable:?}");
}

#[test]
fn the_point_comparison_can_fail() {
    let model = common::igus();
    let points = grid_points(&grid_of(&model, 20_000));
    let mut geometry = model.linear().unwrap().geometry.clone();
    geometry.rod_length *= 1.0 + 1e-10;
    let perturbed = Model::new(&geometry).unwrap();
    assert!(!point_mismatches(&model, &perturbed, &points).is_empty());
}

/// The reductions of each layer from the oracle's samples, folded in grid order.
fn oracle_layers(model: &Model, grid: &GridSpec, thresholds: &Thresholds) -> Vec<LayerStats> {
    (0..grid.nz())
        .map(|k| {
            let mut stats = LayerStats::default();
            for j in 0..grid.ny() {
                for i in 0..grid.nx() {
                    let p = grid.position(i, j, k);
                    stats.add_sample(
                        &oracle::evaluate(model, Point::from_array(p)),
                        p,
                        thresholds,
                    );
                }
            }
            stats
        })
        .collect()
}

/// Differences of the CPU evaluator's layers from the oracle's: counts and the smallest
/// unreachable r² exactly, sums to 1e-12 relative, the extremes (σmin) to 1e-12 of σmax.
fn layer_mismatches(found: &[LayerStats], expected: &[LayerStats]) -> Vec<String> {
    let mut out = Vec::new();
    assert_eq!(found.len(), expected.len());
    for (k, (a, b)) in found.iter().zip(expected).enumerate() {
        for (index, reduction) in LAYER_REDUCTIONS.iter().enumerate() {
            let (x, y) = (a.get(index), b.get(index));
            let same = match reduction.op {
                LayerOp::SumReachable { .. } => x == y || close(x, y, 0.0),
                // A singular value is good to ε·σmax, and σmax ≥ 1 (each row ρᵢ/(ρᵢ·wᵢ) of J
                // is at least 1 long): held to 1e-12 of 1.
                LayerOp::MinReachable { .. } | LayerOp::MaxReachable { .. } => {
                    x == y || close(x, y, 1.0)
                }
                _ => x == y,
            };
            if !same {
                out.push(format!("layer {k} {}: {x:e} vs {y:e}", reduction.name));
            }
        }
    }
    out
}

#[test]
fn cpu_maps_match_the_scalar_oracle() {
    let thresholds = Thresholds::default();
    let mut checked = [0usize; 2];
    for model in robots() {
        let grid = grid_of(&model, 40_000);
        let expected = oracle_layers(&model, &grid, &thresholds);
        // Summary-only (tile skip and leg exits where there is no cone), then a full map.
        let summary = cpu_slab(&model, &grid, None, true);
        let mismatches = layer_mismatches(&summary, &expected);
        assert!(
            mismatches.is_empty(),
            "summary {:?}: {mismatches:#?}",
            model.geometry()
        );
        let mut records = SlabRecords::default();
        let full = cpu_slab(&model, &grid, Some(&mut records), true);
        let mismatches = layer_mismatches(&full, &expected);
        assert!(
            mismatches.is_empty(),
            "full {:?}: {mismatches:#?}",
            model.geometry()
        );
        // The records' classes and reason bits are the oracle's.
        assert_eq!(records.arrays.len(), grid.len() as usize);
        for (&reasons, p) in records.arrays.reasons.iter().zip(grid_points(&grid)) {
            let sample = oracle::evaluate(&model, Point::from_array(p));
            assert_eq!(reasons, sample.reasons, "at {p:?}");
        }
        checked[model.ball_joint_cone_deg().is_some() as usize] += 1;
    }
    assert!(checked.iter().all(|&n| n > 0), "{checked:?}");
}

#[test]
fn the_layer_comparison_can_fail() {
    let model = common::igus();
    let grid = grid_of(&model, 20_000);
    let expected = oracle_layers(&model, &grid, &Thresholds::default());
    let found = cpu_slab(&model, &grid, None, true);
    assert!(layer_mismatches(&found, &expected).is_empty());
    // One sample's lci off by 1e-11 of the layer's sum, and one count off by one.
    let mut nudged = found.clone();
    let k = nudged
        .iter()
        .position(|layer| layer.reachable() > 0)
        .unwrap();
    let lci_sum = deltaspace_map::contract::layer_reduction_index("lci_sum");
    nudged[k].values[lci_sum] *= 1.0 + 1e-11;
    assert_eq!(layer_mismatches(&nudged, &expected).len(), 1);
    let mut counted = found;
    counted[k].values[0] += 1.0;
    assert_eq!(layer_mismatches(&counted, &expected).len(), 1);
}

/// Every layer value's bits and every per-sample value's bits (the reason bits first).
fn map_bits(layers: &[LayerStats], records: &SlabRecords) -> (Vec<u64>, Vec<u32>) {
    let values = layers
        .iter()
        .flat_map(|layer| layer.values.map(f64::to_bits))
        .collect();
    let arrays = &records.arrays;
    let words = (arrays.reasons.iter().map(|&r| r as u32))
        .chain(arrays.metrics.iter().flatten().map(|v| v.to_bits()))
        .chain(records.joints.iter().flatten().map(|v| v.to_bits()))
        .collect();
    (values, words)
}

fn map_on_threads(threads: usize, model: &Model, grid: &GridSpec) -> [(Vec<u64>, Vec<u32>); 2] {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let summary = cpu_slab(model, grid, None, true);
        let mut records = SlabRecords::default();
        let full = cpu_slab(model, grid, Some(&mut records), true);
        [
            map_bits(&summary, &SlabRecords::default()),
            map_bits(&full, &records),
        ]
    })
}

#[test]
fn cpu_maps_are_the_same_on_one_and_two_threads() {
    for model in robots().into_iter().take(6).chain([common::igus()]) {
        let grid = grid_of(&model, 60_000);
        let one = map_on_threads(1, &model, &grid);
        let two = map_on_threads(2, &model, &grid);
        assert!(one == two, "{:?}", model.geometry());
        assert_eq!(two, map_on_threads(2, &model, &grid), "run to run");
        // The comparison sees one bit of one record.
        let mut flipped = two.clone();
        flipped[1].1[7] ^= 1;
        assert!(one != flipped);
    }
}
