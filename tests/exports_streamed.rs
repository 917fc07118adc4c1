//! The exports written slab by slab (`ArrayFiles`, what `map` streams its full maps to) are
//! the files `write_npy` and `write_vti` write from the whole arrays, byte for byte, whatever
//! the order and size of the slabs; and a map whose slabs did not all arrive leaves nothing.

use std::path::Path;

use deltaspace_map::contract::{ArrayDecl, ArraySource, MapDynamics, ARRAYS};
use deltaspace_map::export::{write_npy, write_vti, ArrayData, ArrayFiles, GridFrame, NamedArray};
use deltaspace_map::{
    compute_map, compute_map_into, CpuEvaluator, MapArrays, MapOptions, NoProgress, Thresholds,
};
use deltaspace_model::{
    snapped_default_box, Geometry, GridSpec, LinearGeometry, Model, RobotMasses,
};

fn igus_dynamics(effort_max: Option<f64>) -> MapDynamics {
    MapDynamics {
        masses: RobotMasses::Linear(LinearGeometry::igus_delta_360().masses.unwrap()),
        accel_mm_s2: 19620.0,
        effort_max,
    }
}

/// The igus preset and a coarse grid of its default box (the workspace's edge inside it).
fn small_map() -> (Model, GridSpec) {
    let model = Model::new(&Geometry::igus_delta_360()).expect("preset");
    let grid = GridSpec::from_box(snapped_default_box(&model, 24.0), 24.0).expect("grid");
    (model, grid)
}

fn frame(grid: &GridSpec) -> GridFrame {
    deltaspace_map::grid_frame(grid)
}

/// Every exported array of `arrays` (as `decls` names them) written whole into `dir` by
/// the one-shot writers.
fn write_whole(dir: &Path, grid: &GridSpec, arrays: &MapArrays, decls: &[ArrayDecl]) {
    let reachable = arrays.reachable();
    let named: Vec<NamedArray> = decls
        .iter()
        .map(|decl| NamedArray {
            name: decl.name,
            data: match decl.source {
                ArraySource::Reachable => ArrayData::U8(&reachable),
                ArraySource::Reasons => ArrayData::U16(&arrays.reasons),
                ArraySource::Metric(index) => ArrayData::F32(arrays.metric(index)),
                ArraySource::RoundTrip => ArrayData::F32(&arrays.roundtrip_mm),
                ArraySource::Dynamics(index) => ArrayData::F32(arrays.dynamics_value(index)),
            },
        })
        .collect();
    let dims = frame(grid).dims;
    for array in &named {
        write_npy(&dir.join(format!("{}.npy", array.name)), dims, &array.data).expect("npy");
    }
    write_vti(&dir.join("workspace.vti"), &frame(grid), &named).expect("vti");
}

/// The files of `a` and `b` that differ, or that one lacks.
fn differences(a: &Path, b: &Path) -> Vec<String> {
    let names = |dir: &Path| -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .expect("dir")
            .map(|entry| {
                entry
                    .expect("entry")
                    .file_name()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        names.sort();
        names
    };
    let (left, right) = (names(a), names(b));
    let mut found: Vec<String> = left
        .iter()
        .filter(|name| !right.contains(name))
        .chain(right.iter().filter(|name| !left.contains(name)))
        .cloned()
        .collect();
    for name in left.iter().filter(|name| right.contains(name)) {
        if std::fs::read(a.join(name)).ok() != std::fs::read(b.join(name)).ok() {
            found.push(name.clone());
        }
    }
    found
}

/// The map's arrays written by `ArrayFiles` in slabs of `slab` samples, taken in `order`.
fn write_streamed(
    dir: &Path,
    grid: &GridSpec,
    arrays: &MapArrays,
    decls: &[ArrayDecl],
    slab: usize,
    reverse: bool,
) {
    let mut files = ArrayFiles::create(dir, &frame(grid), decls).expect("create");
    let len = arrays.reasons.len();
    let mut ranges: Vec<std::ops::Range<usize>> = (0..len)
        .step_by(slab)
        .map(|at| at..(at + slab).min(len))
        .collect();
    if reverse {
        ranges.reverse();
    }
    for range in ranges {
        files.write(arrays, range).expect("write");
    }
    files.persist(&NoProgress).expect("persist");
}

#[test]
fn streamed_exports_are_the_whole_arrays_written_at_once() {
    let dynamics = igus_dynamics(Some(40.0));
    let cases = [
        MapOptions::unlimited(Thresholds::default(), true),
        MapOptions {
            roundtrip: true,
            dynamics: Some(dynamics),
            ..MapOptions::unlimited(Thresholds::default(), true)
        },
    ];
    for options in cases {
        let (model, grid) = small_map();
        let map = compute_map(&mut CpuEvaluator, &model, &grid, &options, &NoProgress).unwrap();
        let arrays = map.arrays.as_ref().expect("a full map");
        let decls = options.exported_arrays();
        let whole = tempfile::tempdir().unwrap();
        write_whole(whole.path(), &grid, arrays, &decls);
        let layer = grid.layer_len() as usize;
        for (slab, reverse) in [
            (layer, false),
            (3 * layer + 7, true),
            (arrays.reasons.len(), false),
        ] {
            let streamed = tempfile::tempdir().unwrap();
            write_streamed(streamed.path(), &grid, arrays, &decls, slab, reverse);
            let differ = differences(whole.path(), streamed.path());
            assert!(
                differ.is_empty(),
                "slabs of {slab} (reversed: {reverse}): {differ:?}"
            );
        }
        // The comparison can fail: one reason bit cleared at a sample that keeps another (so
        // that only the reasons change) after the whole files were written.
        let mut changed = arrays.clone();
        let at = arrays
            .reasons
            .iter()
            .position(|&r| r.count_ones() >= 2)
            .unwrap();
        changed.reasons[at] &= changed.reasons[at] - 1;
        let streamed = tempfile::tempdir().unwrap();
        write_streamed(streamed.path(), &grid, &changed, &decls, layer, false);
        let differ = differences(whole.path(), streamed.path());
        assert_eq!(differ, ["reasons.npy", "workspace.vti"], "{differ:?}");
    }
}

#[test]
fn a_map_streamed_as_it_runs_writes_the_same_files() {
    let options = MapOptions::unlimited(Thresholds::default(), true);
    let (model, grid) = small_map();
    let decls = options.exported_arrays();
    let streamed = tempfile::tempdir().unwrap();
    let mut files = ArrayFiles::create(streamed.path(), &frame(&grid), &decls).unwrap();
    let map = compute_map_into(
        &mut CpuEvaluator,
        &model,
        &grid,
        &options,
        &NoProgress,
        Some(&mut files),
    )
    .unwrap();
    files.persist(&NoProgress).unwrap();
    let whole = tempfile::tempdir().unwrap();
    write_whole(whole.path(), &grid, map.arrays.as_ref().unwrap(), &decls);
    let differ = differences(whole.path(), streamed.path());
    assert!(differ.is_empty(), "{differ:?}");
}

#[test]
fn exports_whose_slabs_did_not_all_arrive_leave_nothing() {
    let options = MapOptions::unlimited(Thresholds::default(), true);
    let (model, grid) = small_map();
    let map = compute_map(&mut CpuEvaluator, &model, &grid, &options, &NoProgress).unwrap();
    let arrays = map.arrays.as_ref().unwrap();
    let dir = tempfile::tempdir().unwrap();
    {
        let decls = options.exported_arrays();
        let mut files = ArrayFiles::create(dir.path(), &frame(&grid), &decls).unwrap();
        files.write(arrays, 0..grid.layer_len() as usize).unwrap();
        // Dropped, as a map that fails drops them: no file, no temporary.
    }
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn the_exported_arrays_follow_the_options() {
    let names = |options: &MapOptions| -> Vec<&str> {
        options
            .exported_arrays()
            .iter()
            .map(|decl| decl.name)
            .collect()
    };
    let plain = MapOptions::unlimited(Thresholds::default(), true);
    assert!(!names(&plain).contains(&"roundtrip_mm"));
    assert!(names(&plain).contains(&"reasons"));
    let roundtrip = MapOptions {
        roundtrip: true,
        ..plain
    };
    assert!(names(&roundtrip).contains(&"roundtrip_mm"));
    let unlimited_effort = MapOptions {
        dynamics: Some(igus_dynamics(None)),
        ..plain
    };
    let limited = MapOptions {
        dynamics: Some(igus_dynamics(Some(40.0))),
        ..plain
    };
    assert!(!names(&unlimited_effort).contains(&"accel_max"));
    assert!(names(&unlimited_effort).contains(&"effort_hold"));
    assert!(names(&limited).contains(&"accel_max"));
    assert_eq!(names(&limited).len(), ARRAYS.len() - 1);
}
