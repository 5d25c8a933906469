//! MERL's binary isotropic BRDF tables (Matusik, Pfister, Brand & McMillan
//! 2003, "A data-driven reflectance model", SIGGRAPH): three little-endian
//! `int32` dimensions (90 `theta_h`, 90 `theta_d`, 180 `phi_d`), then
//! `3 n` little-endian doubles, the red, green and blue blocks, each scaled
//! by 1/1500, 1.15/1500 and 1.66/1500 to BRDF values in 1/sr. Negative
//! entries mark directions that were not measured.
//!
//! The table is in Rusinkiewicz's half/difference angles (Rusinkiewicz
//! 1998, "A new change of variables for efficient BRDF representation"):
//! `theta_h` of the half vector, `(theta_d, phi_d)` of `w_i` in the frame
//! where the half vector is the pole. `theta_h` is indexed by
//! `sqrt(theta_h / (pi/2))` (finer near the specular peak), `phi_d` over
//! `[0, pi)` (reciprocity: `phi_d` and `phi_d + pi` are the same).
//!
//! [`read_merl`] keeps every `step`-th cell of each axis as samples at the
//! cell centres, and adds in-plane scans (lookups at in-plane directions)
//! for the lobe criterion.

use super::data::{BrdfSample, Measurements};
use super::{FitError, Scan};
use crate::geom::Vec3;
use crate::material::spherical;
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::Path;

const THETA_H: usize = 90;
const THETA_D: usize = 90;
const PHI_D: usize = 180;
const SCALE: [f64; 3] = [1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0];
const HEADER: usize = 12;

/// A MERL table in memory.
pub struct MerlTable {
    /// `3 * n` scaled values (red block, green block, blue block).
    values: Vec<f64>,
}

/// Rotates `v` by `angle` about `z`, then the result about `y` by `angle_y`.
fn rotate_z(v: Vec3, angle: f64) -> Vec3 {
    let (s, c) = angle.sin_cos();
    Vec3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z)
}

fn rotate_y(v: Vec3, angle: f64) -> Vec3 {
    let (s, c) = angle.sin_cos();
    Vec3::new(c * v.x + s * v.z, v.y, -s * v.x + c * v.z)
}

/// Rusinkiewicz angles `(theta_h, theta_d, phi_d)` of a direction pair.
pub fn half_difference(wi: Vec3, wo: Vec3) -> (f64, f64, f64) {
    let h = (wi + wo).normalize();
    let (theta_h, phi_h) = (h.z.clamp(-1.0, 1.0).acos(), h.y.atan2(h.x));
    let d = rotate_y(rotate_z(wi, -phi_h), -theta_h);
    (theta_h, d.z.clamp(-1.0, 1.0).acos(), d.y.atan2(d.x))
}

/// The direction pair `(w_i, w_o)` of half/difference angles (`phi_h = 0`).
pub fn from_half_difference(theta_h: f64, theta_d: f64, phi_d: f64) -> (Vec3, Vec3) {
    let h = Vec3::new(theta_h.sin(), 0.0, theta_h.cos());
    let wi = rotate_y(spherical(theta_d.cos(), phi_d), theta_h);
    (wi, 2.0 * wi.dot(h) * h - wi)
}

impl MerlTable {
    /// Parses the file's bytes; `path` names it in errors.
    pub fn parse(bytes: &[u8], path: &Path) -> Result<MerlTable, FitError> {
        let fail = |m: String| FitError::File { path: path.to_owned(), message: m };
        if bytes.len() < HEADER {
            return Err(fail(format!("{} bytes: too short for a MERL .binary header", bytes.len())));
        }
        let dim = |k: usize| i32::from_le_bytes(bytes[4 * k..4 * k + 4].try_into().unwrap_or([0; 4]));
        let dims = [dim(0), dim(1), dim(2)];
        if dims != [THETA_H as i32, THETA_D as i32, PHI_D as i32] {
            return Err(fail(format!(
                "dimensions {dims:?}: a MERL isotropic table has [{THETA_H}, {THETA_D}, {PHI_D}]"
            )));
        }
        let n = THETA_H * THETA_D * PHI_D;
        if bytes.len() != HEADER + 24 * n {
            return Err(fail(format!("{} bytes, a MERL table has {}", bytes.len(), HEADER + 24 * n)));
        }
        let mut values = Vec::with_capacity(3 * n);
        for (k, chunk) in bytes[HEADER..].chunks_exact(8).enumerate() {
            let v = f64::from_le_bytes(chunk.try_into().unwrap_or([0; 8]));
            if !v.is_finite() {
                return Err(fail(format!("value {k} (byte {}) is {v}", HEADER + 8 * k)));
            }
            values.push(v * SCALE[k / n]);
        }
        Ok(MerlTable { values })
    }

    fn index(theta_h: f64, theta_d: f64, phi_d: f64) -> usize {
        let ih = ((theta_h / FRAC_PI_2).max(0.0).sqrt() * THETA_H as f64) as usize;
        let id = (theta_d / FRAC_PI_2 * THETA_D as f64) as usize;
        let phi = if phi_d < 0.0 { phi_d + PI } else { phi_d };
        let ip = (phi / PI * PHI_D as f64) as usize;
        ip.min(PHI_D - 1) + PHI_D * (id.min(THETA_D - 1) + THETA_D * ih.min(THETA_H - 1))
    }

    /// The tabulated BRDF (nearest cell) at a direction pair; `None` where
    /// not measured.
    pub fn lookup(&self, wi: Vec3, wo: Vec3) -> Option<[f64; 3]> {
        let (th, td, pd) = half_difference(wi, wo);
        let k = MerlTable::index(th, td, pd);
        let n = THETA_H * THETA_D * PHI_D;
        let v = [self.values[k], self.values[n + k], self.values[2 * n + k]];
        v.iter().all(|x| *x >= 0.0).then_some(v)
    }

    /// Samples at the centres of every `step`-th cell of each axis.
    pub fn grid_samples(&self, step: usize) -> Vec<BrdfSample> {
        let step = step.max(1);
        let mut out = Vec::new();
        for ih in (0..THETA_H).step_by(step) {
            let theta_h = ((ih as f64 + 0.5) / THETA_H as f64).powi(2) * FRAC_PI_2;
            for id in (0..THETA_D).step_by(step) {
                let theta_d = (id as f64 + 0.5) / THETA_D as f64 * FRAC_PI_2;
                for ip in (0..PHI_D).step_by(2 * step) {
                    let (wi, wo) =
                        from_half_difference(theta_h, theta_d, (ip as f64 + 0.5) / PHI_D as f64 * PI);
                    if wi.z <= 1e-6 || wo.z <= 1e-6 {
                        continue;
                    }
                    if let Some(value) = self.lookup(wi, wo) {
                        out.push(BrdfSample { wi, wo, value, weight: 1.0 });
                    }
                }
            }
        }
        out
    }

    /// In-plane scans at the incidence angles `theta_i` (radians), outgoing
    /// angles every degree from -89 to 89 (negative: the incidence side).
    pub fn scans(&self, theta_i: &[f64]) -> Vec<Scan> {
        let angles: Vec<f64> = (-89..=89).map(|d| (d as f64).to_radians()).collect();
        theta_i.iter().filter_map(|&t| Scan::in_plane(t, &angles, |wi, wo| self.lookup(wi, wo))).collect()
    }
}

/// Incidence angles of the scans taken from a MERL table (degrees).
pub const SCAN_INCIDENCE_DEG: [f64; 5] = [0.0, 20.0, 40.0, 60.0, 75.0];

/// Reads a MERL file: every `step`-th cell as samples, and in-plane scans
/// at [`SCAN_INCIDENCE_DEG`].
pub fn read_merl(bytes: &[u8], path: &Path, step: usize) -> Result<Measurements, FitError> {
    let table = MerlTable::parse(bytes, path)?;
    let samples = table.grid_samples(step);
    if samples.is_empty() {
        return Err(FitError::File {
            path: path.to_owned(),
            message: "no measured values in the table".into(),
        });
    }
    let incidence: Vec<f64> = SCAN_INCIDENCE_DEG.iter().map(|d| d.to_radians()).collect();
    Ok(Measurements { bands: 3, samples, scans: Some(table.scans(&incidence)) })
}

/// Writes a MERL table from a BRDF (for tests and for comparing with other
/// tools): the inverse of [`MerlTable::parse`], values at cell centres.
pub fn write_merl_bytes(brdf: impl Fn(Vec3, Vec3) -> [f64; 3]) -> Vec<u8> {
    let n = THETA_H * THETA_D * PHI_D;
    let mut blocks = vec![0.0; 3 * n];
    for ih in 0..THETA_H {
        let theta_h = ((ih as f64 + 0.5) / THETA_H as f64).powi(2) * FRAC_PI_2;
        for id in 0..THETA_D {
            let theta_d = (id as f64 + 0.5) / THETA_D as f64 * FRAC_PI_2;
            for ip in 0..PHI_D {
                let (wi, wo) = from_half_difference(theta_h, theta_d, (ip as f64 + 0.5) / PHI_D as f64 * PI);
                let k = ip + PHI_D * (id + THETA_D * ih);
                let v = if wi.z > 0.0 && wo.z > 0.0 { brdf(wi, wo) } else { [-1.0; 3] };
                for b in 0..3 {
                    blocks[b * n + k] = if v[b] < 0.0 { -1.0 } else { v[b] / SCALE[b] };
                }
            }
        }
    }
    let mut bytes = Vec::with_capacity(HEADER + 8 * blocks.len());
    for d in [THETA_H, THETA_D, PHI_D] {
        bytes.extend_from_slice(&(d as i32).to_le_bytes());
    }
    for v in blocks {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    bytes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_difference_angles_invert() {
        for (th, td, pd) in [(0.3, 0.5, 1.0), (0.01, 1.2, 2.9), (1.0, 0.2, 0.4)] {
            let (wi, wo) = from_half_difference(th, td, pd);
            assert!((wi.length() - 1.0).abs() < 1e-12 && (wo.length() - 1.0).abs() < 1e-12);
            let (a, b, c) = half_difference(wi, wo);
            assert!((a - th).abs() < 1e-12 && (b - td).abs() < 1e-12 && (c - pd).abs() < 1e-12);
        }
        // The specular configuration: theta_h = 0, theta_d = theta_i.
        let (wi, wo) = (spherical(0.6, 0.0), spherical(0.6, PI));
        let (th, td, _) = half_difference(wi, wo);
        assert!(th.abs() < 1e-7 && (td - 0.6f64.acos()).abs() < 1e-12);
    }

    #[test]
    fn a_written_table_reads_back() {
        let brdf = |wi: Vec3, wo: Vec3| [0.1 + wi.z * wo.z, 0.2, 0.3 * wo.z];
        let bytes = write_merl_bytes(brdf);
        let m = read_merl(&bytes, Path::new("t.binary"), 3).unwrap();
        assert!(m.samples.len() > 10_000 && m.bands == 3);
        for s in &m.samples {
            let (v, want) = (s.value, brdf(s.wi, s.wo));
            assert!((0..3).all(|b| (v[b] - want[b]).abs() < 1e-12), "{v:?} vs {want:?}");
        }
        let scans = m.scans.unwrap();
        assert_eq!(scans.len(), SCAN_INCIDENCE_DEG.len());
        assert!(scans.iter().all(|s| s.len() > 100));
    }

    #[test]
    fn malformed_tables_are_refused() {
        let good = write_merl_bytes(|_, _| [0.1; 3]);
        let msg = |b: &[u8]| MerlTable::parse(b, Path::new("t.binary")).err().unwrap().to_string();
        assert!(msg(&good[..8]).starts_with("t.binary: 8 bytes: too short"));
        assert!(msg(&good[..100]).contains("100 bytes, a MERL table has"));
        let mut dims = good.clone();
        dims[0] = 91;
        assert!(msg(&dims).contains("dimensions [91, 90, 180]"));
        let mut nan = good;
        nan[HEADER..HEADER + 8].copy_from_slice(&f64::NAN.to_le_bytes());
        assert!(msg(&nan).contains("value 0 (byte 12) is NaN"));
    }
}
