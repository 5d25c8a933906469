//! Span-buffer visibility for the pixel-coherent variants: the
//! "additions only where the item id changes" of Rushmeier, Baum & Hall 1991 taken to
//! its conclusion, so that no per-pixel work is left.
//!
//! Every scan line of a face holds a sorted list of [`Segment`]s that tile
//! it: maximal runs of pixels through which one polygon (or nothing) is
//! seen, each with the polygon's f32 depth along the line ([`SpanDepth`]).
//! A polygon contributes, per scan line, the span of pixel centres the
//! raster's fill rule gives it ([`for_each_span`], the same f64 edge
//! arithmetic), and inserting the span splits the segments it overlaps
//! where it is nearer.
//!
//! Exactness: the depth buffer's final id at a pixel is the polygon of
//! largest f32 w there, ties to the smaller id (strict test, ascending
//! ids), or none if no w > 0: a function of the set of spans alone, not of
//! their order. On an overlap of a new span with a segment, the difference
//! g(c) = w_new(c) - w_old(c) of the exact (real) depths is affine in c,
//! and each f32 depth is within 2^-24 (|base| + 2 |k step|) of its real
//! value (one rounding of k·step, one of the sum). So where |g| exceeds
//! twice the sum of both bounds (E), the f32 comparison has g's sign; g is
//! checked at the ends of each region decided that way (affine: then it
//! holds in between), and only the pixels of the narrow band |g| <= E
//! around the crossing (usually 2-4 pixels, wider only for nearly equal
//! depths) are decided by the f32 test itself, pixel by pixel. The
//! segments therefore reproduce the item buffer pixel for pixel,
//! exact depth ties included.
//!
//! Cost per face: O(spans x segments they overlap + rows) instead of
//! O(pixels); nothing is cleared per pixel.

use super::Face;
use super::raster::{DepthPlane, ItemBuffer, NONE, ScreenPolygon, SpanDepth, for_each_span};

/// A run of pixels start..end of one scan line that shows polygon `id`
/// ([`NONE`] for nothing), with its depth along the line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub start: u32,
    pub end: u32,
    pub id: u32,
    pub depth: SpanDepth,
}

/// The segment lists of every scan line of the five faces, in
/// [`Face::ALL`] order (R rows on the top, R/2 on each side), each face
/// with its own storage and scratch so that the faces can be drawn in
/// parallel.
#[derive(Clone, Debug)]
pub struct SpanBuffer {
    resolution: usize,
    faces: Box<[FaceLines; 5]>,
}

/// The scan lines of one face in one flat allocation: row r's segments are
/// `segments[r * stride..r * stride + lens[r]]`. The stride grows (the
/// rows are laid out again) when a row outgrows it, so a workspace stops
/// allocating once it has met the scene's busiest row.
#[derive(Clone, Debug)]
struct FaceLines {
    segments: Vec<Segment>,
    lens: Vec<u32>,
    stride: usize,
    scratch: Vec<Segment>,
}

/// Segments per row reserved at first (doubled whenever a row needs more).
const INITIAL_STRIDE: usize = 16;

/// One face's scan lines, borrowed for drawing.
pub struct FaceSpans<'a> {
    width: usize,
    lines: &'a mut FaceLines,
}

/// The segment of an empty scan line of `width` pixels.
fn empty_line(width: usize) -> Segment {
    Segment { start: 0, end: width as u32, id: NONE, depth: SpanDepth::EMPTY }
}

impl FaceLines {
    /// `rows` scan lines with no segments.
    fn new(rows: usize) -> FaceLines {
        let filler = empty_line(0);
        FaceLines {
            segments: vec![filler; rows * INITIAL_STRIDE],
            lens: vec![0; rows],
            stride: INITIAL_STRIDE,
            scratch: Vec::new(),
        }
    }

    /// The segments of scan line `row`.
    #[inline]
    fn row(&self, row: usize) -> &[Segment] {
        let base = row * self.stride;
        &self.segments[base..base + self.lens[row] as usize]
    }

    /// Every scan line reset to one empty segment of `width` pixels.
    fn clear(&mut self, width: usize) {
        let empty = empty_line(width);
        for (row, len) in self.lens.iter_mut().enumerate() {
            self.segments[row * self.stride] = empty;
            *len = 1;
        }
    }

    /// Lays the rows out again with room for at least `needed` segments each.
    #[cold]
    fn grow(&mut self, needed: usize) {
        let stride = needed.max(2 * self.stride);
        let mut segments = vec![empty_line(0); self.lens.len() * stride];
        for (row, &len) in self.lens.iter().enumerate() {
            let from = row * self.stride;
            segments[row * stride..row * stride + len as usize]
                .copy_from_slice(&self.segments[from..from + len as usize]);
        }
        (self.segments, self.stride) = (segments, stride);
    }

    /// Row `row`'s segment k replaced by the first `count` (1 to 3) of
    /// `pieces`: [`FaceLines::replace`] (its slow twin in the tests) with
    /// the pieces stored one by one, not by a copy of variable length.
    #[inline]
    fn cut(&mut self, row: usize, k: usize, pieces: [Segment; 3], count: usize) {
        let len = self.lens[row] as usize;
        let new_len = len + count - 1;
        if new_len > self.stride {
            self.grow(new_len);
        }
        let base = row * self.stride;
        let line = &mut self.segments[base..base + self.stride];
        if count > 1 && k + 1 < len {
            line.copy_within(k + 1..len, k + count);
        }
        line[k] = pieces[0];
        if count > 1 {
            line[k + 1] = pieces[1];
        }
        if count > 2 {
            line[k + 2] = pieces[2];
        }
        self.lens[row] = new_len as u32;
    }

    /// Row `row`'s `segments[range] = with`, shifting the tail once.
    #[inline]
    fn replace(&mut self, row: usize, range: std::ops::Range<usize>, with: &[Segment]) {
        let len = self.lens[row] as usize;
        let new_len = len + with.len() - range.len();
        if new_len > self.stride {
            self.grow(new_len);
        }
        let base = row * self.stride;
        let line = &mut self.segments[base..base + self.stride];
        if with.len() != range.len() {
            line.copy_within(range.end..len, range.start + with.len());
        }
        line[range.start..range.start + with.len()].copy_from_slice(with);
        self.lens[row] = new_len as u32;
    }
}

impl SpanBuffer {
    /// Empty scan lines (no segments) for resolution R.
    pub fn new(resolution: usize) -> SpanBuffer {
        let faces = Face::ALL.map(|face| FaceLines::new(face.rows(resolution)));
        SpanBuffer { resolution, faces: Box::new(faces) }
    }

    /// The five faces in [`Face::ALL`] order, every scan line reset to a
    /// single empty segment: disjoint borrows, to draw in parallel.
    pub fn clear_faces(&mut self) -> [FaceSpans<'_>; 5] {
        let width = self.resolution;
        self.faces.each_mut().map(|lines| {
            lines.clear(width);
            FaceSpans { width, lines }
        })
    }

    /// The segments of scan line `row` of a face (empty before any row).
    pub fn segments(&self, face: Face, row: usize) -> &[Segment] {
        self.faces[face.index()].row(row)
    }

    /// Calls `line(row, segments)` for every scan line of a face, in order;
    /// the segments tile the line (0..R).
    pub fn for_each_line(&self, face: Face, mut line: impl FnMut(usize, &[Segment])) {
        let lines = &self.faces[face.index()];
        for row in 0..lines.lens.len() {
            line(row, lines.row(row));
        }
    }

    /// Calls `run(start, end, id)` with the face-local pixel range of
    /// every segment of a face that shows a polygon.
    pub fn for_each_visible(&self, face: Face, mut run: impl FnMut(usize, usize, u32)) {
        let width = self.resolution;
        self.for_each_line(face, |row, segments| {
            for s in segments.iter().filter(|s| s.id != NONE) {
                run(row * width + s.start as usize, row * width + s.end as usize, s.id);
            }
        });
    }

    /// The resolution R.
    pub fn resolution(&self) -> usize {
        self.resolution
    }

    /// The item buffer these segments describe.
    pub fn item_buffer(&self) -> ItemBuffer {
        let r = self.resolution;
        let mut buffer = ItemBuffer::new(r);
        for face in Face::ALL {
            for row in 0..face.rows(r) {
                for s in self.segments(face, row) {
                    buffer.set_items(face, row * r + s.start as usize, row * r + s.end as usize, s.id);
                }
            }
        }
        buffer
    }
}

impl FaceSpans<'_> {
    /// Draws `polygon` with id `id`, calling `span(start, end)` with the
    /// face-local pixel index range of every span it covers (before
    /// visibility: the coverage of the unoccluded polygon).
    pub fn draw(
        &mut self,
        polygon: &ScreenPolygon,
        plane: &DepthPlane,
        id: u32,
        mut span: impl FnMut(usize, usize),
    ) {
        let width = self.width;
        for_each_span(polygon, width, self.lines.lens.len(), |row, c0, c1| {
            let depth = plane.along(row, c0);
            let new = Segment { start: c0 as u32, end: c1 as u32, id, depth };
            insert(self.lines, row, new);
            span(row * width + c0, row * width + c1);
        });
    }
}

/// Inserts span `new` into the tiling of scan line `row`.
#[inline]
fn insert(lines: &mut FaceLines, row: usize, new: Segment) {
    let segments = lines.row(row);
    let first = segments.partition_point(|s| s.end <= new.start);
    // The common case: the span lies in one segment and is wholly in
    // front of it or behind it.
    if let Some(&old) = segments.get(first).filter(|s| new.end <= s.end) {
        match decided(&old, &new, new.start, new.end) {
            Some(true) => return cut(lines, row, first, old, new),
            Some(false) => return,
            None => {}
        }
    }
    insert_general(lines, row, first, new);
}

/// Puts `new` over the part of segment `k` (`old`) of scan line `row`
/// that it covers. No neighbour can carry new's id (a polygon has one
/// span per scan line), so there is nothing to merge.
#[inline]
fn cut(lines: &mut FaceLines, row: usize, k: usize, old: Segment, new: Segment) {
    let (left, right) = (old.start < new.start, new.end < old.end);
    let (before, after) = (Segment { end: new.start, ..old }, Segment { start: new.end, ..old });
    // The pieces that exist, first; the rest of the array is filler.
    let pieces = if left { [before, new, after] } else { [new, after, after] };
    lines.cut(row, k, pieces, 1 + usize::from(left) + usize::from(right));
}

/// Insertion in general: over several segments, or with a depth band to
/// resolve; `first` is the first segment of scan line `row` that `new`
/// overlaps.
#[cold]
fn insert_general(lines: &mut FaceLines, row: usize, first: usize, new: Segment) {
    let mut scratch = std::mem::take(&mut lines.scratch);
    scratch.clear();
    let segments = lines.row(row);
    let mut last = first;
    while let Some(&old) = segments.get(last).filter(|s| s.start < new.end) {
        if old.start < new.start {
            push(&mut scratch, Segment { end: new.start, ..old });
        }
        resolve(&old, &new, old.start.max(new.start), old.end.min(new.end), &mut scratch);
        if old.end > new.end {
            push(&mut scratch, Segment { start: new.end, ..old });
        }
        last += 1;
    }
    lines.replace(row, first..last, &scratch);
    lines.scratch = scratch;
}

/// Appends a run, merged with the previous one when it continues it.
#[inline]
fn push(out: &mut Vec<Segment>, piece: Segment) {
    match out.last_mut() {
        Some(prev) if prev.id == piece.id && prev.end == piece.start => prev.end = piece.end,
        _ => out.push(piece),
    }
}

/// Relative f32 rounding bound used for E: twice 2^-24, which also covers
/// the second-order terms and the f64 evaluation of g (~2^-52).
const ROUNDING: f64 = f32::EPSILON as f64;
/// Absolute slack for subnormal products (f32's smallest step is 2^-149).
const SUBNORMAL: f64 = 1e-40;

/// The real depth of a span at column c and its f32 rounding bound over
/// columns c0..=c1.
#[inline]
fn exact(depth: &SpanDepth, c: u32) -> f64 {
    depth.base as f64 + (c as f64 - depth.origin as f64) * depth.step as f64
}

#[inline]
fn rounding_bound(depth: &SpanDepth, c0: u32, c1: u32) -> f64 {
    let k = (c0 as f64 - depth.origin as f64).abs().max((c1 as f64 - depth.origin as f64).abs());
    ROUNDING * (depth.base.abs() as f64 + 2.0 * k * depth.step.abs() as f64) + SUBNORMAL
}

/// Pushes the runs of columns s..e (both spans cover them) where `new` or
/// `old` is seen: `new` where its f32 depth is larger, or equal with the
/// smaller id (never over nothing on a tie).
fn resolve(old: &Segment, new: &Segment, s: u32, e: u32, out: &mut Vec<Segment>) {
    let piece = |start: u32, end: u32, new_wins: bool| {
        if new_wins { Segment { start, end, ..*new } } else { Segment { start, end, ..*old } }
    };
    if let Some(new_wins) = decided(old, new, s, e) {
        return push(out, piece(s, e, new_wins));
    }
    let tie_to_new = old.id != NONE && new.id < old.id;
    let bound = rounding_bound(&new.depth, s, e - 1) + rounding_bound(&old.depth, s, e - 1);
    let g = |c: u32| exact(&new.depth, c) - exact(&old.depth, c);
    let sure = |c: u32| {
        let v = g(c);
        if v > bound {
            Some(true)
        } else if v < -bound {
            Some(false)
        } else {
            None
        }
    };
    let (first, last) = (sure(s), sure(e - 1));
    if first.is_some() && first == last {
        push(out, piece(s, e, first == Some(true)));
        return;
    }
    // The band |g| <= E around the crossing, widened by a pixel each way.
    let (lo, hi) = band(g(s), new.depth.step as f64 - old.depth.step as f64, bound, s, e);
    // Each side of the band is decided if g is sure, and alike, at both
    // of its ends; otherwise it joins the band.
    let (lo, left) = match (lo > s).then(|| (sure(s), sure(lo - 1))) {
        Some((Some(a), Some(b))) if a == b => (lo, Some(a)),
        _ => (s, None),
    };
    let (hi, right) = match (hi < e).then(|| (sure(hi), sure(e - 1))) {
        Some((Some(a), Some(b))) if a == b => (hi, Some(a)),
        _ => (e, None),
    };
    if let Some(w) = left {
        push(out, piece(s, lo, w));
    }
    for c in lo..hi {
        let (wn, wo) = (new.depth.at(c), old.depth.at(c));
        push(out, piece(c, c + 1, wn > wo || (wn == wo && tie_to_new)));
    }
    if let Some(w) = right {
        push(out, piece(hi, e, w));
    }
}

/// Whether `new` is seen over all of the columns s..e (both spans cover
/// them), when one range of f32 depths lies wholly above the other: f32
/// depths are monotone along a span (k·step and the sum round
/// monotonically), so the ends bound them. `None` when the ranges meet.
#[inline]
fn decided(old: &Segment, new: &Segment, s: u32, e: u32) -> Option<bool> {
    let (n0, n1, o0, o1) = (new.depth.at(s), new.depth.at(e - 1), old.depth.at(s), old.depth.at(e - 1));
    // (Written out, not with min/max, so that a NaN decides nothing.)
    if n0 > o0 && n0 > o1 && n1 > o0 && n1 > o1 {
        Some(true)
    } else if n0 < o0 && n0 < o1 && n1 < o0 && n1 < o1 {
        Some(false)
    } else {
        None
    }
}

/// Columns lo..hi within s..e where |g| may be <= `bound`, for g affine
/// with value `g_s` at s and `slope` per column; all of s..e when the
/// slope gives no usable crossing.
fn band(g_s: f64, slope: f64, bound: f64, s: u32, e: u32) -> (u32, u32) {
    let (a, b) = ((-bound - g_s) / slope, (bound - g_s) / slope);
    if !(a.is_finite() && b.is_finite()) {
        return (s, e);
    }
    let width = (e - s) as f64;
    let lo = (a.min(b).floor() - 1.0).clamp(0.0, width) as u32;
    let hi = (a.max(b).ceil() + 2.0).clamp(0.0, width) as u32;
    (s + lo, s + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    const W: usize = 64;

    fn depth(origin: u32, base: f32, step: f32) -> SpanDepth {
        SpanDepth { origin, base, step }
    }

    /// Ids per pixel after inserting `spans` into an empty line.
    fn line(spans: &[Segment]) -> Vec<u32> {
        let mut lines = FaceLines::new(1);
        lines.clear(W);
        for &s in spans {
            insert(&mut lines, 0, s);
        }
        let segments = lines.row(0);
        assert_eq!(segments.first().map(|s| s.start), Some(0));
        assert!(segments.windows(2).all(|w| w[0].end == w[1].start && w[0].id != w[1].id));
        segments.iter().flat_map(|s| (s.start..s.end).map(move |_| s.id)).collect()
    }

    /// The same by the depth buffer: the per-pixel strict test in id order.
    fn buffered(spans: &[Segment]) -> Vec<u32> {
        let mut sorted = spans.to_vec();
        sorted.sort_by_key(|s| s.id);
        let (mut w, mut id) = (vec![0.0f32; W], vec![NONE; W]);
        for s in &sorted {
            for c in s.start..s.end {
                let v = s.depth.at(c);
                if v > w[c as usize] {
                    (w[c as usize], id[c as usize]) = (v, s.id);
                }
            }
        }
        id
    }

    /// Marsaglia's xorshift64 from `seed`: the tests' reproducible numbers.
    fn xorshift(mut rng: u64) -> impl FnMut() -> u64 {
        move || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            rng
        }
    }

    fn span(start: u32, end: u32, id: u32, base: f32, step: f32) -> Segment {
        Segment { start, end, id, depth: depth(start, base, step) }
    }

    #[test]
    fn many_spans_in_one_line_grow_it_and_match_the_buffer() {
        // Narrow spans at scattered columns and depths: rows far longer
        // than the initial stride, cuts with long tails and with none.
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15u64);
        for _ in 0..50 {
            let spans: Vec<Segment> = (0..60)
                .map(|id| {
                    let start = (next() % (W as u64 - 1)) as u32;
                    let end = start + 1 + (next() % 4) as u32;
                    let base = 0.1 + (next() % 1000) as f32 * 1e-3;
                    span(start, end.min(W as u32), id, base, (next() % 21) as f32 * 1e-4 - 1e-3)
                })
                .collect();
            assert_eq!(line(&spans), buffered(&spans));
        }
    }

    #[test]
    fn cuts_store_what_replace_stores() {
        let mut next = xorshift(0x2545_f491_4f6c_dd1du64);
        for _ in 0..200 {
            // Three rows (so that growing moves rows), the middle one cut.
            let (mut fast, mut slow) = (FaceLines::new(3), FaceLines::new(3));
            let width = 40 + (next() % 40) as usize;
            for lines in [&mut fast, &mut slow] {
                lines.clear(width);
                for row in 0..3 {
                    for c in 1..width as u32 {
                        let piece = Segment { start: c, end: width as u32, id: c, depth: SpanDepth::EMPTY };
                        let len = lines.row(row).len();
                        let last = Segment { end: c, ..lines.row(row)[len - 1] };
                        lines.replace(row, len - 1..len, &[last, piece]);
                    }
                }
            }
            let k = (next() % (width as u64)) as usize;
            let old = fast.row(1)[k];
            let pieces: [Segment; 3] = std::array::from_fn(|m| Segment { id: 1000 + m as u32, ..old });
            let count = 1 + (next() % 3) as usize;
            fast.cut(1, k, pieces, count);
            slow.replace(1, k..k + 1, &pieces[..count]);
            for row in 0..3 {
                assert_eq!(fast.row(row), slow.row(row), "k {k}, count {count}, row {row}");
            }
        }
    }

    #[test]
    fn crossing_spans_split_where_the_buffer_does() {
        // w_a = 1 + 0.01 k, w_b = 1.3 - 0.01 k: they cross inside.
        let spans = [span(4, 50, 2, 1.0, 0.01), span(10, 60, 1, 1.3 - 0.06, -0.01)];
        assert_eq!(line(&spans), buffered(&spans));
        let reversed = [spans[1], spans[0]];
        assert_eq!(line(&reversed), buffered(&spans));
    }

    #[test]
    fn ties_go_to_the_smaller_id_and_never_beat_nothing() {
        let spans = [span(0, 40, 5, 0.5, 0.0), span(20, 64, 3, 0.5, 0.0), span(30, 35, 1, 0.0, 0.0)];
        let ids = line(&spans);
        assert_eq!(ids, buffered(&spans));
        assert_eq!((ids[19], ids[20], ids[39], ids[40]), (5, 3, 3, 3));
        // A span of w = 0 (and one of NaN) shows nothing over an empty line.
        let none = [span(0, 10, 0, 0.0, 0.0), span(10, 20, 1, f32::NAN, 0.0)];
        assert_eq!(line(&none), vec![NONE; W]);
    }

    #[test]
    fn nearly_equal_depths_follow_the_f32_test_pixel_by_pixel() {
        // Slopes differing in the last bits: the f32 comparison flips back
        // and forth over many pixels, and every flip must be kept.
        let mut next = xorshift(0x2545_f491_4f6c_dd1du64);
        for _ in 0..200 {
            let base = 1.0 + (next() % 1000) as f32 * 1e-3;
            let step = (next() % 2001) as f32 * 1e-5 - 0.01;
            let ulps = |x: f32, n: u64| f32::from_bits(x.to_bits().wrapping_add((n % 5) as u32));
            let a = next() as u32 % 20;
            let b = 20 + next() as u32 % 20;
            let spans = [
                span(a, W as u32, 7, base, step),
                Segment {
                    start: b,
                    end: W as u32 - 3,
                    id: 4,
                    depth: depth(a, ulps(base, next()), ulps(step, next())),
                },
                span(b + 1, b + 9, 9, base * 1.5, 0.0),
            ];
            assert_eq!(line(&spans), buffered(&spans), "{spans:?}");
        }
    }
}
