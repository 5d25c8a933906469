//! Replacement boxes for clusters of complex surfaces (Rushmeier,
//! Patterson & Veerasamy 1993, section 3.2): "the replacement box should
//! absorb the same fraction of light as the complex object".
//!
//! - Method 1 ([`escape_box`], Fig. 4): the cluster's bounding box; each
//!   face's diffuse reflectance is the energy of random rays sent into it
//!   (uniform points, cosine-distributed directions) that leaves the box
//!   again, the product of the reflectances met on the way. A ray that
//!   passes through untouched counts as reflected, so a sparse cluster
//!   becomes an "absurdly bright object" (the paper rejected it; kept here
//!   to show why).
//! - Method 2 ([`shrunk_box`], Fig. 5): N rays perpendicular to each face
//!   at uniform points; `frac(face)` is the fraction that hits the
//!   cluster, the face's reflectance the mean reflectance hit, and the box
//!   shrinks to `X' = sqrt(frac(xy) frac(xz)) X`, `Y' = sqrt(frac(xy)
//!   frac(zy)) Y`, `Z' = sqrt(frac(xz) frac(yz)) Z` about the bounding
//!   box's centre.
//!
//! [`absorbed_fraction`] measures what a geometry absorbs of a uniform
//! diffuse field entering a box around it (the furnace seen from
//! outside): the test of both methods against the detailed cluster.
//!
//! The reflectance of a surface is its material's diffuse part (what the
//! radiosity solution sees); the back of a one-sided surface absorbs, as
//! in the renderer.

use crate::accel::{Bvh, Ray, RayCaster, Vec3f};
use crate::geom::{Aabb, SurfaceId, Vec3};
use crate::material::{Frame, Rgb, cosine_hemisphere};
use crate::render::Sampler;
use crate::scene::Scene;

/// Most reflections a method-1 or furnace ray follows inside a cluster.
const MAX_BOUNCES: u32 = 64;

/// An axis-aligned replacement box, faces facing out; `rho` per face in
/// the order -x, +x, -y, +y, -z, +z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimpleBox {
    pub lo: Vec3,
    pub hi: Vec3,
    pub rho: [Rgb; 6],
}

impl SimpleBox {
    /// The six faces as outward counter-clockwise quads (the order of
    /// `rho`), leaving out faces of zero area.
    pub fn faces(&self) -> Vec<(usize, [Vec3; 4])> {
        let (lo, hi) = (self.lo, self.hi);
        let c = |x: usize, y: usize, z: usize| Vec3::new([lo.x, hi.x][x], [lo.y, hi.y][y], [lo.z, hi.z][z]);
        let quads = [
            [c(0, 0, 0), c(0, 0, 1), c(0, 1, 1), c(0, 1, 0)],
            [c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)],
            [c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)],
            [c(0, 1, 0), c(0, 1, 1), c(1, 1, 1), c(1, 1, 0)],
            [c(0, 0, 0), c(0, 1, 0), c(1, 1, 0), c(1, 0, 0)],
            [c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)],
        ];
        let e = hi - lo;
        quads.into_iter().enumerate().filter(|(k, _)| e[(k / 2 + 1) % 3] * e[(k / 2 + 2) % 3] > 0.0).collect()
    }

    /// Total area of the faces.
    pub fn area(&self) -> f64 {
        let e = self.hi - self.lo;
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }

    /// Area-weighted mean face reflectance.
    pub fn mean_rho(&self) -> Rgb {
        let e = self.hi - self.lo;
        let area = |k: usize| e[(k / 2 + 1) % 3] * e[(k / 2 + 2) % 3];
        let total: f64 = (0..6).map(area).sum();
        (0..6).fold(Rgb::BLACK, |s, k| s + self.rho[k] * area(k)) / total.max(f64::MIN_POSITIVE)
    }
}

/// Triangles with their front normals and reflectances, and a BVH.
pub struct ClusterGeometry {
    triangles: Vec<[Vec3f; 3]>,
    normals: Vec<Vec3>,
    rho: Vec<Rgb>,
    two_sided: Vec<bool>,
    bvh: Bvh,
    bounds: Aabb,
}

impl ClusterGeometry {
    /// The polygons of `surfaces` of `scene`.
    pub fn of_surfaces(scene: &Scene, surfaces: &[SurfaceId]) -> ClusterGeometry {
        let mut wanted = vec![false; scene.mesh().surfaces().len()];
        surfaces.iter().for_each(|&s| wanted[s as usize] = true);
        let mut g = Parts::default();
        for p in scene.mesh().patches().iter().filter(|p| wanted[p.surface as usize]) {
            let m = &scene.material_of(p.surface).material;
            for t in p.polygon.triangles() {
                g.push(t, p.normal, m.split().weak, m.is_two_sided());
            }
        }
        g.build()
    }

    /// The faces of a box.
    pub fn of_box(b: &SimpleBox) -> ClusterGeometry {
        let mut g = Parts::default();
        for (k, q) in b.faces() {
            let normal = (q[1] - q[0]).cross(q[2] - q[0]).normalize();
            g.push([q[0], q[1], q[2]], normal, b.rho[k], false);
            g.push([q[0], q[2], q[3]], normal, b.rho[k], false);
        }
        g.build()
    }

    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The closest hit: triangle, point, and whether the front was hit.
    fn hit(&self, origin: Vec3, d: Vec3) -> Option<(usize, Vec3, bool)> {
        let h = self.bvh.intersect(&Ray::new(origin.as_vec3(), d.as_vec3()))?;
        let k = h.triangle as usize;
        Some((k, origin + h.t as f64 * d, d.dot(self.normals[k]) < 0.0))
    }

    /// What a surface reflects toward the side a ray of direction `d`
    /// came from: its reflectance from the front (or either side of a
    /// two-sided one), 0 from the back.
    fn seen_rho(&self, k: usize, front: bool) -> Rgb {
        if front || self.two_sided[k] { self.rho[k] } else { Rgb::BLACK }
    }

    /// Follows a ray entering the geometry until it leaves (no more hits)
    /// or its weight is spent, reflecting diffusely: `(weight left when
    /// it left, weight absorbed)`.
    fn follow(&self, origin: Vec3, d: Vec3, s: &mut Sampler) -> (Rgb, Rgb) {
        let (mut o, mut d, mut w, mut absorbed) = (origin, d, Rgb::WHITE, Rgb::BLACK);
        let eps = 1e-5 * self.bounds.extent().length().max(1e-9);
        for _ in 0..MAX_BOUNCES {
            let Some((k, p, front)) = self.hit(o, d) else { return (w, absorbed) };
            let rho = self.seen_rho(k, front);
            absorbed += w * (Rgb::WHITE - rho);
            w *= rho;
            if w.max_component() <= 0.0 {
                return (Rgb::BLACK, absorbed);
            }
            let n = if front { self.normals[k] } else { -self.normals[k] };
            d = Frame::from_z(n).to_world(cosine_hemisphere(s.next_2d()));
            o = p + eps * n;
        }
        (Rgb::BLACK, absorbed + w)
    }
}

#[derive(Default)]
struct Parts {
    triangles: Vec<[Vec3f; 3]>,
    normals: Vec<Vec3>,
    rho: Vec<Rgb>,
    two_sided: Vec<bool>,
    bounds: Option<Aabb>,
}

impl Parts {
    fn push(&mut self, t: [Vec3; 3], normal: Vec3, rho: Rgb, two_sided: bool) {
        let b = Aabb::from_points(t.iter());
        self.bounds = Some(self.bounds.map_or(b, |x| x.union(b)));
        self.triangles.push(t.map(|v| v.as_vec3()));
        self.normals.push(normal);
        self.rho.push(rho);
        self.two_sided.push(two_sided);
    }

    fn build(self) -> ClusterGeometry {
        ClusterGeometry {
            bvh: Bvh::new(&self.triangles),
            triangles: self.triangles,
            normals: self.normals,
            rho: self.rho,
            two_sided: self.two_sided,
            bounds: self.bounds.unwrap_or(Aabb { min: Vec3::ZERO, max: Vec3::ZERO }),
        }
    }
}

/// `bounds` with every edge at least `min_edge` (flat clusters get a
/// thickness, so no face lies in another surface's plane).
pub fn padded(bounds: Aabb, min_edge: f64) -> Aabb {
    let pad = (Vec3::splat(min_edge) - bounds.extent()).max(Vec3::ZERO) * 0.5;
    Aabb { min: bounds.min - pad, max: bounds.max + pad }
}

/// A uniform point on face `k` of `b` (order of [`SimpleBox::rho`]) and
/// the face's inward normal.
fn face_point(b: &Aabb, k: usize, u: [f64; 2]) -> (Vec3, Vec3) {
    let (axis, side) = (k / 2, k % 2);
    let (ua, va) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut p = b.min;
    p[axis] = if side == 0 { b.min[axis] } else { b.max[axis] };
    p[ua] = b.min[ua] + u[0] * (b.max[ua] - b.min[ua]);
    p[va] = b.min[va] + u[1] * (b.max[va] - b.min[va]);
    let mut inward = Vec3::ZERO;
    inward[axis] = if side == 0 { 1.0 } else { -1.0 };
    (p, inward)
}

/// Method 2 (Fig. 5): `rays` axis-parallel rays per face of the padded
/// bounding box `bounds`, seeded by `seed`.
pub fn shrunk_box(g: &ClusterGeometry, bounds: Aabb, rays: u32, seed: u64) -> SimpleBox {
    let mut hits = [0u32; 6];
    let mut rho = [Rgb::BLACK; 6];
    for (k, (hit, rho)) in hits.iter_mut().zip(&mut rho).enumerate() {
        for i in 0..rays {
            let mut s = Sampler::new(seed, k as u64, i as u64);
            let (p, inward) = face_point(&bounds, k, s.next_2d());
            if let Some((t, _, front)) = g.hit(p - inward * 1e-4 * bounds.extent().length(), inward) {
                *hit += 1;
                *rho += g.seen_rho(t, front);
            }
        }
    }
    let all_hits: u32 = hits.iter().sum();
    let mean = rho.iter().fold(Rgb::BLACK, |a, &r| a + r) / f64::from(all_hits.max(1));
    let face_rho = std::array::from_fn(|k| if hits[k] > 0 { rho[k] / f64::from(hits[k]) } else { mean });
    // frac of the faces across each axis (the two faces of an axis are
    // crossed by the same lines: their mean).
    let frac: [f64; 3] =
        std::array::from_fn(|a| f64::from(hits[2 * a] + hits[2 * a + 1]) / (2.0 * f64::from(rays)));
    let shrunk = shrink(bounds.extent(), frac);
    let c = bounds.center();
    SimpleBox { lo: c - 0.5 * shrunk, hi: c + 0.5 * shrunk, rho: face_rho }
}

/// The edges of the method-2 box from the bounding box's edges `e` and
/// the hit fractions `frac[a]` of the rays along axis `a`: the box whose
/// projection along each axis is `frac` of the bounding box's, `X' =
/// sqrt(f_z f_y / f_x) X` and so on (`f_z` being the paper's
/// `frac(xy_face)`). The paper prints `X' = sqrt(frac(xy) frac(xz)) X`,
/// whose projections are `f sqrt(f f)` of the bounding box's, not `f`:
/// a cluster that stops half the rays along every axis would become a box
/// that stops a quarter.
fn shrink(e: Vec3, frac: [f64; 3]) -> Vec3 {
    let [fx, fy, fz] = frac;
    let edge = |a: f64, b: f64, c: f64, x: f64| if c > 0.0 { (a * b / c).sqrt().min(1.0) * x } else { 0.0 };
    Vec3::new(edge(fz, fy, fx, e.x), edge(fz, fx, fy, e.y), edge(fy, fx, fz, e.z))
}

/// Method 1 (Fig. 4): `rays` rays (uniform points, cosine directions)
/// into each face of the bounding box `bounds`.
pub fn escape_box(g: &ClusterGeometry, bounds: Aabb, rays: u32, seed: u64) -> SimpleBox {
    let rho = std::array::from_fn(|k| {
        let mut count = Rgb::BLACK;
        for i in 0..rays {
            let mut s = Sampler::new(seed, k as u64, i as u64);
            let (p, inward) = face_point(&bounds, k, s.next_2d());
            let d = Frame::from_z(inward).to_world(cosine_hemisphere(s.next_2d()));
            count += g.follow(p - inward * 1e-4 * bounds.extent().length(), d, &mut s).0;
        }
        count / f64::from(rays)
    });
    SimpleBox { lo: bounds.min, hi: bounds.max, rho }
}

/// The fraction (per band) of a uniform diffuse field entering `field`
/// from outside (the furnace, rays from uniform points of its faces in
/// cosine directions) that `g` absorbs, by `rays` rays.
pub fn absorbed_fraction(g: &ClusterGeometry, field: Aabb, rays: u32, seed: u64) -> Rgb {
    let e = field.extent();
    let areas: [f64; 6] = std::array::from_fn(|k| e[(k / 2 + 1) % 3] * e[(k / 2 + 2) % 3]);
    let total: f64 = areas.iter().sum();
    let mut absorbed = Rgb::BLACK;
    for i in 0..rays {
        let mut s = Sampler::new(seed, 7, i as u64);
        let mut pick = s.next_1d() * total;
        let k = (0..6).find(|&k| {
            pick -= areas[k];
            pick < 0.0
        });
        let (p, inward) = face_point(&field, k.unwrap_or(5), s.next_2d());
        let d = Frame::from_z(inward).to_world(cosine_hemisphere(s.next_2d()));
        absorbed += g.follow(p - inward * 1e-4 * e.length(), d, &mut s).1;
    }
    absorbed / f64::from(rays)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::scene::{Recipe, Shape};

    /// `n³` outward cubes of side `side` on a lattice of pitch `pitch`
    /// from the origin, reflectance `rho`, one surface each (`cubes/k`).
    pub(crate) fn cubes(n: usize, side: f64, pitch: f64, rho: f64) -> Scene {
        let mut parts = Vec::new();
        for i in 0..n * n * n {
            let c = Vec3::new((i / (n * n)) as f64, (i / n % n) as f64, (i % n) as f64) * pitch;
            let name: &'static str = Box::leak(format!("cubes/{i}").into_boxed_str());
            let shape = Shape::Cuboid { lo: c, hi: c + side, inward: false };
            parts.push(crate::scene::Part { name, shape, material: 0, radiance: None });
        }
        let recipe = Recipe {
            materials: vec![("grey", crate::material::Material::lambertian(Rgb::splat(rho)).unwrap())],
            parts,
            spots: Vec::new(),
            eye: Vec3::new(-3.0, 0.5, -3.0),
            target: Vec3::splat(0.5),
            fov_deg: 40.0,
            width: 8,
            height: 8,
        };
        recipe.build().unwrap()
    }

    fn all(scene: &Scene) -> Vec<SurfaceId> {
        (0..scene.mesh().surfaces().len() as SurfaceId).collect()
    }

    /// A solid box is its own method-2 box: every ray hits, the
    /// reflectance is the box's, and it absorbs what the box absorbs,
    /// `1 - ρ` of the field.
    #[test]
    fn a_solid_box_is_its_own_replacement() {
        let scene = cubes(1, 0.5, 1.0, 0.6);
        let g = ClusterGeometry::of_surfaces(&scene, &all(&scene));
        let b = shrunk_box(&g, g.bounds(), 256, 1);
        assert!((b.hi - b.lo - Vec3::splat(0.5)).abs().max_element() < 1e-12, "{b:?}");
        assert!(b.rho.iter().all(|r| (r.g - 0.6).abs() < 1e-12));
        let field = padded(g.bounds(), 1.0);
        let a = absorbed_fraction(&ClusterGeometry::of_box(&b), field, 4000, 2).g;
        let d = absorbed_fraction(&g, field, 4000, 2).g;
        assert!((a - d).abs() < 1e-12, "{a} {d}");
    }

    /// The furnace seen from outside, on lattices of 4³ cubes of side 0.1
    /// (ρ = 0.6) from sparse (pitch 0.25) to nearly solid (0.105).
    /// Method 1 keeps the absorbed fraction by construction (its face
    /// reflectances are what comes out of the entering field), but on the
    /// sparse lattice its faces are brighter than any surface in it: the
    /// rays passing through count as reflected, the paper's "absurdly
    /// bright object". Method 2's box is never brighter than what it
    /// replaces, absorbs less than a porous cluster (light trapped between
    /// the cubes is absorbed, a box has no cavities), and converges to the
    /// cluster's balance as it closes up. 40,000 rays give a standard
    /// error below 0.0025 per absorbed fraction: 0.015 is over 4 sigma of
    /// a difference.
    #[test]
    fn furnace_balance_of_method_1_and_method_2_boxes() {
        let mut errors = Vec::new();
        for pitch in [0.25, 0.15, 0.12, 0.105] {
            let scene = cubes(4, 0.1, pitch, 0.6);
            let g = ClusterGeometry::of_surfaces(&scene, &all(&scene));
            let (b2, b1) = (shrunk_box(&g, g.bounds(), 4096, 3), escape_box(&g, g.bounds(), 4096, 3));
            let absorbed = |x: &ClusterGeometry| absorbed_fraction(x, g.bounds(), 40_000, 4).g;
            let d = absorbed(&g);
            let (a2, a1) = (absorbed(&ClusterGeometry::of_box(&b2)), absorbed(&ClusterGeometry::of_box(&b1)));
            assert!((a1 - d).abs() < 0.015, "pitch {pitch}: method 1 absorbs {a1}, the cluster {d}");
            assert!(a2 < d && b2.mean_rho().g <= 0.6 + 1e-12, "pitch {pitch}: method 2 absorbs {a2} of {d}");
            if pitch == 0.25 {
                assert!(b1.mean_rho().g > 0.65, "method 1 reflectance {:?}", b1.mean_rho());
            }
            errors.push((d - a2) / d);
        }
        assert!(errors.windows(2).all(|w| w[1] < w[0]), "method 2 relative errors {errors:?}");
        assert!(errors[3] < 0.15, "method 2 relative errors {errors:?}");
    }

    /// The same cluster simplifies to the same box, bit for bit.
    #[test]
    fn boxes_are_deterministic() {
        let scene = cubes(3, 0.1, 0.2, 0.5);
        let g = ClusterGeometry::of_surfaces(&scene, &all(&scene));
        assert_eq!(shrunk_box(&g, g.bounds(), 512, 9), shrunk_box(&g, g.bounds(), 512, 9));
        assert_eq!(escape_box(&g, g.bounds(), 512, 9), escape_box(&g, g.bounds(), 512, 9));
    }
}
