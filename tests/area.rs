//! `map --area`: the tallest prism of a footprint, against the centred cylinders it
//! generalises, on hand-made reachability whose answer is known, and against an exhaustive
//! search (the command line: tests/area_cli.rs).

mod common;

use deltaspace_map::area::{
    fit_at, rows_inside, search, summarise, AreaRequest, Columns, Footprint, Placement,
};
use deltaspace_map::{compute_map, CpuEvaluator, MapOptions, NoProgress, Summary, Thresholds};
use deltaspace_model::{snapped_default_box, GridSpec};

use common::igus;

/// The igus map at `step` mm as per-column reachability.
fn igus_columns(step: f64) -> (Columns, Summary) {
    let model = igus();
    let grid = GridSpec::from_box(snapped_default_box(&model, step), step).unwrap();
    let options = MapOptions::unlimited(Thresholds::default(), true);
    let map = compute_map(&mut CpuEvaluator, &model, &grid, &options, &NoProgress).unwrap();
    let summary = map.summary(&model, options.thresholds, Some(0.01));
    let columns = Columns::from_reasons(&grid, &map.arrays.as_ref().unwrap().reasons);
    (columns, summary)
}

fn rect(width_mm: f64, depth_mm: f64) -> Footprint {
    Footprint::Rect { width_mm, depth_mm }
}

fn centred(footprint: Footprint) -> AreaRequest {
    AreaRequest {
        footprint,
        fit: false,
    }
}

#[test]
fn a_tiny_rect_is_the_centred_cylinder_of_a_tiny_diameter() {
    let (columns, summary) = igus_columns(4.0);
    let cylinder = summary.reductions.cylinder_at_diameter.unwrap();
    assert!(cylinder.height_mm > 0.0);
    let area = summarise(&columns, &centred(rect(0.01, 0.01)));
    assert_eq!(area.height_mm, Some(cylinder.height_mm));
    assert_eq!(area.z_top_mm, cylinder.z_top_mm);
    assert_eq!(area.z_bottom_mm, cylinder.z_bottom_mm);
    assert_eq!(
        (area.x_mm, area.y_mm, area.rotation_deg),
        (Some(0.0), Some(0.0), Some(0.0))
    );
}

#[test]
fn a_rect_in_the_largest_cylinder_fits_and_one_wider_than_the_widest_disc_does_not() {
    let (columns, summary) = igus_columns(4.0);
    let r = &summary.reductions;
    let cylinder = r.cylinder.unwrap();
    // Inscribed in the cylinder's disc: every sample inside it is inside the disc.
    let side = 0.999 * cylinder.diameter_mm / 2f64.sqrt();
    let inscribed = summarise(&columns, &centred(rect(side, side)));
    assert!(
        inscribed.height_mm.unwrap() >= cylinder.height_mm,
        "{inscribed:?} vs {cylinder:?}"
    );
    // A bar as long as the disc is wide: the rim's unreachable samples are on its axis.
    let wider = r.max_disc_diameter_mm + 2.0 * columns.grid.step;
    let too_wide = summarise(&columns, &centred(rect(wider, wider)));
    assert_eq!(too_wide.height_mm, None, "{too_wide:?}");
    assert_eq!(too_wide.z_top_mm, None);
    // Just inside the widest disc fits, at least in that layer.
    let narrower = r.max_disc_diameter_mm / 2f64.sqrt() - 0.5;
    let fits = summarise(&columns, &centred(rect(narrower, narrower)));
    assert!(fits.height_mm.is_some(), "{fits:?}");
}

/// A grid of `dims` at step 4 mm centred on x = y = 0, z from 100 mm.
fn grid(dims: [u32; 3]) -> GridSpec {
    GridSpec {
        origin: [
            -2.0 * (dims[0] - 1) as f64,
            -2.0 * (dims[1] - 1) as f64,
            100.0,
        ],
        step: 4.0,
        dims,
    }
}

/// Reachability from a predicate of (x, y, layer).
fn columns_of(grid: &GridSpec, reachable: impl Fn(f64, f64, usize) -> bool) -> Columns {
    Columns::from_fn(grid, |i, j, k| {
        let p = grid.position(i as u32, j as u32, k as u32);
        reachable(p[0], p[1], k)
    })
}

#[test]
fn the_fit_finds_the_one_block_that_holds_the_rect() {
    let grid = grid([51, 31, 12]);
    // Layers 0–2 reachable everywhere; layers 3–9 only in the block x 40…80, y −12…12.
    let columns = columns_of(&grid, |x, y, k| {
        k <= 2 || (k <= 9 && (40.0..=80.0).contains(&x) && (-12.0..=12.0).contains(&y))
    });
    let request = AreaRequest {
        footprint: rect(48.0, 32.0),
        fit: true,
    };
    let area = summarise(&columns, &request);
    assert_eq!(area.x_mm, Some(60.0), "{area:?}");
    assert_eq!(area.y_mm, Some(0.0));
    assert_eq!(area.rotation_deg, Some(0.0));
    assert_eq!(area.height_mm, Some(9.0 * 4.0));
    assert_eq!(
        (area.z_top_mm, area.z_bottom_mm),
        (Some(100.0), Some(136.0))
    );
    assert!(area.search.as_ref().unwrap().complete);
    // Centred, only the open layers hold it.
    let centred_area = summarise(&columns, &centred(rect(48.0, 32.0)));
    assert_eq!(centred_area.height_mm, Some(2.0 * 4.0));
    // One step off, or turned by a degree, the block's outer samples come inside.
    for placement in [(14, 0, 0), (16, 0, 0), (15, 1, 0), (15, 0, 1), (15, 0, 179)] {
        let (x_steps, y_steps, rotation_deg) = placement;
        let fit = fit_at(
            &columns,
            &request.footprint,
            Placement {
                x_steps,
                y_steps,
                rotation_deg,
            },
            1,
        );
        assert_eq!(fit.map(|fit| fit.layers), Some(3), "{placement:?}");
    }
}

#[test]
fn rotation_turns_from_x_toward_y() {
    let grid = grid([61, 61, 6]);
    // Bands 10 mm either side of the lines y = x and y = −x, each in its own layers.
    let columns = |slope: f64| {
        columns_of(&grid, move |x, y, k| {
            (1..=4).contains(&k) && (y - slope * x).abs() / 2f64.sqrt() < 10.0
        })
    };
    let bar = AreaRequest {
        footprint: rect(160.0, 8.0),
        fit: true,
    };
    // The bar fits a band only within a few degrees of its direction: 45° for y = x, 135°
    // for y = −x (a rotation toward −y would swap them).
    let rising = summarise(&columns(1.0), &bar);
    let turn = |area: &deltaspace_map::area::AreaSummary| area.rotation_deg.unwrap();
    assert!((40.0..=50.0).contains(&turn(&rising)), "{rising:?}");
    assert_eq!(rising.height_mm, Some(12.0));
    let falling = summarise(&columns(-1.0), &bar);
    assert!((130.0..=140.0).contains(&turn(&falling)), "{falling:?}");
    assert_eq!(falling.height_mm, Some(12.0));
    let at = |rotation_deg| Placement {
        x_steps: 0,
        y_steps: 0,
        rotation_deg,
    };
    let layers = |slope, rotation| {
        fit_at(&columns(slope), &bar.footprint, at(rotation), 1).map(|f| f.layers)
    };
    assert_eq!(layers(1.0, 45), Some(4));
    assert_eq!(layers(1.0, 135), None);
    assert_eq!(layers(-1.0, 135), Some(4));
    // Along x it does not fit either band.
    assert_eq!(
        summarise(&columns(1.0), &centred(rect(160.0, 8.0))).height_mm,
        None
    );
}

#[test]
fn a_long_rect_turned_90_degrees_is_its_swapped_twin() {
    let grid = grid([41, 41, 5]);
    let columns = columns_of(&grid, |x, y, k| k < 4 && x.abs() < 14.0 && y.abs() < 70.0);
    let long = rect(120.0, 20.0);
    let turned = Placement {
        x_steps: 1,
        y_steps: -2,
        rotation_deg: 90,
    };
    let swapped = Placement {
        rotation_deg: 0,
        ..turned
    };
    let placed = |footprint: &Footprint, p: Placement| {
        footprint.placed(
            4.0 * p.x_steps as f64,
            4.0 * p.y_steps as f64,
            p.rotation_deg as f64,
        )
    };
    assert_eq!(
        rows_inside(&grid, &placed(&long, turned)),
        rows_inside(&grid, &placed(&rect(20.0, 120.0), swapped))
    );
    let fit = fit_at(&columns, &long, turned, 1).unwrap();
    assert_eq!(fit.layers, 4);
    assert_eq!(
        Some(fit.layers),
        fit_at(&columns, &rect(20.0, 120.0), swapped, 1).map(|f| f.layers)
    );
    assert_eq!(
        fit_at(&columns, &long, swapped, 1),
        None,
        "unturned it leaves the band"
    );
}

/// The search's tie-break: |offset|², rotation, x, y (steps and degrees).
type TieKey = (i64, i64, i64, i64);

/// The best placement by trying every one of the lattice, with the search's tie-break.
fn exhaustive(columns: &Columns, footprint: &Footprint) -> Option<(usize, Placement)> {
    let reach = footprint
        .vertices()
        .iter()
        .map(|v| v[0].hypot(v[1]))
        .fold(0.0, f64::max);
    let b = columns.grid.bounds();
    let step = columns.grid.step;
    let range = |lo: f64, hi: f64| {
        ((lo - reach) / step).floor() as i64..=((hi + reach) / step).ceil() as i64
    };
    let mut best: Option<(usize, TieKey, Placement)> = None;
    for rotation_deg in 0..footprint.symmetry_deg() as i64 {
        for x_steps in range(b[0], b[1]) {
            for y_steps in range(b[2], b[3]) {
                let placement = Placement {
                    x_steps,
                    y_steps,
                    rotation_deg,
                };
                let Some(fit) = fit_at(columns, footprint, placement, 1) else {
                    continue;
                };
                let key = (
                    x_steps * x_steps + y_steps * y_steps,
                    rotation_deg,
                    x_steps,
                    y_steps,
                );
                if best.is_none_or(|(layers, best_key, _)| {
                    fit.layers > layers || (fit.layers == layers && key < best_key)
                }) {
                    best = Some((fit.layers, key, placement));
                }
            }
        }
    }
    best.map(|(layers, _, placement)| (layers, placement))
}

#[test]
fn the_search_finds_what_trying_every_placement_finds() {
    let grid = grid([25, 21, 10]);
    // A lumpy workspace: a disc that shrinks and drifts with depth, with a notch.
    let columns = columns_of(&grid, |x, y, k| {
        let radius = 44.0 - 3.0 * (k as f64 - 4.0).abs();
        let (cx, cy) = (1.5 * k as f64 - 6.0, 0.5 * k as f64);
        let notch = x > 10.0 && y.abs() < 6.0 && k % 3 == 0;
        (x - cx).hypot(y - cy) < radius && !notch
    });
    let triangle = Footprint::Polygon {
        file: "triangle.csv".into(),
        vertices_mm: vec![[-20.0, -10.0], [30.0, -6.0], [-4.0, 22.0]],
    };
    for footprint in [rect(50.0, 18.0), triangle] {
        let found = search(&columns, &footprint);
        assert!(found.complete);
        let best = found.best.map(|fit| (fit.layers, fit.placement));
        let expected = exhaustive(&columns, &footprint);
        assert!(
            expected.is_some_and(|(layers, _)| layers >= 3),
            "{expected:?}"
        );
        assert_eq!(best, expected, "{footprint:?}");
    }
}
