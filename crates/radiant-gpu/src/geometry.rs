//! The mesh as the GPU holds it, and the per-face views a hemi-cube is
//! drawn with.
//!
//! Positions are f32 relative to the centre of the mesh bounds, so their
//! rounding is 2^-24 of the mesh size rather than of the coordinates'
//! magnitude; each view's eye is rounded the same way and the vertex
//! shader subtracts it before rotating into the face's (a, b, d) axes.

use bytemuck::{Pod, Zeroable};
use radiant::formfactor::hemicube::{Face, HemicubeFrame};
use radiant::geom::{Mesh, Vec3};

/// One triangle corner: position (length unit, relative to the mesh
/// centre) and the id of the patch it belongs to.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub patch: u32,
}

/// A patch's plane for the back-face test: centroid and unit normal.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct PatchPlane {
    pub centroid: [f32; 4],
    pub normal: [f32; 4],
}

/// One hemi-cube face seen from one shooter, as the vertex shader reads it:
/// the eye (relative to the mesh centre) and the world directions of the
/// face axes a, b, d ([`Face::view`] of the frame's u, v, n).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct View {
    pub eye: [f32; 4],
    pub a: [f32; 4],
    pub b: [f32; 4],
    pub d: [f32; 4],
    /// Patch never drawn (the shooter itself; u32::MAX for none).
    pub shooter: u32,
    /// 1 for a side face (b/d ∈ [0, 1]), 0 for the top (b/d ∈ [-1, 1]).
    pub side: u32,
    /// Near-plane distance (length unit): z_ndc = near / d.
    pub near: f32,
    /// A patch is drawn when (eye - centroid) · normal > tolerance.
    pub tolerance: f32,
}

/// The mesh's triangles, fanned from each patch polygon in patch order
/// (so the draw order is ascending id, as in the CPU depth buffer).
pub struct Geometry {
    pub centre: Vec3,
    pub vertices: Vec<Vertex>,
    pub planes: Vec<PatchPlane>,
    /// Per patch: its first vertex and vertex count in `vertices`.
    pub ranges: Vec<(u32, u32)>,
}

fn f32x4(v: Vec3) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, 0.0]
}

impl Geometry {
    pub fn new(mesh: &Mesh) -> Geometry {
        let centre = mesh.bounds().center();
        let (mut vertices, mut planes, mut ranges) = (Vec::new(), Vec::new(), Vec::new());
        for (id, patch) in mesh.patches().iter().enumerate() {
            let first = vertices.len() as u32;
            for triangle in patch.polygon.triangles() {
                for p in triangle {
                    let q = p - centre;
                    vertices
                        .push(Vertex { position: [q.x as f32, q.y as f32, q.z as f32], patch: id as u32 });
                }
            }
            ranges.push((first, vertices.len() as u32 - first));
            planes.push(PatchPlane { centroid: f32x4(patch.centroid - centre), normal: f32x4(patch.normal) });
        }
        Geometry { centre, vertices, planes, ranges }
    }

    /// The view of `face` from `frame`.
    pub fn view(&self, frame: &HemicubeFrame, face: Face, shooter: u32, near: f64, tolerance: f64) -> View {
        let (u, v, n) = (frame.u, frame.v, frame.n);
        // (a, b, d) = face.view(x, y, z) with x = r·u, y = r·v, z = r·n, so
        // each face axis is the same signed permutation of u, v, n.
        let axis = |k: usize| {
            let [x, y, z] = [u, v, n].map(|w| [w.x, w.y, w.z]);
            let component = |c: usize| face.view([x[c], y[c], z[c]])[k];
            Vec3::new(component(0), component(1), component(2))
        };
        View {
            eye: f32x4(frame.eye - self.centre),
            a: f32x4(axis(0)),
            b: f32x4(axis(1)),
            d: f32x4(axis(2)),
            shooter,
            side: face.is_side() as u32,
            near: near as f32,
            tolerance: tolerance as f32,
        }
    }
}
