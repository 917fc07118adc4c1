//! The off-screen half of the renderer: full-screen fragment pipelines drawn into an RGBA8
//! texture and read back to the host. Texture-to-buffer copies need rows padded to 256
//! bytes; [`Renderer::draw_fullscreen`] pads them on the GPU side and strips the padding.

use std::sync::{Arc, Mutex};

use super::shaders::{uniform_entry, Colours};
use crate::context::bind_group;
use crate::GpuContext;
use deltaspace_map::{Error, GpuError, MapError};

/// A GPU failure while drawing a figure, as a command error.
pub fn gpu_error(err: GpuError) -> Error {
    Error::Map(MapError::Gpu(err))
}

/// Row pitch of a texture-to-buffer copy (wgpu::COPY_BYTES_PER_ROW_ALIGNMENT).
pub const ROW_ALIGNMENT: u32 = 256;
/// The render target format: plain 8-bit values, written as they are computed (the colours
/// are already sRGB-encoded, like the viridis table).
pub const TARGET_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Bytes per padded row for an RGBA8 image `width` pixels wide.
pub fn padded_bytes_per_row(width: u32) -> u32 {
    (width * 4).div_ceil(ROW_ALIGNMENT) * ROW_ALIGNMENT
}

/// Drops the padding at the end of each row: `padded` bytes per row in, `4·width` out.
pub fn strip_padding(data: &[u8], width: u32, height: u32, padded: u32) -> Vec<u8> {
    let row = (width * 4) as usize;
    let mut pixels = Vec::with_capacity(row * height as usize);
    for y in 0..height as usize {
        let start = y * padded as usize;
        pixels.extend_from_slice(&data[start..start + row]);
    }
    pixels
}

/// A GPU device for drawing figures.
pub struct Renderer {
    pub ctx: GpuContext,
}

impl Renderer {
    /// Opens the adapter as [`GpuContext::new`] does (name, else the environment).
    pub fn new(adapter: Option<&str>) -> Result<Self, GpuError> {
        Ok(Renderer {
            ctx: GpuContext::new(adapter)?,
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
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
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

    /// Draws `pipeline` over a `width`×`height` target and returns its RGBA8 pixels, rows
    /// top to bottom, tightly packed.
    pub fn draw_fullscreen(
        &self,
        pipeline: &wgpu::RenderPipeline,
        bind_group: &wgpu::BindGroup,
        width: u32,
        height: u32,
    ) -> Result<Vec<u8>, GpuError> {
        let device = self.device();
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let target = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("figure target"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: TARGET_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = target.create_view(&wgpu::TextureViewDescriptor::default());
        let padded = padded_bytes_per_row(width);
        let readback_size = padded as u64 * height as u64;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("figure readback"),
            size: readback_size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("figure"),
        });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("figure"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &target,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(height),
                },
            },
            size,
        );
        self.queue().submit([encoder.finish()]);
        let slice = readback.slice(..);
        let status = Arc::new(Mutex::new(None));
        let status_slot = Arc::clone(&status);
        slice.map_async(wgpu::MapMode::Read, move |result| {
            if let Ok(mut slot) = status_slot.lock() {
                *slot = Some(result);
            }
        });
        self.ctx.wait()?;
        match status.lock().ok().and_then(|mut slot| slot.take()) {
            Some(Ok(())) => {}
            Some(Err(err)) => {
                return Err(GpuError::Readback {
                    message: err.to_string(),
                })
            }
            None => {
                return Err(GpuError::Readback {
                    message: "the map callback never ran".into(),
                })
            }
        }
        let pixels = {
            let mapped = slice.get_mapped_range().map_err(|err| GpuError::Readback {
                message: err.to_string(),
            })?;
            strip_padding(&mapped, width, height, padded)
        };
        readback.unmap();
        Ok(pixels)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_pad_to_256_bytes() {
        assert_eq!(padded_bytes_per_row(64), 256);
        assert_eq!(padded_bytes_per_row(65), 512);
        assert_eq!(padded_bytes_per_row(1200), 4864);
    }

    #[test]
    fn padding_is_stripped_row_by_row() {
        // 3 pixels wide (12 bytes) in 16-byte rows.
        let mut data = vec![0u8; 32];
        data[..12].copy_from_slice(&[1; 12]);
        data[16..28].copy_from_slice(&[2; 12]);
        let pixels = strip_padding(&data, 3, 2, 16);
        assert_eq!(pixels.len(), 24);
        assert!(pixels[..12].iter().all(|&b| b == 1));
        assert!(pixels[12..].iter().all(|&b| b == 2));
    }
}
