//! One fit: a model, a criterion, multi-start Levenberg-Marquardt in the
//! bounded parametrisation of [`super::model`], and the fitted model's
//! errors under both criteria and its energy check.
//!
//! Multi-start: a fixed list of lobe widths (and grazing parameters) with
//! reflectances guessed from the data; each start runs a few iterations,
//! the best continues to convergence. Deterministic: the same data give
//! the same fit on any thread count.

use super::FitError;
use super::albedo::{EnergyCheck, energy_check};
use super::lm::{LmOptions, LmResult, covariance, minimise};
use super::model::{ModelKind, ModelParams, ParamValue};
use super::objective::{Criterion, Problem};
use crate::material::{Rgb, grazing_mean};

/// Options of a fit.
#[derive(Clone, Copy, Debug)]
pub struct FitOptions {
    /// Iterations of each start before the best is continued.
    pub start_iterations: usize,
    pub lm: LmOptions,
}

impl Default for FitOptions {
    fn default() -> FitOptions {
        FitOptions { start_iterations: 12, lm: LmOptions::default() }
    }
}

/// A fitted model.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    pub kind: ModelKind,
    pub criterion: Criterion,
    pub params: ModelParams,
    /// Standard errors of [`ModelParams::named`]'s values, flattened in
    /// that order (Gauss-Newton covariance of the criterion's residuals).
    pub standard_errors: Option<Vec<f64>>,
    /// Point-wise weighted RMS error (1/sr).
    pub rms: f64,
    /// Lobe-feature RMS error; `None` without in-plane scans.
    pub lobe_error: Option<f64>,
    pub energy: EnergyCheck,
    pub iterations: usize,
}

/// Flattens named values.
pub fn flatten(named: &[(&'static str, ParamValue)]) -> Vec<f64> {
    named
        .iter()
        .flat_map(|(_, v)| match v {
            ParamValue::Scalar(x) => vec![*x],
            ParamValue::Bands(x) => x.clone(),
        })
        .collect()
}

/// Diffuse level guessed from the data: `pi` times the lower quartile per
/// band, clamped to a plausible reflectance.
fn diffuse_guess(problem: &Problem) -> Rgb {
    let bands = problem.data.bands;
    let mut out = [0.0; 3];
    for (b, o) in out.iter_mut().enumerate() {
        let mut v: Vec<f64> = problem.data.samples.iter().map(|s| s.value[b.min(bands - 1)]).collect();
        v.sort_by(f64::total_cmp);
        *o = (std::f64::consts::PI * v[v.len() / 4]).clamp(0.01, 0.9);
    }
    Rgb::from_array(out)
}

/// The starting points, in physical parameters.
fn starts(kind: ModelKind, diffuse: Rgb) -> Vec<ModelParams> {
    let rho_s = (Rgb::WHITE - diffuse) * 0.5;
    let ward = |alpha_x, alpha_y| ModelParams::Ward { rho_d: diffuse, rho_s, alpha_x, alpha_y };
    match kind {
        ModelKind::Ward => [0.03, 0.1, 0.3].map(|a| ward(a, a)).to_vec(),
        ModelKind::WardAniso => {
            [(0.05, 0.05), (0.2, 0.2), (0.05, 0.2), (0.2, 0.05)].map(|(x, y)| ward(x, y)).to_vec()
        }
        ModelKind::SandfordRobertson => {
            let mut v = Vec::new();
            for b in [0.3, 2.0] {
                let g = grazing_mean(b);
                let rho_d = (diffuse * g).map(|x| x.min(0.6 * g));
                let epsilon = (Rgb::splat(0.8 * g) - rho_d).map(|x| x.max(0.02 * g));
                for e in [0.05, 0.15, 0.4] {
                    v.push(ModelParams::SandfordRobertson { rho_d, epsilon, b, e });
                }
            }
            v
        }
    }
}

/// Residuals at unconstrained `x`.
fn objective(problem: &Problem, kind: ModelKind, criterion: Criterion, x: &[f64]) -> Option<Vec<f64>> {
    let material = ModelParams::unpack(kind, problem.data.bands, x).material().ok()?;
    Some(problem.residuals(&material, criterion))
}

/// Fits `kind` to the problem's data under `criterion`.
pub fn fit(
    problem: &Problem,
    kind: ModelKind,
    criterion: Criterion,
    options: FitOptions,
) -> Result<Fit, FitError> {
    fit_until(problem, kind, criterion, options, &|| false)
}

/// [`fit`], asking `stop` before every iteration; [`FitError::Stopped`]
/// when it says so.
pub fn fit_until(
    problem: &Problem,
    kind: ModelKind,
    criterion: Criterion,
    options: FitOptions,
    stop: &dyn Fn() -> bool,
) -> Result<Fit, FitError> {
    if criterion == Criterion::Lobe && problem.scans.is_empty() {
        return Err(FitError::NoScans);
    }
    let bands = problem.data.bands;
    let starts = starts(kind, diffuse_guess(problem));
    let f = |x: &[f64]| objective(problem, kind, criterion, x);
    let short = LmOptions { max_iterations: options.start_iterations, ..options.lm };
    let mut best: Option<LmResult> = None;
    for start in &starts {
        if let Some(r) = minimise(&f, &start.pack(kind, bands), short, stop)
            && best.as_ref().is_none_or(|b| r.cost < b.cost)
        {
            best = Some(r);
        }
    }
    let best = best.ok_or(FitError::NoStart)?;
    let result = minimise(&f, &best.x, options.lm, stop).ok_or(FitError::NoStart)?;
    if stop() {
        return Err(FitError::Stopped);
    }
    report(problem, kind, criterion, &result)
}

/// The fit's parameters, errors and energy check at the optimum.
fn report(
    problem: &Problem,
    kind: ModelKind,
    criterion: Criterion,
    result: &LmResult,
) -> Result<Fit, FitError> {
    let bands = problem.data.bands;
    let params = ModelParams::unpack(kind, bands, &result.x);
    let material = params.material().map_err(|e| FitError::Model(e.to_string()))?;
    Ok(Fit {
        kind,
        criterion,
        params,
        standard_errors: physical_errors(kind, bands, result),
        rms: problem.rms(&material),
        lobe_error: problem.lobe_error(&material),
        energy: energy_check(&material, 96),
        iterations: result.iterations,
    })
}

/// Standard errors carried from the unconstrained parameters to the
/// physical ones by the delta method (`C_p = G C G^T`, `G` by central
/// differences of [`ModelParams::unpack`]).
fn physical_errors(kind: ModelKind, bands: usize, result: &LmResult) -> Option<Vec<f64>> {
    let n = result.x.len();
    let internal = covariance(result)?;
    let physical = |x: &[f64]| flatten(&ModelParams::unpack(kind, bands, x).named(kind, bands));
    let p0 = physical(&result.x);
    let h = 1e-6;
    let mut g = nalgebra::DMatrix::zeros(p0.len(), n);
    for k in 0..n {
        let (mut a, mut b) = (result.x.clone(), result.x.clone());
        a[k] += h;
        b[k] -= h;
        let (pa, pb) = (physical(&a), physical(&b));
        for j in 0..p0.len() {
            g[(j, k)] = (pa[j] - pb[j]) / (2.0 * h);
        }
    }
    let cov = &g * internal * g.transpose();
    Some((0..p0.len()).map(|j| cov[(j, j)].max(0.0).sqrt()).collect())
}
