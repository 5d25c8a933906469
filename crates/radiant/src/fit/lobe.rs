//! Lobe features of in-plane scans, the second fitting criterion of the
//! seed report ("the relative height and width of the lobe of maximum
//! reflection").
//!
//! A [`Scan`] holds the BRDF for one incidence direction at outgoing
//! directions in the plane of incidence, by the signed angle `s` from the
//! normal (positive on the specular side, `phi_o = phi_i + pi`; negative
//! towards the light). Its [`LobeFeatures`]:
//!
//! - diffuse level `D` per band: the lower quartile of the scan's values;
//! - relative peak height `R = P / D` per band, `P` the peak value;
//! - peak direction `s_p` and width at half height `W` of the band-mean
//!   curve, half height `(P + D) / 2`, crossings interpolated linearly and
//!   the peak by the parabola through its neighbours.
//!
//! The model's features are taken at the data's own directions, so both
//! sides see the same sampling. The residuals compared are `ln(D_m / D_d)`,
//! `ln(R_m / R_d)` per band (the diffuse level anchors the absolute scale,
//! which relative height alone leaves free), `(W_m - W_d) / W_d` and
//! `(s_m - s_d) / W_d`.

use super::data::BrdfSample;
use crate::geom::Vec3;
use crate::material::spherical;
use std::f64::consts::PI;

/// BRDF values along the plane of incidence for one incidence direction.
#[derive(Clone, Debug, PartialEq)]
pub struct Scan {
    /// Incidence polar angle (radians).
    pub theta_i: f64,
    /// Incidence azimuth (radians).
    pub phi_i: f64,
    /// Signed outgoing angles (radians), increasing.
    pub angles: Vec<f64>,
    /// The samples at those angles.
    pub samples: Vec<BrdfSample>,
}

/// The direction pair of incidence `(theta_i, phi_i)` and signed outgoing
/// angle `s` in the plane of incidence.
pub fn in_plane_directions(theta_i: f64, phi_i: f64, s: f64) -> (Vec3, Vec3) {
    let phi_o = if s >= 0.0 { phi_i + PI } else { phi_i };
    (spherical(theta_i.cos(), phi_i), spherical(s.abs().cos(), phi_o))
}

impl Scan {
    /// A scan at incidence `theta_i` (`phi_i = 0`) from a BRDF lookup;
    /// `None` if fewer than [`MIN_SCAN_POINTS`] directions have values.
    pub fn in_plane(
        theta_i: f64,
        angles: &[f64],
        f: impl Fn(Vec3, Vec3) -> Option<[f64; 3]>,
    ) -> Option<Scan> {
        let mut scan = Scan { theta_i, phi_i: 0.0, angles: Vec::new(), samples: Vec::new() };
        for &s in angles {
            let (wi, wo) = in_plane_directions(theta_i, 0.0, s);
            if let Some(value) = f(wi, wo) {
                scan.angles.push(s);
                scan.samples.push(BrdfSample { wi, wo, value, weight: 1.0 });
            }
        }
        (scan.len() >= MIN_SCAN_POINTS).then_some(scan)
    }

    pub fn len(&self) -> usize {
        self.samples.len()
    }

    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }
}

/// Fewest points a scan needs for its features.
pub const MIN_SCAN_POINTS: usize = 7;
/// Azimuth tolerance for a sample to count as in the plane of incidence.
pub const PLANE_TOLERANCE: f64 = 0.5 * PI / 180.0;

/// Groups scattered samples into in-plane scans: samples with the same
/// incidence direction (to 1e-6 rad) whose outgoing azimuth is within
/// [`PLANE_TOLERANCE`] of the plane of incidence (any azimuth at `theta_o
/// = 0`). Scans shorter than [`MIN_SCAN_POINTS`] are dropped.
pub fn find_scans(samples: &[BrdfSample]) -> Vec<Scan> {
    let mut scans: Vec<Scan> = Vec::new();
    for s in samples {
        let theta_i = s.wi.z.clamp(-1.0, 1.0).acos();
        let phi_i = if theta_i < 1e-9 { 0.0 } else { s.wi.y.atan2(s.wi.x) };
        let theta_o = s.wo.z.clamp(-1.0, 1.0).acos();
        let phi_o = s.wo.y.atan2(s.wo.x);
        let off = |target: f64| {
            (phi_o - target).sin().abs() < PLANE_TOLERANCE.sin() && (phi_o - target).cos() > 0.0
        };
        let signed = if theta_o < 1e-9 || off(phi_i + PI) {
            theta_o
        } else if off(phi_i) {
            -theta_o
        } else {
            continue;
        };
        let same = |c: &Scan| {
            (c.theta_i - theta_i).abs() < 1e-6 && (theta_i < 1e-9 || (c.phi_i - phi_i).sin().abs() < 1e-6)
        };
        match scans.iter_mut().find(|c| same(c)) {
            Some(c) => {
                c.angles.push(signed);
                c.samples.push(*s);
            }
            None => scans.push(Scan { theta_i, phi_i, angles: vec![signed], samples: vec![*s] }),
        }
    }
    for scan in &mut scans {
        let mut order: Vec<usize> = (0..scan.len()).collect();
        order.sort_by(|&a, &b| scan.angles[a].total_cmp(&scan.angles[b]));
        scan.angles = order.iter().map(|&k| scan.angles[k]).collect();
        scan.samples = order.iter().map(|&k| scan.samples[k]).collect();
    }
    scans.retain(|s| s.len() >= MIN_SCAN_POINTS);
    scans.sort_by(|a, b| a.theta_i.total_cmp(&b.theta_i).then(a.phi_i.total_cmp(&b.phi_i)));
    scans
}

/// The features of one scan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LobeFeatures {
    /// Lower quartile per band (1/sr).
    pub diffuse: [f64; 3],
    /// Peak over diffuse level per band.
    pub relative_peak: [f64; 3],
    /// Signed angle of the peak (radians).
    pub peak_angle: f64,
    /// Width at half height (radians).
    pub width: f64,
}

/// The lower quartile (linear interpolation between order statistics).
fn lower_quartile(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let x = 0.25 * (v.len() - 1) as f64;
    let k = x.floor() as usize;
    let t = x - k as f64;
    if k + 1 < v.len() { v[k] * (1.0 - t) + v[k + 1] * t } else { v[k] }
}

/// The vertex of the parabola through three points, as (position, value);
/// the middle point itself when the three are not strictly peaked.
fn parabola_peak(x: [f64; 3], y: [f64; 3]) -> (f64, f64) {
    let (d0, d1) = ((y[1] - y[0]) / (x[1] - x[0]), (y[2] - y[1]) / (x[2] - x[1]));
    let curvature = (d1 - d0) / (x[2] - x[0]);
    if curvature >= 0.0 {
        return (x[1], y[1]);
    }
    // y = y1 + a (t - x1) + c (t - x1)^2 with a = d0 + c (x1 - x0).
    let a = d0 + curvature * (x[1] - x[0]);
    let t = (-a / (2.0 * curvature)).clamp(x[0] - x[1], x[2] - x[1]);
    (x[1] + t, y[1] + a * t + curvature * t * t)
}

/// The features of `values` (per sample, per band) at `angles`.
pub fn features(angles: &[f64], values: &[[f64; 3]], bands: usize) -> LobeFeatures {
    let mean: Vec<f64> = values.iter().map(|v| v[..bands].iter().sum::<f64>() / bands as f64).collect();
    let peak = (0..mean.len()).max_by(|&a, &b| mean[a].total_cmp(&mean[b])).unwrap_or(0);
    let (peak_angle, peak_value) = if peak > 0 && peak + 1 < mean.len() {
        parabola_peak(
            [angles[peak - 1], angles[peak], angles[peak + 1]],
            [mean[peak - 1], mean[peak], mean[peak + 1]],
        )
    } else {
        (angles[peak], mean[peak])
    };
    let half = 0.5 * (peak_value + lower_quartile(&mean));
    let crossing = |j: usize, k: usize| {
        let t = (mean[j] - half) / (mean[j] - mean[k]);
        angles[j] + t * (angles[k] - angles[j])
    };
    let left = (1..=peak).rev().find(|&j| mean[j - 1] <= half).map_or(angles[0], |j| crossing(j, j - 1));
    let right = (peak..mean.len() - 1)
        .find(|&j| mean[j + 1] <= half)
        .map_or(angles[mean.len() - 1], |j| crossing(j, j + 1));
    let mut diffuse = [0.0; 3];
    let mut relative_peak = [0.0; 3];
    for b in 0..3 {
        let band: Vec<f64> = values.iter().map(|v| v[b.min(bands - 1)]).collect();
        diffuse[b] = lower_quartile(&band).max(1e-12);
        relative_peak[b] = band[peak].max(1e-12) / diffuse[b];
    }
    LobeFeatures { diffuse, relative_peak, peak_angle, width: (right - left).max(1e-6) }
}

/// The residuals of model features `m` against data features `d`.
pub fn residuals(m: &LobeFeatures, d: &LobeFeatures, bands: usize, out: &mut Vec<f64>) {
    for b in 0..bands {
        out.push((m.diffuse[b] / d.diffuse[b]).ln());
        out.push((m.relative_peak[b] / d.relative_peak[b]).ln());
    }
    out.push((m.width - d.width) / d.width);
    out.push((m.peak_angle - d.peak_angle) / d.width);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn features_of_a_gaussian_on_a_floor() {
        // 0.1 + 2 exp(-(s - 0.3)^2 / (2 sigma^2)): FWHM of the bump above
        // the floor is 2 sqrt(2 ln 2) sigma; the lower quartile is the
        // floor (to the bump's tail, < 1e-6 here).
        let sigma = 0.08;
        let angles: Vec<f64> = (-89..=89).map(|d| (d as f64).to_radians()).collect();
        let values: Vec<[f64; 3]> = angles
            .iter()
            .map(|s| [0.1 + 2.0 * (-(s - 0.3f64).powi(2) / (2.0 * sigma * sigma)).exp(); 3])
            .collect();
        let f = features(&angles, &values, 1);
        assert!((f.diffuse[0] - 0.1).abs() < 1e-6, "{f:?}");
        assert!((f.peak_angle - 0.3).abs() < 2e-3, "{f:?}");
        assert!((f.width - 2.0 * (2.0 * 2f64.ln()).sqrt() * sigma).abs() < 3e-3, "{f:?}");
        assert!((f.relative_peak[0] - 2.1 / 0.1).abs() < 0.2, "{f:?}");
    }

    #[test]
    fn scans_are_found_among_scattered_samples() {
        let mut samples = Vec::new();
        for (theta_i, phi_i) in [(0.3, 0.0), (0.6, 1.0)] {
            for d in -80..=80 {
                let (wi, wo) = in_plane_directions(theta_i, phi_i, (d as f64).to_radians());
                samples.push(BrdfSample { wi, wo, value: [1.0; 3], weight: 1.0 });
                // an out-of-plane sample, to be left out
                let off = BrdfSample { wo: spherical(wo.z, 0.5 + phi_i), ..samples[samples.len() - 1] };
                samples.push(off);
            }
        }
        let scans = find_scans(&samples);
        assert_eq!(scans.len(), 2);
        for (scan, theta_i) in scans.iter().zip([0.3, 0.6]) {
            assert!((scan.theta_i - theta_i).abs() < 1e-9);
            assert!(scan.len() >= 160 && scan.len() <= 162, "{}", scan.len());
            assert!(scan.angles.windows(2).all(|w| w[0] <= w[1]));
            assert!((scan.angles[0] + 80f64.to_radians()).abs() < 1e-9);
        }
    }
}
