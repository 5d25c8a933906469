//! Monte Carlo ray-cast form factors: the independent, occlusion-aware
//! check of the hemi-cube.
//!
//! From patch i, `samples` rays leave points uniformly distributed over its
//! area in cosine-weighted directions (Malley's method: uniform points on
//! the unit disk lifted to the hemisphere). A ray leaving dA_i in direction
//! ω with pdf cos θ / π carries the fraction (cos θ / π) dω of the diffuse
//! energy leaving i, so the probability that it first hits the front side of
//! patch j is exactly F_ij (Rushmeier, Baum & Hall 1991, with visibility). Hence
//!
//! F_ij ≈ n_j / N,
//!
//! an unbiased binomial estimate with standard error sqrt(F_ij (1 - F_ij) / N)
//! ([`standard_error`]); stratifying the points over the patch only lowers
//! it. Rays that hit a back side or escape the mesh carry energy to no
//! patch, so a row sums to 1 exactly (in counts) inside a closed enclosure.
//!
//! Every random number of sample k of shooter i comes from a stream seeded
//! by `(seed, i, k)`: rows do not depend on the thread or the order in
//! which they are computed.

use super::{FormFactorEngine, FormFactorRow};
use crate::accel::{Bvh, BvhError, Ray, RayCaster};
use crate::geom::{Mesh, Vec3};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg32;

/// Ray origins move this fraction of their largest coordinate off the patch.
const ORIGIN_OFFSET: f64 = 1e-5;

/// The standard error sqrt(F (1 - F) / N) of a ray-cast factor `f` from
/// `samples` rays (binomial; an upper bound under stratification).
pub fn standard_error(f: f64, samples: u32) -> f64 {
    (f * (1.0 - f) / samples.max(1) as f64).sqrt()
}

/// Ray-cast form factors over a mesh, closest hits found with a [`Bvh`].
#[derive(Debug)]
pub struct RayCastEngine<'a> {
    mesh: &'a Mesh,
    bvh: Bvh,
    /// Patch of each triangle of the BVH.
    triangle_patch: Vec<u32>,
    samples: u32,
    seed: u64,
    /// Size of the scene (largest coordinate magnitude), the floor of the
    /// scale of the ray origin offset.
    scale: f64,
}

/// Per-thread hit counts of one row.
#[derive(Clone, Debug)]
pub struct RayCastWorkspace {
    counts: Vec<u32>,
    touched: Vec<u32>,
}

impl<'a> RayCastEngine<'a> {
    /// Builds the BVH over the patches of `mesh` (a quadrilateral patch is
    /// two triangles). `samples` rays per row (at least 1); `seed` picks the
    /// random streams.
    ///
    /// # Panics
    ///
    /// For meshes beyond the BVH's 2^27 triangles; see [`RayCastEngine::try_new`].
    pub fn new(mesh: &'a Mesh, samples: u32, seed: u64) -> RayCastEngine<'a> {
        match RayCastEngine::try_new(mesh, samples, seed) {
            Ok(engine) => engine,
            Err(e) => panic!("{e}"),
        }
    }

    /// [`RayCastEngine::new`], failing instead of panicking on meshes too
    /// large for the BVH.
    pub fn try_new(mesh: &'a Mesh, samples: u32, seed: u64) -> Result<RayCastEngine<'a>, BvhError> {
        let mut triangles = Vec::with_capacity(2 * mesh.patches().len());
        let mut triangle_patch = Vec::with_capacity(triangles.capacity());
        for (j, patch) in mesh.patches().iter().enumerate() {
            for t in patch.polygon.triangles() {
                triangles.push(t.map(|p| p.as_vec3()));
                triangle_patch.push(j as u32);
            }
        }
        let bounds = mesh.bounds();
        let scale =
            if bounds.is_empty() { 1.0 } else { bounds.min.abs().max(bounds.max.abs()).max_element() };
        Ok(RayCastEngine {
            mesh,
            bvh: Bvh::try_new(&triangles)?,
            triangle_patch,
            samples: samples.max(1),
            seed,
            scale,
        })
    }

    /// Rays per row.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// The ray of sample `k` of patch `shooter`.
    fn sample_ray(&self, shooter: usize, k: u32) -> Ray {
        self.sample_ray_of(shooter, k, self.samples)
    }

    /// The ray of sample `k` of `samples` (the stratification) from patch
    /// `shooter`: a uniform point on it, a cosine-distributed direction.
    pub(crate) fn sample_ray_of(&self, shooter: usize, k: u32, samples: u32) -> Ray {
        let patch = &self.mesh.patches()[shooter];
        let mut rng = Pcg32::seed_from_u64(stream_seed(self.seed, shooter as u64, k as u64));
        let (u, v) = stratified(k, samples, rng.random(), rng.random());
        let point = point_on_polygon(patch.polygon.vertices(), u, v);
        let direction = cosine_direction(patch.normal, rng.random(), rng.random());
        Ray::new(self.lifted(point, patch.normal), direction.as_vec3())
    }

    /// `point` moved off its patch along `normal`, in f32: the f32 origin
    /// is off by ~6e-8 of its largest coordinate; moving it ~170 times
    /// that along the normal keeps every ray off its own patch (a hit
    /// there would need t < 0).
    pub(crate) fn lifted(&self, point: Vec3, normal: Vec3) -> crate::accel::Vec3f {
        let offset = ORIGIN_OFFSET * point.abs().max_element().max(1e-3 * self.scale);
        (point + offset * normal).as_vec3()
    }

    /// The first patch `ray` hits, with the hit, if any.
    pub(crate) fn first_hit(&self, ray: &Ray) -> Option<(usize, crate::accel::Hit)> {
        self.bvh.intersect(ray).map(|hit| (self.triangle_patch[hit.triangle as usize] as usize, hit))
    }
}

impl FormFactorEngine for RayCastEngine<'_> {
    type Workspace = RayCastWorkspace;

    fn mesh(&self) -> &Mesh {
        self.mesh
    }

    fn workspace(&self) -> RayCastWorkspace {
        RayCastWorkspace { counts: vec![0; self.mesh.patches().len()], touched: Vec::new() }
    }

    fn row(&self, shooter: usize, ws: &mut RayCastWorkspace, row: &mut FormFactorRow) {
        row.clear();
        let patches = self.mesh.patches();
        for k in 0..self.samples {
            let ray = self.sample_ray(shooter, k);
            let Some(hit) = self.bvh.intersect(&ray) else { continue };
            let j = self.triangle_patch[hit.triangle as usize];
            // Receivers absorb on their front side only.
            if ray.direction.dot(patches[j as usize].normal.as_vec3()) >= 0.0 {
                continue;
            }
            if ws.counts[j as usize] == 0 {
                ws.touched.push(j);
            }
            ws.counts[j as usize] += 1;
        }
        let n = self.samples as f64;
        for j in ws.touched.drain(..) {
            row.add(j as usize, ws.counts[j as usize] as f64 / n);
            ws.counts[j as usize] = 0;
        }
    }
}

/// A 64-bit seed for the stream of `(seed, shooter, sample)`: SplitMix64's
/// finaliser (Steele et al. 2014) applied to each part in turn.
fn stream_seed(seed: u64, shooter: u64, sample: u64) -> u64 {
    let mix = |mut z: u64| {
        z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    mix(mix(mix(seed) ^ shooter) ^ sample)
}

/// Sample `k` of `n` in the unit square: jittered in an m x m grid
/// (m = floor(sqrt n)) for the first m² samples, uniform after.
fn stratified(k: u32, n: u32, jx: f64, jy: f64) -> (f64, f64) {
    let m = (n as f64).sqrt() as u32;
    if k >= m * m {
        return (jx, jy);
    }
    (((k % m) as f64 + jx) / m as f64, ((k / m) as f64 + jy) / m as f64)
}

/// Maps the unit square uniformly by area onto a convex 3- or 4-gon: a
/// quadrilateral is the fan of two triangles, chosen by area along `u`.
fn point_on_polygon(v: &[Vec3], u: f64, w: f64) -> Vec3 {
    if v.len() == 3 {
        return point_on_triangle(v[0], v[1], v[2], u, w);
    }
    let a0 = (v[1] - v[0]).cross(v[2] - v[0]).length();
    let a1 = (v[2] - v[0]).cross(v[3] - v[0]).length();
    let p = a0 / (a0 + a1);
    if u < p {
        point_on_triangle(v[0], v[1], v[2], u / p, w)
    } else {
        point_on_triangle(v[0], v[2], v[3], ((u - p) / (1.0 - p)).min(1.0), w)
    }
}

/// Uniform point on a triangle (Shirley & Chiu's square-to-triangle map:
/// barycentrics 1 - sqrt(u), sqrt(u) (1 - w), sqrt(u) w).
fn point_on_triangle(a: Vec3, b: Vec3, c: Vec3, u: f64, w: f64) -> Vec3 {
    let s = u.sqrt();
    a * (1.0 - s) + b * (s * (1.0 - w)) + c * (s * w)
}

/// A cosine-distributed direction around `normal` (Malley's method).
fn cosine_direction(normal: Vec3, u: f64, w: f64) -> Vec3 {
    let r = u.sqrt();
    let phi = std::f64::consts::TAU * w;
    let (s, c) = phi.sin_cos();
    let (t, b) = normal.any_orthonormal_pair();
    r * c * t + r * s * b + (1.0 - u).max(0.0).sqrt() * normal
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Subdivision;

    fn square(mesh: &mut Mesh, name: &str, corners: [Vec3; 4]) {
        let s = mesh.add_surface(name);
        mesh.add_polygon(s, &corners).unwrap();
    }

    /// Two unit squares facing each other across distance `d`.
    fn opposed(d: f64) -> Mesh {
        let mut m = Mesh::new();
        let p = |x: f64, y: f64, z: f64| Vec3::new(x, y, z);
        square(&mut m, "bottom", [p(0., 0., 0.), p(1., 0., 0.), p(1., 1., 0.), p(0., 1., 0.)]);
        square(&mut m, "top", [p(0., 0., d), p(0., 1., d), p(1., 1., d), p(1., 0., d)]);
        m
    }

    /// The unit cube seen from inside (faces counter-clockwise from inside).
    fn closed_cube() -> Mesh {
        let mut m = Mesh::new();
        let p = |x: f64, y: f64, z: f64| Vec3::new(x, y, z);
        square(&mut m, "z0", [p(0., 0., 0.), p(1., 0., 0.), p(1., 1., 0.), p(0., 1., 0.)]);
        square(&mut m, "z1", [p(0., 0., 1.), p(0., 1., 1.), p(1., 1., 1.), p(1., 0., 1.)]);
        square(&mut m, "y0", [p(0., 0., 0.), p(0., 0., 1.), p(1., 0., 1.), p(1., 0., 0.)]);
        square(&mut m, "y1", [p(0., 1., 0.), p(1., 1., 0.), p(1., 1., 1.), p(0., 1., 1.)]);
        square(&mut m, "x0", [p(0., 0., 0.), p(0., 1., 0.), p(0., 1., 1.), p(0., 0., 1.)]);
        square(&mut m, "x1", [p(1., 0., 0.), p(1., 0., 1.), p(1., 1., 1.), p(1., 1., 0.)]);
        m
    }

    fn row_of(engine: &RayCastEngine, shooter: usize) -> FormFactorRow {
        let mut row = FormFactorRow::new(engine.mesh().patches().len());
        engine.row(shooter, &mut engine.workspace(), &mut row);
        row
    }

    /// Howell's catalogue C-11 (parallel equal squares, side/distance 1).
    const OPPOSED_UNIT_SQUARES: f64 = 0.19982;
    /// Howell's catalogue C-14 (perpendicular unit squares sharing an edge).
    const ADJACENT_UNIT_SQUARES: f64 = 0.20004;

    #[test]
    fn opposed_unit_squares_match_howell_c11() {
        let mesh = opposed(1.0);
        let samples = 40_000;
        let engine = RayCastEngine::new(&mesh, samples, 1);
        for (i, j) in [(0, 1), (1, 0)] {
            let row = row_of(&engine, i);
            let f = row.values()[j];
            let sigma = standard_error(OPPOSED_UNIT_SQUARES, samples);
            assert!((f - OPPOSED_UNIT_SQUARES).abs() < 4.0 * sigma, "F_{i}{j} = {f}, sigma {sigma}");
            assert_eq!(row.values()[i], 0.0, "a plane patch never sees itself");
        }
    }

    #[test]
    fn closed_cube_rows_sum_to_one_and_match_howell() {
        let mesh = closed_cube();
        let samples = 20_000;
        let engine = RayCastEngine::new(&mesh, samples, 5);
        let adjacent = standard_error(ADJACENT_UNIT_SQUARES, samples);
        for i in 0..6 {
            let row = row_of(&engine, i);
            // Counts sum to N exactly; the f64 sum of n_j / N rounds.
            assert!((row.sum() - 1.0).abs() < 1e-12, "row {i} sums to {}", row.sum());
            let opposite = i ^ 1;
            let f = row.values()[opposite];
            let sigma = standard_error(OPPOSED_UNIT_SQUARES, samples);
            assert!((f - OPPOSED_UNIT_SQUARES).abs() < 4.0 * sigma, "F_{i},{opposite} = {f}");
            for j in (0..6).filter(|&j| j != i && j != opposite) {
                let f = row.values()[j];
                assert!((f - ADJACENT_UNIT_SQUARES).abs() < 4.0 * adjacent, "F_{i},{j} = {f}");
            }
        }
        let fine = mesh.subdivided(Subdivision { factor: 4, max_area: None });
        let engine = RayCastEngine::new(&fine, 1000, 9);
        for i in [0, 17, 50, 95] {
            assert!((row_of(&engine, i).sum() - 1.0).abs() < 1e-12, "subdivided row {i}");
        }
    }

    #[test]
    fn a_blocker_between_the_squares_stops_every_ray() {
        let mut mesh = opposed(1.0);
        let p = |x: f64, y: f64| Vec3::new(x, y, 0.5);
        // Wide enough that a cosine ray passes its edge with probability
        // (0.5 / 1e4)^2 = 2.5e-9.
        let w = 1e4;
        square(&mut mesh, "blocker", [p(-w, -w), p(w, -w), p(w, w), p(-w, w)]);
        let engine = RayCastEngine::new(&mesh, 2000, 3);
        let row = row_of(&engine, 0);
        assert_eq!(row.values()[1], 0.0);
        // The blocker is hit on its back side from below: no energy arrives.
        assert_eq!(row.sum(), 0.0);
        let row = row_of(&engine, 1);
        assert!((row.values()[2] - 1.0).abs() < 1e-12, "all of the top's energy reaches the blocker");
    }

    #[test]
    fn the_same_seed_gives_the_same_row() {
        let mesh = closed_cube();
        let a = RayCastEngine::new(&mesh, 500, 42);
        let b = RayCastEngine::new(&mesh, 500, 42);
        let c = RayCastEngine::new(&mesh, 500, 43);
        assert_eq!(row_of(&a, 2).values(), row_of(&b, 2).values());
        assert_ne!(row_of(&a, 2).values(), row_of(&c, 2).values());
    }
}
