//! Normals of the smooth surface a faceted mesh stands for, for mirror
//! reflections.
//!
//! A sphere or cylinder meshed with flat facets reflects a mirror ray
//! about the facet normal, which tilts from the true normal by up to half
//! a facet's angular size; after many reflections (a ray trapped between
//! concentric mirrors) those tilts add up and the faceted mirror behaves
//! partly like a diffuse one. As ray tracers do for shading (Phong
//! normals), the reflection uses instead the normal interpolated over each
//! triangle from vertex normals. A vertex normal sums, over the facets
//! meeting at the vertex within [`CREASE_DEGREES`] of the facet's own (a
//! sharper angle is a crease, such as the corner of a box, and is kept),
//! the cross product of the facet's two edges at the vertex over the
//! product of their squared lengths, e₁ × e₂ / (|e₁|² |e₂|²): the weights
//! of Max (1999, "Weights for computing vertex normals from facet
//! normals", J. Graphics Tools 4(2)), exact for a polyhedron inscribed in
//! a sphere. With exact vertex normals v_k/r the interpolated normal at a
//! point x = Σ w_k v_k of an inscribed facet is x/|x|, so a ray reflected
//! there keeps its distance from the centre as on the true sphere. Flat
//! surfaces keep their facet normal.

use crate::geom::{Mesh, Vec3};

/// Facets meeting at a larger angle than this (degrees) keep their edge.
pub const CREASE_DEGREES: f64 = 30.0;

/// One normal per patch corner, and the BVH triangle numbering of the
/// ray-cast engine (each patch a fan of its vertices from vertex 0).
pub(crate) struct SmoothNormals {
    /// First corner of each patch in `corners`.
    first_corner: Vec<u32>,
    corners: Vec<Vec3>,
    /// First fan triangle of each patch.
    first_triangle: Vec<u32>,
}

impl SmoothNormals {
    pub fn new(mesh: &Mesh) -> SmoothNormals {
        let patches = mesh.patches();
        let extent = mesh.bounds().extent().max_element().max(f64::MIN_POSITIVE);
        let (loops, points) = mesh.welded_vertices(1e-9 * extent, true);
        let mut touching: Vec<Vec<u32>> = vec![Vec::new(); points.len()];
        for (p, corners) in loops.iter().enumerate() {
            corners.iter().for_each(|&k| touching[k as usize].push(p as u32));
        }
        let cos_crease = CREASE_DEGREES.to_radians().cos();
        let (mut first_corner, mut corners, mut first_triangle) = (Vec::new(), Vec::new(), Vec::new());
        let mut triangles = 0;
        for (p, loop_) in loops.iter().enumerate() {
            first_corner.push(corners.len() as u32);
            first_triangle.push(triangles);
            triangles += loop_.len() as u32 - 2;
            let own = patches[p].normal;
            for &k in loop_ {
                let sum: Vec3 = touching[k as usize]
                    .iter()
                    .filter(|&&q| patches[q as usize].normal.dot(own) >= cos_crease)
                    .map(|&q| max_weighted_normal(mesh, &loops[q as usize], q as usize, k))
                    .sum();
                corners.push(sum.try_normalize().unwrap_or(own));
            }
        }
        SmoothNormals { first_corner, corners, first_triangle }
    }

    /// The smooth normal at barycentric (u, v) of BVH triangle `triangle`,
    /// which belongs to `patch` (point = (1-u-v) p0 + u p1 + v p2, the fan
    /// triangle [v0, v_{m+1}, v_{m+2}]).
    pub fn at(&self, patch: usize, triangle: u32, u: f32, v: f32) -> Vec3 {
        let m = (triangle - self.first_triangle[patch]) as usize;
        let c = &self.corners[self.first_corner[patch] as usize..];
        let (u, v) = (u as f64, v as f64);
        ((1.0 - u - v) * c[0] + u * c[m + 1] + v * c[m + 2]).normalize_or_zero()
    }
}

/// Max's weighted normal of patch `q` (corner indices `corners`) at its
/// welded corner `k`: e₁ × e₂ / (|e₁|² |e₂|²) with e₁, e₂ the edges from
/// that corner to the next and the previous vertex.
fn max_weighted_normal(mesh: &Mesh, corners: &[u32], q: usize, k: u32) -> Vec3 {
    let v = mesh.patches()[q].polygon.vertices();
    let Some(c) = corners.iter().position(|&x| x == k) else { return Vec3::ZERO };
    let n = v.len();
    let (e1, e2) = (v[(c + 1) % n] - v[c], v[(c + n - 1) % n] - v[c]);
    e1.cross(e2) / (e1.length_squared() * e2.length_squared())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heat::validation::concentric_spheres;
    use crate::scene::{SurfaceMode, builtin_mesh};

    #[test]
    fn box_faces_keep_their_normals_and_spheres_get_radial_ones() {
        let cube = builtin_mesh("cube", SurfaceMode::Groups).unwrap();
        let normals = SmoothNormals::new(&cube);
        for (p, patch) in cube.patches().iter().enumerate() {
            let t = normals.first_triangle[p];
            assert!((normals.at(p, t, 0.3, 0.3) - patch.normal).length() < 1e-12);
        }
        // On an inscribed sphere Max's vertex normals are radial, and so the
        // interpolated normal at any point x of a facet is x/|x|.
        let case = concentric_spheres(1.0, 2.0, 8, (1000.0, 0.5), (300.0, 0.5));
        let normals = SmoothNormals::new(&case.mesh);
        let patch = &case.mesh.patches()[4];
        let corner = patch.polygon.vertices()[1];
        let smooth = normals.at(4, normals.first_triangle[4], 1.0, 0.0);
        assert!((smooth - corner.normalize()).length() < 1e-12, "{smooth} vs {corner}");
        let [a, b, c] = patch.polygon.vertices()[..3] else { unreachable!() };
        let inside = a * 0.2 + b * 0.5 + c * 0.3;
        let smooth = normals.at(4, normals.first_triangle[4], 0.5, 0.3);
        // To the f32 barycentrics of a hit (0.3f32 - 0.3 = 1.2e-8).
        assert!((smooth - inside.normalize()).length() < 1e-7, "{smooth} vs {inside}");
        assert!((patch.normal - inside.normalize()).length() > 1e-3);
    }
}
