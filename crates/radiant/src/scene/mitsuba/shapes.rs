//! Mitsuba 3 shape plugins as meshes in object space, with the normals and
//! texture coordinates Mitsuba gives them.
//!
//! Canonical shapes (Mitsuba 3's plugin documentation): `rectangle` is
//! `[-1, 1]^2` at `z = 0` facing `+z`, uv `((x + 1) / 2, (y + 1) / 2)`;
//! `cube` is `[-1, 1]^3` facing outwards, each face's uv over `[0, 1]^2`;
//! `disk` is the unit disk at `z = 0` facing `+z`; `sphere` is centred at
//! `center` with `radius` (the unit sphere by default), facing outwards;
//! `cylinder` is the open tube of `radius` (1) from `p0` (origin) to `p1`
//! (`+z`), facing outwards. Curved shapes are tessellated: the disk as a
//! 64-gon, the sphere as 48 x 24 latitude-longitude cells (area 0.3 %
//! below the sphere's), the cylinder as 64 planar side quads; their
//! vertices carry the exact surface normals. Mesh plugins read their
//! files: `obj` and `ply` (texture coordinates flipped in v by
//! `flip_tex_coords`, default true for OBJ and false for PLY, as in
//! Mitsuba), and `serialized` (`shape_index`); `face_normals` drops the
//! file's normals.

use super::MitsubaError;
use super::reader::Reader;
use crate::geom::Vec3;
use crate::scene::mesh_data::{Corner, MeshData, Place};
use roxmltree::Node;
use std::f64::consts::{PI, TAU};

/// Shape plugins this importer knows.
pub(super) const SUPPORTED: &str = "obj, ply, serialized, rectangle, cube, disk, sphere, cylinder";

/// A shape's mesh and whether its front follows Mitsuba's transformed
/// normal (analytic shapes) rather than the transformed winding (meshes).
pub(super) struct ShapeMesh {
    pub mesh: MeshData,
    pub analytic: bool,
}

const DISK_SIDES: usize = 64;
const SPHERE_SEGMENTS: usize = 48;
const SPHERE_RINGS: usize = 24;
const CYLINDER_SIDES: usize = 64;

/// A mesh from positions with per-vertex normals and uvs, and faces as
/// vertex index lists.
/// Flat shapes give no normals (`normals` empty): they shade with the
/// face's own.
fn indexed(positions: Vec<Vec3>, normals: Vec<Vec3>, uvs: Vec<[f64; 2]>, faces: &[Vec<u32>]) -> MeshData {
    let curved = !normals.is_empty();
    let mut m = MeshData { positions, normals, uvs, ..MeshData::default() };
    for (k, f) in faces.iter().enumerate() {
        let corners: Vec<Corner> = f.iter().map(|&i| Corner::shared(i, curved, true)).collect();
        m.push_face(&corners, None, None, Place::Index(k as u32 + 1));
    }
    m
}

fn rectangle() -> MeshData {
    let p = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let positions = p.iter().map(|&(x, y)| Vec3::new(x, y, 0.0)).collect();
    let uvs = p.iter().map(|&(x, y)| [(x + 1.0) / 2.0, (y + 1.0) / 2.0]).collect();
    indexed(positions, Vec::new(), uvs, &[vec![0, 1, 2, 3]])
}

/// Six faces, counter-clockwise seen from outside, four vertices each.
fn cube() -> MeshData {
    let mut m = MeshData::default();
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            let n = Vec3::from_array(std::array::from_fn(|k| if k == axis { sign } else { 0.0 }));
            // Tangents u, v with u x v = n.
            let u = Vec3::from_array(std::array::from_fn(|k| if k == (axis + 1) % 3 { 1.0 } else { 0.0 }));
            let v = n.cross(u);
            let first = m.positions.len() as u32;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                m.positions.push(n + a * u + b * v);
                m.uvs.push([(a + 1.0) / 2.0, (b + 1.0) / 2.0]);
            }
            let corners: Vec<Corner> = (first..first + 4).map(|i| Corner::shared(i, false, true)).collect();
            let k = m.faces.len() as u32 + 1;
            m.push_face(&corners, None, None, Place::Index(k));
        }
    }
    m
}

fn disk() -> MeshData {
    let ring: Vec<f64> = (0..DISK_SIDES).map(|k| TAU * k as f64 / DISK_SIDES as f64).collect();
    let positions = ring.iter().map(|phi| Vec3::new(phi.cos(), phi.sin(), 0.0)).collect();
    let uvs = ring.iter().map(|phi| [1.0, phi / TAU]).collect();
    indexed(positions, Vec::new(), uvs, &[(0..DISK_SIDES as u32).collect()])
}

/// Latitude-longitude cells, counter-clockwise seen from outside; the
/// cells at the poles are triangles.
fn sphere(center: Vec3, radius: f64) -> MeshData {
    let (mut positions, mut normals, mut uvs) = (Vec::new(), Vec::new(), Vec::new());
    for ring in 0..=SPHERE_RINGS {
        for seg in 0..=SPHERE_SEGMENTS {
            let theta = PI * ring as f64 / SPHERE_RINGS as f64;
            let phi = TAU * seg as f64 / SPHERE_SEGMENTS as f64;
            let n = Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
            positions.push(center + radius * n);
            normals.push(n);
            uvs.push([phi / TAU, theta / PI]);
        }
    }
    let at = |ring: usize, seg: usize| (ring * (SPHERE_SEGMENTS + 1) + seg) as u32;
    let mut faces = Vec::new();
    for ring in 0..SPHERE_RINGS {
        for seg in 0..SPHERE_SEGMENTS {
            let quad = [at(ring, seg), at(ring + 1, seg), at(ring + 1, seg + 1), at(ring, seg + 1)];
            faces.push(match ring {
                0 => vec![quad[0], quad[1], quad[2]],
                r if r == SPHERE_RINGS - 1 => vec![quad[0], quad[1], quad[3]],
                _ => quad.to_vec(),
            });
        }
    }
    indexed(positions, normals, uvs, &faces)
}

/// The open tube from `p0` to `p1`, outward.
fn cylinder(p0: Vec3, p1: Vec3, radius: f64) -> Option<MeshData> {
    let axis = p1 - p0;
    let w = axis.try_normalize()?;
    let (u, v) = w.any_orthonormal_pair();
    let (mut positions, mut normals, mut uvs) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..=CYLINDER_SIDES {
        let phi = TAU * k as f64 / CYLINDER_SIDES as f64;
        let n = phi.cos() * u + phi.sin() * v;
        for (t, end) in [(0.0, p0), (1.0, p1)] {
            positions.push(end + radius * n);
            normals.push(n);
            uvs.push([phi / TAU, t]);
        }
    }
    let faces: Vec<Vec<u32>> =
        (0..CYLINDER_SIDES as u32).map(|k| vec![2 * k, 2 * k + 2, 2 * k + 3, 2 * k + 1]).collect();
    let _ = axis;
    Some(indexed(positions, normals, uvs, &faces))
}

impl<'a> Reader<'a> {
    /// The object-space mesh of a `<shape>` of a type in [`SUPPORTED`];
    /// None for other types (the caller reports them).
    pub(super) fn shape_mesh(
        &self,
        node: Node<'a, 'a>,
        kind: &str,
    ) -> Result<Option<ShapeMesh>, MitsubaError> {
        let analytic = |mesh| Ok(Some(ShapeMesh { mesh, analytic: true }));
        match kind {
            "rectangle" => analytic(rectangle()),
            "cube" => Ok(Some(ShapeMesh { mesh: cube(), analytic: false })),
            "disk" => analytic(disk()),
            "sphere" => {
                let center = self.point(node, "center")?.unwrap_or(Vec3::ZERO);
                let radius = self.positive(node, "radius")?;
                analytic(sphere(center, radius))
            }
            "cylinder" => {
                let p0 = self.point(node, "p0")?.unwrap_or(Vec3::ZERO);
                let p1 = self.point(node, "p1")?.unwrap_or(Vec3::Z);
                let radius = self.positive(node, "radius")?;
                let mesh = cylinder(p0, p1, radius).ok_or_else(|| self.error(node, "cylinder: p0 = p1"))?;
                analytic(mesh)
            }
            "obj" | "ply" | "serialized" => {
                self.mesh_file(node, kind).map(|mesh| Some(ShapeMesh { mesh, analytic: false }))
            }
            _ => Ok(None),
        }
    }

    /// A `radius` property: positive, default 1.
    fn positive(&self, node: Node<'a, 'a>, name: &str) -> Result<f64, MitsubaError> {
        let value = self.float(node, name)?.unwrap_or(1.0);
        if !(value > 0.0 && value.is_finite()) {
            return Err(self.error(node, format!("`{name}` must be a positive number, got {value}")));
        }
        Ok(value)
    }

    fn mesh_file(&self, node: Node<'a, 'a>, kind: &str) -> Result<MeshData, MitsubaError> {
        let name = self
            .string(node, "filename")?
            .ok_or_else(|| self.error(node, format!("{kind} shape needs `filename`")))?;
        let path = self.resolve_path(node, &name)?;
        let fail = |e: String| self.error(node, format!("mesh file {e}"));
        let mut mesh = match kind {
            "obj" => {
                crate::scene::obj::read_obj_file(&path).map(|f| f.data).map_err(|e| fail(e.to_string()))?
            }
            "ply" => crate::scene::ply::read_ply(&path).map_err(|e| fail(e.to_string()))?,
            _ => {
                let index = self.count(node, "shape_index")?.unwrap_or(0) as usize;
                super::serialized::read_serialized(&path, index).map_err(|e| fail(e.to_string()))?
            }
        };
        if self.boolean(node, "face_normals")? {
            mesh.normals.clear();
            mesh.corners.iter_mut().for_each(|c| c.normal = None);
        }
        let flip_default = kind == "obj";
        if self.boolean_or(node, "flip_tex_coords", flip_default)? {
            mesh.uvs.iter_mut().for_each(|uv| uv[1] = 1.0 - uv[1]);
        }
        Ok(mesh)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{Mesh, NonPlanar};
    use crate::scene::FaceNotes;

    fn built(m: &MeshData) -> Mesh {
        let mut mesh = Mesh::new();
        let s = mesh.add_surface("s");
        m.add_to(
            &mut mesh,
            s,
            NonPlanar::Refuse,
            &mut FaceNotes::default(),
            &mut crate::scene::VertexAttributes::new(),
            "test",
        )
        .unwrap();
        mesh
    }

    /// Every tessellation faces outwards (or +z), its vertex normals agree
    /// with the faces', and its area is close to the exact one.
    #[test]
    fn tessellations_face_out_with_their_normals() {
        let cases = [
            (rectangle(), 4.0, None),
            (cube(), 24.0, Some(Vec3::ZERO)),
            (disk(), PI, None),
            (sphere(Vec3::X, 2.0), 16.0 * PI, Some(Vec3::X)),
            (cylinder(Vec3::ZERO, 2.0 * Vec3::Z, 0.5).unwrap(), TAU * 0.5 * 2.0, None),
        ];
        for (k, (m, exact, centre)) in cases.into_iter().enumerate() {
            let mesh = built(&m);
            let area = mesh.surfaces()[0].area;
            assert!(area <= exact * (1.0 + 1e-12) && area > 0.995 * exact, "case {k}: {area} vs {exact}");
            for f in &m.faces {
                let c = m.corners_of(f);
                let p: Vec<Vec3> = c.iter().map(|c| m.positions[c.position as usize]).collect();
                let n = crate::geom::newell(&p).normalize();
                if let Some(i) = c[0].normal {
                    assert!(n.dot(m.normals[i as usize]) > 0.9, "case {k}");
                }
                if let Some(o) = centre {
                    assert!(n.dot(p[0] - o) > 0.0, "case {k}: inward face");
                }
            }
        }
        // The cylinder is open: its normals are radial, none along the axis.
        let c = cylinder(Vec3::ZERO, Vec3::Z, 1.0).unwrap();
        assert!(c.normals.iter().all(|n| n.z.abs() < 1e-15));
    }
}
