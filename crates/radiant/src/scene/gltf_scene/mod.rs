//! Render scenes from glTF 2.0 (`.gltf` with external or embedded buffers,
//! and `.glb`), read with the `gltf` crate.
//!
//! - Geometry: every `TRIANGLES` primitive of every mesh instanced by the
//!   default scene's node tree (the first scene when none is default),
//!   placed by the product of the node transforms (matrices and TRS) from
//!   the root down (spec 3.5.3). Lengths are metres. Skins and morph
//!   targets are ignored (the rest pose).
//! - Animations: node TRS channels as keyframed rigid motions of the
//!   surfaces, lights and camera below the keyed nodes ([`animation`]);
//!   [`GltfScene::animation`], which `radiant animate` plays.
//! - Surfaces: one per primitive instance and per distinct (base colour,
//!   emission) of its triangles, named `node/mesh/primitive` (`#k` added
//!   when textures or vertex colours split it); faces are one-sided, front
//!   counter-clockwise as in glTF (`doubleSided` is reported, not honoured).
//! - Shading: `NORMAL` gives the shading normals and the base colour
//!   texture's uv set (else the normal texture's, `TEXCOORD_0` without
//!   either) the texture coordinates,
//!   per vertex ([`VertexAttributes`]).
//! - Materials: [`pbr`]'s table. The base colour texture (sRGB) is bound
//!   to the parameter the base colour drives ([`pbr::texture_binding`])
//!   and looked up at every hit, bilinearly (nearest when the sampler's
//!   magnification filter is `NEAREST`), with the sampler's `wrapS` on
//!   both axes; emissive textures are sampled once per triangle at its uv
//!   centroid; the normal texture (linear) tilts the shading normal
//!   ([`NormalMap`](crate::material::NormalMap), tangents from the uv
//!   derivatives of each triangle); metallic-roughness and occlusion
//!   textures are not read (occlusion is baked ambient shadowing, which a
//!   renderer that traces the light does not need).
//! - Emission: emissive factor x texture x `KHR_materials_emissive_strength`
//!   (cd/m²) / 683 lm/W is a diffuse area emitter's radiance in
//!   W/(m² sr).
//! - `KHR_lights_punctual`: point and spot lights (candela / 683 lm/W =
//!   W/sr; `range` is ignored, the falloff stays inverse-square); the spot
//!   cone's `outerConeAngle` and `innerConeAngle` become radiant's cone
//!   and falloff-start angles (radiant blends by a smoothstep in the cosine,
//!   glTF by a squared linear ramp). Directional lights (lux / 683 lm/W =
//!   W/m^2, travelling along their node's -z) are radiant's directional
//!   light.
//! - Camera: the first node, in depth-first order, with a perspective
//!   camera: `yfov` is the vertical field of view, `aspectRatio` sets the
//!   width of a 512-pixel-high image (square when absent); it looks down
//!   its node's -z with +y up. Without one (or with only orthographic
//!   cameras, warned), the bounds are framed as for OBJ files.
//!
//! glTF has no lines: errors name the file and the element ("mesh 3
//! primitive 0: ...", "buffer 1: ...").

mod animation;
mod pbr;
mod primitive;

pub use pbr::LUMENS_PER_WATT;

use super::attributes::{FaceAttributes, VertexAttributes};
use super::model::{Emitter, NamedMaterial, Scene, SceneError};
use super::obj_scene::frame_bounds;
use crate::geom::{Mesh, Vec3};
use crate::material::{Bitmap, Encoding, Material};
use crate::render::{Camera, FovAxis};
use glam::DMat4;
use primitive::{Data, Triangle, read_triangles};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use thiserror::Error;

/// Image height of the scene's camera (pixels), as for OBJ scenes.
const DEFAULT_SIZE: u32 = 512;

/// Why a glTF file could not be loaded.
#[derive(Debug, Error)]
pub enum GltfError {
    /// The file as a whole (unreadable, not glTF, an inconsistent scene).
    #[error("{}: {message}", path.display())]
    File { path: PathBuf, message: String },
    /// One element of the file (a buffer, image, material, mesh primitive,
    /// light or camera).
    #[error("{}: {element}: {message}", path.display())]
    At { path: PathBuf, element: String, message: String },
}

/// A loaded glTF scene and where the mapping was approximate (skipped
/// lights, degenerate triangles, double-sided materials).
#[derive(Clone, Debug)]
pub struct GltfScene {
    pub scene: Scene,
    /// The file's node animations, relative to `scene` (its rest pose).
    pub animation: crate::animation::Animation,
    pub warnings: Vec<String>,
}

/// Loads a `.gltf` or `.glb` file and the buffers and images it refers to
/// (relative to its directory, or embedded).
pub fn load_gltf(path: impl AsRef<Path>) -> Result<GltfScene, GltfError> {
    let path = path.as_ref();
    let file = |message: String| GltfError::File { path: path.to_owned(), message };
    let bytes = crate::io::input::read(path).map_err(|e| file(format!("cannot read the file: {e}")))?;
    let invalid = |e: gltf::Error| file(format!("not a valid glTF 2.0 file: {e}"));
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice_without_validation(&bytes).map_err(invalid)?;
    // The gltf crate's validation indexes the accessors of POSITION without
    // a bounds check: check the indices first, then validate.
    check_accessor_indices(document.as_json()).map_err(file)?;
    let document = gltf::Document::from_json(document.into_json()).map_err(invalid)?;
    let at = |(element, message): ElementError| GltfError::At { path: path.to_owned(), element, message };
    let buffers = read_buffers(&document, path, blob).map_err(at)?;
    let images = read_images(&document, path, &buffers).map_err(at)?;
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next())
        .ok_or_else(|| file("the file has no scene".into()))?;
    let mut builder = Builder::default();
    builder.walk(&scene, document.nodes().len(), &Data { buffers: &buffers, images: &images }).map_err(at)?;
    let (animation, warnings) =
        animation::read_animation(&document, &buffers, &builder.placed).map_err(at)?;
    builder.warnings.extend(warnings);
    let mut loaded = builder.finish(path)?;
    loaded.animation = animation;
    Ok(loaded)
}

/// An error's glTF element and message.
type ElementError = (String, String);

/// Refuses what the gltf crate would panic on: a primitive whose
/// attributes or indices name an accessor the file does not have, and an
/// image with neither a URI nor a buffer view (with its MIME type).
fn check_accessor_indices(root: &gltf::json::Root) -> Result<(), String> {
    for (k, image) in root.images.iter().enumerate() {
        match (&image.buffer_view, &image.uri, &image.mime_type) {
            (Some(_), _, None) => {
                return Err(format!("image {k}: an image in a buffer view needs a mimeType"));
            }
            (None, None, _) => return Err(format!("image {k} has neither a uri nor a bufferView")),
            _ => {}
        }
    }
    let n = root.accessors.len();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (k, primitive) in mesh.primitives.iter().enumerate() {
            let label = |name: &gltf::json::validation::Checked<gltf::json::mesh::Semantic>| match name {
                gltf::json::validation::Checked::Valid(semantic) => semantic.to_string(),
                gltf::json::validation::Checked::Invalid => "an attribute".to_string(),
            };
            let attributes = primitive.attributes.iter().map(|(name, i)| (label(name), i.value()));
            let indices = primitive.indices.iter().map(|i| ("indices".to_string(), i.value()));
            if let Some((name, i)) = attributes.chain(indices).find(|(_, i)| *i >= n) {
                return Err(format!(
                    "mesh {m} primitive {k}: {name} refers to accessor {i}, but the file has {n} accessors"
                ));
            }
        }
    }
    Ok(())
}

/// The bytes a URI names: a `data:` URI decoded, anything else read as a
/// file (percent-decoded, relative to the glTF file unless a `file:` URI)
/// through [`crate::io::input`], so the read is bounded and the sandbox
/// holds. Other schemes (http, ...) are refused.
fn read_uri(uri: &str, gltf_file: &Path) -> Result<Vec<u8>, String> {
    if uri.starts_with("data:") {
        let data = gltf::buffer::Data::from_source(gltf::buffer::Source::Uri(uri), None)
            .map_err(|e| format!("cannot decode the data uri: {e}"))?;
        return Ok(data.0);
    }
    let path = match uri.strip_prefix("file://").or_else(|| uri.strip_prefix("file:")) {
        Some(path) => path,
        None if uri.contains(':') => {
            return Err(format!("uri {uri:?}: only relative, file: and data: URIs are read"));
        }
        None => uri,
    };
    let decoded = percent_decode(path)?;
    let path = crate::io::input::reference(gltf_file, Path::new(&decoded))
        .map_err(|e| format!("uri {uri:?}: {e}"))?;
    crate::io::input::read(&path).map_err(|e| format!("cannot read {uri:?}: {e}"))
}

/// A percent-decoded URI path; it must decode to UTF-8.
fn percent_decode(uri: &str) -> Result<String, String> {
    let (bytes, mut decoded, mut k) = (uri.as_bytes(), Vec::with_capacity(uri.len()), 0);
    while k < bytes.len() {
        let hex = bytes.get(k + 1..k + 3).and_then(|h| std::str::from_utf8(h).ok());
        match (bytes[k], hex.and_then(|h| u8::from_str_radix(h, 16).ok())) {
            (b'%', Some(byte)) => (decoded.push(byte), k += 3),
            (byte, _) => (decoded.push(byte), k += 1),
        };
    }
    String::from_utf8(decoded).map_err(|_| format!("uri {uri:?} does not decode to UTF-8"))
}

/// Every buffer's bytes, checked to be at least its declared length.
fn read_buffers(
    document: &gltf::Document,
    file: &Path,
    mut blob: Option<Vec<u8>>,
) -> Result<Vec<gltf::buffer::Data>, ElementError> {
    document
        .buffers()
        .map(|buffer| {
            let element = || format!("buffer {}", buffer.index());
            let data = match buffer.source() {
                gltf::buffer::Source::Uri(uri) => {
                    gltf::buffer::Data(read_uri(uri, file).map_err(|e| (element(), e))?)
                }
                source => gltf::buffer::Data::from_source_and_blob(source, None, &mut blob)
                    .map_err(|e| (element(), format!("cannot read the buffer: {e}")))?,
            };
            if data.len() < buffer.length() {
                let message = format!("{} bytes, but the file declares {}", data.len(), buffer.length());
                return Err((element(), message));
            }
            Ok(data)
        })
        .collect()
}

/// The decoded images of every base colour, emissive and normal texture,
/// by image index and encoding (colours sRGB, normals linear); other
/// images (metallic-roughness, occlusion) are never decoded.
fn read_images(
    document: &gltf::Document,
    file: &Path,
    buffers: &[gltf::buffer::Data],
) -> Result<HashMap<(usize, Encoding), Arc<Bitmap>>, ElementError> {
    let mut images = HashMap::new();
    for material in document.materials() {
        let colours = [material.pbr_metallic_roughness().base_color_texture(), material.emissive_texture()];
        let colours = colours.into_iter().flatten().map(|info| (info.texture(), Encoding::ByFormat));
        let normals = material.normal_texture().map(|info| (info.texture(), Encoding::Linear));
        for (image, encoding) in colours.chain(normals).map(|(t, e)| (t.source(), e)) {
            if let std::collections::hash_map::Entry::Vacant(slot) = images.entry((image.index(), encoding)) {
                let element = format!("image {}", image.index());
                let bytes = image_bytes(&image, file, buffers).map_err(|e| (element.clone(), e))?;
                let bitmap = Bitmap::decode(&bytes, encoding, element.clone()).map_err(|e| (element, e))?;
                slot.insert(Arc::new(bitmap));
            }
        }
    }
    Ok(images)
}

/// The encoded bytes of an image, from its buffer view or its URI.
fn image_bytes(image: &gltf::Image, file: &Path, buffers: &[gltf::buffer::Data]) -> Result<Vec<u8>, String> {
    match image.source() {
        gltf::image::Source::View { view, .. } => buffers
            .get(view.buffer().index())
            .and_then(|b| b.0.get(view.offset()..view.offset() + view.length()))
            .map(<[u8]>::to_vec)
            .ok_or_else(|| format!("buffer view {} lies outside its buffer", view.index())),
        gltf::image::Source::Uri { uri, .. } => read_uri(uri, file),
    }
}

/// The scene as it is gathered from the node tree.
#[derive(Default)]
struct Builder {
    mesh: Mesh,
    materials: Vec<NamedMaterial>,
    /// The material of each (glTF material, base colour bits).
    material_index: HashMap<(Option<usize>, [u64; 3]), usize>,
    surface_materials: Vec<usize>,
    emitters: Vec<Emitter>,
    /// The glTF element each emitter came from.
    emitter_elements: Vec<String>,
    camera: Option<Result<Camera, ElementError>>,
    double_sided: Vec<usize>,
    attributes: VertexAttributes,
    warnings: Vec<String>,
    /// Where each node put its surfaces, lights and camera (for animations).
    placed: animation::Placed,
}

/// The local transform of a node (column-major matrix or TRS).
fn local_transform(node: &gltf::Node) -> DMat4 {
    DMat4::from_cols_array_2d(&node.transform().matrix().map(|c| c.map(f64::from)))
}

fn name_or(name: Option<&str>, what: &str, index: usize) -> String {
    name.map_or_else(|| format!("{what} {index}"), str::to_owned)
}

impl Builder {
    /// Visits the nodes depth first, each with its world transform.
    fn walk(&mut self, scene: &gltf::Scene, nodes: usize, data: &Data) -> Result<(), ElementError> {
        let mut seen = vec![false; nodes];
        self.placed.parents = vec![None; nodes];
        self.placed.locals = vec![DMat4::IDENTITY; nodes];
        let mut stack: Vec<(gltf::Node, DMat4, Option<usize>)> =
            scene.nodes().map(|n| (n, DMat4::IDENTITY, None)).collect();
        stack.reverse();
        while let Some((node, parent, parent_index)) = stack.pop() {
            let element = || format!("node {}", node.index());
            if std::mem::replace(&mut seen[node.index()], true) {
                return Err((element(), "appears twice in the node tree (glTF nodes form a tree)".into()));
            }
            self.placed.parents[node.index()] = parent_index;
            self.placed.locals[node.index()] = local_transform(&node);
            let world = parent * local_transform(&node);
            if let Some(mesh) = node.mesh() {
                self.add_mesh(&node, &mesh, world, data)?;
            }
            if let Some(light) = node.light() {
                self.add_light(&node, &light, world);
            }
            if let Some(camera) = node.camera() {
                self.add_camera(&node, &camera, world);
            }
            let index = Some(node.index());
            stack.extend(node.children().collect::<Vec<_>>().into_iter().rev().map(|c| (c, world, index)));
        }
        self.placed.in_scene = seen;
        Ok(())
    }

    fn add_mesh(
        &mut self,
        node: &gltf::Node,
        mesh: &gltf::Mesh,
        world: DMat4,
        data: &Data,
    ) -> Result<(), ElementError> {
        let node_name = name_or(node.name(), "node", node.index());
        let mesh_name = name_or(mesh.name(), "mesh", mesh.index());
        let first_surface = self.mesh.surfaces().len();
        for primitive in mesh.primitives() {
            let element = format!("mesh {} primitive {}", mesh.index(), primitive.index());
            let read = read_triangles(&primitive, world, data).map_err(|e| (element.clone(), e))?;
            if read.degenerate > 0 {
                let n = read.degenerate;
                self.warnings
                    .push(format!("{element} (node {}): skipped {n} zero-area triangles", node.index()));
            }
            let name = format!("{node_name}/{mesh_name}/{}", primitive.index());
            self.add_surfaces(&name, &primitive.material(), &read.triangles, data)?;
        }
        let surfaces =
            (first_surface..self.mesh.surfaces().len()).map(|s| s as crate::geom::SurfaceId).collect();
        self.placed.surfaces.push((node.index(), surfaces));
        Ok(())
    }

    /// One surface per distinct (base colour, emission) of `triangles`.
    fn add_surfaces(
        &mut self,
        name: &str,
        material: &gltf::Material,
        triangles: &[Triangle],
        data: &Data,
    ) -> Result<(), ElementError> {
        let bits = |t: &Triangle| {
            [t.base_colour.to_array(), t.emission.to_array()]
                .concat()
                .into_iter()
                .map(f64::to_bits)
                .collect::<Vec<_>>()
        };
        let mut groups: Vec<(Vec<u64>, Vec<&Triangle>)> = Vec::new();
        for t in triangles {
            match groups.iter_mut().find(|(key, _)| *key == bits(t)) {
                Some((_, members)) => members.push(t),
                None => groups.push((bits(t), vec![t])),
            }
        }
        if material.double_sided() {
            self.double_sided.extend(material.index());
        }
        for (g, (_, members)) in groups.iter().enumerate() {
            let surface_name = if groups.len() > 1 { format!("{name}#{g}") } else { name.to_owned() };
            let s = self.mesh.add_surface(surface_name);
            for t in members {
                let first = self.mesh.patches().len();
                self.mesh.add_polygon(s, &t.vertices).map_err(|e| (name.to_owned(), e.to_string()))?;
                if t.normals.is_some() || t.uvs.is_some() {
                    let normals = t.normals.as_ref().map(|n| &n[..]);
                    let uvs = t.uvs.as_ref().map(|u| &u[..]);
                    let patches = &self.mesh.patches()[first..];
                    self.attributes.add_face(first, patches, &t.vertices, FaceAttributes { normals, uvs });
                }
            }
            let k = self.material_for(material, members[0].base_colour, data)?;
            self.surface_materials.push(k);
            let radiance = pbr::radiance_from_nits(members[0].emission);
            if !radiance.is_black() {
                self.emitters.push(Emitter::Area { surface: s, radiance, spectrum: None });
                self.emitter_elements.push(format!("material {}", material_element(material)));
            }
        }
        Ok(())
    }

    /// The radiant material of `material` with this base colour, shared by
    /// every surface that has both.
    fn material_for(
        &mut self,
        material: &gltf::Material,
        base_colour: crate::material::Rgb,
        data: &Data,
    ) -> Result<usize, ElementError> {
        let key = (material.index(), base_colour.to_array().map(f64::to_bits));
        if let Some(&k) = self.material_index.get(&key) {
            return Ok(k);
        }
        let pbr = material.pbr_metallic_roughness();
        let params = pbr::Pbr {
            base_colour,
            metallic: f64::from(pbr.metallic_factor()),
            roughness: f64::from(pbr.roughness_factor()),
            transmission: material.transmission().map_or(0.0, |t| f64::from(t.transmission_factor())),
            ior: material.ior().map(f64::from),
        };
        let element = format!("material {}", material_element(material));
        let mut mapped = pbr::map_pbr(&params).map_err(|e| (element.clone(), e.to_string()))?;
        if let Some((param, scale)) = pbr::texture_binding(&params) {
            let texture = primitive::base_texture(material, data, base_colour * scale)
                .map_err(|e| (element.clone(), e))?;
            if let Some(texture) = texture {
                mapped = Material::textured(mapped, vec![(param, texture)])
                    .map_err(|e| (element.clone(), e.to_string()))?;
            }
        }
        if let Some(map) = primitive::normal_map(material, data).map_err(|e| (element, e))? {
            mapped = Material::normal_mapped(mapped, map);
        }
        let base = material.name().map_or_else(|| material_element(material), str::to_owned);
        let name = (0..)
            .map(|n| if n == 0 { base.clone() } else { format!("{base}#{n}") })
            .find(|n| self.materials.iter().all(|m| m.name != *n))
            .unwrap_or(base);
        self.materials.push(NamedMaterial { name, material: mapped, spectrum: None });
        self.material_index.insert(key, self.materials.len() - 1);
        Ok(self.materials.len() - 1)
    }

    fn add_light(&mut self, node: &gltf::Node, light: &gltf::khr_lights_punctual::Light, world: DMat4) {
        use gltf::khr_lights_punctual::Kind;
        let element = format!("light {} (node {})", light.index(), node.index());
        let position = world.transform_point3(Vec3::ZERO);
        let direction = world.transform_vector3(-Vec3::Z).normalize_or_zero();
        let intensity = pbr::intensity_from_candela(light.color(), light.intensity());
        let emitter = match light.kind() {
            Kind::Point => Emitter::Point { position, intensity },
            Kind::Spot { inner_cone_angle, outer_cone_angle } => Emitter::Spot {
                position,
                direction,
                intensity,
                cone_angle_deg: f64::from(outer_cone_angle).to_degrees(),
                falloff_start_deg: f64::from(inner_cone_angle).to_degrees(),
            },
            // Illuminance in lux (lm/m^2) over 683 lm/W: the irradiance
            // (W/m^2) on a surface facing the light; it travels along -z.
            Kind::Directional => Emitter::Directional { direction, irradiance: intensity },
        };
        match emitter {
            Emitter::Directional { .. } => self.placed.directional.push(node.index()),
            _ => self.placed.lights.push((node.index(), self.emitters.len())),
        }
        self.emitters.push(emitter);
        self.emitter_elements.push(element);
    }

    /// Keeps the first perspective camera.
    fn add_camera(&mut self, node: &gltf::Node, camera: &gltf::Camera, world: DMat4) {
        if self.camera.is_some() {
            return;
        }
        let element = format!("camera {} (node {})", camera.index(), node.index());
        let gltf::camera::Projection::Perspective(p) = camera.projection() else {
            self.warnings.push(format!("{element}: orthographic cameras are not supported; skipped"));
            return;
        };
        let eye = world.transform_point3(Vec3::ZERO);
        let forward = world.transform_vector3(-Vec3::Z).normalize_or_zero();
        let up = world.transform_vector3(Vec3::Y);
        let camera = camera_size(p.aspect_ratio()).and_then(|(width, height)| {
            let fov = f64::from(p.yfov()).to_degrees();
            Camera::new(eye, eye + forward, up, fov, FovAxis::Y, width, height).map_err(|e| e.to_string())
        });
        self.camera = Some(camera.map_err(|e| (element, e)));
        self.placed.camera = Some(node.index());
    }

    /// Checks and builds the scene.
    fn finish(mut self, path: &Path) -> Result<GltfScene, GltfError> {
        let at = |(element, message): ElementError| GltfError::At { path: path.to_owned(), element, message };
        let file = |message: String| GltfError::File { path: path.to_owned(), message };
        if self.mesh.patches().is_empty() {
            return Err(file("the scene has no triangles".into()));
        }
        let camera = match self.camera.take() {
            Some(camera) => camera.map_err(at)?,
            None => frame_bounds(&self.mesh, DEFAULT_SIZE, DEFAULT_SIZE)
                .ok_or_else(|| file("cannot frame a default camera on this geometry".into()))?,
        };
        if !self.double_sided.is_empty() {
            self.double_sided.sort_unstable();
            self.double_sided.dedup();
            self.warnings.push(format!(
                "materials {:?} are double-sided; radiant's surfaces are one-sided (front counter-clockwise)",
                self.double_sided
            ));
        }
        let elements = self.emitter_elements;
        let scene = Scene::new(self.mesh, self.materials, self.surface_materials, self.emitters, camera)
            .and_then(|scene| scene.with_vertex_attributes(self.attributes))
            .map_err(|e| match e {
                SceneError::Emitter { index, message } => at((elements[index].clone(), message)),
                e => file(e.to_string()),
            })?;
        Ok(GltfScene { scene, animation: Default::default(), warnings: self.warnings })
    }
}

/// "default material" or "k (name)".
fn material_element(material: &gltf::Material) -> String {
    match (material.index(), material.name()) {
        (None, _) => "default".into(),
        (Some(k), Some(name)) => format!("{k} ({name})"),
        (Some(k), None) => k.to_string(),
    }
}

/// Image size for a glTF aspect ratio (width / height; square when
/// absent) at [`DEFAULT_SIZE`] pixels high.
fn camera_size(aspect: Option<f32>) -> Result<(u32, u32), String> {
    let aspect = aspect.map_or(1.0, f64::from);
    if !(aspect.is_finite() && aspect > 0.0 && aspect < 1e4) {
        return Err(format!("aspect ratio {aspect} must be finite and > 0"));
    }
    Ok(((aspect * f64::from(DEFAULT_SIZE)).round().max(1.0) as u32, DEFAULT_SIZE))
}
