//! Mitsuba sensors, films and reconstruction filters.
//!
//! Sensors: `perspective` (a pinhole) and `thinlens` (`aperture_radius`,
//! `focus_distance`, default Mitsuba's far clip 10^4), placed by
//! `to_world`; the field of view is `fov` across `fov_axis` (`x`, `y`,
//! `smaller`, `larger`, `diagonal`) or a 35 mm equivalent `focal_length`
//! (default `50mm`, a diagonal field of view over the 36 x 24 mm frame), as
//! Mitsuba's `parse_fov`. Clip planes are ignored. Film: `hdrfilm`'s
//! `width` and `height` (768 x 576), its crop window (`crop_offset_x`,
//! `crop_offset_y`, `crop_width`, `crop_height`) and its `rfilter`:
//! `box`, `tent` (`radius`), `gaussian` (`stddev`), `mitchell` (`B`, `C`),
//! `catmullrom`, `lanczos` (`lobes`). The sampler's `sample_count` is a
//! hint for the number of samples per pixel.

use super::MitsubaError;
use super::reader::Reader;
use crate::geom::Vec3;
use crate::render::{Camera, Filter, FovAxis, ThinLens};
use roxmltree::Node;

/// What a sensor gives the render.
pub(super) struct View {
    pub camera: Camera,
    pub filter: Filter,
    pub spp: Option<u32>,
}

/// A film's size, crop window and filter.
struct FilmDesc {
    width: u32,
    height: u32,
    crop: Option<[u32; 4]>,
    filter: Filter,
}

/// Mitsuba's far clip plane, the thin lens's default focus distance.
const FAR_CLIP: f64 = 1e4;

impl<'a> Reader<'a> {
    /// The camera, filter and sample count of a `<sensor>`; approximate
    /// mappings are noted in `warnings`.
    pub(super) fn sensor(
        &self,
        node: Node<'a, 'a>,
        warnings: &mut Vec<String>,
    ) -> Result<View, MitsubaError> {
        let kind = self.need(node, "type")?;
        if kind != "perspective" && kind != "thinlens" {
            let message = format!("unsupported sensor plugin {kind:?} (supported: perspective, thinlens)");
            return Err(self.error(node, message));
        }
        let film = match self.child(node, "film")? {
            Some(f) => self.film(f, warnings)?,
            None => FilmDesc { width: 768, height: 576, crop: None, filter: Filter::default() },
        };
        let (fov, axis) = self.field_of_view(node, film.width as f64 / film.height as f64)?;
        let m = self.transform(node, "to_world")?;
        let (eye, forward, up, left) = (
            m.transform_point3(Vec3::ZERO),
            m.transform_vector3(Vec3::Z),
            m.transform_vector3(Vec3::Y),
            m.transform_vector3(Vec3::X),
        );
        // Mitsuba's camera space has +x to the image's left; a transform
        // that mirrors it shows the mirror image.
        let mirrored = left.dot(up.cross(forward)) < 0.0;
        let camera = Camera::new(eye, eye + forward, up, fov, axis, film.width, film.height)
            .map_err(|e| self.error(node, format!("camera: {e}")))?
            .mirrored(mirrored);
        let camera = match film.crop {
            Some([x, y, w, h]) => {
                camera.with_crop(x, y, w, h).map_err(|e| self.error(node, format!("film: {e}")))?
            }
            None => camera,
        };
        let lens = match kind.as_str() {
            "thinlens" => Some(ThinLens {
                aperture_radius: self.float(node, "aperture_radius")?.unwrap_or(0.0),
                focus_distance: self.float(node, "focus_distance")?.unwrap_or(FAR_CLIP),
            }),
            _ => None,
        };
        let camera = camera.with_lens(lens).map_err(|e| self.error(node, format!("camera: {e}")))?;
        let spp = match self.child(node, "sampler")? {
            Some(s) => self.count(s, "sample_count")?,
            None => None,
        };
        Ok(View { camera, filter: film.filter, spp })
    }

    /// The field of view in degrees and its axis; `diagonal` and a focal
    /// length become the horizontal angle for the film's `aspect`.
    fn field_of_view(&self, node: Node<'a, 'a>, aspect: f64) -> Result<(f64, FovAxis), MitsubaError> {
        let fov = self.float(node, "fov")?;
        let focal = self.string(node, "focal_length")?;
        if fov.is_some() && focal.is_some() {
            return Err(self.error(node, "give either `fov` or `focal_length`, not both"));
        }
        let (fov, axis) = match fov {
            Some(f) => (f, self.string(node, "fov_axis")?.unwrap_or_else(|| "x".into()).to_ascii_lowercase()),
            None => {
                let text = focal.unwrap_or_else(|| "50mm".into());
                let mm: f64 = text
                    .trim_end_matches("mm")
                    .trim()
                    .parse()
                    .ok()
                    .filter(|f: &f64| *f > 0.0)
                    .ok_or_else(|| {
                        self.error(node, format!("focal_length {text:?}: give millimetres, e.g. \"50mm\""))
                    })?;
                ((36f64.hypot(24.0) / (2.0 * mm)).atan().to_degrees() * 2.0, "diagonal".into())
            }
        };
        if axis == "diagonal" {
            let diagonal = 2.0 * (0.5 * fov.to_radians()).tan();
            let width = diagonal / (1.0 + 1.0 / (aspect * aspect)).sqrt();
            return Ok((2.0 * (0.5 * width).atan().to_degrees(), FovAxis::X));
        }
        let axis = FovAxis::from_name(&axis).ok_or_else(|| {
            self.error(node, format!("fov_axis {axis:?} unsupported (x, y, diagonal, smaller, larger)"))
        })?;
        Ok((fov, axis))
    }

    fn film(&self, node: Node<'a, 'a>, warnings: &mut Vec<String>) -> Result<FilmDesc, MitsubaError> {
        let kind = self.need(node, "type")?;
        if kind != "hdrfilm" {
            warnings.push(format!("{}: film {kind:?} read as hdrfilm (RGB)", self.place(node)));
        }
        let (width, height) =
            (self.count(node, "width")?.unwrap_or(768), self.count(node, "height")?.unwrap_or(576));
        let crop_keys = ["crop_offset_x", "crop_offset_y", "crop_width", "crop_height"];
        let crop = match crop_keys.iter().any(|k| matches!(self.prop(node, k), Ok(Some(_)))) {
            false => None,
            true => Some([
                self.count(node, "crop_offset_x")?.unwrap_or(0),
                self.count(node, "crop_offset_y")?.unwrap_or(0),
                self.count(node, "crop_width")?.unwrap_or(width),
                self.count(node, "crop_height")?.unwrap_or(height),
            ]),
        };
        let filter = match self.child(node, "rfilter")? {
            None => Filter::default(),
            Some(f) => self.rfilter(f)?,
        };
        Ok(FilmDesc { width, height, crop, filter })
    }

    fn rfilter(&self, node: Node<'a, 'a>) -> Result<Filter, MitsubaError> {
        let kind = self.need(node, "type")?;
        let number = |name: &str, default: f64| -> Result<f64, MitsubaError> {
            let v = self.float(node, name)?.unwrap_or(default);
            match v.is_finite() {
                true => Ok(v),
                false => Err(self.error(node, format!("rfilter {kind:?}: `{name}` must be finite"))),
            }
        };
        let filter = match kind.as_str() {
            "box" => Filter::Box,
            "gaussian" => Filter::Gaussian { stddev: number("stddev", 0.5)? },
            "tent" => Filter::Tent { radius: number("radius", 1.0)? },
            "mitchell" => Filter::Mitchell { b: number("B", 1.0 / 3.0)?, c: number("C", 1.0 / 3.0)? },
            "catmullrom" => Filter::Mitchell { b: 0.0, c: 0.5 },
            "lanczos" => Filter::Lanczos { lobes: self.count(node, "lobes")?.unwrap_or(3) },
            other => {
                let supported = "box, tent, gaussian, mitchell, catmullrom, lanczos";
                return Err(
                    self.error(node, format!("unsupported rfilter {other:?} (supported: {supported})"))
                );
            }
        };
        if !(filter.radius() > 0.0 && filter.radius() <= 7.5) {
            return Err(self.error(
                node,
                format!("rfilter {kind:?}: radius {} px is outside (0, 7.5]", filter.radius()),
            ));
        }
        Ok(filter)
    }
}
