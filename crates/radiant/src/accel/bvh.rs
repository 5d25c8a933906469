//! A bounding volume hierarchy over triangles: a binary binned-SAH build
//! ([`super::sah`], 32-byte depth-first nodes) collapsed into eight-wide
//! nodes ([`super::wide`]), triangles packed leaf by leaf into blocks of
//! four ([`super::block`]), and stack-based traversal that visits the
//! children nearest first ([`super::traverse`]) with the kernels of the
//! CPU it runs on ([`super::kernels`]).

use super::block::{self, TriangleBlock};
#[cfg(target_arch = "x86_64")]
use super::kernels::Avx2;
use super::kernels::Portable;
use super::pages::PageArray;
use super::sah;
use super::traverse::{Any, Closest};
use super::wide::{self, LEAF, WideNode};
use super::{Hit, Ray, RayCaster, Vec3f};
use thiserror::Error;

/// A BVH over a fixed triangle list.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bvh {
    pub(super) nodes: PageArray<WideNode>,
    /// The root: a node index, or a leaf reference when the tree is one leaf.
    pub(super) root: u32,
    /// The triangles, leaf by leaf; a leaf starts a new block.
    pub(super) blocks: PageArray<TriangleBlock>,
    /// Number of triangles.
    len: usize,
}

/// Why a [`Bvh`] could not be built.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
pub enum BvhError {
    #[error("{0} triangles are more than a BVH can address (2^27)")]
    TooManyTriangles(usize),
}

/// Size figures of a built [`Bvh`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BvhStats {
    pub nodes: usize,
    pub leaves: usize,
    pub max_depth: usize,
    /// Bytes held by nodes and triangle blocks.
    pub memory_bytes: usize,
}

impl Bvh {
    /// Builds the hierarchy over `triangles`; a hit's `triangle` is the index
    /// in this slice. Degenerate triangles are allowed (they are never hit).
    /// Uses the current rayon pool for large inputs; the tree does not
    /// depend on the number of threads.
    ///
    /// # Panics
    ///
    /// With more than 2^27 (134 million) triangles; see [`Bvh::try_new`].
    pub fn new(triangles: &[[Vec3f; 3]]) -> Bvh {
        match Bvh::try_new(triangles) {
            Ok(bvh) => bvh,
            Err(e) => panic!("{e}"),
        }
    }

    /// [`Bvh::new`], failing instead of panicking on too many triangles.
    pub fn try_new(triangles: &[[Vec3f; 3]]) -> Result<Bvh, BvhError> {
        if triangles.len() > wide::MAX_TRIANGLES {
            return Err(BvhError::TooManyTriangles(triangles.len()));
        }
        let mut built = sah::build(triangles);
        let leaves =
            built.nodes.iter().filter(|n| n.count > 0).map(|n| (n.offset as usize, n.count as usize));
        let (blocks, firsts) = block::pack(triangles, &built.order, leaves);
        // Leaf offsets now address blocks.
        for (node, first) in built.nodes.iter_mut().filter(|n| n.count > 0).zip(firsts) {
            node.offset = first;
        }
        let (nodes, root) = wide::collapse(&built.nodes);
        let (nodes, blocks) = (PageArray::from_slice(&nodes), PageArray::from_slice(&blocks));
        Ok(Bvh { nodes, root, blocks, len: triangles.len() })
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when built over no triangles.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Node count, leaf count, depth and memory.
    pub fn stats(&self) -> BvhStats {
        let mut stats = BvhStats { nodes: self.nodes.len(), leaves: 0, max_depth: 0, memory_bytes: 0 };
        let mut stack = if self.is_empty() { vec![] } else { vec![(self.root, 1usize)] };
        while let Some((child, depth)) = stack.pop() {
            stats.max_depth = stats.max_depth.max(depth);
            if child & LEAF != 0 {
                stats.leaves += 1;
            } else {
                let n = &self.nodes[child as usize];
                stack.extend(n.child[..n.len as usize].iter().map(|&c| (c, depth + 1)));
            }
        }
        stats.memory_bytes = self.memory_bytes();
        stats
    }

    /// Bytes held by nodes and triangle blocks.
    pub(super) fn memory_bytes(&self) -> usize {
        size_of_val(&*self.nodes) + size_of_val(&*self.blocks)
    }
}

impl RayCaster for Bvh {
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = Avx2::detect() {
            return avx2.query::<Closest>(self, ray);
        }
        self.query::<_, Closest>(Portable, ray)
    }

    fn occluded(&self, ray: &Ray) -> bool {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = Avx2::detect() {
            return avx2.query::<Any>(self, ray);
        }
        self.query::<_, Any>(Portable, ray)
    }

    /// Walks the rays eight at a time, one node each in turn, so that their
    /// cache misses overlap (in trees larger than the per-core cache).
    fn intersect_many(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = Avx2::detect() {
            return avx2.query_many::<Closest>(self, rays, hits);
        }
        self.query_many::<_, Closest>(Portable, rays, hits)
    }

    /// As [`Bvh::intersect_many`].
    fn occluded_many(&self, rays: &[Ray], occluded: &mut [bool]) {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = Avx2::detect() {
            return avx2.query_many::<Any>(self, rays, occluded);
        }
        self.query_many::<_, Any>(Portable, rays, occluded)
    }
}
