//! Meshes: named surfaces made of planar polygons, and patches.
//!
//! A *surface* is what a user names and gets results for (an OBJ group, a
//! wall). A *patch* is one polygon of the mesh, the unit the solvers work
//! with; subdividing a mesh makes more, smaller patches and keeps the
//! surfaces. Surface results are area-weighted sums of patch results.

use super::triangulate::{DEGENERACY_TOLERANCE, PLANARITY_TOLERANCE, diameter, ear_clip, is_convex, newell};
use super::{Aabb, Polygon, PolygonError, Vec3};
use thiserror::Error;

/// Index of a surface in its [`Mesh`].
pub type SurfaceId = u32;

/// A named surface; its area is the sum of its patches' areas.
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    pub name: String,
    /// Total area (length unit squared).
    pub area: f64,
}

/// One polygon of a mesh with its precomputed measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Patch {
    pub polygon: Polygon,
    pub surface: SurfaceId,
    /// Area (length unit squared).
    pub area: f64,
    /// Area centroid.
    pub centroid: Vec3,
    /// Unit normal on the front side.
    pub normal: Vec3,
}

impl Patch {
    fn new(polygon: Polygon, surface: SurfaceId) -> Patch {
        Patch {
            surface,
            area: polygon.area(),
            centroid: polygon.centroid(),
            normal: polygon.normal(),
            polygon,
        }
    }
}

/// Why a mesh could not be built or used.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum MeshError {
    #[error("the mesh has no polygons")]
    Empty,
    #[error("surface {surface:?}: {source}")]
    Polygon {
        surface: String,
        #[source]
        source: PolygonError,
    },
    #[error("surface {0:?} has no polygons")]
    EmptySurface(String),
}

/// What [`Mesh::add_face`] does with a face that is not planar.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NonPlanar {
    /// Split it into triangles of its own vertices (each exactly planar).
    #[default]
    Split,
    /// Refuse it with [`PolygonError::NonPlanar`].
    Refuse,
}

/// How [`Mesh::add_face`] took a face in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FaceShape {
    /// As one planar convex polygon (a fan of triangles past four vertices).
    Planar,
    /// As triangles by ear clipping, because the face is not planar (its
    /// non-planarity, relative to its diameter, is above
    /// [`PLANARITY_TOLERANCE`]) or not convex.
    Triangulated { non_planarity: f64, convex: bool },
}

impl FaceShape {
    /// True when the face was split for being off its plane.
    pub fn is_non_planar(&self) -> bool {
        matches!(self, FaceShape::Triangulated { non_planarity, .. } if *non_planarity > PLANARITY_TOLERANCE)
    }

    /// True when the face was split for being non-convex (while planar).
    pub fn is_non_convex(&self) -> bool {
        matches!(self, FaceShape::Triangulated { convex: false, .. }) && !self.is_non_planar()
    }
}

/// A face as polygons: one (the common case, without allocating) or
/// several.
enum Split {
    One(Polygon),
    Many(Vec<Polygon>),
}

/// The polygons of a face and how it was taken in (see [`Mesh::add_face`]).
fn split_face(vertices: &[Vec3], non_planar: NonPlanar) -> Result<(Split, FaceShape), PolygonError> {
    let n = vertices.len();
    if n < 3 {
        return Err(PolygonError::VertexCount(n));
    }
    if n <= super::MAX_VERTICES {
        // Planar convex triangles and quadrilaterals pass Polygon's checks.
        let (relative, convex) = match Polygon::new(vertices) {
            Ok(p) => return Ok((Split::One(p), FaceShape::Planar)),
            Err(PolygonError::NonPlanar { relative }) => {
                (relative, is_convex(vertices, newell(vertices).normalize()))
            }
            Err(PolygonError::NonConvex) => (0.0, false),
            Err(e) => return Err(e),
        };
        return triangulate(vertices, relative, convex, non_planar);
    }
    if let Some((index, v)) = vertices.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(PolygonError::NotFinite { index, x: v.x, y: v.y, z: v.z });
    }
    let d = diameter(vertices);
    let twice_area = newell(vertices);
    if d == 0.0 || twice_area.length() <= 2.0 * DEGENERACY_TOLERANCE * d * d {
        return Err(PolygonError::ZeroArea);
    }
    let relative = super::non_planarity(vertices).unwrap_or(0.0);
    triangulate(vertices, relative, is_convex(vertices, twice_area.normalize()), non_planar)
}

/// A face of non-planarity `relative` as triangles: a fan when planar and
/// convex, else by ear clipping; degenerate triangles are left out.
fn triangulate(
    vertices: &[Vec3],
    relative: f64,
    convex: bool,
    non_planar: NonPlanar,
) -> Result<(Split, FaceShape), PolygonError> {
    let planar = relative <= PLANARITY_TOLERANCE;
    if !planar && non_planar == NonPlanar::Refuse {
        return Err(PolygonError::NonPlanar { relative });
    }
    let n = vertices.len();
    let corners = match planar && convex {
        true => (1..n - 1).map(|k| [0, k, k + 1]).collect(),
        false => ear_clip(vertices),
    };
    let mut triangles = Vec::with_capacity(corners.len());
    for [a, b, c] in corners {
        match Polygon::new(&[vertices[a], vertices[b], vertices[c]]) {
            Ok(t) => triangles.push(t),
            Err(PolygonError::ZeroArea) => {}
            Err(e) => return Err(e),
        }
    }
    let shape = match planar && convex {
        true => FaceShape::Planar,
        false => FaceShape::Triangulated { non_planarity: relative, convex },
    };
    match triangles.is_empty() {
        true => Err(PolygonError::ZeroArea),
        false => Ok((Split::Many(triangles), shape)),
    }
}

/// How finely to split each polygon into patches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Subdivision {
    /// Every polygon is split into at least `factor * factor` patches.
    pub factor: u32,
    /// When set, polygons are split further until each patch is at most
    /// this large (length unit squared).
    pub max_area: Option<f64>,
}

impl Default for Subdivision {
    fn default() -> Self {
        Subdivision { factor: 1, max_area: None }
    }
}

impl Subdivision {
    /// The split factor `k` (k * k parts) for one polygon.
    fn factor_for(&self, polygon: &Polygon) -> u32 {
        let by_area = self.max_area.map(|max| (polygon.area() / max).sqrt().ceil() as u32).unwrap_or(1);
        self.factor.max(by_area).max(1)
    }
}

/// Surfaces and their patches.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    surfaces: Vec<Surface>,
    patches: Vec<Patch>,
}

impl Mesh {
    /// An empty mesh.
    pub fn new() -> Mesh {
        Mesh::default()
    }

    /// Adds a surface with no polygons yet and returns its id.
    pub fn add_surface(&mut self, name: impl Into<String>) -> SurfaceId {
        self.surfaces.push(Surface { name: name.into(), area: 0.0 });
        (self.surfaces.len() - 1) as SurfaceId
    }

    /// Adds a convex planar polygon of any vertex count (counter-clockwise
    /// seen from the front) to a surface. Polygons of more than four
    /// vertices are split into a fan of triangles.
    pub fn add_polygon(&mut self, surface: SurfaceId, vertices: &[Vec3]) -> Result<(), MeshError> {
        let error =
            |source| MeshError::Polygon { surface: self.surfaces[surface as usize].name.clone(), source };
        if vertices.len() <= super::MAX_VERTICES {
            let polygon = Polygon::new(vertices).map_err(error)?;
            self.push_patch(Patch::new(polygon, surface));
            return Ok(());
        }
        // Check the whole polygon once (planar, convex) through its
        // quadrilateral fans, then add its triangles.
        let triangles: Result<Vec<Polygon>, PolygonError> = (1..vertices.len() - 1)
            .map(|k| Polygon::new(&[vertices[0], vertices[k], vertices[k + 1]]))
            .collect();
        let triangles = triangles.map_err(error)?;
        let normal = triangles[0].normal();
        if triangles.iter().any(|t| t.normal().dot(normal) < 1.0 - 1e-9) {
            return Err(error(PolygonError::NonConvex));
        }
        for t in triangles {
            self.push_patch(Patch::new(t, surface));
        }
        Ok(())
    }

    /// Adds a face as a file gives it: any number of vertices (at least
    /// three), counter-clockwise seen from the front, planar or not,
    /// convex or not. A planar convex face becomes one polygon (a fan past
    /// four vertices); any other is ear-clipped into triangles of its own
    /// vertices (see [`crate::geom::ear_clip`]), unless `non_planar`
    /// refuses a face off its plane. Degenerate triangles (collinear
    /// vertices) are left out; a face with no area is an error.
    pub fn add_face(
        &mut self,
        surface: SurfaceId,
        vertices: &[Vec3],
        non_planar: NonPlanar,
    ) -> Result<FaceShape, MeshError> {
        let error = |m: &Mesh, source| MeshError::Polygon {
            surface: m.surfaces[surface as usize].name.clone(),
            source,
        };
        match split_face(vertices, non_planar) {
            Ok((Split::One(polygon), shape)) => {
                self.push_patch(Patch::new(polygon, surface));
                Ok(shape)
            }
            Ok((Split::Many(triangles), shape)) => {
                triangles.into_iter().for_each(|t| self.push_patch(Patch::new(t, surface)));
                Ok(shape)
            }
            Err(source) => Err(error(self, source)),
        }
    }

    /// Removes the last surface added if it has no polygons (a loader's
    /// face that proved to have no area leaves no surface behind); false,
    /// and nothing removed, otherwise.
    pub fn remove_empty_last_surface(&mut self) -> bool {
        // Every patch has a positive area, so a surface of area 0 has none.
        let empty = self.surfaces.last().is_some_and(|s| s.area == 0.0);
        if empty {
            self.surfaces.pop();
        }
        empty
    }

    fn push_patch(&mut self, patch: Patch) {
        self.surfaces[patch.surface as usize].area += patch.area;
        self.patches.push(patch);
    }

    /// Checks that the mesh can be solved: not empty, no empty surface.
    pub fn validate(&self) -> Result<(), MeshError> {
        if self.patches.is_empty() {
            return Err(MeshError::Empty);
        }
        if let Some(s) = self.surfaces.iter().find(|s| s.area == 0.0) {
            return Err(MeshError::EmptySurface(s.name.clone()));
        }
        Ok(())
    }

    /// The surfaces, indexed by [`SurfaceId`].
    pub fn surfaces(&self) -> &[Surface] {
        &self.surfaces
    }

    /// The patches, in the order polygons were added (subdivided patches of
    /// one polygon stay together).
    pub fn patches(&self) -> &[Patch] {
        &self.patches
    }

    /// A copy with every polygon split as `subdivision` asks; the surfaces
    /// stay the same.
    pub fn subdivided(&self, subdivision: Subdivision) -> Mesh {
        self.subdivided_with_parents(subdivision).0
    }

    /// The number of patches [`Mesh::subdivided`] would make, without
    /// making them (to refuse an absurd subdivision before allocating; see
    /// [`crate::limits::Limits::patches`]).
    pub fn subdivided_count(&self, subdivision: Subdivision) -> u128 {
        let parts = |p: &Patch| u128::from(subdivision.factor_for(&p.polygon)).pow(2);
        self.patches.iter().map(parts).sum()
    }

    /// [`Mesh::subdivided`], also giving for each new patch the index of the
    /// patch of `self` it came from. The parts of one patch are contiguous.
    pub fn subdivided_with_parents(&self, subdivision: Subdivision) -> (Mesh, Vec<u32>) {
        let mut out = Mesh { surfaces: self.surfaces.clone(), patches: Vec::new() };
        out.surfaces.iter_mut().for_each(|s| s.area = 0.0);
        let mut parents = Vec::new();
        for (k, p) in self.patches.iter().enumerate() {
            for part in p.polygon.subdivide(subdivision.factor_for(&p.polygon)) {
                out.push_patch(Patch::new(part, p.surface));
                parents.push(k as u32);
            }
        }
        (out, parents)
    }

    /// Welds the patches' vertices: those within `tolerance` of one another
    /// (on a grid of that spacing) become one point; with `per_surface`,
    /// only within one surface. Returns each patch's point indices, in its
    /// vertex order, and the points (the first vertex seen of each).
    pub fn welded_vertices(&self, tolerance: f64, per_surface: bool) -> (Vec<Vec<u32>>, Vec<Vec3>) {
        let mut index: std::collections::HashMap<(u32, [i64; 3]), u32> = std::collections::HashMap::new();
        let mut points = Vec::new();
        let loops = self
            .patches
            .iter()
            .map(|p| {
                let surface = if per_surface { p.surface } else { 0 };
                p.polygon
                    .vertices()
                    .iter()
                    .map(|v| {
                        let key = (surface, (*v / tolerance).round().as_i64vec3().to_array());
                        *index.entry(key).or_insert_with(|| {
                            points.push(*v);
                            (points.len() - 1) as u32
                        })
                    })
                    .collect()
            })
            .collect();
        (loops, points)
    }

    /// Bounding box of all patches.
    pub fn bounds(&self) -> Aabb {
        self.patches.iter().fold(Aabb::EMPTY, |b, p| b.union(p.polygon.bounds()))
    }

    /// The number of patches of each surface, indexed by [`SurfaceId`].
    pub fn patch_counts(&self) -> Vec<usize> {
        let mut counts = vec![0; self.surfaces.len()];
        for p in &self.patches {
            counts[p.surface as usize] += 1;
        }
        counts
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn square(z: f64) -> [Vec3; 4] {
        [Vec3::new(0.0, 0.0, z), Vec3::new(1.0, 0.0, z), Vec3::new(1.0, 1.0, z), Vec3::new(0.0, 1.0, z)]
    }

    #[test]
    fn surfaces_sum_their_patches() {
        let mut m = Mesh::new();
        let a = m.add_surface("a");
        let b = m.add_surface("b");
        m.add_polygon(a, &square(0.0)).unwrap();
        m.add_polygon(a, &square(1.0)).unwrap();
        let hexagon: Vec<Vec3> = (0..6)
            .map(|k| {
                let t = k as f64 * std::f64::consts::PI / 3.0;
                Vec3::new(t.cos(), t.sin(), 0.0)
            })
            .collect();
        m.add_polygon(b, &hexagon).unwrap();
        assert_eq!(m.patches().len(), 2 + 4);
        assert_relative_eq!(m.surfaces()[0].area, 2.0);
        assert_relative_eq!(m.surfaces()[1].area, 1.5 * 3f64.sqrt() * 1.0, max_relative = 1e-14);
        let fine = m.subdivided(Subdivision { factor: 3, max_area: None });
        assert_eq!(fine.patches().len(), 9 * 6);
        assert_relative_eq!(fine.surfaces()[1].area, m.surfaces()[1].area, max_relative = 1e-13);
        assert_eq!(fine.patch_counts(), vec![18, 36]);
        assert_eq!(m.subdivided_count(Subdivision { factor: 3, max_area: None }), 9 * 6);
        let by_area = m.subdivided(Subdivision { factor: 1, max_area: Some(0.1) });
        let count = m.subdivided_count(Subdivision { factor: 1, max_area: Some(0.1) });
        assert_eq!(count, by_area.patches().len() as u128);
        let absurd = m.subdivided_count(Subdivision { factor: 1, max_area: Some(1e-12) });
        assert!(absurd > 1_000_000_000_000, "{absurd}");
        assert!(by_area.patches().iter().all(|p| p.area <= 0.1 + 1e-12));
    }

    #[test]
    fn errors_name_the_surface() {
        let mut m = Mesh::new();
        assert_eq!(m.validate(), Err(MeshError::Empty));
        let a = m.add_surface("wall");
        let err = m.add_polygon(a, &[Vec3::ZERO, Vec3::X, 2.0 * Vec3::X]).unwrap_err();
        assert!(err.to_string().contains("wall"));
        m.add_surface("ghost");
        m.add_polygon(a, &square(0.0)).unwrap();
        assert_eq!(m.validate(), Err(MeshError::EmptySurface("ghost".into())));
        assert!(m.remove_empty_last_surface() && !m.remove_empty_last_surface());
        assert_eq!((m.surfaces().len(), m.validate()), (1, Ok(())));
    }

    /// add_face keeps planar convex faces whole, splits the others into
    /// triangles of the same total area, and refuses a non-planar face
    /// when asked to.
    #[test]
    fn faces_that_are_not_planar_convex_are_triangulated() {
        let mut m = Mesh::new();
        let s = m.add_surface("s");
        assert_eq!(m.add_face(s, &square(0.0), NonPlanar::Split), Ok(FaceShape::Planar));
        let mut lifted = square(0.0);
        lifted[2].z = 2e-3;
        let shape = m.add_face(s, &lifted, NonPlanar::Split).unwrap();
        assert!(shape.is_non_planar() && !shape.is_non_convex(), "{shape:?}");
        let dart = [Vec3::ZERO, 2.0 * Vec3::X, Vec3::new(1.0, 0.5, 0.0), Vec3::new(1.0, 2.0, 0.0)];
        let shape = m.add_face(s, &dart, NonPlanar::Refuse).unwrap();
        assert!(shape.is_non_convex(), "{shape:?}");
        assert_eq!(m.patches().len(), 1 + 2 + 2);
        let dart_area = 1.25; // shoelace
        let lifted_area: f64 = m.patches()[1..3].iter().map(|p| p.area).sum();
        assert_relative_eq!(m.surfaces()[0].area, 1.0 + lifted_area + dart_area, max_relative = 1e-14);
        assert!((lifted_area - 1.0).abs() < 1e-5);
        let err = m.add_face(s, &lifted, NonPlanar::Refuse).unwrap_err();
        assert!(matches!(err, MeshError::Polygon { source: PolygonError::NonPlanar { .. }, .. }), "{err}");
        // A pentagon with a vertex on an edge: the fan leaves out the
        // degenerate triangle instead of failing.
        let t = [Vec3::ZERO, Vec3::X, 2.0 * Vec3::X, Vec3::new(2.0, 1.0, 0.0), Vec3::Y];
        assert_eq!(m.add_face(s, &t, NonPlanar::Split), Ok(FaceShape::Planar));
        assert_eq!(m.patches().len(), 5 + 2);
    }
}
