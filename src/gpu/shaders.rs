//! WGSL sources, embedded at build time so the binary needs no files at run time, and the
//! one table that registers each kernel with its entry points, the shared fragments it is
//! composed from, its bind-group layouts and its CPU twin.

use super::bind::{self, Binding};

/// Shared structs, constants and the per-cell contact, passive face and commit.
pub const SOIL_CORE: &str = include_str!("../../shaders/soil.wgsl");
/// Pressure–sinkage of a cell.
pub const PRESSURE: &str = include_str!("../../shaders/pressure.wgsl");
/// The cell's shear law, its stress state and slip sinkage.
pub const SHEAR: &str = include_str!("../../shaders/shear.wgsl");
/// A belt lower run's profile and rows.
pub const BELT: &str = include_str!("../../shaders/belt.wgsl");
/// soil.wgsl, pressure.wgsl, shear.wgsl and belt.wgsl together: what every kernel is
/// composed after.
pub const SOIL: &str = concat!(
    include_str!("../../shaders/soil.wgsl"),
    "\n",
    include_str!("../../shaders/pressure.wgsl"),
    "\n",
    include_str!("../../shaders/shear.wgsl"),
    "\n",
    include_str!("../../shaders/belt.wgsl")
);
/// Bindings and the footprint choice shared by the per-step kernels.
pub const FOOTPRINTS: &str = include_str!("../../shaders/footprints.wgsl");
/// The contact kernel.
pub const CONTACT: &str = include_str!("../../shaders/contact.wgsl");
/// The wrench reduction kernel.
pub const REDUCE: &str = include_str!("../../shaders/reduce.wgsl");
/// The commit kernel.
pub const COMMIT: &str = include_str!("../../shaders/commit.wgsl");
/// The soil-flow kernels (`deposit`, `relax`).
pub const FLOW: &str = include_str!("../../shaders/flow.wgsl");
/// The rut-map kernels (`pool`, `render`).
pub const RENDER: &str = include_str!("../../shaders/render.wgsl");
/// The oblique view's raster pipeline (`vs_mesh`/`fs_mesh`, `vs_lines`/`fs_lines`).
pub const VIEW: &str = include_str!("../../shaders/view.wgsl");

/// A raster (vertex + fragment) shader: one bind-group layout for all its entry points,
/// no CPU twin — a rasteriser's oracle is geometry (tests/view.rs), not a Rust copy.
pub struct RasterSource {
    /// File stem under `shaders/`.
    pub name: &'static str,
    /// The file's text (composed after `soil.wgsl`).
    pub body: &'static str,
    /// Entry points.
    pub entries: &'static [&'static str],
    /// The bind-group layout every entry point shares.
    pub bindings: &'static [Binding],
}

/// Every raster shader.
pub const RASTERS: &[RasterSource] = &[RasterSource {
    name: "view",
    body: VIEW,
    entries: &["vs_mesh", "fs_mesh", "vs_lines", "fs_lines"],
    bindings: bind::VIEW,
}];

/// The registered raster shader named `name`.
pub fn raster(name: &str) -> &'static RasterSource {
    RASTERS
        .iter()
        .find(|r| r.name == name)
        .expect("every raster shader the GPU path uses is registered in RASTERS")
}

/// Full source of a raster shader: soil.wgsl (its constants), then its body.
pub fn compose_raster(name: &str) -> String {
    format!("{SOIL}\n{}", raster(name).body)
}

/// One kernel file and everything that belongs to it.
pub struct KernelSource {
    /// File stem under `shaders/`.
    pub name: &'static str,
    /// The file's text.
    pub body: &'static str,
    /// Whether `footprints.wgsl` is composed in (after `soil.wgsl`).
    pub with_footprints: bool,
    /// Entry points with their bind-group layouts.
    pub entries: &'static [(&'static str, &'static [Binding])],
    /// The Rust file holding its CPU twin (one function per WGSL function, same names).
    pub twin: &'static str,
}

/// Every kernel: a kernel without a twin and a layout cannot be registered.
pub const KERNELS: &[KernelSource] = &[
    KernelSource {
        name: "contact",
        body: CONTACT,
        with_footprints: true,
        entries: &[("contact", bind::CONTACT)],
        twin: "src/cpu/contact.rs",
    },
    KernelSource {
        name: "reduce",
        body: REDUCE,
        with_footprints: false,
        entries: &[
            ("reduce_blocks", bind::REDUCE_BLOCKS),
            ("reduce", bind::REDUCE),
        ],
        twin: "src/cpu/reduce.rs",
    },
    KernelSource {
        name: "commit",
        body: COMMIT,
        with_footprints: true,
        entries: &[("commit", bind::COMMIT)],
        twin: "src/cpu/commit.rs",
    },
    KernelSource {
        name: "flow",
        body: FLOW,
        with_footprints: true,
        entries: &[("deposit", bind::DEPOSIT), ("relax", bind::RELAX)],
        twin: "src/cpu/flow.rs",
    },
    KernelSource {
        name: "render",
        body: RENDER,
        with_footprints: false,
        entries: &[("pool", bind::POOL), ("render", bind::RENDER)],
        twin: "src/cpu/render.rs",
    },
];

/// The shared fragments with their CPU twins (checked like the kernels).
pub const FRAGMENTS: &[(&str, &str, &str)] = &[
    ("soil", SOIL_CORE, "src/cpu/soil.rs"),
    ("pressure", PRESSURE, "src/cpu/pressure.rs"),
    ("shear", SHEAR, "src/cpu/shear.rs"),
    ("belt", BELT, "src/cpu/belt.rs"),
    ("footprints", FOOTPRINTS, "src/cpu/footprints.rs"),
];

/// Full source of a kernel: soil.wgsl, footprints.wgsl when it needs it, then its own body.
pub fn compose(k: &KernelSource) -> String {
    if k.with_footprints {
        format!("{SOIL}\n{FOOTPRINTS}\n{}", k.body)
    } else {
        format!("{SOIL}\n{}", k.body)
    }
}

/// The registered kernel named `name`.
pub fn kernel(name: &str) -> &'static KernelSource {
    KERNELS
        .iter()
        .find(|k| k.name == name)
        .expect("every kernel the GPU path uses is registered in KERNELS")
}
