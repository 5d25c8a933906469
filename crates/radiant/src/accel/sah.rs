//! Binned surface-area-heuristic BVH construction (Wald 2007, "On fast
//! Construction of SAH-based Bounding Volume Hierarchies").
//!
//! Each node bins its primitives' centroids into [`BINS`] equal bins along
//! each of the three axes and evaluates the SAH cost
//!
//! C = C_trav + (A_L c(N_L) + A_R c(N_R)) / A,
//!
//! at the `BINS - 1` bin boundaries (A = half surface area, N = primitive
//! count), against the leaf cost c(N), with the cost of a leaf of N
//! triangles c(N) = ceil(N / 4) + N / 2 in units of one node visit. The
//! first term counts the four-wide block tests ([`super::block`]), as
//! Embree's builders do; alone it made leaves of four and ran 17-34 %
//! faster on the 241k-patch room and the 1M-triangle sphere, but 28-30 %
//! slower on the Cornell box, whose merged leaves (two walls at a right
//! angle) span the whole room and are entered by every ray starting inside
//! it, which the SAH's surface-area probability does not see. The second
//! term splits such leaves again: with it the Cornell box runs as fast as
//! with pure triangle counting and the large scenes keep most of the gain
//! (weights 0.3, 0.4, 0.5, 0.75 and traversal costs 0.25-1.5 measured on
//! the benchmark rays; 1 and 1/2 were best over the three scenes). Axes
//! along which all centroids coincide are skipped (the normal axis of a
//! wall of coplanar patches), so
//! flat boxes split along their two in-plane axes. Large nodes build their
//! children in parallel with `rayon::join`; the partition is a pure
//! function of the input, so the tree is the same for every thread count.

use super::Vec3f;
use super::aabb::Aabb3f;

/// Centroid bins per axis.
const BINS: usize = 16;
/// SAH cost of one node traversal (the unit of [`leaf_cost`]).
const TRAVERSAL_COST: f32 = 1.0;
/// Cost of each triangle of a leaf beyond its blocks' tests.
const TRIANGLE_COST: f32 = 0.5;

/// c(N): the cost of testing a leaf of `n` triangles, in node visits.
fn leaf_cost(n: u32) -> f32 {
    n.div_ceil(super::block::LANES as u32) as f32 + TRIANGLE_COST * n as f32
}
/// Leaves hold at most this many triangles.
pub(crate) const MAX_LEAF: usize = 8;
/// Nodes with at least this many primitives build their halves in parallel.
const PARALLEL_THRESHOLD: usize = 4096;
/// Beyond this depth nodes split at the median index, which bounds the
/// depth (and the traversal stack) by `MAX_SAH_DEPTH + 32`.
const MAX_SAH_DEPTH: usize = 64;

/// One flattened node: 32 bytes. An interior node's left child follows it;
/// `offset` is its right child. A leaf's triangles are `offset..offset+count`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub(crate) struct Node {
    pub min: Vec3f,
    pub offset: u32,
    pub max: Vec3f,
    /// Triangle count; 0 marks an interior node.
    pub count: u16,
    /// Split axis of an interior node (0, 1, 2).
    pub axis: u16,
}

/// A primitive during construction.
#[derive(Clone, Copy, Debug)]
struct PrimRef {
    bounds: Aabb3f,
    centroid: Vec3f,
    index: u32,
}

/// The built tree: nodes in depth-first order and the triangle order.
pub(crate) struct BuiltTree {
    pub nodes: Vec<Node>,
    /// `order[k]` is the caller's index of the k-th leaf triangle.
    pub order: Vec<u32>,
}

/// Builds the tree over `triangles`.
pub(crate) fn build(triangles: &[[Vec3f; 3]]) -> BuiltTree {
    // A triangle with a non-finite vertex is never hit (its edge functions
    // or determinant are not finite): it stays out of the tree.
    let mut prims: Vec<PrimRef> = triangles
        .iter()
        .enumerate()
        .filter(|(_, t)| t.iter().all(|v| v.is_finite()))
        .map(|(i, t)| {
            let bounds = Aabb3f::of_triangle(t);
            PrimRef { bounds, centroid: 0.5 * (bounds.min + bounds.max), index: i as u32 }
        })
        .collect();
    let mut nodes = Vec::with_capacity(2 * prims.len() / MAX_LEAF.max(1) + 1);
    if !prims.is_empty() {
        let tree = build_subtree(&mut prims, 0, 0);
        flatten(tree, &mut nodes);
    }
    BuiltTree { nodes, order: prims.iter().map(|p| p.index).collect() }
}

/// A subtree: either built serially into local depth-first order, or a
/// parallel split whose halves are flattened afterwards.
enum Subtree {
    Flat(Vec<Node>),
    Split { bounds: Aabb3f, axis: u16, children: Box<(Subtree, Subtree)> },
}

fn build_subtree(prims: &mut [PrimRef], first: usize, depth: usize) -> Subtree {
    if prims.len() < PARALLEL_THRESHOLD {
        let mut nodes = Vec::new();
        build_serial(prims, first, depth, &mut nodes);
        return Subtree::Flat(nodes);
    }
    let bounds = prim_bounds(prims);
    // Large nodes never become leaves.
    let (mid, axis) = split(prims, bounds, depth).unwrap_or((prims.len() / 2, 0));
    let (left, right) = prims.split_at_mut(mid);
    let children = rayon::join(
        || build_subtree(left, first, depth + 1),
        || build_subtree(right, first + mid, depth + 1),
    );
    Subtree::Split { bounds, axis, children: Box::new(children) }
}

/// Appends the subtree of `prims` (whose first triangle is `first`) to
/// `nodes`, with interior offsets relative to the start of `nodes`.
fn build_serial(prims: &mut [PrimRef], first: usize, depth: usize, nodes: &mut Vec<Node>) {
    let bounds = prim_bounds(prims);
    let index = nodes.len();
    nodes.push(Node { min: bounds.min, max: bounds.max, offset: first as u32, count: 0, axis: 0 });
    match split(prims, bounds, depth) {
        None => nodes[index].count = prims.len() as u16,
        Some((mid, axis)) => {
            let (left, right) = prims.split_at_mut(mid);
            build_serial(left, first, depth + 1, nodes);
            nodes[index].offset = nodes.len() as u32;
            nodes[index].axis = axis;
            build_serial(right, first + mid, depth + 1, nodes);
        }
    }
}

fn flatten(tree: Subtree, out: &mut Vec<Node>) {
    match tree {
        Subtree::Flat(nodes) => {
            let base = out.len() as u32;
            out.extend(nodes.into_iter().map(|mut n| {
                if n.count == 0 {
                    n.offset += base;
                }
                n
            }));
        }
        Subtree::Split { bounds, axis, children } => {
            let index = out.len();
            out.push(Node { min: bounds.min, max: bounds.max, offset: 0, count: 0, axis });
            let (left, right) = *children;
            flatten(left, out);
            out[index].offset = out.len() as u32;
            flatten(right, out);
        }
    }
}

fn prim_bounds(prims: &[PrimRef]) -> Aabb3f {
    prims.iter().fold(Aabb3f::EMPTY, |b, p| b.union(p.bounds))
}

/// Partitions `prims` for a split and returns `(left count, axis)`, or
/// `None` when they should form a leaf.
fn split(prims: &mut [PrimRef], bounds: Aabb3f, depth: usize) -> Option<(usize, u16)> {
    let n = prims.len();
    if n <= 1 {
        return None;
    }
    let binning = Binning::new(&prims.iter().fold(Aabb3f::EMPTY, |b, p| b.grow(p.centroid)));
    let best = if depth < MAX_SAH_DEPTH { best_sah_split(prims, &binning) } else { None };
    match best {
        Some(s) => {
            let leaf = leaf_cost(n as u32) * bounds.half_area();
            let split_cost = TRAVERSAL_COST * bounds.half_area() + s.cost;
            if n <= MAX_LEAF && leaf <= split_cost {
                return None;
            }
            let mid = partition(prims, |p| binning.bin(p.centroid, s.axis) < s.bin);
            Some((mid, s.axis as u16))
        }
        // All centroids coincide (or the tree is too deep): split by count.
        None if n > MAX_LEAF => Some((n / 2, 0)),
        None => None,
    }
}

/// The cheapest bin boundary: split left of bin `bin` along `axis`.
#[derive(Clone, Copy, Debug)]
struct SahSplit {
    axis: usize,
    bin: usize,
    /// Sum of A_child c(N_child) over both children.
    cost: f32,
}

/// Centroid-to-bin map of one node (Wald 2007, Eq. 2:
/// k = B (1 - eps) (c - min) / extent), per axis; `scale` is 0 along axes
/// where all centroids coincide.
struct Binning {
    lo: [f32; 3],
    scale: [f32; 3],
}

impl Binning {
    fn new(centroids: &Aabb3f) -> Binning {
        let extent = centroids.max - centroids.min;
        let scale = extent.to_array().map(|e| if e > 0.0 { BINS as f32 * (1.0 - 1e-6) / e } else { 0.0 });
        Binning { lo: centroids.min.to_array(), scale }
    }

    #[inline]
    fn bin(&self, c: Vec3f, axis: usize) -> usize {
        let k = ((c.to_array()[axis] - self.lo[axis]) * self.scale[axis]) as usize;
        k.min(BINS - 1)
    }
}

fn best_sah_split(prims: &[PrimRef], binning: &Binning) -> Option<SahSplit> {
    // One pass over the primitives bins all three axes.
    let mut counts = [[0u32; BINS]; 3];
    let mut boxes = [[Aabb3f::EMPTY; BINS]; 3];
    for p in prims {
        for axis in 0..3 {
            let b = binning.bin(p.centroid, axis);
            counts[axis][b] += 1;
            boxes[axis][b] = boxes[axis][b].union(p.bounds);
        }
    }
    let mut best: Option<SahSplit> = None;
    for axis in (0..3).filter(|&a| binning.scale[a] > 0.0) {
        let (counts, boxes) = (&counts[axis], &boxes[axis]);
        // Right-to-left sweep stores A_R N_R for the boundary left of bin i.
        let mut right_cost = [0.0f32; BINS];
        let (mut acc, mut count) = (Aabb3f::EMPTY, 0u32);
        for i in (1..BINS).rev() {
            acc = acc.union(boxes[i]);
            count += counts[i];
            right_cost[i] = acc.half_area() * leaf_cost(count);
        }
        let (mut acc, mut count) = (Aabb3f::EMPTY, 0u32);
        for i in 1..BINS {
            acc = acc.union(boxes[i - 1]);
            count += counts[i - 1];
            let right_count = prims.len() as u32 - count;
            if count == 0 || right_count == 0 {
                continue;
            }
            let cost = acc.half_area() * leaf_cost(count) + right_cost[i];
            if best.is_none_or(|b| cost < b.cost) {
                best = Some(SahSplit { axis, bin: i, cost });
            }
        }
    }
    best
}

/// Moves the elements satisfying `left` to the front; returns their count.
fn partition(prims: &mut [PrimRef], left: impl Fn(&PrimRef) -> bool) -> usize {
    let mut mid = 0;
    for i in 0..prims.len() {
        if left(&prims[i]) {
            prims.swap(i, mid);
            mid += 1;
        }
    }
    mid
}
