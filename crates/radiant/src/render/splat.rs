//! Splat accumulation for one band of image rows (see [`Filter`] for the
//! reconstruction rule): filled by one worker, then merged into the
//! layer's sums in band order, so the image does not depend on which
//! thread rendered which band.

use super::film::{Layer, Splat};
use super::filter::Filter;
use crate::material::Rgb;

/// Most pixels a sample reaches along one axis.
const MAX_TAPS: usize = 16;

/// The largest filter radius (px) a block can splat.
pub(crate) const MAX_RADIUS: f64 = (MAX_TAPS / 2) as f64 - 0.5;

/// Weighted sums for image rows `y0..y1` (a band plus the filter's reach).
pub(crate) struct SplatBlock {
    width: usize,
    y0: usize,
    cells: Vec<Splat>,
    /// The filter's weight at `d = k r / TABLE` (linear interpolation
    /// between entries; 2e-6 relative error for the Gaussian).
    table: [f64; TABLE + 1],
    radius: f64,
    /// Most pixel centres within the radius on one axis: `ceil(2 r)` (a
    /// half-open interval of length `2 r` holds no more integers).
    taps: usize,
}

/// Intervals of the weight table over `[0, radius]`.
const TABLE: usize = 1024;

impl SplatBlock {
    /// A block for the samples of rows `rows`, wide enough for `filter`.
    pub fn new(width: usize, height: usize, rows: std::ops::Range<usize>, filter: &Filter) -> SplatBlock {
        let reach = filter.radius().ceil() as usize;
        let (y0, y1) = (rows.start.saturating_sub(reach), (rows.end + reach).min(height));
        let radius = filter.radius();
        let mut table = [0.0; TABLE + 1];
        for (k, w) in table.iter_mut().enumerate() {
            *w = filter.weight(k as f64 * radius / TABLE as f64);
        }
        let taps = ((2.0 * radius).ceil() as usize).min(MAX_TAPS);
        SplatBlock { width, y0, cells: vec![Splat::default(); width * (y1 - y0)], table, radius, taps }
    }

    /// The filter weight at distance `d` (px) from a pixel centre.
    fn weight(&self, d: f64) -> f64 {
        let t = d.abs() * (TABLE as f64 / self.radius);
        if t >= TABLE as f64 {
            return 0.0;
        }
        let k = t as usize;
        let f = t - k as f64;
        self.table[k] + f * (self.table[k + 1] - self.table[k])
    }

    /// Adds sample radiance `l` taken at film point `(x, y)` (px) to every
    /// pixel whose centre lies within the filter's radius: the centres
    /// `c` with `|x - c| < r` on each axis, at most `taps` of them (4 for
    /// the default Gaussian, r = 2 px).
    pub fn add(&mut self, x: f64, y: f64, l: Rgb) {
        let rows = self.cells.len() / self.width.max(1);
        let first = |c: f64| (c - 0.5 - self.radius).ceil().max(0.0) as usize;
        let (i0, j0) = (first(x), first(y).max(self.y0));
        let (i1, j1) = ((i0 + self.taps).min(self.width), (j0 + self.taps).min(self.y0 + rows));
        // Separable weights, each evaluated once per sample.
        let mut wx = [0.0; MAX_TAPS];
        for (i, w) in (i0..i1).zip(&mut wx) {
            *w = self.weight(x - (i as f64 + 0.5));
        }
        for j in j0..j1 {
            let wy = self.weight(y - (j as f64 + 0.5));
            if wy == 0.0 {
                continue;
            }
            let row = &mut self.cells[(j - self.y0) * self.width..][i0..i1];
            for (cell, w) in row.iter_mut().zip(&wx) {
                let w = wy * w;
                cell.sum += l * w;
                cell.weight += w;
            }
        }
    }

    /// Adds this block's sums into the layer's.
    pub fn merge_into(&self, layer: &mut Layer) {
        let start = self.y0 * self.width;
        for (target, cell) in layer.splats_mut()[start..start + self.cells.len()].iter_mut().zip(&self.cells)
        {
            target.sum += cell.sum;
            target.weight += cell.weight;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::Film;

    /// A constant radiance is reproduced exactly wherever any weight fell
    /// (the normalisation by the weight sum), and a sample's weight goes
    /// to the pixels within the radius only.
    #[test]
    fn constant_radiance_is_reproduced_and_support_is_bounded() {
        let filter = Filter::Gaussian { stddev: 0.5 };
        let mut film = Film::new(8, 8, &["final"]);
        let mut block = SplatBlock::new(8, 8, 2..4, &filter);
        block.add(3.3, 2.7, Rgb::splat(2.0));
        block.merge_into(film.layer_mut("final").unwrap());
        let splats = film.layer("final").unwrap().splats();
        let touched: Vec<usize> = (0..64).filter(|k| splats[*k].weight > 0.0).collect();
        // Centres within 2 px of x = 3.3: columns 2..=4 (1.5 is 1.8 away, 5.5 is 2.2); rows 1..=4.
        let expected: Vec<usize> = (1..=4)
            .flat_map(|j| (1..=4).map(move |i| j * 8 + i))
            .filter(|k| {
                let (i, j) = ((k % 8) as f64 + 0.5, (k / 8) as f64 + 0.5);
                (i - 3.3f64).abs() < 2.0 && (j - 2.7f64).abs() < 2.0
            })
            .collect();
        assert_eq!(touched, expected);
        let image = film.mean_image("final").unwrap();
        assert!(touched.iter().all(|k| (image.pixels[*k].g - 2.0).abs() < 1e-12));
    }
}
