// A slice map: the metric of one grid plane through the colormap, unreachable space grey,
// the workspace boundary and the near-singular regions outlined, the latter hatched.
// Drawn as one full-screen triangle over exactly the plot area of the figure.
#import render_common

// SliceParams in crates/gpu/src/render/slice.rs (layout-tested).
struct SliceParams {
    // Target size, px.
    size_px: vec2<f32>,
    // Samples of the slice: columns, rows (row 0 at the top of the plot).
    texels: vec2<f32>,
    value_min: f32,
    value_span: f32,
    // 1: colour by the category in alpha; 0: by the value in green.
    categorical: u32,
    // Period of the near-singular hatching, px.
    hatch_px: f32,
    // Width of the outlines, px.
    line_px: f32,
    pad0: f32,
    pad1: f32,
    pad2: f32,
    unreachable: vec4<f32>,
    boundary: vec4<f32>,
    near_outline: vec4<f32>,
}

@group(0) @binding(0) var<uniform> slice: SliceParams;
// r: 1 where reachable, g: the metric (0 where unreachable), b: 1 where near-singular,
// a: the reasons category.
@group(0) @binding(2) var slice_data: texture_2d<f32>;

fn texel(at: vec2<i32>) -> vec4<f32> {
    let last = vec2<i32>(slice.texels) - vec2<i32>(1, 1);
    return textureLoad(slice_data, clamp(at, vec2<i32>(0, 0), last), 0);
}

// Coverage of a line of width line_px along the 0.5 level of a bilinear field, given the
// field's value and gradient (per px).
fn line_coverage(value: f32, gradient_px: vec2<f32>) -> f32 {
    let slope = length(gradient_px);
    if (slope < 1e-6) {
        return 0.0;
    }
    let distance_px = abs(value - 0.5) / slope;
    return clamp(0.5 * slice.line_px + 0.5 - distance_px, 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let cells = max(slice.texels - vec2<f32>(1.0, 1.0), vec2<f32>(1.0, 1.0));
    // The left/top edge of the target is the first sample, the right/bottom edge the last.
    let s = frag.xy / slice.size_px * cells;
    let base = vec2<i32>(floor(s));
    let f = s - floor(s);
    let a = texel(base);
    let b = texel(base + vec2<i32>(1, 0));
    let c = texel(base + vec2<i32>(0, 1));
    let d = texel(base + vec2<i32>(1, 1));
    let wa = (1.0 - f.x) * (1.0 - f.y);
    let wb = f.x * (1.0 - f.y);
    let wc = (1.0 - f.x) * f.y;
    let wd = f.x * f.y;
    let px_per_cell = slice.size_px / cells;

    let reach = wa * a.r + wb * b.r + wc * c.r + wd * d.r;
    let reach_gradient = vec2<f32>(
        (1.0 - f.y) * (b.r - a.r) + f.y * (d.r - c.r),
        (1.0 - f.x) * (c.r - a.r) + f.x * (d.r - b.r),
    ) / px_per_cell;
    let near = wa * a.b + wb * b.b + wc * c.b + wd * d.b;
    let near_gradient = vec2<f32>(
        (1.0 - f.y) * (b.b - a.b) + f.y * (d.b - c.b),
        (1.0 - f.x) * (c.b - a.b) + f.x * (d.b - b.b),
    ) / px_per_cell;

    var colour = slice.unreachable.rgb;
    if (slice.categorical == 1u) {
        let nearest = texel(vec2<i32>(floor(s + vec2<f32>(0.5, 0.5))));
        colour = category_colour(u32(round(nearest.a)));
    } else if (reach >= 0.5) {
        // The value averaged over the reachable corners only: unreachable samples hold 0.
        let weighted = wa * a.r * a.g + wb * b.r * b.g + wc * c.r * c.g + wd * d.r * d.g;
        let value = weighted / reach;
        colour = colormap((value - slice.value_min) / slice.value_span);
    }
    if (reach >= 0.5 && near >= 0.5) {
        let stripe = fract((frag.x + frag.y) / slice.hatch_px);
        if (stripe < 0.35) {
            colour = mix(colour, vec3<f32>(1.0, 1.0, 1.0), 0.75);
        }
    }
    if (reach >= 0.25) {
        colour = mix(colour, slice.near_outline.rgb, line_coverage(near, near_gradient));
    }
    colour = mix(colour, slice.boundary.rgb, line_coverage(reach, reach_gradient));
    return vec4<f32>(colour, 1.0);
}
