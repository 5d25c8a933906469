//! radiant's TOML scene format (docs/scene-format.md): parsed into a plain
//! description that keeps each item's position, then built into a
//! [`Scene`]; and [`write_scene`], which writes a scene back in this format.
//!
//! Parse -> describe (file:line per item) -> build -> check (pbrt-v4's
//! scene pipeline): every error names the file and the line of the item at
//! fault.

use super::model::SceneFileError;
use super::model::{Emitter, NamedMaterial, Scene};
use super::obj_scene::MtlMaterial;
use super::surfaces::FaceNotes;
use super::toml_lights::{EmitterDesc, build_emitter, emitter_desc};
use super::toml_materials::{MaterialDesc, build_material, material_desc};
use crate::geom::{Mesh, NonPlanar, Vec3};
use crate::material::{Rgb, SampledSpectrum};
use crate::render::{Camera, FovAxis};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;
use toml::Spanned;

/// Why a TOML scene could not be loaded.
pub type TomlSceneError = SceneFileError;

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct CameraDesc {
    eye: [f64; 3],
    target: [f64; 3],
    #[serde(default = "default_up")]
    up: [f64; 3],
    fov: f64,
    #[serde(default = "default_fov_axis")]
    fov_axis: String,
    width: u32,
    height: u32,
}

fn default_up() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

fn default_fov_axis() -> String {
    "y".into()
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SpectrumDesc {
    wavelengths: Vec<f64>,
    values: Vec<f64>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(untagged)]
enum ScaleDesc {
    Uniform(f64),
    PerAxis([f64; 3]),
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct ShapeDesc {
    #[serde(rename = "type")]
    kind: String,
    name: Option<String>,
    /// Empty only where `materials = "mtl"` gives every part its own.
    #[serde(default)]
    material: String,
    /// `"mtl"`: an `obj` shape takes its materials (and `Ke` emitters) from
    /// its MTL files.
    #[serde(skip_serializing_if = "Option::is_none")]
    materials: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    polygons: Option<Vec<Vec<[f64; 3]>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    corner: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    edge1: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    edge2: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    min: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    file: Option<String>,
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    flip: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    scale: Option<ScaleDesc>,
    /// `[axis_x, axis_y, axis_z, angle_deg]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    rotate: Option<[f64; 4]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    translate: Option<[f64; 3]>,
}

/// The plain description of a scene file.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct SceneDesc {
    camera: Spanned<CameraDesc>,
    #[serde(default)]
    materials: BTreeMap<String, Spanned<MaterialDesc>>,
    #[serde(default)]
    shape: Vec<Spanned<ShapeDesc>>,
    #[serde(default)]
    emitter: Vec<Spanned<EmitterDesc>>,
    /// Keyframes, read by [`crate::animation::parse_animated_scene`]; the
    /// scene itself is the rest pose, as loaded.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    animation: Vec<toml::Table>,
}

/// Turns byte offsets into `file:line` errors.
pub(super) struct Source<'a> {
    pub(super) file: &'a Path,
    text: &'a str,
}

impl Source<'_> {
    fn error(&self, offset: usize, message: impl Into<String>) -> TomlSceneError {
        let line = self.text[..offset.min(self.text.len())].matches('\n').count() + 1;
        TomlSceneError::Invalid { file: self.file.into(), line, message: message.into() }
    }

    pub(super) fn at<T>(&self, item: &Spanned<T>, message: impl Into<String>) -> TomlSceneError {
        self.error(item.span().start, message)
    }
}

/// Loads a scene file; OBJ meshes are found relative to its directory.
/// Faces off their plane are split into triangles; [`crate::scene::load`]
/// also reports them.
pub fn load_scene(path: &Path) -> Result<Scene, TomlSceneError> {
    load_scene_noted(path, NonPlanar::Split).map(|(scene, _)| scene)
}

/// [`load_scene`] with a policy for faces off their plane, and the
/// warnings about faces that were split.
pub(super) fn load_scene_noted(
    path: &Path,
    non_planar: NonPlanar,
) -> Result<(Scene, Vec<String>), TomlSceneError> {
    let text = crate::io::input::read_to_string(path)
        .map_err(|source| TomlSceneError::Io { file: path.into(), source })?;
    parse_scene_noted(&text, path, non_planar)
}

/// Parses scene text; `file` names it in errors and anchors relative paths.
pub fn parse_scene(text: &str, file: &Path) -> Result<Scene, TomlSceneError> {
    parse_scene_noted(text, file, NonPlanar::Split).map(|(scene, _)| scene)
}

fn parse_scene_noted(
    text: &str,
    file: &Path,
    non_planar: NonPlanar,
) -> Result<(Scene, Vec<String>), TomlSceneError> {
    let src = Source { file, text };
    if let Some((offset, key, value)) = super::toml_finite::first_non_finite(text) {
        return Err(src.error(offset, format!("{key} = {value}: give a finite number")));
    }
    let desc: SceneDesc = toml::from_str(text).map_err(|e| {
        let offset = e.span().map_or(0, |s| s.start);
        src.error(offset, e.message().to_string())
    })?;
    build(&desc, &src, non_planar)
}

pub(super) fn rgb(a: [f64; 3]) -> Rgb {
    Rgb::from_array(a)
}

pub(super) fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::from_array(a)
}

fn build(
    desc: &SceneDesc,
    src: &Source,
    non_planar: NonPlanar,
) -> Result<(Scene, Vec<String>), TomlSceneError> {
    let c = &desc.camera;
    let axis = FovAxis::from_name(&c.get_ref().fov_axis).ok_or_else(|| {
        src.at(c, format!("unknown fov_axis {:?} (x, y, smaller, larger)", c.get_ref().fov_axis))
    })?;
    let cd = c.get_ref();
    let camera = Camera::new(v3(cd.eye), v3(cd.target), v3(cd.up), cd.fov, axis, cd.width, cd.height)
        .map_err(|e| src.at(c, format!("camera: {e}")))?;
    let mut materials = Vec::new();
    for (name, m) in &desc.materials {
        let material =
            build_material(m.get_ref()).map_err(|e| src.at(m, format!("material {name:?}: {e}")))?;
        let spectrum = m.get_ref().spectrum.as_ref().map(build_spectrum).transpose();
        let spectrum = spectrum.map_err(|e| src.at(m, format!("material {name:?}: {e}")))?;
        materials.push(NamedMaterial { name: name.clone(), material, spectrum });
    }
    let Shapes { mesh, assign, emitters: mtl_emitters, warnings } =
        build_shapes(desc, src, &mut materials, non_planar)?;
    let dir = src.file.parent().unwrap_or(Path::new("."));
    let mut emitters =
        desc.emitter.iter().map(|e| build_emitter(e, src, &mesh, dir)).collect::<Result<Vec<_>, _>>()?;
    emitters.extend(mtl_emitters);
    let scene = Scene::new(mesh, materials, assign, emitters, camera).map_err(|e| match e {
        super::SceneError::Emitter { index, message } if index < desc.emitter.len() => {
            src.at(&desc.emitter[index], format!("emitter: {message}"))
        }
        other => src.error(0, other.to_string()),
    })?;
    Ok((scene, warnings))
}

pub(super) fn build_spectrum(s: &SpectrumDesc) -> Result<SampledSpectrum, String> {
    SampledSpectrum::new(s.wavelengths.clone(), s.values.clone()).map_err(|e| e.to_string())
}

pub(super) fn need<T: Copy>(v: Option<T>, what: &str, kind: &str) -> Result<T, String> {
    v.ok_or_else(|| format!("type {kind:?} needs `{what}`"))
}

/// Scale, then rotate (Rodrigues, about a unit axis through the origin),
/// then translate.
/// True when the shape's scale mirrors it, which turns its winding.
fn mirrors(s: &ShapeDesc) -> bool {
    matches!(s.scale, Some(ScaleDesc::Uniform(k)) if k < 0.0)
        || matches!(s.scale, Some(ScaleDesc::PerAxis(a)) if a[0] * a[1] * a[2] < 0.0)
}

fn transform(s: &ShapeDesc) -> Result<impl Fn(Vec3) -> Vec3 + use<>, String> {
    let scale = match s.scale {
        None => Vec3::ONE,
        Some(ScaleDesc::Uniform(k)) => Vec3::splat(k),
        Some(ScaleDesc::PerAxis(a)) => v3(a),
    };
    if scale.x * scale.y * scale.z == 0.0 || !scale.is_finite() {
        return Err(format!("scale {scale} must be finite and non-zero"));
    }
    let rotation = match s.rotate {
        None => glam::DQuat::IDENTITY,
        Some([x, y, z, angle]) => {
            let axis = Vec3::new(x, y, z).try_normalize().ok_or("rotation axis is zero")?;
            glam::DQuat::from_axis_angle(axis, angle.to_radians())
        }
    };
    let translate = v3(s.translate.unwrap_or([0.0; 3]));
    Ok(move |p: Vec3| rotation * (p * scale) + translate)
}

/// The six faces of the box [min, max], counter-clockwise seen from
/// outside (fronts outward).
pub fn box_polygons(min: Vec3, max: Vec3) -> Vec<Vec<Vec3>> {
    let c = |x: usize, y: usize, z: usize| Vec3::new([min.x, max.x][x], [min.y, max.y][y], [min.z, max.z][z]);
    vec![
        vec![c(0, 0, 0), c(0, 1, 0), c(1, 1, 0), c(1, 0, 0)],
        vec![c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)],
        vec![c(0, 0, 0), c(0, 0, 1), c(0, 1, 1), c(0, 1, 0)],
        vec![c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)],
        vec![c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)],
        vec![c(0, 1, 0), c(0, 1, 1), c(1, 1, 1), c(1, 1, 0)],
    ]
}

/// The path of a file the scene refers to, checked against the sandbox
/// ([`crate::io::input::resolve`]).
fn referenced(dir: &Path, file: &str) -> Result<std::path::PathBuf, String> {
    crate::io::input::resolve(dir, Path::new(file)).map_err(|e| format!("file {file:?}: {e}"))
}

/// A named part of a shape, its polygons (object space) and, for an OBJ
/// with `materials = "mtl"`, its own material.
type Part = (Option<String>, Vec<Vec<Vec3>>, Option<MtlMaterial>);

/// The shapes of a scene as one mesh: the material of each surface, the
/// area emitters MTL files define (`Ke`), and warnings (split faces,
/// missing MTL files).
struct Shapes {
    mesh: Mesh,
    assign: Vec<usize>,
    emitters: Vec<Emitter>,
    warnings: Vec<String>,
}

/// The object-space polygons of a shape, grouped into named parts (an OBJ
/// file gives one part per object/group).
fn shape_polygons(s: &ShapeDesc, dir: &Path, warnings: &mut Vec<String>) -> Result<Vec<Part>, String> {
    let k = s.kind.as_str();
    let one = |p| Ok(vec![(None, p, None)]);
    match k {
        "polygons" => one(need(s.polygons.as_ref(), "polygons", k)?
            .iter()
            .map(|p| p.iter().map(|v| v3(*v)).collect())
            .collect()),
        "rectangle" => {
            let (o, e1, e2) = (
                v3(need(s.corner, "corner", k)?),
                v3(need(s.edge1, "edge1", k)?),
                v3(need(s.edge2, "edge2", k)?),
            );
            one(vec![vec![o, o + e1, o + e1 + e2, o + e2]])
        }
        "box" => one(box_polygons(v3(need(s.min, "min", k)?), v3(need(s.max, "max", k)?))),
        "obj" => match s.materials.as_deref() {
            None => load_mesh_file(&referenced(dir, need(s.file.as_ref(), "file", k)?)?, warnings),
            Some("mtl") => load_obj_mtl(&referenced(dir, need(s.file.as_ref(), "file", k)?)?, warnings),
            Some(other) => Err(format!("materials = {other:?}: the only choice is \"mtl\"")),
        },
        "mesh" => load_mesh_file(&referenced(dir, need(s.file.as_ref(), "file", k)?)?, warnings),
        _ => Err(format!("unknown shape type {k:?} (polygons, rectangle, box, obj, mesh)")),
    }
}

/// The surfaces of a mesh file of any mesh format (OBJ, PLY, STL,
/// serialized): its groups, faces outside any group in one part named
/// after the file.
fn load_mesh_file(path: &Path, warnings: &mut Vec<String>) -> Result<Vec<Part>, String> {
    let (mut file, _) = super::load::read_any_mesh(path).map_err(|e| format!("mesh file {e}"))?;
    file.mesh.fill_missing(super::SurfaceKey::Group, &super::load::stem(path));
    warnings.extend(file.warnings);
    let (mesh, notes) = file
        .mesh
        .build(path, super::SurfaceMode::Groups, super::SurfaceKey::Group, NonPlanar::Split)
        .map_err(|e| format!("mesh file {e}"))?;
    warnings.extend(notes.warnings(&path.display().to_string()));
    Ok(mesh_parts(&mesh, |_| None))
}

/// The surfaces of an OBJ file by `usemtl` material, each with its MTL
/// material (faces without one take the shape's `material`).
fn load_obj_mtl(path: &Path, warnings: &mut Vec<String>) -> Result<Vec<Part>, String> {
    let obj = super::obj_scene::load_obj_mtl(path).map_err(|e| format!("mesh file {e}"))?;
    warnings.extend(obj.warnings);
    Ok(mesh_parts(&obj.mesh, |name| obj.library.get(name).cloned()))
}

fn mesh_parts(mesh: &Mesh, material: impl Fn(&str) -> Option<MtlMaterial>) -> Vec<Part> {
    let mut parts: Vec<Part> =
        mesh.surfaces().iter().map(|s| (Some(s.name.clone()), Vec::new(), material(&s.name))).collect();
    for patch in mesh.patches() {
        parts[patch.surface as usize].1.push(patch.polygon.vertices().to_vec());
    }
    parts
}

/// The shapes as one mesh ([`Shapes`]); MTL materials are appended to
/// `materials` as `SHAPE/MATERIAL`.
fn build_shapes(
    desc: &SceneDesc,
    src: &Source,
    materials: &mut Vec<NamedMaterial>,
    non_planar: NonPlanar,
) -> Result<Shapes, TomlSceneError> {
    let dir = src.file.parent().unwrap_or(Path::new("."));
    let mut out =
        Shapes { mesh: Mesh::new(), assign: Vec::new(), emitters: Vec::new(), warnings: Vec::new() };
    let mut names = std::collections::HashSet::new();
    let mut notes = FaceNotes::default();
    let by_name: HashMap<String, usize> =
        materials.iter().enumerate().map(|(k, m)| (m.name.clone(), k)).collect();
    for (k, item) in desc.shape.iter().enumerate() {
        let s = item.get_ref();
        if s.materials.is_some() && s.kind != "obj" {
            return Err(src.at(item, "`materials` is for obj shapes"));
        }
        let shape_material = || {
            if s.material.is_empty() {
                return Err(src.at(item, "the shape needs `material` (or `materials = \"mtl\"` on an obj)"));
            }
            by_name
                .get(&s.material)
                .copied()
                .ok_or_else(|| src.at(item, format!("unknown material {:?}", s.material)))
        };
        let to_world = transform(s).map_err(|e| src.at(item, e))?;
        let parts = shape_polygons(s, dir, &mut out.warnings).map_err(|e| src.at(item, e))?;
        let base = s.name.clone().unwrap_or_else(|| format!("shape{}", k + 1));
        let single = parts.len() == 1;
        // Keep fronts where they were: a mirroring scale turns the winding.
        let reverse = s.flip != mirrors(s);
        for (part, polygons, mtl) in parts {
            let name = match part {
                Some(p) if !single => format!("{base}/{p}"),
                _ => base.clone(),
            };
            let emission = mtl.as_ref().and_then(|m| m.emission);
            let material = match mtl {
                Some(m) => {
                    materials.push(NamedMaterial {
                        name: name.clone(),
                        material: m.material,
                        spectrum: None,
                    });
                    materials.len() - 1
                }
                None => shape_material()?,
            };
            if let Some(radiance) = emission {
                let surface = out.mesh.surfaces().len() as u32;
                out.emitters.push(Emitter::Area { surface, radiance, spectrum: None });
            }
            if !names.insert(name.clone()) {
                return Err(src.at(item, format!("surface name {name:?} is used twice")));
            }
            let id = out.mesh.add_surface(name);
            out.assign.push(material);
            for mut p in polygons {
                p.iter_mut().for_each(|v| *v = to_world(*v));
                if reverse {
                    p.reverse();
                }
                let shape = out.mesh.add_face(id, &p, non_planar).map_err(|e| src.at(item, e.to_string()))?;
                notes.record(shape, || format!("shape {base}"));
            }
        }
    }
    out.warnings.extend(notes.warnings(&src.file.display().to_string()));
    Ok(out)
}

fn spanned<T>(value: T) -> Spanned<T> {
    Spanned::new(0..0, value)
}

pub(super) fn spectrum_desc(s: &SampledSpectrum) -> SpectrumDesc {
    SpectrumDesc { wavelengths: s.wavelengths_nm().to_vec(), values: s.values().to_vec() }
}

/// Material blocks `[materials.NAME]` for a scene file, e.g. to paste a
/// fitted reflectance model into a scene (`radiant fit-brdf --material`).
pub fn write_materials(materials: &[NamedMaterial]) -> String {
    #[derive(Serialize)]
    struct Blocks {
        materials: BTreeMap<String, MaterialDesc>,
    }
    let blocks = Blocks { materials: materials.iter().map(|m| (m.name.clone(), material_desc(m))).collect() };
    toml::to_string(&blocks).unwrap_or_else(|e| format!("# could not write the materials: {e}\n"))
}

/// The scene in this format: one `polygons` shape per surface (its patches,
/// world space), every material and emitter. Numbers are written in their
/// shortest round-trip form, so reading the text back gives the same scene.
pub fn write_scene(scene: &Scene) -> String {
    let c = scene.camera();
    let camera = CameraDesc {
        eye: c.eye().to_array(),
        target: c.target().to_array(),
        up: c.up().to_array(),
        fov: c.fov_deg(),
        fov_axis: c.fov_axis().name().into(),
        width: c.width(),
        height: c.height(),
    };
    let mesh = scene.mesh();
    let mut polygons = vec![Vec::new(); mesh.surfaces().len()];
    for p in mesh.patches() {
        polygons[p.surface as usize].push(p.polygon.vertices().iter().map(|v| v.to_array()).collect());
    }
    let shape = mesh
        .surfaces()
        .iter()
        .zip(polygons)
        .enumerate()
        .map(|(s, (surface, polygons))| {
            spanned(ShapeDesc {
                kind: "polygons".into(),
                name: Some(surface.name.clone()),
                material: scene.material_of(s as u32).name.clone(),
                polygons: Some(polygons),
                ..Default::default()
            })
        })
        .collect();
    let desc = SceneDesc {
        camera: spanned(camera),
        materials: scene.materials().iter().map(|m| (m.name.clone(), spanned(material_desc(m)))).collect(),
        shape,
        emitter: scene.emitters().iter().map(|e| spanned(emitter_desc(e, mesh))).collect(),
        animation: Vec::new(),
    };
    toml::to_string(&desc).unwrap_or_else(|e| format!("# could not write the scene: {e}\n"))
}

#[cfg(test)]
#[path = "toml_scene_tests.rs"]
mod tests;
