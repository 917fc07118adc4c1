//! Slice maps, the data layer: one grid plane of a full map packed into a texture, and
//! `shaders/render_slice.wgsl` drawing it through the colormap at the plot's pixel size.

use bytemuck::{Pod, Zeroable};

use super::colormap::{rgba, BOUNDARY, NEAR_SINGULAR, UNREACHABLE};
use super::gpu::{gpu_error, Renderer};
use super::shaders::{slice_source, texture_entry};
use deltaspace_map::contract::metric_index;
use deltaspace_map::figures::{category, Metric};
use deltaspace_map::Error;
use deltaspace_map::{MapArrays, Thresholds};
use deltaspace_model::GridSpec;

/// Which grid plane a slice lies in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plane {
    /// Horizontal, at one z layer: x to the right, y up.
    Xy,
    /// Vertical, at one y row: x to the right, z down (the frame's z points down).
    Xz,
    /// Vertical, at one x column: y to the right, z down.
    Yz,
}

impl Plane {
    pub fn name(self) -> &'static str {
        match self {
            Plane::Xy => "XY",
            Plane::Xz => "XZ",
            Plane::Yz => "YZ",
        }
    }

    /// The grid axis held fixed (0 x, 1 y, 2 z) and the two drawn (horizontal, vertical).
    pub fn axes(self) -> (usize, usize, usize) {
        match self {
            Plane::Xy => (2, 0, 1),
            Plane::Xz => (1, 0, 2),
            Plane::Yz => (0, 1, 2),
        }
    }
}

/// One grid plane as the shader reads it.
#[derive(Debug, Clone, PartialEq)]
pub struct SliceTexels {
    pub plane: Plane,
    /// The index of the plane along its fixed axis, and its position there, mm.
    pub index: u32,
    pub position_mm: f64,
    pub columns: u32,
    pub rows: u32,
    /// Row-major from the top-left of the plot: [reachable, value, near-singular, category].
    pub texels: Vec<[f32; 4]>,
    /// mm at the first and the last column.
    pub horizontal_mm: (f64, f64),
    /// mm at the top and the bottom row.
    pub vertical_mm: (f64, f64),
}

/// Extracts plane `index` of `grid` (`values` = the metric at every sample).
pub fn extract(
    grid: &GridSpec,
    arrays: &MapArrays,
    values: &[f32],
    thresholds: Thresholds,
    plane: Plane,
    index: u32,
) -> SliceTexels {
    let (fixed, horizontal, vertical) = plane.axes();
    let dims = grid.dims;
    let (columns, rows) = (dims[horizontal], dims[vertical]);
    let t1 = arrays.metric(metric_index("t1"));
    let t2 = arrays.metric(metric_index("t2"));
    let axis_mm = |axis: usize, at: u32| grid.origin[axis] + grid.step * at as f64;
    let mut texels = Vec::with_capacity(columns as usize * rows as usize);
    for row in 0..rows {
        // y grows upward in the XY plot; z grows downward in the vertical ones.
        let v = if plane == Plane::Xy {
            rows - 1 - row
        } else {
            row
        };
        for u in 0..columns {
            let mut at = [0u32; 3];
            at[fixed] = index;
            at[horizontal] = u;
            at[vertical] = v;
            let sample = at[0] as usize
                + dims[0] as usize * (at[1] as usize + dims[1] as usize * at[2] as usize);
            let bits = arrays.reasons[sample];
            let reachable = bits == 0;
            let near = reachable
                && ((t1[sample] as f64) < thresholds.near_type1
                    || (t2[sample] as f64) < thresholds.near_type2);
            let value = if reachable && values[sample].is_finite() {
                values[sample]
            } else {
                0.0
            };
            texels.push([
                reachable as u8 as f32,
                value,
                near as u8 as f32,
                category(bits) as f32,
            ]);
        }
    }
    let last = |axis: usize| axis_mm(axis, dims[axis] - 1);
    let vertical_mm = if plane == Plane::Xy {
        (last(vertical), grid.origin[vertical])
    } else {
        (grid.origin[vertical], last(vertical))
    };
    SliceTexels {
        plane,
        index,
        position_mm: axis_mm(fixed, index),
        columns,
        rows,
        texels,
        horizontal_mm: (grid.origin[horizontal], last(horizontal)),
        vertical_mm,
    }
}

/// The slice shader's uniform block, WGSL `SliceParams` in render_slice.wgsl (layout-tested).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct SliceParams {
    pub size_px: [f32; 2],
    pub texels: [f32; 2],
    pub value_min: f32,
    pub value_span: f32,
    pub categorical: u32,
    pub hatch_px: f32,
    pub line_px: f32,
    pub pad: [f32; 3],
    pub unreachable: [f32; 4],
    pub boundary: [f32; 4],
    pub near_outline: [f32; 4],
}

/// Draws `slice` at `width`×`height` px; `range` is the colour range of the metric.
pub fn draw(
    renderer: &Renderer,
    slice: &SliceTexels,
    metric: Metric,
    range: (f64, f64),
    width: u32,
    height: u32,
) -> Result<Vec<u8>, Error> {
    let limit = renderer.max_texture_2d();
    if slice.columns > limit || slice.rows > limit || width > limit || height > limit {
        return Err(Error::input(
            "figure",
            format!(
                "a {}×{} sample slice drawn at {width}×{height} px exceeds this adapter's 2-D \
                 texture limit of {limit}; use a coarser --step or a smaller --size",
                slice.columns, slice.rows
            ),
        ));
    }
    let layout = renderer.figure_layout(
        "slice",
        &[texture_entry(2, wgpu::TextureViewDimension::D2, false)],
    );
    let pipeline = renderer
        .fullscreen_pipeline("render_slice.wgsl", &slice_source(), &layout)
        .map_err(gpu_error)?;
    let texture = renderer.data_texture(
        "slice data",
        wgpu::TextureDimension::D2,
        [slice.columns, slice.rows, 1],
        wgpu::TextureFormat::Rgba32Float,
        bytemuck::cast_slice(&slice.texels),
    );
    let span = range.1 - range.0;
    let params = SliceParams {
        size_px: [width as f32, height as f32],
        texels: [slice.columns as f32, slice.rows as f32],
        value_min: range.0 as f32,
        value_span: if span > 0.0 { span as f32 } else { 1.0 },
        categorical: metric.is_categorical() as u32,
        hatch_px: 9.0,
        line_px: 2.0,
        pad: [0.0; 3],
        unreachable: rgba(UNREACHABLE),
        boundary: rgba(BOUNDARY),
        near_outline: rgba(NEAR_SINGULAR),
    };
    let params = renderer.uniform_buffer("slice params", bytemuck::bytes_of(&params));
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    let bind_group = renderer.figure_bind_group(
        "slice",
        &layout,
        &params,
        &[wgpu::BindingResource::TextureView(&view)],
    );
    renderer
        .draw_fullscreen(&pipeline, &bind_group, width, height)
        .map_err(gpu_error)
}
