//! Summing delta form factors over what a face shows: per pixel (Cohen &
//! Greenberg 1985) or, with pixel coherence, by runs of equal ids with
//! cumulative factors (Rushmeier, Baum & Hall 1991, the pixel-coherence
//! pseudocode). Public so that the GPU crate's host sums of the paper's HW
//! method are these same functions.

use super::Face;
use super::raster::NONE;
use super::spans::SpanBuffer;

/// F_j += ΔF_q for every pixel q showing j (`items[q] = j`, [`NONE`] for
/// nothing): one addition per pixel, `add(j, ΔF_q)`.
#[inline]
pub fn per_pixel(items: &[u32], delta: &[f64], mut add: impl FnMut(usize, f64)) {
    for (&id, &f) in items.iter().zip(delta) {
        if id != NONE {
            add(id as usize, f);
        }
    }
}

/// The paper's pixel coherence: scanning the face in scan order, at every
/// change of id the run q0..q1 just ended adds C(q1 - 1) - C(q0 - 1) to its
/// id, with C the cumulative factors of the face in the same order (an
/// integer comparison per pixel, one addition per change of id). A run may
/// continue from the end of one pixel row onto the next: C runs over the
/// whole face.
#[inline]
pub fn runs(items: &[u32], cumulative: &[f64], mut add: impl FnMut(usize, f64)) {
    let Some(&first) = items.first() else { return };
    let (mut current, mut before) = (first, 0.0);
    let mut close = |id: u32, end: f64, before: f64| {
        if id != NONE {
            add(id as usize, end - before);
        }
    };
    for (q, &id) in items.iter().enumerate().skip(1) {
        if id != current {
            let end = cumulative[q - 1];
            close(current, end, before);
            (current, before) = (id, end);
        }
    }
    close(current, cumulative[items.len() - 1], before);
}

/// The same sums over the visible segments of a span buffer: with pixel
/// coherence one difference of cumulative factors per segment, F_j +=
/// C(end-1) - C(start-1), without it the segment's delta factors one by one.
pub(super) fn by_segments(
    spans: &SpanBuffer,
    face: Face,
    (delta, cumulative): (&[f64], &[f64]),
    pixel: bool,
    acc: &mut [f64],
) {
    if pixel {
        by_segment_boundaries(spans, face, cumulative, acc);
    } else {
        spans.for_each_visible(face, |start, end, id| {
            acc[id as usize] += span(delta, cumulative, start, end, false)
        });
    }
}

/// The pixel-coherent sums of [`by_segments`], reading each cumulative
/// factor once: the segments tile their scan line, so C(end-1) of one is
/// C(start-1) of the next. The same two numbers and the same difference
/// per segment as [`span`], hence the same sums bit for bit.
fn by_segment_boundaries(spans: &SpanBuffer, face: Face, cumulative: &[f64], acc: &mut [f64]) {
    let width = spans.resolution();
    spans.for_each_line(face, |row, segments| {
        let line = &cumulative[row * width..(row + 1) * width];
        let mut before = if row == 0 { 0.0 } else { cumulative[row * width - 1] };
        for s in segments {
            let after = line[s.end as usize - 1];
            if s.id != NONE {
                acc[s.id as usize] += after - before;
            }
            before = after;
        }
    });
}

/// C(end-1) - C(start-1): the factor of pixels start..end (end > start).
#[inline]
fn cumulative_span(cumulative: &[f64], start: usize, end: usize) -> f64 {
    cumulative[end - 1] - if start == 0 { 0.0 } else { cumulative[start - 1] }
}

/// The factor of the pixels start..end of a face: a difference of two
/// cumulative factors with pixel coherence, a plain sum without.
#[inline]
pub(super) fn span(delta: &[f64], cumulative: &[f64], start: usize, end: usize, pixel: bool) -> f64 {
    if pixel { cumulative_span(cumulative, start, end) } else { delta[start..end].iter().sum() }
}

#[cfg(test)]
mod tests {
    use super::super::DeltaFormFactors;
    use super::super::clip::MAX_CLIPPED;
    use super::super::raster::{DepthPlane, ScreenPolygon};
    use super::*;

    fn rectangle(x: [f64; 2], y: [f64; 2]) -> ScreenPolygon {
        let mut points = [[0.0; 2]; MAX_CLIPPED];
        points[..4].copy_from_slice(&[[x[0], y[0]], [x[1], y[0]], [x[1], y[1]], [x[0], y[1]]]);
        ScreenPolygon { points, len: 4 }
    }

    #[test]
    fn segments_and_pixels_give_the_same_sums() {
        let d = DeltaFormFactors::new(16).unwrap();
        let mut spans = SpanBuffer::new(16);
        for mut target in spans.clear_faces() {
            let flat = DepthPlane { x_coef: 0.0, y_coef: 0.0, constant: 0.5 };
            let slope = DepthPlane { x_coef: 0.1, y_coef: 0.0, constant: 0.1 };
            target.draw(&rectangle([0.2, 12.3], [1.0, 7.7]), &flat, 1, |_, _| {});
            target.draw(&rectangle([3.0, 16.0], [0.0, 5.0]), &slope, 0, |_, _| {});
        }
        let items = spans.item_buffer();
        for face in Face::ALL {
            let mut sums = [[0.0; 2]; 4];
            let factors = (d.face(face), d.cumulative(face));
            per_pixel(items.items(face), d.face(face), |j, f| sums[0][j] += f);
            runs(items.items(face), d.cumulative(face), |j, f| sums[1][j] += f);
            by_segments(&spans, face, factors, true, &mut sums[2]);
            by_segments(&spans, face, factors, false, &mut sums[3]);
            // All see 0 in front of 1 from column 4 on (0.1 (c + 0.5) + 0.1 > 0.5).
            let a = sums[0];
            assert!(a[0] > 0.0 && a[1] > 0.0);
            for b in &sums[1..] {
                for (x, y) in a.iter().zip(b) {
                    // At most 16 x 8 pixels, each sum within 4 ε per pixel.
                    assert!((x - y).abs() <= 4.0 * 128.0 * f64::EPSILON * x, "{face:?}: {a:?} vs {b:?}");
                }
            }
        }
        let (delta, cumulative) = (d.face(Face::Top), d.cumulative(Face::Top));
        assert!((span(delta, cumulative, 3, 6, true) - span(delta, cumulative, 3, 6, false)).abs() < 1e-15);
        assert_eq!(span(delta, cumulative, 0, 2, true), cumulative[1]);
    }

    #[test]
    fn shared_boundaries_give_the_segment_sums_bit_for_bit() {
        let d = DeltaFormFactors::new(24).unwrap();
        let mut spans = SpanBuffer::new(24);
        for (f, mut target) in spans.clear_faces().into_iter().enumerate() {
            for id in 0..6u32 {
                let (x, y) = ((id * 3 + f as u32) as f64 * 0.9, (id * 2) as f64 * 0.7);
                let plane =
                    DepthPlane { x_coef: 0.01 * id as f64, y_coef: -0.003, constant: 0.2 + 0.05 * id as f64 };
                target.draw(&rectangle([x, x + 9.3], [y, y + 6.1]), &plane, id, |_, _| {});
            }
        }
        for face in Face::ALL {
            let cumulative = d.cumulative(face);
            let mut fast = [0.0; 6];
            by_segments(&spans, face, (d.face(face), cumulative), true, &mut fast);
            let mut slow = [0.0; 6];
            spans.for_each_visible(face, |start, end, id| {
                slow[id as usize] += span(d.face(face), cumulative, start, end, true)
            });
            assert!(slow.iter().filter(|&&f| f > 0.0).count() >= 2, "{face:?}: {slow:?}");
            assert_eq!(fast, slow, "{face:?}");
        }
    }

    #[test]
    fn runs_follow_the_papers_pseudocode_across_rows() {
        let delta = [0.1, 0.2, 0.05, 0.15, 0.3, 0.2];
        let mut cumulative = delta;
        for k in 1..delta.len() {
            cumulative[k] += cumulative[k - 1];
        }
        // A run of 2 continuing over a row end (rows of 3), a gap, a last run.
        for items in [[2, 2, NONE, 0, 0, 2], [NONE, 1, 1, 1, 1, NONE], [3; 6]] {
            let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
            let mut additions = 0;
            per_pixel(&items, &delta, |j, f| a[j] += f);
            runs(&items, &cumulative, |j, f| {
                b[j] += f;
                additions += 1;
            });
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() < 1e-15, "{items:?}: {a:?} vs {b:?}");
            }
            let changes = items.windows(2).filter(|w| w[0] != w[1]).count();
            let visible_runs = (0..items.len())
                .filter(|&q| items[q] != NONE && (q == 0 || items[q - 1] != items[q]))
                .count();
            assert!(visible_runs <= changes + 1);
            assert_eq!(additions, visible_runs, "{items:?}: one addition per visible run");
        }
        runs(&[], &[], |_, _| panic!("nothing to add"));
    }
}
