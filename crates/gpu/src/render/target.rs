//! The off-screen target: a figure pipeline drawn into an RGBA8 texture and read back to
//! the host. Texture-to-buffer copies need rows padded to 256 bytes; the draw pads them on
//! the GPU side and strips the padding.

use super::gpu::{Renderer, TARGET_FORMAT};
use crate::map_status::MapStatus;
use deltaspace_map::GpuError;

/// Row pitch of a texture-to-buffer copy (wgpu::COPY_BYTES_PER_ROW_ALIGNMENT).
pub const ROW_ALIGNMENT: u32 = 256;
/// The colour every figure target starts as; what [`Renderer::draw_triangles`] leaves
/// where it draws nothing.
pub const CLEAR_COLOUR: wgpu::Color = wgpu::Color::WHITE;

/// What a draw covers: the whole target (one full-screen triangle) or the given triangles.
enum Cover<'a> {
    FullScreen,
    Triangles(&'a [[f32; 2]]),
}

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

impl Renderer {
    /// Draws `pipeline` over a `width`×`height` target and returns its RGBA8 pixels, rows
    /// top to bottom, tightly packed.
    pub fn draw_fullscreen(
        &self,
        pipeline: &wgpu::RenderPipeline,
        bind_group: &wgpu::BindGroup,
        width: u32,
        height: u32,
    ) -> Result<Vec<u8>, GpuError> {
        self.draw(pipeline, bind_group, width, height, Cover::FullScreen)
    }

    /// Draws a [`Self::triangles_pipeline`] over the triangles of `corners` (clip-space
    /// x, y, three per triangle) of a `width`×`height` target cleared to
    /// [`CLEAR_COLOUR`], and returns its RGBA8 pixels as [`Self::draw_fullscreen`] does.
    pub fn draw_triangles(
        &self,
        pipeline: &wgpu::RenderPipeline,
        bind_group: &wgpu::BindGroup,
        width: u32,
        height: u32,
        corners: &[[f32; 2]],
    ) -> Result<Vec<u8>, GpuError> {
        self.draw(
            pipeline,
            bind_group,
            width,
            height,
            Cover::Triangles(corners),
        )
    }

    fn draw(
        &self,
        pipeline: &wgpu::RenderPipeline,
        bind_group: &wgpu::BindGroup,
        width: u32,
        height: u32,
        cover: Cover,
    ) -> Result<Vec<u8>, GpuError> {
        let device = self.device();
        let triangles = match cover {
            Cover::Triangles(corners) if !corners.is_empty() => {
                let bytes: &[u8] = bytemuck::cast_slice(corners);
                let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("figure triangles"),
                    size: bytes.len() as u64,
                    usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                self.queue().write_buffer(&buffer, 0, bytes);
                Some((buffer, corners.len() as u32))
            }
            Cover::Triangles(_) | Cover::FullScreen => None,
        };
        let draws = matches!(cover, Cover::FullScreen) || triangles.is_some();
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
                        load: wgpu::LoadOp::Clear(CLEAR_COLOUR),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if draws {
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, bind_group, &[]);
            }
            match &triangles {
                Some((buffer, count)) => {
                    pass.set_vertex_buffer(0, buffer.slice(..));
                    pass.draw(0..*count, 0..1);
                }
                None if draws => pass.draw(0..3, 0..1),
                None => {}
            }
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
        let status = MapStatus::request(slice);
        self.ctx.wait()?;
        match status.take_after_poll() {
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
