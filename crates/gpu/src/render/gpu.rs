//! The renderer: a GPU device for the figures, the fragment pipelines that draw them into
//! an RGBA8 target ([`super::target`] draws and reads it back), and their buffers, textures
//! and bind groups.

use super::labels::LabelCache;
use super::shaders::{uniform_entry, Colours};
use crate::context::bind_group;
use crate::{AdapterSummary, GpuContext};
use deltaspace_map::{Error, GpuError, MapError};

/// The render target format: plain 8-bit values, written as they are computed (the colours
/// are already sRGB-encoded, like the viridis table).
pub const TARGET_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Bytes of one clip-space corner of [`Renderer::draw_triangles`]: two f32.
pub const CORNER_BYTES: u64 = 8;

/// A GPU failure while drawing a figure, as a command error.
pub fn gpu_error(err: GpuError) -> Error {
    Error::Map(MapError::Gpu(err))
}

/// Whether `adapter` can draw the figures: not llvmpipe with 512-bit vectors
/// (`LP_NATIVE_VECTOR_WIDTH=512`), which crashes inside LLVM compiling the figures' graphics
/// pipelines (Mesa 22.3.6, LLVM 15.0.6: a SIGSEGV in EarlyCSE at the first draw; Mesa keeps
/// 256 bits as its default for that reason), while its compute pipelines, the maps', run
/// (PERFORMANCE.md, "512-bit vectors").
pub fn can_draw(adapter: &AdapterSummary) -> Result<(), GpuError> {
    if adapter.simd_lanes() == Some(16) {
        return Err(GpuError::CannotDraw {
            adapter: adapter.label(),
            reason: "llvmpipe's 512-bit graphics pipelines crash in LLVM \
                     (LP_NATIVE_VECTOR_WIDTH=512); unset it (256 bits) to draw",
        });
    }
    Ok(())
}

/// A GPU device for drawing figures.
pub struct Renderer {
    pub ctx: GpuContext,
    /// The labels its figures have drawn ([`super::labels`]).
    pub labels: LabelCache,
}

impl Renderer {
    /// Opens the adapter as [`GpuContext::new`] does (name, else the environment).
    pub fn new(adapter: Option<&str>) -> Result<Self, GpuError> {
        Renderer::on(GpuContext::new(adapter)?)
    }

    /// A renderer on an open context, unless the adapter cannot draw ([`can_draw`]).
    pub fn on(ctx: GpuContext) -> Result<Self, GpuError> {
        can_draw(&ctx.adapter)?;
        Ok(Renderer {
            ctx,
            labels: LabelCache::default(),
        })
    }

    pub fn device(&self) -> &wgpu::Device {
        &self.ctx.device
    }

    pub fn queue(&self) -> &wgpu::Queue {
        &self.ctx.queue
    }

    /// The largest 2-D render target side this adapter allows, px.
    pub fn max_texture_2d(&self) -> u32 {
        self.ctx.limits.max_texture_dimension_2d
    }

    /// The largest 3-D texture side this adapter allows, texels.
    pub fn max_texture_3d(&self) -> u32 {
        self.ctx.limits.max_texture_dimension_3d
    }

    /// A pipeline that draws one full-screen triangle (`vs_main`, `fs_main`) into an RGBA8
    /// target, with one bind group of `layout`.
    pub fn fullscreen_pipeline(
        &self,
        label: &str,
        source: &str,
        layout: &wgpu::BindGroupLayout,
    ) -> Result<wgpu::RenderPipeline, GpuError> {
        self.pipeline(label, source, layout, "vs_main", &[])
    }

    /// A pipeline that draws the triangles of [`Self::draw_triangles`] (`vs_tiles`, its
    /// clip-space corners at location 0, and `fs_main`) into an RGBA8 target.
    pub fn triangles_pipeline(
        &self,
        label: &str,
        source: &str,
        layout: &wgpu::BindGroupLayout,
    ) -> Result<wgpu::RenderPipeline, GpuError> {
        let corners = wgpu::VertexBufferLayout {
            array_stride: CORNER_BYTES,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &[wgpu::VertexAttribute {
                format: wgpu::VertexFormat::Float32x2,
                offset: 0,
                shader_location: 0,
            }],
        };
        self.pipeline(label, source, layout, "vs_tiles", &[Some(corners)])
    }

    fn pipeline(
        &self,
        label: &str,
        source: &str,
        layout: &wgpu::BindGroupLayout,
        vertex_entry: &str,
        buffers: &[Option<wgpu::VertexBufferLayout>],
    ) -> Result<wgpu::RenderPipeline, GpuError> {
        let device = self.device();
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &[Some(layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some(vertex_entry),
                compilation_options: Default::default(),
                buffers,
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: TARGET_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        self.ctx.check()?;
        Ok(pipeline)
    }

    /// A uniform buffer holding `bytes`.
    pub fn uniform_buffer(&self, label: &str, bytes: &[u8]) -> wgpu::Buffer {
        let buffer = self.device().create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.len() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        self.queue().write_buffer(&buffer, 0, bytes);
        buffer
    }

    /// A texture the figure shaders read, `dims` texels (width, height, depth: 1 for 2-D)
    /// holding `bytes` in `format`, rows tightly packed.
    pub fn data_texture(
        &self,
        label: &str,
        dimension: wgpu::TextureDimension,
        dims: [u32; 3],
        format: wgpu::TextureFormat,
        bytes: &[u8],
    ) -> wgpu::Texture {
        let size = wgpu::Extent3d {
            width: dims[0],
            height: dims[1],
            depth_or_array_layers: dims[2],
        };
        let texture = self.device().create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let texel_bytes = (bytes.len() / (dims[0] * dims[1] * dims[2]) as usize) as u32;
        self.queue().write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            bytes,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(dims[0] * texel_bytes),
                rows_per_image: Some(dims[1]),
            },
            size,
        );
        texture
    }

    /// The bind group layout of a figure shader: the uniform blocks every one reads, its own
    /// parameters (binding 0) and the colour tables (binding 1), then `entries`.
    pub fn figure_layout(
        &self,
        label: &str,
        entries: &[wgpu::BindGroupLayoutEntry],
    ) -> wgpu::BindGroupLayout {
        let mut all = vec![uniform_entry(0), uniform_entry(1)];
        all.extend_from_slice(entries);
        self.device()
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries: &all,
            })
    }

    /// A bind group of a [`Self::figure_layout`]: `params` at binding 0, the colour tables at
    /// 1, then `resources`.
    pub fn figure_bind_group(
        &self,
        label: &str,
        layout: &wgpu::BindGroupLayout,
        params: &wgpu::Buffer,
        resources: &[wgpu::BindingResource],
    ) -> wgpu::BindGroup {
        let colours = self.uniform_buffer("colours", bytemuck::bytes_of(&Colours::new()));
        let mut all = vec![params.as_entire_binding(), colours.as_entire_binding()];
        all.extend_from_slice(resources);
        bind_group(self.device(), label, layout, &all)
    }
}
