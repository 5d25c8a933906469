//! The hemi-cube form-factor engine (Cohen & Greenberg 1985;
//! Rushmeier, Baum & Hall 1991), in software, with the paper's two accelerations.
//!
//! For a shooter i a hemi-cube is set on its centroid ([`HemicubeFrame`]);
//! every polygon facing the eye is clipped to each of the five face
//! frusta ([`clip`]), projected and scan-converted into a depth buffer and
//! an item buffer ([`raster`]); F_ij is then the sum of the exact delta
//! form factors ([`DeltaFormFactors`]) of the pixels through which j is
//! seen. This approximates the patch-to-patch factor by the factor from
//! the centroid's differential area (Rushmeier, Baum & Hall 1991), accurate when
//! patches are small against their distances (Baum et al. 1989).
//!
//! [`Coherence`] picks the accelerations: *spatial* coherence sends only
//! polygons in grid cells in front of the shooter ([`grid`]), and with
//! face culling only those not wholly outside one of a face's frustum
//! planes; *pixel* coherence adds factors only where the item id changes
//! (Rushmeier, Baum & Hall 1991), taken to its conclusion: instead of a depth and
//! an item buffer it keeps per scan line a sorted list of visible segments
//! ([`spans`]), built from each polygon's span of pixel centres (the
//! raster's fill rule and edge arithmetic) by splitting segments where the
//! new polygon's f32 depth is larger, and sums one difference of
//! cumulative factors per segment. No pixel is touched: the cost per face
//! is O(spans x segments overlapped + scan lines) against O(pixels) for
//! the depth buffer, which [`Coherence::None`] and [`Coherence::Spatial`]
//! keep (the paper's baselines, and the slow twin in tests).
//!
//! All variants give the same item buffers pixel for pixel, exact depth
//! ties included (they go to the smaller id: the depth buffer draws in
//! ascending id with a strict test, and the span buffer compares (w, -id)),
//! so the rows differ only by summation order: per entry
//! |F_ij(variant) - F_ij(None)| <= 4 ε n_ij with n_ij the number of pixels
//! of j (None sums n_ij factors with error <= n_ij ε F_ij; a segment costs
//! two cumulative factors, each correctly rounded, so <= 3 ε per segment,
//! and segments are at most pixels). [`HemicubeWorkspace::item_buffer`]
//! paints the span variants' item buffer from the segments on request.

#[cfg(test)]
mod bench;
mod clip;
mod delta;
mod engine;
mod frame;
mod grid;
mod raster;
mod spans;
mod sum;
#[cfg(test)]
mod tests;

pub(crate) use clip::{FacePolygon, MAX_CLIPPED, clip_to_frustum};
pub use delta::{DeltaFormFactors, MAX_RESOLUTION, validate_resolution};
pub use engine::{HemicubeEngine, HemicubeWorkspace, NEAR_FRACTION, TOLERANCE_FRACTION};
pub use frame::{Face, HemicubeFrame, frustum_mask};
pub use grid::{MAX_CELLS_PER_AXIS, auto_cells};
pub(crate) use raster::{DepthPlane, FaceTarget, ScreenPolygon};
pub use raster::{ItemBuffer, NONE};

use thiserror::Error;

/// Which of the paper's accelerations to use (Rushmeier, Baum & Hall 1991, Table 1: SC, PC).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Coherence {
    /// Every polygon to every face; every pixel's factor added on its own.
    None,
    /// Only polygons in grid cells at least partly in front of the shooter.
    Spatial,
    /// Span-buffer visibility: cumulative factors, one addition per
    /// visible segment of a scan line, no per-pixel work.
    Pixel,
    /// Spatial and pixel coherence.
    #[default]
    Both,
}

impl Coherence {
    /// All variants, for comparisons.
    pub const ALL: [Coherence; 4] = [Coherence::None, Coherence::Spatial, Coherence::Pixel, Coherence::Both];

    /// True when polygons are selected through the grid.
    pub fn spatial(self) -> bool {
        matches!(self, Coherence::Spatial | Coherence::Both)
    }

    /// True when factors are summed by runs.
    pub fn pixel(self) -> bool {
        matches!(self, Coherence::Pixel | Coherence::Both)
    }
}

/// How to build a [`HemicubeEngine`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HemicubeOptions {
    /// Pixels along the top face's edge, R (even, 2..=[`MAX_RESOLUTION`]);
    /// the hemi-cube has 3 R² pixels.
    pub resolution: u32,
    pub coherence: Coherence,
    /// Grid cells per axis for spatial coherence; `None` picks
    /// [`auto_cells`] from the patch count.
    pub grid_cells: Option<u32>,
    /// With spatial coherence, also skip for each face the polygons with
    /// every vertex outside one of its frustum planes (the proposal at seed
    /// per polygon rather than per cell).
    pub face_culling: bool,
}

impl Default for HemicubeOptions {
    fn default() -> Self {
        HemicubeOptions { resolution: 100, coherence: Coherence::Both, grid_cells: None, face_culling: true }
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
