//! `radiant heat --image`: a false-colour picture of a per-patch result
//! (temperature, heat flux, radiosity or irradiance), rasterised from a
//! camera outside the enclosure with the walls facing away from it culled,
//! so the inside shows (a cutaway).
//!
//! Colours are viridis over the field's range in the solution
//! ([`radiant::io::plot::viridis`]); values are averaged to the patch
//! corners within each surface and interpolated (Gouraud), never across
//! surfaces.

use crate::camera::CameraArgs;
use crate::failure::{InputContext, bad_input, bad_input_msg};
use anyhow::Result;
use clap::ValueEnum;
use radiant::geom::Mesh;
use radiant::heat::NodeResult;
use radiant::io::CellMesh;
use radiant::io::plot::viridis;
use radiant::render::{BackFaces, Camera, GouraudMesh, Image, RasterError, rasterize};
use radiant::scene::frame_bounds;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Sub-pixel samples per axis (antialiasing).
const SAMPLES: u32 = 3;

/// The result a picture shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Field {
    /// Temperature (K).
    Temperature,
    /// Net radiative heat flux leaving the surface (W/m²).
    HeatFlux,
    /// Radiosity J (W/m²).
    Radiosity,
    /// Irradiance H (W/m²).
    Irradiance,
}

impl Field {
    pub fn of(self, r: &NodeResult) -> f64 {
        match self {
            Field::Temperature => r.temperature,
            Field::HeatFlux => r.heat_flux,
            Field::Radiosity => r.radiosity,
            Field::Irradiance => r.irradiance,
        }
    }
}

#[derive(clap::Args, Debug)]
pub struct ImageArgs {
    /// Writes a false-colour picture of --field (.png, or .exr with the
    /// colours as linear values), seen from outside with the near walls
    /// cut away. The colour range is printed and in the JSON summary.
    #[arg(long)]
    pub image: Option<PathBuf>,
    /// What the picture shows.
    #[arg(long, value_enum, default_value_t = Field::Temperature, requires = "image")]
    pub field: Field,
    /// Picture width in pixels.
    #[arg(long, default_value_t = 512, requires = "image")]
    pub width: u32,
    /// Picture height in pixels.
    #[arg(long, default_value_t = 512, requires = "image")]
    pub height: u32,
    #[command(flatten)]
    pub camera: CameraArgs,
}

/// The colour scale of a written picture.
#[derive(Debug, serde::Serialize)]
pub struct ImageReport {
    pub path: String,
    pub field: Field,
    /// Value shown by the darkest colour.
    pub low: f64,
    /// Value shown by the brightest colour.
    pub high: f64,
}

impl ImageArgs {
    /// Checks the flags before anything is solved; `serving`: a `--serve`
    /// preview, which the camera flags also shape.
    pub fn validate(&self, serving: bool) -> Result<()> {
        if let Some(path) = &self.image {
            format_of(path)?;
        } else if !self.camera.is_empty() && !serving {
            return Err(bad_input_msg(
                "--eye/--target/--up/--fov shape the --image picture or the --serve preview; give one of them too",
            ));
        }
        if !(1..=16384).contains(&self.width) || !(1..=16384).contains(&self.height) {
            return Err(bad_input_msg(format!(
                "--width {} --height {}: give 1 to 16384 pixels",
                self.width, self.height
            )));
        }
        Ok(())
    }

    /// The camera: the flags over a framing of the mesh's bounds from +z.
    pub fn camera(&self, patches: &Mesh) -> Result<Camera> {
        self.camera_of_size(patches, self.width, self.height)
    }

    /// The camera for a `width` x `height` picture.
    pub fn camera_of_size(&self, patches: &Mesh, width: u32, height: u32) -> Result<Camera> {
        let framing = frame_bounds(patches, width, height)
            .ok_or_else(|| bad_input_msg("--image: the mesh has no finite extent to frame"))?;
        self.camera.apply(&framing)
    }

    /// Draws `value` per patch (one per patch of `patches`) and writes it.
    pub fn write(&self, path: &Path, patches: &Mesh, value: &[f64]) -> Result<ImageReport> {
        let camera = self.camera(patches)?;
        let (low, high) = finite_range(value);
        let image = picture(patches, value, low, high, &camera)?;
        match format_of(path)? {
            Format::Png => radiant::io::write_png(path, &image, 0.0).input()?,
            Format::Exr => radiant::io::write_exr(path, &image).input()?,
        }
        Ok(ImageReport { path: path.display().to_string(), field: self.field, low, high })
    }
}

/// The cutaway picture of per-patch values coloured from `low` to `high`.
fn picture(patches: &Mesh, value: &[f64], low: f64, high: f64, camera: &Camera) -> Result<Image> {
    false_colour(&CellMesh::welded(patches), value, low, high, camera).map_err(bad_input)
}

/// The cutaway of per-cell values in viridis from `low` to `high`.
pub fn false_colour(
    cells: &CellMesh,
    value: &[f64],
    low: f64,
    high: f64,
    camera: &Camera,
) -> Result<Image, RasterError> {
    let span = if high > low { high - low } else { 1.0 };
    // Radiosity π c makes the displayed radiance the colour's linear value c.
    let radiosity: Vec<f64> = value
        .iter()
        .flat_map(|v| viridis((v - low) / span).map(|c| PI * srgb_decode(c as f64 / 255.0)))
        .collect();
    rasterize(&GouraudMesh::new(cells, 3, &radiosity), camera, SAMPLES, BackFaces::Culled)
}

/// The same cutaway with the values themselves in every channel (the
/// Gouraud-interpolated value at each pixel, 0 where nothing is seen).
pub fn value_image(cells: &CellMesh, value: &[f64], camera: &Camera) -> Result<Image, RasterError> {
    let radiosity: Vec<f64> = value.iter().flat_map(|&v| [PI * v; 3]).collect();
    rasterize(&GouraudMesh::new(cells, 3, &radiosity), camera, SAMPLES, BackFaces::Culled)
}

/// The finite range (low, high) of `values` (infinite when none is).
pub fn finite_range(values: &[f64]) -> (f64, f64) {
    let finite = values.iter().copied().filter(|v| v.is_finite());
    finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)))
}

/// The inverse of the sRGB transfer function (IEC 61966-2-1).
fn srgb_decode(encoded: f64) -> f64 {
    if encoded <= 0.04045 { encoded / 12.92 } else { ((encoded + 0.055) / 1.055).powf(2.4) }
}

enum Format {
    Png,
    Exr,
}

fn format_of(path: &Path) -> Result<Format> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("png") => Ok(Format::Png),
        Some("exr") => Ok(Format::Exr),
        _ => Err(bad_input_msg(format!("--image {}: give a .png or .exr file", path.display()))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_decode_inverts_the_encoding() {
        for k in 0..=20 {
            let x = k as f64 / 20.0;
            assert!((srgb_decode(radiant::io::srgb_encode(x)) - x).abs() < 1e-12, "{x}");
        }
    }
}
