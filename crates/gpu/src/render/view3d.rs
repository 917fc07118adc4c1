//! The 3D view, the data layer: the reachable volume of a full map as a 3-D texture, the
//! robot's shapes and the camera, drawn by `shaders/render_view3d.wgsl` at `SUPERSAMPLE`²
//! samples per pixel and averaged down.

use bytemuck::{Pod, Zeroable};
use glam::DVec3;

use super::bricks::{Bricks, BRICK_TEXELS};
use super::camera::Camera;
use super::field::Field;
use super::gpu::{gpu_error, Renderer};
use super::robot::Primitive;
use super::shaders::{texture_entry, uint_texture_entry, view3d_source};
use super::target::CLEAR_COLOUR;
use super::tiles::{tile_masks, TileMasks, TILE_PX};
use deltaspace_map::Error;

/// Samples per pixel side (2: four rays per pixel), where the adapter's texture limit allows.
pub const SUPERSAMPLE: u32 = 2;
/// The most shapes a view draws (the length of the shader's array).
pub const MAX_PRIMITIVES: usize = 48;

/// The 3D view's uniform block, WGSL `ViewParams` in render_view3d.wgsl (layout-tested).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct ViewParams {
    pub size_px: [f32; 2],
    pub px_per_mm: f32,
    pub flags: u32,
    pub look_at: [f32; 4],
    pub right: [f32; 4],
    pub up: [f32; 4],
    pub forward: [f32; 4],
    pub light: [f32; 4],
    pub volume_min: [f32; 4],
    pub volume_dims: [f32; 4],
    pub march_min: [f32; 4],
    pub march_max: [f32; 4],
    pub background: [f32; 4],
    pub ghost: f32,
    pub primitive_count: u32,
    /// Side of a tile of the tile masks, px of the target.
    pub tile_px: u32,
    /// Texels along each side of a brick of the brick marks.
    pub brick_texels: u32,
    pub primitives: [Primitive; MAX_PRIMITIVES],
}

fn v4(v: DVec3, w: f64) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w as f32]
}

/// What the view may skip. The skipping changes no pixel; [`Skipping::Nothing`] is the
/// reference the tests hold it to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Skipping {
    /// The empty bricks of the volume, the shapes a tile cannot show, the tiles that show
    /// only background.
    Safe,
    /// Nothing: every march sample, every shape on every pixel.
    #[cfg_attr(
        not(test),
        expect(dead_code, reason = "the tests' reference for the skipping")
    )]
    Nothing,
}

/// Draws the view: `field` (when given) and `shapes`, seen by `camera`; RGBA8 pixels at the
/// camera's size.
pub fn draw(
    renderer: &Renderer,
    field: Option<&Field>,
    categorical: bool,
    shapes: &[Primitive],
    camera: &Camera,
    skipping: Skipping,
) -> Result<Vec<u8>, Error> {
    let limit = renderer.max_texture_2d();
    if camera.width > limit || camera.height > limit {
        return Err(Error::input(
            "--size",
            format!(
                "{}×{} px exceeds this adapter's 2-D texture limit of {limit} px",
                camera.width, camera.height
            ),
        ));
    }
    if shapes.len() > MAX_PRIMITIVES {
        return Err(Error::input(
            "figure",
            format!(
                "{} shapes, more than the {MAX_PRIMITIVES} a view draws",
                shapes.len()
            ),
        ));
    }
    let factor = if camera.width * SUPERSAMPLE <= limit && camera.height * SUPERSAMPLE <= limit {
        SUPERSAMPLE
    } else {
        1
    };
    let fine = camera.scaled(factor);
    let device = renderer.device();
    let layout = renderer.figure_layout(
        "view3d",
        &[
            texture_entry(2, wgpu::TextureViewDimension::D3, true),
            wgpu::BindGroupLayoutEntry {
                binding: 3,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                count: None,
            },
            uint_texture_entry(4, wgpu::TextureViewDimension::D3),
            uint_texture_entry(5, wgpu::TextureViewDimension::D3),
            uint_texture_entry(6, wgpu::TextureViewDimension::D2),
        ],
    );
    let pipeline = renderer
        .triangles_pipeline("render_view3d.wgsl", &view3d_source(), &layout)
        .map_err(gpu_error)?;
    // A 1-texel placeholder keeps the bind group valid when no volume is drawn.
    let empty = Field {
        dims: [1, 1, 1],
        texels: vec![[0; 4]],
        categories: vec![0],
        origin: DVec3::ZERO,
        spacing: 1.0,
        occupied: (DVec3::ONE, DVec3::ZERO),
        bricks: Bricks {
            dims: [1, 1, 1],
            marks: vec![0],
        },
    };
    let volume = field.unwrap_or(&empty);
    let draws_volume = field.is_some_and(|f| f.occupied.0.cmple(f.occupied.1).all());
    // The volume's two 3-D textures, its filtered texels and their categories.
    let volume_texture = |label: &str, format: wgpu::TextureFormat, bytes: &[u8]| {
        renderer.data_texture(
            label,
            wgpu::TextureDimension::D3,
            volume.dims,
            format,
            bytes,
        )
    };
    let texel_bytes = bytemuck::cast_slice(&volume.texels);
    let texture = volume_texture("volume", wgpu::TextureFormat::Rgba16Float, texel_bytes);
    let categories = volume_texture(
        "categories",
        wgpu::TextureFormat::R8Uint,
        &volume.categories,
    );
    // One marked brick covers the whole volume: nothing is skipped.
    let every_brick = Bricks {
        dims: [1, 1, 1],
        marks: vec![1],
    };
    let (bricks, tiles) = match skipping {
        Skipping::Safe => (
            &volume.bricks,
            tile_masks(shapes, draws_volume.then_some(volume.occupied), &fine),
        ),
        Skipping::Nothing => (&every_brick, TileMasks::everything(shapes.len(), &fine)),
    };
    let bricks = renderer.data_texture(
        "bricks",
        wgpu::TextureDimension::D3,
        bricks.dims,
        wgpu::TextureFormat::R8Uint,
        &bricks.marks,
    );
    let tiles_texture = renderer.data_texture(
        "tile masks",
        wgpu::TextureDimension::D2,
        [tiles.columns, tiles.rows, 1],
        wgpu::TextureFormat::Rg32Uint,
        bytemuck::cast_slice(&tiles.masks),
    );
    let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("volume"),
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    });
    let mut primitives = [Primitive::zeroed(); MAX_PRIMITIVES];
    primitives[..shapes.len()].copy_from_slice(shapes);
    let light = (-fine.forward * 0.55 + fine.up * 0.65 - fine.right * 0.5).normalize();
    let params = ViewParams {
        size_px: [fine.width as f32, fine.height as f32],
        px_per_mm: fine.px_per_mm as f32,
        flags: draws_volume as u32 | ((categorical as u32) << 1),
        look_at: v4(fine.look_at, fine.depth_mm),
        right: v4(fine.right, 0.0),
        up: v4(fine.up, 0.0),
        forward: v4(fine.forward, 0.0),
        light: v4(light, 0.0),
        volume_min: v4(volume.origin, volume.spacing),
        volume_dims: [
            volume.dims[0] as f32,
            volume.dims[1] as f32,
            volume.dims[2] as f32,
            volume.spacing as f32,
        ],
        march_min: v4(volume.occupied.0, 0.0),
        march_max: v4(volume.occupied.1, 0.0),
        background: [
            CLEAR_COLOUR.r as f32,
            CLEAR_COLOUR.g as f32,
            CLEAR_COLOUR.b as f32,
            CLEAR_COLOUR.a as f32,
        ],
        ghost: 0.4,
        primitive_count: shapes.len() as u32,
        tile_px: TILE_PX,
        brick_texels: BRICK_TEXELS,
        primitives,
    };
    let params = renderer.uniform_buffer("view params", bytemuck::bytes_of(&params));
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    let categories_view = categories.create_view(&wgpu::TextureViewDescriptor::default());
    let bricks_view = bricks.create_view(&wgpu::TextureViewDescriptor::default());
    let tiles_view = tiles_texture.create_view(&wgpu::TextureViewDescriptor::default());
    let bind_group = renderer.figure_bind_group(
        "view3d",
        &layout,
        &params,
        &[
            wgpu::BindingResource::TextureView(&view),
            wgpu::BindingResource::Sampler(&sampler),
            wgpu::BindingResource::TextureView(&categories_view),
            wgpu::BindingResource::TextureView(&bricks_view),
            wgpu::BindingResource::TextureView(&tiles_view),
        ],
    );
    // The tiles not drawn keep the clear colour: the background must be it.
    let pixels = renderer
        .draw_triangles(
            &pipeline,
            &bind_group,
            fine.width,
            fine.height,
            &tiles.triangles(fine.width, fine.height),
        )
        .map_err(gpu_error)?;
    Ok(downsample(&pixels, fine.width, fine.height, factor))
}

/// Averages `factor`×`factor` blocks of RGBA8 pixels (rounding half up: deterministic).
pub fn downsample(pixels: &[u8], width: u32, height: u32, factor: u32) -> Vec<u8> {
    if factor == 1 {
        return pixels.to_vec();
    }
    let (out_w, out_h) = ((width / factor) as usize, (height / factor) as usize);
    let f = factor as usize;
    let count = (f * f) as u32;
    let mut out = vec![0u8; out_w * out_h * 4];
    for y in 0..out_h {
        for x in 0..out_w {
            for channel in 0..4 {
                let mut sum = 0u32;
                for dy in 0..f {
                    for dx in 0..f {
                        let at = ((y * f + dy) * width as usize + x * f + dx) * 4 + channel;
                        sum += pixels[at] as u32;
                    }
                }
                out[(y * out_w + x) * 4 + channel] = ((sum + count / 2) / count) as u8;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downsampling_averages_blocks() {
        let pixels: Vec<u8> = [0u8, 10, 20, 30].iter().flat_map(|&v| [v; 4]).collect();
        assert_eq!(downsample(&pixels, 2, 2, 2), vec![15; 4]);
    }
}
