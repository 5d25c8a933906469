//! Render scenes from Wavefront OBJ + MTL: one surface per `usemtl`
//! material, the MTL read by tobj and mapped onto radiant's materials:
//!
//! - `illum 7`, or `Ni` with `d < 1` (transparent): smooth dielectric of
//!   index `Ni` (1.5 when absent);
//! - `illum 3`: ideal mirror of reflectance `Ks` (white when absent);
//! - `Ks` non-black: modified Phong with `Kd`, `Ks` and exponent `Ns`
//!   (Lafortune & Willems 1994);
//! - otherwise Lambertian of albedo `Kd` (0.8 grey when absent).
//!
//! `Ke` makes the material's surface a diffuse area emitter of radiance
//! `Ke` (W/(m² sr) per band). Faces with no material are one surface,
//! `(no material)`, 0.8 grey Lambertian. Errors name the file and the line (the `mtllib` or `usemtl`
//! statement of the OBJ; the material's statement in the MTL).

use super::attributes::VertexAttributes;
use super::mesh_data::SurfaceKey;
use super::model::{Emitter, NamedMaterial, Scene, SceneError};
use super::obj::{LoadError, read_obj_file};
use super::surfaces::SurfaceMode;
use crate::geom::{Mesh, NonPlanar, Vec3};
use crate::material::{Material, Rgb};
use crate::render::{Camera, FovAxis};
use std::collections::HashMap;
use std::io::ErrorKind;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Albedo of faces without a material and of materials without `Kd`.
const DEFAULT_ALBEDO: f64 = 0.8;
/// The surface of the faces before any `usemtl` (a name exporters do not
/// give materials; one that did would share its faces' surface).
const NO_MATERIAL: &str = "(no material)";
/// Full vertical field of view of the default camera (degrees).
const DEFAULT_FOV: f64 = 40.0;
/// Image size of the default camera (pixels).
const DEFAULT_SIZE: u32 = 512;

/// Why an OBJ scene could not be loaded.
#[derive(Debug, Error)]
pub enum ObjSceneError {
    #[error(transparent)]
    Obj(#[from] LoadError),
    /// A problem at a line of the OBJ or MTL file.
    #[error("{}:{line}: {message}", path.display())]
    At { path: PathBuf, line: usize, message: String },
    #[error(transparent)]
    Scene(#[from] SceneError),
}

fn at(path: &Path, line: usize, message: impl Into<String>) -> ObjSceneError {
    ObjSceneError::At { path: path.to_owned(), line, message: message.into() }
}

/// Loads `path` and its MTL libraries (relative to the OBJ's directory).
/// `camera` None frames the scene's bounds from +z ([`frame_bounds`]).
/// Warnings (missing MTL files or materials, split faces) are dropped;
/// [`crate::scene::load`] reports them.
pub fn load_obj_scene(path: impl AsRef<Path>, camera: Option<Camera>) -> Result<Scene, ObjSceneError> {
    load_obj_scene_noted(path.as_ref(), camera).map(|(scene, _)| scene)
}

/// [`load_obj_scene`] and its warnings.
pub(super) fn load_obj_scene_noted(
    path: &Path,
    camera: Option<Camera>,
) -> Result<(Scene, Vec<String>), ObjSceneError> {
    let ObjMtl { mesh, library, attributes, warnings } = load_obj_mtl(path)?;
    let camera = match camera {
        Some(c) => c,
        None => frame_bounds(&mesh, DEFAULT_SIZE, DEFAULT_SIZE)
            .ok_or_else(|| at(path, 1, "cannot frame a default camera on this geometry"))?,
    };
    Ok((assemble(mesh, &library, camera)?.with_vertex_attributes(attributes)?, warnings))
}

/// An OBJ's surfaces (one per `usemtl` material, named after it), its MTL
/// materials by name, its faces' shading normals and uvs, and what was
/// missing or split.
pub(super) struct ObjMtl {
    pub(super) mesh: Mesh,
    pub(super) library: HashMap<String, MtlMaterial>,
    pub(super) attributes: VertexAttributes,
    pub(super) warnings: Vec<String>,
}

/// Reads the OBJ and its MTL libraries. An MTL file that cannot be read,
/// or a `usemtl` no library defines, is a warning: those faces are grey.
pub(super) fn load_obj_mtl(path: &Path) -> Result<ObjMtl, ObjSceneError> {
    let mut file = read_obj_file(path)?;
    file.data.fill_missing(SurfaceKey::Material, NO_MATERIAL);
    file.data.flip_v();
    let (mesh, notes, attributes) =
        file.data.build_with_attributes(path, SurfaceMode::Groups, SurfaceKey::Material, NonPlanar::Split)?;
    let mut warnings = notes.warnings(&path.display().to_string());
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut library = HashMap::new();
    for (line, spec) in &file.mtllibs {
        for name in mtl_files(dir, spec) {
            let refused = |e: &std::io::Error| at(path, *line, format!("mtllib {name}: {e}"));
            let (mtl_path, mtl) = match read_mtl(path, Path::new(&name)) {
                Ok(found) => found,
                Err(e) if e.kind() == ErrorKind::PermissionDenied => return Err(refused(&e)),
                Err(e) => {
                    // Exporters sometimes write a path from elsewhere: the
                    // file beside the OBJ is taken (with a warning).
                    let file = Path::new(&name).file_name().map(Path::new).filter(|f| *f != Path::new(&name));
                    match file.map(|f| read_mtl(path, f)) {
                        Some(Ok((b, mtl))) => {
                            warnings.push(format!(
                                "{}:{line}: mtllib {name}: not found; read {} beside the OBJ",
                                path.display(),
                                b.display()
                            ));
                            (b, mtl)
                        }
                        Some(Err(e)) if e.kind() == ErrorKind::PermissionDenied => return Err(refused(&e)),
                        _ => {
                            warnings.push(format!(
                                "{}:{line}: mtllib {name}: cannot read {}: {e}; its materials are grey",
                                path.display(),
                                dir.join(&name).display()
                            ));
                            continue;
                        }
                    }
                }
            };
            library.extend(parse_mtl(&mtl, &mtl_path)?);
        }
    }
    let mut unknown = std::collections::HashSet::new();
    for (line, name) in &file.usemtls {
        if !library.contains_key(name) && unknown.insert(name) {
            warnings.push(format!(
                "{}:{line}: usemtl {name}: no such material in the material libraries; grey ({DEFAULT_ALBEDO} Lambertian)",
                path.display()
            ));
        }
    }
    Ok(ObjMtl { mesh, library, attributes, warnings })
}

/// The files an `mtllib` statement names: the whole rest of the line when
/// such a file exists (names may hold spaces), else each word.
fn mtl_files(dir: &Path, spec: &str) -> Vec<String> {
    if dir.join(spec).is_file() || !spec.contains(char::is_whitespace) {
        return vec![spec.to_owned()];
    }
    spec.split_whitespace().map(str::to_owned).collect()
}

/// The MTL file `name` an OBJ at `obj` refers to, and its text (within
/// the sandbox: [`crate::io::input::reference`]).
fn read_mtl(obj: &Path, name: &Path) -> std::io::Result<(PathBuf, String)> {
    let path = crate::io::input::reference(obj, name)?;
    let text = crate::io::input::read_to_string(&path)?;
    Ok((path, text))
}

/// A material of the MTL and its emitted radiance, if any.
#[derive(Clone, Debug)]
pub(super) struct MtlMaterial {
    pub(super) material: Material,
    /// Emitted radiance `Ke` (W/(m² sr) per band).
    pub(super) emission: Option<Rgb>,
}

/// One material per surface (by the surface's name), one emitter per
/// emissive surface.
fn assemble(
    mesh: Mesh,
    library: &HashMap<String, MtlMaterial>,
    camera: Camera,
) -> Result<Scene, ObjSceneError> {
    let grey = Material::lambertian(Rgb::splat(DEFAULT_ALBEDO)).expect("0.8 is a valid albedo");
    let mut materials = vec![NamedMaterial { name: "default".into(), material: grey, spectrum: None }];
    let mut index: HashMap<&str, usize> = HashMap::new();
    let (mut surface_materials, mut emitters) = (Vec::new(), Vec::new());
    for (s, surface) in mesh.surfaces().iter().enumerate() {
        let Some(m) = library.get(&surface.name) else {
            surface_materials.push(0);
            continue;
        };
        let k = *index.entry(surface.name.as_str()).or_insert_with(|| {
            materials.push(NamedMaterial {
                name: surface.name.clone(),
                material: m.material.clone(),
                spectrum: None,
            });
            materials.len() - 1
        });
        surface_materials.push(k);
        if let Some(radiance) = m.emission {
            emitters.push(Emitter::Area { surface: s as u32, radiance, spectrum: None });
        }
    }
    Ok(Scene::new(mesh, materials, surface_materials, emitters, camera)?)
}

/// The 1-based lines and arguments of the statements `keyword`.
fn statements(text: &str, keyword: &str) -> Vec<(usize, String)> {
    text.lines()
        .enumerate()
        .filter_map(|(k, line)| {
            let mut words = line.split_whitespace();
            (words.next() == Some(keyword)).then(|| (k + 1, words.collect::<Vec<_>>().join(" ")))
        })
        .collect()
}

/// Parses MTL text (tobj) and maps every material; `path` names the file
/// in errors.
fn parse_mtl(text: &str, path: &Path) -> Result<HashMap<String, MtlMaterial>, ObjSceneError> {
    if let Some(line) = short_colour(text) {
        return Err(at(path, line, "a colour (Ka, Kd, Ks, Ke) needs three numbers"));
    }
    let (parsed, _) = tobj::load_mtl_buf(&mut text.as_bytes())
        .map_err(|e| at(path, first_bad_line(text), format!("cannot parse the material library: {e}")))?;
    let lines: HashMap<String, usize> = statements(text, "newmtl").into_iter().map(|(l, n)| (n, l)).collect();
    parsed
        .iter()
        .map(|m| {
            let line = lines.get(&m.name).copied().unwrap_or(1);
            let mapped = map_material(m).map_err(|e| at(path, line, format!("material {}: {e}", m.name)))?;
            Ok((m.name.clone(), mapped))
        })
        .collect()
}

/// The line tobj most likely rejected: the first statement whose numbers
/// do not parse (tobj's MTL errors carry no line).
fn first_bad_line(text: &str) -> usize {
    let numeric = ["Ka", "Kd", "Ks", "Ke", "Ns", "Ni", "d", "Tr", "illum"];
    text.lines()
        .position(|line| {
            let mut words = line.split_whitespace();
            words.next().is_some_and(|w| numeric.contains(&w)) && words.any(|x| x.parse::<f64>().is_err())
        })
        .map_or(1, |k| k + 1)
}

/// The first line with a colour statement of fewer than three values:
/// tobj 4.0 panics on those (found by the fuzz test of the MTL reader).
fn short_colour(text: &str) -> Option<usize> {
    text.lines()
        .position(|line| {
            let mut words = line.split_whitespace();
            words.next().is_some_and(|w| ["Ka", "Kd", "Ks", "Ke"].contains(&w)) && words.count() < 3
        })
        .map(|k| k + 1)
}

fn rgb(c: Option<[f64; 3]>, default: f64) -> Rgb {
    c.map_or(Rgb::splat(default), |[r, g, b]| Rgb::new(r, g, b))
}

/// The MTL → radiant mapping of the module docs.
fn map_material(m: &tobj::Material) -> Result<MtlMaterial, String> {
    let kd = rgb(m.diffuse, DEFAULT_ALBEDO);
    let ks = rgb(m.specular, 0.0);
    let transparent = m.optical_density.is_some() && m.dissolve.is_some_and(|d| d < 1.0);
    let material = match m.illumination_model {
        Some(7) => Material::dielectric(m.optical_density.unwrap_or(1.5)),
        _ if transparent => Material::dielectric(m.optical_density.unwrap_or(1.5)),
        Some(3) => Material::mirror(m.specular.map_or(Rgb::WHITE, |_| ks)),
        _ if !ks.is_black() => {
            crate::material::Phong::new(kd, ks, m.shininess.unwrap_or(1.0)).map(Material::Phong)
        }
        _ => Material::lambertian(kd),
    }
    .map_err(|e| e.to_string())?;
    let emission = m.emissive.map(|c| rgb(Some(c), 0.0)).filter(|e| !e.is_black());
    if let Some(e) = emission
        && !e.to_array().iter().all(|x| x.is_finite() && *x >= 0.0)
    {
        return Err(format!("Ke {e:?}: emitted radiance must be finite and non-negative"));
    }
    Ok(MtlMaterial { material, emission })
}

/// A camera on the +z side of `mesh`'s bounds looking at their centre,
/// +y up, far enough that the bounding sphere fills the vertical field of
/// view ([`DEFAULT_FOV`]); None for empty or non-finite bounds.
pub fn frame_bounds(mesh: &Mesh, width: u32, height: u32) -> Option<Camera> {
    let b = mesh.bounds();
    let centre = 0.5 * (b.min + b.max);
    let radius = 0.5 * b.extent().length();
    let half = (0.5 * DEFAULT_FOV).to_radians();
    let distance = radius / half.sin();
    let eye = centre + Vec3::Z * distance.max(1e-9);
    Camera::new(eye, centre, Vec3::Y, DEFAULT_FOV, FovAxis::Y, width, height).ok()
}
