//! False-colour pictures of numbers: a perceptual colour map and the
//! picture of a view-factor matrix (one pixel block per entry, log scale).
//!
//! The colour map is viridis (van der Walt & Smith, matplotlib 2.0's default,
//! designed to be perceptually uniform and readable in grey and by colour-blind
//! viewers); nine of its published sRGB stops are interpolated linearly.

use super::image::{ImageWriteError, write_png_rgb8};
use std::path::Path;

/// sRGB stops of viridis at t = 0, 1/8, ..., 1 (matplotlib's `_viridis_data`
/// sampled at those points, as the widely published hex codes #440154 ...
/// #fde725).
const VIRIDIS: [[u8; 3]; 9] = [
    [68, 1, 84],
    [72, 40, 120],
    [62, 73, 137],
    [49, 104, 142],
    [38, 130, 142],
    [31, 158, 137],
    [53, 183, 121],
    [110, 206, 88],
    [253, 231, 37],
];

/// The viridis colour of `t` in [0, 1] (clamped; NaN maps to 0).
pub fn viridis(t: f64) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let k = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - k as f64;
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    std::array::from_fn(|c| (a[c] as f64 + f * (b[c] as f64 - a[c] as f64)).round() as u8)
}

/// Log-scale range of a matrix picture: entries at or below `floor` get the
/// map's darkest colour, the largest entry its brightest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogScale {
    /// log10 of the smallest shown value.
    pub low: f64,
    /// log10 of the largest value.
    pub high: f64,
}

impl LogScale {
    /// The scale from `floor` to the largest positive entry of `values`
    /// (at least one decade wide).
    pub fn of(values: &[f64], floor: f64) -> LogScale {
        let max = values.iter().copied().filter(|v| v.is_finite()).fold(0.0_f64, f64::max);
        let high = if max > 0.0 { max.log10() } else { 0.0 };
        LogScale { low: floor.log10().min(high - 1.0), high }
    }

    /// Position of `v` on the scale, in [0, 1]; non-positive values give 0.
    pub fn position(&self, v: f64) -> f64 {
        if v > 0.0 { ((v.log10() - self.low) / (self.high - self.low)).clamp(0.0, 1.0) } else { 0.0 }
    }
}

/// Writes the picture of an `n` x `n` row-major matrix as PNG: entry (i, j)
/// is a square block of pixels at row i, column j (as many pixels as fit
/// in `max_side`), coloured by [`viridis`] of its [`LogScale`] position.
/// Returns the scale used. With more rows than `max_side`, the picture is
/// `max_side` wide and each pixel shows the largest entry of the block of
/// entries it covers (so small bright features stay visible).
pub fn write_matrix_png(
    path: &Path,
    values: &[f64],
    n: usize,
    floor: f64,
    max_side: usize,
) -> Result<LogScale, ImageWriteError> {
    let scale = LogScale::of(values, floor);
    let max_side = max_side.max(1);
    let side = match n {
        0 => 1,
        n if n >= max_side => max_side,
        n => n * (max_side / n),
    };
    let mut bytes = Vec::with_capacity(side * side * 3);
    for py in 0..side {
        let rows = covered(py, side, n);
        for px in 0..side {
            let cols = covered(px, side, n);
            let v =
                rows.clone().flat_map(|i| cols.clone().map(move |j| values[i * n + j])).fold(0.0, f64::max);
            bytes.extend_from_slice(&viridis(scale.position(v)));
        }
    }
    write_png_rgb8(path, side as u32, side as u32, bytes)?;
    Ok(scale)
}

/// The matrix indices pixel `p` of `side` covers on an axis of `n` entries
/// (at least one).
fn covered(p: usize, side: usize, n: usize) -> std::ops::Range<usize> {
    if n == 0 {
        return 0..0;
    }
    let start = p * n / side;
    let end = ((p + 1) * n / side).max(start + 1).min(n);
    start..end
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_hits_its_stops_and_clamps() {
        assert_eq!(viridis(0.0), [68, 1, 84]);
        assert_eq!(viridis(1.0), [253, 231, 37]);
        assert_eq!(viridis(0.5), [38, 130, 142]);
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(7.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        // Luminance-ordered: the green channel rises monotonically.
        let greens: Vec<u8> = (0..=64).map(|k| viridis(k as f64 / 64.0)[1]).collect();
        assert!(greens.windows(2).all(|w| w[0] <= w[1]));
    }

    #[test]
    fn log_scale_spans_floor_to_max() {
        let s = LogScale::of(&[0.0, 1e-3, 0.5, f64::NAN], 1e-6);
        assert!((s.high - 0.5f64.log10()).abs() < 1e-12);
        assert_eq!(s.low, -6.0);
        assert_eq!(s.position(0.5), 1.0);
        assert_eq!(s.position(1e-9), 0.0);
        assert_eq!(s.position(0.0), 0.0);
        assert!((s.position(10f64.powf((s.low + s.high) / 2.0)) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn coverage_partitions_the_axis() {
        for (n, side) in [(3, 9), (10, 4), (390, 390), (1000, 512), (7, 7)] {
            let mut next = 0;
            for p in 0..side {
                let r = covered(p, side, n);
                assert!(r.start <= next.max(r.start) && !r.is_empty() && r.end <= n);
                next = r.end;
            }
            assert_eq!(next, n, "n = {n}, side = {side}");
        }
    }

    #[test]
    fn matrix_picture_shows_the_largest_entry_of_each_block() {
        let dir = std::env::temp_dir().join(format!("radiant-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let n = 4;
        let mut f = vec![0.0; n * n];
        f[n + 2] = 0.25; // (1, 2)
        let path = dir.join("m.png");
        let scale = write_matrix_png(&path, &f, n, 1e-6, 2).unwrap();
        assert_eq!(scale.position(0.25), 1.0);
        let img = ::image::open(&path).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (2, 2));
        // Entry (1, 2) lies in the top-right 2 x 2 block.
        assert_eq!(img.get_pixel(1, 0).0, viridis(1.0));
        assert_eq!(img.get_pixel(0, 0).0, viridis(0.0));
        assert_eq!(img.get_pixel(1, 1).0, viridis(0.0));
    }
}
