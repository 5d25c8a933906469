//! A mesh as a file gives it, before it becomes surfaces: positions, the
//! per-vertex normals and texture coordinates the file carries, and faces
//! of any size, each in a group and with its place in the file.
//!
//! Every mesh reader (OBJ, PLY, STL, Mitsuba's `serialized`) fills one
//! [`MeshData`]; [`MeshData::build`] turns it into a [`Mesh`] by the one
//! surface rule of [`MeshBuilder`], splitting faces that are not planar
//! convex polygons ([`Mesh::add_face`]) and counting them in
//! [`FaceNotes`]. Normals and uvs are kept per corner (an OBJ corner has
//! its own `vn` and `vt` indices; PLY and `serialized` corners share the
//! vertex's), for shading attributes.

use super::attributes::{FaceAttributes, VertexAttributes};
use super::obj::{LoadError, LoadErrorKind};
use super::surfaces::{FaceNotes, MeshBuilder, SurfaceMode};
use crate::geom::{Mesh, MeshError, NonPlanar, PolygonError, SurfaceId, Vec3};
use glam::DMat4;
use std::path::Path;

/// One corner of a face: indices into the mesh's positions, normals and
/// uvs (None: the file gives none for this corner).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Corner {
    pub position: u32,
    pub normal: Option<u32>,
    pub uv: Option<u32>,
}

impl Corner {
    /// A corner whose normal and uv (if any) have the position's index.
    pub fn shared(index: u32, normals: bool, uvs: bool) -> Corner {
        Corner { position: index, normal: normals.then_some(index), uv: uvs.then_some(index) }
    }
}

/// Where a face is in its file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Place {
    /// A 1-based line of a text file.
    Line(u32),
    /// The 1-based index of the face in a binary file.
    Index(u32),
}

/// One face: a run of corners, its group and its material (indices into
/// [`MeshData::names`]) and where it is in the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Face {
    pub first_corner: u32,
    pub corners: u32,
    pub group: Option<u32>,
    pub material: Option<u32>,
    pub place: Place,
}

/// What gathers faces into surfaces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SurfaceKey {
    /// The file's groups (OBJ `g`/`o`, STL `solid`).
    Group,
    /// The file's materials (OBJ `usemtl`).
    Material,
}

/// A mesh as read from a file; see the module docs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshData {
    pub positions: Vec<Vec3>,
    /// Per-vertex shading normals (empty when the file has none).
    pub normals: Vec<Vec3>,
    /// Per-vertex texture coordinates (empty when the file has none).
    pub uvs: Vec<[f64; 2]>,
    pub corners: Vec<Corner>,
    pub faces: Vec<Face>,
    /// Group and material names.
    pub names: Vec<String>,
}

impl MeshData {
    /// The corners of face `f`.
    pub fn corners_of(&self, f: &Face) -> &[Corner] {
        &self.corners[f.first_corner as usize..(f.first_corner + f.corners) as usize]
    }

    /// Adds a face from its corners.
    pub fn push_face(&mut self, corners: &[Corner], group: Option<u32>, material: Option<u32>, place: Place) {
        let first_corner = self.corners.len() as u32;
        self.corners.extend_from_slice(corners);
        self.faces.push(Face { first_corner, corners: corners.len() as u32, group, material, place });
    }

    /// The index of `name` in [`MeshData::names`], added if new.
    pub fn name_index(&mut self, name: &str) -> u32 {
        match self.names.iter().rposition(|n| n == name) {
            Some(k) => k as u32,
            None => {
                self.names.push(name.to_owned());
                (self.names.len() - 1) as u32
            }
        }
    }

    /// Puts every face without a group (or material, by `key`) into the
    /// one named `name`.
    pub fn fill_missing(&mut self, key: SurfaceKey, name: &str) {
        let missing = |f: &Face| match key {
            SurfaceKey::Group => f.group.is_none(),
            SurfaceKey::Material => f.material.is_none(),
        };
        if !self.faces.iter().any(missing) {
            return;
        }
        let k = Some(self.name_index(name));
        for f in self.faces.iter_mut().filter(|f| missing(f)) {
            match key {
                SurfaceKey::Group => f.group = k,
                SurfaceKey::Material => f.material = k,
            }
        }
    }

    /// Moves `other`'s vertices and faces after this mesh's.
    pub fn append(&mut self, other: MeshData) {
        let (p, n, t, c) = (
            self.positions.len() as u32,
            self.normals.len() as u32,
            self.uvs.len() as u32,
            self.corners.len() as u32,
        );
        let names: Vec<u32> = other.names.iter().map(|name| self.name_index(name)).collect();
        self.positions.extend(other.positions);
        self.normals.extend(other.normals);
        self.uvs.extend(other.uvs);
        self.corners.extend(other.corners.iter().map(|k| Corner {
            position: k.position + p,
            normal: k.normal.map(|i| i + n),
            uv: k.uv.map(|i| i + t),
        }));
        self.faces.extend(other.faces.iter().map(|f| Face {
            first_corner: f.first_corner + c,
            group: f.group.map(|g| names[g as usize]),
            material: f.material.map(|m| names[m as usize]),
            ..*f
        }));
    }

    /// Checks that every corner's indices are in range (`what` names the
    /// file in the error).
    pub fn check_indices(&self) -> Result<(), (Place, String)> {
        for f in &self.faces {
            for c in self.corners_of(f) {
                let bad = |what: &str, i: u32, n: usize| {
                    (f.place, format!("{what} index {i} is beyond the {n} given"))
                };
                if c.position as usize >= self.positions.len() {
                    return Err(bad("vertex", c.position, self.positions.len()));
                }
                if let Some(i) = c.normal.filter(|&i| i as usize >= self.normals.len()) {
                    return Err(bad("normal", i, self.normals.len()));
                }
                if let Some(i) = c.uv.filter(|&i| i as usize >= self.uvs.len()) {
                    return Err(bad("texture coordinate", i, self.uvs.len()));
                }
            }
        }
        Ok(())
    }

    /// Maps positions by `m` and normals by its inverse transpose. The
    /// winding is left as it is: a mirroring `m` turns the fronts given by
    /// it, which formats that keep them call [`MeshData::reverse_winding`]
    /// for.
    pub fn transform(&mut self, m: DMat4) {
        self.positions.iter_mut().for_each(|p| *p = m.transform_point3(*p));
        let normal_matrix = m.inverse().transpose();
        self.normals.iter_mut().for_each(|n| *n = normal_matrix.transform_vector3(*n).normalize_or_zero());
    }

    /// Reverses every face's corners (the front turns to the other side;
    /// shading normals stay).
    pub fn reverse_winding(&mut self) {
        for f in &self.faces {
            self.corners[f.first_corner as usize..(f.first_corner + f.corners) as usize].reverse();
        }
    }

    /// Turns every face and its shading normals to the other side.
    pub fn flip(&mut self) {
        self.reverse_winding();
        self.normals.iter_mut().for_each(|n| *n = -*n);
    }

    /// The face's vertex positions, in corner order.
    fn face_positions(&self, f: &Face, out: &mut Vec<Vec3>) {
        out.clear();
        out.extend(self.corners_of(f).iter().map(|c| self.positions[c.position as usize]));
    }

    /// The surfaces of the faces, keyed by `key` and named by `mode`; an
    /// error names the file (`path`), the face's place and what is wrong.
    pub fn build(
        &self,
        path: &Path,
        mode: SurfaceMode,
        key: SurfaceKey,
        non_planar: NonPlanar,
    ) -> Result<(Mesh, FaceNotes), LoadError> {
        self.build_with_attributes(path, mode, key, non_planar).map(|(mesh, notes, _)| (mesh, notes))
    }

    /// [`MeshData::build`] and the shading normals and texture coordinates
    /// of the patches the faces became.
    pub fn build_with_attributes(
        &self,
        path: &Path,
        mode: SurfaceMode,
        key: SurfaceKey,
        non_planar: NonPlanar,
    ) -> Result<(Mesh, FaceNotes, VertexAttributes), LoadError> {
        let mut builder = MeshBuilder::with_policy(mode, non_planar);
        let mut notes = FaceNotes::default();
        let mut vertices = Vec::new();
        for f in &self.faces {
            let name = match key {
                SurfaceKey::Group => f.group,
                SurfaceKey::Material => f.material,
            };
            self.face_positions(f, &mut vertices);
            let (normals, uvs) = self.face_attributes(f);
            let data = FaceAttributes { normals: normals.as_deref(), uvs: uvs.as_deref() };
            let shape = builder
                .add_face_with(name.map(|k| self.names[k as usize].as_str()), &vertices, data)
                .map_err(|source| face_error(path, f.place, builder.faces(), source))?;
            notes.record(shape, || describe(f.place));
        }
        let (mesh, attributes) = builder.finish_with_attributes().map_err(|_| LoadError {
            path: path.into(),
            line: None,
            kind: LoadErrorKind::Empty,
        })?;
        Ok((mesh, notes, attributes))
    }

    /// The face's corner normals and uvs, each where every corner has one.
    fn face_attributes(&self, f: &Face) -> (Option<Vec<Vec3>>, Option<Vec<[f64; 2]>>) {
        let corners = self.corners_of(f);
        let normals = corners.iter().map(|c| c.normal.map(|i| self.normals[i as usize])).collect();
        let uvs = corners.iter().map(|c| c.uv.map(|i| self.uvs[i as usize])).collect();
        (normals, uvs)
    }

    /// Flips every texture coordinate in `v` (`v' = 1 - v`): OBJ's origin is
    /// at the bottom left of an image, Mitsuba's and glTF's at the top left.
    pub fn flip_v(&mut self) {
        self.uvs.iter_mut().for_each(|uv| uv[1] = 1.0 - uv[1]);
    }

    /// Adds every face to one surface of `mesh`, counting splits in
    /// `notes` (a face's place named after `owner`, e.g. "shape wall");
    /// the error names the face's place. Faces of zero area, common in
    /// downloaded triangle meshes, are left out and counted (the surface
    /// keeps the others; with none left the mesh is refused later). The
    /// patches' shading normals and uvs go to `attributes`.
    pub fn add_to(
        &self,
        mesh: &mut Mesh,
        surface: SurfaceId,
        non_planar: NonPlanar,
        notes: &mut FaceNotes,
        attributes: &mut VertexAttributes,
        owner: &str,
    ) -> Result<(), String> {
        let mut vertices = Vec::new();
        for (k, f) in self.faces.iter().enumerate() {
            self.face_positions(f, &mut vertices);
            let place = || format!("{owner}, {}", describe(f.place));
            let first = mesh.patches().len();
            match mesh.add_face(surface, &vertices, non_planar) {
                Ok(shape) => {
                    notes.record(shape, place);
                    let (normals, uvs) = self.face_attributes(f);
                    if normals.is_some() || uvs.is_some() {
                        let data = FaceAttributes { normals: normals.as_deref(), uvs: uvs.as_deref() };
                        attributes.add_face(first, &mesh.patches()[first..], &vertices, data);
                    }
                }
                Err(MeshError::Polygon { source: PolygonError::ZeroArea, .. }) => {
                    notes.record_degenerate(place)
                }
                Err(e) => return Err(format!("face {} ({}): {e}", k + 1, describe(f.place))),
            }
        }
        Ok(())
    }
}

/// "line 62" or "face 17".
pub fn describe(place: Place) -> String {
    match place {
        Place::Line(l) => format!("line {l}"),
        Place::Index(i) => format!("face {i}"),
    }
}

fn face_error(path: &Path, place: Place, face: usize, source: super::FaceError) -> LoadError {
    let line = match place {
        Place::Line(l) => Some(l as usize),
        Place::Index(_) => None,
    };
    LoadError { path: path.into(), line, kind: LoadErrorKind::Face { face, source } }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad_strip() -> MeshData {
        let mut m = MeshData {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y, Vec3::new(2.0, 1.0, 0.3)],
            normals: vec![Vec3::Z; 5],
            ..MeshData::default()
        };
        let g = m.name_index("a");
        let c = |k: &[u32]| k.iter().map(|&i| Corner::shared(i, true, false)).collect::<Vec<_>>();
        m.push_face(&c(&[0, 1, 2, 3]), Some(g), None, Place::Line(3));
        m.push_face(&c(&[1, 4, 2]), None, None, Place::Line(4));
        m
    }

    #[test]
    fn builds_surfaces_and_checks_indices() {
        let m = quad_strip();
        assert_eq!(m.check_indices(), Ok(()));
        let (mesh, notes) =
            m.build(Path::new("t"), SurfaceMode::Groups, SurfaceKey::Group, NonPlanar::Split).unwrap();
        let names: Vec<&str> = mesh.surfaces().iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["a", "face2"]);
        assert_eq!(notes, FaceNotes::default());
        let mut bad = m.clone();
        bad.corners[5].normal = Some(9);
        assert_eq!(bad.check_indices(), Err((Place::Line(4), "normal index 9 is beyond the 5 given".into())));
    }

    /// A mirror turns the winding's front; reversing the winding turns it
    /// back, and flipping turns front and shading normals together.
    #[test]
    fn mirrors_turn_winding_fronts() {
        let mut m = quad_strip();
        m.transform(DMat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
        let front = |m: &MeshData| {
            let (mesh, _) =
                m.build(Path::new("t"), SurfaceMode::Faces, SurfaceKey::Group, NonPlanar::Split).unwrap();
            mesh.patches()[0].normal
        };
        assert!((front(&m) + Vec3::Z).length() < 1e-15);
        assert_eq!(m.normals[0], Vec3::Z);
        m.reverse_winding();
        assert!((front(&m) - Vec3::Z).length() < 1e-15);
        m.flip();
        assert!((front(&m) + Vec3::Z).length() < 1e-15);
        assert_eq!(m.normals[0], -Vec3::Z);
    }

    /// A shape's faces of zero area are left out and counted; the others
    /// keep their area.
    #[test]
    fn shapes_leave_out_faces_of_zero_area() {
        let mut m = quad_strip();
        let c = |k: &[u32]| k.iter().map(|&i| Corner::shared(i, false, false)).collect::<Vec<_>>();
        m.push_face(&c(&[0, 1, 1]), None, None, Place::Index(3));
        let mut mesh = Mesh::new();
        let s = mesh.add_surface("s");
        let mut notes = FaceNotes::default();
        m.add_to(&mut mesh, s, NonPlanar::Split, &mut notes, &mut VertexAttributes::new(), "shape s")
            .unwrap();
        assert_eq!((notes.degenerate, notes.first_degenerate.as_deref()), (1, Some("shape s, face 3")));
        let w = notes.warnings("t.xml").join("\n");
        assert!(w.contains("t.xml: 1 face of zero area") && w.contains("face 3) left out"), "{w}");
        let strip_area = 1.0 + 0.5 * Vec3::new(0.0, 1.0, 0.0).cross(Vec3::new(1.0, 0.0, 0.3)).length();
        assert!((mesh.surfaces()[0].area - strip_area).abs() < 1e-12);
    }
}
