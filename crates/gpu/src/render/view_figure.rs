//! The 3D figures: the reachable volume with the robot in it (`view3d.png`), and the robot
//! alone (`pose`). The GPU draws the view; plotters adds the title, the box's x/y/z axes
//! with mm ticks projected by the same camera, the colorbar and a legend with a scale bar.

use glam::DVec3;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::camera::{box_corners, Camera};
use super::colormap::VIOLATION;
use super::field::{build_field, Field};
use super::figure::{
    draw_title, format_tick, nice_length, nice_ticks, Area, Canvas, DrawResult, Fonts, Rect,
    FACT_SEPARATOR, INK, MUTED,
};
use super::gpu::Renderer;
use super::legend::{draw_colour_key, draw_legend, Mark};
use super::robot::{robot_shapes, shapes_bounds};
use super::scene::MapScene;
use super::view3d::{draw, Skipping};
use deltaspace_map::figures::{Pose, ViewOptions};
use deltaspace_map::Error;
use deltaspace_model::{Geometry, Model};

/// A composed 3D figure.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewFigure {
    pub canvas: Canvas,
    /// Where the GPU's view lies in the figure.
    pub view: Rect,
    pub camera: Camera,
    /// The colorbar's range and where it is drawn (`None` for categories and poses).
    pub colour_range: Option<(f64, f64)>,
    pub colorbar: Option<Rect>,
}

/// Draws the robot at `pose` inside the scene's reachable volume, or alone without a scene.
pub fn view_figure(
    renderer: &Renderer,
    scene: Option<&MapScene>,
    model: &Model,
    pose: &Pose,
    options: &ViewOptions,
) -> Result<ViewFigure, Error> {
    let field = scene.map(|scene| scene_field(renderer, scene));
    let volume = scene.zip(field.as_ref());
    view_figure_of(renderer, volume, model, pose, options)
}

/// The volume texture of the scene's map, as [`view_figure_of`] draws it.
pub fn scene_field(renderer: &Renderer, scene: &MapScene) -> Field {
    build_field(
        scene.grid,
        scene.arrays,
        &scene.values,
        scene.metric,
        scene.range,
        renderer.max_texture_3d(),
    )
}

/// [`view_figure`] with the scene's volume texture built beforehand ([`scene_field`]), so
/// that a caller can build it while it does other work.
pub fn view_figure_of(
    renderer: &Renderer,
    volume: Option<(&MapScene, &Field)>,
    model: &Model,
    pose: &Pose,
    options: &ViewOptions,
) -> Result<ViewFigure, Error> {
    let scene = volume.map(|(scene, _)| scene);
    let (width, height) = options.size;
    let fonts = Fonts::for_size(width, height);
    let band = if scene.is_some() {
        fonts.px(215.0)
    } else {
        0.0
    };
    let top = fonts.px(84.0);
    let bottom = fonts.px(64.0);
    let view = Rect {
        x: 0,
        y: top as i32,
        w: (width as f64 - band).max(16.0) as u32,
        h: (height as f64 - top - bottom).max(16.0) as u32,
    };
    let shapes = robot_shapes(model, pose);
    let (mut low, mut high) = shapes_bounds(&shapes);
    if let Some(scene) = scene {
        let b = scene.grid.bounds();
        low = low.min(DVec3::new(b[0], b[2], b[4]));
        high = high.max(DVec3::new(b[1], b[3], b[5]));
    }
    let camera = Camera::fit(
        options.azimuth_deg,
        options.elevation_deg,
        low,
        high,
        view.w,
        view.h,
        fonts.px(64.0),
    );
    let categorical = scene.is_some_and(|scene| scene.metric.is_categorical());
    let field = volume.map(|(_, field)| field);
    let pixels = draw(
        renderer,
        field,
        categorical,
        &shapes,
        &camera,
        Skipping::Safe,
    )?;
    let mut canvas = Canvas::new(width, height);
    canvas.blit_rgba(view, &pixels);
    let coloured = scene.filter(|s| !s.metric.is_categorical() && s.any_reachable);
    let colorbar = coloured.map(|_| Rect {
        x: view.right() + fonts.px(50.0) as i32,
        y: view.y + fonts.px(40.0) as i32,
        w: fonts.px(26.0) as u32,
        h: (view.h as f64 - fonts.px(80.0)).max(40.0) as u32,
    });
    let labels = Labels {
        scene,
        model,
        pose,
        options,
        colorbar,
    };
    canvas.draw(&renderer.labels, |root| {
        decorate(root, &fonts, &labels, &camera, view, (low, high))
    })?;
    Ok(ViewFigure {
        canvas,
        view,
        camera,
        colour_range: coloured.map(|s| s.range),
        colorbar,
    })
}

struct Labels<'a> {
    scene: Option<&'a MapScene<'a>>,
    model: &'a Model,
    pose: &'a Pose,
    options: &'a ViewOptions,
    colorbar: Option<Rect>,
}

fn decorate(
    root: &Area,
    fonts: &Fonts,
    labels: &Labels,
    camera: &Camera,
    view: Rect,
    bounds: (DVec3, DVec3),
) -> DrawResult {
    let geometry = &labels.model.geometry();
    let angles = format!(
        "view azimuth {}°, elevation {}° (orthographic)",
        labels.options.azimuth_deg, labels.options.elevation_deg
    );
    let (title, subtitle) = match labels.scene {
        Some(scene) => (
            format!(
                "{} — reachable workspace coloured by {}",
                scene.facts.robot,
                scene.metric.label(scene.model.architecture())
            ),
            format!("{}{FACT_SEPARATOR}{angles}", scene.facts.describe()),
        ),
        None => (
            format!("{} — robot at {}", geometry.name(), labels.pose.describe()),
            format!("{}{FACT_SEPARATOR}{angles}", dimensions(geometry)),
        ),
    };
    draw_title(root, fonts, &title, &subtitle)?;
    draw_axes(root, fonts, camera, view, bounds)?;

    let mut legend: Vec<(Mark, String)> = Vec::new();
    let pose_text = if labels.scene.is_some() {
        format!("robot at {}", labels.pose.describe())
    } else {
        match labels.model {
            Model::Linear(_) => "carriages orange, platform blue".to_string(),
            Model::Rotary(_) => "motors orange, platform blue".to_string(),
        }
    };
    legend.push((Mark::Swatch(RGBColor(237, 128, 31)), pose_text));
    if labels.pose.violates() {
        let mut messages: Vec<String> = labels.pose.violations.iter().flatten().cloned().collect();
        messages.dedup();
        let [r, g, b] = VIOLATION;
        legend.push((
            Mark::Line(RGBColor(r, g, b)),
            format!("red rods violate a limit: {}", messages.join("; ")),
        ));
    }
    if let Some(scene) = labels.scene {
        legend.push((
            Mark::Swatch(RGBColor(160, 170, 185)),
            "robot parts behind the surface shown faint".into(),
        ));
        if scene.metric.is_categorical() {
            legend.push((
                Mark::Swatch(RGBColor(230, 159, 0)),
                "surface coloured by the limit just outside it".into(),
            ));
        }
    }
    let bar_mm = nice_length(0.25 * view.w as f64 / camera.px_per_mm);
    legend.push((
        Mark::ScaleBar((bar_mm * camera.px_per_mm).round() as i32),
        format!("{bar_mm} mm in the view plane"),
    ));
    draw_legend(root, fonts, view.bottom() + fonts.px(18.0) as i32, &legend)?;
    if let Some(scene) = labels.scene {
        let corner = (view.right(), view.y);
        draw_colour_key(root, fonts, scene, labels.colorbar, corner, 40.0)?;
    }
    Ok(())
}

/// Three edges of the scene's box as x, y and z axes with mm ticks: x and y along the
/// lowest edges on screen, z along the leftmost vertical edge.
fn draw_axes(
    root: &Area,
    fonts: &Fonts,
    camera: &Camera,
    view: Rect,
    bounds: (DVec3, DVec3),
) -> DrawResult {
    let (low, high) = bounds;
    let to_screen = |p: DVec3| {
        let (x, y) = camera.project(p);
        (x + view.x as f64, y + view.y as f64)
    };
    let centre = to_screen(0.5 * (low + high));
    let corners = box_corners(low, high);
    for axis in 0..3 {
        // The four edges along `axis`: pairs of corners that differ only in that bit.
        let edges: Vec<(DVec3, DVec3)> = (0..8)
            .filter(|index| index & (1 << axis) == 0)
            .map(|index| (corners[index], corners[index | (1 << axis)]))
            .collect();
        let score = |edge: &(DVec3, DVec3)| {
            let (x, y) = to_screen(0.5 * (edge.0 + edge.1));
            if axis == 2 {
                -x
            } else {
                y
            }
        };
        let Some(&(start, end)) = edges.iter().max_by(|a, b| score(a).total_cmp(&score(b))) else {
            continue;
        };
        let (sx, sy) = to_screen(start);
        let (ex, ey) = to_screen(end);
        let (mx, my) = (0.5 * (sx + ex), 0.5 * (sy + ey));
        let (mut ox, mut oy) = (mx - centre.0, my - centre.1);
        // Push labels away from the box, perpendicular to the edge on screen.
        let (dx, dy) = (ex - sx, ey - sy);
        let length = dx.hypot(dy).max(1e-9);
        let (nx, ny) = (-dy / length, dx / length);
        let side = if nx * ox + ny * oy >= 0.0 { 1.0 } else { -1.0 };
        (ox, oy) = (nx * side, ny * side);
        root.draw(&PathElement::new(
            [(sx as i32, sy as i32), (ex as i32, ey as i32)],
            MUTED.stroke_width(2),
        ))?;
        let (ticks, step) = nice_ticks(start[axis], end[axis], 5);
        let tick_style = fonts
            .style(13.0, INK)
            .pos(Pos::new(HPos::Center, VPos::Center));
        for value in ticks {
            let mut p = start;
            p[axis] = value;
            let (px, py) = to_screen(p);
            let tick = fonts.px(7.0);
            root.draw(&PathElement::new(
                [
                    (px as i32, py as i32),
                    ((px + ox * tick) as i32, (py + oy * tick) as i32),
                ],
                INK.stroke_width(1),
            ))?;
            let gap = fonts.px(22.0);
            root.draw(&Text::new(
                format_tick(value, step),
                ((px + ox * gap) as i32, (py + oy * gap) as i32),
                tick_style.clone(),
            ))?;
        }
        let name = ["x (mm)", "y (mm)", "z (mm, down)"][axis];
        let gap = fonts.px(46.0);
        root.draw(&Text::new(
            name,
            ((mx + ox * gap) as i32, (my + oy * gap) as i32),
            fonts
                .style(15.0, INK)
                .pos(Pos::new(HPos::Center, VPos::Center)),
        ))?;
    }
    Ok(())
}

/// The robot's dimensions for a subtitle.
fn dimensions(geometry: &Geometry) -> String {
    match geometry {
        Geometry::Linear(g) => {
            format!(
            "rod {} mm, base radius {} mm, effector radius {} mm, rails at {}°, stroke {} … {} mm",
            g.rod_length, g.base_radius, g.effector_radius, g.rail_angle_deg, g.stroke_min,
            g.stroke_max
        )
        }
        Geometry::Rotary(g) => {
            format!(
            "upper arm {} mm, rod {} mm, base radius {} mm, effector radius {} mm, arms {} … {}°",
            g.upper_arm_length, g.rod_length, g.base_radius, g.effector_radius, g.joint_min_deg,
            g.joint_max_deg
        )
        }
    }
}
