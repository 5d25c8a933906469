//! Eight-wide BVH nodes, collapsed from the binary SAH tree, and the
//! eight-box slab test.
//!
//! Incoherent rays over large scenes are bound by memory latency: a binary
//! traversal waits on one cache miss per node, and its two child boxes
//! live in different cache lines. A wide node keeps its children's boxes
//! together in structure-of-arrays form (256 bytes, four adjacent cache
//! lines fetched in parallel) and tests them in one pass that the compiler
//! maps onto SIMD; the hierarchy is a third as deep. This is the layout of
//! Embree's BVH4/BVH8 (Wald et al. 2014, "Embree: A Kernel Framework for
//! Efficient CPU Ray Tracing"); the tree is collapsed from the binary one
//! by repeatedly opening the child of largest surface area (Wald, Benthin
//! & Boulos 2008, "Getting Rid of Packets"). Measured on the benchmark
//! room (241k triangles, diffuse rays): 11.4 nodes per ray four-wide, 7.1
//! eight-wide, and 1.45x the throughput.

use super::aabb::{FAR_SCALE, SlabRay, fmax, fmin};
use super::sah::Node;
use super::{Ray, Vec3f};

/// Marks a child reference as a leaf: `LEAF | first << COUNT_BITS | count`,
/// with `first` its first triangle block and `count` its triangles.
pub(crate) const LEAF: u32 = 1 << 31;
const COUNT_BITS: u32 = 4;
/// Leaves address at most this many triangles.
pub(crate) const MAX_TRIANGLES: usize = 1 << (31 - COUNT_BITS);

/// Children per node (8 beat 4 by 1.3-1.5x on the benchmark scenes).
pub(crate) const WIDTH: usize = 8;

/// Up to [`WIDTH`] children: their bounds by axis and lane, and references
/// (a node index, or a leaf's triangle range with [`LEAF`] set).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub(crate) struct WideNode {
    pub min: [[f32; WIDTH]; 3],
    pub max: [[f32; WIDTH]; 3],
    pub child: [u32; WIDTH],
    /// Number of children in use (lanes `0..len`).
    pub len: u32,
}

/// The leaf reference of triangles `first..first + count`.
fn leaf_ref(first: u32, count: u16) -> u32 {
    debug_assert!((count as u32) < 1 << COUNT_BITS && (first as usize) < MAX_TRIANGLES);
    LEAF | first << COUNT_BITS | count as u32
}

/// The first block and the triangle count of a leaf reference.
#[inline(always)]
pub(crate) fn leaf_range(child: u32) -> (usize, usize) {
    (((child & !LEAF) >> COUNT_BITS) as usize, (child & ((1 << COUNT_BITS) - 1)) as usize)
}

/// Collapses a depth-first binary tree (root at 0) into eight-wide nodes,
/// also depth-first; returns them with the root reference (a node index,
/// or a leaf when the whole tree is one leaf).
pub(crate) fn collapse(binary: &[Node]) -> (Vec<WideNode>, u32) {
    let mut out = Vec::with_capacity(binary.len() / 3 + 1);
    if binary.is_empty() {
        return (out, 0);
    }
    let root = &binary[0];
    if root.count > 0 {
        return (out, leaf_ref(root.offset, root.count));
    }
    collapse_node(binary, 0, &mut out);
    (out, 0)
}

fn collapse_node(binary: &[Node], index: usize, out: &mut Vec<WideNode>) -> u32 {
    let mut lanes = vec![index + 1, binary[index].offset as usize];
    // Open the interior child of largest area until eight children.
    while lanes.len() < WIDTH {
        let widest = (0..lanes.len())
            .filter(|&k| binary[lanes[k]].count == 0)
            .max_by(|&a, &b| half_area(&binary[lanes[a]]).total_cmp(&half_area(&binary[lanes[b]])));
        let Some(k) = widest else { break };
        let c = lanes[k];
        lanes[k] = c + 1;
        lanes.push(binary[c].offset as usize);
    }
    let me = out.len();
    out.push(WideNode {
        min: [[f32::INFINITY; WIDTH]; 3],
        max: [[f32::NEG_INFINITY; WIDTH]; 3],
        child: [0; WIDTH],
        len: lanes.len() as u32,
    });
    for (lane, &c) in lanes.iter().enumerate() {
        let n = binary[c];
        let child = if n.count > 0 { leaf_ref(n.offset, n.count) } else { collapse_node(binary, c, out) };
        let node = &mut out[me];
        for axis in 0..3 {
            node.min[axis][lane] = n.min[axis];
            node.max[axis][lane] = n.max[axis];
        }
        node.child[lane] = child;
    }
    me as u32
}

fn half_area(n: &Node) -> f32 {
    let e = n.max - n.min;
    e.x * e.y + e.y * e.z + e.z * e.x
}

/// The per-ray constants of the eight-box test: for each axis, whether the
/// near planes are the boxes' maxima (negative direction), so near and far
/// distances need no min/max (Williams et al. 2005).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct WideSlabRay {
    pub slab: SlabRay,
    pub negative: [bool; 3],
}

impl WideSlabRay {
    #[inline(always)]
    pub fn new(ray: &Ray) -> WideSlabRay {
        let slab = SlabRay::new(ray);
        let inv = slab.inv_dir;
        WideSlabRay { negative: [inv.x < 0.0, inv.y < 0.0, inv.z < 0.0], slab }
    }

    /// The planes of `node` the ray enters (`near`) or leaves by along `axis`.
    #[inline(always)]
    pub fn planes<'a>(&self, node: &'a WideNode, axis: usize, near: bool) -> &'a [f32; WIDTH] {
        if self.negative[axis] == near { &node.max[axis] } else { &node.min[axis] }
    }

    /// Entry distances of the eight boxes and a mask (bit = lane) of those
    /// hit within `(t_min, t_max)`. Unused lanes hold the inverted box
    /// (+inf, -inf), whose entry distance is +inf and exit -inf: never hit.
    #[inline(always)]
    pub fn hit(&self, node: &WideNode, t_max: f32) -> ([f32; WIDTH], u32) {
        let (o, inv): (Vec3f, Vec3f) = (self.slab.origin, self.slab.inv_dir);
        let mut enter = [0.0f32; WIDTH];
        let mut mask = 0;
        let [nx, ny, nz] = [0, 1, 2].map(|axis| self.planes(node, axis, true));
        let [fx, fy, fz] = [0, 1, 2].map(|axis| self.planes(node, axis, false));
        for l in 0..WIDTH {
            let t_near = fmax(fmax((nx[l] - o.x) * inv.x, (ny[l] - o.y) * inv.y), (nz[l] - o.z) * inv.z);
            let t_far = fmin(fmin((fx[l] - o.x) * inv.x, (fy[l] - o.y) * inv.y), (fz[l] - o.z) * inv.z);
            enter[l] = fmax(t_near, self.slab.t_min);
            mask |= ((enter[l] <= fmin(t_far * FAR_SCALE, t_max)) as u32) << l;
        }
        (enter, mask)
    }
}
