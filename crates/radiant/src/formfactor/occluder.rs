//! Occluders: the opaque bodies of a mesh, as convex polytopes, and the
//! cone of directions each one hides from a point.
//!
//! The patches are grouped into connected components (patches sharing a
//! welded vertex). A component that is closed (every edge used once in each
//! direction) and convex is one of:
//!
//! - an outward convex body (every vertex behind or on every face plane):
//!   one [`Polytope`] occluder; two of its own patches never exchange
//!   (outward faces of a convex body cannot see each other) and it never
//!   occludes a pair one of whose patches is its own (a ray leaving or
//!   reaching its front side from outside cannot cross it again);
//! - an inward convex enclosure (every vertex in front of or on every face
//!   plane) holding every other vertex of the mesh: it occludes nothing,
//!   since a segment between two points of a convex set stays inside it.
//!
//! Any other component (open, non-convex, or an enclosure with geometry
//! outside it) occludes polygon by polygon: each of its patches is a flat,
//! two-sided [`Polytope`] (the fallback; exact, but one occluder per
//! patch). Surfaces are opaque from both sides.
//!
//! From a point x outside a convex polytope B the directions of the rays
//! that meet B form a convex cone, the intersection of the half-spaces
//! bounded by the planes through x and B's silhouette edges (edges between
//! a face x sees the front of and one it does not; Haines & Wallace 1994
//! use the same planes to bound shafts).

use crate::geom::{Mesh, Vec3};
use std::collections::HashMap;

/// Relative size (to the mesh's extent) under which two vertices weld and
/// a vertex counts as lying on a plane.
const WELD: f64 = 1e-9;

/// A plane n · y = d with unit normal n pointing out of its polytope.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    pub normal: Vec3,
    pub offset: f64,
}

impl Plane {
    /// Signed distance n · y − d (positive in front).
    #[inline]
    pub fn height(&self, y: Vec3) -> f64 {
        self.normal.dot(y) - self.offset
    }
}

/// An edge a → b between faces `f` and `g` (indices into the polytope).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Edge {
    a: u32,
    b: u32,
    f: u32,
    g: u32,
}

/// A convex polytope (possibly flat: a two-sided polygon) with the
/// adjacency a silhouette needs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Polytope {
    vertices: Vec<Vec3>,
    faces: Vec<Plane>,
    edges: Vec<Edge>,
    /// A point inside (the vertex mean): orients the silhouette planes.
    center: Vec3,
    /// Radius about `center` holding every vertex.
    radius: f64,
}

/// Cone of hidden directions from a point x: y is hidden (the ray from x
/// toward y meets the polytope) when m · (y − x) ≥ 0 for every m, and
/// nothing is when `empty`.
#[derive(Clone, Debug, Default)]
pub struct Cone {
    pub apex: Vec3,
    pub normals: Vec<Vec3>,
    pub empty: bool,
}

/// Scratch for [`Polytope::clip_front_into`].
#[derive(Clone, Debug, Default)]
pub struct ClipScratch {
    heights: Vec<f64>,
    remap: Vec<u32>,
    /// Per face: how many cut edges cross the plane, and the first two.
    crossings: Vec<(usize, [u32; 2])>,
}

impl Polytope {
    fn new(vertices: Vec<Vec3>, faces: Vec<Plane>, edges: Vec<Edge>) -> Polytope {
        let mut body = Polytope { vertices, faces, edges, center: Vec3::ZERO, radius: 0.0 };
        body.set_bounds();
        body
    }

    /// Sets `center` (the vertex mean) and `radius` from the vertices.
    fn set_bounds(&mut self) {
        let center = self.vertices.iter().copied().sum::<Vec3>() / self.vertices.len().max(1) as f64;
        self.radius = self.vertices.iter().map(|v| v.distance(center)).fold(0.0, f64::max);
        self.center = center;
    }

    /// A flat two-sided polygon (front and back faces share every edge).
    pub fn flat(polygon: &[Vec3], normal: Vec3) -> Polytope {
        let plane = Plane { normal, offset: normal.dot(polygon[0]) };
        let back = Plane { normal: -normal, offset: -plane.offset };
        let n = polygon.len() as u32;
        let edges = (0..n).map(|k| Edge { a: k, b: (k + 1) % n, f: 0, g: 1 }).collect();
        Polytope::new(polygon.to_vec(), vec![plane, back], edges)
    }

    pub fn vertices(&self) -> &[Vec3] {
        &self.vertices
    }

    pub fn center(&self) -> Vec3 {
        self.center
    }

    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// min over vertices of `plane.height`: > 0 when the polytope lies
    /// wholly in front of the plane.
    pub fn min_height(&self, plane: &Plane) -> f64 {
        let h = plane.height(self.center);
        if h - self.radius > 0.0 {
            return h - self.radius;
        }
        self.vertices.iter().map(|v| plane.height(*v)).fold(f64::INFINITY, f64::min)
    }

    /// max over vertices of `plane.height`: ≤ 0 when the polytope lies
    /// wholly behind or on the plane.
    pub fn max_height(&self, plane: &Plane) -> f64 {
        let h = plane.height(self.center);
        if h + self.radius < 0.0 {
            return h + self.radius;
        }
        self.vertices.iter().map(|v| plane.height(*v)).fold(f64::NEG_INFINITY, f64::max)
    }

    /// Writes into `out` the part on the front side of `plane` (height ≥
    /// 0); false (and `out` unspecified) when nothing of it is strictly in
    /// front. The cut adds a cap face (the plane, facing back) and one edge
    /// per cut face along it. `out`'s buffers are reused.
    pub fn clip_front_into(&self, plane: &Plane, out: &mut Polytope, scratch: &mut ClipScratch) -> bool {
        let ClipScratch { heights, remap, crossings } = scratch;
        heights.clear();
        heights.extend(self.vertices.iter().map(|v| plane.height(*v)));
        if heights.iter().all(|&h| h <= 0.0) {
            return false;
        }
        out.vertices.clear();
        out.edges.clear();
        remap.clear();
        for (&h, &v) in heights.iter().zip(&self.vertices) {
            remap.push(if h >= 0.0 {
                out.vertices.push(v);
                out.vertices.len() as u32 - 1
            } else {
                u32::MAX
            });
        }
        let cap = self.faces.len() as u32;
        crossings.clear();
        crossings.resize(self.faces.len(), (0, [0; 2]));
        for e in &self.edges {
            let (ha, hb) = (heights[e.a as usize], heights[e.b as usize]);
            match (remap[e.a as usize], remap[e.b as usize]) {
                (u32::MAX, u32::MAX) => {}
                (a, b) if a != u32::MAX && b != u32::MAX => out.edges.push(Edge { a, b, ..*e }),
                (ka, kb) => {
                    let (pa, pb) = (self.vertices[e.a as usize], self.vertices[e.b as usize]);
                    out.vertices.push(pa + (pb - pa) * (ha / (ha - hb)));
                    let x = out.vertices.len() as u32 - 1;
                    out.edges.push(Edge { a: ka.min(kb), b: x, f: e.f, g: e.g });
                    for f in [e.f, e.g] {
                        let (count, ends) = &mut crossings[f as usize];
                        if *count < 2 {
                            ends[*count] = x;
                        }
                        *count += 1;
                    }
                }
            }
        }
        for (f, &(count, [p, q])) in crossings.iter().enumerate() {
            if count == 2 {
                out.edges.push(Edge { a: p, b: q, f: f as u32, g: cap });
            }
        }
        out.faces.clear();
        out.faces.extend_from_slice(&self.faces);
        out.faces.push(Plane { normal: -plane.normal, offset: -plane.offset });
        out.set_bounds();
        true
    }

    /// The cone of directions from `x` that meet the polytope, into `cone`
    /// (x must lie outside it; a point on its boundary gives the cone of
    /// the faces it does not see the front of).
    pub fn hidden_cone(&self, x: Vec3, facing: &mut Vec<bool>, cone: &mut Cone) {
        facing.clear();
        facing.extend(self.faces.iter().map(|p| p.height(x) > 0.0));
        cone.apex = x;
        cone.normals.clear();
        // No face in front of x: x lies in the plane of a flat polytope,
        // which it sees edge-on.
        cone.empty = !facing.iter().any(|&f| f);
        let inside = self.center - x;
        for e in &self.edges {
            if facing[e.f as usize] == facing[e.g as usize] {
                continue;
            }
            let m = (self.vertices[e.a as usize] - x).cross(self.vertices[e.b as usize] - x);
            let s = m.dot(inside);
            if s != 0.0 {
                cone.normals.push(if s > 0.0 { m } else { -m });
            }
        }
    }
}

/// The part of a polytope's silhouette that is the same from every point
/// of a convex region (an emitter patch): the faces the region lies wholly
/// in front of or behind, and the edges that can be silhouette edges from
/// it. From a region on one side of every face plane the silhouette is
/// fixed, and [`Polytope::hidden_cone_cached`] only takes the cross
/// products; otherwise it tests just the faces whose plane cuts the region.
#[derive(Clone, Debug, Default)]
pub struct SilhouetteCache {
    /// Per face: whether a point sees its front; current for the last
    /// point for the faces in `straddled`.
    facing: Vec<bool>,
    /// Faces whose plane cuts the region.
    straddled: Vec<u32>,
    /// Edges between faces that are not on one side together, in the
    /// polytope's edge order.
    edges: Vec<Edge>,
    /// Some face is seen from the front from every point of the region.
    seen: bool,
}

impl Polytope {
    /// Fills `cache` for the points of the convex region with `vertices`.
    pub fn silhouette_cache(&self, vertices: &[Vec3], cache: &mut SilhouetteCache) {
        cache.facing.clear();
        cache.straddled.clear();
        cache.edges.clear();
        cache.seen = false;
        // 0: behind (or on) from every vertex, 1: in front, 2: both.
        let mut side = Vec::with_capacity(self.faces.len());
        for (f, plane) in self.faces.iter().enumerate() {
            let front = vertices.iter().filter(|v| plane.height(**v) > 0.0).count();
            let s = match front {
                0 => 0u8,
                k if k == vertices.len() => 1,
                _ => 2,
            };
            if s == 2 {
                cache.straddled.push(f as u32);
            }
            cache.seen |= s == 1;
            cache.facing.push(s == 1);
            side.push(s);
        }
        let fixed_pair = |e: &Edge| {
            let (a, b) = (side[e.f as usize], side[e.g as usize]);
            a == b && a != 2
        };
        cache.edges.extend(self.edges.iter().filter(|e| !fixed_pair(e)));
    }

    /// [`Polytope::hidden_cone`] from a point `x` of the region `cache`
    /// was filled for: the same cone (same planes, same order).
    pub fn hidden_cone_cached(&self, x: Vec3, cache: &mut SilhouetteCache, cone: &mut Cone) {
        for &f in &cache.straddled {
            cache.facing[f as usize] = self.faces[f as usize].height(x) > 0.0;
        }
        cone.apex = x;
        cone.normals.clear();
        cone.empty = !(cache.seen || cache.straddled.iter().any(|&f| cache.facing[f as usize]));
        let inside = self.center - x;
        for e in &cache.edges {
            if cache.facing[e.f as usize] == cache.facing[e.g as usize] {
                continue;
            }
            let m = (self.vertices[e.a as usize] - x).cross(self.vertices[e.b as usize] - x);
            let s = m.dot(inside);
            if s != 0.0 {
                cone.normals.push(if s > 0.0 { m } else { -m });
            }
        }
    }
}

/// What a component of the mesh is, for occlusion.
#[derive(Clone, Debug, PartialEq)]
pub enum Role {
    /// An outward convex body: one occluder; its own pairs exchange nothing.
    Convex,
    /// An inward convex enclosure around everything: occludes nothing.
    Enclosure,
    /// Occludes with each of its patches as a flat polygon.
    Polygons,
}

/// The occluders of a mesh.
#[derive(Clone, Debug)]
pub struct Occluders {
    /// Every occluder polytope.
    pub bodies: Vec<Polytope>,
    /// Per body: the patch it is, for a flat one; `None` for a convex body.
    pub flat_patch: Vec<Option<u32>>,
    /// Per patch: the convex body it belongs to, if any.
    pub convex_of: Vec<Option<u32>>,
}

impl Occluders {
    /// Finds the components of `mesh` and their roles.
    pub fn new(mesh: &Mesh) -> Occluders {
        let patches = mesh.patches();
        let extent = mesh.bounds().extent().max_element().max(f64::MIN_POSITIVE);
        let tol = WELD * extent;
        let (loops, positions) = mesh.welded_vertices(tol, false);
        let component = components(&loops, positions.len());
        let mut groups: HashMap<u32, Vec<usize>> = HashMap::new();
        for (p, l) in loops.iter().enumerate() {
            groups.entry(component[l[0] as usize]).or_default().push(p);
        }
        let mut keys: Vec<u32> = groups.keys().copied().collect();
        keys.sort_unstable();
        let mut out =
            Occluders { bodies: Vec::new(), flat_patch: Vec::new(), convex_of: vec![None; patches.len()] };
        for key in keys {
            let members = &groups[&key];
            match role(mesh, &loops, &positions, members, tol) {
                Role::Convex => {
                    let body = out.bodies.len() as u32;
                    out.bodies.push(convex_body(mesh, &loops, &positions, members));
                    out.flat_patch.push(None);
                    for &p in members {
                        out.convex_of[p] = Some(body);
                    }
                }
                Role::Enclosure => {}
                Role::Polygons => {
                    for &p in members {
                        out.bodies.push(Polytope::flat(patches[p].polygon.vertices(), patches[p].normal));
                        out.flat_patch.push(Some(p as u32));
                    }
                }
            }
        }
        out
    }

    /// True when occluder `body` cannot block rays leaving or reaching
    /// patch `p` (it is p itself, or p's own convex body).
    pub fn owns(&self, body: usize, p: usize) -> bool {
        self.flat_patch[body] == Some(p as u32) || self.convex_of[p] == Some(body as u32)
    }
}

/// Connected-component label of every welded vertex (union-find).
fn components(loops: &[Vec<u32>], n: usize) -> Vec<u32> {
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    }
    for l in loops {
        for w in l.windows(2) {
            let (a, b) = (find(&mut parent, w[0]), find(&mut parent, w[1]));
            parent[a.max(b) as usize] = a.min(b);
        }
    }
    (0..n as u32).map(|x| find(&mut parent, x)).collect()
}

/// The directed edges of the member loops; closed and consistently
/// oriented when each appears once and its reverse once.
fn is_closed(loops: &[Vec<u32>], members: &[usize]) -> bool {
    let mut count: HashMap<(u32, u32), i32> = HashMap::new();
    for &p in members {
        let l = &loops[p];
        for k in 0..l.len() {
            *count.entry((l[k], l[(k + 1) % l.len()])).or_default() += 1;
        }
    }
    count.iter().all(|(&(a, b), &c)| c == 1 && count.get(&(b, a)) == Some(&1))
}

fn role(mesh: &Mesh, loops: &[Vec<u32>], positions: &[Vec3], members: &[usize], tol: f64) -> Role {
    if members.len() < 4 || !is_closed(loops, members) {
        return Role::Polygons;
    }
    let patches = mesh.patches();
    let verts: Vec<Vec3> = member_vertices(loops, members).iter().map(|&v| positions[v as usize]).collect();
    let planes: Vec<Plane> = members
        .iter()
        .map(|&p| Plane { normal: patches[p].normal, offset: patches[p].normal.dot(patches[p].centroid) })
        .collect();
    if planes.iter().all(|pl| verts.iter().all(|v| pl.height(*v) <= tol)) {
        return Role::Convex;
    }
    let inward = planes.iter().all(|pl| verts.iter().all(|v| pl.height(*v) >= -tol));
    let encloses_all = inward && planes.iter().all(|pl| positions.iter().all(|v| pl.height(*v) >= -tol));
    if encloses_all { Role::Enclosure } else { Role::Polygons }
}

fn member_vertices(loops: &[Vec<u32>], members: &[usize]) -> Vec<u32> {
    let mut v: Vec<u32> = members.iter().flat_map(|&p| loops[p].iter().copied()).collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// The polytope of a closed outward convex component.
fn convex_body(mesh: &Mesh, loops: &[Vec<u32>], positions: &[Vec3], members: &[usize]) -> Polytope {
    let patches = mesh.patches();
    let global = member_vertices(loops, members);
    let local: HashMap<u32, u32> = global.iter().enumerate().map(|(k, &g)| (g, k as u32)).collect();
    let faces = members
        .iter()
        .map(|&p| Plane { normal: patches[p].normal, offset: patches[p].normal.dot(patches[p].centroid) })
        .collect();
    let mut owner: HashMap<(u32, u32), u32> = HashMap::new();
    for (f, &p) in members.iter().enumerate() {
        let l = &loops[p];
        for k in 0..l.len() {
            owner.insert((local[&l[k]], local[&l[(k + 1) % l.len()]]), f as u32);
        }
    }
    let mut edges: Vec<Edge> = owner
        .iter()
        .filter(|((a, b), _)| a < b)
        .map(|(&(a, b), &f)| Edge { a, b, f, g: owner[&(b, a)] })
        .collect();
    edges.sort_unstable_by_key(|e| (e.a, e.b));
    Polytope::new(global.iter().map(|&g| positions[g as usize]).collect(), faces, edges)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube [0, 1]³ as a convex body (through the mesh path).
    fn cube() -> Polytope {
        let mut mesh = Mesh::new();
        let s = mesh.add_surface("cube");
        let e = [Vec3::X, Vec3::Y, Vec3::Z];
        for d in 0..3 {
            let (u, v) = (e[(d + 1) % 3], e[(d + 2) % 3]);
            mesh.add_polygon(s, &[Vec3::ZERO, v, u + v, u]).unwrap();
            let o = e[d];
            mesh.add_polygon(s, &[o, o + u, o + u + v, o + v]).unwrap();
        }
        let occluders = Occluders::new(&mesh);
        assert_eq!(occluders.flat_patch, vec![None]);
        occluders.bodies[0].clone()
    }

    #[test]
    fn cached_cones_are_the_plain_ones() {
        let body = cube();
        // One region beside the cube (fixed silhouette) and one that
        // straddles three of its face planes.
        let regions = [
            vec![Vec3::new(2.0, 0.2, 0.3), Vec3::new(2.5, 0.2, 0.3), Vec3::new(2.5, 0.6, 0.9)],
            vec![Vec3::new(-0.5, 2.0, 0.5), Vec3::new(1.5, 2.0, 0.5), Vec3::new(0.5, 3.0, 2.0)],
        ];
        let (mut cache, mut facing) = (SilhouetteCache::default(), Vec::new());
        for (r, region) in regions.iter().enumerate() {
            body.silhouette_cache(region, &mut cache);
            assert_eq!(cache.straddled.len(), [0, 3][r], "x = 0, x = 1 and z = 1 cut the second");
            for (a, b) in [(0.2, 0.3), (0.5, 0.1), (0.1, 0.8), (0.33, 0.33)] {
                let x = region[0] + a * (region[1] - region[0]) + b * (region[2] - region[0]);
                let (mut plain, mut cached) = (Cone::default(), Cone::default());
                body.hidden_cone(x, &mut facing, &mut plain);
                body.hidden_cone_cached(x, &mut cache, &mut cached);
                assert_eq!(plain.normals, cached.normals);
                assert_eq!(plain.empty, cached.empty);
            }
        }
    }
}
