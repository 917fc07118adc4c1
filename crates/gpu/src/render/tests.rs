//! The figures, drawn in-process: sizes, content, known pixels, the colorbar range, the GPU
//! colormap against the Rust one, determinism (tests/render_cli.rs has the commands and bad
//! input). GPU tests run on the adapter WGPU_BACKEND selects (CI: Vulkan lavapipe and GL
//! llvmpipe); without one they are skipped, except under DELTASPACE_REQUIRE_GPU=1.

use std::collections::HashSet;
use std::sync::OnceLock;

use deltaspace_map::contract::metric_index;
use deltaspace_map::figures::{
    data_range, layer_for_z, resolve_pose, Metric, PoseRequest, ViewOptions,
};
use deltaspace_map::{compute_map, CpuEvaluator, MapArrays, MapOptions, NoProgress, Thresholds};
use deltaspace_model::{snapped_default_box, GridSpec, LinearGeometry, Model};

use super::camera::Camera;
use super::colormap::{is_viridis, viridis_rgb, CATEGORIES, UNREACHABLE};
use super::figure::Canvas;
use super::robot::{robot_shapes, shapes_bounds};
use super::scene::MapScene;
use super::slice::{self, Plane};
use super::slice_figure::slice_figure;
use super::view3d::{draw, Skipping};
use super::view_figure::{scene_field, view_figure};
use super::{MapFacts, Renderer};

const LCI: usize = metric_index("lci");

/// The renderer on WGPU_BACKEND's adapter, shared by the tests; `None` skips the calling GPU
/// test and reports it (`crate::test_gpu`), except under DELTASPACE_REQUIRE_GPU=1.
#[track_caller]
fn renderer() -> Option<&'static Renderer> {
    static RENDERER: OnceLock<Result<Renderer, String>> = OnceLock::new();
    let found = RENDERER.get_or_init(|| {
        let found = Renderer::new(None).map_err(|err| err.to_string());
        if let Ok(renderer) = &found {
            eprintln!("GPU adapter: {}", renderer.ctx.adapter.label());
        }
        found
    });
    crate::test_gpu::or_skip(found.as_ref())
}

struct Map {
    grid: GridSpec,
    arrays: MapArrays,
    facts: MapFacts,
    model: Model,
}

/// igus-delta-360 at an 8 mm step, on the f64 reference (the same on every machine).
fn igus_map() -> &'static Map {
    static MAP: OnceLock<Map> = OnceLock::new();
    MAP.get_or_init(|| {
        let model = Model::new(&LinearGeometry::igus_delta_360()).unwrap();
        let grid = GridSpec::from_box(snapped_default_box(&model, 8.0), 8.0).unwrap();
        let options = MapOptions {
            thresholds: Thresholds::default(),
            full: true,
            memory_limit_bytes: 1 << 30,
            roundtrip: false,
            dynamics: None,
        };
        let map = compute_map(&mut CpuEvaluator, &model, &grid, &options, &NoProgress).unwrap();
        let summary = map.summary(&model, Thresholds::default(), Some(360.0));
        Map {
            grid,
            arrays: map.arrays.unwrap(),
            facts: MapFacts::from(&summary),
            model,
        }
    })
}

fn scene(map: &Map, metric: Metric) -> MapScene<'_> {
    MapScene::new(&map.grid, &map.arrays, &map.facts, &map.model, metric).unwrap()
}

fn distinct_colours(canvas: &Canvas) -> usize {
    canvas
        .rgb
        .chunks(3)
        .map(|p| [p[0], p[1], p[2]])
        .collect::<HashSet<_>>()
        .len()
}

fn widest_layer(map: &Map) -> u32 {
    layer_for_z(&map.grid, map.facts.max_disc_z_mm.unwrap()).unwrap()
}

#[test]
fn figures_have_the_requested_size_and_are_not_blank() {
    let Some(renderer) = renderer() else { return };
    let map = igus_map();
    let scene = scene(map, Metric::named("lci"));
    for (plane, index) in [
        (Plane::Xy, widest_layer(map)),
        (Plane::Xz, 14),
        (Plane::Yz, 14),
    ] {
        let figure = slice_figure(renderer, &scene, plane, index, (800, 600), &[400.0]).unwrap();
        assert_eq!((figure.canvas.width, figure.canvas.height), (800, 600));
        let png = image::load_from_memory(&figure.canvas.encode_png().unwrap()).unwrap();
        assert_eq!((png.width(), png.height()), (800, 600));
        assert!(
            distinct_colours(&figure.canvas) > 200,
            "{plane:?} looks blank"
        );
    }
    let home = resolve_pose(&map.model, PoseRequest::Home, "pose").unwrap();
    let options = ViewOptions {
        azimuth_deg: 30.0,
        elevation_deg: 20.0,
        size: (640, 480),
    };
    let view = view_figure(renderer, Some(&scene), &map.model, &home, &options).unwrap();
    assert_eq!((view.canvas.width, view.canvas.height), (640, 480));
    assert!(
        distinct_colours(&view.canvas) > 200,
        "the 3D view looks blank"
    );
    // The count can fail: a blank canvas has one colour.
    assert_eq!(distinct_colours(&Canvas::new(640, 480)), 1);
}

/// The known pixels of an XY slice: centre reachable-coloured, plot corner unreachable grey.
fn known_pixels_hold(figure: &super::slice_figure::Figure) -> Result<(), String> {
    let (cx, cy) = figure
        .pixel_at(0.0, 0.0)
        .ok_or("the centre is off the plot")?;
    let centre = figure.canvas.pixel(cx, cy);
    if !is_viridis(centre, 3) {
        return Err(format!("centre {centre:?} is not on the colormap"));
    }
    let corner = figure
        .canvas
        .pixel(figure.plot.x as u32 + 1, figure.plot.y as u32 + 1);
    if corner != UNREACHABLE {
        return Err(format!("corner {corner:?} is not the unreachable grey"));
    }
    Ok(())
}

#[test]
fn the_widest_layer_is_reachable_at_the_centre_and_grey_in_the_corner() {
    let Some(renderer) = renderer() else { return };
    let map = igus_map();
    let scene = scene(map, Metric::named("lci"));
    let figure = slice_figure(
        renderer,
        &scene,
        Plane::Xy,
        widest_layer(map),
        (800, 600),
        &[],
    )
    .unwrap();
    known_pixels_hold(&figure).unwrap();
    // Perturbed images fail: a grey centre, then a coloured corner.
    let mut grey_centre = figure.clone();
    let (cx, cy) = figure.pixel_at(0.0, 0.0).unwrap();
    let at = ((cy * figure.canvas.width + cx) * 3) as usize;
    grey_centre.canvas.rgb[at..at + 3].copy_from_slice(&UNREACHABLE);
    assert!(known_pixels_hold(&grey_centre).is_err());
    let mut coloured_corner = figure.clone();
    let (x, y) = (figure.plot.x as u32 + 1, figure.plot.y as u32 + 1);
    let at = ((y * figure.canvas.width + x) * 3) as usize;
    coloured_corner.canvas.rgb[at..at + 3].copy_from_slice(&viridis_rgb(0.5));
    assert!(known_pixels_hold(&coloured_corner).is_err());
}

#[test]
fn the_colorbar_spans_exactly_the_data_range() {
    let Some(renderer) = renderer() else { return };
    let map = igus_map();
    for metric in [
        Metric::named("lci"),
        Metric::named("sigma_max"),
        Metric::named("t2"),
    ] {
        let scene = scene(map, metric);
        let figure = slice_figure(renderer, &scene, Plane::Xz, 14, (800, 600), &[]).unwrap();
        // The range from the arrays directly, independent of the renderer.
        let values = metric.values(&map.arrays);
        let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
        for (value, bits) in values.iter().zip(&map.arrays.reasons) {
            if *bits == 0 {
                low = low.min(*value as f64);
                high = high.max(*value as f64);
            }
        }
        assert_eq!(figure.colour_range, Some((low, high)), "{metric:?}");
        // The bar is drawn from the top of the colormap to its bottom.
        let bar = figure.colorbar.unwrap();
        let top = figure.canvas.pixel((bar.x + 8) as u32, (bar.y + 2) as u32);
        let bottom = figure
            .canvas
            .pixel((bar.x + 8) as u32, (bar.bottom() - 3) as u32);
        assert!(
            is_viridis(top, 2)
                && top
                    .iter()
                    .zip(viridis_rgb(0.995))
                    .all(|(a, b)| a.abs_diff(b) <= 3)
        );
        assert!(bottom
            .iter()
            .zip(viridis_rgb(0.005))
            .all(|(a, b)| a.abs_diff(b) <= 3));
    }
    // A changed map changes the range: the comparison above can fail.
    let mut arrays = map.arrays.clone();
    let reachable = arrays.reasons.iter().position(|&r| r == 0).unwrap();
    arrays.metrics[LCI][reachable] = 0.99;
    let original = data_range(
        Metric::named("lci"),
        map.arrays.metric(LCI),
        &map.arrays.reasons,
    );
    assert_ne!(
        data_range(Metric::named("lci"), arrays.metric(LCI), &arrays.reasons),
        original
    );
}

/// A 9×9×3 map, every sample reachable but the last column, lci rising linearly along x.
fn ramp_map() -> (GridSpec, MapArrays) {
    let grid = GridSpec::from_box([0.0, 8.0, 0.0, 8.0, 0.0, 2.0], 1.0).unwrap();
    let mut arrays = MapArrays::with_capacity(grid.len() as usize);
    for _k in 0..3 {
        for _j in 0..9 {
            for i in 0..9 {
                arrays.reasons.push(if i == 8 { 1 } else { 0 });
                for (index, column) in arrays.metrics.iter_mut().enumerate() {
                    column.push(if index == LCI { i as f32 / 7.0 } else { 1.0 });
                }
            }
        }
    }
    (grid, arrays)
}

#[test]
fn the_gpu_colormap_is_the_rust_colormap() {
    let Some(renderer) = renderer() else { return };
    let (grid, arrays) = ramp_map();
    let texels = slice::extract(
        &grid,
        &arrays,
        arrays.metric(LCI),
        Thresholds::default(),
        Plane::Xy,
        1,
    );
    // 80 px over 8 cells: pixel c samples x = (c + 0.5) / 10 cells.
    let pixels = slice::draw(renderer, &texels, Metric::named("lci"), (0.0, 1.0), 80, 40).unwrap();
    let at = |col: u32| {
        let i = ((20 * 80 + col) * 4) as usize;
        [pixels[i], pixels[i + 1], pixels[i + 2]]
    };
    let close = |a: [u8; 3], b: [u8; 3]| a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= 1);
    for col in [2u32, 15, 33, 47, 61] {
        let x = (col as f64 + 0.5) / 10.0;
        let expected = viridis_rgb(x / 7.0);
        assert!(
            close(at(col), expected),
            "column {col}: {:?} vs {expected:?}",
            at(col)
        );
        // The test can fail: a colormap shifted by a tenth does not match.
        assert!(!close(at(col), viridis_rgb(x / 7.0 + 0.1)));
    }
    // Beyond the boundary contour (x = 7.5) the last column is the unreachable grey.
    assert_eq!(at(79), UNREACHABLE);
    let categories = slice::draw(renderer, &texels, Metric::Reasons, (0.0, 5.0), 80, 40).unwrap();
    let i = ((20 * 80 + 79) * 4) as usize;
    assert_eq!(categories[i..i + 3], CATEGORIES[1].1);
}

#[test]
fn the_same_map_gives_byte_identical_pngs() {
    let Some(renderer) = renderer() else { return };
    let map = igus_map();
    let draw = |metric| {
        let figure = slice_figure(
            renderer,
            &scene(map, metric),
            Plane::Yz,
            14,
            (640, 480),
            &[],
        )
        .unwrap();
        figure.canvas.encode_png().unwrap()
    };
    assert_eq!(draw(Metric::named("lci")), draw(Metric::named("lci")));
    assert_ne!(
        draw(Metric::named("lci")),
        draw(Metric::named("t1")),
        "a different metric must show"
    );
    // The 3D view too: its volume is built on every thread, its march skips empty space.
    let home = resolve_pose(&map.model, PoseRequest::Home, "pose").unwrap();
    let options = ViewOptions {
        azimuth_deg: 30.0,
        elevation_deg: 20.0,
        size: (640, 480),
    };
    let view = || {
        let scene = scene(map, Metric::named("lci"));
        let figure = view_figure(renderer, Some(&scene), &map.model, &home, &options).unwrap();
        figure.canvas.encode_png().unwrap()
    };
    assert_eq!(view(), view());
}

#[test]
fn skipping_changes_no_pixel_of_the_3d_view() {
    let Some(renderer) = renderer() else { return };
    let map = igus_map();
    let home = resolve_pose(&map.model, PoseRequest::Home, "pose").unwrap();
    let shapes = robot_shapes(&map.model, &home);
    let (low, high) = shapes_bounds(&shapes);
    let b = map.grid.bounds();
    let (low, high) = (
        low.min(glam::DVec3::new(b[0], b[2], b[4])),
        high.max(glam::DVec3::new(b[1], b[3], b[5])),
    );
    for metric in [Metric::named("lci"), Metric::Reasons] {
        let scene = scene(map, metric);
        let field = scene_field(renderer, &scene);
        let categorical = metric.is_categorical();
        // Oblique, level with two axes (rays parallel to them), from below, from above.
        for (azimuth, elevation) in [(30.0, 20.0), (0.0, 0.0), (200.0, -40.0), (0.0, 90.0)] {
            let camera = Camera::fit(azimuth, elevation, low, high, 400, 300, 20.0);
            let view = |skipping| {
                draw(
                    renderer,
                    Some(&field),
                    categorical,
                    &shapes,
                    &camera,
                    skipping,
                )
                .unwrap()
            };
            let reference = view(Skipping::Nothing);
            assert!(
                view(Skipping::Safe) == reference,
                "{metric:?} at {azimuth}°, {elevation}°: skipping changed pixels"
            );
            if azimuth == 30.0 {
                // The comparison can fail: bricks that skip the surface change the view.
                let mut blind = field.clone();
                blind.bricks.marks.fill(0);
                let skipped = draw(
                    renderer,
                    Some(&blind),
                    categorical,
                    &shapes,
                    &camera,
                    Skipping::Safe,
                );
                assert!(skipped.unwrap() != reference, "{metric:?}");
            }
        }
    }
}

#[test]
fn a_renderer_rasterises_each_label_once() {
    let Some(shared) = renderer() else { return };
    // A renderer of its own, so that no other test's labels are in its cache.
    let renderer = Renderer::on(shared.ctx.clone()).unwrap();
    let map = igus_map();
    let scene = scene(map, Metric::named("lci"));
    let draw = |plane, index| {
        slice_figure(&renderer, &scene, plane, index, (1200, 900), &[400.0])
            .unwrap()
            .canvas
    };
    let first = draw(Plane::Xy, widest_layer(map));
    let (hits, misses) = renderer.labels.counts();
    assert!(misses > 10, "{misses} labels rasterised");
    // The same figure again: every label from the cache, the same pixels.
    assert_eq!(draw(Plane::Xy, widest_layer(map)), first);
    assert_eq!(renderer.labels.counts(), (2 * hits + misses, misses));
    // Another plane shares labels with it (ticks, legend, facts).
    draw(Plane::Xz, 14);
    let (shared_hits, _) = renderer.labels.counts();
    assert!(
        shared_hits > 2 * hits + misses,
        "the XZ slice shares no label"
    );
    let (labels, pixels) = renderer.labels.kept();
    eprintln!("{labels} labels kept, {pixels} pixels");
}

/// llvmpipe at 512 bits cannot draw (its graphics pipelines crash in LLVM), and says so with an
/// error that `map` turns into a note and that is not an unmet request; at 256 bits, or on a
/// GPU, the check passes.
#[test]
fn a_512_bit_llvmpipe_cannot_draw() {
    use crate::AdapterSummary;
    use deltaspace_map::GpuError;
    let wide = AdapterSummary::named("llvmpipe (LLVM 15.0.6, 512 bits)", "Cpu");
    let err = super::gpu::can_draw(&wide).unwrap_err();
    assert!(matches!(err, GpuError::CannotDraw { .. }), "{err:?}");
    assert!(!err.is_unmet_request());
    let message = err.to_string();
    assert!(message.contains("512 bits") && message.contains("LP_NATIVE_VECTOR_WIDTH"));
    for drawable in [
        AdapterSummary::named("llvmpipe (LLVM 15.0.6, 256 bits)", "Cpu"),
        AdapterSummary::named("NVIDIA H100 (512 bits)", "DiscreteGpu"),
    ] {
        assert_eq!(super::gpu::can_draw(&drawable), Ok(()));
    }
}
