//! Per-vertex shading data: shading normals and texture coordinates at
//! the corners of each patch, interpolated barycentrically at a hit.
//!
//! Loaders give them per face (OBJ `vn`/`vt`, glTF `NORMAL`/`TEXCOORD_0`,
//! PLY and Mitsuba `serialized` vertex data): after a face's polygon is
//! added to the mesh, [`VertexAttributes::add_face`] gives each of the
//! patches it became the attributes of the face vertex at the same
//! position, whatever the triangulation (fans, ear clipping), as long as
//! it adds no vertices. Texture coordinates follow Mitsuba's and glTF's
//! convention: `v = 0` at the top of an image (an OBJ `vt` is flipped).

use crate::geom::{Patch, Vec3};

/// Normals (unit, front side) and texture coordinates at the corners of
/// each patch of a mesh, by patch index; `None` where a patch has none.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VertexAttributes {
    normals: Vec<Option<[Vec3; 4]>>,
    uvs: Vec<Option<[[f64; 2]; 4]>>,
}

/// A face's per-vertex data, in the order of its vertices.
#[derive(Clone, Copy, Debug, Default)]
pub struct FaceAttributes<'a> {
    pub normals: Option<&'a [Vec3]>,
    pub uvs: Option<&'a [[f64; 2]]>,
}

impl VertexAttributes {
    pub fn new() -> VertexAttributes {
        VertexAttributes::default()
    }

    /// The number of patches covered so far.
    pub fn len(&self) -> usize {
        self.normals.len()
    }

    /// True when no patch has any attribute.
    pub fn is_empty(&self) -> bool {
        self.normals.iter().all(Option::is_none) && self.uvs.iter().all(Option::is_none)
    }

    /// Patches without attributes, up to `patches` in all.
    pub fn pad_to(&mut self, patches: usize) {
        self.normals.resize(patches.max(self.normals.len()), None);
        self.uvs.resize(patches.max(self.uvs.len()), None);
    }

    /// The attributes of the patches `patches` (the last ones of the
    /// mesh, made from one face with vertices `face`); padded first to
    /// `first`, the index of the first of them.
    pub fn add_face(&mut self, first: usize, patches: &[Patch], face: &[Vec3], data: FaceAttributes) {
        self.pad_to(first);
        let corner = |v: Vec3| face.iter().position(|f| *f == v);
        for p in patches {
            let idx: Vec<Option<usize>> = p.polygon.vertices().iter().map(|v| corner(*v)).collect();
            let all = idx.iter().all(Option::is_some);
            let pick = |k: usize| idx.get(k).copied().flatten().unwrap_or(0);
            let normals = data.normals.filter(|n| all && n.len() == face.len()).map(|n| {
                let unit = |v: Vec3| v.try_normalize().unwrap_or(p.normal);
                [unit(n[pick(0)]), unit(n[pick(1)]), unit(n[pick(2)]), unit(n[pick(3)])]
            });
            let uvs = (data.uvs.filter(|t| all && t.len() == face.len()))
                .map(|t| [t[pick(0)], t[pick(1)], t[pick(2)], t[pick(3)]]);
            self.normals.push(normals);
            self.uvs.push(uvs);
        }
    }

    /// The corner normals of patch `k` (as many as its vertices are used).
    pub fn normals(&self, k: usize) -> Option<&[Vec3; 4]> {
        self.normals.get(k).and_then(Option::as_ref)
    }

    /// The corner texture coordinates of patch `k`.
    pub fn uvs(&self, k: usize) -> Option<&[[f64; 2]; 4]> {
        self.uvs.get(k).and_then(Option::as_ref)
    }

    /// Checks the attributes against a mesh of `patches` patches: one entry
    /// per patch, finite values.
    pub fn check(&self, patches: usize) -> Result<(), String> {
        if self.normals.len() > patches || self.uvs.len() > patches {
            return Err(format!("vertex attributes for {} patches, the mesh has {patches}", self.len()));
        }
        let bad_n = self.normals.iter().flatten().flatten().any(|n| !n.is_finite());
        let bad_uv = self.uvs.iter().flatten().flatten().flatten().any(|x| !x.is_finite());
        if bad_n || bad_uv {
            Err("a vertex normal or texture coordinate is not finite".into())
        } else {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Mesh;

    /// A pentagon is fanned into triangles; every corner keeps the data of
    /// its face vertex.
    #[test]
    fn fanned_faces_keep_their_corners_data() {
        let face: Vec<Vec3> = (0..5)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 5.0;
                Vec3::new(a.cos(), a.sin(), 0.0)
            })
            .collect();
        let uvs: Vec<[f64; 2]> = (0..5).map(|k| [k as f64, 10.0 * k as f64]).collect();
        let normals: Vec<Vec3> = (0..5).map(|k| Vec3::new(0.1 * k as f64, 0.0, 1.0)).collect();
        let mut mesh = Mesh::new();
        let s = mesh.add_surface("p");
        mesh.add_polygon(s, &face).unwrap();
        let mut a = VertexAttributes::new();
        a.add_face(0, mesh.patches(), &face, FaceAttributes { normals: Some(&normals), uvs: Some(&uvs) });
        assert_eq!(a.len(), mesh.patches().len());
        for (k, p) in mesh.patches().iter().enumerate() {
            for (c, v) in p.polygon.vertices().iter().enumerate() {
                let j = face.iter().position(|f| f == v).unwrap();
                assert_eq!(a.uvs(k).unwrap()[c], uvs[j]);
                assert!((a.normals(k).unwrap()[c] - normals[j].normalize()).length() < 1e-15);
            }
        }
        assert!(a.check(mesh.patches().len()).is_ok() && a.check(0).is_err());
    }
}
