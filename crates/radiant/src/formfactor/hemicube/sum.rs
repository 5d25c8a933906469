//! Summing delta form factors over an item buffer (Rushmeier, Baum & Hall 1991;
//! the pixel-coherence pseudocode at ~690-700).

use super::Face;
use super::raster::NONE;
use super::spans::SpanBuffer;

/// F_j += ΔF_q for every pixel q showing j: one addition per pixel.
pub fn per_pixel(items: &[u32], delta: &[f64], acc: &mut [f64]) {
    for (&id, &f) in items.iter().zip(delta) {
        if id != NONE {
            acc[id as usize] += f;
        }
    }
}

/// The same sum over the visible segments of a span buffer: one
/// difference of cumulative factors per segment, F_j += C(end-1) -
/// C(start-1), with C the cumulative factors of the face in scan order.
pub fn by_segments(spans: &SpanBuffer, face: Face, cumulative: &[f64], acc: &mut [f64]) {
    spans
        .for_each_visible(face, |start, end, id| acc[id as usize] += cumulative_span(cumulative, start, end));
}

/// C(end-1) - C(start-1): the factor of pixels start..end (end > start).
#[inline]
fn cumulative_span(cumulative: &[f64], start: usize, end: usize) -> f64 {
    cumulative[end - 1] - if start == 0 { 0.0 } else { cumulative[start - 1] }
}

/// The factor of the pixels start..end of a face: a difference of two
/// cumulative factors with pixel coherence, a plain sum without.
#[inline]
pub fn span(delta: &[f64], cumulative: &[f64], start: usize, end: usize, runs: bool) -> f64 {
    if runs { cumulative_span(cumulative, start, end) } else { delta[start..end].iter().sum() }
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
            let (mut a, mut b) = (vec![0.0; 2], vec![0.0; 2]);
            per_pixel(items.items(face), d.face(face), &mut a);
            by_segments(&spans, face, d.cumulative(face), &mut b);
            // Both see 0 in front of 1 from column 4 on (0.1 (c + 0.5) + 0.1 > 0.5).
            assert!(a[0] > 0.0 && a[1] > 0.0);
            for (x, y) in a.iter().zip(&b) {
                // At most 16 x 8 pixels, each sum within 4 ε per pixel.
                assert!((x - y).abs() <= 4.0 * 128.0 * f64::EPSILON * x, "{face:?}: {a:?} vs {b:?}");
            }
        }
        let (delta, cumulative) = (d.face(Face::Top), d.cumulative(Face::Top));
        assert!((span(delta, cumulative, 3, 6, true) - span(delta, cumulative, 3, 6, false)).abs() < 1e-15);
        assert_eq!(span(delta, cumulative, 0, 2, true), cumulative[1]);
    }
}
