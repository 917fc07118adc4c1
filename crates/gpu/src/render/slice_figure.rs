//! A slice figure: the GPU's slice map in a plot with equal mm scales on both axes, ticks in
//! mm, the usable-cylinder outlines, the colorbar (or the category legend), a legend row
//! with a scale bar, and a title naming robot, plane, metric and grid step.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::colormap::{viridis_rgb, BOUNDARY, CYLINDER, NEAR_SINGULAR, UNREACHABLE};
use super::facts::AreaFacts;
use super::figure::{draw_title, nice_length, Area, Canvas, DrawResult, Fonts, Rect, INK};
use super::gpu::Renderer;
use super::labels::LabelBackend;
use super::legend::{draw_colour_key, draw_legend, Mark};
use super::scene::MapScene;
use super::slice::{draw, extract, Plane, SliceTexels};
use deltaspace_map::area::section;
use deltaspace_map::Error;
use deltaspace_model::Model;

/// The Ø of the requested-diameter cylinder (igus: 360 mm) is outlined in this colour.
const REQUESTED: RGBColor = RGBColor(255, 176, 0);

/// The working area of `map --area` is outlined in this colour.
const AREA: RGBColor = RGBColor(0, 224, 255);

/// A composed figure and where its data layer lies, for tests and callers.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub canvas: Canvas,
    /// The pixels the data layer covers.
    pub plot: Rect,
    /// mm at the plot's left and right edges.
    pub horizontal_mm: (f64, f64),
    /// mm at the plot's top and bottom edges.
    pub vertical_mm: (f64, f64),
    /// The colorbar's range and where it is drawn (`None` for categories).
    pub colour_range: Option<(f64, f64)>,
    pub colorbar: Option<Rect>,
}

impl Figure {
    #[cfg(test)]
    /// The pixel of the data layer that holds the point (`u`, `v`) mm of the plot plane.
    pub fn pixel_at(&self, u: f64, v: f64) -> Option<(u32, u32)> {
        let fx = (u - self.horizontal_mm.0) / (self.horizontal_mm.1 - self.horizontal_mm.0);
        let fy = (v - self.vertical_mm.0) / (self.vertical_mm.1 - self.vertical_mm.0);
        if !((0.0..=1.0).contains(&fx) && (0.0..=1.0).contains(&fy)) {
            return None;
        }
        let col = ((fx * self.plot.w as f64) as u32).min(self.plot.w - 1);
        let row = ((fy * self.plot.h as f64) as u32).min(self.plot.h - 1);
        Some((self.plot.x as u32 + col, self.plot.y as u32 + row))
    }
}

/// Where the plot of a slice `extent_mm` (horizontal, vertical) goes in a figure.
pub fn plot_rect(width: u32, height: u32, fonts: &Fonts, extent_mm: (f64, f64)) -> Rect {
    let left = fonts.px(92.0);
    let right = fonts.px(215.0);
    let top = fonts.px(84.0);
    let bottom = fonts.px(60.0 + 62.0);
    let available_w = (width as f64 - left - right).max(16.0);
    let available_h = (height as f64 - top - bottom).max(16.0);
    let px_per_mm = (available_w / extent_mm.0).min(available_h / extent_mm.1);
    let w = (extent_mm.0 * px_per_mm).round().max(8.0) as u32;
    let h = (extent_mm.1 * px_per_mm).round().max(8.0) as u32;
    Rect {
        x: (left + 0.5 * (available_w - w as f64)).round() as i32,
        y: (top + 0.5 * (available_h - h as f64)).round() as i32,
        w,
        h,
    }
}

/// Draws plane `index` of the scene's map into a `width`×`height` figure. `xy_marks` are the
/// z of the XY slices, marked on the vertical slices.
pub fn slice_figure(
    renderer: &Renderer,
    scene: &MapScene,
    plane: Plane,
    index: u32,
    size: (u32, u32),
    xy_marks: &[f64],
) -> Result<Figure, Error> {
    let (width, height) = size;
    let fonts = Fonts::for_size(width, height);
    let slice = extract(
        scene.grid,
        scene.arrays,
        &scene.values,
        scene.facts.thresholds,
        plane,
        index,
    );
    let extent = (
        slice.horizontal_mm.1 - slice.horizontal_mm.0,
        (slice.vertical_mm.1 - slice.vertical_mm.0).abs(),
    );
    let plot = plot_rect(width, height, &fonts, extent);
    let layer = draw(renderer, &slice, scene.metric, scene.range, plot.w, plot.h)?;
    let mut canvas = Canvas::new(width, height);
    canvas.blit_rgba(plot, &layer);
    let categorical = scene.metric.is_categorical();
    let bar_h = (plot.h as f64).max(0.6 * (height as f64 - fonts.px(84.0 + 122.0)));
    // An empty workspace has no data range: no colorbar, and the legend says why.
    let coloured = !categorical && scene.any_reachable;
    let colorbar = coloured.then_some(Rect {
        x: plot.right() + fonts.px(50.0) as i32,
        y: plot.y + (plot.h as i32 - bar_h as i32) / 2,
        w: fonts.px(26.0) as u32,
        h: bar_h as u32,
    });
    let furniture = Furniture {
        slice: &slice,
        plot,
        colorbar,
        xy_marks,
    };
    canvas.draw(&renderer.labels, |root| {
        decorate(root, &fonts, scene, &furniture)
    })?;
    Ok(Figure {
        canvas,
        plot,
        horizontal_mm: slice.horizontal_mm,
        vertical_mm: slice.vertical_mm,
        colour_range: coloured.then_some(scene.range),
        colorbar,
    })
}

/// Where the pieces of a slice figure go.
struct Furniture<'a> {
    slice: &'a SliceTexels,
    plot: Rect,
    colorbar: Option<Rect>,
    xy_marks: &'a [f64],
}

fn axis_name(axis: usize) -> &'static str {
    ["x", "y", "z"][axis]
}

fn decorate(root: &Area, fonts: &Fonts, scene: &MapScene, furniture: &Furniture) -> DrawResult {
    let (slice, plot, xy_marks) = (furniture.slice, furniture.plot, furniture.xy_marks);
    let (fixed, horizontal, vertical) = slice.plane.axes();
    let title = format!(
        "{} — {} slice at {} = {} mm — {}",
        scene.facts.robot,
        slice.plane.name(),
        axis_name(fixed),
        slice.position_mm,
        scene.metric.label(scene.model.architecture())
    );
    draw_title(root, fonts, &title, &scene.facts.describe())?;
    // Vertical slices draw −z upward so that z grows down the page, as on the robot.
    let flip = slice.plane != Plane::Xy;
    let chart_v = |v: f64| if flip { -v } else { v };
    let label_left = fonts.px(76.0) as u32;
    let label_bottom = fonts.px(52.0) as u32;
    let area = root.clone().shrink(
        (plot.x - label_left as i32, plot.y),
        (plot.w + label_left, plot.h + label_bottom),
    );
    let (h0, h1) = slice.horizontal_mm;
    let (top, bottom) = (chart_v(slice.vertical_mm.0), chart_v(slice.vertical_mm.1));
    let mut chart = ChartBuilder::on(&area)
        .margin(0)
        .x_label_area_size(label_bottom)
        .y_label_area_size(label_left)
        .build_cartesian_2d(h0..h1, bottom..top)?;
    // `+ 0.0` turns the −0 of a negated 0 into 0.
    let unflip = move |v: &f64| format!("{:.0}", if flip { -*v + 0.0 } else { *v });
    let v_desc = if flip {
        "z (mm, pointing down)".to_string()
    } else {
        format!("{} (mm)", axis_name(vertical))
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(9)
        .y_labels(9)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&unflip)
        .x_desc(format!("{} (mm)", axis_name(horizontal)))
        .y_desc(v_desc)
        .label_style(fonts.style(14.0, INK))
        .axis_desc_style(fonts.style(16.0, INK))
        .axis_style(INK.stroke_width(1))
        .draw()?;
    root.draw(&Rectangle::new(
        [(plot.x, plot.y), (plot.right(), plot.bottom())],
        INK.stroke_width(1),
    ))?;

    let mut legend: Vec<(Mark, String)> = Vec::new();
    if !scene.metric.is_categorical() {
        let [r, g, b] = UNREACHABLE;
        legend.push((Mark::Swatch(RGBColor(r, g, b)), "unreachable".into()));
    }
    let [r, g, b] = BOUNDARY;
    legend.push((Mark::Line(RGBColor(r, g, b)), "workspace boundary".into()));
    let [hr, hg, hb] = viridis_rgb(0.15);
    let [nr, ng, nb] = NEAR_SINGULAR;
    let thresholds = scene.facts.thresholds;
    legend.push((
        Mark::Hatched(RGBColor(hr, hg, hb), WHITE, RGBColor(nr, ng, nb)),
        format!(
            "near-singular (t1 < {} or t2 < {}), outlined",
            thresholds.near_type1, thresholds.near_type2
        ),
    ));
    let [cr, cg, cb] = CYLINDER;
    let cylinders = [
        (
            scene.facts.cylinder,
            RGBColor(cr, cg, cb),
            "usable cylinder",
        ),
        (
            scene.facts.cylinder_at_diameter,
            REQUESTED,
            "tallest cylinder of",
        ),
    ];
    for (cylinder, colour, name) in cylinders {
        let Some(c) = cylinder else { continue };
        let radius = 0.5 * c.diameter_mm;
        let outline: Vec<(f64, f64)> = if flip {
            let (zt, zb) = (chart_v(c.z_top_mm), chart_v(c.z_bottom_mm));
            vec![
                (-radius, zt),
                (radius, zt),
                (radius, zb),
                (-radius, zb),
                (-radius, zt),
            ]
        } else if (c.z_top_mm..=c.z_bottom_mm).contains(&slice.position_mm) {
            (0..=180)
                .map(|i| {
                    let angle = i as f64 / 180.0 * std::f64::consts::TAU;
                    (radius * angle.cos(), radius * angle.sin())
                })
                .collect()
        } else {
            Vec::new()
        };
        if !outline.is_empty() {
            chart.draw_series(LineSeries::new(outline.clone(), INK.stroke_width(5)))?;
            chart.draw_series(DashedLineSeries::new(outline, 9, 6, colour.stroke_width(3)))?;
        }
        legend.push((
            Mark::Dashed(colour),
            format!(
                "{name} Ø{:.0} mm: {:.0} mm tall{}",
                c.diameter_mm,
                c.height_mm,
                if !flip && outline_missing(&c, slice.position_mm) {
                    " (not in this layer)"
                } else {
                    ""
                }
            ),
        ));
    }
    if let Some(area) = &scene.facts.area {
        legend.push(draw_area(&mut chart, slice, area)?);
    }
    if flip {
        for &z in xy_marks {
            let y = chart_v(z);
            chart.draw_series(DashedLineSeries::new(
                [(h0, y), (h1, y)],
                4,
                4,
                INK.stroke_width(1),
            ))?;
            let (px, py) = chart.backend_coord(&(h1, y));
            root.draw(&Text::new(
                format!("XY z = {z}"),
                (px - 4, py - 4),
                fonts
                    .style(13.0, INK)
                    .pos(Pos::new(HPos::Right, VPos::Bottom)),
            ))?;
        }
    } else {
        draw_rails(&mut chart, scene, fonts)?;
    }
    // The scale bar: the plot's width may be 0 mm (a one-sample grid), then it has none.
    let width_mm = h1 - h0;
    if width_mm > 0.0 {
        let bar_mm = nice_length(0.3 * width_mm);
        legend.push((
            Mark::ScaleBar((bar_mm * plot.w as f64 / width_mm).round() as i32),
            format!("{bar_mm} mm"),
        ));
    }
    draw_legend(root, fonts, plot.bottom() + fonts.px(70.0) as i32, &legend)?;
    let corner = (plot.right(), plot.y);
    draw_colour_key(root, fonts, scene, furniture.colorbar, corner, 8.0)
}

/// Outlines the working area: its footprint on an XY slice within its z extent, and on a
/// vertical slice its prism's section (the footprint's crossings of the slice's line, over
/// its z extent); gives its legend entry.
fn draw_area(
    chart: &mut Chart,
    slice: &SliceTexels,
    area: &AreaFacts,
) -> Result<(Mark, String), Box<dyn std::error::Error>> {
    let Some((outline, z_top, z_bottom, height)) = &area.prism else {
        return Ok((
            Mark::Dashed(AREA),
            format!("{} area: does not fit", area.label),
        ));
    };
    let (fixed, _, _) = slice.plane.axes();
    let shapes: Vec<Vec<(f64, f64)>> = if slice.plane == Plane::Xy {
        if (*z_top..=*z_bottom).contains(&slice.position_mm) {
            let mut ring: Vec<(f64, f64)> = outline.iter().map(|p| (p[0], p[1])).collect();
            ring.push(ring[0]);
            vec![ring]
        } else {
            Vec::new()
        }
    } else {
        let (top, bottom) = (-z_top, -z_bottom);
        section(outline, fixed, slice.position_mm)
            .into_iter()
            .map(|(a, b)| vec![(a, top), (b, top), (b, bottom), (a, bottom), (a, top)])
            .collect()
    };
    for shape in &shapes {
        chart.draw_series(LineSeries::new(shape.clone(), INK.stroke_width(5)))?;
        chart.draw_series(DashedLineSeries::new(
            shape.clone(),
            9,
            6,
            AREA.stroke_width(3),
        ))?;
    }
    let missing = if !shapes.is_empty() {
        ""
    } else if slice.plane == Plane::Xy {
        " (not in this layer)"
    } else {
        " (not in this slice)"
    };
    Ok((
        Mark::Dashed(AREA),
        format!("{} area: {height:.0} mm tall{missing}", area.label),
    ))
}

fn outline_missing(c: &deltaspace_map::Cylinder, z: f64) -> bool {
    !(c.z_top_mm..=c.z_bottom_mm).contains(&z)
}

type Chart<'a, 'b> = ChartContext<
    'a,
    LabelBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Where each leg starts (the rail's carriage pivot at stroke_min, or the arm's shoulder),
/// seen from below, labelled by leg so that the slice can be oriented against the robot.
fn draw_rails(chart: &mut Chart, scene: &MapScene, fonts: &Fonts) -> DrawResult {
    let (x_range, y_range) = (chart.x_range(), chart.y_range());
    for leg in 0..3 {
        let top = match &scene.model {
            Model::Linear(model) => model.carriage_pivot(leg, model.stroke().0),
            Model::Rotary(model) => model.geometry.base_radius * model.radial[leg],
        };
        if !(x_range.contains(&top.x) && y_range.contains(&top.y)) {
            continue;
        }
        chart.draw_series(std::iter::once(Circle::new(
            (top.x, top.y),
            fonts.px(5.0) as i32,
            INK.filled(),
        )))?;
        let label = EmptyElement::at((top.x, top.y))
            + Text::new(
                format!("leg {}", leg + 1),
                (0, -(fonts.px(7.0) as i32)),
                fonts
                    .style(14.0, INK)
                    .pos(Pos::new(HPos::Center, VPos::Bottom)),
            );
        chart.draw_series(std::iter::once(label))?;
    }
    Ok(())
}
