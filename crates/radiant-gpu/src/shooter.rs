//! [`GpuShooter`]: progressive radiosity's source-side shooting (Cohen,
//! Chen, Wallace & Greenberg 1988) with the
//! hemi-cube drawn on the GPU.
//!
//! It is radiant's CPU `HemicubeShooter` with only the factor row taken
//! from the GPU: the hemi-cube at the shooting patch's centroid in
//! `HemicubeFrame::from_patch` orientation (x along the patch's first
//! edge), drawn over the element mesh (resident on the device) with no
//! element excluded, the same delta form factors at the same resolution R,
//! and the same reciprocity F_{e→p} = F_{p→e} A_p / A_e. Its rows differ
//! from the CPU's only where a pixel centre lies within the hardware's
//! sub-pixel precision of an edge (see [`crate::raster`]).

use crate::{GpuContext, GpuError, GpuHemicubeEngine, GpuOptions, GpuWorkspace};
use radiant::formfactor::hemicube::HemicubeFrame;
use radiant::formfactor::{FormFactorEngine, FormFactorRow};
use radiant::radiosity::{RadiosityScene, Shooter};

/// Source-side shooting through a GPU hemi-cube over the elements.
pub struct GpuShooter<'s> {
    engine: GpuHemicubeEngine<'s>,
}

/// Scratch of a [`GpuShooter`]: the device targets and the F_{p→e} row.
pub struct GpuShooterWorkspace {
    gpu: GpuWorkspace,
    row: FormFactorRow,
}

impl<'s> GpuShooter<'s> {
    /// Uploads the elements of `scene` to `ctx`'s device. Each shot is one
    /// hemi-cube, so a batched engine draws batches of one whatever
    /// `options.batch` asks.
    pub fn new(scene: &'s RadiosityScene, ctx: GpuContext, options: GpuOptions) -> Result<Self, GpuError> {
        let options = GpuOptions { batch: Some(1), ..options };
        Ok(GpuShooter { engine: GpuHemicubeEngine::new(scene.elements(), ctx, options)? })
    }

    /// The engine drawing the hemi-cubes (options, device, phase times).
    pub fn engine(&self) -> &GpuHemicubeEngine<'s> {
        &self.engine
    }
}

impl Shooter for GpuShooter<'_> {
    type Workspace = GpuShooterWorkspace;

    fn workspace(&self) -> GpuShooterWorkspace {
        let n = self.engine.mesh().patches().len();
        GpuShooterWorkspace { gpu: self.engine.workspace(), row: FormFactorRow::new(n) }
    }

    /// E.g. "gpu hemicube R=150, batched": the GPU mode sums differently
    /// (fixed point or f64), so it is part of what a checkpoint is tied to.
    fn options(&self) -> String {
        let options = self.engine.options();
        format!("gpu hemicube R={}, {}", options.resolution, options.mode)
    }

    /// # Panics
    /// If `patch` is not a patch of `scene`, or the device is lost.
    fn receiver_factors(
        &self,
        scene: &RadiosityScene,
        patch: usize,
        ws: &mut GpuShooterWorkspace,
        received: &mut FormFactorRow,
    ) {
        let frame = HemicubeFrame::from_patch(&scene.patches().patches()[patch]);
        self.engine.view_row(&frame, None, &mut ws.gpu, &mut ws.row);
        scene.receive_by_reciprocity(patch, &mut ws.row, received);
    }
}
