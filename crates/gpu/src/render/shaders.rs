//! The figure shaders: `shaders/render_common.wgsl` (full-screen triangle, colour tables,
//! colormap) composed in front of each kernel, and the uniform blocks they share.

use bytemuck::{Pod, Zeroable};

use super::colormap::{palette_uniform, viridis_uniform};

pub const COMMON: &str = include_str!("../../../../shaders/render_common.wgsl");
pub const SLICE: &str = include_str!("../../../../shaders/render_slice.wgsl");
pub const VIEW3D: &str = include_str!("../../../../shaders/render_view3d.wgsl");

/// The slice kernel's full source.
pub fn slice_source() -> String {
    format!("{COMMON}\n{SLICE}")
}

/// The 3D view kernel's full source.
pub fn view3d_source() -> String {
    format!("{COMMON}\n{VIEW3D}")
}

/// Binding 1 of every figure shader. Keep in sync with `Colours` in render_common.wgsl.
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

#[cfg(test)]
mod tests {
    use std::mem::{offset_of, size_of};

    use super::super::robot::Primitive;
    use super::super::slice::SliceParams;
    use super::super::view3d::ViewParams;
    use super::*;

    fn module(source: &str) -> naga::Module {
        let module = naga::front::wgsl::parse_str(source).expect("parses");
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .expect("validates");
        module
    }

    /// (size, [(member, offset)]) of WGSL struct `name`, from naga's own layout.
    fn layout(module: &naga::Module, name: &str) -> (usize, Vec<(String, usize)>) {
        module
            .types
            .iter()
            .find_map(|(_, ty)| match (&ty.name, &ty.inner) {
                (Some(found), naga::TypeInner::Struct { members, span }) if found == name => {
                    Some((
                        *span as usize,
                        members
                            .iter()
                            .map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize))
                            .collect(),
                    ))
                }
                _ => None,
            })
            .unwrap_or_else(|| panic!("no struct {name}"))
    }

    fn check(module: &naga::Module, name: &str, size: usize, rust: &[(&str, usize)]) {
        let (span, members) = layout(module, name);
        assert_eq!(span, size, "{name}: WGSL size {span}, Rust {size}");
        for (member, offset) in rust {
            let found = members.iter().find(|(m, _)| m == member).map(|(_, o)| *o);
            assert_eq!(found, Some(*offset), "{name}.{member}");
        }
    }

    #[test]
    fn slice_params_match_wgsl() {
        let module = module(&slice_source());
        check(
            &module,
            "SliceParams",
            size_of::<SliceParams>(),
            &[
                ("texels", offset_of!(SliceParams, texels)),
                ("value_min", offset_of!(SliceParams, value_min)),
                ("categorical", offset_of!(SliceParams, categorical)),
                ("line_px", offset_of!(SliceParams, line_px)),
                ("unreachable", offset_of!(SliceParams, unreachable)),
                ("boundary", offset_of!(SliceParams, boundary)),
                ("near_outline", offset_of!(SliceParams, near_outline)),
            ],
        );
        check(
            &module,
            "Colours",
            size_of::<Colours>(),
            &[("palette", offset_of!(Colours, palette))],
        );
    }

    #[test]
    fn view_params_and_primitives_match_wgsl() {
        let module = module(&view3d_source());
        check(
            &module,
            "ViewParams",
            size_of::<ViewParams>(),
            &[
                ("flags", offset_of!(ViewParams, flags)),
                ("look_at", offset_of!(ViewParams, look_at)),
                ("light", offset_of!(ViewParams, light)),
                ("volume_dims", offset_of!(ViewParams, volume_dims)),
                ("march_max", offset_of!(ViewParams, march_max)),
                ("background", offset_of!(ViewParams, background)),
                ("ghost", offset_of!(ViewParams, ghost)),
                ("primitive_count", offset_of!(ViewParams, primitive_count)),
                ("primitives", offset_of!(ViewParams, primitives)),
            ],
        );
        check(
            &module,
            "Primitive",
            size_of::<Primitive>(),
            &[
                ("p2", offset_of!(Primitive, p2)),
                ("colour", offset_of!(Primitive, colour)),
            ],
        );
        // A layout test that cannot fail proves nothing: a shifted member is caught.
        let (_, members) = layout(&module, "ViewParams");
        let ghost = members.iter().find(|(m, _)| m == "ghost").map(|(_, o)| *o);
        assert_ne!(ghost, Some(offset_of!(ViewParams, ghost) + 4));
    }
}
