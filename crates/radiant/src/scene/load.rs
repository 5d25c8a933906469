//! One entry point for every scene and mesh file, so every command (and
//! any other caller) reads the same formats the same way: [`load`] gives a
//! render [`Scene`] with the settings the file asks for and the warnings
//! its mapping raised; [`load_mesh`] gives the surfaces of a view-factor or
//! heat mesh. The format comes from the file's content and name
//! ([`super::format`]).
//!
//! Bare meshes (OBJ faces without a material, PLY, STL, `serialized`)
//! render as 0.8 grey Lambertian surfaces seen by a camera framing their
//! bounds from +z, as OBJ files always have.

use super::format::{Format, FormatError, detect_file};
use super::gltf_scene::{GltfError, load_gltf};
use super::mesh_data::{MeshData, SurfaceKey};
use super::mitsuba::{MitsubaOptions, load_mitsuba_with, parse_serialized, serialized_count};
use super::model::{NamedMaterial, Scene, SceneFileError};
use super::obj::{LoadError, LoadErrorKind, read_obj_file};
use super::obj_scene::{ObjSceneError, frame_bounds, load_obj_scene_noted};
use super::surfaces::SurfaceMode;
use crate::geom::{Mesh, NonPlanar};
use crate::material::{Material, Rgb};
use crate::render::Filter;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Albedo of bare meshes.
const GREY: f64 = 0.8;
/// Image size of a bare mesh's framing camera (pixels).
const FRAMING_SIZE: u32 = 512;

/// How to read scene files.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadOptions {
    /// Values for a Mitsuba scene's `$name` parameters (`-D name=value`
    /// on Mitsuba's command line); they override its `<default>`s.
    pub defines: Vec<(String, String)>,
    /// Refuse a Mitsuba scene with unsupported plugins or properties
    /// instead of rendering the rest.
    pub strict: bool,
    /// What to do with faces off their plane.
    pub non_planar: NonPlanar,
    /// Folders a Mitsuba scene's file names are looked for in last (as
    /// `mitsuba -a DIR`).
    pub search_paths: Vec<std::path::PathBuf>,
}

/// Render settings a scene file asks for (Mitsuba's sampler, integrator
/// and film); flags override them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderHints {
    pub spp: Option<u32>,
    pub max_depth: Option<u32>,
    pub filter: Option<Filter>,
}

/// A loaded render scene.
#[derive(Clone, Debug)]
pub struct LoadedScene {
    pub scene: Scene,
    pub format: Format,
    pub hints: RenderHints,
    /// Where the file's content was approximated, skipped or split.
    pub warnings: Vec<String>,
}

/// A loaded view-factor or heat mesh.
#[derive(Clone, Debug)]
pub struct LoadedMesh {
    pub mesh: Mesh,
    pub format: Format,
    pub warnings: Vec<String>,
}

/// Why a scene or mesh file could not be loaded.
#[derive(Debug, Error)]
pub enum SceneLoadError {
    #[error("{}: cannot read the file: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Format(#[from] FormatError),
    /// A radiant TOML or Mitsuba XML scene.
    #[error(transparent)]
    Scene(#[from] SceneFileError),
    /// A mesh file (OBJ, PLY, STL, serialized).
    #[error(transparent)]
    Mesh(#[from] LoadError),
    #[error(transparent)]
    Obj(#[from] ObjSceneError),
    #[error(transparent)]
    Gltf(#[from] GltfError),
    #[error("{}: {message}", path.display())]
    Other { path: PathBuf, message: String },
}

fn format_of(path: &Path) -> Result<Format, SceneLoadError> {
    let io = |source| SceneLoadError::Io { path: path.into(), source };
    Ok(detect_file(path).map_err(io)??)
}

/// Loads a render scene from any format radiant reads.
pub fn load(path: &Path, options: &LoadOptions) -> Result<LoadedScene, SceneLoadError> {
    let format = format_of(path)?;
    let plain = |scene, warnings| LoadedScene { scene, format, hints: RenderHints::default(), warnings };
    Ok(match format {
        Format::Toml => {
            let (scene, warnings) = super::toml_scene::load_scene_noted(path, options.non_planar)?;
            plain(scene, warnings)
        }
        Format::Mitsuba => {
            let mitsuba = MitsubaOptions {
                defines: options.defines.clone(),
                strict: options.strict,
                non_planar: options.non_planar,
                search_paths: options.search_paths.clone(),
            };
            let m = load_mitsuba_with(path, &mitsuba)?;
            let hints = RenderHints { spp: m.spp, max_depth: m.max_depth, filter: Some(m.filter) };
            LoadedScene { scene: m.scene, format, hints, warnings: m.warnings }
        }
        Format::Obj => {
            let (scene, warnings) = load_obj_scene_noted(path, None)?;
            plain(scene, warnings)
        }
        Format::Gltf => {
            let g = load_gltf(path)?;
            plain(g.scene, g.warnings)
        }
        Format::Ply | Format::Stl | Format::Serialized => {
            let (mut data, mut warnings) = read_mesh_data(path, format)?;
            data.fill_missing(SurfaceKey::Group, &stem(path));
            let (mesh, notes) =
                data.build(path, SurfaceMode::Groups, SurfaceKey::Group, options.non_planar)?;
            warnings.extend(notes.warnings(&path.display().to_string()));
            plain(grey_scene(path, mesh)?, warnings)
        }
    })
}

/// Loads the surfaces of a mesh (for view factors and heat transfer) from
/// any format radiant reads: OBJ, PLY and STL by their groups and faces
/// as `mode` says; scene files (TOML, Mitsuba, glTF) by their surfaces,
/// or one surface per patch with [`SurfaceMode::Faces`].
pub fn load_mesh(
    path: &Path,
    mode: SurfaceMode,
    options: &LoadOptions,
) -> Result<LoadedMesh, SceneLoadError> {
    let format = format_of(path)?;
    if format.is_mesh() {
        let (data, mut warnings) = read_mesh_data(path, format)?;
        let (mesh, notes) = data.build(path, mode, SurfaceKey::Group, options.non_planar)?;
        warnings.extend(notes.warnings(&path.display().to_string()));
        return Ok(LoadedMesh { mesh, format, warnings });
    }
    let LoadedScene { scene, warnings, .. } = load(path, options)?;
    let mesh = match mode {
        SurfaceMode::Groups => scene.mesh().clone(),
        SurfaceMode::Faces => one_surface_per_patch(scene.mesh()),
    };
    Ok(LoadedMesh { mesh, format, warnings })
}

/// A mesh file's data and the reader's warnings.
pub(super) struct MeshFile {
    pub(super) mesh: MeshData,
    pub(super) warnings: Vec<String>,
}

/// Reads a file of any mesh format (refusing scene formats).
pub(super) fn read_any_mesh(path: &Path) -> Result<(MeshFile, Format), SceneLoadError> {
    let format = format_of(path)?;
    if !format.is_mesh() {
        let message = format!("a {} is not a mesh file (give OBJ, PLY, STL or serialized)", format.name());
        return Err(SceneLoadError::Other { path: path.into(), message });
    }
    let (mesh, warnings) = read_mesh_data(path, format)?;
    Ok((MeshFile { mesh, warnings }, format))
}

/// The mesh data of a mesh file (all meshes of a `serialized` file, one
/// group each) and the reader's warnings.
fn read_mesh_data(path: &Path, format: Format) -> Result<(MeshData, Vec<String>), SceneLoadError> {
    let mut warnings = Vec::new();
    let data = match format {
        Format::Obj => read_obj_file(path)?.data,
        Format::Ply => super::ply::read_ply(path)?,
        Format::Stl => super::stl::read_stl(path, &mut warnings)?,
        Format::Serialized => read_all_serialized(path)?,
        other => unreachable!("{other:?} is not a mesh format"),
    };
    Ok((data, warnings))
}

/// Every mesh of a `serialized` file, mesh `k` in group `STEM@k`.
fn read_all_serialized(path: &Path) -> Result<MeshData, SceneLoadError> {
    let bytes =
        crate::io::input::read(path).map_err(|source| SceneLoadError::Io { path: path.into(), source })?;
    let invalid = |m: String| LoadError::new(path, None, LoadErrorKind::Invalid(m));
    let count = serialized_count(&bytes).map_err(invalid)?;
    let mut all = MeshData::default();
    for k in 0..count {
        let mut part = parse_serialized(&bytes, k).map_err(|m| invalid(format!("mesh {k}: {m}")))?;
        part.fill_missing(SurfaceKey::Group, &format!("{}@{k}", stem(path)));
        all.append(part);
    }
    Ok(all)
}

pub(super) fn stem(path: &Path) -> String {
    path.file_stem().map_or_else(|| "mesh".into(), |s| s.to_string_lossy().into_owned())
}

/// The mesh's surfaces, all 0.8 grey, seen by a framing camera.
fn grey_scene(path: &Path, mesh: Mesh) -> Result<Scene, SceneLoadError> {
    let other = |message: String| SceneLoadError::Other { path: path.into(), message };
    let camera = frame_bounds(&mesh, FRAMING_SIZE, FRAMING_SIZE)
        .ok_or_else(|| other("cannot frame a camera on this geometry".into()))?;
    let material = Material::lambertian(Rgb::splat(GREY)).map_err(|e| other(e.to_string()))?;
    let materials = vec![NamedMaterial { name: "default".into(), material, spectrum: None }];
    let assign = vec![0; mesh.surfaces().len()];
    Scene::new(mesh, materials, assign, Vec::new(), camera).map_err(|e| other(e.to_string()))
}

/// Every patch of `mesh` as its own surface `face<k>`.
fn one_surface_per_patch(mesh: &Mesh) -> Mesh {
    let mut out = Mesh::new();
    for (k, p) in mesh.patches().iter().enumerate() {
        let s = out.add_surface(format!("face{}", k + 1));
        out.add_polygon(s, p.polygon.vertices()).expect("a patch is a valid polygon");
    }
    out
}
