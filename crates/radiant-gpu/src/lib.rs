//! The hemi-cube on graphics hardware, with wgpu (Rushmeier, Baum & Hall 1991:
//! the paper's "HW" variant).
//!
//! The paper draws every polygon with its integer id as colour into a
//! depth-tested frame buffer, one hemi-cube face at a time, reads the item
//! buffer back and sums delta form factors on the host; its finding is that
//! the speedup is capped by feeding vertices and by the host-side sum. This
//! crate implements that method as published ([`GpuMode::Hw`],
//! [`GpuMode::HwSpatial`], [`GpuMode::HwSpatialPixel`]) and a batched one
//! ([`GpuMode::Batched`]) that keeps the geometry resident, draws the five
//! faces of many shooters per submission into one atlas texture and reduces
//! the item buffers to per-patch sums with a compute shader, so that only
//! the rows come back.
//!
//! [`GpuShooter`] is progressive radiosity's hemi-cube shooter on the same
//! engine, through [`GpuHemicubeEngine::view_row`] (a row from any frame).
//!
//! Every mode uses the CPU engine's hemi-cube frame
//! ([`radiant::formfactor::hemicube::HemicubeFrame::from_patch`]), face
//! layout, pixel-centre convention and exact delta form factors
//! ([`radiant::formfactor::hemicube::DeltaFormFactors`]), so the item
//! buffers agree with the CPU's pixel for pixel except where a pixel centre
//! lies within the hardware's sub-pixel precision of an edge (see
//! [`raster`]).

mod batch;
mod context;
mod engine;
mod geometry;
mod grid;
mod hw;
pub mod raster;
mod reduce;
mod shooter;

pub use context::{GpuContext, GpuError};
pub use engine::{GpuHemicubeEngine, GpuMode, GpuOptions, GpuWorkspace, PhaseTimes};
pub use reduce::FIXED_POINT_SCALE;
pub use shooter::{GpuShooter, GpuShooterWorkspace};
