//! Synthetic measurements: a BRDF sampled like a gonioreflectometer would
//! (in-plane scans plus a coarse hemisphere per incidence direction), with
//! optional multiplicative Gaussian noise; and a reference microfacet BRDF
//! that none of the fitted models represents exactly.

use super::data::{BrdfSample, Measurements};
use super::lobe::in_plane_directions;
use crate::geom::Vec3;
use crate::material::{Rgb, spherical};
use rand::RngExt;
use rand_pcg::Pcg64Mcg;
use std::f64::consts::PI;

/// Where a synthetic measurement samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// Incidence directions `(theta_i, phi_i)` in degrees.
    pub incidence_deg: Vec<(f64, f64)>,
    /// Step of the in-plane scans (degrees, from -85 to 85).
    pub scan_step_deg: f64,
    /// Cell size of the hemisphere grid (degrees); 0 for scans only.
    pub hemisphere_step_deg: f64,
}

impl Default for Layout {
    /// Six incidence angles in the `phi = 0` plane and two in the `phi =
    /// 90` plane (for anisotropy), 1-degree scans, a 10-degree hemisphere.
    fn default() -> Layout {
        let mut incidence_deg: Vec<(f64, f64)> =
            [0.0, 15.0, 30.0, 45.0, 60.0, 75.0].map(|t| (t, 0.0)).to_vec();
        incidence_deg.extend([(30.0, 90.0), (60.0, 90.0)]);
        Layout { incidence_deg, scan_step_deg: 1.0, hemisphere_step_deg: 10.0 }
    }
}

/// The direction pairs of a layout.
pub fn directions(layout: &Layout) -> Vec<(Vec3, Vec3)> {
    let mut out = Vec::new();
    for &(ti, pi) in &layout.incidence_deg {
        let (ti, pi) = (ti.to_radians(), pi.to_radians());
        let steps = (85.0 / layout.scan_step_deg).floor() as i64;
        for k in -steps..=steps {
            out.push(in_plane_directions(ti, pi, (k as f64 * layout.scan_step_deg).to_radians()));
        }
        if layout.hemisphere_step_deg > 0.0 {
            let h = layout.hemisphere_step_deg;
            let wi = spherical(ti.cos(), pi);
            for a in 0..(90.0 / h).floor() as usize {
                let theta_o = ((a as f64 + 0.5) * h).to_radians();
                for p in 0..(360.0 / h).floor() as usize {
                    out.push((wi, spherical(theta_o.cos(), pi + (p as f64 * h + 0.5 * h).to_radians())));
                }
            }
        }
    }
    out
}

/// Samples `brdf` (1/sr per band) on `layout`, each value times `1 +
/// noise N(0, 1)` (clamped at 0) from the seeded generator.
pub fn synthesize(
    brdf: impl Fn(Vec3, Vec3) -> [f64; 3],
    bands: usize,
    layout: &Layout,
    noise: f64,
    seed: u64,
) -> Measurements {
    let mut rng = Pcg64Mcg::new(u128::from(seed) | 1);
    let mut gaussian = move || {
        // Box-Muller.
        let (u1, u2): (f64, f64) = (rng.random(), rng.random());
        (-2.0 * (1.0 - u1).ln()).sqrt() * (2.0 * PI * u2).cos()
    };
    let samples = directions(layout)
        .into_iter()
        .map(|(wi, wo)| {
            let clean = brdf(wi, wo);
            let mut value = [0.0; 3];
            for b in 0..bands {
                value[b] = (clean[b] * (1.0 + noise * gaussian())).max(0.0);
            }
            if bands == 1 {
                value = [value[0]; 3];
            }
            BrdfSample { wi, wo, value, weight: 1.0 }
        })
        .collect();
    Measurements { bands, samples, scans: None }
}

/// A rough dielectric coat over a diffuse base: `k_d / pi + F D G_2 / (4
/// cos_i cos_o)`, with the Trowbridge-Reitz (GGX) distribution (Walter et
/// al. 2007, "Microfacet models for refraction through rough surfaces",
/// eq. 33), the height-correlated Smith masking-shadowing (Heitz 2014,
/// "Understanding the masking-shadowing function in microfacet-based
/// BRDFs", eq. 99) and Schlick's Fresnel approximation (Schlick 1994).
/// Its off-specular peaks, Fresnel rise and shadowed grazing lobe are what
/// neither Ward nor Sandford-Robertson reproduces exactly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceMicrofacet {
    pub kd: Rgb,
    /// Fresnel reflectance at normal incidence.
    pub f0: f64,
    /// GGX roughness.
    pub alpha: f64,
}

impl ReferenceMicrofacet {
    fn lambda(&self, cos: f64) -> f64 {
        let tan2 = (1.0 - cos * cos) / (cos * cos);
        0.5 * ((1.0 + self.alpha * self.alpha * tan2).sqrt() - 1.0)
    }

    /// `f(w_i, w_o)` (1/sr).
    pub fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Rgb::BLACK;
        }
        let h = (wi + wo).normalize();
        let a2 = self.alpha * self.alpha;
        let d = a2 / (PI * (h.z * h.z * (a2 - 1.0) + 1.0).powi(2));
        let g2 = 1.0 / (1.0 + self.lambda(wi.z) + self.lambda(wo.z));
        let fresnel = self.f0 + (1.0 - self.f0) * (1.0 - wi.dot(h)).powi(5);
        self.kd * std::f64::consts::FRAC_1_PI + Rgb::splat(fresnel * d * g2 / (4.0 * wi.z * wo.z))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_and_noise() {
        let layout = Layout::default();
        let clean = synthesize(|_, _| [0.2, 0.3, 0.4], 3, &layout, 0.0, 1);
        assert_eq!(clean.samples.len(), directions(&layout).len());
        assert!(clean.samples.iter().all(|s| s.value == [0.2, 0.3, 0.4] && s.wi.z > 0.0 && s.wo.z > 0.0));
        let noisy = synthesize(|_, _| [1.0; 3], 1, &layout, 0.05, 1);
        let n = noisy.samples.len() as f64;
        let mean = noisy.samples.iter().map(|s| s.value[0]).sum::<f64>() / n;
        let sd = (noisy.samples.iter().map(|s| (s.value[0] - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        assert!((mean - 1.0).abs() < 4.0 * 0.05 / n.sqrt(), "mean {mean}");
        assert!((sd - 0.05).abs() < 0.05 * 4.0 / (2.0 * n).sqrt(), "sd {sd}");
        assert_eq!(noisy, synthesize(|_, _| [1.0; 3], 1, &layout, 0.05, 1), "seeded");
    }

    #[test]
    fn the_reference_microfacet_lobe_is_reciprocal_and_bounded() {
        let m = ReferenceMicrofacet { kd: Rgb::splat(0.3), f0: 0.04, alpha: 0.2 };
        let (a, b) = (spherical(0.7, 0.2), spherical(0.3, 2.5));
        assert!((m.eval(a, b) - m.eval(b, a)).max_component().abs() < 1e-12);
        // Albedo of the coat at normal incidence below f0-ish plus base.
        let n = 400;
        let mut albedo = 0.0;
        for i in 0..n {
            for j in 0..2 * n {
                let wo = spherical((i as f64 + 0.5) / n as f64, PI * (j as f64 + 0.5) / n as f64);
                albedo += (m.eval(Vec3::Z, wo).r - 0.3 / PI) * wo.z * (PI / n as f64) / n as f64;
            }
        }
        assert!(albedo > 0.03 && albedo < 0.05, "coat albedo {albedo}");
    }
}
