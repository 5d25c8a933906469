//! Image synthesis: camera, film, reconstruction filters, random streams,
//! light sampling and the integrators.

mod camera;
pub mod checkpoint;
mod distribution;
mod environment;
mod film;
mod filter;
mod geometry;
pub mod integrator;
mod light;
pub mod raster;
mod sampler;
mod splat;

pub use camera::{Camera, CameraError, FovAxis};
pub use environment::EnvironmentMap;
pub use film::{Film, Image, Layer, PixelStats, Splat};
pub use filter::Filter;
pub use geometry::{RenderScene, TriangleInfo};
pub use integrator::path::PathTracer;
pub use integrator::radiosity::{
    DiffuseOptics, RadiosityError, RadiositySettings, RadiositySolution, RadiosityView, solve_radiosity,
};
pub use integrator::{
    Adaptive, BAND_ROWS, Budget, FINAL_LAYER, Flow, Integrator, Position, Progress, RenderError,
    RenderOptions, RenderOutput, RenderState, Start, render, render_from, render_radiosity,
};
pub use light::{LightSample, LightSet};
pub use raster::{BackFaces, GouraudMesh, RasterError, rasterize};
pub use sampler::Sampler;
