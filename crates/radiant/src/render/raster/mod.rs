//! The radiosity image by scan conversion: a perspective z-buffer
//! rasteriser of the element mesh through a [`Camera`], with Gouraud
//! shading (issue 3: "an image from a camera (Gouraud-shaded
//! radiosity, using the same rasteriser)").
//!
//! Each element's vertex radiosities are the area-weighted means of the
//! elements around the vertex ([`CellMesh::point_average`]; Cohen &
//! Greenberg 1985), shown as the radiance of a Lambertian surface,
//! L = B / π (W/(m² sr) from W/m²), interpolated across each triangle of
//! the element's fan perspective-correctly: barycentric λ_k = (r · e_k) /
//! (r · N) along the view ray r, with e_A = B × C, e_B = C × A, e_C = A × B
//! and N = e_A + e_B + e_C in eye coordinates (the homogeneous
//! rasterisation of Olano & Greer 1997; 1/d, r · e_k and r · N are affine in
//! screen coordinates). This is the interpolation the ray-cast
//! [`render_radiosity`](super::render_radiosity) applies at each hit, on
//! the same fan, so the two images differ only in where they sample.
//!
//! Visibility is the hemi-cube's own code ([`project`]): Sutherland-Hodgman
//! clipping to the view frustum with its near plane, the top-left fill rule
//! and the f32 1/d depth test, nearest triangle per sample in an item
//! buffer; back sides are drawn black, as the ray-cast and the path
//! tracer's one-sided surfaces show them, or culled for a cutaway view
//! ([`BackFaces`]). Shading is deferred: one
//! evaluation per covered sample. Each pixel is the box average of a k x k
//! grid of samples at the centres of its k² sub-pixels ([`render`]), rows
//! of pixels in parallel.

mod project;
#[cfg(test)]
mod tests;
mod tile;

use crate::geom::Vec3;
use crate::io::CellMesh;
use crate::material::Rgb;
use crate::render::{Camera, Image};
use rayon::prelude::*;
use std::f64::consts::PI;
use thiserror::Error;

/// Most samples per pixel axis (k; k² samples per pixel).
pub const MAX_SAMPLES: u32 = 16;

/// Most samples along an image axis (width or height times k): sample
/// indices stay exact in the f32 depth steps (2^24) with margin.
pub const MAX_SAMPLE_EXTENT: u64 = 1 << 20;

/// Why an image could not be rasterised.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum RasterError {
    #[error("samples per pixel axis must be 1 to {MAX_SAMPLES}, got {0}")]
    Samples(u32),
    #[error(
        "the image {0} x {1} at {2} x {2} samples per pixel exceeds {MAX_SAMPLE_EXTENT} samples along an axis"
    )]
    TooLarge(u32, u32, u32),
    #[error("the mesh has {0} triangles; the item buffer holds at most 2^32 - 2 ids")]
    TooManyTriangles(usize),
}

/// Triangles with their vertex radiance: the element mesh ready to draw.
#[derive(Clone, Debug, PartialEq)]
pub struct GouraudMesh {
    /// Corner positions (world, length unit), counter-clockwise seen from
    /// the front.
    pub(crate) triangles: Vec<[Vec3; 3]>,
    /// Radiance B / π at each corner (W/(m² sr), RGB).
    pub(crate) radiance: Vec<[Rgb; 3]>,
}

impl GouraudMesh {
    /// From radiosity per cell (W/m², `bands` values per cell), averaged to
    /// the points by [`CellMesh::point_average`].
    pub fn new(cells: &CellMesh, bands: usize, cell_radiosity: &[f64]) -> GouraudMesh {
        GouraudMesh::from_points(cells, bands, &cells.point_average(cell_radiosity, bands))
    }

    /// From radiosity per point (W/m², `bands` values per point; the first
    /// three bands are RGB, missing ones 0). Each cell is fanned from its
    /// first point; [`RadiosityView`](super::RadiosityView) ray-casts the
    /// same triangles.
    pub fn from_points(cells: &CellMesh, bands: usize, point_radiosity: &[f64]) -> GouraudMesh {
        let band = |p: u32, b: usize| if b < bands { point_radiosity[p as usize * bands + b] } else { 0.0 };
        let radiance = |p: u32| Rgb::new(band(p, 0), band(p, 1), band(p, 2)) / PI;
        let fans =
            cells.cells.iter().flat_map(|c| (1..c.len().saturating_sub(1)).map(|k| [c[0], c[k], c[k + 1]]));
        let (triangles, radiance) =
            fans.map(|ids| (ids.map(|p| cells.points[p as usize]), ids.map(radiance))).unzip();
        GouraudMesh { triangles, radiance }
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }
}

/// What the rasteriser does with a triangle seen from behind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BackFaces {
    /// Drawn black and hiding what lies behind it, as the one-sided
    /// surfaces of the path tracer show it.
    #[default]
    Black,
    /// Not drawn: an enclosure seen from outside shows its inside (the
    /// walls between the camera and the interior face away from the camera
    /// and vanish) — a cutaway view.
    Culled,
}

/// The image of `mesh` through `camera`: each pixel the mean radiance
/// (W/(m² sr), RGB) of `samples` x `samples` sub-pixel centres, black where
/// nothing is seen.
pub fn rasterize(
    mesh: &GouraudMesh,
    camera: &Camera,
    samples: u32,
    back_faces: BackFaces,
) -> Result<Image, RasterError> {
    let views = project::Views::new(mesh, camera, samples, back_faces)?;
    let (width, height) = (camera.width(), camera.height());
    let mut pixels = vec![Rgb::BLACK; width as usize * height as usize];
    let band_pixels = tile::BAND_ROWS * width as usize;
    pixels.par_chunks_mut(band_pixels).enumerate().for_each_init(
        || tile::Buffers::new(&views),
        |buffers, (band, out)| tile::render_band(&views, band, buffers, out),
    );
    Ok(Image { width, height, pixels })
}
