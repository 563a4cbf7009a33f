//! WGSL sources, embedded at build time so the binary needs no files at run time.

/// Shared structs and per-cell soil functions, prepended to every kernel.
pub const SOIL: &str = include_str!("../../shaders/soil.wgsl");
/// The contact kernel.
pub const CONTACT: &str = include_str!("../../shaders/contact.wgsl");
/// The wrench reduction kernel.
pub const REDUCE: &str = include_str!("../../shaders/reduce.wgsl");
/// The commit kernel.
pub const COMMIT: &str = include_str!("../../shaders/commit.wgsl");
/// The rut-map kernels (`pool`, `render`).
pub const RENDER: &str = include_str!("../../shaders/render.wgsl");

/// Every kernel file as (file stem, body); each has an entry point named after its stem.
pub const KERNELS: &[(&str, &str)] = &[
    ("contact", CONTACT),
    ("reduce", REDUCE),
    ("commit", COMMIT),
    ("render", RENDER),
];

/// Full source of a kernel: soil.wgsl followed by the kernel body.
pub fn compose(body: &str) -> String {
    format!("{SOIL}\n{body}")
}
