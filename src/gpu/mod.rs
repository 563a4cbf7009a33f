//! The kernels on a wgpu device: buffers, pipelines and the per-step submission.
//!
//! Per step the CPU uploads, in two writes (one uniform buffer, one list buffer), the
//! footprints (≤ 8 × 128 B), the soil, two 48-byte params, the contact kernel's dispatch
//! groups (a 48-byte record of where each group starts), the active-tile lists and the
//! contact order, and reads back the wrenches (on a CPU adapter, the row
//! partials, mapped in place). The cell buffer never moves. One call is one list of passes
//! ([`crate::kernels::Schedule`]) recorded into one command encoder (`GpuKernels::record`):
//! a fused step is contact (the listed tiles' cells copied to the contact texture, then the
//! single-footprint groups and the multi group) → reduce (and the wrenches copied out) →
//! commit.

pub mod bind;
mod buffers;
mod flow;
pub mod host_reduce;
mod pipelines;
mod readback;
mod render;
pub mod shaders;
mod texture;

use std::sync::{Arc, Mutex};

use crate::error::Error;
use crate::footprint::Footprint;
use crate::grid::tiles::{
    contact_groups, texture_places, MAX_GROUPS_X, MULTI_GROUP, TEX_TILES_PER_ROW,
};
use crate::grid::{Cell, ContactGroups, DispatchParams, TILE, TILE_CELLS};
use crate::kernels::{BackendInfo, Kernels, Pass, StepInputs};
use crate::render::{RenderParams, RenderedMap};
use crate::soil::SoilTable;
use crate::wrench::{MAX_FP, NCOMP};

use buffers::{block_bytes, partial_bytes, partials_usage, storage, uniform, Lists, Uniforms};
use flow::FlowKernel;
pub use pipelines::feature_switches;
use pipelines::{
    build_pipe, build_pipe_with, innermost_cause, ContactPipes, Features, Pipe, Pipelines,
};
use readback::{map_read, map_read_wait};
use texture::{
    cell_texture, max_texture_tiles, slot_runs, texture_pieces, TexturePiece, TILE_BYTES,
};

const WRENCH_BYTES: u64 = (MAX_FP * NCOMP * 4) as u64;

/// A compute pass named `label` on `enc`.
fn compute_pass<'e>(enc: &'e mut wgpu::CommandEncoder, label: &str) -> wgpu::ComputePass<'e> {
    enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: Some(label),
        timestamp_writes: None,
    })
}

/// GPU-resident grid and kernels on an injected device/queue.
pub struct GpuKernels {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: BackendInfo,
    pipes: Pipelines,
    errors: Arc<Mutex<Option<String>>>,
    cells: wgpu::Buffer,
    slot_cap: usize,
    read_back: u64,
    /// A step's uniforms in one buffer ([`Uniforms`]): the contact and commit params, the
    /// soil, the footprints and the contact dispatches' groups ([`ContactGroups`]).
    uniforms: wgpu::Buffer,
    /// A step's tile lists in one buffer ([`Lists`]): the tiles, the contact order (the tile
    /// indices group by group, [`contact_groups`], with their texture places) and the
    /// commit tiles.
    lists: wgpu::Buffer,
    /// This step's tiles in single-footprint groups and in the multi group: the two
    /// contact dispatches' sizes.
    contact_counts: (u32, u32),
    /// This step's copies into the cell texture (its tiles by [`texture_places`]).
    pieces: Vec<TexturePiece>,
    partials: wgpu::Buffer,
    /// The listed tiles' cells, copied from `cells` before each contact dispatch
    /// (contact.wgsl `tile_cell`), with its view.
    cell_tex: (wgpu::Texture, wgpu::TextureView),
    /// Tiles the cell texture holds (its own capacity: 12 KiB a tile, so it grows by a
    /// quarter, not to the next power of two as the small per-tile buffers do).
    tex_tiles: usize,
    /// Block sums of the two-pass reduction.
    blocks: wgpu::Buffer,
    wrenches: wgpu::Buffer,
    staging: wgpu::Buffer,
    /// Host reduction: the row partials are read back and summed on the host, bit for bit
    /// as the reduce kernels would (see [`GpuKernels::set_host_reduce`]).
    host_reduce: bool,
    partials_staging: Option<wgpu::Buffer>,
    /// The partials buffer itself is mapped for the host reduction (no staging copy): on a
    /// CPU adapter whose device has `MAPPABLE_PRIMARY_BUFFERS`, where device memory is host
    /// memory and the copy was a memcpy of a few MB per step.
    partials_mappable: bool,
    tile_cap: usize,
    /// Tiles the reduction's partials and blocks hold: grown by contact steps only (a
    /// soil-flow sweep over a whole field's ruts lists far more tiles than any step and
    /// needs none; sized for it they passed the storage-binding limit).
    partial_cap: usize,
    commit_tile_cap: usize,
    bind: Option<[wgpu::BindGroup; 4]>,
    /// Soil flow: the relaxation's neighbour table and the flow kernels' bind groups.
    nbr: wgpu::Buffer,
    nbr_cap: usize,
    flow_bind: Option<[wgpu::BindGroup; 3]>,
    render_bufs: Option<render::RenderBuffers>,
    /// The oblique view's pipelines, built on first use.
    view: Option<render::ViewState>,
    /// What the contact and commit pipelines are specialised for.
    features: Features,
    /// Belt lower runs: the contact kernel's rows (contact.wgsl `belt_rows`), their
    /// readback, and the last reduced list's rows (empty without belts).
    belt_rows: wgpu::Buffer,
    belt_staging: wgpu::Buffer,
    rows: Vec<i32>,
}

/// Bytes of the belt rows: two integers per footprint and profile node.
const BELT_ROW_BYTES: u64 = (2 * MAX_FP * crate::wrench::MAX_BELT_NODES * 4) as u64;

impl GpuKernels {
    /// The kernels on `device`, each compiled when a step first records it. `info` names the
    /// adapter for reports.
    pub fn new(device: wgpu::Device, queue: wgpu::Queue, info: BackendInfo) -> Result<Self, Error> {
        let errors: Arc<Mutex<Option<String>>> = Arc::new(Mutex::new(None));
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            let mut g = sink.lock().unwrap_or_else(|p| p.into_inner());
            if g.is_none() {
                let text = match &e {
                    wgpu::Error::Validation { description, .. } => {
                        format!("validation: {description}")
                    }
                    wgpu::Error::OutOfMemory { .. } => "out of device memory".to_string(),
                    wgpu::Error::Internal { description, .. } => format!("internal: {description}"),
                };
                *g = Some(text);
            }
        }));
        let features = Features::ALL;
        let mappable = info.device_type == "Cpu"
            && device
                .features()
                .contains(wgpu::Features::MAPPABLE_PRIMARY_BUFFERS);
        let pipe =
            |name: &'static str, entry: &'static str| build_pipe(&device, name, entry, features);
        let pipes = Pipelines {
            contact: ContactPipes::new(&device, features),
            reduce_blocks: pipe("reduce", "reduce_blocks"),
            reduce: pipe("reduce", "reduce"),
            commit: pipe("commit", "commit"),
            deposit: pipe("flow", "deposit"),
            relax: pipe("flow", "relax"),
            relax_deposit: build_pipe_with(
                &device,
                "flow",
                "relax",
                features,
                &[("DEPOSIT", 1.0)],
                bind::layout(&device, "relax", bind::RELAX),
            ),
            pool: pipe("render", "pool"),
            render: pipe("render", "render"),
        };
        let tile_cap = 64;
        let k = GpuKernels {
            // One tile from the start: an untouched grid still binds a whole cell (a
            // smaller buffer fails the binding's minimum size).
            cells: storage(&device, "cells", TILE_BYTES, wgpu::BufferUsages::COPY_SRC),
            slot_cap: 1,
            read_back: 0,
            uniforms: uniform(&device, "step uniforms", Uniforms::BYTES as u64),
            lists: storage(
                &device,
                "tile lists",
                Lists::new(tile_cap, tile_cap).bytes(),
                wgpu::BufferUsages::empty(),
            ),
            contact_counts: (0, 0),
            pieces: Vec::new(),
            partials: storage(
                &device,
                "partials",
                partial_bytes(tile_cap),
                partials_usage(mappable),
            ),
            cell_tex: cell_texture(&device, tile_cap),
            tex_tiles: tile_cap,
            blocks: storage(
                &device,
                "reduction blocks",
                block_bytes(tile_cap),
                wgpu::BufferUsages::empty(),
            ),
            wrenches: storage(
                &device,
                "wrenches",
                WRENCH_BYTES,
                wgpu::BufferUsages::COPY_SRC,
            ),
            staging: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("wrench readback"),
                size: WRENCH_BYTES,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            host_reduce: info.device_type == "Cpu",
            partials_staging: None,
            partials_mappable: mappable,
            tile_cap,
            partial_cap: tile_cap,
            commit_tile_cap: tile_cap,
            bind: None,
            nbr: storage(&device, "flow neighbours", 16, wgpu::BufferUsages::empty()),
            nbr_cap: 0,
            flow_bind: None,
            render_bufs: None,
            view: None,
            features,
            belt_rows: storage(
                &device,
                "belt rows",
                BELT_ROW_BYTES,
                wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            ),
            belt_staging: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("belt rows readback"),
                size: BELT_ROW_BYTES,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            rows: Vec::new(),
            device,
            queue,
            info,
            pipes,
            errors,
        };
        k.check("making the soil kernels' buffers and layouts")?;
        Ok(k)
    }

    /// The first device error since the last check, as one line naming what the program
    /// was `doing`.
    fn check(&self, doing: &str) -> Result<(), Error> {
        let mut g = self.errors.lock().unwrap_or_else(|p| p.into_inner());
        match g.take() {
            Some(msg) => Err(Error::Gpu(format!("{doing}: {}", innermost_cause(&msg)))),
            None => Ok(()),
        }
    }

    fn groups(n_tiles: usize) -> (u32, u32) {
        let n = n_tiles as u32;
        (n.min(MAX_GROUPS_X), n.div_ceil(MAX_GROUPS_X))
    }

    /// Record pass `p` of a list into `enc`.
    fn record(&self, p: Pass, i: &StepInputs, enc: &mut wgpu::CommandEncoder) {
        let bind = self.bind.as_ref().expect("bind groups built in upload");

        match p {
            Pass::Contact => {
                self.copy_listed_cells(enc);
                if self.features.belt {
                    enc.clear_buffer(&self.belt_rows, 0, None);
                }
                let mut pass = compute_pass(enc, "contact");
                if !i.tiles.is_empty() {
                    let fused = i.contact_params.fused == 1;
                    // Two dispatches: every single-footprint group, then the multi group.
                    // The multi group starts where the single groups end.
                    let (singles, multi) = self.contact_counts;
                    for (single, count) in [(true, singles), (false, multi)] {
                        // Where every tile is shared (bodies stacked on one spot, as the
                        // terrain's bodies stand before their first state), the single
                        // pipeline still runs first, one workgroup that finds no group and
                        // returns (contact.wgsl): lavapipe (Mesa 22.3) crashed in its queue
                        // thread when the general pipeline's first dispatch ever was the
                        // first of its pass, and never once it had followed another.
                        let groups = if count == 0 && single && multi > 0 {
                            1
                        } else {
                            count
                        };
                        if groups == 0 {
                            continue;
                        }
                        let contact = self.pipes.contact.pick(fused, single);
                        let (gx, gy) = Self::groups(groups as usize);
                        pass.set_pipeline(contact.pipeline());
                        pass.set_bind_group(0, &bind[0], &[]);
                        pass.dispatch_workgroups(gx, gy, 1);
                    }
                }
            }
            Pass::Reduce => {
                if self.features.belt {
                    enc.copy_buffer_to_buffer(
                        &self.belt_rows,
                        0,
                        &self.belt_staging,
                        0,
                        BELT_ROW_BYTES,
                    );
                }
                if !self.host_reduce {
                    let mut pass = compute_pass(enc, "reduce");
                    let rows = i.tiles.len() * TILE as usize;
                    let n_blocks = rows.div_ceil(crate::grid::REDUCE_BLOCK as usize);
                    if n_blocks > 0 {
                        let (gx, gy) = Self::groups((n_blocks * MAX_FP * NCOMP / 4).div_ceil(64));
                        pass.set_pipeline(self.pipes.reduce_blocks.pipeline());
                        pass.set_bind_group(0, &bind[3], &[]);
                        pass.dispatch_workgroups(gx, gy, 1);
                    }
                    pass.set_pipeline(self.pipes.reduce.pipeline());
                    pass.set_bind_group(0, &bind[1], &[]);
                    pass.dispatch_workgroups(((MAX_FP * NCOMP) as u32).div_ceil(64), 1, 1);
                    drop(pass);
                    enc.copy_buffer_to_buffer(&self.wrenches, 0, &self.staging, 0, WRENCH_BYTES);
                } else if !i.tiles.is_empty() && !self.partials_mappable {
                    // The host sums the partials, mapped in place where the buffer is
                    // mappable, else copied out.
                    let staging = self.partials_staging.as_ref().expect("made in upload");
                    let bytes = partial_bytes(i.tiles.len());
                    enc.copy_buffer_to_buffer(&self.partials, 0, staging, 0, bytes);
                }
            }
            Pass::Commit => {
                if !i.commit_tiles.is_empty() {
                    let mut pass = compute_pass(enc, "commit");
                    let (gx, gy) = Self::groups(i.commit_tiles.len());
                    pass.set_pipeline(self.pipes.commit.pipeline());
                    pass.set_bind_group(0, &bind[2], &[]);
                    pass.dispatch_workgroups(gx, gy, 1);
                }
            }
            Pass::Copy => self.copy_listed_cells(enc),
            Pass::Deposit => self.record_flow(FlowKernel::Deposit, i, enc),
            Pass::Relax => self.record_flow(FlowKernel::Relax, i, enc),
            Pass::RelaxDeposit => self.record_flow(FlowKernel::RelaxDeposit, i, enc),
        }
    }

    /// Run a list of passes: upload, record them into one encoder, submit, and read the
    /// wrenches back when the list reduces.
    fn run_passes(&mut self, passes: &[Pass], i: &StepInputs) -> Result<Vec<f32>, Error> {
        let flow_only = passes.iter().all(|p| p.is_flow());
        if flow_only && (passes.is_empty() || i.tiles.is_empty()) {
            return Ok(Vec::new());
        }
        // The cell texture's rows bound the tiles one contact dispatch reads.
        let max = max_texture_tiles(&self.device);
        if passes.contains(&Pass::Contact) && i.tiles.len() > max {
            return Err(Error::TooManyActiveTiles {
                tiles: i.tiles.len(),
                max,
            });
        }
        self.upload(i, !flow_only);
        if passes.iter().any(|p| p.is_flow()) {
            self.prepare_flow(i);
        }
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some(if flow_only { "soil flow" } else { "step" }),
            });
        for &p in passes {
            self.record(p, i, &mut enc);
        }
        self.queue.submit([enc.finish()]);
        // The belt rows are mapped while the wrenches are read: one wait for both.
        let belt_map = (passes.contains(&Pass::Reduce)
            && self.features.belt
            && i.fps.iter().any(|f| f.belt != 0))
        .then(|| {
            let done: Arc<Mutex<Option<Result<(), wgpu::BufferAsyncError>>>> =
                Arc::new(Mutex::new(None));
            let sink = done.clone();
            self.belt_staging
                .slice(..)
                .map_async(wgpu::MapMode::Read, move |r| {
                    *sink.lock().unwrap_or_else(|p| p.into_inner()) = Some(r);
                });
            done
        });
        if passes.contains(&Pass::Reduce) {
            self.rows.clear();
        }
        let out = self.finish_list(passes, i, flow_only)?;
        if let Some(done) = belt_map {
            if done.lock().unwrap_or_else(|p| p.into_inner()).is_none() {
                map_read_wait(&self.device)?;
            }
            let mapped = done.lock().unwrap_or_else(|p| p.into_inner()).take();
            if let Some(Err(e)) = mapped {
                return Err(Error::Gpu(format!("mapping the belt rows failed: {e}")));
            }
            let slice = self.belt_staging.slice(..);
            self.rows = {
                let view = slice
                    .get_mapped_range()
                    .map_err(|e| Error::Gpu(e.to_string()))?;
                bytemuck::cast_slice::<u8, i32>(&view).to_vec()
            };
            self.belt_staging.unmap();
            self.read_back += BELT_ROW_BYTES;
        }
        Ok(out)
    }

    /// After a list's submission: wait for it, and read the wrenches back when it reduces.
    fn finish_list(
        &mut self,
        passes: &[Pass],
        i: &StepInputs,
        flow_only: bool,
    ) -> Result<Vec<f32>, Error> {
        if !passes.contains(&Pass::Reduce) {
            self.check(if flow_only {
                "moving soil (flow kernels)"
            } else {
                "stepping the soil (contact, reduce, commit)"
            })?;
            Ok(Vec::new())
        } else if self.host_reduce {
            self.reduce_on_host(i)
        } else {
            self.read_staging()
        }
    }

    /// Limits of the device (for sizing checks).
    pub fn limits(&self) -> wgpu::Limits {
        self.device.limits()
    }
}

impl Kernels for GpuKernels {
    fn reserve_slots(&mut self, slots: usize) -> Result<(), Error> {
        self.grow_cells(slots)
    }

    fn write_tiles(&mut self, slots: &[u32], cells: &[Cell]) -> Result<(), Error> {
        self.upload_tiles(slots, cells)
    }

    fn max_slots(&self) -> usize {
        self.slot_limit()
    }

    fn max_step_tiles(&self) -> usize {
        self.step_tile_limit()
    }

    fn read_tiles(&mut self, slots: &[u32]) -> Result<Vec<Cell>, Error> {
        self.read_back_tiles(slots, "moving tiles to host memory")
    }

    fn read_slots(&mut self, n: usize) -> Result<Vec<Cell>, Error> {
        let slots: Vec<u32> = (0..n as u32).collect();
        self.read_back_tiles(&slots, "reading the stored tiles back")
    }

    fn bytes_read_back(&self) -> u64 {
        self.read_back
    }

    fn run(&mut self, passes: &[Pass], i: &StepInputs) -> Result<Vec<f32>, Error> {
        self.run_passes(passes, i)
    }

    fn belt_rows(&self) -> &[i32] {
        &self.rows
    }

    fn render(
        &mut self,
        p: &RenderParams,
        table: &[u32],
        lut: &[u32],
        soil: &SoilTable,
    ) -> Result<RenderedMap, Error> {
        self.render_map(p, table, lut, soil)
    }

    fn view(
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
        self.render_view(pool, v, table, lut, soil, lines, base, size)
    }

    fn describe(&self) -> BackendInfo {
        self.info.clone()
    }
}
