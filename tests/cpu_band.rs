//! The CPU evaluator writes a full map's tiles into bands of at most 1024 samples a row and
//! streams each band to the arrays (crates/map/src/cpu_band.rs): a grid wider than a band,
//! with a partial last band and a partial last row of tiles, holds in every column exactly
//! what the one-lane evaluation writes sample by sample; and the comparison is shown to fail
//! when the expected samples are one off.

mod common;

use deltaspace_map::SlabRecords;
use deltaspace_model::{evaluate, snapped_default_box, GridSpec, Model, Point};

/// 1100 samples along x (a whole band and a partial one), 11 rows (a whole row of tiles and
/// a partial one), 2 layers, across the middle of `model`'s workspace.
fn wide_grid(model: &Model) -> GridSpec {
    let step = 0.6;
    let whole = snapped_default_box(model, 5.0);
    let z = 0.5 * (whole[4] + whole[5]);
    let bounds = [
        -329.7,
        -329.7 + 1099.0 * step,
        -3.0,
        -3.0 + 10.0 * step,
        z,
        z + step,
    ];
    let grid = GridSpec::from_box(bounds, step).unwrap();
    assert_eq!(grid.dims, [1100, 11, 2], "{grid:?}");
    grid
}

/// The CPU evaluator's full map of `grid`, with the joint values.
fn cpu_records(model: &Model, grid: &GridSpec) -> SlabRecords {
    let mut records = SlabRecords::default();
    common::cpu_slab(model, grid, Some(&mut records), true);
    records
}

/// The slab's records written sample by sample from the one-lane evaluation at sample
/// `index + shift`'s point.
fn one_lane_records(model: &Model, grid: &GridSpec, shift: usize) -> SlabRecords {
    let slab = common::whole_slab(model, grid, true);
    let mut records = SlabRecords::default();
    let mut columns = records.columns(&slab);
    let nx = grid.nx() as usize;
    let layer = grid.layer_len() as usize;
    for index in 0..grid.len() as usize {
        let at = (index + shift) % grid.len() as usize;
        let (i, j, k) = (at % nx, at % layer / nx, at / layer);
        let p = grid.position(i as u32, j as u32, k as u32);
        columns.write_sample(index, &evaluate(model, Point::from_array(p)));
    }
    drop(columns);
    records
}

#[test]
fn banded_writes_are_the_one_lane_evaluation_in_every_column() {
    let model = common::igus();
    let grid = wide_grid(&model);
    let records = cpu_records(&model, &grid);
    let expected = one_lane_records(&model, &grid, 0);
    let reachable = expected.arrays.reasons.iter().filter(|&&r| r == 0).count();
    assert!(
        reachable > 1000 && reachable < grid.len() as usize - 1000,
        "{reachable} of {} reachable",
        grid.len()
    );
    let differing = (0..grid.len() as usize)
        .filter(|&index| {
            let (a, b) = (&records.arrays, &expected.arrays);
            a.reasons[index] != b.reasons[index]
                || a.metrics
                    .iter()
                    .zip(&b.metrics)
                    .any(|(a, b)| a[index].to_bits() != b[index].to_bits())
                || records.q(index).map(f32::to_bits) != expected.q(index).map(f32::to_bits)
        })
        .collect::<Vec<_>>();
    assert!(
        differing.is_empty(),
        "{} samples differ, first {:?}",
        differing.len(),
        &differing[..differing.len().min(8)]
    );
    assert!(records == expected);
}

#[test]
fn the_band_comparison_can_fail() {
    let model = common::igus();
    let grid = wide_grid(&model);
    assert!(cpu_records(&model, &grid) != one_lane_records(&model, &grid, 1));
}
