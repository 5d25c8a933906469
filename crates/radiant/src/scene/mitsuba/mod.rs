//! Mitsuba 3 XML scene import, so one scene file renders in Mitsuba 3 and
//! in radiant.
//!
//! Parsed with `roxmltree` (a read-only DOM with byte positions): every
//! error and warning names the file and line. The scene's files
//! ([`document`]): `<include>`, `<path>`, `<default>`, `$name` parameters
//! (`-D name=value` through [`MitsubaOptions::defines`]); elements
//! ([`reader`]): `<ref id>` wherever an element may stand, `<alias>`,
//! scenes older than version 2 (camelCase names); sensors, films and
//! filters ([`sensor`]); shapes ([`shapes`]: `obj`, `ply`, `serialized`,
//! `rectangle`, `cube`, `disk`, `sphere`, `cylinder`, and `shapegroup`
//! with `instance`) with `to_world`, `flip_normals`, a BSDF ([`bsdf`]) and
//! an `area` emitter; `point` and `spot` emitters and those at infinity
//! ([`emitters`]: `constant`, `envmap`, `directional`). The `path`
//! integrator's `max_depth` and the sampler's `sample_count` are returned
//! as hints.
//!
//! Anything radiant cannot render (other shape, emitter or BSDF plugins,
//! media) is named with its file and line in a warning and left out, the
//! rest rendered (an unknown BSDF becomes Mitsuba's default diffuse 0.5);
//! [`MitsubaOptions::strict`] makes each of those an error. A scene
//! without a sensor is seen by a camera framing its bounds (warned).
//!
//! A spot light's falloff is linear in angle in Mitsuba and a smoothstep in
//! the cosine in radiant (same cone and full-intensity widths; warning).

mod bsdf;
mod document;
mod emitters;
mod reader;
mod sensor;
mod serialized;
mod shapes;
mod textures;

pub use serialized::{parse_serialized, read_serialized, serialized_count, write_serialized};

use super::attributes::VertexAttributes;
use super::model::SceneFileError;
use super::model::{Emitter, NamedMaterial, Scene};
use super::surfaces::FaceNotes;
use crate::geom::{Mesh, NonPlanar, Vec3};
use crate::material::{Material, Rgb};
use crate::render::Filter;
use document::{Params, Source};
use glam::DMat4;
use reader::Reader;
use roxmltree::{Node, NodeId};
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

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
    /// Where the mapping onto radiant's models is approximate, and what
    /// was left out.
    pub warnings: Vec<String>,
}

/// How to read a Mitsuba scene.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MitsubaOptions {
    /// Parameter values, as `mitsuba -D name=value`: they win over the
    /// scene's `<default>`s.
    pub defines: Vec<(String, String)>,
    /// Refuse the scene instead of leaving out what radiant cannot render.
    pub strict: bool,
    /// What to do with mesh faces off their plane.
    pub non_planar: NonPlanar,
    /// Folders searched last for the files a scene names, as `mitsuba -a
    /// DIR` (after the referring file's folder, the `<path>`s and the
    /// scene's folder).
    pub search_paths: Vec<PathBuf>,
}

/// Top-level elements this importer knows.
const TOP_LEVEL: &str = "default, path, include, alias, integrator, sensor, bsdf, texture, shape, emitter";

/// Loads a Mitsuba 3 scene file; mesh and included files are found
/// relative to it.
pub fn load_mitsuba(path: &Path) -> Result<MitsubaScene, MitsubaError> {
    load_mitsuba_with(path, &MitsubaOptions::default())
}

/// [`load_mitsuba`] with parameters and a policy for what radiant cannot
/// render.
pub fn load_mitsuba_with(path: &Path, options: &MitsubaOptions) -> Result<MitsubaScene, MitsubaError> {
    let text = crate::io::input::read_to_string(path)
        .map_err(|source| MitsubaError::Io { file: path.into(), source })?;
    import(text, path, options)
}

/// Parses scene text; `file` names it in errors and anchors relative paths.
pub fn parse_mitsuba(text: &str, file: &Path) -> Result<MitsubaScene, MitsubaError> {
    import(text.to_owned(), file, &MitsubaOptions::default())
}

fn import(text: String, file: &Path, options: &MitsubaOptions) -> Result<MitsubaScene, MitsubaError> {
    let mut params: Params = options.defines.iter().cloned().collect();
    let (sources, resolver) = document::read_sources(file, text, &mut params, &options.search_paths)?;
    let docs =
        sources.iter().map(|s: &Source| document::parse(&s.text, &s.file)).collect::<Result<Vec<_>, _>>()?;
    let reader = Reader::new(&sources, &docs, params, resolver, options.strict)?;
    let root = docs[0].root_element();
    if !root.has_tag_name("scene") {
        return Err(reader.error(root, "the root element must be <scene>"));
    }
    if let Some(version) = root.attribute("version").filter(|v| !is_version(v)) {
        return Err(
            reader.error(root, format!("version {version:?}: give MAJOR.MINOR.PATCH, e.g. \"3.0.0\""))
        );
    }
    Builder::new(&reader, options).build(root)
}

/// A scene version as Mitsuba writes it: three dot-separated numbers.
fn is_version(text: &str) -> bool {
    let parts: Vec<&str> = text.split('.').collect();
    parts.len() == 3 && parts.iter().all(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()))
}

/// Assembles the scene from the top-level elements.
struct Builder<'r, 'a> {
    r: &'r Reader<'a>,
    options: &'r MitsubaOptions,
    mesh: Mesh,
    materials: Vec<NamedMaterial>,
    /// Index into `materials` of each `<bsdf>` element mapped so far.
    mapped: HashMap<(usize, NodeId), usize>,
    assign: Vec<usize>,
    emitters: Vec<Emitter>,
    names: HashSet<String>,
    faces: FaceNotes,
    warnings: Vec<String>,
    /// Shading normals and texture coordinates of the shapes' patches.
    attributes: VertexAttributes,
}

impl<'r, 'a> Builder<'r, 'a> {
    fn new(r: &'r Reader<'a>, options: &'r MitsubaOptions) -> Self {
        Builder {
            r,
            options,
            mesh: Mesh::new(),
            materials: Vec::new(),
            mapped: HashMap::new(),
            assign: Vec::new(),
            emitters: Vec::new(),
            names: HashSet::new(),
            faces: FaceNotes::default(),
            warnings: Vec::new(),
            attributes: VertexAttributes::new(),
        }
    }

    fn warn(&mut self, node: Node, message: impl std::fmt::Display) {
        self.warnings.push(format!("{}: {message}", self.r.place(node)));
    }

    /// Something radiant cannot render: left out with a warning, or an
    /// error when strict.
    fn unsupported(&mut self, node: Node, what: impl std::fmt::Display) -> Result<(), MitsubaError> {
        if self.options.strict {
            return Err(self.r.error(node, format!("{what} (refused by --strict)")));
        }
        self.warn(node, format!("{what}; left out"));
        Ok(())
    }

    fn build(mut self, root: Node<'a, 'a>) -> Result<MitsubaScene, MitsubaError> {
        let (mut sensor, mut max_depth) = (None, None);
        for node in self.r.elements(root) {
            match node.tag_name().name() {
                // Textures are read where a BSDF refers to them.
                "default" | "path" | "alias" | "texture" | "spectrum" => {}
                "integrator" => max_depth = self.integrator(node)?,
                "sensor" if sensor.is_some() => self.warn(node, "only the first sensor is used"),
                "sensor" => sensor = Some(node),
                "bsdf" => drop(self.material(node, None)?),
                "shape" => self.shape(node, DMat4::IDENTITY)?,
                "emitter" => self.emitter(node)?,
                "ref" => self.unsupported(node, "a top-level <ref>")?,
                other => self.unsupported(node, format!("element <{other}> (known: {TOP_LEVEL})"))?,
            }
        }
        let view = match sensor {
            Some(s) => self.r.sensor(s, &mut self.warnings)?,
            None => self.default_view(root)?,
        };
        self.warnings.extend(self.r.take_notes());
        self.warnings.extend(self.faces.warnings(&self.r.file.display().to_string()));
        let scene = Scene::new(self.mesh, self.materials, self.assign, self.emitters, view.camera)
            .and_then(|s| s.with_vertex_attributes(self.attributes))
            .map_err(|e| self.r.error(root, e.to_string()))?;
        Ok(MitsubaScene { scene, filter: view.filter, max_depth, spp: view.spp, warnings: self.warnings })
    }

    /// Without a sensor: a camera framing the bounds from +z.
    fn default_view(&mut self, root: Node) -> Result<sensor::View, MitsubaError> {
        self.warn(root, "the scene has no <sensor>: a camera frames its bounds from +z");
        let camera = super::frame_bounds(&self.mesh, 768, 576)
            .ok_or_else(|| self.r.error(root, "the scene has no <sensor> and no geometry to frame"))?;
        Ok(sensor::View { camera, filter: Filter::default(), spp: None })
    }

    fn integrator(&mut self, node: Node<'a, 'a>) -> Result<Option<u32>, MitsubaError> {
        let kind = self.r.need(node, "type")?;
        if kind != "path" {
            self.warn(node, format!("integrator {kind:?}: radiant uses its own (--integrator)"));
        }
        let depth = self.r.float(node, "max_depth")?;
        Ok(depth.filter(|d| *d > 0.0).map(|d| d as u32))
    }

    /// The material of a `<bsdf>` (mapped once however often it is
    /// referenced), named by its id, else `name`, else its place.
    fn material(&mut self, node: Node<'a, 'a>, name: Option<&str>) -> Result<usize, MitsubaError> {
        let key = (self.r.doc_of(node), node.id());
        if let Some(&k) = self.mapped.get(&key) {
            return Ok(k);
        }
        let kind = self.r.need(node, "type")?;
        let material = match bsdf::SUPPORTED.split(", ").any(|k| k == kind) {
            true => self.r.bsdf(node, &mut self.warnings)?,
            false => {
                let what =
                    format!("bsdf plugin {kind:?} (supported: {}) mapped to diffuse 0.5", bsdf::SUPPORTED);
                self.unsupported(node, what)?;
                default_diffuse()
            }
        };
        let name = self.r.attr(node, "id")?.or(name.map(str::to_owned)).unwrap_or_else(|| self.r.place(node));
        self.materials.push(NamedMaterial { name, material, spectrum: None });
        self.mapped.insert(key, self.materials.len() - 1);
        Ok(self.materials.len() - 1)
    }

    /// The material of a shape: its (referenced or nested) `<bsdf>`, or
    /// Mitsuba's default (diffuse, reflectance 0.5).
    fn shape_material(&mut self, node: Node<'a, 'a>, name: &str) -> Result<usize, MitsubaError> {
        if let Some(b) = self.r.child(node, "bsdf")? {
            return self.material(b, Some(name));
        }
        let default = "mitsuba-default-diffuse";
        if let Some(k) = self.materials.iter().position(|m| m.name == default) {
            return Ok(k);
        }
        self.materials.push(NamedMaterial {
            name: default.into(),
            material: default_diffuse(),
            spectrum: None,
        });
        Ok(self.materials.len() - 1)
    }

    /// A surface name not used yet: the shape's id (or name), else
    /// `shape<k>`, with `#k` added when taken.
    fn surface_name(&mut self, node: Node<'a, 'a>) -> Result<String, MitsubaError> {
        let base = match self.r.attr(node, "id")?.or(self.r.attr(node, "name")?) {
            Some(n) => n,
            None => format!("shape{}", self.mesh.surfaces().len() + 1),
        };
        let mut name = base.clone();
        let mut k = 2;
        while !self.names.insert(name.clone()) {
            name = format!("{base}#{k}");
            k += 1;
        }
        Ok(name)
    }

    /// Adds a `<shape>` placed by `parent` (an instance's transform).
    fn shape(&mut self, node: Node<'a, 'a>, parent: DMat4) -> Result<(), MitsubaError> {
        let kind = self.r.need(node, "type")?;
        match kind.as_str() {
            "shapegroup" => return Ok(()),
            "instance" => return self.instance(node, parent),
            _ => {}
        }
        let Some(shape) = self.r.shape_mesh(node, &kind)? else {
            return self
                .unsupported(node, format!("shape plugin {kind:?} (supported: {})", shapes::SUPPORTED));
        };
        let m = parent * self.r.transform(node, "to_world")?;
        let mut data = shape.mesh;
        data.transform(m);
        // Analytic shapes keep Mitsuba's transformed normal, which a
        // mirroring transform turns against the transformed winding.
        if shape.analytic && m.determinant() < 0.0 {
            data.reverse_winding();
        }
        if self.r.boolean(node, "flip_normals")? {
            data.flip();
        }
        let name = self.surface_name(node)?;
        let material = self.shape_material(node, &name)?;
        let owner = format!("shape {name} at {}", self.r.place(node));
        let surface = self.mesh.add_surface(name);
        self.assign.push(material);
        data.add_to(
            &mut self.mesh,
            surface,
            self.options.non_planar,
            &mut self.faces,
            &mut self.attributes,
            &owner,
        )
        .map_err(|e| self.r.error(node, e))?;
        if self.mesh.surfaces()[surface as usize].area == 0.0 {
            return Err(self.r.error(node, "the shape has no face of non-zero area"));
        }
        if let Some(e) = self.r.child(node, "emitter")? {
            let kind = self.r.need(e, "type")?;
            if kind != "area" {
                return self.unsupported(e, format!("emitter {kind:?} on a shape (supported: area)"));
            }
            let radiance = self.r.color(e, "radiance")?.unwrap_or(Rgb::WHITE);
            self.emitters.push(Emitter::Area { surface, radiance, spectrum: None });
        }
        Ok(())
    }

    /// An `instance` of a `shapegroup`: each of the group's shapes placed
    /// by the instance's transform after its own.
    fn instance(&mut self, node: Node<'a, 'a>, parent: DMat4) -> Result<(), MitsubaError> {
        let m = parent * self.r.transform(node, "to_world")?;
        let group = self.r.resolved(node)?.into_iter().find(|c| c.attribute("type") == Some("shapegroup"));
        let group = group.ok_or_else(|| self.r.error(node, "an instance needs a <ref> to a shapegroup"))?;
        for child in self.r.elements(group).into_iter().filter(|c| c.has_tag_name("shape")) {
            self.shape(child, m)?;
        }
        Ok(())
    }

    fn emitter(&mut self, node: Node<'a, 'a>) -> Result<(), MitsubaError> {
        let r = self.r;
        let kind = r.need(node, "type")?;
        let m: DMat4 = r.transform(node, "to_world")?;
        let emitter = match kind.as_str() {
            "point" => {
                let position = r.point(node, "position")?.unwrap_or_else(|| m.transform_point3(Vec3::ZERO));
                Emitter::Point { position, intensity: r.color(node, "intensity")?.unwrap_or(Rgb::WHITE) }
            }
            "spot" => {
                let cutoff = r.float(node, "cutoff_angle")?.unwrap_or(20.0);
                let beam = r.float(node, "beam_width")?.unwrap_or(0.75 * cutoff);
                self.warn(node, "spot falloff: smoothstep in cosine (Mitsuba: linear in angle)");
                if r.prop(node, "texture")?.is_some() {
                    self.warn(node, "spot light texture ignored (uniform intensity)");
                }
                Emitter::Spot {
                    position: m.transform_point3(Vec3::ZERO),
                    direction: m.transform_vector3(Vec3::Z),
                    intensity: r.color(node, "intensity")?.unwrap_or(Rgb::WHITE),
                    cone_angle_deg: cutoff,
                    falloff_start_deg: beam.min(cutoff),
                }
            }
            other => match r.infinite_emitter(node, other)? {
                Some(e) => e,
                None => {
                    let what = format!(
                        "emitter plugin {other:?} (supported: point, spot, {}; area inside a shape)",
                        emitters::SUPPORTED
                    );
                    return self.unsupported(node, what);
                }
            },
        };
        self.emitters.push(emitter);
        Ok(())
    }
}

/// Mitsuba's default BSDF: diffuse, reflectance 0.5.
fn default_diffuse() -> Material {
    Material::lambertian(Rgb::splat(0.5)).expect("0.5 is a valid albedo")
}

#[cfg(test)]
mod tests;
