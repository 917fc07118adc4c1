//! The figure shaders: `shaders/render_common.wgsl` (full-screen triangle, colour tables,
//! colormap) composed in front of each kernel, and the uniform blocks they share.

use bytemuck::{Pod, Zeroable};

use super::colormap::{palette_uniform, viridis_uniform};

/// The slice kernel's full source.
pub fn slice_source() -> String {
    crate::shaders::render_sources()[0].1.clone()
}

/// The 3D view kernel's full source.
pub fn view3d_source() -> String {
    crate::shaders::render_sources()[1].1.clone()
}

/// Binding 1 of every figure shader, WGSL `Colours` in render_common.wgsl (layout-tested).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Colours {
    pub viridis: [[f32; 4]; 16],
    pub palette: [[f32; 4]; 8],
}

impl Colours {
    pub fn new() -> Self {
        Colours {
            viridis: viridis_uniform(),
            palette: palette_uniform(),
        }
    }
}

impl Default for Colours {
    fn default() -> Self {
        Self::new()
    }
}

/// The bind group layout entry of a fragment-stage uniform buffer.
pub fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// The bind group layout entry of a fragment-stage texture.
pub fn texture_entry(
    binding: u32,
    dimension: wgpu::TextureViewDimension,
    filterable: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension: dimension,
            multisampled: false,
        },
        count: None,
    }
}

/// The bind group layout entry of a fragment-stage texture of unsigned integers, read with
/// `textureLoad`.
pub fn uint_texture_entry(
    binding: u32,
    dimension: wgpu::TextureViewDimension,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Uint,
            view_dimension: dimension,
            multisampled: false,
        },
        count: None,
    }
}
