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
use crate::geom::{Mesh, MeshError, SurfaceId, Vec3};
use std::collections::HashMap;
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

/// Where a surface name came from; a group and an ungrouped face must not
/// share one, or two different things would be merged silently.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Origin {
    Group,
    Face,
}

/// Builds a [`Mesh`] from faces given in order, naming surfaces by
/// [`SurfaceMode`].
#[derive(Debug)]
pub struct MeshBuilder {
    mode: SurfaceMode,
    mesh: Mesh,
    by_name: HashMap<String, (SurfaceId, Origin)>,
    faces: usize,
    attributes: VertexAttributes,
}

impl MeshBuilder {
    /// An empty builder.
    pub fn new(mode: SurfaceMode) -> MeshBuilder {
        MeshBuilder {
            mode,
            mesh: Mesh::new(),
            by_name: HashMap::new(),
            faces: 0,
            attributes: VertexAttributes::new(),
        }
    }

    /// The number of faces added so far (the next face is `face<faces + 1>`).
    pub fn faces(&self) -> usize {
        self.faces
    }

    /// Adds the next face: a convex planar polygon, counter-clockwise seen
    /// from the front, in `group` (`None`: outside any group).
    pub fn add_face(&mut self, group: Option<&str>, vertices: &[Vec3]) -> Result<(), FaceError> {
        self.add_face_with(group, vertices, FaceAttributes::default())
    }

    /// [`MeshBuilder::add_face`] with the face's per-vertex normals and
    /// texture coordinates, given to the patches it becomes.
    pub fn add_face_with(
        &mut self,
        group: Option<&str>,
        vertices: &[Vec3],
        data: FaceAttributes,
    ) -> Result<(), FaceError> {
        self.faces += 1;
        let (name, origin) = match (self.mode, group) {
            (SurfaceMode::Groups, Some(g)) => (g.to_owned(), Origin::Group),
            _ => (format!("face{}", self.faces), Origin::Face),
        };
        let surface = self.surface(name, origin)?;
        let first = self.mesh.patches().len();
        self.mesh.add_polygon(surface, vertices)?;
        if data.normals.is_some() || data.uvs.is_some() {
            self.attributes.add_face(first, &self.mesh.patches()[first..], vertices, data);
        }
        Ok(())
    }

    fn surface(&mut self, name: String, origin: Origin) -> Result<SurfaceId, FaceError> {
        match self.by_name.get(&name) {
            Some(&(id, o)) if o == origin && origin == Origin::Group => Ok(id),
            Some(_) => Err(FaceError::NameClash(name)),
            None => {
                let id = self.mesh.add_surface(name.clone());
                self.by_name.insert(name, (id, origin));
                Ok(id)
            }
        }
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
