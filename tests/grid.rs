//! The default box contains the reachable set: a fine map over it has no reachable sample on
//! any face, for the presets and for random geometries; and the capsule box it starts from is
//! never cut by the tightening.

mod common;

use deltaspace_map::{compute_map, CpuEvaluator, MapOptions, NoProgress, Thresholds};
use deltaspace_model::Model;
use deltaspace_model::{capsule_box, default_box, GridError, GridSpec, LinearGeometry};

fn reachable_on_faces(model: &Model, bounds: [f64; 6], step: f64) -> (u64, u64) {
    let grid = GridSpec::from_box(bounds, step).unwrap();
    let options = MapOptions::unlimited(Thresholds::default(), true);
    let map = compute_map(&mut CpuEvaluator, model, &grid, &options, &NoProgress).unwrap();
    let arrays = map.arrays.unwrap();
    let [nx, ny, nz] = grid.dims;
    let mut on_faces = 0;
    let mut total = 0;
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let index = (i + nx * (j + ny * k)) as usize;
                if arrays.reasons[index] == 0 {
                    total += 1;
                    let face =
                        i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1;
                    on_faces += face as u64;
                }
            }
        }
    }
    (on_faces, total)
}

fn assert_contains(geometry: &LinearGeometry) {
    let model = Model::new(geometry).unwrap();
    let bounds = default_box(&model);
    let capsule = capsule_box(&model);
    for axis in 0..3 {
        assert!(
            bounds[2 * axis] < bounds[2 * axis + 1],
            "{}: empty box {bounds:?}",
            geometry.name
        );
        if axis == 2 {
            let margin = 2.0
                * (capsule[5] - capsule[4])
                    .max(capsule[1] - capsule[0])
                    .max(capsule[3] - capsule[2])
                / 96.0;
            assert!(
                bounds[4] >= capsule[4] - margin - 1e-9 && bounds[5] <= capsule[5] + margin + 1e-9,
                "z stays within two coarse cells of the capsule box"
            );
        }
    }
    let extent = (0..3)
        .map(|a| bounds[2 * a + 1] - bounds[2 * a])
        .fold(0.0, f64::max);
    let (on_faces, total) = reachable_on_faces(&model, bounds, extent / 120.0);
    assert!(
        total > 0,
        "{}: nothing reachable in {bounds:?}",
        geometry.name
    );
    assert_eq!(
        on_faces, 0,
        "{}: {on_faces} of {total} reachable samples on the faces of {bounds:?}",
        geometry.name
    );
}

#[test]
fn presets_fit_their_default_box() {
    assert_contains(&LinearGeometry::igus_delta_360());
    assert_contains(&LinearGeometry::kossel_mini());
}

#[test]
fn random_geometries_fit_their_default_box() {
    let robots = common::random_robots(11, 12);
    for (geometry, _) in &robots {
        assert_contains(geometry);
    }
    let checked = robots.len();
    assert!(checked >= 10, "{checked}");
}

/// The check can fail: a box cut through the workspace has reachable samples on its faces.
#[test]
fn a_cut_box_is_detected() {
    let model = Model::new(&LinearGeometry::igus_delta_360()).unwrap();
    let mut bounds = default_box(&model);
    bounds[5] = 420.0;
    let (on_faces, _) = reachable_on_faces(&model, bounds, 6.0);
    assert!(on_faces > 0);
}

#[test]
fn grids_cover_their_box_and_refuse_bad_input() {
    let grid = GridSpec::from_box([-10.0, 10.0, -10.0, 10.0, 0.0, 5.0], 0.5).unwrap();
    assert_eq!(grid.dims, [41, 41, 11]);
    assert_eq!(grid.bounds(), [-10.0, 10.0, -10.0, 10.0, 0.0, 5.0]);
    assert_eq!(grid.position(20, 20, 0), [0.0, 0.0, 0.0]);
    assert!(GridSpec::from_box([0.0, 1.0, 0.0, 1.0, 0.0, 1.0], 0.0).is_err());
    assert!(GridSpec::from_box([0.0, 1.0, 0.0, 1.0, 0.0, 1.0], f64::NAN).is_err());
    assert!(GridSpec::from_box([1.0, 0.0, 0.0, 1.0, 0.0, 1.0], 0.1).is_err());
    assert!(GridSpec::from_box([0.0, 1.0, 0.0, 1.0, 0.0, f64::INFINITY], 0.1).is_err());
    assert!(
        GridSpec::from_box([0.0, 1e6, 0.0, 1e6, 0.0, 1.0], 1e-3).is_err(),
        "a layer beyond u32 is refused"
    );
    // A grid too large names the step and the smallest step that fits, and that step fits.
    for (bounds, step) in [
        ([-400.0, 400.0, -300.0, 500.0, 0.0, 10.0], 1e-3),
        ([0.0, 1e6, 0.0, 1.0, 0.0, 1.0], 1e-4),
    ] {
        let err = GridSpec::from_box(bounds, step).unwrap_err();
        let GridError::TooManySamples { min_step, .. } = err else {
            panic!("{err}")
        };
        let message = err.to_string();
        assert!(
            message.contains(&format!("step = {step} mm gives")),
            "{message}"
        );
        let printed: f64 = message
            .split("at least ")
            .nth(1)
            .and_then(|rest| rest.split(' ').next())
            .unwrap()
            .parse()
            .unwrap();
        assert!(printed >= min_step * (1.0 - 1e-9), "{message}");
        GridSpec::from_box(bounds, printed).unwrap_or_else(|err| panic!("{printed}: {err}"));
        // The bound is the continuous one (it ignores the floor of each axis's count), so it
        // is safe and close: a tenth less is refused.
        assert!(
            GridSpec::from_box(bounds, min_step * 0.9).is_err(),
            "{min_step} is near the smallest"
        );
    }
}
