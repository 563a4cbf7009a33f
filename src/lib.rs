//! rutgrid — terramechanics of tracked vehicles on soft ground.
//!
//! The ground is a dense heightfield grid of soil cells ([`grid::Cell`], 48 bytes each)
//! resident on a wgpu device; Bekker/Wong contact is evaluated per cell in WGSL kernels,
//! whose CPU twins ([`cpu`]) are the tests' oracle and the `--adapter cpu` backend.
//!
//! How a step flows: a scene file is parsed ([`scene`]) and resolved once into
//! [`params::Params`]; a [`sim::Simulation`] owns the params, the [`soil_grid::SoilGrid`]
//! (which alone drives the injected [`kernels::Kernels`]: [`gpu::GpuKernels`] on a
//! `wgpu::Device`/`Queue` the caller opened, or [`cpu::CpuKernels`]), the clock and the
//! driven body (vehicle, plate or drawbar rig). `Simulation::step` = the body's pose →
//! footprints ([`footprint`]) → contact (+ commit) → reduce → the wrenches read back
//! ([`wrench`]) → the body integrates ([`vehicle`]) → a row for the observer.
//! [`output`] turns rows and the grid into files. [`adapter`] picks a device at the edges
//! (CLI, tests, benchmarks).
#![warn(missing_docs)]

pub mod adapter;
pub mod budget;
pub mod cpu;
pub mod decimal;
pub mod error;
pub mod face;
pub mod fmu;
pub mod footprint;
pub mod gpu;
pub mod grid;
pub mod kernels;
pub mod output;
pub mod params;
pub mod path;
pub mod render;
pub mod scene;
pub mod sim;
pub mod soil;
pub mod soil_grid;
pub mod sweep;
pub mod terrain;
pub mod track_system;
pub mod validation;
pub mod vehicle;
pub mod view;
pub mod wrench;

pub use error::Error;
pub use kernels::{BackendInfo, Kernels};
pub use params::Params;
pub use sim::Simulation;
pub use soil_grid::SoilGrid;
pub use wrench::{Wrench, MAX_FP, NCOMP};
