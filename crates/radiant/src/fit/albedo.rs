//! Energy conservation of a model: the directional albedo
//! `rho(theta_i) = int f(w_i, w_o) cos(theta_o) dw_o <= 1`, and the
//! tabulated reflectance hemisphere (`f` over outgoing directions per
//! incidence angle and band) that the non-Lambertian radiosity passes
//! interpolate (Shao's reflectance hemispheres, seed S4).
//!
//! The albedo is integrated by a deterministic three-map rule, independent
//! of the models' samplers: a third of the points from the cosine map (for
//! diffuse parts), a third uniform in `(cos theta_o, phi_o)` (bounded
//! weights for lobes that grow like `1 / cos theta_o` at the horizon, as
//! Sandford-Robertson's does), a third from half vectors of a
//! Trowbridge-Reitz distribution of the model's lobe width reflected about
//! `w_i` (for the lobe), each on a regular `n x n` grid of the unit square,
//! every point weighted by `f cos / ((p_1 + p_2 + p_3) / 3)` (the balance
//! heuristic of Veach & Guibas 1995 over the three maps, an unbiased
//! estimate, here grid-sampled). The error comes from the horizon's cut
//! through the grids, O(1/n).

use crate::geom::Vec3;
use crate::material::{Material, Rgb, cosine_hemisphere, spherical};
use std::f64::consts::{FRAC_1_PI, PI};

/// The width of the model's glossy lobe, for the lobe map.
fn lobe_width(material: &Material) -> f64 {
    match material {
        Material::Ward(w) => (w.alpha().0 * w.alpha().1).sqrt(),
        Material::SandfordRobertson(m) => m.e(),
        _ => 0.3,
    }
}

/// Trowbridge-Reitz density of half vectors times `cos alpha`.
fn lobe_density(width: f64, cos_alpha: f64) -> f64 {
    let (a2, c2) = (width * width, cos_alpha * cos_alpha);
    let d = a2 * c2 + 1.0 - c2;
    a2 * FRAC_1_PI / (d * d) * cos_alpha
}

/// Directional albedo for light from polar angle `acos(cos_i)`, from three
/// `n x n` grids.
pub fn directional_albedo(material: &Material, cos_i: f64, n: usize) -> Rgb {
    let wi = spherical(cos_i, 0.0);
    let width = lobe_width(material);
    let density = |w: Vec3| {
        let h = (wi + w).normalize();
        let lobe = lobe_density(width, h.z.max(0.0)) / (4.0 * wi.dot(h).abs());
        (w.z.max(0.0) * FRAC_1_PI + 0.5 * FRAC_1_PI + lobe) / 3.0
    };
    let mut sum = Rgb::BLACK;
    for j in 0..n {
        for k in 0..n {
            let u = [(j as f64 + 0.5) / n as f64, (k as f64 + 0.5) / n as f64];
            let tan = width * (u[0] / (1.0 - u[0])).sqrt();
            let phi = 2.0 * PI * u[1];
            let h = Vec3::new(tan * phi.cos(), tan * phi.sin(), 1.0).normalize();
            for w in [cosine_hemisphere(u), spherical(u[0], 2.0 * PI * u[1]), 2.0 * wi.dot(h) * h - wi] {
                if w.z > 0.0 {
                    sum += material.eval(w, wi) * (w.z / density(w));
                }
            }
        }
    }
    sum / (3 * n * n) as f64
}

/// The largest directional albedo over incidence angles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyCheck {
    /// Largest albedo over the bands and angles checked.
    pub max_albedo: f64,
    /// The incidence angle (radians) where it occurs.
    pub at_theta_i: f64,
}

/// Incidence angles checked (degrees), dense towards grazing where the
/// lobes are cut by the horizon.
pub const CHECK_ANGLES_DEG: [f64; 12] =
    [0.0, 20.0, 40.0, 55.0, 65.0, 72.0, 78.0, 82.0, 85.0, 87.0, 88.5, 89.5];

/// The albedo at each of [`CHECK_ANGLES_DEG`] on `n x n` grids.
pub fn energy_check(material: &Material, n: usize) -> EnergyCheck {
    let mut best = EnergyCheck { max_albedo: f64::NEG_INFINITY, at_theta_i: 0.0 };
    for deg in CHECK_ANGLES_DEG {
        let theta = deg.to_radians();
        let a = directional_albedo(material, theta.cos(), n).max_component();
        if a > best.max_albedo {
            best = EnergyCheck { max_albedo: a, at_theta_i: theta };
        }
    }
    best
}

/// One row of a reflectance hemisphere table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HemisphereEntry {
    /// Degrees; `phi_o` relative to the incidence azimuth (180: the
    /// specular side).
    pub theta_i_deg: f64,
    pub theta_o_deg: f64,
    pub phi_o_deg: f64,
    /// BRDF (1/sr).
    pub brdf: Rgb,
}

/// The BRDF on a grid: incidence `0, step, ...` below 90 degrees, outgoing
/// cells of `step` degrees by their centres (polar `step/2, 3 step/2, ...`,
/// azimuth `0, step, ...`), plus each incidence angle's albedo.
pub fn reflectance_hemisphere(material: &Material, step_deg: f64) -> (Vec<HemisphereEntry>, Vec<(f64, Rgb)>) {
    let step = step_deg.clamp(0.5, 30.0);
    let count = |range: f64| (range / step).floor() as usize;
    let mut entries = Vec::new();
    let mut albedo = Vec::new();
    for i in 0..count(90.0 - 1e-9) + 1 {
        let theta_i = i as f64 * step;
        if theta_i >= 90.0 {
            break;
        }
        let wi = spherical(theta_i.to_radians().cos(), 0.0);
        for o in 0..count(90.0) {
            let theta_o = (o as f64 + 0.5) * step;
            for p in 0..count(360.0) {
                let phi_o = p as f64 * step;
                let wo = spherical(theta_o.to_radians().cos(), phi_o.to_radians());
                entries.push(HemisphereEntry {
                    theta_i_deg: theta_i,
                    theta_o_deg: theta_o,
                    phi_o_deg: phi_o,
                    brdf: material.eval(wo, wi),
                });
            }
        }
        albedo.push((theta_i, directional_albedo(material, theta_i.to_radians().cos(), 256)));
    }
    (entries, albedo)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{SandfordRobertson, Ward, WardNormalisation};

    #[test]
    fn albedo_of_closed_forms() {
        let lambert = Material::lambertian(Rgb::splat(0.7)).unwrap();
        let a = directional_albedo(&lambert, 0.3, 128).r;
        assert!((a - 0.7).abs() < 5e-4, "{a}");
        let sr = SandfordRobertson::new(Rgb::new(0.3, 0.2, 0.1), Rgb::new(0.1, 0.2, 0.3), 0.9, 0.15).unwrap();
        for cos_i in [1.0, 0.6, 0.2, 0.05] {
            // Converges as O(1/n): 1.4e-4 at n = 128 for this lobe.
            let a = directional_albedo(&Material::SandfordRobertson(sr), cos_i, 128);
            let want = Rgb::WHITE - sr.emissivity(cos_i);
            assert!((a - want).map(f64::abs).max_component() < 5e-4, "cos {cos_i}: {a:?} vs {want:?}");
        }
    }

    #[test]
    fn ward_1992_loses_energy_at_oblique_incidence() {
        // Through the half vector (dw_o = 4 (w_i.h) dw_h), Ward's published
        // lobe integrates to about rho_s cos(theta_i) for narrow lobes; the
        // bounded form keeps about rho_s. Neither exceeds 1.
        let w = Ward::new(Rgb::BLACK, Rgb::WHITE, 0.05, 0.05).unwrap();
        let published = Material::Ward(w.with_normalisation(WardNormalisation::Ward1992));
        let cos60 = 60f64.to_radians().cos();
        assert!((directional_albedo(&published, cos60, 96).r - cos60).abs() < 0.03);
        assert!(directional_albedo(&Material::Ward(w), cos60, 96).r > 0.95);
        for alpha in [0.05, 0.3, 1.0] {
            let w = Ward::new(Rgb::BLACK, Rgb::WHITE, alpha, alpha).unwrap();
            for m in [Material::Ward(w), Material::Ward(w.with_normalisation(WardNormalisation::Ward1992))] {
                let check = energy_check(&m, 64);
                assert!(check.max_albedo <= 1.0 + 2e-3, "alpha {alpha}: {check:?}");
            }
        }
    }
}
