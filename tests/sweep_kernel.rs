//! The summary kernel (shaders/map_summary.wgsl), which runs sweeps and summary-only maps:
//! its per-layer reductions equal the map kernel's bit for bit on both workgroup shapes
//! (tiles whose leg test it skips included), it counts the samples it evaluates, and its
//! workgroup lci sums carry past 32 bits (its structs' layouts: tests/shaders.rs).

mod common;

use deltaspace_gpu::GpuContext;
use deltaspace_gpu::{SummaryKernel, TileShape};
use deltaspace_map::contract::LEG_FAILURE_BITS;
use deltaspace_map::{compute_map, MapOptions, NoProgress};
use deltaspace_model::GridSpec;
use deltaspace_model::{evaluate, LinearGeometry, Model, Point};

/// The kernel skips tiles no leg can reach and samples that fail a leg; over random robots
/// (a third with a ball-joint cone, which turns the skipping off) and both workgroup shapes
/// its per-layer reductions are exactly those of the map kernel.
#[test]
fn gpu_sweep_layers_equal_the_map_kernel_on_random_robots() {
    let Some(mut map) = common::gpu() else { return };
    let models: Vec<Model> = common::random_robots(7, 6)
        .into_iter()
        .map(|(_, model)| model)
        .collect();
    let refs: Vec<&Model> = models.iter().collect();
    let grid = GridSpec::from_box([-420.0, 420.0, -420.0, 420.0, -150.0, 700.0], 14.0).unwrap();
    let thresholds = Default::default();
    // A full map runs the map kernel (workspace.wgsl); summary-only maps would run this one.
    let options = MapOptions::unlimited(thresholds, true);
    let expected: Vec<_> = models
        .iter()
        .map(|m| {
            compute_map(&mut map, m, &grid, &options, &NoProgress)
                .unwrap()
                .layers
        })
        .collect();
    assert!(
        expected
            .iter()
            .filter(|l| l.iter().any(|s| s.reachable() > 0))
            .count()
            >= 3
    );
    // llvmpipe's at 256 bits (8 lanes) and at 512 (16), and a GPU's.
    let shapes = [
        TileShape::for_cpu(8),
        TileShape::for_cpu(16),
        TileShape::GPU,
    ];
    for tile in shapes {
        let mut sweeper = SummaryKernel::with_tile(GpuContext::new(None).unwrap(), tile).unwrap();
        let got = sweeper
            .evaluate_batch(&refs, &grid, thresholds, None)
            .unwrap();
        for (i, (got, expected)) in got.iter().zip(&expected).enumerate() {
            assert_eq!(got, expected, "robot {i}, tile {tile:?}");
        }
        // The comparison can fail: one robot's layers are not another's.
        assert_ne!(got[0], expected[1]);
    }
    // A layer wider than 32 tiles of the CPU shape: two groups of tiles per row of tiles, the
    // second partial.
    let igus = common::igus();
    let b = deltaspace_model::default_box(&igus);
    let wide = GridSpec::from_box([b[0], b[1], -40.0, 40.0, 380.0, 392.0], 0.75).unwrap();
    for cpu in &shapes[..2] {
        let tiles_x = wide.nx().div_ceil(cpu.lanes_x);
        let per_group = cpu.tiles_per_group;
        assert!(tiles_x > per_group && !tiles_x.is_multiple_of(per_group));
    }
    let expected = compute_map(&mut map, &igus, &wide, &options, &NoProgress)
        .unwrap()
        .layers;
    assert!(expected.iter().all(|l| l.reachable() > 0));
    for tile in shapes {
        let mut sweeper = SummaryKernel::with_tile(GpuContext::new(None).unwrap(), tile).unwrap();
        let got = sweeper
            .evaluate_batch(&[&igus], &wide, thresholds, None)
            .unwrap();
        assert_eq!(got[0], expected, "wide grid, tile {tile:?}");
    }
}

/// The CPU shapes skip the leg test of a tile whose four corner samples pass every leg
/// (`corners_pass`); a leg's reach is not convex, so such a tile can hold samples that fail a
/// leg all the same. Such tiles are found in layers of `bench`'s igus grid; a grid of one of
/// them alone, where those samples are the only unreachable ones and so give the layer's
/// centred disc, has the map kernel's layers, bit for bit.
#[test]
fn tiles_whose_corners_pass_fold_their_leg_failures() {
    let Some(mut map) = common::gpu() else { return };
    let igus = common::igus();
    // `deltaspace bench --size 180`'s grid (step 1.983 mm), its layers 30–37.
    let step = deltaspace_model::step_for_samples(
        &deltaspace_model::snapped_default_box(&igus, 1.0),
        180u64.pow(3),
    );
    let mut b = deltaspace_model::snapped_default_box(&igus, step);
    b[4] += 30.0 * step;
    b[5] = b[4] + 7.5 * step;
    let layers = GridSpec::from_box(b, step).unwrap();
    let options = MapOptions::unlimited(Default::default(), true);
    for lanes in [8, 16] {
        let tile = TileShape::for_cpu(lanes);
        let found = tiles_failing_inside(&igus, &layers, &tile);
        eprintln!("{} such tiles, {tile:?}", found.len());
        let &[i, j, k] = found.first().expect("a tile that exercises the shortcut");
        let corner = layers.position(i, j, k);
        let (width, height) = (tile.lanes_x as f64, (tile.lanes_y * tile.rows) as f64);
        let one = GridSpec::from_box(
            [
                corner[0],
                corner[0] + (width - 0.5) * step,
                corner[1],
                corner[1] + (height - 0.5) * step,
                corner[2],
                corner[2] + 0.5 * step,
            ],
            step,
        )
        .unwrap();
        assert_eq!(
            (one.nx(), one.ny(), one.nz()),
            (tile.lanes_x, tile.lanes_y * tile.rows, 1)
        );
        let expected = compute_map(&mut map, &igus, &one, &options, &NoProgress)
            .unwrap()
            .layers;
        assert!(
            expected[0].min_unreachable_radius().is_some(),
            "{expected:?}"
        );
        let mut sweeper = SummaryKernel::with_tile(GpuContext::new(None).unwrap(), tile).unwrap();
        let got = sweeper
            .evaluate_batch(&[&igus], &one, Default::default(), None)
            .unwrap()
            .remove(0);
        assert_eq!(got, expected, "{tile:?}");
    }
}

/// The first samples (i, j, k) of the whole tiles of `tile`'s shape over `grid` whose four corner
/// samples pass every leg and that hold a sample failing one (f64 reference):
/// map_summary.wgsl's `corners_pass` skips such a tile's leg test, so that sample is evaluated
/// whole and must fold as a leg failure.
fn tiles_failing_inside(model: &Model, grid: &GridSpec, tile: &TileShape) -> Vec<[u32; 3]> {
    let fails = |i: u32, j: u32, k: u32| {
        u32::from(evaluate(model, Point::from_array(grid.position(i, j, k))).reasons)
            & LEG_FAILURE_BITS
            != 0
    };
    let (width, height) = (tile.lanes_x, tile.lanes_y * tile.rows);
    let mut found = Vec::new();
    for k in 0..grid.nz() {
        for j0 in (0..grid.ny()).step_by(height as usize) {
            for i0 in (0..grid.nx()).step_by(width as usize) {
                // Whole tiles only: the one-tile grid made of one is whole.
                if i0 + width > grid.nx() || j0 + height > grid.ny() {
                    continue;
                }
                let (i1, j1) = (i0 + width - 1, j0 + height - 1);
                let corners = [(i0, j0), (i1, j0), (i0, j1), (i1, j1)];
                if corners.iter().any(|&(i, j)| fails(i, j, k)) {
                    continue;
                }
                if (j0..=j1).any(|j| (i0..=i1).any(|i| fails(i, j, k))) {
                    found.push([i0, j0, k]);
                }
            }
        }
    }
    found
}

/// The kernel counts the samples it evaluated (`deltaspace bench` counts flops from it): on
/// igus whole tiles are skipped, yet every reachable sample was evaluated; with a ball-joint
/// cone the shortcuts are off and every sample is.
#[test]
fn evaluated_samples_are_counted() {
    let Some(gpu) = common::gpu() else { return };
    let mut sweeper = SummaryKernel::new(gpu.context().clone()).unwrap();
    let igus = common::igus();
    let grid = GridSpec::from_box(deltaspace_model::default_box(&igus), 4.0).unwrap();
    let layers = sweeper
        .evaluate_batch(&[&igus], &grid, Default::default(), None)
        .unwrap()
        .remove(0);
    let evaluated = sweeper.take_samples_evaluated();
    let reachable: u64 = layers.iter().map(|l| l.reachable()).sum();
    eprintln!(
        "{evaluated} of {} evaluated, {reachable} reachable",
        grid.len()
    );
    assert!(reachable > 0 && evaluated >= reachable);
    assert!(evaluated < grid.len() / 2, "tiles must be skipped");
    assert_eq!(sweeper.take_samples_evaluated(), 0, "taken");
    let coned = Model::new(&deltaspace_model::LinearGeometry {
        ball_joint_cone_deg: Some(60.0),
        ..deltaspace_model::LinearGeometry::igus_delta_360()
    })
    .unwrap();
    sweeper
        .evaluate_batch(&[&coned], &grid, Default::default(), None)
        .unwrap();
    assert_eq!(sweeper.take_samples_evaluated(), grid.len());
}

/// A CPU-shape workgroup sums the lci of 32 tiles (8192 samples at 8 lanes, 16384 at 16)
/// before its global atomics. Near an isotropic pose (rods at 54.7° from vertical rails,
/// lci ≈ 1) that sum passes 2^32 in fixed point, and its carry must reach the layer sums
/// exactly as the map kernel's per-sample sums do.
#[test]
fn workgroup_lci_sums_carry_past_32_bits() {
    let Some(mut map) = common::gpu() else { return };
    let isotropic = Model::new(&LinearGeometry {
        rod_length: 130.0,
        ..LinearGeometry::kossel_mini()
    })
    .unwrap();
    let z = deltaspace_model::default_box(&isotropic)[4..]
        .iter()
        .sum::<f64>()
        / 2.0;
    let z = z.round();
    for lanes in [8, 16] {
        let tile = TileShape::for_cpu(lanes);
        // One workgroup's (32 · lanes) × 32 samples per layer.
        let half_x = 1.6 * lanes as f64;
        let grid = GridSpec::from_box([-half_x, half_x - 0.1, -1.6, 1.5, z, z + 0.2], 0.1).unwrap();
        assert_eq!(
            (grid.nx(), grid.ny()),
            (
                tile.lanes_x * tile.tiles_per_group,
                tile.lanes_y * tile.rows
            )
        );
        let options = MapOptions::unlimited(Default::default(), true);
        let expected = compute_map(&mut map, &isotropic, &grid, &options, &NoProgress)
            .unwrap()
            .layers;
        let per_layer = (grid.nx() * grid.ny()) as u64;
        for layer in &expected {
            assert_eq!(layer.reachable(), per_layer);
            assert!(layer.lci_sum() * 1048576.0 > 2f64.powi(32), "{layer:?}");
        }
        let mut sweeper = SummaryKernel::with_tile(GpuContext::new(None).unwrap(), tile).unwrap();
        let got = sweeper
            .evaluate_batch(&[&isotropic], &grid, Default::default(), None)
            .unwrap()
            .remove(0);
        assert_eq!(got, expected, "{tile:?}");
    }
}
