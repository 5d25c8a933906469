//! From faces and their groups to the surfaces a user gets results for.
//!
//! Implements the surface rule of the CLI contract (ARCHITECTURE.md, "View
//! factor matrix output"): with [`SurfaceMode::Groups`] every group is one
//! surface named by it, even when its faces are not contiguous, and a face
//! outside any group is a surface `face<k>` (k = 1-based face index); with
//! [`SurfaceMode::Faces`] every face is a surface `face<k>`. Loaders and the
//! built-in geometries feed faces in order through one [`MeshBuilder`], so
//! both follow the same rule.

use super::attributes::{FaceAttributes, VertexAttributes};
use crate::geom::{FaceShape, Mesh, MeshError, NonPlanar, SurfaceId, Vec3};
use std::collections::{HashMap, HashSet};
use thiserror::Error;

/// How faces are gathered into surfaces.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SurfaceMode {
    /// Every group (OBJ `g`/`o`) is one surface; ungrouped faces are
    /// surfaces `face<k>`.
    #[default]
    Groups,
    /// Every face is a surface `face<k>`.
    Faces,
}

/// Why a face could not be added.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum FaceError {
    #[error("{0}")]
    Geometry(#[from] MeshError),
    #[error("the surface name {0:?} is used both by a group and by an ungrouped face")]
    NameClash(String),
}

/// `k` for a name `face<k>` (k written without leading zeros, as
/// [`MeshBuilder`] names ungrouped faces); a group and an ungrouped face
/// must not share a name, or two different things would be merged
/// silently.
fn face_number(name: &str) -> Option<usize> {
    let digits = name.strip_prefix("face")?;
    let k: usize = digits.parse().ok()?;
    (k.to_string() == digits).then_some(k)
}

/// The faces a loader had to split into triangles, counted so that each
/// kind gets one warning rather than one per face.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FaceNotes {
    /// Faces off their plane (split into triangles).
    pub non_planar: usize,
    /// The largest non-planarity (relative to the face's diameter) and
    /// where that face is, in the loader's words ("line 62", "face 17").
    pub worst: Option<(f64, String)>,
    /// Planar faces that are not convex (ear-clipped).
    pub non_convex: usize,
    /// Faces of zero area left out of a shape, and where the first is.
    pub degenerate: usize,
    pub first_degenerate: Option<String>,
}

impl FaceNotes {
    /// Counts `shape`; `place` names the face (called only when needed).
    pub fn record(&mut self, shape: FaceShape, place: impl FnOnce() -> String) {
        if let FaceShape::Triangulated { non_planarity, .. } = shape
            && shape.is_non_planar()
        {
            self.non_planar += 1;
            if self.worst.as_ref().is_none_or(|(w, _)| non_planarity > *w) {
                self.worst = Some((non_planarity, place()));
            }
        }
        self.non_convex += usize::from(shape.is_non_convex());
    }

    /// Counts a face of zero area left out; `place` names it.
    pub fn record_degenerate(&mut self, place: impl FnOnce() -> String) {
        self.degenerate += 1;
        self.first_degenerate.get_or_insert_with(place);
    }

    /// One warning per kind of split face, `source` naming the file.
    pub fn warnings(&self, source: &str) -> Vec<String> {
        let mut out = Vec::new();
        if let Some((worst, place)) = &self.worst {
            let n = self.non_planar;
            out.push(format!(
                "{source}: {n} face{} not planar (up to {worst:.3e} of the diameter off the plane, {place}): split into triangles of their own vertices",
                if n == 1 { " is" } else { "s are" }
            ));
        }
        if let Some(place) = &self.first_degenerate {
            let n = self.degenerate;
            out.push(format!(
                "{source}: {n} face{} of zero area (collinear or repeated vertices, {place}) left out",
                if n == 1 { "" } else { "s" }
            ));
        }
        if self.non_convex > 0 {
            let n = self.non_convex;
            out.push(format!(
                "{source}: {n} non-convex face{} triangulated (ear clipping)",
                if n == 1 { "" } else { "s" }
            ));
        }
        out
    }
}

/// Builds a [`Mesh`] from faces given in order, naming surfaces by
/// [`SurfaceMode`].
#[derive(Debug)]
pub struct MeshBuilder {
    mode: SurfaceMode,
    non_planar: NonPlanar,
    mesh: Mesh,
    /// Group surfaces by name.
    groups: HashMap<String, SurfaceId>,
    /// The numbers `k` of groups named `face<k>` and of ungrouped faces,
    /// so that a clash between the two is found without a map of every
    /// face's name.
    group_numbers: HashSet<usize>,
    face_numbers: HashSet<usize>,
    faces: usize,
    attributes: VertexAttributes,
}

impl MeshBuilder {
    /// An empty builder; faces off their plane are split into triangles.
    pub fn new(mode: SurfaceMode) -> MeshBuilder {
        MeshBuilder::with_policy(mode, NonPlanar::Split)
    }

    /// An empty builder that treats faces off their plane as `non_planar`
    /// says.
    pub fn with_policy(mode: SurfaceMode, non_planar: NonPlanar) -> MeshBuilder {
        MeshBuilder {
            mode,
            non_planar,
            mesh: Mesh::new(),
            groups: HashMap::new(),
            group_numbers: HashSet::new(),
            face_numbers: HashSet::new(),
            faces: 0,
            attributes: VertexAttributes::new(),
        }
    }

    /// The number of faces added so far (the next face is `face<faces + 1>`).
    pub fn faces(&self) -> usize {
        self.faces
    }

    /// Adds the next face, counter-clockwise seen from the front, in
    /// `group` (`None`: outside any group), by [`Mesh::add_face`].
    pub fn add_face(&mut self, group: Option<&str>, vertices: &[Vec3]) -> Result<FaceShape, FaceError> {
        self.add_face_with(group, vertices, FaceAttributes::default())
    }

    /// [`MeshBuilder::add_face`] with the face's per-vertex normals and
    /// texture coordinates, given to the patches it becomes.
    pub fn add_face_with(
        &mut self,
        group: Option<&str>,
        vertices: &[Vec3],
        data: FaceAttributes,
    ) -> Result<FaceShape, FaceError> {
        self.faces += 1;
        let surface = match (self.mode, group) {
            (SurfaceMode::Groups, Some(g)) => self.group_surface(g)?,
            _ => self.face_surface()?,
        };
        let first = self.mesh.patches().len();
        let shape = self.mesh.add_face(surface, vertices, self.non_planar)?;
        if data.normals.is_some() || data.uvs.is_some() {
            self.attributes.add_face(first, &self.mesh.patches()[first..], vertices, data);
        }
        Ok(shape)
    }

    fn group_surface(&mut self, name: &str) -> Result<SurfaceId, FaceError> {
        if let Some(&id) = self.groups.get(name) {
            return Ok(id);
        }
        if let Some(k) = face_number(name) {
            if self.face_numbers.contains(&k) {
                return Err(FaceError::NameClash(name.to_owned()));
            }
            self.group_numbers.insert(k);
        }
        let id = self.mesh.add_surface(name);
        self.groups.insert(name.to_owned(), id);
        Ok(id)
    }

    fn face_surface(&mut self) -> Result<SurfaceId, FaceError> {
        let name = format!("face{}", self.faces);
        if self.group_numbers.contains(&self.faces) {
            return Err(FaceError::NameClash(name));
        }
        self.face_numbers.insert(self.faces);
        Ok(self.mesh.add_surface(name))
    }

    /// The mesh; an error if no face was added.
    pub fn finish(self) -> Result<Mesh, MeshError> {
        self.finish_with_attributes().map(|(mesh, _)| mesh)
    }

    /// The mesh and the vertex attributes of its patches.
    pub fn finish_with_attributes(mut self) -> Result<(Mesh, VertexAttributes), MeshError> {
        self.mesh.validate()?;
        self.attributes.pad_to(self.mesh.patches().len());
        Ok((self.mesh, self.attributes))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(z: f64) -> [Vec3; 3] {
        [Vec3::new(0.0, 0.0, z), Vec3::new(1.0, 0.0, z), Vec3::new(0.0, 1.0, z)]
    }

    fn names(mesh: &Mesh) -> Vec<&str> {
        mesh.surfaces().iter().map(|s| s.name.as_str()).collect()
    }

    #[test]
    fn groups_merge_by_name_and_ungrouped_faces_count_in_file_order() {
        let mut b = MeshBuilder::new(SurfaceMode::Groups);
        b.add_face(None, &tri(0.0)).unwrap();
        b.add_face(Some("a"), &tri(1.0)).unwrap();
        b.add_face(None, &tri(2.0)).unwrap();
        b.add_face(Some("a"), &tri(3.0)).unwrap();
        let mesh = b.finish().unwrap();
        assert_eq!(names(&mesh), ["face1", "a", "face3"]);
        assert_eq!(mesh.patch_counts(), [1, 2, 1]);
    }

    #[test]
    fn faces_mode_ignores_groups() {
        let mut b = MeshBuilder::new(SurfaceMode::Faces);
        b.add_face(Some("a"), &tri(0.0)).unwrap();
        b.add_face(Some("a"), &tri(1.0)).unwrap();
        assert_eq!(names(&b.finish().unwrap()), ["face1", "face2"]);
    }

    #[test]
    fn a_group_may_not_take_an_ungrouped_face_name() {
        let mut b = MeshBuilder::new(SurfaceMode::Groups);
        b.add_face(None, &tri(0.0)).unwrap();
        let err = b.add_face(Some("face1"), &tri(1.0)).unwrap_err();
        assert_eq!(err, FaceError::NameClash("face1".into()));
        assert_eq!(MeshBuilder::new(SurfaceMode::Groups).finish(), Err(MeshError::Empty));
    }
}
