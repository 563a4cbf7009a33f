//! Explicit bind-group layouts, one list per entry point, and bind groups built by binding
//! *name*, so a buffer can only land at the binding its shader declares. Kept in sync with
//! the `@binding` declarations of `shaders/*.wgsl`; tests/layout.rs checks every entry
//! point's used bindings, address spaces and access modes against these lists with naga.

/// How a binding is declared in WGSL.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Slot {
    /// `var<uniform>`.
    Uniform,
    /// `var<storage, read>`.
    StorageRead,
    /// `var<storage, read_write>`.
    StorageReadWrite,
    /// `texture_2d<f32>` of unfilterable floats, read with `textureLoad`.
    Texture,
}

/// One binding of group 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Binding {
    /// `@binding(n)`.
    pub binding: u32,
    /// The WGSL variable's name.
    pub name: &'static str,
    /// Its declaration.
    pub slot: Slot,
}

const fn b(binding: u32, name: &'static str, slot: Slot) -> Binding {
    Binding {
        binding,
        name,
        slot,
    }
}

use Slot::{StorageRead as RO, StorageReadWrite as RW, Texture as T, Uniform as U};

/// `contact` (footprints.wgsl's bindings 0–4, the row partials, and the belt rows and
/// profiles).
pub const CONTACT: &[Binding] = &[
    b(0, "P", U),
    b(1, "SOILS", U),
    b(2, "fps", U),
    b(3, "tiles", RO),
    b(4, "cells", RW),
    b(5, "partials", RW),
    b(6, "cell_tex", T),
    b(7, "G", U),
    b(8, "order", RO),
    b(9, "belt_rows", RW),
    b(15, "BELT_H", U),
];
/// `reduce_blocks`.
pub const REDUCE_BLOCKS: &[Binding] = &[
    b(0, "P", U),
    b(1, "partials", RO),
    b(3, "blocks", RW),
    b(4, "tiles", RO),
];
/// `reduce`.
pub const REDUCE: &[Binding] = &[b(0, "P", U), b(2, "wrenches", RW), b(3, "blocks", RW)];
/// `commit` (footprints.wgsl's bindings 0–4, and soil.wgsl's belt profiles).
pub const COMMIT: &[Binding] = &[
    b(0, "P", U),
    b(1, "SOILS", U),
    b(2, "fps", U),
    b(3, "tiles", RO),
    b(4, "cells", RW),
    b(15, "BELT_H", U),
];
/// `deposit` in flow.wgsl.
pub const DEPOSIT: &[Binding] = &[
    b(0, "P", U),
    b(1, "SOILS", U),
    b(2, "fps", U),
    b(3, "tiles", RO),
    b(4, "cells", RW),
];
/// `relax` in flow.wgsl.
pub const RELAX: &[Binding] = &[
    b(0, "P", U),
    b(1, "SOILS", U),
    b(2, "fps", U),
    b(3, "tiles", RO),
    b(4, "cells", RW),
    b(6, "nbr", RO),
    b(7, "cell_tex", T),
];
/// `pool` in render.wgsl.
pub const POOL: &[Binding] = &[
    b(0, "R", U),
    b(1, "table", RO),
    b(2, "cells", RO),
    b(3, "pooled", RW),
    b(4, "range", RW),
    b(7, "SOILS", U),
];
/// `render` in render.wgsl.
pub const RENDER: &[Binding] = &[
    b(0, "R", U),
    b(3, "pooled", RW),
    b(4, "range", RW),
    b(5, "lut", RO),
    b(6, "image", RW),
];

/// `view.wgsl` (every entry point; vertex and fragment stages).
pub const VIEW: &[Binding] = &[
    b(0, "V", U),
    b(1, "pooled", RO),
    b(2, "lut", RO),
    b(3, "range", RO),
    b(4, "base", RO),
];

/// The wgpu layout for `bindings` visible to `stages`.
pub fn layout_for(
    device: &wgpu::Device,
    label: &str,
    bindings: &[Binding],
    stages: wgpu::ShaderStages,
) -> wgpu::BindGroupLayout {
    let entries: Vec<wgpu::BindGroupLayoutEntry> = bindings
        .iter()
        .map(|x| wgpu::BindGroupLayoutEntry {
            binding: x.binding,
            visibility: stages,
            ty: match x.slot {
                Slot::Texture => wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                buffer => wgpu::BindingType::Buffer {
                    ty: match buffer {
                        Slot::StorageRead => wgpu::BufferBindingType::Storage { read_only: true },
                        Slot::StorageReadWrite => {
                            wgpu::BufferBindingType::Storage { read_only: false }
                        }
                        _ => wgpu::BufferBindingType::Uniform,
                    },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
            },
            count: None,
        })
        .collect();
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &entries,
    })
}

/// The wgpu layout for `bindings` (compute stage only).
pub fn layout(device: &wgpu::Device, label: &str, bindings: &[Binding]) -> wgpu::BindGroupLayout {
    layout_for(device, label, bindings, wgpu::ShaderStages::COMPUTE)
}

/// A bind group for `bindings` from buffers given by WGSL variable name. A name the
/// layout needs but `buffers` lacks is a programming error caught on first use by every
/// GPU test, so it panics with the names.
pub fn group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    bindings: &[Binding],
    buffers: &[(&str, &wgpu::Buffer)],
) -> wgpu::BindGroup {
    group_with(device, layout, bindings, buffers, &[])
}

/// [`group`] with texture views too (for the [`Slot::Texture`] bindings), also by name.
pub fn group_with(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    bindings: &[Binding],
    buffers: &[(&str, &wgpu::Buffer)],
    views: &[(&str, &wgpu::TextureView)],
) -> wgpu::BindGroup {
    let mut parts: Vec<(&str, wgpu::BindingResource<'_>)> = buffers
        .iter()
        .map(|&(n, b)| (n, b.as_entire_binding()))
        .collect();
    parts.extend(
        views
            .iter()
            .map(|&(n, v)| (n, wgpu::BindingResource::TextureView(v))),
    );
    group_of(device, layout, bindings, &parts)
}

/// A bind group for `bindings` from resources given by WGSL variable name: whole buffers,
/// ranges of one (several small uniforms packed in one buffer) or texture views.
pub fn group_of(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    bindings: &[Binding],
    parts: &[(&str, wgpu::BindingResource<'_>)],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry<'_>> = bindings
        .iter()
        .map(|x| {
            let part = parts.iter().find(|(n, _)| *n == x.name);
            let part = part
                .unwrap_or_else(|| panic!("no resource for binding {} `{}`", x.binding, x.name));
            wgpu::BindGroupEntry {
                binding: x.binding,
                resource: part.1.clone(),
            }
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout,
        entries: &entries,
    })
}
