//! Mitsuba 3 XML scene import (the common subset), so one scene file
//! renders in Mitsuba 3 and in radiant.
//!
//! Parsed with `roxmltree` (a read-only DOM with byte positions, no
//! dependencies beyond `memchr`): every error names the file and line.
//! Supported: `<default>` and `$name` substitution; `<bsdf id=...>` and
//! `<ref id=...>`; the `perspective` sensor (`fov`, `fov_axis`, `to_world`
//! by `lookat` or any transform; clip planes and focus ignored) with an
//! `hdrfilm` (`width`, `height`, `rfilter` box or gaussian); shapes (see
//! [`shapes`]) with `to_world`, `flip_normals`, a BSDF (see [`bsdf`]) and
//! an `area` emitter; `point` and `spot` emitters. The `path` integrator's
//! `max_depth` and the sampler's `sample_count` are returned as hints.
//! Anything else is an error naming the plugin, the file and the line, and
//! listing what is supported.
//!
//! A spot light's falloff is linear in angle in Mitsuba and a smoothstep in
//! the cosine in radiant (same cone and full-intensity widths; warning).

mod bsdf;
mod emitters;
mod reader;
mod shapes;
mod textures;

use super::attributes::{FaceAttributes, VertexAttributes};
use super::model::SceneFileError;
use super::model::{Emitter, NamedMaterial, Scene};
use crate::geom::{Mesh, Vec3};
use crate::material::{Material, Rgb};
use crate::render::{Camera, Filter, FovAxis};
use glam::DMat4;
use reader::Reader;
use roxmltree::{Document, Node};
use std::collections::BTreeMap;
use std::path::Path;

/// Why a Mitsuba scene could not be imported.
pub type MitsubaError = SceneFileError;

/// An imported scene and the render settings the file asks for.
#[derive(Clone, Debug)]
pub struct MitsubaScene {
    pub scene: Scene,
    /// The film's reconstruction filter.
    pub filter: Filter,
    /// The integrator's `max_depth` (None: not given or infinite).
    pub max_depth: Option<u32>,
    /// The sampler's `sample_count`.
    pub spp: Option<u32>,
    /// Where the mapping onto radiant's models is approximate.
    pub warnings: Vec<String>,
}

/// Top-level elements this importer knows.
const TOP_LEVEL: &str = "default, integrator, sensor, bsdf, texture, shape, emitter";

/// Loads a Mitsuba 3 scene file; mesh files are found relative to it.
pub fn load_mitsuba(path: &Path) -> Result<MitsubaScene, MitsubaError> {
    let text = crate::io::input::read_to_string(path)
        .map_err(|source| MitsubaError::Io { file: path.into(), source })?;
    parse_mitsuba(&text, path)
}

/// Parses scene text; `file` names it in errors and anchors relative paths.
pub fn parse_mitsuba(text: &str, file: &Path) -> Result<MitsubaScene, MitsubaError> {
    let doc = Document::parse(text).map_err(|e| MitsubaError::Invalid {
        file: file.into(),
        line: e.pos().row as usize,
        message: format!("XML: {e}"),
    })?;
    let mut reader = Reader { text, file, defaults: BTreeMap::new() };
    let root = doc.root_element();
    if root.tag_name().name() != "scene" {
        return Err(reader.error(root, "the root element must be <scene>"));
    }
    if let Some(version) = root.attribute("version").filter(|v| !is_version(v)) {
        return Err(
            reader.error(root, format!("version {version:?}: give MAJOR.MINOR.PATCH, e.g. \"3.0.0\""))
        );
    }
    for d in root.children().filter(|c| c.tag_name().name() == "default") {
        let (name, value) = (reader.need(d, "name")?, reader.need(d, "value")?);
        reader.defaults.entry(name).or_insert(value);
    }
    Builder::new(&reader).build(root)
}

/// A scene version as Mitsuba writes it: three dot-separated numbers.
fn is_version(text: &str) -> bool {
    let parts: Vec<&str> = text.split('.').collect();
    parts.len() == 3 && parts.iter().all(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()))
}

/// Assembles the scene from the top-level elements.
struct Builder<'r, 'a> {
    r: &'r Reader<'a>,
    mesh: Mesh,
    materials: Vec<NamedMaterial>,
    /// Index into `materials` of each `<bsdf id=...>`.
    by_id: BTreeMap<String, usize>,
    assign: Vec<usize>,
    emitters: Vec<Emitter>,
    warnings: Vec<String>,
    /// Shading normals and texture coordinates of the shapes' patches.
    attributes: VertexAttributes,
}

impl<'r, 'a> Builder<'r, 'a> {
    fn new(r: &'r Reader<'a>) -> Self {
        Builder {
            r,
            mesh: Mesh::new(),
            materials: Vec::new(),
            by_id: BTreeMap::new(),
            assign: Vec::new(),
            emitters: Vec::new(),
            warnings: Vec::new(),
            attributes: VertexAttributes::new(),
        }
    }

    fn warn(&mut self, node: Node, message: impl std::fmt::Display) {
        self.warnings.push(format!("{}:{}: {message}", self.r.file.display(), self.r.line(node)));
    }

    fn build(mut self, root: Node) -> Result<MitsubaScene, MitsubaError> {
        let (mut sensor, mut max_depth) = (None, None);
        for node in root.children().filter(Node::is_element) {
            match node.tag_name().name() {
                // Textures are read where a BSDF refers to them.
                "default" | "texture" => {}
                "integrator" => max_depth = self.integrator(node)?,
                "sensor" if sensor.is_some() => self.warn(node, "only the first sensor is used"),
                "sensor" => sensor = Some(node),
                "bsdf" => {
                    let id = self.r.need(node, "id")?;
                    let index = self.add_material(node, &id)?;
                    self.by_id.insert(id, index);
                }
                "shape" => self.shape(node)?,
                "emitter" => self.emitter(node)?,
                other => {
                    return Err(self
                        .r
                        .error(node, format!("unsupported element <{other}> (supported: {TOP_LEVEL})")));
                }
            }
        }
        let sensor = sensor.ok_or_else(|| self.r.error(root, "the scene has no <sensor>"))?;
        let (camera, filter, spp) = self.sensor(sensor)?;
        let scene = Scene::new(self.mesh, self.materials, self.assign, self.emitters, camera)
            .and_then(|s| s.with_vertex_attributes(self.attributes))
            .map_err(|e| self.r.error(root, e.to_string()))?;
        Ok(MitsubaScene { scene, filter, max_depth, spp, warnings: self.warnings })
    }

    fn add_material(&mut self, node: Node, name: &str) -> Result<usize, MitsubaError> {
        let material = self.r.bsdf(node, &mut self.warnings)?;
        self.materials.push(NamedMaterial { name: name.into(), material, spectrum: None });
        Ok(self.materials.len() - 1)
    }

    fn integrator(&mut self, node: Node) -> Result<Option<u32>, MitsubaError> {
        let kind = self.r.need(node, "type")?;
        if kind != "path" {
            self.warn(node, format!("integrator {kind:?}: radiant uses its own (--integrator)"));
        }
        let depth = self.r.float(node, "max_depth")?;
        Ok(depth.filter(|d| *d > 0.0).map(|d| d as u32))
    }

    fn sensor(&mut self, node: Node) -> Result<(Camera, Filter, Option<u32>), MitsubaError> {
        let r = self.r;
        let kind = r.need(node, "type")?;
        if kind != "perspective" {
            return Err(r.error(node, format!("unsupported sensor plugin {kind:?} (supported: perspective)")));
        }
        let fov = r
            .float(node, "fov")?
            .ok_or_else(|| r.error(node, "the perspective sensor needs `fov` (degrees)"))?;
        let axis_name = r.string(node, "fov_axis")?.unwrap_or_else(|| "x".into());
        let axis = FovAxis::from_name(&axis_name).ok_or_else(|| {
            r.error(node, format!("fov_axis {axis_name:?} unsupported (x, y, smaller, larger)"))
        })?;
        let m = r.transform(node, "to_world")?;
        let (eye, forward, up, left) = (
            m.transform_point3(Vec3::ZERO),
            m.transform_vector3(Vec3::Z),
            m.transform_vector3(Vec3::Y),
            m.transform_vector3(Vec3::X),
        );
        if left.dot(up.cross(forward)) < 0.0 {
            return Err(r.error(node, "a mirroring camera transform is not supported"));
        }
        let film = node.children().find(|c| c.tag_name().name() == "film");
        let (width, height, filter) = match film {
            Some(f) => self.film(f)?,
            None => (768, 576, Filter::default()),
        };
        let camera = Camera::new(eye, eye + forward, up, fov, axis, width, height)
            .map_err(|e| r.error(node, format!("camera: {e}")))?;
        let sampler = node.children().find(|c| c.tag_name().name() == "sampler");
        let spp = sampler.map(|s| r.count(s, "sample_count")).transpose()?.flatten();
        Ok((camera, filter, spp))
    }

    fn film(&mut self, node: Node) -> Result<(u32, u32, Filter), MitsubaError> {
        let r = self.r;
        let kind = r.need(node, "type")?;
        if kind != "hdrfilm" {
            self.warn(node, format!("film {kind:?} read as hdrfilm"));
        }
        let (w, h) = (r.count(node, "width")?.unwrap_or(768), r.count(node, "height")?.unwrap_or(576));
        let filter = match node.children().find(|c| c.tag_name().name() == "rfilter") {
            None => Filter::default(),
            Some(f) => match r.need(f, "type")?.as_str() {
                "box" => Filter::Box,
                "gaussian" => Filter::Gaussian { stddev: r.float(f, "stddev")?.unwrap_or(0.5) },
                other => {
                    self.warn(f, format!("rfilter {other:?} replaced by the gaussian (stddev 0.5)"));
                    Filter::default()
                }
            },
        };
        Ok((w, h, filter))
    }

    /// The material of a shape: a `<ref>`, a nested `<bsdf>` or Mitsuba's
    /// default (diffuse, reflectance 0.5).
    fn shape_material(&mut self, node: Node, name: &str) -> Result<usize, MitsubaError> {
        if let Some(re) = node.children().find(|c| c.tag_name().name() == "ref") {
            let id = self.r.need(re, "id")?;
            return self
                .by_id
                .get(&id)
                .copied()
                .ok_or_else(|| self.r.error(re, format!("no <bsdf id={id:?}> before this reference")));
        }
        if let Some(b) = node.children().find(|c| c.tag_name().name() == "bsdf") {
            let id = self.r.attr(b, "id")?.unwrap_or_else(|| name.to_string());
            return self.add_material(b, &id);
        }
        let default = "mitsuba-default-diffuse";
        if let Some(k) = self.materials.iter().position(|m| m.name == default) {
            return Ok(k);
        }
        let material =
            Material::lambertian(Rgb::splat(0.5)).map_err(|e| self.r.error(node, e.to_string()))?;
        self.materials.push(NamedMaterial { name: default.into(), material, spectrum: None });
        Ok(self.materials.len() - 1)
    }

    fn shape(&mut self, node: Node) -> Result<(), MitsubaError> {
        let r = self.r;
        let base = match r.attr(node, "id")?.or(r.attr(node, "name")?) {
            Some(n) => n,
            None => format!("shape{}", self.mesh.surfaces().len() + 1),
        };
        let mut name = base.clone();
        for k in 2.. {
            if !self.mesh.surfaces().iter().any(|s| s.name == name) {
                break;
            }
            name = format!("{base}#{k}");
        }
        let material = self.shape_material(node, &name)?;
        let dir = r.file.parent().unwrap_or(Path::new("."));
        let shape = r.shape_polygons(node, dir)?;
        let m = r.transform(node, "to_world")?;
        // Analytic shapes keep Mitsuba's transformed normal, which a
        // mirroring transform turns against the transformed winding.
        let reverse = r.boolean(node, "flip_normals")? != (shape.analytic && m.determinant() < 0.0);
        let surface = self.mesh.add_surface(name);
        self.assign.push(material);
        // Normals transform by the inverse transpose; `flip_normals` turns
        // them (the analytic shapes' orientation follows them already).
        let to_normal = m.inverse().transpose();
        let sign = if r.boolean(node, "flip_normals")? { -1.0 } else { 1.0 };
        for (k, mut p) in shape.polygons.into_iter().enumerate() {
            p.iter_mut().for_each(|v| *v = m.transform_point3(*v));
            let mut normals: Option<Vec<Vec3>> = shape.normals.as_ref().map(|n| {
                n[k].iter().map(|v| sign * to_normal.transform_vector3(*v).normalize_or_zero()).collect()
            });
            let mut uvs = shape.uvs.as_ref().map(|u| u[k].clone());
            if reverse {
                p.reverse();
                normals.iter_mut().for_each(|n| n.reverse());
                uvs.iter_mut().for_each(|u| u.reverse());
            }
            let first = self.mesh.patches().len();
            self.mesh.add_polygon(surface, &p).map_err(|e| r.error(node, e.to_string()))?;
            let data = FaceAttributes { normals: normals.as_deref(), uvs: uvs.as_deref() };
            if data.normals.is_some() || data.uvs.is_some() {
                self.attributes.add_face(first, &self.mesh.patches()[first..], &p, data);
            }
        }
        if let Some(e) = node.children().find(|c| c.tag_name().name() == "emitter") {
            let kind = r.need(e, "type")?;
            if kind != "area" {
                return Err(r.error(e, format!("unsupported emitter {kind:?} on a shape (supported: area)")));
            }
            let radiance = r.color(e, "radiance")?.unwrap_or(Rgb::WHITE);
            self.emitters.push(Emitter::Area { surface, radiance, spectrum: None });
        }
        Ok(())
    }

    fn emitter(&mut self, node: Node) -> Result<(), MitsubaError> {
        let r = self.r;
        let kind = r.need(node, "type")?;
        let m: DMat4 = r.transform(node, "to_world")?;
        let intensity = r.color(node, "intensity")?.unwrap_or(Rgb::WHITE);
        let emitter = match kind.as_str() {
            "point" => {
                let position = r.point(node, "position")?.unwrap_or_else(|| m.transform_point3(Vec3::ZERO));
                Emitter::Point { position, intensity }
            }
            "spot" => {
                let cutoff = r.float(node, "cutoff_angle")?.unwrap_or(20.0);
                let beam = r.float(node, "beam_width")?.unwrap_or(0.75 * cutoff);
                self.warn(node, "spot falloff: smoothstep in cosine (Mitsuba: linear in angle)");
                Emitter::Spot {
                    position: m.transform_point3(Vec3::ZERO),
                    direction: m.transform_vector3(Vec3::Z),
                    intensity,
                    cone_angle_deg: cutoff,
                    falloff_start_deg: beam.min(cutoff),
                }
            }
            other => match r.infinite_emitter(node, other)? {
                Some(e) => e,
                None => {
                    return Err(r.error(
                        node,
                        format!(
                            "unsupported emitter plugin {other:?} (supported: point, spot, {}; area inside a shape)",
                            emitters::SUPPORTED
                        ),
                    ));
                }
            },
        };
        self.emitters.push(emitter);
        Ok(())
    }
}

#[cfg(test)]
mod tests;
