//! The Sandford-Robertson reflectance model for infrared signatures
//! (Sandford & Robertson 1985, "Infrared reflectance properties of aircraft
//! paints", Proc. IRIS Targets, Backgrounds and Discrimination), in the form
//! in which signature codes restate it (e.g. Jafolla & Reynolds 2004,
//! "Bidirectional reflectance measurements for high resolution signature
//! modeling", Proc. SPIE 5431):
//!
//! `f_r = rho_D g(theta_i) g(theta_r) / (pi G(b)^2)
//!      + rho_S(theta_i) h(alpha) / (cos(theta_r) I(theta_i))`
//!
//! - grazing factor `g(theta) = 1 / (1 + b^2 tan^2 theta)`: diffuse
//!   reflection and emission fall off towards grazing angles, faster for a
//!   larger grazing-angle parameter `b`;
//! - its cosine-weighted mean `G(b) = (1/pi) int g cos dw
//!   = (1 - b^2 + b^2 ln b^2) / (1 - b^2)^2` (1 at `b = 0`, 1/2 at `b = 1`),
//!   so `rho_D` is the hemispherical diffuse reflectance and the directional
//!   one is `rho_D g(theta_i) / G(b)`;
//! - directional emissivity `eps(theta) = epsilon g(theta) / G(b)` with
//!   `epsilon` the hemispherical emissivity;
//! - the specular share is what is neither emitted nor diffusely
//!   reflected (Kirchhoff), `rho_S(theta_i) = 1 - (rho_D + epsilon)
//!   g(theta_i) / G(b)`; it grows to 1 at grazing incidence, as Fresnel
//!   reflection does. `rho_D + epsilon <= G(b)` keeps it non-negative;
//! - lobe `h(alpha) = 1 / (e^2 cos^2 alpha + sin^2 alpha)^2` of the angle
//!   `alpha` between the normal and the half vector, width `e`; `e^2 h /
//!   pi` is the Trowbridge-Reitz (GGX) distribution of roughness `e`;
//! - `I(theta_i) = int h(alpha) dw_r` over the reflected hemisphere, so the
//!   lobe reflects exactly `rho_S(theta_i)`. Written as
//!   `J = e^2 I / (4 pi)`, the lobe is `rho_S D(alpha) / (4 cos_r J)`, a
//!   microfacet lobe without shadowing; `J -> cos_i` away from grazing.
//!
//! The directional albedo is therefore exactly `1 - eps(theta_i) <= 1`: the
//! model conserves energy by construction. It is not reciprocal
//! (`rho_S(theta_i) / I(theta_i)` is not symmetric in the two angles), as
//! Sandford and Robertson's emissivity-driven normalisation implies; `wi`
//! is the direction light comes from.
//!
//! `I` has no closed form. Substituting the half vector (`dw_r = 4 (w_i.h)
//! dw_h`) and integrating its azimuth in closed form leaves one integral
//! over the lobe's cumulative variable `u = tan^2 alpha / (e^2 + tan^2
//! alpha)`, done by Gauss-Legendre at construction on a table in
//! `sqrt(cos theta_i)` (see [`lobe_normalisation`], checked against a
//! brute-force quadrature in the tests).
//!
//! Sampling: the diffuse part by the cosine, the lobe by the half vector
//! from the Trowbridge-Reitz distribution (`tan^2 alpha = e^2 u / (1 - u)`)
//! reflected about `w_o`.

use super::{BsdfSample, MaterialError, Rgb};
use crate::formfactor::rules::GaussRule;
use crate::geom::Vec3;
use std::f64::consts::{FRAC_1_PI, PI};

/// Nodes of the lobe normalisation table, uniform in `sqrt(cos theta_i)`.
const TABLE_NODES: usize = 64;
/// Gauss-Legendre points of the normalisation integral.
const RULE_POINTS: usize = 64;

/// Sandford-Robertson BRDF: hemispherical diffuse reflectance `rho_d`,
/// hemispherical emissivity `epsilon` (per band), grazing-angle parameter
/// `b >= 0` and lobe width `e` in (0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SandfordRobertson {
    rho_d: Rgb,
    epsilon: Rgb,
    b: f64,
    e: f64,
    /// `G(b)`.
    grazing_mean: f64,
    /// `J(mu) = e^2 I / (4 pi)` at `mu = (k / (TABLE_NODES - 1))^2`.
    lobe_table: [f64; TABLE_NODES],
}

impl SandfordRobertson {
    /// Narrowest lobe accepted (an almost mirror-like lobe is better a
    /// mirror).
    pub const MIN_LOBE_WIDTH: f64 = 0.01;
    /// Largest grazing-angle parameter accepted (`G(20) = 0.014`).
    pub const MAX_GRAZING: f64 = 20.0;

    /// Checks `rho_d, epsilon` in [0, 1], `0 <= b <= 20`, `0.01 <= e <= 1`
    /// and `rho_d + epsilon <= G(b)` in every band (no negative specular
    /// reflectance at normal incidence).
    pub fn new(rho_d: Rgb, epsilon: Rgb, b: f64, e: f64) -> Result<SandfordRobertson, MaterialError> {
        for c in [rho_d, epsilon] {
            if !c.is_finite() || c.min_component() < 0.0 || c.max_component() > 1.0 {
                return Err(MaterialError::Reflectance(c.to_array()));
            }
        }
        if !(0.0..=Self::MAX_GRAZING).contains(&b) {
            return Err(MaterialError::Parameter(format!(
                "Sandford-Robertson grazing parameter b must be in [0, {}], got {b}",
                Self::MAX_GRAZING
            )));
        }
        if !(Self::MIN_LOBE_WIDTH..=1.0).contains(&e) {
            return Err(MaterialError::Parameter(format!(
                "Sandford-Robertson lobe width e must be in [{}, 1], got {e}",
                Self::MIN_LOBE_WIDTH
            )));
        }
        let grazing_mean = grazing_mean(b);
        let absorbed_or_diffuse = (rho_d + epsilon).max_component();
        if absorbed_or_diffuse > grazing_mean * (1.0 + 1e-12) {
            return Err(MaterialError::Parameter(format!(
                "Sandford-Robertson rho_d + epsilon = {absorbed_or_diffuse} exceeds G(b) = {grazing_mean}: \
                 the specular reflectance at normal incidence would be negative"
            )));
        }
        let rule = GaussRule::new(RULE_POINTS);
        let lobe_table = std::array::from_fn(|k| {
            let v = k as f64 / (TABLE_NODES - 1) as f64;
            lobe_normalisation(e, v * v, &rule)
        });
        Ok(SandfordRobertson { rho_d, epsilon, b, e, grazing_mean, lobe_table })
    }

    /// Hemispherical diffuse reflectance `rho_D`.
    pub fn rho_d(&self) -> Rgb {
        self.rho_d
    }

    /// Hemispherical emissivity `epsilon`.
    pub fn epsilon(&self) -> Rgb {
        self.epsilon
    }

    /// Hemispherical specular reflectance `1 - rho_D - epsilon`.
    pub fn rho_s(&self) -> Rgb {
        Rgb::WHITE - self.rho_d - self.epsilon
    }

    /// Grazing-angle parameter `b`.
    pub fn b(&self) -> f64 {
        self.b
    }

    /// Lobe width `e`.
    pub fn e(&self) -> f64 {
        self.e
    }

    /// Directional diffuse reflectance `rho_D g(theta) / G(b)` at `cos(theta)`.
    pub fn diffuse_reflectance(&self, cos_theta: f64) -> Rgb {
        self.rho_d * (grazing(self.b, cos_theta) / self.grazing_mean)
    }

    /// Directional specular reflectance `rho_S(theta)` at `cos(theta)`.
    pub fn specular_reflectance(&self, cos_theta: f64) -> Rgb {
        Rgb::WHITE - (self.rho_d + self.epsilon) * (grazing(self.b, cos_theta) / self.grazing_mean)
    }

    /// Directional emissivity `epsilon g(theta) / G(b)`; the directional
    /// albedo is one minus it.
    pub fn emissivity(&self, cos_theta: f64) -> Rgb {
        self.epsilon * (grazing(self.b, cos_theta) / self.grazing_mean)
    }

    /// `J(cos theta_i)` from the table (Catmull-Rom in `sqrt(cos theta_i)`).
    fn lobe_norm(&self, cos_i: f64) -> f64 {
        let x = cos_i.clamp(0.0, 1.0).sqrt() * (TABLE_NODES - 1) as f64;
        let k = (x.floor() as usize).min(TABLE_NODES - 2);
        let t = x - k as f64;
        let at = |j: isize| -> f64 {
            let last = TABLE_NODES as isize - 1;
            match j {
                j if j < 0 => 2.0 * self.lobe_table[0] - self.lobe_table[1],
                j if j > last => 2.0 * self.lobe_table[TABLE_NODES - 1] - self.lobe_table[TABLE_NODES - 2],
                j => self.lobe_table[j as usize],
            }
        };
        let k = k as isize;
        let (p0, p1, p2, p3) = (at(k - 1), at(k), at(k + 1), at(k + 2));
        let t2 = t * t;
        0.5 * (2.0 * p1
            + (p2 - p0) * t
            + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2
            + (3.0 * p1 - p0 - 3.0 * p2 + p3) * t2 * t)
    }

    /// Trowbridge-Reitz density of half vectors, `e^2 h(alpha) / pi` (per sr
    /// of `h`, normalised with `cos alpha`).
    fn distribution(&self, cos_alpha: f64) -> f64 {
        let c2 = cos_alpha * cos_alpha;
        let d = self.e * self.e * c2 + (1.0 - c2);
        self.e * self.e * FRAC_1_PI / (d * d)
    }

    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Rgb::BLACK;
        }
        let (gi, go) = (grazing(self.b, wi.z), grazing(self.b, wo.z));
        let diffuse = self.rho_d * (gi * go * FRAC_1_PI / (self.grazing_mean * self.grazing_mean));
        let h = (wo + wi).normalize();
        let lobe = self.distribution(h.z) / (4.0 * wo.z * self.lobe_norm(wi.z));
        diffuse + self.specular_reflectance(wi.z) * lobe
    }

    fn specular_probability(&self) -> f64 {
        let (d, s) = (self.rho_d.average(), self.rho_s().average());
        if d + s <= 0.0 { 0.0 } else { s / (d + s) }
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let h = (wo + wi).normalize();
        let p = self.specular_probability();
        (1.0 - p) * wi.z * FRAC_1_PI + p * self.distribution(h.z) * h.z / (4.0 * wo.dot(h))
    }

    /// `u[0]` picks the lobe, `u[1..]` the direction; reflected directions
    /// below the surface are returned as `None`.
    pub fn sample(&self, wo: Vec3, u: [f64; 3]) -> Option<BsdfSample> {
        if wo.z <= 0.0 || (self.rho_d.is_black() && self.rho_s().is_black()) {
            return None;
        }
        // Trowbridge-Reitz half vectors: tan^2 alpha = e^2 u / (1 - u).
        let half_vector = |v: [f64; 2]| {
            let tan = (self.e * self.e * v[0] / (1.0 - v[0])).sqrt();
            let phi = 2.0 * PI * v[1];
            Vec3::new(tan * phi.cos(), tan * phi.sin(), 1.0).normalize()
        };
        BsdfSample::glossy_mixture(
            wo,
            u,
            self.specular_probability(),
            half_vector,
            |wi| self.eval(wo, wi),
            |wi| self.pdf(wo, wi),
        )
    }
}

/// `g(theta) = 1 / (1 + b^2 tan^2 theta) = cos^2 / (cos^2 + b^2 sin^2)`.
pub fn grazing(b: f64, cos_theta: f64) -> f64 {
    let c2 = cos_theta * cos_theta;
    if c2 <= 0.0 { 0.0 } else { c2 / (c2 + b * b * (1.0 - c2)) }
}

/// `G(b) = 2 int_0^{pi/2} g cos sin dtheta = (1 - b^2 + b^2 ln b^2) / (1 - b^2)^2`;
/// near `b = 1` by its series in `c = 1 - b^2`, `sum c^k / ((k+1)(k+2))`.
pub fn grazing_mean(b: f64) -> f64 {
    let b2 = b * b;
    let c = 1.0 - b2;
    if c.abs() < 1e-3 {
        return 0.5 + c / 6.0 + c * c / 12.0 + c * c * c / 20.0;
    }
    let log_term = if b2 > 0.0 { b2 * b2.ln() } else { 0.0 };
    (c + log_term) / (c * c)
}

/// `J(mu) = e^2 I(theta_i) / (4 pi)` with `mu = cos theta_i` and `I = int
/// h(alpha) dw_r` over the reflected hemisphere.
///
/// With `w_i = (sin theta, 0, cos theta)` and the half vector at polar
/// angle `alpha`, azimuth `phi`: `dw_r = 4 (w_i.h) dw_h`, and the reflected
/// direction is above the surface where `cos phi > K = cos theta (tan^2
/// alpha - 1) / (2 sin theta tan alpha)`. The azimuth integral of `4 (w_i.h)`
/// over `|phi| < phi_m = acos K` is `8 (sin theta sin alpha sin phi_m + cos
/// theta cos alpha phi_m)`; in `u` (`h sin alpha d alpha = du / (2 e^2 cos
/// alpha)`), `J = cos theta u_1 + (1/pi) int_{u_1}^{u_2} (sin theta tan
/// alpha sin phi_m + cos theta phi_m) du`, where below `alpha_1 = pi/4 -
/// theta/2` every azimuth reflects upward and above `alpha_2 = pi/4 +
/// theta/2` none does. The remaining integral uses `u = u_1 + (u_2 - u_1)
/// (1 - cos pi t) / 2`, which smooths the square-root ends of `phi_m`.
pub fn lobe_normalisation(e: f64, mu: f64, rule: &GaussRule) -> f64 {
    let mu = mu.clamp(0.0, 1.0);
    let (sin_t, cos_t) = ((1.0 - mu * mu).sqrt(), mu);
    let theta = cos_t.acos();
    let u_of = |alpha: f64| {
        let (s, c) = alpha.sin_cos();
        s * s / (e * e * c * c + s * s)
    };
    let u1 = u_of((PI / 4.0 - theta / 2.0).max(0.0));
    let u2 = u_of(PI / 4.0 + theta / 2.0);
    let mut partial = 0.0;
    if sin_t > 0.0 && u2 > u1 {
        for (t, w) in rule.points() {
            let u = u1 + (u2 - u1) * 0.5 * (1.0 - (PI * t).cos());
            let du = (u2 - u1) * 0.5 * PI * (PI * t).sin();
            let tan_a = e * (u / (1.0 - u)).sqrt();
            let k = (cos_t * (tan_a * tan_a - 1.0) / (2.0 * sin_t * tan_a)).clamp(-1.0, 1.0);
            let phi_m = k.acos();
            let sin_phi_m = (1.0 - k * k).sqrt();
            partial += w * du * (sin_t * tan_a * sin_phi_m + cos_t * phi_m);
        }
    }
    cos_t * u1 + partial * FRAC_1_PI
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::frame::spherical;

    /// `J` by brute force: a midpoint rule over reflected directions
    /// (cos theta_r, phi_r) of `e^2 h(alpha) / (4 pi)`.
    fn lobe_normalisation_brute(e: f64, mu: f64, n: usize) -> f64 {
        let wi = spherical(mu, 0.0);
        let mut sum = 0.0;
        for i in 0..n {
            for j in 0..2 * n {
                let wr = spherical((i as f64 + 0.5) / n as f64, PI * (j as f64 + 0.5) / n as f64);
                let c = (wi + wr).normalize().z;
                let d = e * e * c * c + 1.0 - c * c;
                sum += e * e / (d * d);
            }
        }
        sum * (1.0 / n as f64) * (PI / n as f64) / (4.0 * PI)
    }

    #[test]
    fn grazing_mean_matches_its_integral() {
        for b in [0.0, 0.3, 0.99, 1.0, 1.0005, 2.0, 7.5] {
            let n = 20_000;
            let numeric: f64 = (0..n)
                .map(|k| {
                    let mu = (k as f64 + 0.5) / n as f64;
                    2.0 * grazing(b, mu) * mu / n as f64
                })
                .sum();
            assert!((grazing_mean(b) - numeric).abs() < 1e-7, "b {b}: {} vs {numeric}", grazing_mean(b));
        }
        assert_eq!(grazing_mean(0.0), 1.0);
        assert!((grazing_mean(1.0) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn lobe_normalisation_matches_brute_force() {
        let rule = GaussRule::new(RULE_POINTS);
        for e in [0.1, 0.3, 0.7, 1.0] {
            // At grazing incidence the brute force converges slowly (the
            // half vector is singular where w_r = -w_i lies on its edge).
            for mu in [1.0, 0.8, 0.5, 0.2, 0.05] {
                let fast = lobe_normalisation(e, mu, &rule);
                let slow = lobe_normalisation_brute(e, mu, 600);
                assert!((fast - slow).abs() < 2e-3 * slow.max(0.05), "e {e} mu {mu}: {fast} vs {slow}");
            }
        }
        // Closed forms: at normal incidence the lobe mass below alpha = 45
        // deg, 1 / (1 + e^2); at grazing incidence (1/pi) int_0^1 e
        // sqrt(u / (1 - u)) du = e / 2.
        let e: f64 = 0.4;
        assert!((lobe_normalisation(e, 1.0, &rule) - 1.0 / (1.0 + e * e)).abs() < 1e-14);
        assert!((lobe_normalisation(e, 0.0, &rule) - e / 2.0).abs() < 1e-6);
    }

    #[test]
    fn table_interpolation_matches_direct_integral() {
        let rule = GaussRule::new(RULE_POINTS);
        for e in [SandfordRobertson::MIN_LOBE_WIDTH, 0.03, 0.1, 0.5, 1.0] {
            let m = SandfordRobertson::new(Rgb::splat(0.2), Rgb::splat(0.3), 1.0, e).unwrap();
            let mut worst: f64 = 0.0;
            for k in 0..997 {
                let mu = (k as f64 + 0.31) / 997.0;
                let direct = lobe_normalisation(e, mu, &rule);
                worst = worst.max((m.lobe_norm(mu) - direct).abs() / direct);
            }
            assert!(worst < 1e-3, "e {e}: worst relative interpolation error {worst}");
        }
    }

    #[test]
    fn directional_albedo_is_one_minus_emissivity() {
        let m = SandfordRobertson::new(Rgb::new(0.3, 0.2, 0.1), Rgb::new(0.2, 0.1, 0.4), 0.8, 0.25).unwrap();
        let n = 400;
        for mu_i in [1.0, 0.7, 0.4, 0.15] {
            let wi = spherical(mu_i, 0.3);
            let mut albedo = Rgb::BLACK;
            for a in 0..n {
                for p in 0..2 * n {
                    let wo = spherical((a as f64 + 0.5) / n as f64, PI * (p as f64 + 0.5) / n as f64);
                    albedo += m.eval(wo, wi) * wo.z;
                }
            }
            albedo = albedo * ((1.0 / n as f64) * (PI / n as f64));
            let expected = Rgb::WHITE - m.emissivity(mu_i);
            let err = (albedo - expected).map(f64::abs).max_component();
            assert!(err < 3e-3, "cos {mu_i}: albedo {albedo:?} vs 1 - eps {expected:?}");
        }
    }

    #[test]
    fn rejects_negative_specular_and_bad_parameters() {
        // G(1) = 0.5: rho_d + epsilon = 0.6 leaves rho_S(0) < 0.
        assert!(SandfordRobertson::new(Rgb::splat(0.3), Rgb::splat(0.3), 1.0, 0.2).is_err());
        assert!(SandfordRobertson::new(Rgb::splat(0.2), Rgb::splat(0.3), 1.0, 0.2).is_ok());
        assert!(SandfordRobertson::new(Rgb::splat(0.2), Rgb::splat(0.1), -1.0, 0.2).is_err());
        assert!(SandfordRobertson::new(Rgb::splat(0.2), Rgb::splat(0.1), 1.0, 0.0).is_err());
        assert!(SandfordRobertson::new(Rgb::splat(f64::NAN), Rgb::splat(0.1), 1.0, 0.2).is_err());
    }
}
