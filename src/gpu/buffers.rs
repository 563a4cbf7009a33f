//! The GPU path's buffers: the cell store, a step's uniforms and tile lists in one buffer
//! each, the reduction's partials and blocks, and their growth.

use super::*;

pub(super) fn storage(
    device: &wgpu::Device,
    label: &str,
    size: u64,
    extra: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(16),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | extra,
        mapped_at_creation: false,
    })
}

/// `size` bytes of `buffer` from `offset` on, as a binding.
pub(super) fn part(buffer: &wgpu::Buffer, offset: u64, size: u64) -> wgpu::BindingResource<'_> {
    wgpu::BindingResource::Buffer(wgpu::BufferBinding {
        buffer,
        offset,
        size: std::num::NonZeroU64::new(size),
    })
}

/// The next multiple of 256 bytes: the largest offset alignment of a uniform or storage
/// binding an adapter may ask for, so every offset below suits every adapter.
pub(super) const fn aligned(bytes: usize) -> u64 {
    bytes.next_multiple_of(256) as u64
}

/// Where a step's uniforms lie in the one uniform buffer (byte offsets and sizes).
pub(super) struct Uniforms;

impl Uniforms {
    pub(super) const PARAMS_BYTES: u64 = std::mem::size_of::<DispatchParams>() as u64;
    pub(super) const SOIL_BYTES: u64 = std::mem::size_of::<SoilTable>() as u64;
    pub(super) const FPS_BYTES: u64 = (MAX_FP * std::mem::size_of::<Footprint>()) as u64;
    pub(super) const GROUPS_BYTES: u64 = std::mem::size_of::<ContactGroups>() as u64;
    pub(super) const CONTACT: u64 = 0;
    pub(super) const COMMIT: u64 = aligned(Self::PARAMS_BYTES as usize);
    pub(super) const SOIL: u64 = Self::COMMIT + aligned(Self::PARAMS_BYTES as usize);
    pub(super) const FPS: u64 = Self::SOIL + aligned(Self::SOIL_BYTES as usize);
    pub(super) const GROUPS: u64 = Self::FPS + aligned(Self::FPS_BYTES as usize);
    pub(super) const BELT_BYTES: u64 = (MAX_FP * crate::wrench::MAX_BELT_NODES * 4) as u64;
    pub(super) const BELT: u64 = Self::GROUPS + aligned(Self::GROUPS_BYTES as usize);
    pub(super) const BYTES: usize = (Self::BELT + Self::BELT_BYTES) as usize;
}

/// Where a step's tile lists lie in the one list buffer, for capacities of `tiles` listed
/// and `commit` commit tiles (8 bytes an entry): the tiles from 0, the contact order from
/// `order`, the commit tiles from `commit`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Lists {
    pub(super) tiles_bytes: u64,
    pub(super) order: u64,
    pub(super) commit: u64,
    pub(super) commit_bytes: u64,
}

impl Lists {
    pub(super) fn new(tiles: usize, commit: usize) -> Self {
        let tiles_bytes = (tiles.max(1) * 8) as u64;
        let order = aligned(tiles_bytes as usize);
        Lists {
            tiles_bytes,
            order,
            commit: order + aligned(tiles_bytes as usize),
            commit_bytes: (commit.max(1) * 8) as u64,
        }
    }

    pub(super) fn bytes(&self) -> u64 {
        self.commit + self.commit_bytes
    }
}

pub(super) fn uniform(device: &wgpu::Device, label: &str, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// The partials buffer's usages: read back by a copy, or mapped in place (`mappable`).
pub(super) fn partials_usage(mappable: bool) -> wgpu::BufferUsages {
    if mappable {
        wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::MAP_READ
    } else {
        wgpu::BufferUsages::COPY_SRC
    }
}

pub(super) fn partial_bytes(tiles: usize) -> u64 {
    (tiles * TILE as usize * MAX_FP * NCOMP * 4) as u64
}

pub(super) fn block_bytes(tiles: usize) -> u64 {
    let blocks = (tiles * TILE as usize).div_ceil(crate::grid::REDUCE_BLOCK as usize);
    (blocks * MAX_FP * NCOMP * 4) as u64
}

impl GpuKernels {
    /// Room for lists of `tiles` and `commit_tiles` tiles, and with `reduce` (a contact
    /// step) for the reduction of `tiles`.
    pub(super) fn ensure_capacity(&mut self, tiles: usize, commit_tiles: usize, reduce: bool) {
        let lists_grow = tiles > self.tile_cap || commit_tiles > self.commit_tile_cap;
        if tiles > self.tile_cap {
            self.tile_cap = tiles.next_power_of_two();
            self.bind = None;
        }
        if reduce && tiles > self.partial_cap {
            // Doubled, but never past the storage-binding limit when the tiles fit under it
            // (9 320 tiles rounded up to 16 384 needed 192 MiB of partials, lavapipe binds
            // 128 MiB).
            let fit = self.step_tile_limit().max(tiles);
            self.partial_cap = tiles.next_power_of_two().min(fit);
            self.partials = storage(
                &self.device,
                "partials",
                partial_bytes(self.partial_cap),
                partials_usage(self.partials_mappable),
            );
            self.partials_staging = None;
            self.blocks = storage(
                &self.device,
                "reduction blocks",
                block_bytes(self.partial_cap),
                wgpu::BufferUsages::empty(),
            );
            self.bind = None;
        }
        if tiles > self.tex_tiles {
            self.tex_tiles = tiles + tiles / 4;
            self.cell_tex = cell_texture(&self.device, self.tex_tiles);
            self.bind = None;
            self.flow_bind = None;
        }
        if commit_tiles > self.commit_tile_cap {
            self.commit_tile_cap = commit_tiles.next_power_of_two();
        }
        if lists_grow {
            self.lists = storage(
                &self.device,
                "tile lists",
                self.lists_layout().bytes(),
                wgpu::BufferUsages::empty(),
            );
            self.bind = None;
        }
        if self.bind.is_none() {
            self.flow_bind = None;
            let d = &self.device;
            let l = self.lists_layout();
            let u = |offset, size| part(&self.uniforms, offset, size);
            let list = |offset, size| part(&self.lists, offset, size);
            let [p_contact, soil, fps, tiles] = self.step_parts();
            let group = |p: &Pipe, parts: &[(&str, wgpu::BindingResource<'_>)]| {
                bind::group_of(d, &p.layout, p.bindings, parts)
            };
            self.bind = Some([
                group(
                    &self.pipes.contact.eval,
                    &[
                        p_contact.clone(),
                        soil.clone(),
                        fps.clone(),
                        tiles.clone(),
                        ("cells", self.cells.as_entire_binding()),
                        ("partials", self.partials.as_entire_binding()),
                        ("G", u(Uniforms::GROUPS, Uniforms::GROUPS_BYTES)),
                        ("order", list(l.order, l.tiles_bytes)),
                        ("belt_rows", self.belt_rows.as_entire_binding()),
                        ("BELT_H", u(Uniforms::BELT, Uniforms::BELT_BYTES)),
                        (
                            "cell_tex",
                            wgpu::BindingResource::TextureView(&self.cell_tex.1),
                        ),
                    ],
                ),
                group(
                    &self.pipes.reduce,
                    &[
                        p_contact.clone(),
                        ("blocks", self.blocks.as_entire_binding()),
                        ("wrenches", self.wrenches.as_entire_binding()),
                    ],
                ),
                group(
                    &self.pipes.commit,
                    &[
                        ("P", u(Uniforms::COMMIT, Uniforms::PARAMS_BYTES)),
                        soil,
                        fps,
                        ("tiles", list(l.commit, l.commit_bytes)),
                        ("cells", self.cells.as_entire_binding()),
                        ("BELT_H", u(Uniforms::BELT, Uniforms::BELT_BYTES)),
                    ],
                ),
                group(
                    &self.pipes.reduce_blocks,
                    &[
                        p_contact,
                        ("partials", self.partials.as_entire_binding()),
                        ("blocks", self.blocks.as_entire_binding()),
                        tiles,
                    ],
                ),
            ]);
        }
    }

    /// The bindings the contact and flow kernels share (the reductions take P and the tiles,
    /// the commit the soil and footprints): the contact params, the soil, the footprints (in
    /// `uniforms`) and the listed tiles (in `lists`).
    pub(super) fn step_parts(&self) -> [(&'static str, wgpu::BindingResource<'_>); 4] {
        let u = |offset, size| part(&self.uniforms, offset, size);
        [
            ("P", u(Uniforms::CONTACT, Uniforms::PARAMS_BYTES)),
            ("SOILS", u(Uniforms::SOIL, Uniforms::SOIL_BYTES)),
            ("fps", u(Uniforms::FPS, Uniforms::FPS_BYTES)),
            (
                "tiles",
                part(&self.lists, 0, self.lists_layout().tiles_bytes),
            ),
        ]
    }

    /// Where the tile lists lie in `lists` at the current capacities.
    pub(super) fn lists_layout(&self) -> Lists {
        Lists::new(self.tile_cap, self.commit_tile_cap)
    }

    /// Upload a dispatch's uniforms and lists (`reduce`: a contact step, whose reduction
    /// needs room too).
    pub(super) fn upload(&mut self, i: &StepInputs, reduce: bool) {
        let f = Features::of(i.soils, i.fps, self.features);
        if f != self.features {
            let d = &self.device;
            self.pipes.contact = ContactPipes::new(d, f);
            self.pipes.commit = build_pipe(d, "commit", "commit", f);
            self.features = f;
            self.bind = None;
        }
        self.ensure_capacity(i.tiles.len(), i.commit_tiles.len(), reduce);
        if self.host_reduce && !self.partials_mappable && self.partials_staging.is_none() {
            self.partials_staging = Some(self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("partials readback"),
                size: partial_bytes(self.partial_cap),
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        // One write for the uniforms and one for the lists: each write_buffer costs wgpu a
        // staging buffer of its own (eight of them were a quarter of the host's time per
        // step at 2 cm on lavapipe).
        // The belt profiles only where some footprint has one: nothing reads them otherwise.
        let bytes = if i.belt.is_empty() {
            Uniforms::BELT as usize
        } else {
            Uniforms::BYTES
        };
        let mut u = vec![0u8; bytes];
        let mut put = |at: u64, bytes: &[u8]| {
            u[at as usize..at as usize + bytes.len()].copy_from_slice(bytes);
        };
        put(Uniforms::CONTACT, bytemuck::bytes_of(i.contact_params));
        put(Uniforms::COMMIT, bytemuck::bytes_of(i.commit_params));
        put(Uniforms::SOIL, bytemuck::bytes_of(i.soils));
        put(Uniforms::FPS, bytemuck::cast_slice(i.fps));
        if !i.belt.is_empty() {
            put(Uniforms::BELT, bytemuck::cast_slice(i.belt));
        }
        self.pieces.clear();
        let l = self.lists_layout();
        let mut lists: Vec<u8> = Vec::with_capacity(l.bytes() as usize);
        if !i.tiles.is_empty() {
            lists.extend_from_slice(bytemuck::cast_slice(i.tiles));
            let (order, ranges) = contact_groups(i.tiles, i.contact_params.n_fp);
            let (place, slots) = texture_places(i.tiles);
            let order: Vec<[u32; 2]> = order.iter().map(|&t| [t, place[t as usize]]).collect();
            lists.resize(l.order as usize, 0);
            lists.extend_from_slice(bytemuck::cast_slice(&order));
            self.pieces = texture_pieces(&slots);
            let g = ContactGroups::from_ranges(&ranges);
            put(Uniforms::GROUPS, bytemuck::bytes_of(&g));
            self.contact_counts = ranges[MULTI_GROUP];
        }
        if !i.commit_tiles.is_empty() {
            lists.resize(l.commit as usize, 0);
            lists.extend_from_slice(bytemuck::cast_slice(i.commit_tiles));
        }
        self.queue.write_buffer(&self.uniforms, 0, &u);
        if !lists.is_empty() {
            self.queue.write_buffer(&self.lists, 0, &lists);
        }
    }

    /// Room for `slots` tiles in the cell store ([`Kernels::reserve_slots`]).
    pub(super) fn grow_cells(&mut self, slots: usize) -> Result<(), Error> {
        if slots <= self.slot_cap {
            return Ok(());
        }
        let max_slots = self.slot_limit();
        if slots > max_slots {
            return Err(Error::GridTooLarge {
                cells: slots * TILE_CELLS as usize,
                bytes: slots as u64 * TILE_BYTES,
                limit: max_slots as u64 * TILE_BYTES,
            });
        }
        // Grow geometrically; the old contents move on the device.
        let cap = (slots.max(self.slot_cap * 2)).clamp(64, max_slots);
        let new = storage(
            &self.device,
            "cells",
            cap as u64 * TILE_BYTES,
            wgpu::BufferUsages::COPY_SRC,
        );
        if self.slot_cap > 0 {
            let mut enc = self.device.create_command_encoder(&Default::default());
            enc.copy_buffer_to_buffer(&self.cells, 0, &new, 0, self.slot_cap as u64 * TILE_BYTES);
            self.queue.submit([enc.finish()]);
        }
        self.cells = new;
        self.slot_cap = cap;
        self.bind = None;
        self.check("growing the cell store")
    }

    /// Tiles written into their slots ([`Kernels::write_tiles`]).
    pub(super) fn upload_tiles(&mut self, slots: &[u32], cells: &[Cell]) -> Result<(), Error> {
        let tc = TILE_CELLS as usize;
        for (k, e) in slot_runs(slots) {
            self.queue.write_buffer(
                &self.cells,
                slots[k] as u64 * TILE_BYTES,
                bytemuck::cast_slice(&cells[k * tc..e * tc]),
            );
        }
        self.check("uploading tiles")
    }

    /// The most tiles one step may list ([`Kernels::max_step_tiles`]): the reduction's
    /// partials within one storage binding, the contact kernel's cell copy within the
    /// texture's height, and what `reduce` sums. Past it a step would fail binding its
    /// buffers; the soil grid refuses it first, naming the tiles and this limit.
    pub(super) fn step_tile_limit(&self) -> usize {
        let limits = self.device.limits();
        let binding = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        ((binding / partial_bytes(1)) as usize)
            .min(super::texture::max_texture_tiles(&self.device))
            .min(crate::grid::MAX_REDUCED_TILES)
    }

    /// The most tiles one cell store binding holds ([`Kernels::max_slots`]).
    pub(super) fn slot_limit(&self) -> usize {
        let limits = self.device.limits();
        let limit = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        (limit / TILE_BYTES) as usize
    }
}
