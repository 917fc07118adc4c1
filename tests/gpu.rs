//! GPU (WGSL f32) against the f64 reference, per sample and per summary, on every adapter that
//! WGPU_BACKEND selects (CI runs this file on Vulkan lavapipe and on GL llvmpipe).

mod common;

use deltaspace_map::{compute_map, CpuEvaluator, MapOptions, NoProgress, SlabRecords, Thresholds};
use deltaspace_map::{CheckReport, Tolerances};
use deltaspace_model::Model;
use deltaspace_model::{default_box, GridSpec, LinearGeometry};

fn check(
    gpu: &mut deltaspace_gpu::GpuEvaluator,
    gpu_model: &Model,
    reference: &Model,
    grid: &GridSpec,
) -> CheckReport {
    deltaspace_map::check_grid(
        gpu,
        gpu_model,
        reference,
        grid,
        None,
        &Tolerances::default(),
    )
    .expect("GPU runs")
}

fn grid_with_samples(model: &Model, samples: u64) -> GridSpec {
    let bounds = default_box(model);
    let step = deltaspace_model::step_for_samples(&bounds, samples);
    GridSpec::from_box(bounds, step).expect("valid grid")
}

fn assert_within(report: &CheckReport, what: &str) {
    let tol = Tolerances::default();
    eprintln!("{what}: {report:?}");
    assert_eq!(
        report.mismatches_outside_band, 0,
        "{what}: class mismatches outside the band: {report:?}"
    );
    assert!(
        report.max_dq_mm <= tol.q_mm,
        "{what}: |Δq| {} mm",
        report.max_dq_mm
    );
    let delta = |name: &str| report.max_delta(name).unwrap();
    assert!(delta("lci") <= 1e-3, "{what}: |Δlci| {}", delta("lci"));
    for sigma in ["sigma_max", "sigma_min"] {
        assert!(
            delta(sigma) <= 1e-3,
            "{what}: |Δ{sigma}|/σmax {}",
            delta(sigma)
        );
    }
    assert!(
        delta("t1") <= 1e-4 && delta("t2") <= 1e-4,
        "{what}: |Δt1| {} |Δt2| {}",
        delta("t1"),
        delta("t2")
    );
    assert!(
        delta("ball_joint_deg") <= 1e-2,
        "{what}: |Δball| {}°",
        delta("ball_joint_deg")
    );
    assert!(report.passes(&tol));
}

#[test]
fn igus_million_samples_agree() {
    let Some(mut gpu) = common::gpu() else { return };
    let model = Model::new(&LinearGeometry::igus_delta_360()).unwrap();
    let grid = grid_with_samples(&model, 1_100_000);
    assert!(grid.len() >= 1_000_000, "{} samples", grid.len());
    let report = check(&mut gpu, &model, &model, &grid);
    assert!(
        report.reachable_cpu > 100_000,
        "the grid must cover the workspace: {report:?}"
    );
    assert_within(&report, "igus");
}

#[test]
fn random_geometries_agree() {
    let Some(mut gpu) = common::gpu() else { return };
    let mut with_reach = 0;
    let mut total = 0;
    for (geometry, model) in common::random_robots(7, 24) {
        let grid = grid_with_samples(&model, 60_000);
        let report = check(&mut gpu, &model, &model, &grid);
        total += report.samples;
        with_reach += (report.reachable_cpu > 0) as usize;
        assert_within(&report, &format!("{geometry:?}"));
    }
    assert!(
        with_reach >= 20,
        "only {with_reach} random geometries had a workspace"
    );
    assert!(total >= 1_000_000, "{total} samples");
}

/// Layers of any shape agree with the reference, so that every sample's (ix, iy), split from
/// its index in the kernel by a float reciprocal of nx and a correction (`position_of`), is
/// checked against where the reference puts it: one sample across x (a chunk of the map
/// kernel spans hundreds of rows), 41 (a chunk spans a few rows) and 564, more than a chunk
/// (one row end a chunk at most). 41 and 564 are widths whose rounded reciprocal puts the
/// estimate one row short at a row's end, so dropping the correction fails this test.
#[test]
fn layers_of_any_shape_agree() {
    let Some(mut gpu) = common::gpu() else { return };
    let model = Model::new(&LinearGeometry::igus_delta_360()).unwrap();
    let b = default_box(&model);
    let z = 0.5 * (b[4] + b[5]);
    let chunk = deltaspace_gpu::WORKGROUP as u32;
    for (nx, step, width_y) in [
        (1u32, 0.5, 2.0 * b[3]),
        (41, 1.5, 2.0 * b[3]),
        (564, 0.6, 6.0),
    ] {
        let half_x = 0.5 * step * (nx - 1) as f64;
        let (x0, x1) = (-half_x, half_x.max(-half_x + 0.5 * step));
        let bounds = [x0, x1, -0.5 * width_y, 0.5 * width_y, z - 4.0, z + 4.0];
        let grid = GridSpec::from_box(bounds, step).unwrap();
        assert_eq!(grid.dims[0], nx, "{bounds:?}");
        assert!(nx < 64 || nx > chunk);
        let report = check(&mut gpu, &model, &model, &grid);
        assert!(report.reachable_cpu > 1000, "{:?}: {report:?}", grid.dims);
        assert_within(&report, &format!("layers of {:?}", grid.dims));
    }
}

/// The comparison must be able to fail: rod_length 0.05 mm longer on the GPU side.
#[test]
fn negative_control_rod_length_fails() {
    let Some(mut gpu) = common::gpu() else { return };
    let reference = Model::new(&LinearGeometry::igus_delta_360()).unwrap();
    let perturbed = Model::new(&LinearGeometry {
        rod_length: 400.05,
        ..LinearGeometry::igus_delta_360()
    })
    .unwrap();
    let grid = grid_with_samples(&reference, 200_000);
    let report = check(&mut gpu, &perturbed, &reference, &grid);
    eprintln!("negative control: {report:?}");
    assert!(
        !report.passes(&Tolerances::default()),
        "a 0.05 mm rod change went unnoticed: {report:?}"
    );
    assert!(report.max_dq_mm > 1e-3);
}

#[test]
fn gpu_and_cpu_summaries_agree() {
    let Some(mut gpu) = common::gpu() else { return };
    for geometry in [
        LinearGeometry::igus_delta_360(),
        LinearGeometry::kossel_mini(),
    ] {
        let model = Model::new(&geometry).unwrap();
        let grid = grid_with_samples(&model, 400_000);
        let options = MapOptions::unlimited(Thresholds::default(), false);
        let on_gpu = compute_map(&mut gpu, &model, &grid, &options, &NoProgress).unwrap();
        let on_cpu = compute_map(&mut CpuEvaluator, &model, &grid, &options, &NoProgress).unwrap();
        let a = on_gpu.summary(&model, options.thresholds, Some(200.0));
        let b = on_cpu.summary(&model, options.thresholds, Some(200.0));
        eprintln!("gpu {a:?}\ncpu {b:?}");
        let tolerance = (b.reductions.reachable / 10_000).max(2);
        assert!(
            a.reductions.reachable.abs_diff(b.reductions.reachable) <= tolerance,
            "reachable {} vs {}",
            a.reductions.reachable,
            b.reductions.reachable
        );
        assert!(
            (a.reductions.gci.unwrap_or(0.0) - b.reductions.gci.unwrap_or(0.0)).abs() < 1e-4
                && a.reductions.gci.is_some() == b.reductions.gci.is_some(),
            "gci {:?} vs {:?}",
            a.reductions.gci,
            b.reductions.gci
        );
        assert!(
            (a.reductions.max_disc_diameter_mm - b.reductions.max_disc_diameter_mm).abs()
                <= 2.0 * grid.step
        );
        assert_eq!(a.reductions.z_range_mm, b.reductions.z_range_mm);
        assert!(
            a.reductions.near_type2.abs_diff(b.reductions.near_type2) <= tolerance,
            "near_type2 {} vs {}",
            a.reductions.near_type2,
            b.reductions.near_type2
        );
        // Every metric extreme of the contract (σmin's smallest, …): the GPU's f32 minimum
        // over the same samples, up to the metrics' own tolerance and a sample or two that
        // changes class at the boundary (which moves an extreme by at most a step's worth).
        for ((name, on_gpu), (_, on_cpu)) in a
            .reductions
            .extremes
            .values
            .iter()
            .zip(&b.reductions.extremes.values)
        {
            let (g, c) = (on_gpu.unwrap(), on_cpu.unwrap());
            assert!(
                (g - c).abs() <= 1e-3 * c.abs().max(1.0),
                "{name}: gpu {g} vs cpu {c}"
            );
        }
        // Per-layer reductions computed on the GPU equal the CPU's layer by layer.
        for (k, (g, c)) in on_gpu.layers.iter().zip(&on_cpu.layers).enumerate() {
            assert!(
                g.reachable().abs_diff(c.reachable()) <= tolerance,
                "layer {k}: {g:?} vs {c:?}"
            );
            assert!(
                (g.lci_sum() - c.lci_sum()).abs() <= 1e-3 * c.lci_sum().max(1.0),
                "layer {k}"
            );
        }
    }
}

/// A map's slabs go through two staging slots in turn, and are pipelined (slab N+1
/// dispatched before slab N is read back) but for a full map on a CPU adapter, which reads
/// each slab back first (so on llvmpipe the full map here checks the slots, the summary map
/// the pipelining too); each slab's records and reductions must be exactly those of the same
/// slab evaluated alone. A swapped or stale staging slot would hand one slab another's data,
/// which the per-slab comparison catches: neighbouring slabs differ.
#[test]
fn pipelined_slabs_equal_slabs_one_at_a_time() {
    use deltaspace_map::{Evaluator, Slab};
    let Some(mut gpu) = common::gpu() else { return };
    let model = common::igus();
    let bounds = default_box(&model);
    let grid = GridSpec::from_box(
        [bounds[0], bounds[1], bounds[2], bounds[3], 380.0, 414.0],
        1.0,
    )
    .unwrap();
    for with_samples in [true, false] {
        let per_slab = if with_samples {
            gpu.max_slab_layers(&grid, true)
        } else {
            // Summary slabs hold every layer here; split them as a taller grid would be.
            7
        };
        let slabs: Vec<Slab> = (0..grid.nz())
            .step_by(per_slab as usize)
            .map(|z_begin| Slab {
                model: &model,
                grid: &grid,
                z_begin,
                layers: per_slab.min(grid.nz() - z_begin),
                thresholds: Thresholds::default(),
                roundtrip: false,
                dynamics: None,
                joints: true,
            })
            .collect();
        assert!(slabs.len() >= 3, "{} slabs", slabs.len());
        let mut output = Collect {
            with_samples,
            current: SlabRecords::default(),
            got: Vec::new(),
        };
        gpu.evaluate_slabs(&slabs, &mut output).unwrap();
        let pipelined = output.got;
        assert_eq!(pipelined.len(), slabs.len());
        for (slab, (z_begin, stats, records)) in slabs.iter().zip(&pipelined) {
            assert_eq!(*z_begin, slab.z_begin);
            let mut alone = SlabRecords::default();
            let columns = with_samples.then(|| alone.columns(slab));
            let alone_stats = gpu.evaluate_slab(slab, columns).unwrap();
            assert_eq!(stats, &alone_stats, "slab at layer {z_begin}");
            if with_samples {
                assert!(
                    records.as_ref().unwrap() == &alone,
                    "records of slab {z_begin}"
                );
            }
        }
        for pair in pipelined.windows(2) {
            assert_ne!(pair[0].1, pair[1].1, "neighbouring slabs must differ");
        }
    }
}

/// A command wgpu refuses is reported as refused, not as a lost device, and the context
/// goes on failing with that first fault.
#[test]
fn a_refused_command_is_not_a_lost_device() {
    let Some(gpu) = common::gpu() else { return };
    let ctx = gpu.context().clone();
    assert_eq!(ctx.check(), Ok(()));
    // A buffer mapped at creation must be a whole number of 4-byte words: a validation
    // error on every adapter.
    let _refused = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("refused"),
        size: 255,
        usage: wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: true,
    });
    let err = ctx.wait().unwrap_err();
    assert!(
        matches!(err, deltaspace_map::GpuError::Rejected { .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("refused a command"), "{err}");
    assert_eq!(ctx.check(), Err(err));
}

/// Each slab's reductions and (with samples) a copy of its values, in the order they came.
struct Collect {
    with_samples: bool,
    current: SlabRecords,
    got: Vec<(u32, Vec<deltaspace_map::LayerStats>, Option<SlabRecords>)>,
}

impl deltaspace_map::SlabOutput for Collect {
    fn per_sample(&self) -> bool {
        self.with_samples
    }

    fn columns(&mut self, slab: &deltaspace_map::Slab) -> Option<deltaspace_map::SlabColumns<'_>> {
        self.with_samples.then(|| self.current.columns(slab))
    }

    fn finish(
        &mut self,
        slab: &deltaspace_map::Slab,
        stats: Vec<deltaspace_map::LayerStats>,
    ) -> Result<(), deltaspace_map::MapError> {
        let records = self.with_samples.then(|| self.current.clone());
        self.got.push((slab.z_begin, stats, records));
        Ok(())
    }
}

/// The map kernel's shapes (8 lanes of 16 pairs of neighbours, or 16 of 8 at 512 bits, in two
/// passes, the pairs with a reachable sample through `evaluate_pair`, for llvmpipe; one pair
/// per invocation through `evaluate` for GPUs) write the same records and reductions bit for bit, round trip
/// included, over random robots (some with a ball-joint cone) on a grid whose layers end in a
/// partial chunk and hold an odd number of samples (the last pair's second word is padding).
/// CI's adapters are CPUs, so this is where the GPU shape runs at all. (A planted swap of a
/// pair's two records fails it.)
#[test]
fn map_kernel_shapes_agree_bit_for_bit() {
    use deltaspace_gpu::{lanes_for_cpu, GpuEvaluator, GPU_LANES};
    use deltaspace_map::{Evaluator, Slab};
    let Some(gpu) = common::gpu() else { return };
    let models: Vec<Model> = common::random_robots(11, 6)
        .into_iter()
        .map(|(_, model)| model)
        .chain([common::igus()])
        .collect();
    let grid = GridSpec::from_box([-420.0, 420.0, -420.0, 420.0, -150.0, 700.0], 13.0).unwrap();
    assert_ne!(grid.layer_len() % 256, 0, "a partial chunk per layer");
    assert_eq!(grid.layer_len() % 2, 1, "a padded pair per layer");
    // llvmpipe's at 256 bits (8 lanes) and at 512 (16), and a GPU's.
    let shapes = [lanes_for_cpu(8), lanes_for_cpu(16), GPU_LANES];
    assert_eq!(shapes.map(|(lanes, rows)| lanes * rows), [256; 3]);
    let mut results = Vec::new();
    for lanes in shapes {
        let mut evaluator = GpuEvaluator::with_lanes(gpu.context().clone(), lanes).unwrap();
        let per_shape: Vec<_> = models
            .iter()
            .map(|model| {
                let slab = Slab {
                    model,
                    grid: &grid,
                    z_begin: 0,
                    layers: grid.nz(),
                    thresholds: Thresholds::default(),
                    roundtrip: true,
                    dynamics: None,
                    joints: true,
                };
                let mut records = SlabRecords::default();
                let stats = evaluator
                    .evaluate_slab(&slab, Some(records.columns(&slab)))
                    .unwrap();
                (stats, records)
            })
            .collect();
        results.push(per_shape);
    }
    let reachable: u64 = results[0]
        .iter()
        .flat_map(|(s, _)| s)
        .map(|l| l.reachable())
        .sum();
    assert!(reachable > 0);
    for (shape, other) in shapes[1..].iter().zip(&results[1..]) {
        for (i, (a, b)) in results[0].iter().zip(other).enumerate() {
            assert_eq!(a.0, b.0, "robot {i}, shape {shape:?}: layer stats");
            assert!(a.1 == b.1, "robot {i}, shape {shape:?}: per-sample values");
        }
    }
}
