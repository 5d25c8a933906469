//! Piecewise-constant distributions on `[0, 1]` and `[0, 1]^2`, sampled by
//! inverting their cumulative distribution (pbrt-v4 section A.1, "Sampling
//! 1D and 2D functions": a marginal over rows, a conditional per row).

/// A density proportional to non-negative cell weights on `[0, 1]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution1d {
    /// Cell weights divided by their mean (the density on each cell).
    density: Vec<f64>,
    /// Cumulative probabilities at the cell boundaries (`n + 1`, last 1).
    cdf: Vec<f64>,
    /// Sum of the weights over the cell count (the function's integral).
    integral: f64,
}

impl Distribution1d {
    /// Weights must be finite and >= 0; all-zero weights give the
    /// uniform density.
    pub fn new(weights: &[f64]) -> Distribution1d {
        let n = weights.len().max(1);
        let sum: f64 = weights.iter().sum();
        let integral = sum / n as f64;
        let density: Vec<f64> =
            if sum > 0.0 { weights.iter().map(|w| w / integral).collect() } else { vec![1.0; n] };
        let mut cdf = Vec::with_capacity(n + 1);
        cdf.push(0.0);
        for d in &density {
            cdf.push(cdf.last().copied().unwrap_or(0.0) + d / n as f64);
        }
        let total = cdf[n];
        cdf.iter_mut().for_each(|c| *c /= total);
        Distribution1d { density, cdf, integral }
    }

    pub fn len(&self) -> usize {
        self.density.len()
    }

    /// The mean of the weights.
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// A point `x` in `[0, 1)`, its cell and its density.
    pub fn sample(&self, u: f64) -> (f64, usize, f64) {
        let n = self.len();
        let k = (self.cdf.partition_point(|c| *c <= u).max(1) - 1).min(n - 1);
        let width = self.cdf[k + 1] - self.cdf[k];
        let t = if width > 0.0 { ((u - self.cdf[k]) / width).clamp(0.0, 1.0) } else { 0.5 };
        let x = ((k as f64 + t) / n as f64).min(1.0 - f64::EPSILON);
        (x, k, self.density[k])
    }

    /// The density at `x` in `[0, 1]`.
    pub fn pdf(&self, x: f64) -> f64 {
        let k = ((x * self.len() as f64) as usize).min(self.len() - 1);
        self.density[k]
    }
}

/// A density proportional to non-negative weights on a `width x height`
/// grid of cells over `[0, 1]^2` (rows along `v`).
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution2d {
    rows: Vec<Distribution1d>,
    marginal: Distribution1d,
}

impl Distribution2d {
    /// `weights[j * width + i]` is the weight of cell `(i, j)`.
    pub fn new(weights: &[f64], width: usize) -> Distribution2d {
        let rows: Vec<Distribution1d> = weights.chunks(width.max(1)).map(Distribution1d::new).collect();
        let marginal = Distribution1d::new(&rows.iter().map(Distribution1d::integral).collect::<Vec<_>>());
        Distribution2d { rows, marginal }
    }

    /// A point `(u, v)` in `[0, 1)^2` and its density.
    pub fn sample(&self, u: [f64; 2]) -> ([f64; 2], f64) {
        let (v, j, pv) = self.marginal.sample(u[1]);
        let (x, _, pu) = self.rows[j].sample(u[0]);
        ([x, v], pu * pv)
    }

    /// The density at `(u, v)`.
    pub fn pdf(&self, p: [f64; 2]) -> f64 {
        let j = ((p[1] * self.rows.len() as f64) as usize).min(self.rows.len() - 1);
        self.marginal.pdf(p[1]) * self.rows[j].pdf(p[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_d_inverts_its_cdf_and_pdf_matches_weights() {
        let d = Distribution1d::new(&[1.0, 3.0, 0.0, 4.0]);
        assert_eq!(d.integral(), 2.0);
        assert_eq!(d.pdf(0.3), 1.5);
        assert_eq!(d.pdf(0.6), 0.0);
        // Cell 1 holds [1/8, 4/8) of the probability.
        let (x, k, p) = d.sample(0.3);
        assert_eq!((k, p), (1, 1.5));
        assert!((x - (0.25 + 0.25 * (0.3 - 0.125) / 0.375)).abs() < 1e-12);
        for u in [0.0, 0.124, 0.5, 0.499, 0.999999] {
            let (x, _, p) = d.sample(u);
            assert!(p > 0.0 && d.pdf(x) == p, "{u}: {x} {p}");
        }
    }

    #[test]
    fn two_d_density_integrates_to_one_and_samples_follow_it() {
        let w: Vec<f64> = (0..12).map(|k| (k % 5) as f64).collect();
        let d = Distribution2d::new(&w, 4);
        let (nx, ny) = (4, 3);
        let total: f64 = (0..nx * ny)
            .map(|k| d.pdf([((k % nx) as f64 + 0.5) / nx as f64, ((k / nx) as f64 + 0.5) / ny as f64]))
            .sum::<f64>()
            / (nx * ny) as f64;
        assert!((total - 1.0).abs() < 1e-12);
        let n = 64;
        let mut counts = [0usize; 12];
        for a in 0..n {
            for b in 0..n {
                let (p, pdf) = d.sample([(a as f64 + 0.5) / n as f64, (b as f64 + 0.5) / n as f64]);
                assert!((pdf - d.pdf(p)).abs() < 1e-12);
                counts[((p[1] * 3.0) as usize) * 4 + (p[0] * 4.0) as usize] += 1;
            }
        }
        let sum: f64 = w.iter().sum();
        for (c, wk) in counts.iter().zip(&w) {
            let expected = wk / sum * (n * n) as f64;
            // A stratified grid: each cell's count is within a row's worth.
            assert!((*c as f64 - expected).abs() <= 2.0 * n as f64, "{c} vs {expected}");
        }
    }
}
