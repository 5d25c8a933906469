//! Plastic: a diffuse substrate under a dielectric coating, smooth or
//! rough (Mitsuba 3's `plastic` and `roughplastic`; the substrate's
//! internal scattering after Weidlich & Wilkie 2007, "Arbitrarily layered
//! micro-facet surfaces", and Kelemen & Szirmay-Kalos 2001).
//!
//! `f = f_coat + rho' / (eta^2 pi) T_i T_o`, `rho' = rho / (1 - F_int)`
//! (or `rho / (1 - rho F_int)`, `nonlinear`, for the colour shift of
//! repeated internal bounces): light enters through the coating with
//! transmittance `T_i`, is reflected diffusely, and leaves with `T_o`; the
//! fraction `F_int` of what the substrate sends up is reflected back down
//! by the coating's inside and tries again. `1 / eta^2` is the change of
//! radiance across the interface.
//! - smooth: the coating is a mirror of Fresnel reflectance `F(cos)`
//!   (a delta lobe), `T = 1 - F(cos)`, and `F_int` is the hemispherical
//!   average of the inside's Fresnel reflectance;
//! - rough: the coating is [`super::RoughDielectric`]'s reflection lobe,
//!   `T(cos)` is one minus that lobe's albedo (tabulated at construction
//!   over `cos`, 64 entries, linear interpolation), and `F_int` the
//!   hemispherical average of the inside's lobe albedo.
//!
//! Sampling picks the coat with probability proportional to
//! `(1 - T_o) s / (s + d)`, `s`, `d` the mean specular and diffuse
//! reflectances (Mitsuba's specular sampling weight).

use super::dielectric::fresnel_dielectric;
use super::frame::{cosine_hemisphere, reflect_z};
use super::fresnel::diffuse_fresnel_reflectance;
use super::microfacet::Microfacet;
use super::{BsdfSample, MaterialError, Rgb};
use crate::geom::Vec3;
use std::f64::consts::FRAC_1_PI;
use std::sync::Arc;

/// Entries of the tabulated coating transmittance over `cos` in [0, 1].
const TABLE: usize = 64;

/// A coated diffuse surface.
#[derive(Clone, Debug, PartialEq)]
pub struct Plastic {
    diffuse: Rgb,
    specular: Rgb,
    ior: f64,
    nonlinear: bool,
    /// None: a smooth coating.
    roughness: Option<Microfacet>,
    coat: Arc<Coating>,
}

/// What the coating lets through, precomputed.
#[derive(Clone, Debug, PartialEq)]
struct Coating {
    /// Transmittance `T(cos)` of the outside at `cos = k / (TABLE - 1)`.
    transmittance: [f64; TABLE],
    /// `F_int`: hemispherical average of the inside's reflectance.
    internal: f64,
}

impl Plastic {
    /// Checks `diffuse`, `specular` in [0, 1] and `ior > 0`.
    pub fn new(
        diffuse: Rgb,
        specular: Rgb,
        ior: f64,
        nonlinear: bool,
        roughness: Option<Microfacet>,
    ) -> Result<Plastic, MaterialError> {
        super::check_reflectances(diffuse, Rgb::BLACK)?;
        super::check_reflectances(specular, Rgb::BLACK)?;
        if !(ior > 0.0 && ior.is_finite()) {
            return Err(MaterialError::Parameter(format!("index of refraction must be > 0, got {ior}")));
        }
        let coat = Arc::new(Coating::new(ior, roughness));
        Ok(Plastic { diffuse, specular, ior, nonlinear, roughness, coat })
    }

    pub fn diffuse(&self) -> Rgb {
        self.diffuse
    }

    pub fn specular(&self) -> Rgb {
        self.specular
    }

    pub fn ior(&self) -> f64 {
        self.ior
    }

    pub fn nonlinear(&self) -> bool {
        self.nonlinear
    }

    pub fn roughness(&self) -> Option<Microfacet> {
        self.roughness
    }

    /// The same plastic with another diffuse reflectance (a texture's
    /// value; clamped to [0, 1]).
    pub fn with_diffuse(&self, diffuse: Rgb) -> Plastic {
        Plastic { diffuse: diffuse.map(|c| c.clamp(0.0, 1.0)), ..self.clone() }
    }

    /// The coating's transmittance at `cos`.
    fn transmittance(&self, cos: f64) -> f64 {
        match self.roughness {
            None => 1.0 - fresnel_dielectric(cos, self.ior),
            Some(_) => self.coat.lookup(cos),
        }
    }

    /// `rho'`: the substrate with its internal bounces.
    fn substrate(&self) -> Rgb {
        let f = self.coat.internal;
        if self.nonlinear { self.diffuse.map(|d| d / (1.0 - d * f)) } else { self.diffuse / (1.0 - f) }
    }

    /// Probability of sampling the coat from `wo`.
    fn coat_probability(&self, cos_o: f64) -> f64 {
        let (s, d) = (self.specular.average(), self.diffuse.average());
        if s + d == 0.0 {
            return 0.0;
        }
        let w = s / (s + d);
        let t = self.transmittance(cos_o);
        let (coat, substrate) = ((1.0 - t) * w, t * (1.0 - w));
        if coat + substrate > 0.0 { coat / (coat + substrate) } else { 0.0 }
    }

    /// The rough coat's lobe (zero for the smooth, delta, coat).
    fn coat_eval(&self, wo: Vec3, wi: Vec3) -> (Rgb, f64) {
        let Some(m) = self.roughness else { return (Rgb::BLACK, 0.0) };
        let h = (wo + wi).normalize();
        let f = fresnel_dielectric(wo.dot(h), self.ior) * m.d(h) * m.g(wo, wi, h) / (4.0 * wo.z * wi.z);
        (self.specular * f, m.pdf_visible(wo, h) / (4.0 * wo.dot(h)))
    }

    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Rgb::BLACK;
        }
        let inside = self.transmittance(wo.z) * self.transmittance(wi.z) / (self.ior * self.ior);
        self.coat_eval(wo, wi).0 + self.substrate() * (inside * FRAC_1_PI)
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let p = self.coat_probability(wo.z);
        p * self.coat_eval(wo, wi).1 + (1.0 - p) * wi.z * FRAC_1_PI
    }

    /// `u[0]` picks coat or substrate, `u[1..]` the direction.
    pub fn sample(&self, wo: Vec3, u: [f64; 3]) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let p = self.coat_probability(wo.z);
        if u[0] < p && self.roughness.is_none() {
            let weight = self.specular * (fresnel_dielectric(wo.z, self.ior) / p);
            return Some(BsdfSample { wi: reflect_z(wo), weight, pdf: p, delta: true });
        }
        let wi = match self.roughness {
            Some(m) if u[0] < p => {
                let h = m.sample_visible(wo, [u[1], u[2]]);
                2.0 * wo.dot(h) * h - wo
            }
            _ => cosine_hemisphere([u[1], u[2]]),
        };
        let pdf = self.pdf(wo, wi);
        if wi.z <= 0.0 || pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample { wi, weight: self.eval(wo, wi) * (wi.z / pdf), pdf, delta: false })
    }

    /// `(rho_l, rho_h)` at normal incidence: the substrate's albedo
    /// `rho' T(1) 2 integral T(c) c dc / eta^2` and the coat's `(1 - T(1)) s`.
    pub fn split(&self) -> (Rgb, Rgb) {
        let n = 200;
        let out: f64 =
            (0..n).map(|k| (k as f64 + 0.5) / n as f64).map(|c| self.transmittance(c) * c).sum::<f64>() * 2.0
                / n as f64;
        let t1 = self.transmittance(1.0);
        let weak = (self.substrate() * (t1 * out / (self.ior * self.ior))).map(|x| x.min(1.0));
        (weak, self.specular * (1.0 - t1))
    }
}

impl Coating {
    fn new(ior: f64, roughness: Option<Microfacet>) -> Coating {
        let Some(m) = roughness else {
            return Coating { transmittance: [0.0; TABLE], internal: diffuse_fresnel_reflectance(1.0 / ior) };
        };
        let cos = |k: usize| (k as f64 / (TABLE - 1) as f64).max(1e-4);
        let transmittance = std::array::from_fn(|k| 1.0 - lobe_albedo(m, ior, cos(k)));
        // Hemispherical average 2 integral R_int(c) c dc, midpoint rule.
        let n = 32;
        let internal = (0..n)
            .map(|k| (k as f64 + 0.5) / n as f64)
            .map(|c| lobe_albedo(m, 1.0 / ior, c) * c)
            .sum::<f64>()
            * 2.0
            / n as f64;
        Coating { transmittance, internal }
    }

    fn lookup(&self, cos: f64) -> f64 {
        let x = cos.clamp(0.0, 1.0) * (TABLE - 1) as f64;
        let k = (x as usize).min(TABLE - 2);
        let t = x - k as f64;
        self.transmittance[k] * (1.0 - t) + self.transmittance[k + 1] * t
    }
}

/// Albedo of a rough dielectric interface's reflection lobe at `cos`:
/// `E[F(wo.m) G1(wi, m)]` over visible normals, on a 32 x 32 grid of
/// stratum midpoints (the same numbers every time).
fn lobe_albedo(m: Microfacet, eta: f64, cos: f64) -> f64 {
    let wo = Vec3::new((1.0 - cos * cos).max(0.0).sqrt(), 0.0, cos);
    let n = 32;
    let mut sum = 0.0;
    for a in 0..n {
        for b in 0..n {
            let h = m.sample_visible(wo, [(a as f64 + 0.5) / n as f64, (b as f64 + 0.5) / n as f64]);
            let wi = 2.0 * wo.dot(h) * h - wo;
            if wi.z > 0.0 {
                sum += fresnel_dielectric(wo.dot(h), eta) * m.g1(wi, h);
            }
        }
    }
    sum / (n * n) as f64
}
