//! Builds the form-factor engine a command asks for and runs it.

use crate::failure::bad_input;
use anyhow::Result;
use radiant::formfactor::analytic::AnalyticEngine;
use radiant::formfactor::exact::{ExactEngine, ExactOptions};
use radiant::formfactor::hemicube::{HemicubeEngine, HemicubeOptions};
use radiant::formfactor::hybrid::{HybridEngine, HybridOptions};
use radiant::formfactor::raycast::RayCastEngine;
use radiant::formfactor::{self, FormFactorEngine, Interrupted, SurfaceMatrix};
use radiant::geom::Mesh;
use radiant::progress::Progress;
use radiant_gpu::{GpuContext, GpuError, GpuHemicubeEngine, GpuMode, GpuOptions};

/// Absolute quadrature tolerance per entry for --method analytic.
const ANALYTIC_TOLERANCE: f64 = 1e-8;

/// How to compute the factors.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Hemi-cube visibility; analytic factors scaled by the visible fraction.
    Hybrid,
    /// The hemi-cube alone (Cohen & Greenberg 1985).
    Hemicube,
    /// Monte Carlo ray casting with occlusion.
    Raycast,
    /// Exact contour-integral factors, ignoring occlusion.
    Analytic,
    /// Analytic factors with exact occlusion by convex bodies (silhouette
    /// cones); --emitter-subdivide sets the K x K cells of the hidden part's rule.
    Exact,
    /// The hemi-cube on the GPU (wgpu), batched: geometry resident, many
    /// shooters per submission, item buffers reduced on the GPU.
    Gpu,
    /// The paper's HW method on the GPU: item buffers read back and summed
    /// on the host.
    #[value(name = "gpu-hw")]
    #[serde(rename = "gpu-hw")]
    GpuHw,
    /// HW with spatial coherence: the host sends only the polygons in
    /// cells of the uniform grid in front of the shooter.
    #[value(name = "gpu-hw-sc")]
    #[serde(rename = "gpu-hw-sc")]
    GpuHwSc,
    /// HW with spatial and pixel coherence (host sums by runs).
    #[value(name = "gpu-hw-sc-pc")]
    #[serde(rename = "gpu-hw-sc-pc")]
    GpuHwScPc,
}

/// Everything that selects and tunes an engine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MethodOptions {
    pub method: Method,
    pub hemicube: HemicubeOptions,
    /// Shooter subdivision for rows with partly occluded pairs (hybrid).
    pub emitter_subdivision: u32,
    pub samples: u32,
    pub seed: u64,
}

/// An engine of any kind over one mesh.
pub enum AnyEngine<'m> {
    Hybrid(HybridEngine<'m>),
    Hemicube(HemicubeEngine<'m>),
    Raycast(RayCastEngine<'m>),
    Analytic(AnalyticEngine<'m>),
    Exact(ExactEngine<'m>),
    Gpu(Box<GpuHemicubeEngine<'m>>),
}

impl<'m> AnyEngine<'m> {
    /// Builds the engine `options` name for `mesh`.
    pub fn new(mesh: &'m Mesh, options: &MethodOptions) -> Result<AnyEngine<'m>> {
        let gpu = |mode| -> Result<AnyEngine<'m>> {
            let gpu = GpuOptions { resolution: options.hemicube.resolution, mode, batch: None };
            Ok(AnyEngine::Gpu(Box::new(gpu_engine(mesh, gpu)?)))
        };
        Ok(match options.method {
            Method::Gpu => gpu(GpuMode::Batched)?,
            Method::GpuHw => gpu(GpuMode::Hw)?,
            Method::GpuHwSc => gpu(GpuMode::HwSpatial)?,
            Method::GpuHwScPc => gpu(GpuMode::HwSpatialPixel)?,
            Method::Hemicube => {
                AnyEngine::Hemicube(HemicubeEngine::new(mesh, options.hemicube).map_err(bad_input)?)
            }
            Method::Hybrid => AnyEngine::Hybrid(
                HybridEngine::new(
                    mesh,
                    HybridOptions {
                        hemicube: options.hemicube,
                        emitter_subdivision: options.emitter_subdivision,
                    },
                )
                .map_err(bad_input)?,
            ),
            Method::Raycast => AnyEngine::Raycast(RayCastEngine::new(mesh, options.samples, options.seed)),
            Method::Analytic => AnyEngine::Analytic(AnalyticEngine::new(mesh, ANALYTIC_TOLERANCE)),
            Method::Exact => AnyEngine::Exact(ExactEngine::new(
                mesh,
                ExactOptions { hidden_cells: options.emitter_subdivision.max(1), ..ExactOptions::default() },
            )),
        })
    }

    /// Runs `visitor` on the engine inside.
    pub fn visit<V: EngineVisitor>(&self, visitor: V) -> V::Output {
        match self {
            AnyEngine::Hybrid(e) => visitor.visit(e),
            AnyEngine::Hemicube(e) => visitor.visit(e),
            AnyEngine::Raycast(e) => visitor.visit(e),
            AnyEngine::Analytic(e) => visitor.visit(e),
            AnyEngine::Exact(e) => visitor.visit(e),
            AnyEngine::Gpu(e) => visitor.visit(e.as_ref()),
        }
    }

    /// The surface matrix, with the current thread pool.
    pub fn surface_matrix(&self, progress: &dyn Progress) -> Result<SurfaceMatrix, Interrupted> {
        struct Matrix<'p>(&'p dyn Progress);
        impl EngineVisitor for Matrix<'_> {
            type Output = Result<SurfaceMatrix, Interrupted>;
            fn visit<E: FormFactorEngine>(self, engine: &E) -> Self::Output {
                formfactor::surface_matrix(engine, self.0)
            }
        }
        self.visit(Matrix(progress))
    }
}

/// A GPU engine on the first adapter; no adapter, or options the device
/// cannot meet, are bad input (exit code 2), a device that fails is not.
pub fn gpu_engine(mesh: &Mesh, options: GpuOptions) -> Result<GpuHemicubeEngine<'_>> {
    let ctx = GpuContext::new().map_err(gpu_error)?;
    GpuHemicubeEngine::new(mesh, ctx, options).map_err(gpu_error)
}

/// A GPU failure as the CLI reports it: a lost or failing device is an
/// error of the run (exit 1); no adapter, or options the device cannot
/// meet, is bad input (exit 2).
pub fn gpu_error(e: GpuError) -> anyhow::Error {
    match e {
        GpuError::Device { .. } => anyhow::Error::new(e),
        _ => bad_input(e),
    }
}

/// Something generic over engines, run on whichever [`AnyEngine`] holds
/// (a generic closure, which Rust closures cannot be).
pub trait EngineVisitor {
    type Output;
    fn visit<E: FormFactorEngine>(self, engine: &E) -> Self::Output;
}
