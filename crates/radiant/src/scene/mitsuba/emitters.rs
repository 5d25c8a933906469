//! Mitsuba 3 emitters at infinity mapped onto radiant's: `constant`
//! (`radiance`), `envmap` (`filename` found as every file name is, see
//! [`super::document`]; `scale`,
//! `to_world` a rotation; the same latitude-longitude convention, see
//! [`crate::render::EnvironmentMap`]) and `directional` (`irradiance`,
//! light travelling along `direction` or along the local `+z` of
//! `to_world`).

use super::MitsubaError;
use super::reader::Reader;
use crate::material::{Bitmap, Encoding, Rgb};
use crate::render::EnvironmentMap;
use crate::scene::Emitter;
use glam::DMat3;
use roxmltree::Node;
use std::sync::Arc;

/// Emitter plugins at infinity this importer knows.
pub(super) const SUPPORTED: &str = "constant, envmap, directional";

impl Reader<'_> {
    /// The emitter at infinity of `<emitter type=kind>`, or None for a kind
    /// this module does not map.
    pub(super) fn infinite_emitter(&self, node: Node, kind: &str) -> Result<Option<Emitter>, MitsubaError> {
        let emitter = match kind {
            "constant" => Emitter::Constant { radiance: self.color(node, "radiance")?.unwrap_or(Rgb::WHITE) },
            "directional" => {
                let m = self.transform(node, "to_world")?;
                let direction = match self.point(node, "direction")? {
                    Some(d) => d,
                    None => m.transform_vector3(crate::geom::Vec3::Z),
                };
                let irradiance = self.color(node, "irradiance")?.unwrap_or(Rgb::WHITE);
                Emitter::Directional { direction, irradiance }
            }
            "envmap" => self.envmap(node)?,
            _ => return Ok(None),
        };
        Ok(Some(emitter))
    }

    fn envmap(&self, node: Node) -> Result<Emitter, MitsubaError> {
        let name =
            self.string(node, "filename")?.ok_or_else(|| self.error(node, "envmap needs `filename`"))?;
        let path = self.resolve_path(node, &name)?;
        let bitmap =
            Bitmap::read(&path, Encoding::ByFormat).map_err(|e| self.error(node, format!("envmap: {e}")))?;
        let m = self.transform(node, "to_world")?;
        let rotation = DMat3::from_mat4(m);
        let scale = self.float(node, "scale")?.unwrap_or(1.0);
        let map = EnvironmentMap::new(Arc::new(bitmap), scale, rotation)
            .map_err(|e| self.error(node, format!("envmap: {e}")))?;
        Ok(Emitter::Environment { map })
    }
}
