//! A bounding-box tree over the occluders, to find those that can meet a
//! shaft without testing every one.
//!
//! A shaft (the convex hull of two patches) lies in its bounding box; an
//! occluder whose box does not overlap it cannot cut the shaft. The tree
//! finds the occluders whose boxes overlap a query box, skipping every
//! subtree whose box does not; the shaft's own planes then test the few
//! left ([`crate::formfactor::shaft::separated`]). Built by median splits
//! of the box centres along the longest axis, so a query costs about
//! O(log B + k) for k occluders near the shaft, instead of O(B).

use crate::formfactor::occluder::Polytope;
use crate::geom::Aabb;

/// Most occluders in a leaf.
const LEAF_SIZE: usize = 4;

#[derive(Clone, Debug)]
struct Node {
    bounds: Aabb,
    /// Leaf: `start..start + count` of `order`; inner: children `start`
    /// and `start + 1` when `count` is 0.
    start: u32,
    count: u32,
}

/// The tree over a list of occluders.
#[derive(Clone, Debug, Default)]
pub struct OccluderTree {
    nodes: Vec<Node>,
    /// Occluder indices, grouped by leaf.
    order: Vec<u32>,
    /// Each occluder's bounding box.
    boxes: Vec<Aabb>,
}

impl OccluderTree {
    /// Builds the tree over `bodies`.
    pub fn new(bodies: &[Polytope]) -> OccluderTree {
        let boxes: Vec<Aabb> = bodies.iter().map(|b| Aabb::from_points(b.vertices())).collect();
        let mut tree = OccluderTree { nodes: Vec::new(), order: (0..bodies.len() as u32).collect(), boxes };
        if !bodies.is_empty() {
            tree.nodes.push(Node { bounds: Aabb::EMPTY, start: 0, count: 0 });
            let boxes = std::mem::take(&mut tree.boxes);
            tree.build(0, 0, bodies.len(), &boxes);
            tree.boxes = boxes;
        }
        tree
    }

    fn build(&mut self, node: usize, start: usize, end: usize, boxes: &[Aabb]) {
        let bounds = self.order[start..end].iter().fold(Aabb::EMPTY, |b, &k| b.union(boxes[k as usize]));
        self.nodes[node].bounds = bounds;
        if end - start <= LEAF_SIZE {
            self.nodes[node].start = start as u32;
            self.nodes[node].count = (end - start) as u32;
            return;
        }
        let centres =
            self.order[start..end].iter().fold(Aabb::EMPTY, |b, &k| b.grow(boxes[k as usize].center()));
        let extent = centres.extent();
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let mid = (start + end) / 2;
        self.order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
            boxes[a as usize].center()[axis].total_cmp(&boxes[b as usize].center()[axis]).then(a.cmp(&b))
        });
        let first = self.nodes.len();
        self.nodes.push(Node { bounds: Aabb::EMPTY, start: 0, count: 0 });
        self.nodes.push(Node { bounds: Aabb::EMPTY, start: 0, count: 0 });
        self.nodes[node].start = first as u32;
        self.build(first, start, mid, boxes);
        self.build(first + 1, mid, end, boxes);
    }

    /// Appends to `out` every occluder whose bounding box overlaps
    /// `query`, in no particular order.
    pub fn overlapping(&self, query: &Aabb, out: &mut Vec<u32>) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = [0u32; 64];
        let mut depth = 1;
        while depth > 0 {
            depth -= 1;
            let node = &self.nodes[stack[depth] as usize];
            if !overlap(&node.bounds, query) {
                continue;
            }
            if node.count == 0 {
                stack[depth] = node.start;
                stack[depth + 1] = node.start + 1;
                depth += 2;
                continue;
            }
            let leaf = &self.order[node.start as usize..(node.start + node.count) as usize];
            out.extend(leaf.iter().copied().filter(|&k| overlap(&self.boxes[k as usize], query)));
        }
    }
}

fn overlap(a: &Aabb, b: &Aabb) -> bool {
    a.min.cmple(b.max).all() && b.min.cmple(a.max).all()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_exactly_the_overlapping_boxes() {
        // A 6 x 6 x 6 lattice of small flat squares, queried with boxes.
        use crate::geom::Vec3;
        let mut bodies = Vec::new();
        for i in 0..6 {
            for j in 0..6 {
                for k in 0..6 {
                    let c = Vec3::new(i as f64, j as f64, k as f64);
                    let square = [c, c + Vec3::X * 0.3, c + Vec3::new(0.3, 0.3, 0.0), c + Vec3::Y * 0.3];
                    bodies.push(Polytope::flat(&square, Vec3::Z));
                }
            }
        }
        let tree = OccluderTree::new(&bodies);
        for (lo, hi) in [
            (Vec3::new(1.9, -1.0, -1.0), Vec3::new(2.1, 9.0, 9.0)),
            (Vec3::new(0.2, 0.2, 0.0), Vec3::new(3.05, 1.0, 2.0)),
            (Vec3::splat(10.0), Vec3::splat(11.0)),
        ] {
            let query = Aabb { min: lo, max: hi };
            let mut found = Vec::new();
            tree.overlapping(&query, &mut found);
            found.sort_unstable();
            let brute: Vec<u32> = (0..bodies.len() as u32)
                .filter(|&k| overlap(&Aabb::from_points(bodies[k as usize].vertices()), &query))
                .collect();
            assert_eq!(found, brute);
        }
    }
}
