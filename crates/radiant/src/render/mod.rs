//! Image synthesis: camera, film, reconstruction filters, random streams,
//! light sampling and the integrators.

mod camera;
pub mod checkpoint;
mod distribution;
mod environment;
mod film;
mod filter;
mod geometry;
pub mod gsii;
pub mod integrator;
mod light;
pub mod pmm;
pub mod raster;
mod sampler;
mod splat;

pub use camera::{Camera, CameraError, FovAxis, ThinLens};
pub use environment::EnvironmentMap;
pub use film::{Film, Image, Layer, PixelStats, Splat};
pub use film::{FilmLayout, LayerKind, LayoutError, Term};
pub use filter::Filter;
pub use geometry::{RenderScene, TriangleInfo};
pub use integrator::light::LightTracer;
pub use integrator::path::PathTracer;
pub use integrator::radiosity::RadiosityView;
pub use integrator::{
    Adaptive, BAND_ROWS, Budget, FINAL_LAYER, Flow, Integrator, MAX_PASSES, Observer, PassPlan, Position,
    Prepared, Progress, RenderError, RenderOptions, RenderOutput, RenderState, Replay, Stage, StageFlow,
    Start, Technique, drive, render, render_from, render_radiosity, render_scene,
};
pub use light::{EmissionSample, LightSample, LightSet};
pub use raster::{BackFaces, GouraudMesh, RasterError, rasterize};
pub use sampler::Sampler;
