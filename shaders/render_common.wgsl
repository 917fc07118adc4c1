// Shared by the figure shaders (render_slice.wgsl, render_view3d.wgsl): composed in front
// of each by src/render/shaders.rs. Binding 1 of group 0 is always the colour tables.

// `Colours` in crates/gpu/src/render/shaders.rs (layout-tested).
struct Colours {
    // matplotlib's viridis, 16 evenly spaced entries (src/render/colormap.rs VIRIDIS).
    viridis: array<vec4<f32>, 16>,
    // The `reasons` categories (src/render/colormap.rs CATEGORIES), unused slots grey.
    palette: array<vec4<f32>, 8>,
}

@group(0) @binding(1) var<uniform> colours: Colours;

// One triangle that covers the whole target: (-1, -1), (3, -1), (-1, 3).
@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let x = f32((index << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(index & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

// Linear interpolation in the viridis table at t (clamped to [0, 1]); the same as
// colormap::viridis in Rust, which draws the colorbar.
fn colormap(t: f32) -> vec3<f32> {
    let x = clamp(t, 0.0, 1.0) * 15.0;
    let low = min(u32(floor(x)), 14u);
    let frac = x - f32(low);
    return mix(colours.viridis[low].rgb, colours.viridis[low + 1u].rgb, frac);
}

// The colour of category `index` (0 = reachable).
fn category_colour(index: u32) -> vec3<f32> {
    return colours.palette[min(index, 7u)].rgb;
}
