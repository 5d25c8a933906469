//! The two kernels of the traversal, the eight-box node test and the
//! four-triangle block test, for each instruction set: [`Portable`] (plain
//! Rust, any CPU; the slow twin) and, on x86-64 CPUs that have it,
//! [`Avx2`] (`std::arch` intrinsics, [`super::simd`]). All return the same
//! bits: the same IEEE operations in the same order, no fused
//! multiply-adds.

use super::block::{BlockRay, TriangleBlock};
use super::traverse::Query;
use super::triangle::TriangleHit;
use super::wide::{WIDTH, WideNode, WideSlabRay};
use super::{Bvh, Ray};

/// The per-node and per-block tests the traversal calls.
pub(crate) trait Kernels: Copy {
    /// Entry distances of the node's children and the mask (bit = lane)
    /// of those whose box the ray meets within `(t_min, t_max)`.
    fn node(self, ray: &WideSlabRay, node: &WideNode, t_max: f32) -> ([f32; WIDTH], u32);

    /// The closest hit among the first `count` lanes of a block.
    fn closest(
        self,
        ray: &BlockRay,
        block: &TriangleBlock,
        count: usize,
        t_max: f32,
    ) -> Option<(usize, TriangleHit)>;

    /// True when one of the first `count` lanes is hit.
    fn any(self, ray: &BlockRay, block: &TriangleBlock, count: usize, t_max: f32) -> bool;
}

/// Plain Rust, one lane at a time as written (the compiler may vectorise).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Portable;

impl Kernels for Portable {
    #[inline(always)]
    fn node(self, ray: &WideSlabRay, node: &WideNode, t_max: f32) -> ([f32; WIDTH], u32) {
        ray.hit(node, t_max)
    }

    #[inline(always)]
    fn closest(
        self,
        ray: &BlockRay,
        block: &TriangleBlock,
        count: usize,
        t_max: f32,
    ) -> Option<(usize, TriangleHit)> {
        ray.closest(block, count, t_max)
    }

    #[inline(always)]
    fn any(self, ray: &BlockRay, block: &TriangleBlock, count: usize, t_max: f32) -> bool {
        ray.any(block, count, t_max)
    }
}

/// AVX2 intrinsics; a value exists only on a CPU that has AVX2.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct Avx2(());

#[cfg(target_arch = "x86_64")]
impl Avx2 {
    /// `Some` when this CPU has AVX2.
    #[inline(always)]
    pub fn detect() -> Option<Avx2> {
        std::arch::is_x86_feature_detected!("avx2").then_some(Avx2(()))
    }

    /// [`Bvh::query`] compiled for AVX2.
    #[inline(always)]
    pub fn query<Q: Query>(self, bvh: &Bvh, ray: &Ray) -> Q::Answer {
        // SAFETY: `self` exists, so the CPU has AVX2.
        unsafe { query_avx2::<Q>(self, bvh, ray) }
    }

    /// [`Bvh::query_many`] compiled for AVX2.
    #[inline(always)]
    pub fn query_many<Q: Query>(self, bvh: &Bvh, rays: &[Ray], answers: &mut [Q::Answer]) {
        // SAFETY: `self` exists, so the CPU has AVX2.
        unsafe { query_many_avx2::<Q>(self, bvh, rays, answers) }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn query_avx2<Q: Query>(kernels: Avx2, bvh: &Bvh, ray: &Ray) -> Q::Answer {
    bvh.query::<Avx2, Q>(kernels, ray)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn query_many_avx2<Q: Query>(kernels: Avx2, bvh: &Bvh, rays: &[Ray], answers: &mut [Q::Answer]) {
    bvh.query_many::<Avx2, Q>(kernels, rays, answers)
}

#[cfg(target_arch = "x86_64")]
impl Kernels for Avx2 {
    #[inline(always)]
    fn node(self, ray: &WideSlabRay, node: &WideNode, t_max: f32) -> ([f32; WIDTH], u32) {
        // SAFETY: `self` exists, so the CPU has AVX2.
        unsafe { super::simd::node_hits(ray, node, t_max) }
    }

    #[inline(always)]
    fn closest(
        self,
        ray: &BlockRay,
        block: &TriangleBlock,
        count: usize,
        t_max: f32,
    ) -> Option<(usize, TriangleHit)> {
        // SAFETY: as above.
        unsafe { super::simd::block_closest(ray, block, count, t_max) }
    }

    #[inline(always)]
    fn any(self, ray: &BlockRay, block: &TriangleBlock, count: usize, t_max: f32) -> bool {
        // SAFETY: as above.
        unsafe { super::simd::block_any(ray, block, count, t_max) }
    }
}
