//! Rut maps on the device: `pool` then `render` (shaders/render.wgsl), only the image and
//! the field's maximum read back. The buffers are kept and reused from frame to frame;
//! they are only reallocated when a frame needs more room than the last.

use super::{bind, map_read, storage, GpuKernels};
use crate::error::Error;
use crate::render::{RenderParams, RenderedMap};
use crate::soil::SoilTable;

/// Buffers of the last map, reused while they are large enough.
pub(super) struct RenderBuffers {
    params: wgpu::Buffer,
    soil: wgpu::Buffer,
    table: wgpu::Buffer,
    lut: wgpu::Buffer,
    range: wgpu::Buffer,
    pooled: wgpu::Buffer,
    image: wgpu::Buffer,
    staging: wgpu::Buffer,
    /// Slot-table entries the `table` buffer holds.
    table_cap: usize,
    /// Pixels `pooled`, `image` and `staging` hold.
    px_cap: u64,
    /// Cell buffer the bind groups were made with (they are rebuilt when it grows).
    groups: Option<(wgpu::Buffer, wgpu::BindGroup, wgpu::BindGroup)>,
}

impl GpuKernels {
    fn render_buffers(&mut self, table_len: usize, px: u64) -> &mut RenderBuffers {
        let fits = self
            .render_bufs
            .as_ref()
            .is_some_and(|b| b.table_cap >= table_len && b.px_cap >= px);
        if !fits {
            let d = &self.device;
            let table_cap = table_len.max(1).next_power_of_two();
            let px_cap = px.max(1).next_power_of_two();
            let sized = |label: &str, bytes: u64, usage: wgpu::BufferUsages| {
                d.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: bytes.max(16),
                    usage: usage | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            };
            self.render_bufs = Some(RenderBuffers {
                params: sized(
                    "render params",
                    std::mem::size_of::<RenderParams>() as u64,
                    wgpu::BufferUsages::UNIFORM,
                ),
                soil: sized(
                    "render soil",
                    std::mem::size_of::<SoilTable>() as u64,
                    wgpu::BufferUsages::UNIFORM,
                ),
                table: sized(
                    "slot table",
                    table_cap as u64 * 4,
                    wgpu::BufferUsages::STORAGE,
                ),
                lut: sized("lut", 256 * 4, wgpu::BufferUsages::STORAGE),
                range: sized(
                    "range",
                    16,
                    wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                ),
                pooled: storage(d, "pooled", px_cap * 8, wgpu::BufferUsages::empty()),
                image: storage(d, "image", px_cap * 4, wgpu::BufferUsages::COPY_SRC),
                staging: d.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("image readback"),
                    size: px_cap * 4 + 16,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
                table_cap,
                px_cap,
                groups: None,
            });
        }
        self.render_bufs.as_mut().expect("set above")
    }

    /// Upload `pool`'s inputs (params, soil, slot table, colormap, a cleared range) and
    /// make sure the cached bind groups see the current cell buffer: what the map and the
    /// oblique view both start from.
    fn prepare_pool(&mut self, p: &RenderParams, table: &[u32], lut: &[u32], soil: &SoilTable) {
        let px = (p.out_w * p.out_h) as u64;
        self.render_buffers(table.len(), px);
        let cells = self.cells.clone();
        let (device, queue) = (self.device.clone(), self.queue.clone());
        let (pool_pipe, render_pipe) = (&self.pipes.pool, &self.pipes.render);
        let b = self.render_bufs.as_mut().expect("allocated above");
        queue.write_buffer(&b.params, 0, bytemuck::bytes_of(p));
        queue.write_buffer(&b.soil, 0, bytemuck::bytes_of(soil));
        queue.write_buffer(&b.table, 0, bytemuck::cast_slice(table));
        queue.write_buffer(&b.lut, 0, bytemuck::cast_slice(lut));
        queue.write_buffer(&b.range, 0, &[0u8; 16]);
        let stale = !matches!(&b.groups, Some((c, _, _)) if *c == cells);
        if stale {
            let g_pool = bind::group(
                &device,
                &pool_pipe.layout,
                pool_pipe.bindings,
                &[
                    ("R", &b.params),
                    ("table", &b.table),
                    ("cells", &cells),
                    ("pooled", &b.pooled),
                    ("range", &b.range),
                    ("SOILS", &b.soil),
                ],
            );
            let g_render = bind::group(
                &device,
                &render_pipe.layout,
                render_pipe.bindings,
                &[
                    ("R", &b.params),
                    ("pooled", &b.pooled),
                    ("range", &b.range),
                    ("lut", &b.lut),
                    ("image", &b.image),
                ],
            );
            b.groups = Some((cells.clone(), g_pool, g_render));
        }
    }

    /// Render a map of the stored tiles (`table`: tile id → slot) with colormap `lut`.
    pub(super) fn render_map(
        &mut self,
        p: &RenderParams,
        table: &[u32],
        lut: &[u32],
        soil: &SoilTable,
    ) -> Result<RenderedMap, Error> {
        let px = (p.out_w * p.out_h) as u64;
        self.prepare_pool(p, table, lut, soil);
        let (device, queue) = (self.device.clone(), self.queue.clone());
        let (pool_pipe, render_pipe) = (&self.pipes.pool, &self.pipes.render);
        let b = self
            .render_bufs
            .as_ref()
            .expect("allocated by prepare_pool");
        let (_, g_pool, g_render) = b.groups.as_ref().expect("built by prepare_pool");
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("render"),
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("rut map"),
                timestamp_writes: None,
            });
            let (gx, gy) = (p.out_w.div_ceil(8), p.out_h.div_ceil(8));
            pass.set_pipeline(pool_pipe.pipeline());
            pass.set_bind_group(0, g_pool, &[]);
            pass.dispatch_workgroups(gx, gy, 1);
            pass.set_pipeline(render_pipe.pipeline());
            pass.set_bind_group(0, g_render, &[]);
            pass.dispatch_workgroups(gx, gy, 1);
        }
        enc.copy_buffer_to_buffer(&b.image, 0, &b.staging, 0, px * 4);
        enc.copy_buffer_to_buffer(&b.range, 0, &b.staging, px * 4, 16);
        queue.submit([enc.finish()]);
        let slice = b.staging.slice(..px * 4 + 16);
        map_read(&device, slice)?;
        let (pixels, top, berm) = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| Error::Gpu(e.to_string()))?;
            let words: &[u32] = bytemuck::cast_slice(&view);
            (
                words[..px as usize].to_vec(),
                f32::from_bits(words[px as usize]),
                f32::from_bits(words[px as usize + 1]),
            )
        };
        b.staging.unmap();
        self.read_back += px * 4 + 16;
        self.check("rendering the map")?;
        let vmax = if p.vmax <= p.vmin { top } else { p.vmax };
        Ok(RenderedMap {
            width: p.out_w,
            height: p.out_h,
            pixels,
            vmin: p.vmin,
            vmax,
            berm_max: berm,
            field_max: top,
        })
    }
}

/// The oblique view's pipelines (built on first use) and its render targets.
pub(super) struct ViewState {
    layout: wgpu::BindGroupLayout,
    mesh: wgpu::RenderPipeline,
    lines: wgpu::RenderPipeline,
    params: wgpu::Buffer,
}

const VIEW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

fn view_state(device: &wgpu::Device) -> ViewState {
    let bindings = super::shaders::raster("view").bindings;
    let layout = super::bind::layout_for(
        device,
        "view",
        bindings,
        wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
    );
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("view"),
        source: wgpu::ShaderSource::Wgsl(super::shaders::compose_raster("view").into()),
    });
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("view"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let depth = Some(wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(true),
        depth_compare: Some(wgpu::CompareFunction::Less),
        stencil: Default::default(),
        bias: Default::default(),
    });
    let pipe = |vs: &str,
                fs: &str,
                topo: wgpu::PrimitiveTopology,
                buffers: &[Option<wgpu::VertexBufferLayout<'_>>]| {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(vs),
            layout: Some(&pl),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some(vs),
                compilation_options: Default::default(),
                buffers,
            },
            primitive: wgpu::PrimitiveState {
                topology: topo,
                ..Default::default()
            },
            depth_stencil: depth.clone(),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some(fs),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: VIEW_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    let mesh = pipe(
        "vs_mesh",
        "fs_mesh",
        wgpu::PrimitiveTopology::TriangleList,
        &[],
    );
    let attrs = [wgpu::VertexAttribute {
        format: wgpu::VertexFormat::Float32x3,
        offset: 0,
        shader_location: 0,
    }];
    let lines = pipe(
        "vs_lines",
        "fs_lines",
        wgpu::PrimitiveTopology::LineList,
        &[Some(wgpu::VertexBufferLayout {
            array_stride: 12,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &attrs,
        })],
    );
    let params = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("view params"),
        size: std::mem::size_of::<crate::view::ViewParams>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    ViewState {
        layout,
        mesh,
        lines,
        params,
    }
}

impl GpuKernels {
    /// The oblique view: `pool` the region into the mesh on the device, then draw it (and
    /// the footprint `lines`) into a `size` image with a depth buffer; only the image and
    /// the field's maximum come back.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn render_view(
        &mut self,
        pool: &RenderParams,
        v: &crate::view::ViewParams,
        table: &[u32],
        lut: &[u32],
        soil: &SoilTable,
        lines: &[[f32; 3]],
        base: &[f32],
        size: (u32, u32),
    ) -> Result<crate::view::ViewImage, Error> {
        self.prepare_pool(pool, table, lut, soil);
        if self.view.is_none() {
            self.view = Some(view_state(&self.device));
        }
        let (device, queue) = (self.device.clone(), self.queue.clone());
        let pool_pipe = &self.pipes.pool;
        let vs = self.view.as_ref().expect("built above");
        let b = self
            .render_bufs
            .as_ref()
            .expect("allocated by prepare_pool");
        let (_, g_pool, _) = b.groups.as_ref().expect("built by prepare_pool");
        queue.write_buffer(&vs.params, 0, bytemuck::bytes_of(v));
        // One base height per mesh vertex (a storage buffer may not be empty).
        let base_buf = wgpu::util::DeviceExt::create_buffer_init(
            &device,
            &wgpu::util::BufferInitDescriptor {
                label: Some("view base heights"),
                contents: bytemuck::cast_slice(if base.is_empty() { &[0.0f32][..] } else { base }),
                usage: wgpu::BufferUsages::STORAGE,
            },
        );
        let g_view = bind::group(
            &device,
            &vs.layout,
            super::shaders::raster("view").bindings,
            &[
                ("V", &vs.params),
                ("pooled", &b.pooled),
                ("lut", &b.lut),
                ("range", &b.range),
                ("base", &base_buf),
            ],
        );
        let (w, h) = size;
        let target = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("view"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: VIEW_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let depth = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("view depth"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let line_buf = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("footprint lines"),
            size: (lines.len() as u64 * 12).max(16),
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        if !lines.is_empty() {
            queue.write_buffer(&line_buf, 0, bytemuck::cast_slice(lines));
        }
        let row = (w * 4).div_ceil(256) * 256;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("view readback"),
            size: row as u64 * h as u64 + 16,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("view"),
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("view mesh"),
                timestamp_writes: None,
            });
            pass.set_pipeline(pool_pipe.pipeline());
            pass.set_bind_group(0, g_pool, &[]);
            pass.dispatch_workgroups(pool.out_w.div_ceil(8), pool.out_h.div_ceil(8), 1);
        }
        {
            let tv = target.create_view(&Default::default());
            let dv = depth.create_view(&Default::default());
            let [r, g, bl, a] = crate::view::BACKGROUND;
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("view"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &tv,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b: bl, a }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &dv,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &g_view, &[]);
            pass.set_pipeline(&vs.mesh);
            pass.draw(0..(v.mw - 1) * (v.mh - 1) * 6, 0..1);
            if !lines.is_empty() {
                pass.set_pipeline(&vs.lines);
                pass.set_vertex_buffer(0, line_buf.slice(..));
                pass.draw(0..lines.len() as u32, 0..1);
            }
        }
        enc.copy_texture_to_buffer(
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
                    bytes_per_row: Some(row),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        enc.copy_buffer_to_buffer(&b.range, 0, &readback, row as u64 * h as u64, 16);
        queue.submit([enc.finish()]);
        let slice = readback.slice(..);
        map_read(&device, slice)?;
        let (rgba, top) = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| Error::Gpu(e.to_string()))?;
            let mut rgba = Vec::with_capacity((w * h * 4) as usize);
            for y in 0..h as usize {
                let s = y * row as usize;
                rgba.extend_from_slice(&view[s..s + (w * 4) as usize]);
            }
            let end = row as usize * h as usize;
            let word = |k: usize| {
                f32::from_le_bytes([
                    view[end + k],
                    view[end + k + 1],
                    view[end + k + 2],
                    view[end + k + 3],
                ])
            };
            (rgba, (word(0), word(4)))
        };
        let (top, berm) = top;
        readback.unmap();
        self.read_back += row as u64 * h as u64 + 16;
        self.check("rendering the oblique view")?;
        Ok(crate::view::ViewImage {
            width: w,
            height: h,
            rgba,
            vmin: v.vmin,
            vmax: if v.vmax <= v.vmin { top } else { v.vmax },
            berm_max: berm,
            field_max: top,
        })
    }
}
