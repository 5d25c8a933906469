//! The hemi-cube form-factor engine (Cohen & Greenberg 1985), in software,
//! with the accelerations of Rushmeier, Baum & Hall (1991) and two of
//! radiant's own ([`Coherence`]).
//!
//! For a shooter i a hemi-cube is set on its centroid ([`HemicubeFrame`]);
//! every polygon facing the eye is clipped to each of the five face
//! frusta ([`clip`]), projected and scan-converted into a depth buffer and
//! an item buffer ([`raster`]); F_ij is then the sum of the exact delta
//! form factors ([`DeltaFormFactors`]) of the pixels through which j is
//! seen. This approximates the patch-to-patch factor by the factor from
//! the centroid's differential area, accurate when patches are small
//! against their distances (Baum et al. 1989).
//!
//! The variants ([`variant`]): SC sends only polygons in cells of a
//! uniform grid in front of the shooter ([`grid`]); PC sums the item
//! buffer by runs of equal ids with cumulative factors ([`sum::runs`]);
//! the extension FC skips per face the polygons outside its frustum, and
//! the extension SB replaces the depth and item buffers by per-scan-line
//! lists of visible segments ([`spans`]), built from each polygon's span of
//! pixel centres (the raster's fill rule and edge arithmetic), so that no
//! pixel is touched: O(spans x segments overlapped + scan lines) per face
//! against O(pixels) for the depth buffer.
//!
//! All variants give the same item buffers pixel for pixel, exact depth
//! ties included (they go to the smaller id: the depth buffer draws in
//! ascending id with a strict test, and the span buffer compares (w, -id)),
//! so the rows differ only by summation order. Per entry
//! |F_ij(variant) - F_ij(SW)| <= 4 ε n_ij, with n_ij the number of pixels
//! of j: SW sums n_ij factors with error <= n_ij ε F_ij <= n_ij ε; a run or
//! a segment costs one difference of two cumulative factors, each
//! correctly rounded and at most 1, so <= 3 ε per run, and j has at most
//! n_ij runs. [`HemicubeWorkspace::item_buffer`] paints the span buffer's
//! item buffer from the segments on request.

#[cfg(test)]
mod bench;
mod clip;
mod delta;
mod engine;
mod frame;
mod grid;
mod raster;
mod spans;
pub mod sum;
#[cfg(test)]
mod tests;
mod variant;

pub(crate) use clip::{FacePolygon, MAX_CLIPPED, clip_to_frustum};
pub use delta::{DeltaFormFactors, MAX_RESOLUTION, validate_resolution};
pub use engine::{HemicubeEngine, HemicubeWorkspace, NEAR_FRACTION, TOLERANCE_FRACTION};
pub use frame::{Face, HemicubeFrame, frustum_mask};
pub use grid::{CellLists, FrontCells, MAX_CELLS_PER_AXIS, SpatialGrid, auto_cells};
pub(crate) use raster::{DepthPlane, FaceTarget, ScreenPolygon};
pub use raster::{ItemBuffer, NONE};
pub use variant::{Coherence, CoherenceParseError};

use thiserror::Error;

/// How to build a [`HemicubeEngine`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HemicubeOptions {
    /// Pixels along the top face's edge, R (even, 2..=[`MAX_RESOLUTION`]);
    /// the hemi-cube has 3 R² pixels.
    pub resolution: u32,
    /// The variant (all of them give the same rows to rounding).
    pub coherence: Coherence,
    /// Grid cells per axis for spatial coherence; `None` picks
    /// [`auto_cells`] from the patch count.
    pub grid_cells: Option<u32>,
}

impl Default for HemicubeOptions {
    fn default() -> Self {
        HemicubeOptions { resolution: 100, coherence: Coherence::default(), grid_cells: None }
    }
}

/// Why a hemi-cube engine could not be built.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum HemicubeError {
    #[error("hemi-cube resolution must be an even number of at least 2, got {0}")]
    Resolution(u32),
    #[error("hemi-cube resolution {0} is larger than the maximum {MAX_RESOLUTION}")]
    ResolutionTooLarge(u32),
    #[error("grid cells per axis must be 1 to {MAX_CELLS_PER_AXIS}, got {0}")]
    GridCells(u32),
    #[error("the mesh has no patches")]
    EmptyMesh,
    #[error("the mesh has {0} patches; the item buffer holds at most 2^32 - 2 ids")]
    TooManyPatches(usize),
}
