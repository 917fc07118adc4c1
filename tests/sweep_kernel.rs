//! The sweep kernel (shaders/sweep.wgsl), which also runs every summary-only map: its per-layer
//! reductions equal the map kernel's bit for bit on both workgroup shapes, it counts the
//! samples it evaluates, and its workgroup lci sums carry past 32 bits (its structs' layouts:
//! tests/shaders.rs).

mod common;

use deltaspace_gpu::GpuContext;
use deltaspace_gpu::{SummaryKernel, TileShape};
use deltaspace_map::{compute_map, MapOptions, NoProgress};
use deltaspace_model::GridSpec;
use deltaspace_model::{LinearGeometry, Model};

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
