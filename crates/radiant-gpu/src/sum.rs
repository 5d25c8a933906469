//! The host-side sums of the paper's HW method (Rushmeier, Baum & Hall 1991: the
//! delta form factor sums, and pixel coherence): delta form factors over an item buffer read back from the
//! GPU, per pixel or by runs of equal ids.

use radiant::formfactor::FormFactorRow;
use radiant::formfactor::hemicube::NONE;

/// F_j += ΔF_q for every pixel q showing j: one addition per pixel.
pub fn per_pixel(items: &[u32], delta: &[f64], row: &mut FormFactorRow) {
    for (&id, &f) in items.iter().zip(delta) {
        if id != NONE {
            row.add(id as usize, f);
        }
    }
}

/// The same sum with pixel coherence: for each maximal run q0..q1 of one
/// id in scan order, F_j += C(q1 - 1) - C(q0 - 1), with C the face's
/// cumulative factors (one subtraction per run, not one addition per
/// pixel; error a few ε per run, as on the CPU).
pub fn by_runs(items: &[u32], cumulative: &[f64], row: &mut FormFactorRow) {
    let before = |q: usize| if q == 0 { 0.0 } else { cumulative[q - 1] };
    let mut start = 0;
    for q in 1..=items.len() {
        if q == items.len() || items[q] != items[start] {
            if items[start] != NONE {
                row.add(items[start] as usize, before(q) - before(start));
            }
            start = q;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_and_pixels_give_the_same_sums() {
        let delta = [0.1, 0.2, 0.05, 0.15, 0.3, 0.2];
        let mut cumulative = delta;
        for k in 1..delta.len() {
            cumulative[k] += cumulative[k - 1];
        }
        let items = [2, 2, NONE, 0, 0, 2];
        let (mut a, mut b) = (FormFactorRow::new(3), FormFactorRow::new(3));
        per_pixel(&items, &delta, &mut a);
        by_runs(&items, &cumulative, &mut b);
        for (x, y) in a.values().iter().zip(b.values()) {
            assert!((x - y).abs() < 1e-15, "{:?} vs {:?}", a.values(), b.values());
        }
        assert!((a.values()[2] - 0.5).abs() < 1e-15 && (a.values()[0] - 0.45).abs() < 1e-15);
        assert_eq!(a.values()[1], 0.0);
    }
}
