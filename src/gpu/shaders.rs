//! WGSL sources, embedded at build time so the binary needs no files at run time.

/// Shared structs and per-cell soil functions, prepended to every kernel.
pub const SOIL: &str = include_str!("../../shaders/soil.wgsl");
/// The contact kernel.
pub const CONTACT: &str = include_str!("../../shaders/contact.wgsl");
/// The wrench reduction kernel.
pub const REDUCE: &str = include_str!("../../shaders/reduce.wgsl");
/// The commit kernel.
pub const COMMIT: &str = include_str!("../../shaders/commit.wgsl");

/// Every kernel as (file stem, entry point, body). The entry point is the file stem.
pub const KERNELS: &[(&str, &str)] =
    &[("contact", CONTACT), ("reduce", REDUCE), ("commit", COMMIT)];

/// Full source of a kernel: soil.wgsl followed by the kernel body.
pub fn compose(body: &str) -> String {
    format!("{SOIL}\n{body}")
}
