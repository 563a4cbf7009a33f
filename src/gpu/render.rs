//! Rut maps on the device: `pool` then `render` (shaders/render.wgsl), only the image and
//! the field's maximum read back. The buffers are kept and reused from frame to frame;
//! they are only reallocated when a frame needs more room than the last.

use super::{bind, map_read, storage, GpuKernels};
use crate::error::Error;
use crate::render::{RenderParams, RenderedMap};
use crate::soil::SoilGpu;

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
                    std::mem::size_of::<SoilGpu>() as u64,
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

    /// Render a map of the stored tiles (`table`: tile id → slot) with colormap `lut`.
    pub(super) fn render_map(
        &mut self,
        p: &RenderParams,
        table: &[u32],
        lut: &[u32],
        soil: &SoilGpu,
    ) -> Result<RenderedMap, Error> {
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
                    ("S", &b.soil),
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
        let (_, g_pool, g_render) = b.groups.as_ref().expect("built above");
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("render"),
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("rut map"),
                timestamp_writes: None,
            });
            let (gx, gy) = (p.out_w.div_ceil(8), p.out_h.div_ceil(8));
            pass.set_pipeline(&pool_pipe.pipeline);
            pass.set_bind_group(0, g_pool, &[]);
            pass.dispatch_workgroups(gx, gy, 1);
            pass.set_pipeline(&render_pipe.pipeline);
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
        })
    }
}
