//! The soil's equations in plain Rust (docs/physics.md, "Pressure–sinkage" to "Resistance estimators") that are not per-cell kernel code:
//! the kernels' soil record and model ids ([`SoilGpu`]), the closed forms used as test
//! oracles, the classical resistance estimators and their per-track application. The
//! per-cell laws the kernels evaluate are twinned in [`crate::cpu::soil`].

pub mod closed_form;
pub mod estimators;
mod params;
pub mod resistance;
pub mod shear_state;

pub use params::*;
