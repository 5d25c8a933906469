//! Scenes: where geometry comes from and what it is made of. OBJ files, the
//! built-in geometries of the form-factor paper and the rule that turns
//! faces and their groups into named surfaces; render scenes (surfaces,
//! materials, emitters and a camera), the built-in Cornell boxes, the
//! TOML scene format, Mitsuba 3 XML and glTF 2.0 import.
//!
//! Loaders only build and check; they never solve (ARCHITECTURE.md, data
//! flow). Every error from a file names the file and the line.

mod attributes;
mod builtin;
mod cornell;
mod gltf_scene;
mod mitsuba;
mod model;
mod obj;
mod obj_scene;
mod pmm_rooms;
mod recipe;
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
pub use gltf_scene::{GltfError, GltfScene, LUMENS_PER_WATT, load_gltf};
pub use mitsuba::{MitsubaError, MitsubaScene, load_mitsuba, parse_mitsuba};
pub use model::{DEFAULT_LIGHT_RADIANCE, Emitter, NamedMaterial, Scene, SceneError, SceneFileError};
pub use obj::{
    LoadError, LoadErrorKind, load_obj, load_obj_with_attributes, parse_obj, parse_obj_by_material,
};
pub use obj_scene::{ObjSceneError, frame_bounds, load_obj_scene};
pub use pmm_rooms::{PMM_ROOMS, pmm_recipe, pmm_room};
pub use recipe::{Part, Recipe, Shape, Spot};
pub use surfaces::{FaceError, MeshBuilder, SurfaceMode};
pub use toml_scene::{TomlSceneError, box_polygons, load_scene, parse_scene, write_materials, write_scene};
