//! Scan conversion into the depth buffer and the item buffer (Rushmeier, Baum & Hall 1991
//! ~325-345: "a depth buffer which holds a depth (or z) value for each
//! pixel, and an item buffer which holds a surface identifier").
//!
//! Fill rule: a pixel belongs to a polygon when its centre (c + ½, r + ½)
//! is inside, with half-open intervals: rows with y_top <= r + ½ < y_bottom,
//! columns with x_left <= c + ½ < x_right (the top-left rule). Every edge's
//! crossing with a scan line is computed from its endpoint of smaller y, so
//! two polygons sharing an edge compute the same crossing bit for bit: a
//! pixel centre on the shared edge is counted exactly once and none falls
//! between them.
//!
//! Depth: for a planar polygon 1/d is affine in screen coordinates, so the
//! buffer stores w = 1/d (larger = nearer, 0 = empty), from the plane's
//! coefficients. The per-pixel evaluation and the buffer are f32: the
//! relative resolution 2^-24 separates surfaces whose distances differ by
//! more than ~1e-7 relative, and halving the buffer's memory traffic is
//! what the fill loop is bound by. Screen positions, edges and spans stay
//! f64, so coverage does not depend on the depth precision. The depth
//! test is strict and polygons arrive in ascending id, so exact ties go to
//! the smaller id in every coherence variant.

use super::Face;
use super::clip::MAX_CLIPPED;

/// The item-buffer value of a pixel through which nothing is seen.
pub const NONE: u32 = u32::MAX;

/// Depth and item buffers of all five faces, flat, in [`Face::ALL`] order,
/// each face in scan order (row-major, R columns).
#[derive(Clone, Debug)]
pub struct ItemBuffer {
    resolution: usize,
    depth: Vec<f32>,
    item: Vec<u32>,
}

impl ItemBuffer {
    /// Empty buffers for resolution R (3 R² pixels).
    pub fn new(resolution: usize) -> ItemBuffer {
        let n = 3 * resolution * resolution;
        ItemBuffer { resolution, depth: vec![0.0; n], item: vec![NONE; n] }
    }

    /// The resolution R.
    pub fn resolution(&self) -> usize {
        self.resolution
    }

    /// The index range of a face's pixels.
    pub fn range(&self, face: Face) -> std::ops::Range<usize> {
        let r = self.resolution;
        let start = if face == Face::Top { 0 } else { r * r + (face.index() - 1) * r * r / 2 };
        start..start + r * face.rows(r)
    }

    /// The ids seen through a face's pixels (patch index or [`NONE`]).
    pub fn items(&self, face: Face) -> &[u32] {
        &self.item[self.range(face)]
    }

    /// Sets the ids of pixels start..end of a face (face-local indices).
    pub(super) fn set_items(&mut self, face: Face, start: usize, end: usize, id: u32) {
        let offset = self.range(face).start;
        self.item[offset + start..offset + end].fill(id);
    }

    /// Mutable views of one face for drawing, cleared first.
    pub fn clear_face(&mut self, face: Face) -> FaceTarget<'_> {
        let range = self.range(face);
        let (depth, item) = (&mut self.depth[range.clone()], &mut self.item[range]);
        depth.fill(0.0);
        item.fill(NONE);
        FaceTarget { width: self.resolution, height: face.rows(self.resolution), depth, item }
    }
}

/// One face's buffers, borrowed for drawing.
pub struct FaceTarget<'a> {
    width: usize,
    height: usize,
    depth: &'a mut [f32],
    item: &'a mut [u32],
}

impl<'a> FaceTarget<'a> {
    /// A `width` x `height` target over caller-owned buffers (row-major,
    /// `width * height` each, cleared to w = 0 and [`NONE`] by the caller):
    /// the same scan conversion and depth test for other views, such as
    /// the camera image of `render::raster`.
    pub fn new(width: usize, height: usize, depth: &'a mut [f32], item: &'a mut [u32]) -> FaceTarget<'a> {
        assert!(depth.len() == width * height && item.len() == width * height, "buffers of the face size");
        FaceTarget { width, height, depth, item }
    }
}

/// 1/d = x_coef · x + y_coef · y + constant, in pixel coordinates.
#[derive(Clone, Copy, Debug)]
pub struct DepthPlane {
    pub x_coef: f64,
    pub y_coef: f64,
    pub constant: f64,
}

/// A convex polygon in pixel coordinates (x right, y down the rows).
#[derive(Clone, Copy, Debug)]
pub struct ScreenPolygon {
    pub points: [[f64; 2]; MAX_CLIPPED],
    pub len: usize,
}

/// An edge ordered by y with its inverse slope.
#[derive(Clone, Copy, Debug, Default)]
struct Edge {
    y_lo: f64,
    y_hi: f64,
    x_lo: f64,
    dx_dy: f64,
}

impl DepthPlane {
    /// The f32 depth along the span of `row` that starts at column `origin`.
    #[inline]
    pub fn along(&self, row: usize, origin: usize) -> SpanDepth {
        // Through u32 (exact: indices are below 2^14), which converts to f64
        // in one instruction where usize does not.
        let yc = row as u32 as f64 + 0.5;
        let base = (self.x_coef * (origin as u32 as f64 + 0.5) + self.y_coef * yc + self.constant) as f32;
        SpanDepth { origin: origin as u32, base, step: self.x_coef as f32 }
    }
}

/// The depth w = 1/d of one polygon along one scan line, exactly as the
/// depth buffer holds it: w(c) = base + (c - origin) · step in f32, with
/// `base` the plane at the centre of pixel `origin` (the span's first).
/// Every variant evaluates depths through [`SpanDepth::at`], so their
/// depth tests see the same numbers bit for bit.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpanDepth {
    pub origin: u32,
    pub base: f32,
    pub step: f32,
}

impl SpanDepth {
    /// The depth of empty pixels: w = 0.
    pub const EMPTY: SpanDepth = SpanDepth { origin: 0, base: 0.0, step: 0.0 };

    /// w at column `c`.
    #[inline]
    pub fn at(&self, c: u32) -> f32 {
        self.base + c.wrapping_sub(self.origin) as i32 as f32 * self.step
    }
}

/// Calls `span(row, c0, c1)` for every row of a `width` x `height` face in
/// which `polygon` covers the pixels c0..c1 (c0 < c1) by the fill rule.
#[inline]
pub fn for_each_span(
    polygon: &ScreenPolygon,
    width: usize,
    height: usize,
    mut span: impl FnMut(usize, usize, usize),
) {
    let (edges, n) = edges(polygon);
    let edges = &edges[..n];
    let (y_min, y_max) =
        edges.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), e| (lo.min(e.y_lo), hi.max(e.y_hi)));
    for row in first_index(y_min, height)..first_index(y_max, height) {
        let (x_left, x_right) = crossings(edges, row as u32 as f64 + 0.5);
        let (c0, c1) = (first_index(x_left, width), first_index(x_right, width));
        if c0 < c1 {
            span(row, c0, c1);
        }
    }
}

impl<'a> FaceTarget<'a> {
    /// Draws `polygon` with id `id`, calling `span(start, end)` with the
    /// face-local pixel index range of every span it covers (before the
    /// depth test: the coverage of the unoccluded polygon).
    pub fn draw(
        &mut self,
        polygon: &ScreenPolygon,
        plane: &DepthPlane,
        id: u32,
        mut span: impl FnMut(usize, usize),
    ) {
        let width = self.width;
        for_each_span(polygon, width, self.height, |row, c0, c1| {
            let start = row * width + c0;
            self.fill(start, start + c1 - c0, plane.along(row, c0), id);
            span(start, start + c1 - c0);
        });
    }

    /// The depth-tested fill of one span. Branch-free with unconditional
    /// stores (the id chosen by a bit mask), so the loop vectorises; the
    /// pixel offset is an i32 so its conversion to f32 does too. The same
    /// arithmetic as [`SpanDepth::at`].
    #[inline]
    fn fill(&mut self, start: usize, end: usize, depth_along: SpanDepth, id: u32) {
        let SpanDepth { base, step, .. } = depth_along;
        let depth = &mut self.depth[start..end];
        let item = &mut self.item[start..end];
        for (k, (d, it)) in (0i32..).zip(depth.iter_mut().zip(item.iter_mut())) {
            let w = base + k as f32 * step;
            let nearer = w > *d;
            let mask = (nearer as u32).wrapping_neg();
            *d = if nearer { w } else { *d };
            *it = (id & mask) | (*it & !mask);
        }
    }
}

/// The first pixel index whose centre is at or past `x`: ceil(x - ½),
/// clamped to 0..=limit (NaN gives 0). Clamped before rounding, so the
/// integer conversion is exact and no libm call is needed; through i32
/// (limit <= 2^14), which converts in one instruction where usize does not.
#[inline]
fn first_index(x: f64, limit: usize) -> usize {
    // clamp(), without its NaN propagation and bounds assertion.
    let t = x - 0.5;
    let t = if t > 0.0 { t } else { 0.0 };
    let t = if t < limit as f64 { t } else { limit as f64 };
    let whole = t as i32;
    (if (whole as f64) < t { whole + 1 } else { whole }) as usize
}

/// The non-horizontal edges of a polygon, each from its smaller-y end.
fn edges(polygon: &ScreenPolygon) -> ([Edge; MAX_CLIPPED], usize) {
    let mut out = [Edge::default(); MAX_CLIPPED];
    let mut n = 0;
    let p = &polygon.points[..polygon.len];
    for k in 0..p.len() {
        let (a, b) = (p[k], p[(k + 1) % p.len()]);
        if a[1] == b[1] {
            continue;
        }
        let (lo, hi) = if a[1] < b[1] { (a, b) } else { (b, a) };
        out[n] = Edge { y_lo: lo[1], y_hi: hi[1], x_lo: lo[0], dx_dy: (hi[0] - lo[0]) / (hi[1] - lo[1]) };
        n += 1;
    }
    (out, n)
}

/// The leftmost and rightmost crossing of the scan line y = yc with the
/// edges holding it (y_lo <= yc < y_hi).
#[inline]
fn crossings(edges: &[Edge], yc: f64) -> (f64, f64) {
    let (mut left, mut right) = (f64::INFINITY, f64::NEG_INFINITY);
    for e in edges.iter().filter(|e| e.y_lo <= yc && yc < e.y_hi) {
        let x = e.x_lo + (yc - e.y_lo) * e.dx_dy;
        // min() and max() without their NaN handling: a NaN is skipped
        // either way.
        left = if x < left { x } else { left };
        right = if x > right { x } else { right };
    }
    (left, right)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn screen(points: &[[f64; 2]]) -> ScreenPolygon {
        let mut p = ScreenPolygon { points: [[0.0; 2]; MAX_CLIPPED], len: points.len() };
        p.points[..points.len()].copy_from_slice(points);
        p
    }

    const FLAT: DepthPlane = DepthPlane { x_coef: 0.0, y_coef: 0.0, constant: 1.0 };

    fn covered(buffer: &ItemBuffer, id: u32) -> usize {
        buffer.items(Face::Top).iter().filter(|&&i| i == id).count()
    }

    #[test]
    fn triangles_sharing_an_edge_cover_the_quad_once() {
        // A skewed quad whose diagonal passes exactly through pixel centres
        // (slope 1 through (0.5, 0.5)).
        let quad = [[0.5, 0.5], [12.5, 0.5], [12.5, 12.5], [0.5, 12.5]];
        for (a, b) in [((0, 1, 2), (0, 2, 3)), ((1, 2, 3), (1, 3, 0))] {
            let mut whole = ItemBuffer::new(16);
            whole.clear_face(Face::Top).draw(&screen(&quad), &FLAT, 7, |_, _| {});
            let mut split = ItemBuffer::new(16);
            let mut counts = 0;
            {
                let mut t = split.clear_face(Face::Top);
                let tri = |(i, j, k): (usize, usize, usize)| screen(&[quad[i], quad[j], quad[k]]);
                t.draw(&tri(a), &FLAT, 1, |s, e| counts += e - s);
                t.draw(&tri(b), &FLAT, 2, |s, e| counts += e - s);
            }
            assert_eq!(covered(&whole, 7), 144);
            assert_eq!(counts, 144, "no pixel drawn twice");
            assert_eq!(covered(&split, 1) + covered(&split, 2), 144, "no crack");
        }
    }

    #[test]
    fn a_fan_around_a_pixel_centre_counts_it_once() {
        // Eight triangles meeting at the pixel centre (4.5, 4.5).
        let c = [4.5, 4.5];
        let ring: Vec<[f64; 2]> = (0..8)
            .map(|k| {
                let t = k as f64 * std::f64::consts::FRAC_PI_4 + 0.1;
                [4.5 + 3.0 * t.cos(), 4.5 + 3.0 * t.sin()]
            })
            .collect();
        let mut buffer = ItemBuffer::new(10);
        let mut hits = vec![0usize; 100];
        let mut t = buffer.clear_face(Face::Top);
        for k in 0..8 {
            t.draw(&screen(&[c, ring[k], ring[(k + 1) % 8]]), &FLAT, k as u32, |s, e| {
                (s..e).for_each(|q| hits[q] += 1)
            });
        }
        assert_eq!(hits[4 * 10 + 4], 1);
        assert!(hits.iter().all(|&h| h <= 1));
    }

    #[test]
    fn slivers_and_degenerate_polygons_draw_at_most_their_centres() {
        let mut buffer = ItemBuffer::new(16);
        let mut t = buffer.clear_face(Face::Top);
        let mut count = 0;
        // A sliver between the centres of row 3: covers nothing.
        t.draw(&screen(&[[0.0, 3.6], [16.0, 3.6], [16.0, 3.9]]), &FLAT, 1, |s, e| count += e - s);
        // A zero-area polygon (edge-on) through centres: nothing.
        t.draw(&screen(&[[0.0, 2.5], [8.0, 2.5], [16.0, 2.5]]), &FLAT, 2, |s, e| count += e - s);
        assert_eq!(count, 0);
        // A sliver one row high holding the centres of row 5.
        t.draw(&screen(&[[0.0, 5.4], [16.0, 5.4], [16.0, 5.6], [0.0, 5.6]]), &FLAT, 3, |s, e| count += e - s);
        assert_eq!(count, 16);
    }

    #[test]
    fn the_nearer_polygon_wins_and_ties_go_to_the_first() {
        let mut buffer = ItemBuffer::new(4);
        let mut t = buffer.clear_face(Face::Top);
        let sq = screen(&[[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]]);
        let far = DepthPlane { x_coef: 0.0, y_coef: 0.0, constant: 0.5 };
        let slope = DepthPlane { x_coef: 0.25, y_coef: 0.0, constant: 0.0 };
        t.draw(&sq, &far, 1, |_, _| {});
        t.draw(&sq, &far, 2, |_, _| {});
        t.draw(&sq, &slope, 3, |_, _| {});
        // w = 0.25 (c + 0.5) exceeds 0.5 for c >= 2.
        assert_eq!(&buffer.items(Face::Top)[..4], &[1, 1, 3, 3]);
    }
}
