//! Geometry: vectors, planar one-sided polygons, meshes of surfaces and
//! patches, and their subdivision.
//!
//! Coordinates are `f64` in the scene's length unit (metres for heat
//! transfer). A polygon's front side is the one from which its vertices run
//! counter-clockwise (the OBJ convention); a polygon emits and receives on
//! its front side only.

mod bounds;
mod mesh;
mod polygon;
mod triangulate;

pub use bounds::Aabb;
pub use glam::DVec3 as Vec3;
pub use mesh::{FaceShape, Mesh, MeshError, NonPlanar, Patch, Subdivision, Surface, SurfaceId};
pub use polygon::{MAX_VERTICES, Polygon, PolygonError};
pub use triangulate::{PLANARITY_TOLERANCE, ear_clip, is_convex, newell, non_planarity};
