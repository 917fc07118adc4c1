//! path.png: the commanded TCP path over the workspace. Two slices evaluated with the CPU
//! reference (XY at the path's mean z, XZ at its mean y; reachable cells coloured by lci,
//! unreachable grey) with the path projected onto them, and a 3D view of the path inside a
//! sampled workspace boundary. The GPU renderer will replace the slices; this keeps `traj`
//! self-contained until then.

use std::path::Path;

use glam::DVec3;
use plotters::prelude::*;

use super::figure::{draw_series_key, render_png, Area, DrawResult};
use super::plot_velocity::FigureLabels;
use super::sample::{Reach, TrajSample};
use super::workspace_scan::{scan, SCAN_CELLS};
use crate::font::FAMILY;
use crate::Error;
use deltaspace_model::{evaluate, Model};

const WIDTH: u32 = 1900;
const HEIGHT: u32 = 760;
/// Cells per side of a slice: enough to read the shape.
const SLICE_CELLS: usize = 200;
const UNREACHABLE: RGBColor = RGBColor(205, 205, 205);
const PATH: RGBColor = RGBColor(220, 20, 60);
const OUTSIDE: RGBColor = RGBColor(255, 140, 0);

/// Draws path.png.
pub fn draw(
    path: &Path,
    labels: &FigureLabels,
    model: &Model,
    samples: &[TrajSample],
    targets: &[DVec3],
) -> Result<(), Error> {
    let points: Vec<(DVec3, bool)> = samples
        .iter()
        .filter_map(|s| s.p.map(|p| (p, matches!(s.reach, Reach::Reachable { .. }))))
        .collect();
    let (search_min, search_max) = deltaspace_model::reach_box(model);
    let coarse = scan(model, search_min, search_max, SCAN_CELLS);
    let workspace = coarse.and_then(|c| scan(model, c.min, c.max, SCAN_CELLS));
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in points
        .iter()
        .map(|(p, _)| *p)
        .chain(targets.iter().copied())
    {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    if let Some(ws) = &workspace {
        lo = lo.min(ws.min);
        hi = hi.max(ws.max);
    }
    let pad = 0.04 * (hi - lo).max(DVec3::splat(10.0));
    let (lo, hi) = (lo - pad, hi + pad);
    let count = points.len().max(1) as f64;
    let mean = points.iter().map(|(p, _)| *p).sum::<DVec3>() / count;

    let scene = Scene {
        model,
        points: &points,
        targets,
        lo,
        hi,
        mean,
        boundary: workspace.as_ref().map_or(&[][..], |ws| &ws.boundary[..]),
    };
    render_png(path, WIDTH, HEIGHT, |root| draw_into(root, labels, &scene))
}

struct Scene<'a> {
    model: &'a Model,
    /// The TCP path, and whether each point is reachable.
    points: &'a [(DVec3, bool)],
    targets: &'a [DVec3],
    lo: DVec3,
    hi: DVec3,
    mean: DVec3,
    boundary: &'a [DVec3],
}

/// Which plane a slice lies in.
#[derive(Clone, Copy)]
enum Plane {
    /// Horizontal, at fixed z; drawn x right, y up.
    Xy { z: f64 },
    /// Vertical, at fixed y; drawn x right, z down (the frame's z points down).
    Xz { y: f64 },
}

fn draw_into(root: &Area, labels: &FigureLabels, scene: &Scene) -> DrawResult {
    root.fill(&WHITE)?;
    let title = format!(
        "Commanded TCP path over the workspace — {}, planner {}",
        labels.robot, labels.planner
    );
    let root = root.titled(&title, (FAMILY, 30).into_font())?;
    let panels = root.split_by_breakpoints([620, 1240, 1770], [] as [i32; 0]);
    let xy = slice_values(scene, Plane::Xy { z: scene.mean.z });
    let xz = slice_values(scene, Plane::Xz { y: scene.mean.y });
    let lci_top = xy
        .iter()
        .chain(xz.iter())
        .flatten()
        .fold(0.05_f64, |a, b| a.max(*b));
    let lci_top = (lci_top / 0.05).ceil() * 0.05;
    slice_panel(
        &panels[0],
        scene,
        Plane::Xy { z: scene.mean.z },
        &xy,
        lci_top,
    )?;
    slice_panel(
        &panels[1],
        scene,
        Plane::Xz { y: scene.mean.y },
        &xz,
        lci_top,
    )?;
    view_3d(&panels[2], scene)?;
    colour_bar(&panels[3], lci_top)?;
    Ok(())
}

/// The lci of every slice cell (`None` where unreachable), row-major from the first corner.
fn slice_values(scene: &Scene, plane: Plane) -> Vec<Option<f64>> {
    let (u0, u1, v0, v1) = extents(scene, plane);
    let mut values = Vec::with_capacity(SLICE_CELLS * SLICE_CELLS);
    for row in 0..SLICE_CELLS {
        for col in 0..SLICE_CELLS {
            let u = u0 + (u1 - u0) * (col as f64 + 0.5) / SLICE_CELLS as f64;
            let v = v0 + (v1 - v0) * (row as f64 + 0.5) / SLICE_CELLS as f64;
            let p = match plane {
                Plane::Xy { z } => DVec3::new(u, v, z),
                Plane::Xz { y } => DVec3::new(u, y, v),
            };
            let sample = evaluate(scene.model, p);
            values.push(sample.reachable.then_some(sample.lci));
        }
    }
    values
}

fn extents(scene: &Scene, plane: Plane) -> (f64, f64, f64, f64) {
    match plane {
        Plane::Xy { .. } => (scene.lo.x, scene.hi.x, scene.lo.y, scene.hi.y),
        Plane::Xz { .. } => (scene.lo.x, scene.hi.x, scene.lo.z, scene.hi.z),
    }
}

fn viridis(value: f64, top: f64) -> RGBColor {
    ViridisRGB::get_color((value / top).clamp(0.0, 1.0) as f32)
}

fn slice_panel(
    area: &Area,
    scene: &Scene,
    plane: Plane,
    values: &[Option<f64>],
    lci_top: f64,
) -> DrawResult {
    let (u0, u1, v0, v1) = extents(scene, plane);
    // The XZ panel draws −z upward so that the base plane is at the top, as on the robot.
    let (caption, x_desc, y_desc, flip) = match plane {
        Plane::Xy { z } => (
            format!("XY slice at z = {z:.1} mm (path's mean z)"),
            "x (mm)",
            "y (mm)",
            false,
        ),
        Plane::Xz { y } => (
            format!("XZ slice at y = {y:.1} mm (path's mean y)"),
            "x (mm)",
            "z (mm, down from the base plane)",
            true,
        ),
    };
    let to_v = |v: f64| if flip { -v } else { v };
    let (vy0, vy1) = if flip { (-v1, -v0) } else { (v0, v1) };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FAMILY, 22).into_font())
        .margin(14)
        .x_label_area_size(52)
        .y_label_area_size(78)
        .build_cartesian_2d(u0..u1, vy0..vy1)?;
    let y_formatter = |v: &f64| format!("{:.0}", if flip { -*v } else { *v });
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .y_label_formatter(&y_formatter)
        .label_style((FAMILY, 16).into_font())
        .axis_desc_style((FAMILY, 18).into_font())
        .draw()?;
    let du = (u1 - u0) / SLICE_CELLS as f64;
    let dv = (v1 - v0) / SLICE_CELLS as f64;
    chart.draw_series(values.iter().enumerate().map(|(index, value)| {
        let (row, col) = (index / SLICE_CELLS, index % SLICE_CELLS);
        let (a, b) = (u0 + col as f64 * du, v0 + row as f64 * dv);
        let colour = value.map_or(UNREACHABLE, |lci| viridis(lci, lci_top));
        Rectangle::new([(a, to_v(b)), (a + du, to_v(b + dv))], colour.filled())
    }))?;
    let project = |p: DVec3| match plane {
        Plane::Xy { .. } => (p.x, p.y),
        Plane::Xz { .. } => (p.x, -p.z),
    };
    let path: Vec<(f64, f64)> = scene.points.iter().map(|(p, _)| project(*p)).collect();
    chart
        .draw_series(LineSeries::new(path, PATH.stroke_width(3)))?
        .label("TCP path (projected)")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 22, y)], PATH.stroke_width(3)));
    let outside: Vec<(f64, f64)> = scene
        .points
        .iter()
        .filter(|(_, ok)| !ok)
        .map(|(p, _)| project(*p))
        .collect();
    if !outside.is_empty() {
        chart
            .draw_series(
                outside
                    .into_iter()
                    .map(|p| Circle::new(p, 3, OUTSIDE.filled())),
            )?
            .label("unreachable samples")
            .legend(|(x, y)| Circle::new((x + 11, y), 4, OUTSIDE.filled()));
    }
    chart
        .draw_series(
            label_targets(scene.targets, project)
                .into_iter()
                .map(|(at, name)| {
                    EmptyElement::at(at)
                        + Circle::new((0, 0), 6, WHITE.filled())
                        + Circle::new((0, 0), 6, BLACK.stroke_width(2))
                        + Text::new(name, (8, -18), (FAMILY, 16).into_font())
                }),
        )?
        .label("waypoints (offset applied)")
        .legend(|(x, y)| Circle::new((x + 11, y), 5, BLACK.stroke_width(2)));
    draw_series_key(&mut chart, SeriesLabelPosition::LowerLeft, 15)
}

fn view_3d(area: &Area, scene: &Scene) -> DrawResult {
    let (lo, hi) = (scene.lo, scene.hi);
    // Drawn axes: x right, −z up (so the base is above), y into the page.
    let mut chart = ChartBuilder::on(area)
        .caption(
            "3D view: path in the sampled workspace boundary",
            (FAMILY, 22).into_font(),
        )
        .margin(18)
        .build_cartesian_3d(lo.x..hi.x, -hi.z..-lo.z, lo.y..hi.y)?;
    chart.with_projection(|mut projection| {
        projection.pitch = 0.35;
        projection.yaw = 0.65;
        projection.scale = 0.85;
        projection.into_matrix()
    });
    let z_formatter = |v: &f64| format!("{:.0}", -*v);
    let plain = |v: &f64| format!("{v:.0}");
    chart
        .configure_axes()
        .label_style((FAMILY, 14).into_font())
        .x_formatter(&plain)
        .y_formatter(&z_formatter)
        .z_formatter(&plain)
        .x_labels(5)
        .y_labels(5)
        .z_labels(5)
        .light_grid_style(RGBColor(235, 235, 235))
        .max_light_lines(1)
        .draw()?;
    // Axis names beside each axis's tick labels, outside the box. With this projection the
    // x ticks run along the front-left edge (y = max), the y ticks along the front-right
    // edge (x = max).
    let axis_label = (FAMILY, 17).into_font();
    let span = hi - lo;
    let mid = (lo + hi) * 0.5;
    chart.draw_series([
        Text::new(
            "x (mm)",
            (mid.x, -hi.z, hi.y + 0.3 * span.y),
            axis_label.clone(),
        ),
        Text::new(
            "y (mm)",
            (hi.x + 0.3 * span.x, -hi.z, mid.y),
            axis_label.clone(),
        ),
        Text::new(
            "z (mm, down)",
            (lo.x, -lo.z + 0.12 * span.z, hi.y),
            axis_label,
        ),
    ])?;
    chart
        .draw_series(scene.boundary.iter().map(|p| {
            Circle::new(
                (p.x, -p.z, p.y),
                1,
                RGBColor(70, 110, 170).mix(0.35).filled(),
            )
        }))?
        .label("workspace boundary (sampled)")
        .legend(|(x, y)| Circle::new((x + 11, y), 4, RGBColor(70, 110, 170).filled()));
    chart
        .draw_series(LineSeries::new(
            scene.points.iter().map(|(p, _)| (p.x, -p.z, p.y)),
            PATH.stroke_width(3),
        ))?
        .label("TCP path")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 22, y)], PATH.stroke_width(3)));
    chart.draw_series(
        scene
            .targets
            .iter()
            .map(|p| Circle::new((p.x, -p.z, p.y), 5, BLACK.stroke_width(2))),
    )?;
    draw_series_key(&mut chart, SeriesLabelPosition::LowerLeft, 15)
}

/// The lci scale, drawn in pixels: plotters' own y labels would sit under so narrow a bar.
fn colour_bar(area: &Area, lci_top: f64) -> DrawResult {
    let (left, top, bar_width, bar_height) = (14, 70, 26, HEIGHT as i32 - 250);
    area.draw(&Text::new(
        "lci",
        (left, top - 34),
        (FAMILY, 20).into_font(),
    ))?;
    let steps = 200;
    for i in 0..steps {
        let y0 = top + bar_height - bar_height * (i + 1) / steps;
        let y1 = top + bar_height - bar_height * i / steps;
        let value = lci_top * (i as f64 + 0.5) / steps as f64;
        area.draw(&Rectangle::new(
            [(left, y0), (left + bar_width, y1)],
            viridis(value, lci_top).filled(),
        ))?;
    }
    area.draw(&Rectangle::new(
        [(left, top), (left + bar_width, top + bar_height)],
        BLACK.stroke_width(1),
    ))?;
    let ticks = 5;
    for i in 0..=ticks {
        let value = lci_top * i as f64 / ticks as f64;
        let y = top + bar_height - bar_height * i / ticks;
        area.draw(&PathElement::new(
            [(left + bar_width, y), (left + bar_width + 6, y)],
            BLACK.stroke_width(1),
        ))?;
        area.draw(&Text::new(
            format!("{value:.2}"),
            (left + bar_width + 9, y - 8),
            (FAMILY, 15).into_font(),
        ))?;
    }
    let swatch = top + bar_height + 30;
    area.draw(&Rectangle::new(
        [(left, swatch), (left + bar_width, swatch + 20)],
        UNREACHABLE.filled(),
    ))?;
    let small = (FAMILY, 14).into_font();
    area.draw(&Text::new(
        "unreach-",
        (left + bar_width + 6, swatch - 2),
        small.clone(),
    ))?;
    area.draw(&Text::new(
        "able",
        (left + bar_width + 6, swatch + 13),
        small,
    ))?;
    Ok(())
}

/// Waypoint markers, one label per drawn position ("P1, P2" where two points coincide).
fn label_targets(
    targets: &[DVec3],
    project: impl Fn(DVec3) -> (f64, f64),
) -> Vec<((f64, f64), String)> {
    let mut labels: Vec<((f64, f64), String)> = Vec::new();
    for (index, p) in targets.iter().enumerate() {
        let at = project(*p);
        let same =
            |other: &(f64, f64)| (other.0 - at.0).abs() < 1e-6 && (other.1 - at.1).abs() < 1e-6;
        match labels.iter_mut().find(|(other, _)| same(other)) {
            Some((_, name)) => *name += &format!(", P{index}"),
            None => labels.push((at, format!("P{index}"))),
        }
    }
    labels
}
