//! The AVX2 kernels of [`super::kernels::Avx2`]: the eight boxes of a node
//! in one 256-bit pass, the four triangles of a block in one 128-bit pass.
//!
//! Each lane performs the operations of the portable code
//! ([`WideSlabRay::hit`], [`BlockRay::closest`]) in the same order with the
//! same IEEE rounding (`maxps`/`minps` return their second operand unless
//! the first is greater/smaller, exactly like [`super::aabb::fmax`] and
//! `fmin`), so the results have the same bits. The rare blocks where an
//! edge function rounds to zero are handed to the portable code, which
//! resolves the tie in `f64`. Every `t` of a lane hit lies in the ray's
//! range, so none is NaN and the least is found with `minps`.
//!
//! Every function here is an `unsafe fn` forced inline into the traversal
//! that [`super::kernels::Avx2`] compiles for AVX2 (a `#[target_feature]`
//! function cannot be forced inline, and LLVM declined to inline the block
//! test, at a cost of 15-25 % on small scenes): their one safety condition
//! is that the CPU has AVX2.

use super::aabb::FAR_SCALE;
use super::block::{BlockRay, LANES, TriangleBlock};
use super::triangle::{Shear, TriangleHit};
use super::wide::{WIDTH, WideNode, WideSlabRay};
use std::arch::x86_64::*;

/// `(planes - o) * inv` for the eight lanes of one row of a node.
///
/// # Safety
///
/// The CPU must have AVX2.
#[inline(always)]
unsafe fn distances(planes: &[f32; WIDTH], o: f32, inv: f32) -> __m256 {
    // SAFETY: AVX2 by the contract; a row holds eight floats, 32-byte
    // aligned (64-byte aligned nodes, rows at multiples of 32 bytes).
    unsafe {
        let p = _mm256_load_ps(planes.as_ptr());
        _mm256_mul_ps(_mm256_sub_ps(p, _mm256_set1_ps(o)), _mm256_set1_ps(inv))
    }
}

/// [`WideSlabRay::hit`]: entry distances and the mask of boxes hit.
///
/// # Safety
///
/// The CPU must have AVX2.
#[inline(always)]
pub(crate) unsafe fn node_hits(ray: &WideSlabRay, node: &WideNode, t_max: f32) -> ([f32; WIDTH], u32) {
    let (o, inv) = (ray.slab.origin, ray.slab.inv_dir);
    // SAFETY: AVX2 by the contract; `out` holds eight floats.
    unsafe {
        let nx = distances(ray.planes(node, 0, true), o.x, inv.x);
        let ny = distances(ray.planes(node, 1, true), o.y, inv.y);
        let nz = distances(ray.planes(node, 2, true), o.z, inv.z);
        let fx = distances(ray.planes(node, 0, false), o.x, inv.x);
        let fy = distances(ray.planes(node, 1, false), o.y, inv.y);
        let fz = distances(ray.planes(node, 2, false), o.z, inv.z);
        let t_near = _mm256_max_ps(_mm256_max_ps(nx, ny), nz);
        let t_far = _mm256_min_ps(_mm256_min_ps(fx, fy), fz);
        let enter = _mm256_max_ps(t_near, _mm256_set1_ps(ray.slab.t_min));
        let limit = _mm256_min_ps(_mm256_mul_ps(t_far, _mm256_set1_ps(FAR_SCALE)), _mm256_set1_ps(t_max));
        let hit = _mm256_cmp_ps::<_CMP_LE_OQ>(enter, limit);
        let mut out = [0.0f32; WIDTH];
        _mm256_storeu_ps(out.as_mut_ptr(), enter);
        (out, _mm256_movemask_ps(hit) as u32)
    }
}

/// One vertex of the four lanes, translated to the ray origin and sheared
/// (`BlockRay::sheared`): `(x, y, z)`.
///
/// # Safety
///
/// The CPU must have AVX2.
#[inline(always)]
unsafe fn sheared(ray: &BlockRay, block: &TriangleBlock, vertex: usize) -> [__m128; 3] {
    let Shear { k: [kx, ky, kz], s: [sx, sy, sz] } = ray.shear;
    let [ox, oy, oz] = ray.origin;
    let p = &block.p[vertex];
    // SAFETY: AVX2 by the contract; each row holds four floats, 16-byte
    // aligned in the block.
    unsafe {
        let (px, py, pz) =
            (_mm_load_ps(p[kx].as_ptr()), _mm_load_ps(p[ky].as_ptr()), _mm_load_ps(p[kz].as_ptr()));
        let dz = _mm_sub_ps(pz, _mm_set1_ps(oz));
        [
            _mm_sub_ps(_mm_sub_ps(px, _mm_set1_ps(ox)), _mm_mul_ps(_mm_set1_ps(sx), dz)),
            _mm_sub_ps(_mm_sub_ps(py, _mm_set1_ps(oy)), _mm_mul_ps(_mm_set1_ps(sy), dz)),
            _mm_mul_ps(_mm_set1_ps(sz), dz),
        ]
    }
}

/// `px * qy - py * qx`, lane by lane.
///
/// # Safety
///
/// The CPU must have AVX2.
#[inline(always)]
unsafe fn edge(px: __m128, py: __m128, qx: __m128, qy: __m128) -> __m128 {
    // SAFETY: AVX2 by the contract.
    unsafe { _mm_sub_ps(_mm_mul_ps(px, qy), _mm_mul_ps(py, qx)) }
}

/// The outcome of the four-lane test.
enum Lanes {
    /// No lane is hit.
    Miss,
    /// An edge function rounded to zero: the portable code decides.
    Tie,
    /// `hit` is the mask of lanes hit, `t` their distances, `v * inv_det`
    /// and `w * inv_det` their barycentrics.
    Hits { hit: __m128, v: __m128, w: __m128, inv_det: __m128, t: __m128 },
}

/// The lanes of `BlockRay::lanes`, four at a time.
///
/// # Safety
///
/// The CPU must have AVX2.
#[inline(always)]
unsafe fn lanes(ray: &BlockRay, block: &TriangleBlock, count: usize, t_max: f32) -> Lanes {
    // SAFETY: AVX2 by the contract.
    unsafe {
        let [ax, ay, az] = sheared(ray, block, 0);
        let [bx, by, bz] = sheared(ray, block, 1);
        let [cx, cy, cz] = sheared(ray, block, 2);
        let u = edge(cx, cy, bx, by);
        let v = edge(ax, ay, cx, cy);
        let w = edge(bx, by, ax, ay);
        let zero = _mm_setzero_ps();
        let tie = _mm_or_ps(_mm_or_ps(_mm_cmpeq_ps(u, zero), _mm_cmpeq_ps(v, zero)), _mm_cmpeq_ps(w, zero));
        if _mm_movemask_ps(tie) != 0 {
            return Lanes::Tie;
        }
        let negative =
            _mm_or_ps(_mm_or_ps(_mm_cmplt_ps(u, zero), _mm_cmplt_ps(v, zero)), _mm_cmplt_ps(w, zero));
        let positive =
            _mm_or_ps(_mm_or_ps(_mm_cmpgt_ps(u, zero), _mm_cmpgt_ps(v, zero)), _mm_cmpgt_ps(w, zero));
        let in_use =
            _mm_castsi128_ps(_mm_cmpgt_epi32(_mm_set1_epi32(count as i32), _mm_set_epi32(3, 2, 1, 0)));
        let inside = _mm_andnot_ps(_mm_and_ps(negative, positive), in_use);
        if _mm_movemask_ps(inside) == 0 {
            return Lanes::Miss;
        }
        let inv_det = _mm_div_ps(_mm_set1_ps(1.0), _mm_add_ps(_mm_add_ps(u, v), w));
        let t_scaled = _mm_add_ps(_mm_add_ps(_mm_mul_ps(u, az), _mm_mul_ps(v, bz)), _mm_mul_ps(w, cz));
        let t = _mm_mul_ps(t_scaled, inv_det);
        let in_range =
            _mm_and_ps(_mm_cmpgt_ps(t, _mm_set1_ps(ray.t_min)), _mm_cmplt_ps(t, _mm_set1_ps(t_max)));
        let hit = _mm_and_ps(inside, in_range);
        if _mm_movemask_ps(hit) == 0 {
            return Lanes::Miss;
        }
        Lanes::Hits { hit, v, w, inv_det, t }
    }
}

/// [`BlockRay::closest`]: the first lane of least `t` among those hit.
///
/// # Safety
///
/// The CPU must have AVX2.
#[inline(always)]
pub(crate) unsafe fn block_closest(
    ray: &BlockRay,
    block: &TriangleBlock,
    count: usize,
    t_max: f32,
) -> Option<(usize, TriangleHit)> {
    // SAFETY: AVX2 by the contract; each row of `out` holds four floats.
    unsafe {
        let (hit, v, w, inv, t) = match lanes(ray, block, count, t_max) {
            Lanes::Miss => return None,
            Lanes::Tie => return ray.closest(block, count, t_max),
            Lanes::Hits { hit, v, w, inv_det, t } => (hit, v, w, inv_det, t),
        };
        let candidates = _mm_blendv_ps(_mm_set1_ps(f32::INFINITY), t, hit);
        let pairs = _mm_min_ps(candidates, _mm_shuffle_ps::<0b10_11_00_01>(candidates, candidates));
        let least = _mm_min_ps(pairs, _mm_shuffle_ps::<0b01_00_11_10>(pairs, pairs));
        let lane =
            _mm_movemask_ps(_mm_and_ps(_mm_cmpeq_ps(candidates, least), hit)).trailing_zeros() as usize;
        let mut out = [[0.0f32; LANES]; 4];
        for (row, value) in out.iter_mut().zip([t, v, w, inv]) {
            _mm_storeu_ps(row.as_mut_ptr(), value);
        }
        let [t, v, w, inv] = out;
        Some((lane, TriangleHit { t: t[lane], u: v[lane] * inv[lane], v: w[lane] * inv[lane] }))
    }
}

/// [`BlockRay::any`]: whether a lane is hit.
///
/// # Safety
///
/// The CPU must have AVX2.
#[inline(always)]
pub(crate) unsafe fn block_any(ray: &BlockRay, block: &TriangleBlock, count: usize, t_max: f32) -> bool {
    // SAFETY: AVX2 by the contract.
    match unsafe { lanes(ray, block, count, t_max) } {
        Lanes::Miss => false,
        Lanes::Tie => ray.any(block, count, t_max),
        Lanes::Hits { .. } => true,
    }
}
