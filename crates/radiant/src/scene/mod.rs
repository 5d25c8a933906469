//! Scenes: where geometry comes from and what it is made of. Mesh files
//! (OBJ, PLY, STL, Mitsuba `serialized`), the built-in geometries of the
//! form-factor paper and the rule that turns faces and their groups into
//! named surfaces; render scenes (surfaces, materials, emitters and a
//! camera), the built-in Cornell boxes, the TOML scene format, Mitsuba 3
//! XML and glTF 2.0 import; [`load`] and [`load_mesh`] read any of them,
//! the format found by [`detect`].
//!
//! Loaders only build and check; they never solve (ARCHITECTURE.md, data
//! flow). Every error from a file names the file and the line.

mod attributes;
mod builtin;
mod cornell;
mod format;
mod gltf_scene;
mod load;
mod mesh_data;
mod mitsuba;
mod model;
mod obj;
mod obj_scene;
mod office;
mod ply;
mod pmm_rooms;
mod recipe;
mod stl;
mod surfaces;
pub(crate) mod toml_finite;
mod toml_lights;
mod toml_materials;
mod toml_scene;

pub use attributes::{FaceAttributes, VertexAttributes};
pub use builtin::{
    BUILTINS, Builtin, UnknownBuiltin, builtin_mesh, cube, geometry1, geometry1_walls, geometry2,
    parallel_plates, perpendicular_plates,
};
pub use cornell::{BUILTIN_SCENES, builtin_scene, cornell_box, cornell_box_mitsuba};
pub use format::{FORMATS, Format, FormatError, detect};
pub use gltf_scene::{GltfError, GltfScene, LUMENS_PER_WATT, load_gltf};
pub use load::{LoadOptions, LoadedMesh, LoadedScene, RenderHints, SceneLoadError, load, load_mesh};
pub use mesh_data::{Corner, Face, MeshData, Place, SurfaceKey};
pub use mitsuba::{
    MitsubaError, MitsubaOptions, MitsubaScene, load_mitsuba, load_mitsuba_with, parse_mitsuba,
    parse_serialized, read_serialized, write_serialized,
};
pub use model::{Emitter, NamedMaterial, Scene, SceneError, SceneFileError};
pub use obj::{LoadError, LoadErrorKind, load_obj, parse_obj, parse_obj_by_material};
pub use obj_scene::{ObjSceneError, frame_bounds, load_obj_scene};
pub use office::{OFFICES, office};
pub use ply::{parse_ply, read_ply};
pub use pmm_rooms::{PMM_ROOMS, pmm_recipe, pmm_room};
pub use recipe::{Part, Recipe, Shape, Spot};
pub use stl::{parse_stl, read_stl};
pub use surfaces::{FaceError, FaceNotes, MeshBuilder, SurfaceMode};
pub use toml_scene::{TomlSceneError, box_polygons, load_scene, parse_scene, write_materials, write_scene};
