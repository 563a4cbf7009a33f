//! rutgrid — terramechanics of tracked vehicles on soft ground.
//!
//! The ground is a dense heightfield grid of soil cells (see [`grid::Cell`], 44 bytes per
//! cell) resident on a wgpu device. Each step the CPU hands the grid a few rigid
//! footprints ([`footprint::Footprint`]); WGSL kernels evaluate Bekker/Wong contact per cell
//! (`shaders/contact.wgsl`), reduce forces per footprint in a fixed order
//! (`shaders/reduce.wgsl`) and commit each cell's history (`shaders/commit.wgsl`).
//! The same kernels exist as CPU twins in [`cpu`], which the tests use as the oracle.
//!
//! The library takes an injected `wgpu::Device`/`Queue` ([`gpu::GpuKernels::new`]);
//! [`adapter`] is a helper for the edges (CLI, tests, benchmarks).
#![warn(missing_docs)]

pub mod adapter;
pub mod backend;
pub mod cpu;
pub mod drawbar;
pub mod error;
pub mod export;
pub mod footprint;
pub mod gpu;
pub mod grid;
pub mod output;
pub mod picture;
pub mod plate;
pub mod render;
pub mod resistance;
pub mod scene;
pub mod sim;
pub mod soil;
pub mod vehicle;
pub mod wrench;

pub use backend::{BackendInfo, Kernels, SoilGrid};
pub use error::Error;
pub use wrench::{Wrench, MAX_FP, NCOMP};
