//! Fresnel reflectance of conductors (complex index `eta + i k`) and the
//! hemispherical average of a dielectric's.
//!
//! Conductor, unpolarised, for a wave from a dielectric of index 1 at
//! incidence `cos_i` (Born & Wolf, Principles of Optics, section 14.2;
//! in the form of Siegel & Howell, Thermal Radiation Heat Transfer, eqs.
//! 3.56-3.57): with `a^2 + b^2 = sqrt((eta^2 - k^2 - sin^2)^2 + 4 eta^2 k^2)`
//! and `a^2 = (a^2 + b^2 + eta^2 - k^2 - sin^2) / 2`,
//! `R_s = (a^2 + b^2 - 2 a cos + cos^2) / (a^2 + b^2 + 2 a cos + cos^2)`,
//! `R_p = R_s (a^2 + b^2 - 2 a sin tan + sin^2 tan^2) / (a^2 + b^2 + 2 a sin tan + sin^2 tan^2)`,
//! `F = (R_s + R_p) / 2`.

use super::Rgb;
use super::dielectric::fresnel_dielectric;

/// Unpolarised Fresnel reflectance of one band of a conductor.
pub fn fresnel_conductor_band(cos_i: f64, eta: f64, k: f64) -> f64 {
    let c = cos_i.clamp(0.0, 1.0);
    let (c2, s2) = (c * c, (1.0 - c * c).max(0.0));
    let t = eta * eta - k * k - s2;
    let ab2 = (t * t + 4.0 * eta * eta * k * k).sqrt();
    let a = (0.5 * (ab2 + t)).max(0.0).sqrt();
    let rs = (ab2 - 2.0 * a * c + c2) / (ab2 + 2.0 * a * c + c2);
    // sin^2 tan^2 = s2^2 / c2 and sin tan = s2 / c, multiplied through by c2.
    let rp = rs * (ab2 * c2 - 2.0 * a * c * s2 + s2 * s2) / (ab2 * c2 + 2.0 * a * c * s2 + s2 * s2);
    if c == 0.0 { 1.0 } else { 0.5 * (rs + rp) }
}

/// Unpolarised Fresnel reflectance of a conductor, per band.
pub fn fresnel_conductor(cos_i: f64, eta: Rgb, k: Rgb) -> Rgb {
    Rgb::new(
        fresnel_conductor_band(cos_i, eta.r, k.r),
        fresnel_conductor_band(cos_i, eta.g, k.g),
        fresnel_conductor_band(cos_i, eta.b, k.b),
    )
}

/// The hemispherical (cosine-weighted) average of the Fresnel reflectance
/// of a dielectric interface of relative index `eta`,
/// `F_dr = 2 integral_0^1 F(c) c dc`, by the midpoint rule on 2000 cells
/// (error below 1e-6; under total internal reflection the integrand jumps
/// once).
pub fn diffuse_fresnel_reflectance(eta: f64) -> f64 {
    let n = 2000;
    (0..n).map(|k| (k as f64 + 0.5) / n as f64).map(|c| fresnel_dielectric(c, eta) * c).sum::<f64>() * 2.0
        / n as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conductor_fresnel_limits() {
        // Normal incidence: ((n-1)^2 + k^2) / ((n+1)^2 + k^2).
        let f0 = fresnel_conductor_band(1.0, 0.2, 3.0);
        assert!((f0 - (0.64 + 9.0) / (1.44 + 9.0)).abs() < 1e-12);
        // Grazing: 1; and k = 0 is the dielectric's reflectance.
        assert!((fresnel_conductor_band(1e-9, 0.2, 3.0) - 1.0).abs() < 1e-6);
        for c in [0.9, 0.5, 0.1] {
            assert!((fresnel_conductor_band(c, 1.5, 0.0) - fresnel_dielectric(c, 1.5)).abs() < 1e-12, "{c}");
        }
    }

    #[test]
    fn diffuse_reflectance_of_glass() {
        // Lower bound F0 = 0.04, and Egan & Hilgeman's fit for n = 1.5 gives 0.092.
        let f = diffuse_fresnel_reflectance(1.5);
        assert!((f - 0.0918).abs() < 2e-3, "{f}");
        // Seen from inside, total internal reflection beyond the critical
        // angle: 1 - (1 - F_dr(n)) / n^2 (Stokes' relation for radiance).
        let inside = diffuse_fresnel_reflectance(1.0 / 1.5);
        assert!((inside - (1.0 - (1.0 - f) / 2.25)).abs() < 1e-4, "{inside}");
    }
}
