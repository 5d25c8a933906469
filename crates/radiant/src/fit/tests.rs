//! Whole fits on synthetic data from known parameters: recovery without
//! noise (within 1 %), recovery with noise within the fit's own standard
//! errors, energy checks, and determinism.

use super::*;
use crate::material::Rgb;

fn truth(kind: ModelKind) -> (usize, ModelParams) {
    match kind {
        ModelKind::Ward => (
            1,
            ModelParams::Ward {
                rho_d: Rgb::splat(0.25),
                rho_s: Rgb::splat(0.12),
                alpha_x: 0.12,
                alpha_y: 0.12,
            },
        ),
        ModelKind::WardAniso => (
            3,
            ModelParams::Ward {
                rho_d: Rgb::new(0.3, 0.2, 0.1),
                rho_s: Rgb::new(0.1, 0.12, 0.15),
                alpha_x: 0.08,
                alpha_y: 0.25,
            },
        ),
        ModelKind::SandfordRobertson => (
            3,
            ModelParams::SandfordRobertson {
                rho_d: Rgb::new(0.25, 0.15, 0.1),
                epsilon: Rgb::new(0.2, 0.3, 0.35),
                b: 0.6,
                e: 0.15,
            },
        ),
    }
}

fn data(kind: ModelKind, noise: f64, seed: u64) -> (Measurements, Vec<f64>) {
    let (bands, p) = truth(kind);
    let m = p.material().unwrap();
    let data = synthesize(|wi, wo| m.eval(wo, wi).to_array(), bands, &Layout::default(), noise, seed);
    (data, flatten(&p.named(kind, bands)))
}

fn fitted(kind: ModelKind, criterion: Criterion, data: &Measurements) -> (Fit, Vec<f64>) {
    let problem = Problem::new(data);
    let f = fit(&problem, kind, criterion, FitOptions::default()).unwrap();
    let v = flatten(&f.params.named(kind, data.bands));
    (f, v)
}

#[test]
fn noise_free_data_give_back_their_parameters_within_one_percent() {
    for kind in ModelKind::ALL {
        let (d, want) = data(kind, 0.0, 1);
        for criterion in
            [Criterion::PointWise(Weighting::Plain), Criterion::PointWise(Weighting::Log), Criterion::Lobe]
        {
            let (f, got) = fitted(kind, criterion, &d);
            for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                assert!(
                    (g - w).abs() <= 0.01 * w.abs(),
                    "{kind:?} {criterion:?}: parameter {k} = {g}, true {w}\n{f:?}"
                );
            }
            assert!(f.rms < 1e-3, "{kind:?} {criterion:?}: rms {}", f.rms);
        }
    }
}

#[test]
fn noisy_data_give_parameters_within_their_standard_errors() {
    // 3 % multiplicative noise: each parameter within 4 of its standard
    // errors (sandwich covariance of the point-wise residuals), and those
    // errors small enough (10 % of the value, or 0.02 for values below 0.2)
    // for the check to mean something.
    for kind in ModelKind::ALL {
        let (d, want) = data(kind, 0.03, 7);
        let (f, got) = fitted(kind, Criterion::PointWise(Weighting::Plain), &d);
        let se = f.standard_errors.clone().unwrap();
        for k in 0..want.len() {
            assert!(
                (got[k] - want[k]).abs() <= 4.0 * se[k] && se[k] < 0.1 * want[k].abs().max(0.2),
                "{kind:?}: parameter {k} = {} +- {}, true {}",
                got[k],
                se[k],
                want[k]
            );
        }
    }
}

#[test]
fn fitted_models_conserve_energy() {
    // The bounds of the parametrisation (rho_d + rho_s <= 1 for Ward,
    // rho_d + epsilon <= G(b) for Sandford-Robertson) keep every fitted
    // albedo at most 1; the check measures it.
    for kind in ModelKind::ALL {
        let (d, _) = data(kind, 0.03, 5);
        for criterion in [Criterion::PointWise(Weighting::Plain), Criterion::Lobe] {
            let (f, _) = fitted(kind, criterion, &d);
            assert!(f.energy.max_albedo <= 1.0 + 2e-3, "{kind:?} {criterion:?}: {:?}", f.energy);
        }
    }
}

#[test]
fn fits_are_deterministic() {
    let (d, _) = data(ModelKind::Ward, 0.03, 3);
    let a = fitted(ModelKind::Ward, Criterion::Lobe, &d).0;
    let b = fitted(ModelKind::Ward, Criterion::Lobe, &d).0;
    assert_eq!(a, b);
}
