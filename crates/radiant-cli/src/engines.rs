//! Builds the form-factor engine a command asks for and runs it: the
//! choice of `auto` by mesh size, the flags each method takes (a flag the
//! chosen method does not use is refused, never ignored), and the sampled
//! accuracy check of the fast methods against the exact engine.

use crate::failure::{bad_input, bad_input_msg};
use anyhow::Result;
use radiant::formfactor::analytic::AnalyticEngine;
use radiant::formfactor::exact::{DEFAULT_TOLERANCE, ExactEngine, ExactOptions};
use radiant::formfactor::hemicube::{Coherence, HemicubeEngine, HemicubeOptions};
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
    /// Exact for meshes up to 2,000 patches, the hemi-cube beyond (its
    /// accuracy checked on sampled rows against the exact engine).
    Auto,
    /// Hemi-cube visibility; analytic factors scaled by the visible fraction.
    Hybrid,
    /// The hemi-cube alone (Cohen & Greenberg 1985).
    Hemicube,
    /// Monte Carlo ray casting with occlusion.
    Raycast,
    /// Exact contour-integral factors, ignoring occlusion.
    Analytic,
    /// Analytic factors with exact occlusion by convex bodies (silhouette
    /// cones), each occluded pair refined to --tolerance.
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

/// Everything that selects and tunes an engine (never `Auto`: see
/// [`EngineFlags::resolve`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MethodOptions {
    pub method: Method,
    pub hemicube: HemicubeOptions,
    /// Shooter subdivision for rows with partly occluded pairs (hybrid).
    pub emitter_subdivision: u32,
    pub samples: u32,
    pub seed: u64,
    /// Relative tolerance of the exact engine's occluded pairs.
    pub tolerance: f64,
}

/// Patches up to which `auto` picks the exact engine: its cost grows as
/// N² times the occluders per shaft (geometry 1, 480 patches and 64 cubes:
/// about 25 CPU seconds), the hemi-cube's as N².
pub const AUTO_EXACT_PATCHES: usize = 2000;

/// Hemi-cube resolution when none is given.
pub const DEFAULT_RESOLUTION: u32 = 150;

/// Rays per patch when none is given (raycast).
pub const DEFAULT_SAMPLES: u32 = 10_000;

/// The engine flags as the user gave them (`None`: not given).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EngineFlags {
    pub method: Option<Method>,
    pub tolerance: Option<f64>,
    pub resolution: Option<u32>,
    pub coherence: Option<Coherence>,
    pub grid: Option<u32>,
    pub emitter_subdivide: Option<u32>,
    pub samples: Option<u32>,
    pub seed: Option<u64>,
}

/// The names a command gives the method and tolerance flags.
#[derive(Clone, Copy, Debug)]
pub struct FlagNames {
    pub method: &'static str,
    pub tolerance: &'static str,
}

/// Which engine runs, and why.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Choice {
    pub method: Method,
    /// One line for the user: what was chosen, with what accuracy target.
    pub reason: String,
}

impl EngineFlags {
    /// The method to run on a mesh of `patches` patches, with its options;
    /// a flag the method does not take is bad input (exit code 2).
    pub fn resolve(&self, patches: usize, names: FlagNames) -> Result<(MethodOptions, Choice)> {
        if let Some(t) = self.tolerance.filter(|t| !(t.is_finite() && *t > 0.0 && *t < 1.0)) {
            return Err(bad_input_msg(format!("{} {t}: give a number between 0 and 1", names.tolerance)));
        }
        if self.emitter_subdivide == Some(0) || self.emitter_subdivide.is_some_and(|k| k > 64) {
            return Err(bad_input_msg("--emitter-subdivide: give a number from 1 to 64"));
        }
        if self.samples == Some(0) {
            return Err(bad_input_msg("--samples 0: give at least one ray per patch"));
        }
        let requested = self.method.unwrap_or(Method::Auto);
        let method = match requested {
            Method::Auto if patches <= AUTO_EXACT_PATCHES => Method::Exact,
            Method::Auto => Method::Hemicube,
            m => m,
        };
        self.check_applicable(method, requested, names)?;
        let tolerance = self.tolerance.unwrap_or(DEFAULT_TOLERANCE);
        let resolution = self.resolution.unwrap_or(DEFAULT_RESOLUTION);
        let options = MethodOptions {
            method,
            hemicube: HemicubeOptions {
                resolution,
                coherence: self.coherence.unwrap_or_default(),
                grid_cells: self.grid,
            },
            emitter_subdivision: self.emitter_subdivide.unwrap_or(2),
            samples: self.samples.unwrap_or(DEFAULT_SAMPLES),
            seed: self.seed.unwrap_or(1),
            tolerance,
        };
        let why = match requested {
            Method::Auto if method == Method::Exact => {
                format!(" (auto: {patches} patches <= {AUTO_EXACT_PATCHES})")
            }
            Method::Auto => {
                format!(" (auto: {patches} patches > {AUTO_EXACT_PATCHES}; exact would take far longer)")
            }
            _ => String::new(),
        };
        let what = match method {
            Method::Exact => format!("exact, occluded pairs to {tolerance:.0e} of their unoccluded factor"),
            Method::Hemicube => format!("hemi-cube R = {resolution}"),
            Method::Hybrid => format!("hybrid, hemi-cube R = {resolution}"),
            Method::Raycast => format!("ray casting, {} rays per patch", options.samples),
            Method::Analytic => "analytic, no occlusion".to_string(),
            m => format!("{m:?}, R = {resolution}"),
        };
        Ok((options, Choice { method, reason: format!("form factors: {what}{why}") }))
    }

    /// Refuses the flags `method` does not use.
    fn check_applicable(&self, method: Method, requested: Method, names: FlagNames) -> Result<()> {
        let hemicube_like = matches!(
            method,
            Method::Hemicube
                | Method::Hybrid
                | Method::Gpu
                | Method::GpuHw
                | Method::GpuHwSc
                | Method::GpuHwScPc
        );
        let given: [(&str, bool, bool); 7] = [
            (names.tolerance, self.tolerance.is_some(), method == Method::Exact),
            ("--resolution", self.resolution.is_some(), hemicube_like),
            ("--coherence", self.coherence.is_some(), matches!(method, Method::Hemicube | Method::Hybrid)),
            ("--grid", self.grid.is_some(), matches!(method, Method::Hemicube | Method::Hybrid)),
            ("--emitter-subdivide", self.emitter_subdivide.is_some(), method == Method::Hybrid),
            ("--samples", self.samples.is_some(), method == Method::Raycast),
            ("--seed", self.seed.is_some(), method == Method::Raycast),
        ];
        if let Some((flag, _, _)) = given.iter().find(|(_, set, applies)| *set && !applies) {
            let chosen = match requested {
                Method::Auto => format!("{} (the method auto chose for this mesh)", method_name(method)),
                _ => format!("{} {}", names.method, method_name(method)),
            };
            return Err(bad_input_msg(format!(
                "{flag} does not apply to {chosen}; give {} with the method it belongs to (see --help)",
                names.method
            )));
        }
        Ok(())
    }
}

/// The method's name on the command line.
pub fn method_name(method: Method) -> String {
    clap::ValueEnum::to_possible_value(&method)
        .map_or_else(|| format!("{method:?}"), |v| v.get_name().to_string())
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
            Method::Auto => return Err(anyhow::anyhow!("the auto method must be resolved first")),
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
            Method::Exact => {
                AnyEngine::Exact(ExactEngine::new(mesh, ExactOptions::with_tolerance(options.tolerance)))
            }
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

/// How a fast engine's rows compare with the exact engine's, on a few
/// rows spread over the mesh: the accuracy stated for large meshes.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct SampledAccuracy {
    /// Patch rows compared.
    pub rows: usize,
    /// Area-weighted mean over those rows of Σ_j |F_ij − F_ij(exact)|.
    pub mean_row_l1: f64,
    /// Largest |F_ij − F_ij(exact)| seen.
    pub max_entry: f64,
    pub seconds: f64,
}

/// Compares `rows` rows of `engine` over `mesh` (picked by
/// [`radiant::formfactor::row_order`]) with the exact engine at
/// `tolerance`, in parallel.
pub fn sampled_accuracy(engine: &AnyEngine, mesh: &Mesh, rows: usize, tolerance: f64) -> SampledAccuracy {
    struct Rows(Vec<usize>);
    impl EngineVisitor for Rows {
        type Output = Vec<Vec<f64>>;
        fn visit<E: FormFactorEngine>(self, engine: &E) -> Self::Output {
            use rayon::prelude::*;
            let n = engine.mesh().patches().len();
            self.0
                .par_iter()
                .map_init(
                    || (engine.workspace(), radiant::formfactor::FormFactorRow::new(n)),
                    |(ws, row), &i| {
                        engine.row(i, ws, row);
                        row.values().to_vec()
                    },
                )
                .collect()
        }
    }
    let start = std::time::Instant::now();
    let picked: Vec<usize> = radiant::formfactor::row_order(mesh.patches().len()).take(rows).collect();
    let fast = engine.visit(Rows(picked.clone()));
    let exact = ExactEngine::new(mesh, ExactOptions::with_tolerance(tolerance));
    let reference = Rows(picked.clone()).visit(&exact);
    let (mut weighted, mut area, mut max_entry) = (0.0, 0.0, 0.0f64);
    for ((f, r), &i) in fast.iter().zip(&reference).zip(&picked) {
        let a = mesh.patches()[i].area;
        let l1: f64 = f.iter().zip(r).map(|(x, y)| (x - y).abs()).sum();
        max_entry = f.iter().zip(r).map(|(x, y)| (x - y).abs()).fold(max_entry, f64::max);
        weighted += a * l1;
        area += a;
    }
    SampledAccuracy {
        rows: picked.len(),
        mean_row_l1: if area > 0.0 { weighted / area } else { 0.0 },
        max_entry,
        seconds: start.elapsed().as_secs_f64(),
    }
}
