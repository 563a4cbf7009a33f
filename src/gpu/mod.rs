//! The kernels on a wgpu device: buffers, pipelines and the per-step submission.
//!
//! Per step the CPU uploads, in two writes (one uniform buffer, one list buffer), the
//! footprints (≤ 8 × 128 B), the soil, two 48-byte params, the contact kernel's dispatch
//! groups (a 48-byte record of where each group starts), the active-tile lists and the
//! contact order, and reads back the wrenches (on a CPU adapter, the row
//! partials, mapped in place). The cell buffer never moves. One step is one list of
//! dispatches ([`GpuKernels::encode`]): the listed tiles' cells copied to the contact
//! texture → contact (the single-footprint groups, then the multi group) → reduce → copy
//! the wrenches out → commit.

pub mod bind;
pub mod host_reduce;
mod render;
pub mod shaders;

use std::sync::{Arc, Mutex};

use crate::error::Error;
use crate::footprint::Footprint;
use crate::grid::tiles::{
    contact_groups, texture_places, MAX_GROUPS_X, MULTI_GROUP, TEX_TILES_PER_ROW,
};
use crate::grid::{Cell, ContactGroups, DispatchParams, TILE, TILE_CELLS};
use crate::kernels::{BackendInfo, Kernels, StepInputs};
use crate::render::{RenderParams, RenderedMap};
use crate::soil::SoilGpu;
use crate::wrench::{MAX_FP, NCOMP};

const WRENCH_BYTES: u64 = (MAX_FP * NCOMP * 4) as u64;

/// A compute pipeline with its explicit bind-group layout.
struct Pipe {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    bindings: &'static [bind::Binding],
}

struct Pipelines {
    contact: ContactPipes,
    reduce_blocks: Pipe,
    reduce: Pipe,
    commit: Pipe,
    deposit: Pipe,
    relax: Pipe,
    /// `relax` built with DEPOSIT = true (a step's first sweep), on `relax`'s layout.
    relax_deposit: Pipe,
    pool: Pipe,
    render: Pipe,
}

/// The contact kernel's four variants, on one bind-group layout: evaluation or fused step
/// (FUSED), general or for the tiles one footprint reaches (SINGLE, contact.wgsl).
struct ContactPipes {
    eval: Pipe,
    fused: Pipe,
    single: Pipe,
    single_fused: Pipe,
}

impl ContactPipes {
    fn new(device: &wgpu::Device, f: Features) -> Self {
        let eval = build_pipe(device, "contact", "contact", f);
        let variant = |fused: bool, single: bool| {
            let l = eval.layout.clone();
            build_contact_variant(device, f, fused, single, l)
        };
        let (fused, single, single_fused) = (
            variant(true, false),
            variant(false, true),
            variant(true, true),
        );
        ContactPipes {
            eval,
            fused,
            single,
            single_fused,
        }
    }

    fn pick(&self, fused: bool, single: bool) -> &Pipe {
        match (fused, single) {
            (false, false) => &self.eval,
            (true, false) => &self.fused,
            (false, true) => &self.single,
            (true, true) => &self.single_fused,
        }
    }
}

/// What the contact and commit pipelines are specialised for: one flag per WGSL
/// `override` switch in soil.wgsl (kept in sync with it; `tests/layout.rs` checks the
/// names). Each switch guards a run-time test of the same flag, so the all-on set
/// ([`Features::ALL`], the other pipelines' set) is right for any input, and a
/// specialised set compiles out what the soil and footprints do not use: the software
/// adapter executes the body of every branch whether or not a lane takes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Features {
    bulldozing: bool,
    flow: bool,
    peat: bool,
    rutted_reload: bool,
    wong: bool,
    ssp: bool,
    reece: bool,
    baek: bool,
    residual: bool,
    grouser_plates: bool,
    trapezoid: bool,
    round_ends: bool,
}

impl Features {
    const ALL: Features = Features {
        bulldozing: true,
        flow: true,
        peat: true,
        rutted_reload: true,
        wong: true,
        ssp: true,
        reece: true,
        baek: true,
        residual: true,
        grouser_plates: true,
        trapezoid: true,
        round_ends: true,
    };

    /// The features soil `s` and footprints `fps` use; with no footprints (soil flow
    /// alone) the shape flags of `prev` are kept, since no footprint is evaluated.
    fn of(s: &SoilGpu, fps: &[Footprint], prev: Features) -> Self {
        use crate::soil::*;
        let (grouser_plates, trapezoid, round_ends) = if fps.is_empty() {
            (prev.grouser_plates, prev.trapezoid, prev.round_ends)
        } else {
            (
                fps.iter().any(|f| f.grouser_pitch > 0.0),
                fps.iter().any(|f| f.trap_len > 0.0),
                fps.iter().any(|f| f.r_front > 0.0 || f.r_rear > 0.0),
            )
        };
        Features {
            bulldozing: s.bulldozing == BULLDOZING_PASSIVE,
            flow: s.flow_fraction > 0.0,
            peat: s.pressure_model == PRESSURE_PEAT,
            rutted_reload: s.reload_law == RELOAD_RUTTED,
            wong: s.shear_model == SHEAR_WONG,
            ssp: s.shear_model == SHEAR_SSP,
            reece: s.slip_sinkage == SLIP_REECE,
            baek: s.slip_sinkage == SLIP_BAEK,
            residual: s.residual_on_sheared == 1,
            grouser_plates,
            trapezoid,
            round_ends,
        }
    }

    /// The pipeline constants, by their WGSL names.
    fn constants(&self) -> Vec<(&'static str, f64)> {
        let b = |v: bool| v as u32 as f64;
        vec![
            ("BULLDOZING", b(self.bulldozing)),
            ("FLOW", b(self.flow)),
            ("PEAT", b(self.peat)),
            ("RUTTED_RELOAD", b(self.rutted_reload)),
            ("WONG", b(self.wong)),
            ("SSP", b(self.ssp)),
            ("REECE", b(self.reece)),
            ("BAEK", b(self.baek)),
            ("RESIDUAL", b(self.residual)),
            ("GROUSER_PLATES", b(self.grouser_plates)),
            ("TRAPEZOID", b(self.trapezoid)),
            ("ROUND_ENDS", b(self.round_ends)),
        ]
    }
}

/// The WGSL names of the feature switches (for the layout test).
pub fn feature_switches() -> Vec<&'static str> {
    let mut v: Vec<&'static str> = Features::ALL.constants().iter().map(|c| c.0).collect();
    v.push("FUSED");
    v.push("SINGLE");
    v.push("DEPOSIT");
    v
}

/// Build entry point `entry` of kernel `name` specialised for `f`, with its own layout.
fn build_pipe(device: &wgpu::Device, name: &str, entry: &str, f: Features) -> Pipe {
    let bindings = entry_bindings(name, entry);
    let layout = bind::layout(device, entry, bindings);
    build_pipe_with(device, name, entry, f, &[], layout)
}

/// A variant of the contact kernel (FUSED, SINGLE) specialised for `f` on `layout`.
fn build_contact_variant(
    device: &wgpu::Device,
    f: Features,
    fused: bool,
    single: bool,
    layout: wgpu::BindGroupLayout,
) -> Pipe {
    let switches = [
        ("FUSED", fused as u32 as f64),
        ("SINGLE", single as u32 as f64),
    ];
    build_pipe_with(device, "contact", "contact", f, &switches, layout)
}

fn entry_bindings(name: &str, entry: &str) -> &'static [bind::Binding] {
    shaders::kernel(name)
        .entries
        .iter()
        .find(|(e, _)| *e == entry)
        .map(|(_, b)| *b)
        .expect("entry points are registered with their kernel")
}

/// Build entry point `entry` of kernel `name` specialised for `f` and the kernel's own
/// `switches` (the contact kernel's FUSED and SINGLE; absent ones keep their defaults) on
/// an existing bind-group `layout`, so that the bind groups made for one variant serve the
/// others.
fn build_pipe_with(
    device: &wgpu::Device,
    name: &str,
    entry: &str,
    f: Features,
    switches: &[(&'static str, f64)],
    layout: wgpu::BindGroupLayout,
) -> Pipe {
    let bindings = entry_bindings(name, entry);
    let k = shaders::kernel(name);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(name),
        source: wgpu::ShaderSource::Wgsl(shaders::compose(k).into()),
    });
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(entry),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let mut constants = f.constants();
    constants.extend_from_slice(switches);
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(entry),
        layout: Some(&pl),
        module: &module,
        entry_point: Some(entry),
        compilation_options: wgpu::PipelineCompilationOptions {
            constants: &constants,
            ..Default::default()
        },
        cache: None,
    });
    Pipe {
        pipeline,
        layout,
        bindings,
    }
}

/// The innermost cause of a device message (its last line), at most 200 characters:
/// wgpu's reports carry a multi-line chain of labels and spans a user cannot act on.
fn innermost_cause(msg: &str) -> String {
    let line = msg
        .lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("")
        .trim();
    let mut out: String = line.chars().take(200).collect();
    if line.chars().count() > 200 {
        out.push('…');
    }
    out
}

/// Map `buffer` for reading, wait, and check that the map succeeded.
fn map_read(device: &wgpu::Device, slice: wgpu::BufferSlice<'_>) -> Result<(), Error> {
    let result: Arc<Mutex<Option<Result<(), wgpu::BufferAsyncError>>>> = Arc::new(Mutex::new(None));
    let sink = result.clone();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        *sink.lock().unwrap_or_else(|p| p.into_inner()) = Some(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| Error::Gpu(e.to_string()))?;
    let got = result.lock().unwrap_or_else(|p| p.into_inner()).take();
    match got {
        Some(Ok(())) => Ok(()),
        Some(Err(e)) => Err(Error::Gpu(format!("mapping a readback buffer failed: {e}"))),
        None => Err(Error::Gpu(
            "a readback buffer was not mapped after the device went idle".into(),
        )),
    }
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
}

fn storage(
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
fn part(buffer: &wgpu::Buffer, offset: u64, size: u64) -> wgpu::BindingResource<'_> {
    wgpu::BindingResource::Buffer(wgpu::BufferBinding {
        buffer,
        offset,
        size: std::num::NonZeroU64::new(size),
    })
}

/// The next multiple of 256 bytes: the largest offset alignment of a uniform or storage
/// binding an adapter may ask for, so every offset below suits every adapter.
const fn aligned(bytes: usize) -> u64 {
    bytes.next_multiple_of(256) as u64
}

/// Where a step's uniforms lie in the one uniform buffer (byte offsets and sizes).
struct Uniforms;

impl Uniforms {
    const PARAMS_BYTES: u64 = std::mem::size_of::<DispatchParams>() as u64;
    const SOIL_BYTES: u64 = std::mem::size_of::<SoilGpu>() as u64;
    const FPS_BYTES: u64 = (MAX_FP * std::mem::size_of::<Footprint>()) as u64;
    const GROUPS_BYTES: u64 = std::mem::size_of::<ContactGroups>() as u64;
    const CONTACT: u64 = 0;
    const COMMIT: u64 = aligned(Self::PARAMS_BYTES as usize);
    const SOIL: u64 = Self::COMMIT + aligned(Self::PARAMS_BYTES as usize);
    const FPS: u64 = Self::SOIL + aligned(Self::SOIL_BYTES as usize);
    const GROUPS: u64 = Self::FPS + aligned(Self::FPS_BYTES as usize);
    const BYTES: usize = (Self::GROUPS + Self::GROUPS_BYTES) as usize;
}

/// Where a step's tile lists lie in the one list buffer, for capacities of `tiles` listed
/// and `commit` commit tiles (8 bytes an entry): the tiles from 0, the contact order from
/// `order`, the commit tiles from `commit`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Lists {
    tiles_bytes: u64,
    order: u64,
    commit: u64,
    commit_bytes: u64,
}

impl Lists {
    fn new(tiles: usize, commit: usize) -> Self {
        let tiles_bytes = (tiles.max(1) * 8) as u64;
        let order = aligned(tiles_bytes as usize);
        Lists {
            tiles_bytes,
            order,
            commit: order + aligned(tiles_bytes as usize),
            commit_bytes: (commit.max(1) * 8) as u64,
        }
    }

    fn bytes(&self) -> u64 {
        self.commit + self.commit_bytes
    }
}

fn uniform(device: &wgpu::Device, label: &str, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// The contact kernel's cell texture for `tiles` listed tiles (at least one row).
fn cell_texture(device: &wgpu::Device, tiles: usize) -> (wgpu::Texture, wgpu::TextureView) {
    let rows = tiles
        .clamp(1, max_texture_tiles(device))
        .div_ceil(TEX_TILES_PER_ROW as usize);
    let tex = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("cell copy"),
        size: wgpu::Extent3d {
            width: TEX_TILES_PER_ROW * TEX_TILE_TEXELS,
            height: rows as u32,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba32Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let view = tex.create_view(&Default::default());
    (tex, view)
}

/// Texels of one tile in the cell texture (three rgba32float per 48-byte cell).
const TEX_TILE_TEXELS: u32 = 3 * TILE_CELLS;

/// Bytes of one stored tile in the cell buffer.
const TILE_BYTES: u64 = (TILE_CELLS as usize * std::mem::size_of::<Cell>()) as u64;

/// The most tiles one contact dispatch reads: the cell texture's largest height in rows.
fn max_texture_tiles(device: &wgpu::Device) -> usize {
    device.limits().max_texture_dimension_2d as usize * TEX_TILES_PER_ROW as usize
}

/// The partials buffer's usages: read back by a copy, or mapped in place (`mappable`).
fn partials_usage(mappable: bool) -> wgpu::BufferUsages {
    if mappable {
        wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::MAP_READ
    } else {
        wgpu::BufferUsages::COPY_SRC
    }
}

fn partial_bytes(tiles: usize) -> u64 {
    (tiles * TILE as usize * MAX_FP * NCOMP * 4) as u64
}

fn block_bytes(tiles: usize) -> u64 {
    let blocks = (tiles * TILE as usize).div_ceil(crate::cpu::reduce::REDUCE_BLOCK as usize);
    (blocks * MAX_FP * NCOMP * 4) as u64
}

impl GpuKernels {
    /// Compile the kernels on `device`. `info` names the adapter for reports.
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
        let pipe = |name: &str, entry: &str| build_pipe(&device, name, entry, features);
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
            commit_tile_cap: tile_cap,
            bind: None,
            nbr: storage(&device, "flow neighbours", 16, wgpu::BufferUsages::empty()),
            nbr_cap: 0,
            flow_bind: None,
            render_bufs: None,
            view: None,
            features,
            device,
            queue,
            info,
            pipes,
            errors,
        };
        k.check("compiling the soil kernels")?;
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

    fn ensure_capacity(&mut self, tiles: usize, commit_tiles: usize) {
        let lists_grow = tiles > self.tile_cap || commit_tiles > self.commit_tile_cap;
        if tiles > self.tile_cap {
            self.tile_cap = tiles.next_power_of_two();
            self.partials = storage(
                &self.device,
                "partials",
                partial_bytes(self.tile_cap),
                partials_usage(self.partials_mappable),
            );
            self.partials_staging = None;
            self.blocks = storage(
                &self.device,
                "reduction blocks",
                block_bytes(self.tile_cap),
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
    fn step_parts(&self) -> [(&'static str, wgpu::BindingResource<'_>); 4] {
        let u = |offset, size| part(&self.uniforms, offset, size);
        [
            ("P", u(Uniforms::CONTACT, Uniforms::PARAMS_BYTES)),
            ("S", u(Uniforms::SOIL, Uniforms::SOIL_BYTES)),
            ("fps", u(Uniforms::FPS, Uniforms::FPS_BYTES)),
            (
                "tiles",
                part(&self.lists, 0, self.lists_layout().tiles_bytes),
            ),
        ]
    }

    /// Where the tile lists lie in `lists` at the current capacities.
    fn lists_layout(&self) -> Lists {
        Lists::new(self.tile_cap, self.commit_tile_cap)
    }

    fn upload(&mut self, i: &StepInputs) {
        let f = Features::of(i.soil, i.fps, self.features);
        if f != self.features {
            let d = &self.device;
            self.pipes.contact = ContactPipes::new(d, f);
            self.pipes.commit = build_pipe(d, "commit", "commit", f);
            self.features = f;
            self.bind = None;
        }
        self.ensure_capacity(i.tiles.len(), i.commit_tiles.len());
        if self.host_reduce && !self.partials_mappable && self.partials_staging.is_none() {
            self.partials_staging = Some(self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("partials readback"),
                size: partial_bytes(self.tile_cap),
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        // One write for the uniforms and one for the lists: each write_buffer costs wgpu a
        // staging buffer of its own (eight of them were a quarter of the host's time per
        // step at 2 cm on lavapipe).
        let mut u = vec![0u8; Uniforms::BYTES];
        let mut put = |at: u64, bytes: &[u8]| {
            u[at as usize..at as usize + bytes.len()].copy_from_slice(bytes);
        };
        put(Uniforms::CONTACT, bytemuck::bytes_of(i.contact_params));
        put(Uniforms::COMMIT, bytemuck::bytes_of(i.commit_params));
        put(Uniforms::SOIL, bytemuck::bytes_of(i.soil));
        put(Uniforms::FPS, bytemuck::cast_slice(i.fps));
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

    fn groups(n_tiles: usize) -> (u32, u32) {
        let n = n_tiles as u32;
        (n.min(MAX_GROUPS_X), n.div_ceil(MAX_GROUPS_X))
    }

    fn encode(&self, i: &StepInputs, evaluate: bool, commit: bool) -> wgpu::CommandEncoder {
        let bind = self.bind.as_ref().expect("bind groups built in upload");
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("step"),
            });
        if evaluate {
            self.copy_listed_cells(&mut enc);
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("contact+reduce"),
                    timestamp_writes: None,
                });
                if !i.tiles.is_empty() {
                    let fused = i.contact_params.fused == 1;
                    // Two dispatches: every single-footprint group, then the multi group.
                    // The multi group starts where the single groups end.
                    let (singles, multi) = self.contact_counts;
                    for (single, count) in [(true, singles), (false, multi)] {
                        if count == 0 {
                            continue;
                        }
                        let contact = self.pipes.contact.pick(fused, single);
                        let (gx, gy) = Self::groups(count as usize);
                        pass.set_pipeline(&contact.pipeline);
                        pass.set_bind_group(0, &bind[0], &[]);
                        pass.dispatch_workgroups(gx, gy, 1);
                    }
                }
                let rows = i.tiles.len() * TILE as usize;
                let n_blocks = rows.div_ceil(crate::cpu::reduce::REDUCE_BLOCK as usize);
                if n_blocks > 0 && !self.host_reduce {
                    let (gx, gy) = Self::groups((n_blocks * MAX_FP * NCOMP / 4).div_ceil(64));
                    pass.set_pipeline(&self.pipes.reduce_blocks.pipeline);
                    pass.set_bind_group(0, &bind[3], &[]);
                    pass.dispatch_workgroups(gx, gy, 1);
                }
                if !self.host_reduce {
                    pass.set_pipeline(&self.pipes.reduce.pipeline);
                    pass.set_bind_group(0, &bind[1], &[]);
                    pass.dispatch_workgroups(((MAX_FP * NCOMP) as u32).div_ceil(64), 1, 1);
                }
            }
            if self.host_reduce {
                // Mapped in place where the partials buffer is mappable.
                if !i.tiles.is_empty() && !self.partials_mappable {
                    let staging = self.partials_staging.as_ref().expect("made in upload");
                    let bytes = partial_bytes(i.tiles.len());
                    enc.copy_buffer_to_buffer(&self.partials, 0, staging, 0, bytes);
                }
            } else {
                enc.copy_buffer_to_buffer(&self.wrenches, 0, &self.staging, 0, WRENCH_BYTES);
            }
        }
        if commit && !i.commit_tiles.is_empty() {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("commit"),
                timestamp_writes: None,
            });
            let (gx, gy) = Self::groups(i.commit_tiles.len());
            pass.set_pipeline(&self.pipes.commit.pipeline);
            pass.set_bind_group(0, &bind[2], &[]);
            pass.dispatch_workgroups(gx, gy, 1);
        }
        enc
    }

    /// Copy the listed tiles' cells into the contact kernel's texture, each to its place
    /// ([`texture_places`], [`texture_pieces`]).
    fn copy_listed_cells(&self, enc: &mut wgpu::CommandEncoder) {
        for p in &self.pieces {
            enc.copy_buffer_to_texture(
                wgpu::TexelCopyBufferInfo {
                    buffer: &self.cells,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: p.slot as u64 * TILE_BYTES,
                        bytes_per_row: Some((TEX_TILES_PER_ROW as u64 * TILE_BYTES) as u32),
                        rows_per_image: None,
                    },
                },
                wgpu::TexelCopyTextureInfo {
                    texture: &self.cell_tex.0,
                    mip_level: 0,
                    origin: wgpu::Origin3d {
                        x: (p.first % TEX_TILES_PER_ROW as usize) as u32 * TEX_TILE_TEXELS,
                        y: (p.first / TEX_TILES_PER_ROW as usize) as u32,
                        z: 0,
                    },
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::Extent3d {
                    width: p.tiles_wide as u32 * TEX_TILE_TEXELS,
                    height: p.rows as u32,
                    depth_or_array_layers: 1,
                },
            );
        }
    }

    /// Map the first `bytes` of readback buffer `buf`, hand its floats to `f`, unmap.
    fn with_mapped<T>(
        &self,
        buf: &wgpu::Buffer,
        bytes: u64,
        f: impl FnOnce(&[f32]) -> T,
    ) -> Result<T, Error> {
        let slice = buf.slice(..bytes);
        map_read(&self.device, slice)?;
        self.check("reading the soil forces back")?;
        let out = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| Error::Gpu(e.to_string()))?;
            f(bytemuck::cast_slice(&view))
        };
        buf.unmap();
        Ok(out)
    }

    fn read_staging(&mut self) -> Result<Vec<f32>, Error> {
        let out = self.with_mapped(&self.staging, WRENCH_BYTES, |w| w.to_vec())?;
        self.read_back += WRENCH_BYTES;
        Ok(out)
    }

    /// Host reduction: map the row partials and sum them in two passes
    /// ([`host_reduce::block_sums`], then the twin's `reduce`: the same sums in the same order
    /// as reduce.wgsl).
    fn reduce_on_host(&mut self, i: &StepInputs) -> Result<Vec<f32>, Error> {
        let mut p = *i.contact_params;
        p.n_tiles = i.tiles.len() as u32;
        let out = if i.tiles.is_empty() {
            self.check("stepping the soil (contact)")?;
            vec![0.0f32; MAX_FP * NCOMP]
        } else {
            let bytes = partial_bytes(i.tiles.len());
            let source = if self.partials_mappable {
                &self.partials
            } else {
                self.partials_staging.as_ref().expect("made in upload")
            };
            let out = self.with_mapped(source, bytes, |partials| {
                crate::cpu::reduce(&p, &host_reduce::block_sums(&p, partials, i.tiles))
            })?;
            self.read_back += bytes;
            out
        };
        Ok(out)
    }

    /// Where the per-footprint sums are reduced: on the device (reduce.wgsl) or, with
    /// `host`, on the host after reading the row partials back (the default on a CPU
    /// adapter, where a storage read costs a loop over the lanes and the reduce passes
    /// cost more than copying the partials; on a GPU the 768-byte readback wins).
    pub fn set_host_reduce(&mut self, host: bool) {
        self.host_reduce = host;
    }

    /// Whether the sums are reduced on the host ([`GpuKernels::set_host_reduce`]).
    pub fn host_reduce(&self) -> bool {
        self.host_reduce
    }

    fn run(
        &mut self,
        i: &StepInputs,
        evaluate: bool,
        commit: bool,
    ) -> Result<Option<Vec<f32>>, Error> {
        // The cell texture's rows bound the tiles one contact dispatch reads.
        let max = max_texture_tiles(&self.device);
        if evaluate && i.tiles.len() > max {
            return Err(Error::TooManyActiveTiles {
                tiles: i.tiles.len(),
                max,
            });
        }
        self.upload(i);
        let enc = self.encode(i, evaluate, commit);
        self.queue.submit([enc.finish()]);
        if evaluate && self.host_reduce {
            Ok(Some(self.reduce_on_host(i)?))
        } else if evaluate {
            Ok(Some(self.read_staging()?))
        } else {
            self.check("stepping the soil (contact, reduce, commit)")?;
            Ok(None)
        }
    }

    /// Limits of the device (for sizing checks).
    pub fn limits(&self) -> wgpu::Limits {
        self.device.limits()
    }
}

/// The runs of consecutive slots in `slots`, as index ranges `(start, end)`: each run goes
/// up or comes down in one copy.
fn slot_runs(slots: &[u32]) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut k = 0;
    while k < slots.len() {
        let mut e = k + 1;
        while e < slots.len() && slots[e] == slots[e - 1] + 1 {
            e += 1;
        }
        runs.push((k, e));
        k = e;
    }
    runs
}

/// One buffer-to-texture copy of the cell texture's fill: texture places `first..` (the
/// tile at place k lands at texels `(k % TEX_TILES_PER_ROW) · TEX_TILE_TEXELS` of row
/// `k / TEX_TILES_PER_ROW`), `tiles_wide` tiles of each of `rows` rows, read from
/// consecutive slots from `slot` on (the buffer holds a row's tiles at the same stride).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TexturePiece {
    /// Texture place of its first tile.
    pub first: usize,
    /// Tiles per row.
    pub tiles_wide: usize,
    /// Rows.
    pub rows: usize,
    /// Storage slot of its first tile.
    pub slot: u32,
}

/// The copies that fill the cell texture when place k holds the tile stored in `slots[k]`
/// (sorted by [`texture_places`], so runs are long): per
/// run of consecutive slots, one per partial row at its ends and one for the whole rows
/// between.
pub fn texture_pieces(slots: &[u32]) -> Vec<TexturePiece> {
    let per_row = TEX_TILES_PER_ROW as usize;
    let mut out = Vec::new();
    for (mut k, e) in slot_runs(slots) {
        if k % per_row != 0 {
            let end = e.min(k.next_multiple_of(per_row));
            out.push(TexturePiece {
                first: k,
                tiles_wide: end - k,
                rows: 1,
                slot: slots[k],
            });
            k = end;
        }
        let rows = (e - k) / per_row;
        if rows > 0 {
            out.push(TexturePiece {
                first: k,
                tiles_wide: per_row,
                rows,
                slot: slots[k],
            });
            k += rows * per_row;
        }
        if k < e {
            out.push(TexturePiece {
                first: k,
                tiles_wide: e - k,
                rows: 1,
                slot: slots[k],
            });
        }
    }
    out
}

impl GpuKernels {
    /// Copy the given slots' tiles back (in the order of `slots`); `doing` names the
    /// operation in a device error.
    fn read_back_tiles(&mut self, slots: &[u32], doing: &str) -> Result<Vec<Cell>, Error> {
        let size = slots.len() as u64 * TILE_BYTES;
        if size == 0 {
            return Ok(Vec::new());
        }
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("tile readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        for (k, e) in slot_runs(slots) {
            enc.copy_buffer_to_buffer(
                &self.cells,
                slots[k] as u64 * TILE_BYTES,
                &staging,
                k as u64 * TILE_BYTES,
                (e - k) as u64 * TILE_BYTES,
            );
        }
        self.queue.submit([enc.finish()]);
        let slice = staging.slice(..);
        map_read(&self.device, slice)?;
        self.check(doing)?;
        let out = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| Error::Gpu(e.to_string()))?;
            bytemuck::cast_slice::<u8, Cell>(&view).to_vec()
        };
        staging.unmap();
        self.read_back += size;
        Ok(out)
    }
}

impl Kernels for GpuKernels {
    fn reserve_slots(&mut self, slots: usize) -> Result<(), Error> {
        if slots <= self.slot_cap {
            return Ok(());
        }
        let max_slots = self.max_slots();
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

    fn write_tiles(&mut self, slots: &[u32], cells: &[Cell]) -> Result<(), Error> {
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

    fn max_slots(&self) -> usize {
        let limits = self.device.limits();
        let limit = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        (limit / TILE_BYTES) as usize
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

    fn evaluate(&mut self, i: &StepInputs) -> Result<Vec<f32>, Error> {
        Ok(self.run(i, true, false)?.unwrap_or_default())
    }

    fn commit(&mut self, i: &StepInputs) -> Result<(), Error> {
        self.run(i, false, true).map(|_| ())
    }

    fn step(&mut self, i: &StepInputs) -> Result<Vec<f32>, Error> {
        Ok(self.run(i, true, true)?.unwrap_or_default())
    }

    fn flow(
        &mut self,
        i: &StepInputs,
        nbr: &[[u32; 4]],
        deposit: bool,
        iterations: u32,
    ) -> Result<(), Error> {
        if i.tiles.is_empty() {
            return Ok(());
        }
        self.upload(i);
        if nbr.len() > self.nbr_cap {
            self.nbr_cap = nbr.len().next_power_of_two();
            self.nbr = storage(
                &self.device,
                "flow neighbours",
                (self.nbr_cap * 16) as u64,
                wgpu::BufferUsages::empty(),
            );
            self.flow_bind = None;
        }
        self.queue
            .write_buffer(&self.nbr, 0, bytemuck::cast_slice(nbr));
        if self.flow_bind.is_none() {
            let d = &self.device;
            let [p, soil, fps, tiles] = self.step_parts();
            let parts = [
                p,
                soil,
                fps,
                tiles,
                ("cells", self.cells.as_entire_binding()),
                ("nbr", self.nbr.as_entire_binding()),
                (
                    "cell_tex",
                    wgpu::BindingResource::TextureView(&self.cell_tex.1),
                ),
            ];
            let group = |p: &Pipe| bind::group_of(d, &p.layout, p.bindings, &parts);
            self.flow_bind = Some([
                group(&self.pipes.deposit),
                group(&self.pipes.relax),
                group(&self.pipes.relax_deposit),
            ]);
        }
        let g = self.flow_bind.as_ref().expect("built above");
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("soil flow"),
            });
        let (gx, gy) = Self::groups(i.tiles.len());
        // The deposit rides on the first sweep (relax's DEPOSIT variant), or runs alone
        // when there is no sweep.
        if deposit && iterations == 0 {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("soil flow deposit"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipes.deposit.pipeline);
            pass.set_bind_group(0, &g[0], &[]);
            pass.dispatch_workgroups(gx, gy, 1);
        }
        // Each sweep reads the listed tiles as they stood before it (their copy in the
        // cell texture) and writes the cells in place.
        for k in 0..iterations {
            self.copy_listed_cells(&mut enc);
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("soil flow relax"),
                timestamp_writes: None,
            });
            let (pipe, group) = if deposit && k == 0 {
                (&self.pipes.relax_deposit, &g[2])
            } else {
                (&self.pipes.relax, &g[1])
            };
            pass.set_pipeline(&pipe.pipeline);
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(gx, gy, 1);
        }
        self.queue.submit([enc.finish()]);
        self.check("moving soil (flow kernels)")
    }

    fn render(
        &mut self,
        p: &RenderParams,
        table: &[u32],
        lut: &[u32],
        soil: &SoilGpu,
    ) -> Result<RenderedMap, Error> {
        self.render_map(p, table, lut, soil)
    }

    fn view(
        &mut self,
        pool: &RenderParams,
        v: &crate::view::ViewParams,
        table: &[u32],
        lut: &[u32],
        soil: &SoilGpu,
        lines: &[[f32; 3]],
        size: (u32, u32),
    ) -> Result<crate::view::ViewImage, Error> {
        self.render_view(pool, v, table, lut, soil, lines, size)
    }

    fn describe(&self) -> BackendInfo {
        self.info.clone()
    }
}

#[cfg(test)]
mod texture_tests {
    use super::*;

    /// The packed uniforms and lists lie at 256-byte offsets, in order, without overlap.
    #[test]
    fn packed_uploads_are_aligned_and_disjoint() {
        let u = [
            (Uniforms::CONTACT, Uniforms::PARAMS_BYTES),
            (Uniforms::COMMIT, Uniforms::PARAMS_BYTES),
            (Uniforms::SOIL, Uniforms::SOIL_BYTES),
            (Uniforms::FPS, Uniforms::FPS_BYTES),
            (Uniforms::GROUPS, Uniforms::GROUPS_BYTES),
        ];
        for w in u.windows(2) {
            assert_eq!(w[1].0 % 256, 0);
            assert!(w[0].0 + w[0].1 <= w[1].0, "{w:?}");
        }
        assert_eq!(
            Uniforms::BYTES as u64,
            Uniforms::GROUPS + Uniforms::GROUPS_BYTES
        );
        for (t, c) in [(1, 1), (64, 1), (65, 300), (1024, 7)] {
            let l = Lists::new(t, c);
            assert_eq!((l.order % 256, l.commit % 256), (0, 0));
            assert!(l.tiles_bytes <= l.order && l.order + l.tiles_bytes <= l.commit);
            assert_eq!(
                (l.tiles_bytes, l.commit_bytes),
                (t as u64 * 8, c as u64 * 8)
            );
            assert_eq!(l.bytes(), l.commit + l.commit_bytes);
        }
    }

    /// Every listed tile is copied once, from its own slot, to its own texels.
    #[test]
    fn pieces_copy_each_listed_tile_from_its_slot() {
        let per_row = TEX_TILES_PER_ROW as usize;
        let cases: Vec<Vec<u32>> = vec![
            (0..95).collect(),
            (7..40)
                .chain(100..103)
                .chain([5, 9, 10, 11])
                .chain(200..231)
                .collect(),
            vec![3],
            (0..60).map(|k| k * 2).collect(),
        ];
        for slots in cases {
            let mut seen = vec![0; slots.len()];
            let pieces = texture_pieces(&slots);
            for p in &pieces {
                assert!(
                    p.first % per_row + p.tiles_wide <= per_row,
                    "{p:?} overruns its row"
                );
                assert!(p.rows == 1 || (p.first % per_row == 0 && p.tiles_wide == per_row));
                for r in 0..p.rows {
                    for c in 0..p.tiles_wide {
                        let k = p.first + r * per_row + c;
                        let from = p.slot + (r * per_row + c) as u32;
                        assert_eq!(from, slots[k], "list position {k}");
                        seen[k] += 1;
                    }
                }
            }
            assert!(seen.iter().all(|&n| n == 1), "{seen:?}");
            // A run of consecutive slots costs at most three copies.
            assert!(pieces.len() <= 3 * slot_runs(&slots).len());
        }
    }
}
