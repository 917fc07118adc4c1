//! Design sweeps, library level: the kernel's structs match WGSL, the spec refuses bad input
//! up front, sweep rows equal `map --summary-only` of the same design over the same grid on
//! both backends, and the common box holds every workspace (resume and shards:
//! tests/sweep_resume.rs).

mod common;

use std::mem::{offset_of, size_of};
use std::path::Path;

use deltaspace::gpu::params::{LayerAccum, RobotParams};
use deltaspace::gpu::shaders;
use deltaspace::gpu::sweep::{GpuSweeper, SweepGridParams, TileShape, SOURCE};
use deltaspace::gpu::GpuContext;
use deltaspace::grid::GridSpec;
use deltaspace::sweep::{fields, run, Row, SweepSpec};
use deltaspace::workspace::summary::reduce;
use deltaspace::workspace::{compute_map, Backend, CpuEvaluator, Evaluator, MapOptions};
use deltaspace::{Geometry, Model};

use common::{sweep_options as options, sweep_spec as spec, SWEEP_SPEC as SPEC};

fn member_offset(module: &naga::Module, name: &str, member: &str) -> (u32, u32) {
    for (_, ty) in module.types.iter() {
        if ty.name.as_deref() == Some(name) {
            if let naga::TypeInner::Struct { members, span } = &ty.inner {
                let m = members.iter().find(|m| m.name.as_deref() == Some(member));
                return (*span, m.unwrap_or_else(|| panic!("{name}.{member}")).offset);
            }
        }
    }
    panic!("no struct {name}");
}

#[test]
fn sweep_structs_match_wgsl() {
    let source = shaders::compose(SOURCE);
    let module = naga::front::wgsl::parse_str(&source).expect("sweep.wgsl parses");
    let grid = [
        ("origin", offset_of!(SweepGridParams, origin)),
        ("step", offset_of!(SweepGridParams, step)),
        ("nx", offset_of!(SweepGridParams, nx)),
        ("ny", offset_of!(SweepGridParams, ny)),
        ("nz", offset_of!(SweepGridParams, nz)),
        ("z_begin", offset_of!(SweepGridParams, z_begin)),
        ("group_begin", offset_of!(SweepGridParams, group_begin)),
        ("design_begin", offset_of!(SweepGridParams, design_begin)),
        ("tiles_x", offset_of!(SweepGridParams, tiles_x)),
        ("near_type1", offset_of!(SweepGridParams, near_type1)),
        ("near_type2", offset_of!(SweepGridParams, near_type2)),
        ("layer_base", offset_of!(SweepGridParams, layer_base)),
        ("layer_count", offset_of!(SweepGridParams, layer_count)),
    ];
    for (member, offset) in grid {
        let (span, wgsl) = member_offset(&module, "SweepGrid", member);
        assert_eq!(
            span as usize,
            size_of::<SweepGridParams>(),
            "SweepGrid size"
        );
        assert_eq!(wgsl as usize, offset, "SweepGrid.{member}");
    }
    let accum = [
        ("reachable", offset_of!(LayerAccum, reachable)),
        (
            "min_unreachable_r2_inv",
            offset_of!(LayerAccum, min_unreachable_r2_inv),
        ),
        ("lci_lo", offset_of!(LayerAccum, lci_lo)),
        ("lci_hi", offset_of!(LayerAccum, lci_hi)),
        ("near_type1", offset_of!(LayerAccum, near_type1)),
        ("near_type2", offset_of!(LayerAccum, near_type2)),
        (
            "ball_joint_limited",
            offset_of!(LayerAccum, ball_joint_limited),
        ),
        ("assembly_mode", offset_of!(LayerAccum, assembly_mode)),
        ("evaluated", offset_of!(LayerAccum, evaluated)),
    ];
    for (member, offset) in accum {
        let (span, wgsl) = member_offset(&module, "LayerAccum", member);
        assert_eq!(span as usize, size_of::<LayerAccum>(), "LayerAccum size");
        assert_eq!(wgsl as usize, offset, "LayerAccum.{member}");
    }
    // `robots` is an array<Robot>: its stride is the Rust struct's size.
    let (robot_span, _) = member_offset(&module, "Robot", "radial");
    assert_eq!(robot_span as usize, size_of::<RobotParams>());
}

#[test]
fn bad_specs_are_refused_up_front_with_the_field() {
    let with = |from: &str, to: &str| spec(&SPEC.replace(from, to)).unwrap_err().to_string();
    let unknown = with("rod_length = [380, 420]", "rod_lenght = [380, 420]");
    assert!(
        unknown.contains("rod_lenght") && unknown.contains("rod_length"),
        "{unknown}"
    );
    let empty = with("rod_length = [380, 420]", "rod_length = []");
    assert!(
        empty.contains("rod_length") && empty.contains("empty"),
        "{empty}"
    );
    for step in ["0", "-20"] {
        let message = with(
            "stop = 240, step = 20",
            &format!("stop = 240, step = {step}"),
        );
        assert!(
            message.contains("base_radius") && message.contains("step"),
            "{message}"
        );
    }
    let inverted = with("start = 200, stop = 240", "start = 240, stop = 200");
    assert!(inverted.contains("stop = 200 < start = 240"), "{inverted}");
    let objective = with(
        "\"cylinder_at_diameter.height_mm\"",
        "\"cylinder.heigth_mm\"",
    );
    assert!(
        objective.contains("cylinder.heigth_mm") && objective.contains("cylinder.height_mm"),
        "{objective}"
    );
    let constraint = with("gci = \">= 0.15\"", "gci = \"at least 0.15\"");
    assert!(
        constraint.contains("gci") && constraint.contains(">="),
        "{constraint}"
    );
    let diameter = with("cylinder_diameter = 250.0\n", "");
    assert!(diameter.contains("cylinder_diameter"), "{diameter}");
    let big = "rod_length = { start = 300, stop = 500, step = 0.5 }";
    let too_many = SweepSpec::from_toml_str(
        &SPEC.replace("rod_length = [380, 420]", big),
        "t",
        "t",
        Path::new("."),
        1000,
    )
    .unwrap_err()
    .to_string();
    assert!(
        too_many.contains("1203 designs") && too_many.contains("1000"),
        "{too_many}"
    );
    let stray = with("batch = 2", "batches = 2");
    assert!(stray.contains("batches"), "{stray}");
    // The unchanged spec is accepted: the checks above are not refusing everything.
    let good = spec(SPEC).unwrap();
    assert_eq!(good.design_count(), 6);
    assert_eq!(good.params[1].values, vec![200.0, 220.0, 240.0]);
}

/// The layers `map --summary-only` computes for design `index` over the sweep's grid.
fn map_fields(
    evaluator: &mut dyn Evaluator,
    spec: &SweepSpec,
    grid: &GridSpec,
    index: u64,
) -> Vec<Option<f64>> {
    let model = Model::new(&spec.design_geometry(index)).unwrap();
    let options = MapOptions {
        thresholds: spec.thresholds(),
        full: false,
        memory_limit_bytes: u64::MAX,
        progress: false,
    };
    let map = compute_map(evaluator, &model, grid, &options).unwrap();
    fields::values(&reduce(&map.layers, grid, spec.cylinder_diameter_mm))
}

fn rows_equal_maps(backend: Backend, evaluator: &mut dyn Evaluator) {
    let spec = spec(SPEC).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let report = run(&spec, &options(dir.path(), backend)).unwrap();
    assert!(report.complete && report.rows.len() == 6);
    let grid = GridSpec::from_box(report.state.box_mm.unwrap(), spec.step_mm).unwrap();
    for row in &report.rows {
        let expected = map_fields(evaluator, &spec, &grid, row.design);
        assert_eq!(
            row.fields.as_ref(),
            Some(&expected),
            "design {}",
            row.design
        );
        assert!(
            expected[0].unwrap() > 1000.0,
            "design {} reaches something",
            row.design
        );
    }
    // The comparison can fail: a neighbouring design's map is not this row.
    assert_ne!(
        report.rows[0].fields.as_ref(),
        Some(&map_fields(evaluator, &spec, &grid, 1))
    );
}

#[test]
fn cpu_rows_equal_map_summaries() {
    rows_equal_maps(Backend::Cpu, &mut CpuEvaluator);
}

#[test]
fn gpu_rows_equal_gpu_map_summaries() {
    let Some(mut gpu) = common::gpu() else { return };
    rows_equal_maps(Backend::Gpu, &mut gpu);
}

/// "The CPU backend gives the same table": the same rows and columns, and values within the
/// f32-vs-f64 differences `check` bounds (a boundary sample may change class).
#[test]
fn cpu_and_gpu_tables_agree() {
    if common::gpu().is_none() {
        return;
    }
    let spec = spec(SPEC).unwrap();
    let (cpu_dir, gpu_dir) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let cpu = run(&spec, &options(cpu_dir.path(), Backend::Cpu)).unwrap();
    let gpu = run(&spec, &options(gpu_dir.path(), Backend::Gpu)).unwrap();
    assert_eq!(cpu.state.box_mm, gpu.state.box_mm);
    assert_eq!(cpu.rows.len(), gpu.rows.len());
    let header = |dir: &Path| {
        let text = std::fs::read_to_string(dir.join("results.csv")).unwrap();
        text.lines().next().unwrap().to_string()
    };
    assert_eq!(header(cpu_dir.path()), header(gpu_dir.path()));
    for (a, b) in cpu.rows.iter().zip(&gpu.rows) {
        assert_eq!((a.design, &a.values), (b.design, &b.values));
        let (a, b) = (a.fields.as_ref().unwrap(), b.fields.as_ref().unwrap());
        for (field, (x, y)) in fields::FIELDS.iter().zip(a.iter().zip(b)) {
            let (x, y) = (x.unwrap_or(-1.0), y.unwrap_or(-1.0));
            let tolerance = match (field.count, field.unit) {
                (true, _) => 2.0 + 0.01 * x.abs(),
                (false, "mm") => 2.0 * spec.step_mm,
                _ => 1e-3 * x.abs().max(1e-3),
            };
            assert!(
                (x - y).abs() <= tolerance,
                "{}: cpu {x}, gpu {y}",
                field.path
            );
        }
    }
}

/// The kernel skips tiles no leg can reach and samples that fail a leg; over random robots
/// (a third with a ball-joint cone, which turns the skipping off) and both workgroup shapes
/// its per-layer reductions are exactly those of the map kernel.
#[test]
fn gpu_sweep_layers_equal_the_map_kernel_on_random_robots() {
    let Some(mut map) = common::gpu() else { return };
    let mut rng = common::rng(7);
    let models: Vec<Model> = (0..6)
        .map(|i| common::random_geometry(&mut rng, i))
        .filter_map(|g| Model::new(&g).ok())
        .collect();
    let refs: Vec<&Model> = models.iter().collect();
    let grid = GridSpec::from_box([-420.0, 420.0, -420.0, 420.0, -150.0, 700.0], 14.0).unwrap();
    let thresholds = Default::default();
    // A full map runs the map kernel (workspace.wgsl); summary-only maps would run this one.
    let options = MapOptions {
        thresholds,
        full: true,
        memory_limit_bytes: u64::MAX,
        progress: false,
    };
    let expected: Vec<_> = models
        .iter()
        .map(|m| compute_map(&mut map, m, &grid, &options).unwrap().layers)
        .collect();
    assert!(
        expected
            .iter()
            .filter(|l| l.iter().any(|s| s.reachable > 0))
            .count()
            >= 3
    );
    let shapes = [
        TileShape::for_adapter("Cpu"),
        TileShape::for_adapter("DiscreteGpu"),
    ];
    for tile in shapes {
        let mut sweeper = GpuSweeper::with_tile(GpuContext::new(None).unwrap(), tile).unwrap();
        let got = sweeper.evaluate_batch(&refs, &grid, thresholds).unwrap();
        for (i, (got, expected)) in got.iter().zip(&expected).enumerate() {
            assert_eq!(got, expected, "robot {i}, tile {tile:?}");
        }
        // The comparison can fail: one robot's layers are not another's.
        assert_ne!(got[0], expected[1]);
    }
    // A layer wider than 32 tiles of the CPU shape: two groups of tiles per row of tiles, the
    // second partial.
    let igus = common::igus();
    let b = deltaspace::grid::default_box(&igus);
    let wide = GridSpec::from_box([b[0], b[1], -40.0, 40.0, 380.0, 392.0], 1.5).unwrap();
    let tiles_x = wide.nx().div_ceil(shapes[0].lanes_x);
    let per_group = shapes[0].tiles_per_group;
    assert!(tiles_x > per_group && !tiles_x.is_multiple_of(per_group));
    let expected = compute_map(&mut map, &igus, &wide, &options)
        .unwrap()
        .layers;
    assert!(expected.iter().all(|l| l.reachable > 0));
    for tile in shapes {
        let mut sweeper = GpuSweeper::with_tile(GpuContext::new(None).unwrap(), tile).unwrap();
        let got = sweeper.evaluate_batch(&[&igus], &wide, thresholds).unwrap();
        assert_eq!(got[0], expected, "wide grid, tile {tile:?}");
    }
}

/// The kernel counts the samples it evaluated (`deltaspace bench` counts flops from it): on
/// igus whole tiles are skipped, yet every reachable sample was evaluated; with a ball-joint
/// cone the shortcuts are off and every sample is.
#[test]
fn evaluated_samples_are_counted() {
    let Some(gpu) = common::gpu() else { return };
    let mut sweeper = GpuSweeper::new(gpu.context().clone()).unwrap();
    let igus = common::igus();
    let grid = GridSpec::from_box(deltaspace::grid::default_box(&igus), 4.0).unwrap();
    let layers = sweeper
        .evaluate_batch(&[&igus], &grid, Default::default())
        .unwrap()
        .remove(0);
    let evaluated = sweeper.take_samples_evaluated();
    let reachable: u64 = layers.iter().map(|l| l.reachable).sum();
    eprintln!(
        "{evaluated} of {} evaluated, {reachable} reachable",
        grid.len()
    );
    assert!(reachable > 0 && evaluated >= reachable);
    assert!(evaluated < grid.len() / 2, "tiles must be skipped");
    assert_eq!(sweeper.take_samples_evaluated(), 0, "taken");
    let coned = Model::new(&deltaspace::Geometry {
        ball_joint_cone_deg: Some(60.0),
        ..deltaspace::Geometry::igus_delta_360()
    })
    .unwrap();
    sweeper
        .evaluate_batch(&[&coned], &grid, Default::default())
        .unwrap();
    assert_eq!(sweeper.take_samples_evaluated(), grid.len());
}

#[test]
fn an_invalid_design_gets_an_error_row_and_the_sweep_goes_on() {
    let text = SPEC.replace(
        "rod_length = [380, 420]",
        "rod_length = [380, 420]\nstroke_max = [146.8, -5]",
    );
    let spec = spec(&text).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let report = run(&spec, &options(dir.path(), Backend::Cpu)).unwrap();
    assert_eq!(report.rows.len(), 12);
    let (bad, good): (Vec<&Row>, Vec<&Row>) = report.rows.iter().partition(|r| r.values[1] < 0.0);
    assert_eq!(bad.len(), 6);
    for row in bad {
        let error = row.error.as_deref().unwrap();
        assert!(
            error.contains("stroke_min") && error.contains("stroke_max"),
            "{error}"
        );
        assert!(row.fields.is_none());
    }
    assert!(good.iter().all(|r| r.error.is_none() && r.fields.is_some()));
    let csv = std::fs::read_to_string(dir.path().join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 13);
    assert!(!csv.contains("NaN") && !csv.contains("inf"));
}

/// Every design's workspace lies inside the common box: no reachable sample of a fine map on
/// any face of it (the f64 reference, full arrays).
#[test]
fn the_common_box_holds_every_workspace() {
    let mut rng = common::rng(11);
    let mut geometries: Vec<Geometry> = (0..4)
        .map(|i| common::random_geometry(&mut rng, i))
        .collect();
    geometries.push(Geometry {
        rod_length: 460.0,
        base_radius: 190.0,
        ..Geometry::igus_delta_360()
    });
    geometries.push(Geometry {
        rod_length: 340.0,
        base_radius: 250.0,
        ..Geometry::igus_delta_360()
    });
    let models: Vec<Model> = geometries
        .iter()
        .filter_map(|g| Model::new(g).ok())
        .collect();
    let step = 6.0;
    for model in &models {
        let Some(bounds) = deltaspace::sweep::bounds::common_box(&[model], step) else {
            continue;
        };
        let grid = GridSpec::from_box(bounds, step).unwrap();
        let options = MapOptions {
            thresholds: Default::default(),
            full: true,
            memory_limit_bytes: u64::MAX,
            progress: false,
        };
        let map = compute_map(&mut CpuEvaluator, model, &grid, &options).unwrap();
        let reasons = &map.arrays.unwrap().reasons;
        let [nx, ny, nz] = grid.dims;
        let mut inside = 0;
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    if reasons[((k * ny + j) * nx + i) as usize] != 0 {
                        continue;
                    }
                    inside += 1;
                    let face =
                        i == 0 || j == 0 || k == 0 || i + 1 == nx || j + 1 == ny || k + 1 == nz;
                    assert!(
                        !face,
                        "{}: reachable sample ({i}, {j}, {k}) on the box face",
                        model.geometry.name
                    );
                }
            }
        }
        assert!(
            inside > 0,
            "{} reaches nothing in its box",
            model.geometry.name
        );
    }
}

/// A CPU-shape workgroup sums the lci of 32 tiles (8192 samples) before its global atomics.
/// Near an isotropic pose (rods at 54.7° from vertical rails, lci ≈ 1) that sum passes 2^32
/// in fixed point, and its carry must reach the layer sums exactly as the map kernel's
/// per-sample sums do.
#[test]
fn workgroup_lci_sums_carry_past_32_bits() {
    let Some(mut map) = common::gpu() else { return };
    let tile = TileShape::for_adapter("Cpu");
    let isotropic = Model::new(&Geometry {
        rod_length: 130.0,
        ..Geometry::kossel_mini()
    })
    .unwrap();
    let z = deltaspace::grid::default_box(&isotropic)[4..]
        .iter()
        .sum::<f64>()
        / 2.0;
    let z = z.round();
    // One workgroup's 256 × 32 samples per layer.
    let grid = GridSpec::from_box([-12.8, 12.7, -1.6, 1.5, z, z + 0.2], 0.1).unwrap();
    assert_eq!(
        (grid.nx(), grid.ny()),
        (
            tile.lanes_x * tile.tiles_per_group,
            tile.lanes_y * tile.rows
        )
    );
    let options = MapOptions {
        thresholds: Default::default(),
        full: true,
        memory_limit_bytes: u64::MAX,
        progress: false,
    };
    let expected = compute_map(&mut map, &isotropic, &grid, &options)
        .unwrap()
        .layers;
    let per_layer = (grid.nx() * grid.ny()) as u64;
    for layer in &expected {
        assert_eq!(layer.reachable, per_layer);
        assert!(layer.lci_sum * 1048576.0 > 2f64.powi(32), "{layer:?}");
    }
    let mut sweeper = GpuSweeper::with_tile(GpuContext::new(None).unwrap(), tile).unwrap();
    let got = sweeper
        .evaluate_batch(&[&isotropic], &grid, Default::default())
        .unwrap()
        .remove(0);
    assert_eq!(got, expected);
}
