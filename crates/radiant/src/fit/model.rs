//! The models that can be fitted, their parameters, and the bounded
//! reparametrisation the optimiser works in.
//!
//! Every fitted model *is* a path-tracer [`Material`]: Ward's published
//! model is [`Ward`] with [`WardNormalisation::Ward1992`], Sandford-Robertson
//! is [`SandfordRobertson`], so what is fitted is what renders.
//!
//! Bounds by MINUIT's reparametrisation `s(x) = (1 + sin x) / 2` (James &
//! Roos 1975, "MINUIT", Comput. Phys. Commun. 10): unlike a logistic map it
//! does not flatten out near a bound, so a parameter driven to a bound by
//! an early step can come back:
//! - Ward, per band: `rho_d + rho_s = s(x_1)` (at most 1, as the material
//!   requires) split by `s(x_2)`; `alpha = 0.005 + 0.995 s(x)`;
//! - Sandford-Robertson, per band: `rho_d + epsilon = G(b) s(x_1)` (the
//!   specular part stays non-negative) split by `s(x_2)`; `b = 20 s(x)`,
//!   `e = 0.01 + 0.99 s(x)`.

use crate::material::{
    Material, MaterialError, Rgb, SandfordRobertson, Ward, WardNormalisation, grazing_mean,
};

/// Smallest Ward roughness fitted.
pub const MIN_ALPHA: f64 = 0.005;
const MAX_B: f64 = SandfordRobertson::MAX_GRAZING;
const MIN_E: f64 = SandfordRobertson::MIN_LOBE_WIDTH;
/// Keeps sums of reflectances strictly inside their bound after rounding.
const INSIDE: f64 = 1.0 - 1e-12;

/// A model to fit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelKind {
    /// Ward 1992, isotropic (`alpha_x = alpha_y`).
    Ward,
    /// Ward 1992, anisotropic; `alpha_x` along the data's `phi = 0`.
    WardAniso,
    SandfordRobertson,
}

impl ModelKind {
    pub const ALL: [ModelKind; 3] = [ModelKind::Ward, ModelKind::WardAniso, ModelKind::SandfordRobertson];

    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Ward => "ward",
            ModelKind::WardAniso => "ward-aniso",
            ModelKind::SandfordRobertson => "sandford-robertson",
        }
    }

    pub fn from_name(name: &str) -> Option<ModelKind> {
        ModelKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Unconstrained parameters for `bands` bands.
    pub fn dimension(self, bands: usize) -> usize {
        2 * bands
            + match self {
                ModelKind::Ward => 1,
                ModelKind::WardAniso | ModelKind::SandfordRobertson => 2,
            }
    }
}

/// Physical parameters of a model (reflectances per band; one band is
/// carried as three equal ones).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ModelParams {
    /// Ward 1992: `rho_d / pi + rho_s exp(...) / (4 pi a_x a_y sqrt(cos_i cos_o))`.
    Ward { rho_d: Rgb, rho_s: Rgb, alpha_x: f64, alpha_y: f64 },
    /// Sandford-Robertson: hemispherical diffuse reflectance and emissivity,
    /// grazing parameter, lobe width.
    SandfordRobertson { rho_d: Rgb, epsilon: Rgb, b: f64, e: f64 },
}

/// A named parameter value: a number, or one per band.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    Scalar(f64),
    Bands(Vec<f64>),
}

/// `[0, 1]` from any real.
fn bounded(x: f64) -> f64 {
    0.5 * (1.0 + x.sin())
}

/// The inverse of [`bounded`] on `[-pi/2, pi/2]`.
fn unbounded(p: f64) -> f64 {
    (2.0 * p.clamp(0.0, 1.0) - 1.0).asin()
}

fn band(c: Rgb, b: usize) -> f64 {
    c.to_array()[b]
}

/// Per-band `(total, share)` to `(total share, total (1 - share))`.
fn split(x: &[f64], bands: usize, scale: f64) -> (Rgb, Rgb) {
    let mut a = [0.0; 3];
    let mut b = [0.0; 3];
    for k in 0..3 {
        let j = k.min(bands - 1);
        let total = scale * INSIDE * bounded(x[2 * j]);
        let share = bounded(x[2 * j + 1]);
        (a[k], b[k]) = (total * share, total * (1.0 - share));
    }
    (Rgb::from_array(a), Rgb::from_array(b))
}

fn unsplit(a: Rgb, b: Rgb, bands: usize, scale: f64) -> Vec<f64> {
    let mut x = Vec::with_capacity(2 * bands);
    for k in 0..bands {
        let total = band(a, k) + band(b, k);
        x.push(unbounded(total / (scale * INSIDE)));
        x.push(unbounded(if total > 0.0 { band(a, k) / total } else { 0.5 }));
    }
    x
}

impl ModelParams {
    /// Unpacks unconstrained parameters.
    pub fn unpack(kind: ModelKind, bands: usize, x: &[f64]) -> ModelParams {
        let tail = &x[2 * bands..];
        let alpha = |v: f64| (MIN_ALPHA + (1.0 - MIN_ALPHA) * bounded(v)).min(1.0);
        match kind {
            ModelKind::Ward | ModelKind::WardAniso => {
                let (rho_d, rho_s) = split(x, bands, 1.0);
                let alpha_x = alpha(tail[0]);
                let alpha_y = if kind == ModelKind::Ward { alpha_x } else { alpha(tail[1]) };
                ModelParams::Ward { rho_d, rho_s, alpha_x, alpha_y }
            }
            ModelKind::SandfordRobertson => {
                let b = MAX_B * bounded(tail[0]);
                let (rho_d, epsilon) = split(x, bands, grazing_mean(b));
                ModelParams::SandfordRobertson {
                    rho_d,
                    epsilon,
                    b,
                    e: (MIN_E + (1.0 - MIN_E) * bounded(tail[1])).min(1.0),
                }
            }
        }
    }

    /// The unconstrained parameters of `self` (inverse of [`Self::unpack`],
    /// values clamped into the bounds).
    pub fn pack(&self, kind: ModelKind, bands: usize) -> Vec<f64> {
        let inner = |v: f64, lo: f64, hi: f64| unbounded((v - lo) / (hi - lo));
        match *self {
            ModelParams::Ward { rho_d, rho_s, alpha_x, alpha_y } => {
                let mut x = unsplit(rho_d, rho_s, bands, 1.0);
                x.push(inner(alpha_x, MIN_ALPHA, 1.0));
                if kind == ModelKind::WardAniso {
                    x.push(inner(alpha_y, MIN_ALPHA, 1.0));
                }
                x
            }
            ModelParams::SandfordRobertson { rho_d, epsilon, b, e } => {
                let mut x = unsplit(rho_d, epsilon, bands, grazing_mean(b));
                x.push(inner(b, 0.0, MAX_B));
                x.push(inner(e, MIN_E, 1.0));
                x
            }
        }
    }

    /// The path-tracer material with exactly these parameters.
    pub fn material(&self) -> Result<Material, MaterialError> {
        match *self {
            ModelParams::Ward { rho_d, rho_s, alpha_x, alpha_y } => Ward::new(rho_d, rho_s, alpha_x, alpha_y)
                .map(|w| Material::Ward(w.with_normalisation(WardNormalisation::Ward1992))),
            ModelParams::SandfordRobertson { rho_d, epsilon, b, e } => {
                SandfordRobertson::new(rho_d, epsilon, b, e).map(Material::SandfordRobertson)
            }
        }
    }

    /// Named values as reported (`--json`, the table): reflectances per
    /// band (one number for one band).
    pub fn named(&self, kind: ModelKind, bands: usize) -> Vec<(&'static str, ParamValue)> {
        let per_band = |c: Rgb| {
            if bands == 1 { ParamValue::Scalar(c.r) } else { ParamValue::Bands(c.to_array().to_vec()) }
        };
        match *self {
            ModelParams::Ward { rho_d, rho_s, alpha_x, alpha_y } => {
                let mut v = vec![("rho_d", per_band(rho_d)), ("rho_s", per_band(rho_s))];
                if kind == ModelKind::WardAniso {
                    v.push(("alpha_x", ParamValue::Scalar(alpha_x)));
                    v.push(("alpha_y", ParamValue::Scalar(alpha_y)));
                } else {
                    v.push(("alpha", ParamValue::Scalar(alpha_x)));
                }
                v
            }
            ModelParams::SandfordRobertson { rho_d, epsilon, b, e } => vec![
                ("rho_d", per_band(rho_d)),
                ("rho_s", per_band(Rgb::WHITE - rho_d - epsilon)),
                ("epsilon", per_band(epsilon)),
                ("b", ParamValue::Scalar(b)),
                ("e", ParamValue::Scalar(e)),
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::flatten;

    #[test]
    fn pack_and_unpack_are_inverse_inside_the_bounds() {
        let cases = [
            (
                ModelKind::Ward,
                1,
                ModelParams::Ward {
                    rho_d: Rgb::splat(0.3),
                    rho_s: Rgb::splat(0.2),
                    alpha_x: 0.1,
                    alpha_y: 0.1,
                },
            ),
            (
                ModelKind::WardAniso,
                3,
                ModelParams::Ward {
                    rho_d: Rgb::new(0.1, 0.2, 0.3),
                    rho_s: Rgb::new(0.5, 0.4, 0.3),
                    alpha_x: 0.05,
                    alpha_y: 0.3,
                },
            ),
            (
                ModelKind::SandfordRobertson,
                3,
                ModelParams::SandfordRobertson {
                    rho_d: Rgb::new(0.2, 0.1, 0.05),
                    epsilon: Rgb::new(0.1, 0.2, 0.25),
                    b: 0.7,
                    e: 0.2,
                },
            ),
        ];
        for (kind, bands, p) in cases {
            let x = p.pack(kind, bands);
            assert_eq!(x.len(), kind.dimension(bands));
            let q = ModelParams::unpack(kind, bands, &x);
            let (want, got) = (flatten(&p.named(kind, bands)), flatten(&q.named(kind, bands)));
            let gap = want.iter().zip(&got).map(|(w, g)| (w - g).abs()).fold(0.0, f64::max);
            assert!(gap < 1e-9, "{p:?} vs {q:?}");
            assert!(q.material().is_ok());
        }
    }

    #[test]
    fn any_unconstrained_point_is_a_valid_material() {
        for kind in ModelKind::ALL {
            for x0 in [-30.0, -3.0, 0.0, 2.5, 30.0] {
                let x: Vec<f64> = (0..kind.dimension(3)).map(|k| x0 * (1.0 - 0.3 * k as f64)).collect();
                let p = ModelParams::unpack(kind, 3, &x);
                assert!(p.material().is_ok(), "{kind:?} {x:?}: {p:?} {:?}", p.material());
            }
        }
    }
}
