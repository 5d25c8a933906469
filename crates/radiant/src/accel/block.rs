//! BVH leaves: triangles packed [`LANES`] to a block in structure-of-arrays
//! form, and the watertight test of [`super::triangle`] run on all lanes of
//! a block at once.
//!
//! Woop et al.'s test (2013, JCGT 2(1)) shears each vertex into the ray's
//! frame; with the coordinates stored by axis, the ray's axis permutation
//! (`kx`, `ky`, `kz`) picks whole rows, so the per-lane work is the paper's
//! arithmetic alone and compiles to one SIMD instruction per operation
//! for four triangles (Embree's leaves hold four triangles in the same
//! form: Wald et al. 2014). Each lane performs exactly the operations of
//! the scalar [`WatertightRay`](super::triangle::WatertightRay), in the
//! same order and without fused multiply-adds, so a block returns the same
//! bits (t, u, v) as the scalar test, and stays watertight for the same
//! reason: an edge function depends on its edge's two vertices only.

use super::Vec3f;
use super::triangle::{Shear, TriangleHit, edge_f64};

/// Triangles per block.
pub(crate) const LANES: usize = 4;

/// Up to [`LANES`] triangles, `p[vertex][axis][lane]`, and the caller's
/// index of each (kept beside the vertices: a separate index array would
/// cost every closest hit one more cache miss). Lanes past a leaf's count
/// repeat its last triangle and are masked off by the count.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub(crate) struct TriangleBlock {
    pub p: [[[f32; LANES]; 3]; 3],
    pub id: [u32; LANES],
}

impl TriangleBlock {
    /// Packs `triangles[i]` for the `1..=LANES` indices `ids`.
    fn pack(triangles: &[[Vec3f; 3]], ids: &[u32]) -> TriangleBlock {
        let mut p = [[[0.0; LANES]; 3]; 3];
        let mut id = [0; LANES];
        for lane in 0..LANES {
            id[lane] = ids[lane.min(ids.len() - 1)];
            for (vertex, point) in triangles[id[lane] as usize].iter().enumerate() {
                for axis in 0..3 {
                    p[vertex][axis][lane] = point[axis];
                }
            }
        }
        TriangleBlock { p, id }
    }
}

/// Packs `triangles[order[k]]` for `k` in each range `first..first + count`
/// into consecutive blocks; returns the blocks and for each range its first
/// block.
pub(crate) fn pack(
    triangles: &[[Vec3f; 3]],
    order: &[u32],
    ranges: impl Iterator<Item = (usize, usize)>,
) -> (Vec<TriangleBlock>, Vec<u32>) {
    let (mut blocks, mut firsts) = (Vec::new(), Vec::new());
    for (first, count) in ranges {
        firsts.push(blocks.len() as u32);
        blocks
            .extend(order[first..first + count].chunks(LANES).map(|ids| TriangleBlock::pack(triangles, ids)));
    }
    (blocks, firsts)
}

/// The per-ray constants of the block test: the shear, and the origin
/// permuted to `(o[kx], o[ky], o[kz])`.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct BlockRay {
    pub shear: Shear,
    pub origin: [f32; 3],
    pub t_min: f32,
}

/// The edge functions V, W (paper, Fig. 6), 1 / det with det = U + V + W,
/// the distance `t = T / det` and the acceptance of every lane.
struct Lanes {
    v: [f32; LANES],
    w: [f32; LANES],
    inv_det: [f32; LANES],
    t: [f32; LANES],
    hit: [bool; LANES],
}

impl BlockRay {
    /// `None` for a ray that hits nothing (see [`Shear::new`]).
    #[inline(always)]
    pub fn new(origin: Vec3f, direction: Vec3f, t_min: f32) -> Option<BlockRay> {
        let ray = super::Ray { origin, direction, t_min, t_max: f32::INFINITY };
        let shear = Shear::new(&ray)?;
        let [kx, ky, kz] = shear.k;
        Some(BlockRay { origin: [origin[kx], origin[ky], origin[kz]], shear, t_min })
    }

    /// The closest hit among the first `count` lanes with `t` in
    /// `(t_min, t_max)`: its lane and hit.
    #[inline(always)]
    pub fn closest(&self, block: &TriangleBlock, count: usize, t_max: f32) -> Option<(usize, TriangleHit)> {
        let lanes = self.lanes(block, count, t_max)?;
        let mut best: Option<usize> = None;
        for l in (0..LANES).filter(|&l| lanes.hit[l]) {
            if best.is_none_or(|b| lanes.t[l] < lanes.t[b]) {
                best = Some(l);
            }
        }
        let l = best?;
        let inv = lanes.inv_det[l];
        Some((l, TriangleHit { t: lanes.t[l], u: lanes.v[l] * inv, v: lanes.w[l] * inv }))
    }

    /// True when one of the first `count` lanes is hit in `(t_min, t_max)`.
    #[inline(always)]
    pub fn any(&self, block: &TriangleBlock, count: usize, t_max: f32) -> bool {
        self.lanes(block, count, t_max).is_some_and(|lanes| lanes.hit.contains(&true))
    }

    /// Vertex `vertex` of every lane, translated to the origin and sheared:
    /// `(x, y, z)` rows.
    #[inline(always)]
    fn sheared(&self, block: &TriangleBlock, vertex: usize) -> [[f32; LANES]; 3] {
        let Shear { k: [kx, ky, kz], s: [sx, sy, sz] } = self.shear;
        let [ox, oy, oz] = self.origin;
        let p = &block.p[vertex];
        // Whole rows by axis: one vector load each.
        let (px, py, pz) = (p[kx], p[ky], p[kz]);
        let mut out = [[0.0; LANES]; 3];
        for l in 0..LANES {
            let dz = pz[l] - oz;
            out[0][l] = (px[l] - ox) - sx * dz;
            out[1][l] = (py[l] - oy) - sy * dz;
            out[2][l] = sz * dz;
        }
        out
    }

    /// The lanes' edge functions and hits; `None` when no lane's edge
    /// functions agree in sign (the ray misses every triangle).
    #[inline(always)]
    fn lanes(&self, block: &TriangleBlock, count: usize, t_max: f32) -> Option<Lanes> {
        let [ax, ay, az] = self.sheared(block, 0);
        let [bx, by, bz] = self.sheared(block, 1);
        let [cx, cy, cz] = self.sheared(block, 2);
        let (mut u, mut v, mut w) = ([0.0f32; LANES], [0.0f32; LANES], [0.0f32; LANES]);
        let mut tie = false;
        for l in 0..LANES {
            u[l] = cx[l] * by[l] - cy[l] * bx[l];
            v[l] = ax[l] * cy[l] - ay[l] * cx[l];
            w[l] = bx[l] * ay[l] - by[l] * ax[l];
            tie |= (u[l] == 0.0) | (v[l] == 0.0) | (w[l] == 0.0);
        }
        if tie {
            for l in 0..LANES {
                if u[l] == 0.0 || v[l] == 0.0 || w[l] == 0.0 {
                    u[l] = edge_f64(cx[l], cy[l], bx[l], by[l]);
                    v[l] = edge_f64(ax[l], ay[l], cx[l], cy[l]);
                    w[l] = edge_f64(bx[l], by[l], ax[l], ay[l]);
                }
            }
        }
        let mut inside = [false; LANES];
        for l in 0..LANES {
            let negative = (u[l] < 0.0) | (v[l] < 0.0) | (w[l] < 0.0);
            inside[l] = !(negative & ((u[l] > 0.0) | (v[l] > 0.0) | (w[l] > 0.0))) & (l < count);
        }
        if !inside.contains(&true) {
            return None;
        }
        let (mut inv_det, mut t, mut hit) = ([0.0f32; LANES], [0.0f32; LANES], [false; LANES]);
        for l in 0..LANES {
            // As the scalar test: t = T * (1 / det), then the range.
            inv_det[l] = 1.0 / (u[l] + v[l] + w[l]);
            t[l] = (u[l] * az[l] + v[l] * bz[l] + w[l] * cz[l]) * inv_det[l];
            hit[l] = inside[l] & (t[l] > self.t_min) & (t[l] < t_max);
        }
        Some(Lanes { v, w, inv_det, t, hit })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::Ray;
    use crate::accel::triangle::WatertightRay;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    /// A point with coordinates in `[-1, 1)`, snapped to a grid of 1/8 for
    /// every third call so that rays also pass exactly through vertices
    /// and edges (the f64 tie path).
    fn point(rng: &mut Pcg64, k: usize) -> Vec3f {
        let p = Vec3f::new(rng.random(), rng.random(), rng.random()) * 2.0 - Vec3f::ONE;
        if k.is_multiple_of(3) { (p * 8.0).round() / 8.0 } else { p }
    }

    #[test]
    fn block_test_gives_the_scalar_tests_bits() {
        let mut rng = Pcg64::seed_from_u64(5);
        for k in 0..20_000 {
            let count = 1 + k % LANES;
            let tris: Vec<[Vec3f; 3]> = (0..count).map(|_| [0, 1, 2].map(|_| point(&mut rng, k))).collect();
            let block = TriangleBlock::pack(&tris, &(0..count as u32).collect::<Vec<_>>());
            let origin = point(&mut rng, k) * 2.0;
            let ray = Ray { origin, direction: point(&mut rng, k) - origin, t_min: 0.0, t_max: 1.5 };
            let (Some(scalar), Some(fast)) =
                (WatertightRay::new(&ray), BlockRay::new(ray.origin, ray.direction, ray.t_min))
            else {
                continue;
            };
            // The scalar closest hit: first triangle wins a tie, as in the block.
            let mut slow: Option<(usize, TriangleHit)> = None;
            for (lane, tri) in tris.iter().enumerate() {
                let h = scalar.intersect(tri, ray.t_max);
                if let Some(h) = h.filter(|h| slow.is_none_or(|(_, s)| h.t < s.t)) {
                    slow = Some((lane, h));
                }
            }
            assert_eq!(fast.closest(&block, count, ray.t_max), slow, "{tris:?} {ray:?}");
            assert_eq!(fast.any(&block, count, ray.t_max), slow.is_some(), "{tris:?} {ray:?}");
        }
    }
}
