// The grid of both map kernels: one slab of layers (records kernel) or of designs and layers
// (summary kernel), and a sample's position. MapGridParams in crates/gpu/src/params.rs
// (layout-tested). Binding 1 of both kernels.

struct MapGrid {
    // xyz: position of sample (0, 0, 0) of the whole grid, mm.
    origin: vec4<f32>,
    step: f32,
    nx: u32,
    ny: u32,
    nz: u32,
    // First layer (absolute k) of this dispatch.
    z_begin: u32,
    // Summary kernel: the first group and design of this dispatch, and tiles along x.
    group_begin: u32,
    design_begin: u32,
    tiles_x: u32,
    near_type1: f32,
    near_type2: f32,
    // Summary kernel: the layers this readback holds, [layer_base, layer_base + layer_count).
    layer_base: u32,
    layer_count: u32,
    // Summary kernel: the dispatch's permutations of its rows of workgroups (dispatch_row),
    // of layers and of designs, each coprime with its count.
    layer_stride: u32,
    design_stride: u32,
}

@group(0) @binding(1) var<uniform> grid: MapGrid;

// The position of sample (ix, iy, iz) of grid `g`, mm: the one expression both kernels use,
// so that a design's samples are bit for bit those of its map. The kernels' loops pass `g`
// read once before them (`let g = grid;`): a uniform's field used in a loop is read again at
// each use, and llvmpipe reads it lane by lane (DESIGN §7, "Uniforms read once, legs by
// constants").
fn position_in(g: MapGrid, ix: u32, iy: u32, iz: u32) -> vec3<f32> {
    return g.origin.xyz + g.step * vec3<f32>(f32(ix), f32(iy), f32(iz));
}

// `position_in` of this dispatch's grid.
fn position(ix: u32, iy: u32, iz: u32) -> vec3<f32> {
    return position_in(grid, ix, iy, iz);
}
