//! velocities.png: the seed's Figure 3.1, "Commanded Velocities (Cartesian and Joint)":
//! TCP velocity per axis and carriage speed per leg against time, with the segment starts,
//! the drive limit where one is set, and the first violation marked.

use std::path::Path;

use plotters::prelude::*;

use super::figure::{draw_series_key, save_png, Area, DrawResult};
use super::plan::Plan;
use super::sample::TrajSample;
use super::validate::{DriveLimits, Validation};
use crate::font::{ensure_registered, FAMILY};
use crate::Error;

const WIDTH: u32 = 1600;
const HEIGHT: u32 = 1000;
/// Enough points per curve for a 1600-pixel-wide plot; more only costs time.
const MAX_POINTS: usize = 6000;
pub const AXIS_COLOURS: [RGBColor; 3] = [
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(31, 119, 180),
];

/// What the figure is titled with.
pub struct FigureLabels<'a> {
    pub robot: &'a str,
    pub planner: &'a str,
}

/// Draws velocities.png to `path` (through a temporary file, renamed into place).
pub fn draw(
    path: &Path,
    labels: &FigureLabels,
    plan: &Plan,
    samples: &[TrajSample],
    validation: &Validation,
    limits: &DriveLimits,
) -> Result<(), Error> {
    ensure_registered();
    let mut pixels = vec![255u8; (WIDTH * HEIGHT * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (WIDTH, HEIGHT)).into_drawing_area();
        draw_into(&root, labels, plan, samples, validation, limits)
            .map_err(|err| Error::io(path.display(), err))?;
        root.present()
            .map_err(|err| Error::io(path.display(), err))?;
    }
    save_png(path, WIDTH, HEIGHT, pixels)
}

fn draw_into(
    root: &Area,
    labels: &FigureLabels,
    plan: &Plan,
    samples: &[TrajSample],
    validation: &Validation,
    limits: &DriveLimits,
) -> DrawResult {
    root.fill(&WHITE)?;
    let modes: Vec<&str> = {
        let mut names: Vec<&str> = plan.segments.iter().map(|s| s.mode.name()).collect();
        names.dedup();
        names
    };
    let title = format!(
        "Commanded velocities (Cartesian and joint) — {}, planner {}, {} move(s)",
        labels.robot,
        labels.planner,
        modes.join(" + ")
    );
    let root = root.titled(&title, (FAMILY, 30).into_font())?;
    let (top, bottom) = root.split_vertically(HEIGHT / 2 - 20);
    let stride = samples.len().div_ceil(MAX_POINTS).max(1);
    let thinned: Vec<&TrajSample> = samples
        .iter()
        .step_by(stride)
        .chain(samples.last())
        .collect();

    let cartesian: [Vec<Option<(f64, f64)>>; 3] = std::array::from_fn(|axis| {
        thinned
            .iter()
            .map(|s| s.v.map(|v| (s.t, v.to_array()[axis])))
            .collect()
    });
    let joint: [Vec<Option<(f64, f64)>>; 3] = std::array::from_fn(|leg| {
        thinned
            .iter()
            .map(|s| s.qd.map(|qd| (s.t, qd[leg])))
            .collect()
    });
    panel(
        &top,
        plan,
        validation,
        "TCP velocity (task space)",
        "velocity (mm/s)",
        ["vx", "vy", "vz"],
        &cartesian,
        None,
    )?;
    panel(
        &bottom,
        plan,
        validation,
        "Carriage speed (joint space)",
        "carriage speed (mm/s)",
        ["dq1/dt (leg 1)", "dq2/dt (leg 2)", "dq3/dt (leg 3)"],
        &joint,
        limits.joint_v_max,
    )?;
    Ok(())
}

#[expect(
    clippy::too_many_arguments,
    reason = "one panel's data, labels and markers; a struct would only rename them"
)]
fn panel(
    area: &Area,
    plan: &Plan,
    validation: &Validation,
    caption: &str,
    y_label: &str,
    names: [&str; 3],
    series: &[Vec<Option<(f64, f64)>>; 3],
    limit: Option<[f64; 3]>,
) -> DrawResult {
    let mut low: f64 = 0.0;
    let mut high: f64 = 0.0;
    for point in series.iter().flatten().flatten() {
        low = low.min(point.1);
        high = high.max(point.1);
    }
    if let Some(limit) = limit {
        let widest = limit.into_iter().fold(0.0, f64::max);
        low = low.min(-widest);
        high = high.max(widest);
    }
    let pad = 0.08 * (high - low).max(1e-3);
    let t_end = plan.duration.max(1e-3);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FAMILY, 24).into_font())
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..t_end, (low - pad)..(high + pad))?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(y_label)
        .label_style((FAMILY, 18).into_font())
        .axis_desc_style((FAMILY, 20).into_font())
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;

    let y_range = (low - pad, high + pad);
    for segment in &plan.segments {
        let t = segment.t_start;
        chart.draw_series(DashedLineSeries::new(
            [(t, y_range.0), (t, y_range.1)],
            6,
            4,
            RGBColor(150, 150, 150).stroke_width(1),
        ))?;
        chart.draw_series(std::iter::once(Text::new(
            format!("seg {} ({})", segment.number, segment.mode.name()),
            (
                t + 0.005 * t_end,
                y_range.1 - 0.02 * (y_range.1 - y_range.0),
            ),
            (FAMILY, 16).into_font().color(&RGBColor(90, 90, 90)),
        )))?;
    }
    if let Some(limit) = limit {
        for (leg, value) in limit.iter().enumerate() {
            for sign in [-1.0, 1.0] {
                chart.draw_series(DashedLineSeries::new(
                    [(0.0, sign * value), (t_end, sign * value)],
                    10,
                    6,
                    AXIS_COLOURS[leg].mix(0.6).stroke_width(1),
                ))?;
            }
        }
    }
    for (axis, points) in series.iter().enumerate() {
        let colour = AXIS_COLOURS[axis];
        let mut labelled = false;
        // A gap (no value) breaks the curve instead of drawing a false line across it.
        for run in points.split(Option::is_none) {
            let run: Vec<(f64, f64)> = run.iter().flatten().copied().collect();
            if run.is_empty() {
                continue;
            }
            let drawn = chart.draw_series(LineSeries::new(run, colour.stroke_width(2)))?;
            if !labelled {
                drawn.label(names[axis]).legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(3))
                });
                labelled = true;
            }
        }
    }
    if let Some(first) = validation.first {
        // Black, so that it is not read as one of the axis curves.
        let marker = RGBColor(0, 0, 0);
        chart
            .draw_series(std::iter::once(PathElement::new(
                [(first.t, y_range.0), (first.t, y_range.1)],
                marker.stroke_width(2),
            )))?
            .label(format!(
                "first violation: {} at t = {:.3} s",
                first.kind.name(),
                first.t
            ))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], marker.stroke_width(3)));
    }
    draw_series_key(&mut chart, SeriesLabelPosition::LowerRight, 17)
}
