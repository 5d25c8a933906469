//! Microfacet distributions: Beckmann and GGX (Trowbridge-Reitz),
//! isotropic or anisotropic, with Smith's separable shadowing-masking and
//! sampling of the distribution of visible normals.
//!
//! Normal distributions (Walter et al. 2007, "Microfacet models for
//! refraction through rough surfaces", EGSR, eqs. 25 and 33, with the
//! anisotropic forms of Heitz 2014, "Understanding the masking-shadowing
//! function in microfacet-based BRDFs", JCGT 3(2), eqs. 83 and 84):
//! - Beckmann `D(m) = exp(-(m_x^2/a_x^2 + m_y^2/a_y^2) / m_z^2) / (pi a_x a_y m_z^4)`;
//! - GGX `D(m) = 1 / (pi a_x a_y (m_x^2/a_x^2 + m_y^2/a_y^2 + m_z^2)^2)`.
//!
//! Smith's masking `G1(v, m) = 1 / (1 + Lambda(v))` for `v.m` and `v.z` of
//! one sign, with `a = 1 / (alpha_v tan(theta_v))`, `alpha_v` the roughness
//! along `v`'s azimuth: Beckmann `Lambda = (erf(a) - 1) / 2 + exp(-a^2) / (2 a sqrt(pi))`
//! (exact), GGX `Lambda = (-1 + sqrt(1 + 1/a^2)) / 2` (Heitz 2014, eqs. 72
//! and 86). `G(wo, wi, m) = G1(wo, m) G1(wi, m)`.
//!
//! Visible normals `D_wo(m) = G1(wo, m) max(0, wo.m) D(m) / wo.z` (Heitz &
//! d'Eon 2014, "Importance sampling microfacet-based BSDFs using the
//! distribution of visible normals", EGSR, eq. 2) are sampled by
//! stretching `wo` to the unit-roughness configuration, drawing the slopes
//! of visible microfacets there and unstretching (ibid., section 4): for
//! GGX by Heitz 2018's projected hemisphere ("Sampling the GGX
//! distribution of visible normals", JCGT 7(4)); for Beckmann the `x`
//! slope by inverting its cumulative distribution
//! `C(x) = (1 + erf(x) + tan(theta) exp(-x^2) / sqrt(pi)) / 2`, normalised
//! at `x = cot(theta)`, with Newton steps in `b = erf(x)` safeguarded by
//! bisection (after Jakob 2014, "An improved visible normal sampling
//! routine for the Beckmann distribution"), and the `y` slope from the
//! standard normal.

use super::special::{erf, erf_inv};
use crate::geom::Vec3;
use std::f64::consts::PI;

/// Which microfacet normal distribution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Distribution {
    Beckmann,
    Ggx,
}

impl Distribution {
    /// The model for a Mitsuba `distribution` name.
    pub fn from_name(name: &str) -> Option<Distribution> {
        match name {
            "beckmann" => Some(Distribution::Beckmann),
            "ggx" => Some(Distribution::Ggx),
            _ => None,
        }
    }
}

/// Smallest roughness accepted: below it a surface is better modelled as
/// smooth, and the distributions' floating-point range runs out.
pub const MIN_ALPHA: f64 = 1e-4;

/// A microfacet distribution of roughness `alpha_x` along the local `x`
/// (tangent) axis and `alpha_y` along `y`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Microfacet {
    pub distribution: Distribution,
    pub alpha_x: f64,
    pub alpha_y: f64,
}

impl Microfacet {
    /// Checks `MIN_ALPHA <= alpha <= 4` (beyond that the surface is
    /// effectively diffuse and the tails carry no meaning).
    pub fn new(distribution: Distribution, alpha_x: f64, alpha_y: f64) -> Result<Microfacet, String> {
        for a in [alpha_x, alpha_y] {
            if !(MIN_ALPHA..=4.0).contains(&a) {
                return Err(format!("microfacet roughness alpha must be in [{MIN_ALPHA}, 4], got {a}"));
            }
        }
        Ok(Microfacet { distribution, alpha_x, alpha_y })
    }

    pub fn is_isotropic(&self) -> bool {
        self.alpha_x == self.alpha_y
    }

    /// The normal distribution `D(m)` (1/sr, projected: `integral D m_z dm = 1`).
    pub fn d(&self, m: Vec3) -> f64 {
        if m.z <= 0.0 {
            return 0.0;
        }
        let (x, y) = (m.x / self.alpha_x, m.y / self.alpha_y);
        let z2 = m.z * m.z;
        let norm = PI * self.alpha_x * self.alpha_y;
        match self.distribution {
            Distribution::Beckmann => (-(x * x + y * y) / z2).exp() / (norm * z2 * z2),
            Distribution::Ggx => {
                let t = x * x + y * y + z2;
                1.0 / (norm * t * t)
            }
        }
    }

    /// Smith's `Lambda(v)` for a direction above the surface.
    fn lambda(&self, v: Vec3) -> f64 {
        let xy = (self.alpha_x * v.x).powi(2) + (self.alpha_y * v.y).powi(2);
        if xy == 0.0 {
            return 0.0;
        }
        // 1 / a^2 = alpha_v^2 tan^2(theta).
        let inv_a2 = xy / (v.z * v.z);
        match self.distribution {
            Distribution::Ggx => 0.5 * (-1.0 + (1.0 + inv_a2).sqrt()),
            Distribution::Beckmann => {
                let a = 1.0 / inv_a2.sqrt();
                0.5 * (erf(a) - 1.0) + (-a * a).exp() / (2.0 * a * PI.sqrt())
            }
        }
    }

    /// Smith's masking of direction `v` by microfacets of normal `m`.
    pub fn g1(&self, v: Vec3, m: Vec3) -> f64 {
        if v.dot(m) * v.z <= 0.0 || v.z == 0.0 {
            return 0.0;
        }
        let v = if v.z < 0.0 { -v } else { v };
        1.0 / (1.0 + self.lambda(v))
    }

    /// Separable shadowing-masking `G1(wo, m) G1(wi, m)`.
    pub fn g(&self, wo: Vec3, wi: Vec3, m: Vec3) -> f64 {
        self.g1(wo, m) * self.g1(wi, m)
    }

    /// Density of [`Microfacet::sample_visible`] (per sr of `m`), for `wo`
    /// above the surface.
    pub fn pdf_visible(&self, wo: Vec3, m: Vec3) -> f64 {
        if wo.z <= 0.0 {
            return 0.0;
        }
        self.g1(wo, m) * wo.dot(m).max(0.0) * self.d(m) / wo.z
    }

    /// A microfacet normal visible from `wo` (above the surface), drawn
    /// from `D_wo`.
    pub fn sample_visible(&self, wo: Vec3, u: [f64; 2]) -> Vec3 {
        let stretched = Vec3::new(self.alpha_x * wo.x, self.alpha_y * wo.y, wo.z).normalize();
        let (sx, sy) = match self.distribution {
            Distribution::Ggx => return self.sample_ggx(stretched, u),
            Distribution::Beckmann => beckmann_visible_slopes(stretched, u),
        };
        Vec3::new(-sx * self.alpha_x, -sy * self.alpha_y, 1.0).normalize()
    }

    /// Heitz 2018, listing 1: a point on the projected hemisphere around
    /// the stretched `v`, lifted and unstretched.
    fn sample_ggx(&self, v: Vec3, u: [f64; 2]) -> Vec3 {
        let len2 = v.x * v.x + v.y * v.y;
        let t1 = if len2 > 0.0 { Vec3::new(-v.y, v.x, 0.0) / len2.sqrt() } else { Vec3::X };
        let t2 = v.cross(t1);
        let r = u[0].sqrt();
        let phi = 2.0 * PI * u[1];
        let (p1, p2) = (r * phi.cos(), r * phi.sin());
        let s = 0.5 * (1.0 + v.z);
        let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * p2;
        let nh = p1 * t1 + p2 * t2 + (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt() * v;
        Vec3::new(self.alpha_x * nh.x, self.alpha_y * nh.y, nh.z.max(1e-12)).normalize()
    }
}

/// Slopes `(x, y)` of a visible normal of the unit-roughness Beckmann
/// surface seen from the unit direction `v`, rotated to `v`'s azimuth.
fn beckmann_visible_slopes(v: Vec3, u: [f64; 2]) -> (f64, f64) {
    let sin = (v.x * v.x + v.y * v.y).sqrt();
    let (cos_phi, sin_phi) = if sin > 0.0 { (v.x / sin, v.y / sin) } else { (1.0, 0.0) };
    let tan = sin / v.z;
    let x = beckmann_visible_slope_x(tan, u[0].clamp(1e-12, 1.0 - 1e-12));
    let y = erf_inv((2.0 * u[1] - 1.0).clamp(-1.0 + 1e-15, 1.0 - 1e-15));
    (cos_phi * x - sin_phi * y, sin_phi * x + cos_phi * y)
}

/// The `x` slope with `C(x) / C(cot(theta)) = u` (module docs), found in
/// `b = erf(x)` on `(-1, erf(cot(theta)))`.
fn beckmann_visible_slope_x(tan: f64, u: f64) -> f64 {
    if tan < 1e-8 {
        return erf_inv(2.0 * u - 1.0);
    }
    let cot = 1.0 / tan;
    let k = tan / PI.sqrt();
    let cdf = |b: f64, x: f64| 1.0 + b + k * (-x * x).exp();
    let (mut lo, mut hi) = (-1.0, erf(cot));
    let total = cdf(hi, cot);
    let mut b = 0.5 * (lo + hi);
    for _ in 0..100 {
        let x = erf_inv(b);
        let value = cdf(b, x) / total - u;
        if value.abs() < 1e-12 {
            break;
        }
        if value > 0.0 {
            hi = b
        } else {
            lo = b
        }
        // dC/db = 1 - x tan(theta) (> 0 below cot).
        let next = b - value * total / (1.0 - x * tan);
        b = if next > lo && next < hi { next } else { 0.5 * (lo + hi) };
        if hi - lo < 1e-15 {
            break;
        }
    }
    erf_inv(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::frame::spherical;

    fn models() -> Vec<Microfacet> {
        let mut v = Vec::new();
        for d in [Distribution::Beckmann, Distribution::Ggx] {
            for (ax, ay) in [(0.1, 0.1), (0.5, 0.5), (0.05, 0.3), (1.0, 0.6)] {
                v.push(Microfacet::new(d, ax, ay).unwrap());
            }
        }
        v
    }

    /// Midpoint rule over (cos theta, phi) of `f(m)`.
    fn hemisphere_integral(f: impl Fn(Vec3) -> f64) -> f64 {
        let (nc, np) = (2000, 200);
        let mut sum = 0.0;
        for a in 0..nc {
            // Cells dense near the horizon would not matter; near the pole
            // the narrow lobes need the fine cos steps.
            let c = (a as f64 + 0.5) / nc as f64;
            for b in 0..np {
                sum += f(spherical(c, 2.0 * PI * (b as f64 + 0.5) / np as f64));
            }
        }
        sum * 2.0 * PI / (nc * np) as f64
    }

    #[test]
    fn projected_area_is_one_and_visible_normals_integrate_to_one() {
        for m in models() {
            let area = hemisphere_integral(|h| m.d(h) * h.z);
            assert!((area - 1.0).abs() < 2e-3, "{m:?}: {area}");
            for cos in [0.9, 0.4] {
                let wo = spherical(cos, 0.3);
                let visible = hemisphere_integral(|h| m.pdf_visible(wo, h));
                // Smith's G1 is exactly the normaliser of D_wo.
                assert!((visible - 1.0).abs() < 3e-3, "{m:?} cos {cos}: {visible}");
            }
        }
    }

    #[test]
    fn sampled_normals_have_the_visible_density() {
        // Mean of a test function under the sampler vs under pdf_visible.
        for m in models() {
            let wo = spherical(0.35, 1.1);
            let n = 200;
            let (mut mean_x, mut mean_z) = (0.0, 0.0);
            for a in 0..n {
                for b in 0..n {
                    let h = m.sample_visible(wo, [(a as f64 + 0.5) / n as f64, (b as f64 + 0.5) / n as f64]);
                    assert!(h.z > 0.0 && (h.length() - 1.0).abs() < 1e-9);
                    mean_x += h.x;
                    mean_z += h.z;
                }
            }
            let (mean_x, mean_z) = (mean_x / (n * n) as f64, mean_z / (n * n) as f64);
            let ex = hemisphere_integral(|h| h.x * m.pdf_visible(wo, h));
            let ez = hemisphere_integral(|h| h.z * m.pdf_visible(wo, h));
            assert!(
                (mean_x - ex).abs() < 3e-3 && (mean_z - ez).abs() < 3e-3,
                "{m:?}: {mean_x} {ex} {mean_z} {ez}"
            );
        }
    }

    #[test]
    fn roughness_out_of_range_is_refused() {
        assert!(Microfacet::new(Distribution::Ggx, 0.0, 0.1).is_err());
        assert!(Microfacet::new(Distribution::Beckmann, 0.1, f64::NAN).is_err());
        assert_eq!(Distribution::from_name("ggx"), Some(Distribution::Ggx));
    }
}
