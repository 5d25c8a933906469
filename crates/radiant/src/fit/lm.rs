//! Levenberg-Marquardt least squares (Levenberg 1944; Marquardt 1963, "An
//! algorithm for least-squares estimation of nonlinear parameters", SIAM
//! J. Appl. Math. 11), with Marquardt's scaling of the damping by the
//! diagonal of `J^T J`, and a central-difference Jacobian.
//!
//! Unconstrained: bounds are the caller's, by reparametrisation (see
//! [`super::model`]). Deterministic: no randomness, a fixed order of
//! operations for given inputs.

use nalgebra::{DMatrix, DVector};

/// When to stop.
#[derive(Clone, Copy, Debug)]
pub struct LmOptions {
    /// Jacobian evaluations at most.
    pub max_iterations: usize,
    /// Stop when [`STALLED_STEPS`] accepted steps in a row each lower the
    /// cost by less than this fraction.
    pub relative_tolerance: f64,
    /// Central-difference step in the (unconstrained) parameters.
    pub step: f64,
}

impl Default for LmOptions {
    fn default() -> LmOptions {
        LmOptions { max_iterations: 200, relative_tolerance: 1e-12, step: 1e-6 }
    }
}

/// The minimiser found.
#[derive(Clone, Debug, PartialEq)]
pub struct LmResult {
    pub x: Vec<f64>,
    /// Sum of squared residuals at `x`.
    pub cost: f64,
    /// `J^T J` at `x` (column-major, `n x n`).
    pub normal_matrix: Vec<f64>,
    /// `sum_i r_i^2 J_i^T J_i` at `x` (column-major), for the
    /// heteroscedasticity-consistent covariance.
    pub meat_matrix: Vec<f64>,
    pub residual_count: usize,
    pub iterations: usize,
}

/// Accepted steps in a row with a gain below the tolerance before stopping
/// (a single small gain is common while the damping is still large in a
/// narrow valley).
pub const STALLED_STEPS: usize = 4;

fn cost_of(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// Central-difference Jacobian, `m x n`; `None` where a probe is invalid.
fn jacobian(f: &dyn Fn(&[f64]) -> Option<Vec<f64>>, x: &[f64], m: usize, h: f64) -> Option<DMatrix<f64>> {
    let mut j = DMatrix::zeros(m, x.len());
    let mut probe = x.to_vec();
    for k in 0..x.len() {
        probe[k] = x[k] + h;
        let plus = f(&probe)?;
        probe[k] = x[k] - h;
        let minus = f(&probe)?;
        probe[k] = x[k];
        for i in 0..m {
            j[(i, k)] = (plus[i] - minus[i]) / (2.0 * h);
        }
    }
    Some(j)
}

/// Minimises `|f(x)|^2` from `x0`. `f` returns `None` where `x` is not
/// admissible (such steps are refused). Returns `None` if `f(x0)` is not.
/// `stop` is asked before every iteration; when it says so, the best point
/// so far is returned.
pub fn minimise(
    f: &dyn Fn(&[f64]) -> Option<Vec<f64>>,
    x0: &[f64],
    options: LmOptions,
    stop: &dyn Fn() -> bool,
) -> Option<LmResult> {
    let n = x0.len();
    let mut x = x0.to_vec();
    let mut r = f(&x)?;
    let m = r.len();
    let mut cost = cost_of(&r);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut stalled = 0;
    while iterations < options.max_iterations && cost > 0.0 && !stop() {
        iterations += 1;
        let Some(j) = jacobian(f, &x, m, options.step) else { break };
        let normal = j.transpose() * &j;
        let gradient = j.transpose() * DVector::from_vec(r.clone());
        let mut improved = None;
        while lambda < 1e16 {
            let mut a = normal.clone();
            for k in 0..n {
                a[(k, k)] += lambda * normal[(k, k)].max(1e-12);
            }
            let Some(delta) = a.cholesky().map(|c| c.solve(&(-&gradient))) else {
                lambda *= 10.0;
                continue;
            };
            let trial: Vec<f64> = x.iter().zip(delta.iter()).map(|(a, d)| a + d).collect();
            match f(&trial) {
                Some(rt) if cost_of(&rt) < cost => {
                    improved = Some((trial, rt));
                    break;
                }
                _ => lambda *= 4.0,
            }
        }
        let Some((trial, rt)) = improved else { break };
        let new_cost = cost_of(&rt);
        let gain = (cost - new_cost) / cost;
        (x, r, cost) = (trial, rt, new_cost);
        lambda = (lambda / 3.0).max(1e-12);
        stalled = if gain < options.relative_tolerance { stalled + 1 } else { 0 };
        if stalled >= STALLED_STEPS {
            break;
        }
    }
    let j = jacobian(f, &x, m, options.step).unwrap_or_else(|| DMatrix::zeros(m, n));
    let normal = j.transpose() * &j;
    let mut weighted = j.clone();
    for (i, ri) in r.iter().enumerate() {
        weighted.row_mut(i).scale_mut(ri.abs());
    }
    let meat = weighted.transpose() * &weighted;
    Some(LmResult {
        x,
        cost,
        normal_matrix: normal.as_slice().to_vec(),
        meat_matrix: meat.as_slice().to_vec(),
        residual_count: m,
        iterations,
    })
}

/// The covariance of the parameters by the heteroscedasticity-consistent
/// sandwich `(J^T J)^-1 (sum r_i^2 J_i^T J_i) (J^T J)^-1 m / (m - n)`
/// (White 1980, "A heteroskedasticity-consistent covariance matrix
/// estimator", Econometrica 48; the `m / (m - n)` factor is MacKinnon &
/// White's HC1): measured BRDFs have errors that grow with the value, which
/// the plain `s^2 (J^T J)^-1` would understate at the peak. `None` if `J^T
/// J` is singular or there are no more residuals than parameters.
pub fn covariance(result: &LmResult) -> Option<DMatrix<f64>> {
    let (n, m) = (result.x.len(), result.residual_count);
    if m <= n {
        return None;
    }
    let bread = DMatrix::from_column_slice(n, n, &result.normal_matrix).try_inverse()?;
    let meat = DMatrix::from_column_slice(n, n, &result.meat_matrix);
    Some(&bread * meat * &bread * (m as f64 / (m - n) as f64))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_rosenbrock_minimum() {
        let f = |x: &[f64]| Some(vec![10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0]]);
        let r = minimise(&f, &[-1.2, 1.0], LmOptions::default(), &|| false).unwrap();
        assert!((r.x[0] - 1.0).abs() < 1e-6 && (r.x[1] - 1.0).abs() < 1e-6, "{r:?}");
    }

    #[test]
    fn fits_an_exponential_and_its_uncertainty() {
        // y = 2 exp(-0.5 t) + noise of known size: the standard error of
        // the rate must match the spread over many noise draws.
        use rand::RngExt;
        let t: Vec<f64> = (0..40).map(|k| k as f64 * 0.2).collect();
        let mut rates = Vec::new();
        let mut predicted = 0.0;
        let mut rng = rand_pcg::Pcg64Mcg::new(7);
        for _ in 0..40 {
            let y: Vec<f64> =
                t.iter().map(|t| 2.0 * (-0.5 * t).exp() + 0.02 * (rng.random::<f64>() - 0.5)).collect();
            let f = |x: &[f64]| Some(t.iter().zip(&y).map(|(t, y)| x[0] * (-x[1] * t).exp() - y).collect());
            let r = minimise(&f, &[1.0, 1.0], LmOptions::default(), &|| false).unwrap();
            rates.push(r.x[1]);
            predicted += covariance(&r).unwrap()[(1, 1)].sqrt() / 40.0;
        }
        let mean = rates.iter().sum::<f64>() / 40.0;
        let spread = (rates.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / 39.0).sqrt();
        assert!((mean - 0.5).abs() < 4.0 * spread / 40f64.sqrt() + 1e-3, "mean rate {mean}");
        assert!(
            spread > 0.5 * predicted && spread < 2.0 * predicted,
            "spread {spread} vs predicted {predicted}"
        );
    }
}
