//! Caustic maps (Chen et al. 1991, "Caustics Reconstruction"): the
//! irradiance that reaches diffuse-like surfaces through specular-like
//! ones, found by light ray tracing and reconstructed with adaptive
//! kernels on a map per scene polygon.
//!
//! A map covers its polygon's bounding rectangle in the polygon's plane,
//! `x = o + u p_u + v p_v` for `(u, v)` in `[0, 1]²` (`p_u`, `p_v` the
//! tangent vectors, as long as the rectangle's sides), at `n_u x n_v`
//! pixels. Reconstruction, per map:
//! 1. an accumulation image of one-pixel kernels of amplitude one per
//!    photon, and its summed-area table (Crow 1984);
//! 2. around each photon a rectangle grown (binary search on its size,
//!    the count read from the table) until it holds `n` photons, its
//!    parameter-space sides in the ratio `|p_v| : |p_u|`, so that it is a
//!    square in world space;
//! 3. an elliptical-conical kernel `max(0, 1 - r)` over the ellipse
//!    inscribed in that rectangle, normalised over the map pixels it
//!    covers, deposited with the photon's energy `E` turned into
//!    irradiance by the tangent scaling of the paper's eq. 12, `b = E /
//!    (|p_u x p_v| du dv)` per pixel of parameter size `du dv` (so the
//!    map's integral over the polygon's plane is the energy deposited,
//!    exactly).
//!
//! Resolution from the view: each map gets the resolution that the
//! smallest footprint of an eye ray on its polygon asks for (rays through
//! pixel centres, followed through delta reflections), between
//! [`MIN_RESOLUTION`] and [`MAX_RESOLUTION`] per side (the paper's maps
//! were 4 to 128 pixels a side).
//!
//! Bias: the kernel is symmetric, so a density linear across it is
//! reconstructed without bias. A fixed cone of radius `h` would be low by
//! `(3/40) h² ∇²E` at a smooth peak (the cone's second moment per axis is
//! `3 h² / 20`; `-(3/20) (h/σ)²` relative at the centre of a Gaussian spot
//! of width `σ`). The n-neighbour rule makes each photon's kernel area
//! inversely proportional to the density there (`h ∝ E^(-1/2)`), the
//! sample-point estimator of Abramson's square-root law (Abramson 1982),
//! whose second-order bias cancels: the remaining bias is of order `h⁴`
//! (measured below a quarter of the fixed kernel's at a Gaussian peak).

use crate::geom::Vec3;
use crate::material::Rgb;

/// Fewest and most map pixels per side.
pub const MIN_RESOLUTION: usize = 4;
pub const MAX_RESOLUTION: usize = 256;

/// One polygon's map.
#[derive(Clone, Debug)]
pub struct CausticMap {
    origin: Vec3,
    /// Unit tangents and the rectangle's side lengths.
    t_u: Vec3,
    t_v: Vec3,
    len_u: f64,
    len_v: f64,
    n_u: usize,
    n_v: usize,
    /// Photon positions (u, v) in [0, 1]² and energies (W per band).
    photons: Vec<(f64, f64, Rgb)>,
    /// Reconstructed irradiance per pixel (W/m²), row-major in v.
    irradiance: Vec<Rgb>,
}

impl CausticMap {
    /// A map over the bounding rectangle of `vertices` (a planar polygon
    /// with unit normal `normal`) at resolution `n_u x n_v`.
    pub fn new(vertices: &[Vec3], normal: Vec3, n_u: usize, n_v: usize) -> CausticMap {
        let t_u = (vertices[1] - vertices[0]).normalize();
        let t_v = normal.cross(t_u).normalize();
        let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
        for v in vertices {
            let d = *v - vertices[0];
            let (a, b) = (d.dot(t_u), d.dot(t_v));
            lo = [lo[0].min(a), lo[1].min(b)];
            hi = [hi[0].max(a), hi[1].max(b)];
        }
        let origin = vertices[0] + lo[0] * t_u + lo[1] * t_v;
        let (n_u, n_v) = (n_u.clamp(1, MAX_RESOLUTION), n_v.clamp(1, MAX_RESOLUTION));
        CausticMap {
            origin,
            t_u,
            t_v,
            len_u: (hi[0] - lo[0]).max(1e-12),
            len_v: (hi[1] - lo[1]).max(1e-12),
            n_u,
            n_v,
            photons: Vec::new(),
            irradiance: Vec::new(),
        }
    }

    /// The side lengths (world units).
    pub fn size(&self) -> (f64, f64) {
        (self.len_u, self.len_v)
    }

    /// The map's parameters of world point `p` (on the plane).
    fn uv(&self, p: Vec3) -> (f64, f64) {
        let d = p - self.origin;
        (d.dot(self.t_u) / self.len_u, d.dot(self.t_v) / self.len_v)
    }

    /// Records a photon of energy `energy` (W) arriving at `p`.
    pub fn deposit(&mut self, p: Vec3, energy: Rgb) {
        let (u, v) = self.uv(p);
        self.photons.push((u.clamp(0.0, 1.0), v.clamp(0.0, 1.0), energy));
    }

    pub fn photons(&self) -> usize {
        self.photons.len()
    }

    fn pixel_of(&self, u: f64, v: f64) -> (usize, usize) {
        (
            ((u * self.n_u as f64) as usize).min(self.n_u - 1),
            ((v * self.n_v as f64) as usize).min(self.n_v - 1),
        )
    }

    /// Reconstructs the irradiance from the photons with kernels grown to
    /// `neighbours` photons (steps 1-3 of the module docs).
    pub fn reconstruct(&mut self, neighbours: usize) {
        let (nu, nv) = (self.n_u, self.n_v);
        self.irradiance = vec![Rgb::BLACK; nu * nv];
        if self.photons.is_empty() {
            return;
        }
        let sat = self.summed_area_table();
        let pixel_area = self.len_u * self.len_v / (nu * nv) as f64;
        // World size of one pixel along u and v.
        let (du, dv) = (self.len_u / nu as f64, self.len_v / nv as f64);
        let need = neighbours.min(self.photons.len()).max(1) as f64;
        let photons = std::mem::take(&mut self.photons);
        for &(u, v, energy) in &photons {
            let (cu, cv) = (u * nu as f64, v * nv as f64);
            // Half side h (world units) of the square holding `need`
            // photons: binary search between a pixel and the whole map.
            let count = |h: f64| rect_count(&sat, nu, nv, cu, cv, h / du, h / dv);
            let (mut lo, mut hi) = (0.5 * du.min(dv), 2.0 * self.len_u.max(self.len_v));
            for _ in 0..24 {
                let mid = 0.5 * (lo + hi);
                if count(mid) >= need { hi = mid } else { lo = mid }
            }
            // The kernel reaches at least 1.5 pixels, so it covers the
            // photon's own pixel centre.
            let (ru, rv) = ((hi / du).max(1.5), (hi / dv).max(1.5));
            self.splat_cone(cu, cv, ru, rv, energy / pixel_area);
        }
        self.photons = photons;
    }

    /// Adds the normalised cone of radii (ru, rv) pixels centred at
    /// (cu, cv) pixels, scaled to `irradiance_sum` (the photon's energy
    /// over one pixel's world area, eq. 12).
    fn splat_cone(&mut self, cu: f64, cv: f64, ru: f64, rv: f64, irradiance_sum: Rgb) {
        let (nu, nv) = (self.n_u, self.n_v);
        let i0 = (cu - ru).floor().max(0.0) as usize;
        let i1 = ((cu + ru).ceil() as usize).min(nu);
        let j0 = (cv - rv).floor().max(0.0) as usize;
        let j1 = ((cv + rv).ceil() as usize).min(nv);
        let weight = |i: usize, j: usize| {
            let (x, y) = ((i as f64 + 0.5 - cu) / ru, (j as f64 + 0.5 - cv) / rv);
            (1.0 - (x * x + y * y).sqrt()).max(0.0)
        };
        let total: f64 =
            (j0..j1).flat_map(|j| (i0..i1).map(move |i| (i, j))).map(|(i, j)| weight(i, j)).sum();
        if total <= 0.0 {
            let (i, j) = self.pixel_of(cu / nu as f64, cv / nv as f64);
            self.irradiance[j * nu + i] += irradiance_sum;
            return;
        }
        for j in j0..j1 {
            for i in i0..i1 {
                let w = weight(i, j);
                if w > 0.0 {
                    self.irradiance[j * nu + i] += irradiance_sum * (w / total);
                }
            }
        }
    }

    /// The accumulation image's summed-area table, `(nu + 1) x (nv + 1)`:
    /// entry (i, j) counts the photons in pixels `[0, i) x [0, j)`.
    fn summed_area_table(&self) -> Vec<f64> {
        let (nu, nv) = (self.n_u, self.n_v);
        let mut counts = vec![0.0; nu * nv];
        for &(u, v, _) in &self.photons {
            let (i, j) = self.pixel_of(u, v);
            counts[j * nu + i] += 1.0;
        }
        let mut sat = vec![0.0; (nu + 1) * (nv + 1)];
        for j in 0..nv {
            for i in 0..nu {
                sat[(j + 1) * (nu + 1) + i + 1] =
                    counts[j * nu + i] + sat[j * (nu + 1) + i + 1] + sat[(j + 1) * (nu + 1) + i]
                        - sat[j * (nu + 1) + i];
            }
        }
        sat
    }

    /// The reconstructed irradiance at world point `p` (W/m² per band),
    /// bilinear between pixel centres; black outside the map.
    pub fn irradiance(&self, p: Vec3) -> Rgb {
        if self.irradiance.is_empty() {
            return Rgb::BLACK;
        }
        let (u, v) = self.uv(p);
        if !(0.0..=1.0).contains(&u) || !(0.0..=1.0).contains(&v) {
            return Rgb::BLACK;
        }
        let (x, y) = ((u * self.n_u as f64 - 0.5).max(0.0), (v * self.n_v as f64 - 0.5).max(0.0));
        let (i, j) = ((x as usize).min(self.n_u - 1), (y as usize).min(self.n_v - 1));
        let (i1, j1) = ((i + 1).min(self.n_u - 1), (j + 1).min(self.n_v - 1));
        let (fx, fy) = (x - i as f64, y - j as f64);
        let at = |i: usize, j: usize| self.irradiance[j * self.n_u + i];
        (at(i, j) * (1.0 - fx) + at(i1, j) * fx) * (1.0 - fy)
            + (at(i, j1) * (1.0 - fx) + at(i1, j1) * fx) * fy
    }

    /// The integral of the reconstructed irradiance over the map (W).
    pub fn energy(&self) -> Rgb {
        let pixel_area = self.len_u * self.len_v / (self.n_u * self.n_v) as f64;
        self.irradiance.iter().fold(Rgb::BLACK, |a, e| a + *e) * pixel_area
    }
}

/// Photons in the rectangle of half sides (hu, hv) pixels around (cu, cv)
/// pixels, from the summed-area table (whole pixels the rectangle
/// touches).
fn rect_count(sat: &[f64], nu: usize, nv: usize, cu: f64, cv: f64, hu: f64, hv: f64) -> f64 {
    let i0 = (cu - hu).floor().clamp(0.0, nu as f64) as usize;
    let i1 = (cu + hu).ceil().clamp(0.0, nu as f64) as usize;
    let j0 = (cv - hv).floor().clamp(0.0, nv as f64) as usize;
    let j1 = (cv + hv).ceil().clamp(0.0, nv as f64) as usize;
    let at = |i: usize, j: usize| sat[j * (nu + 1) + i];
    at(i1, j1) - at(i0, j1) - at(i1, j0) + at(i0, j0)
}

/// The resolution (n_u, n_v) for a rectangle of sides (len_u, len_v)
/// whose smallest eye-ray footprint has area `footprint` (world units²;
/// `None`: never seen, the fewest pixels).
pub fn resolution(len_u: f64, len_v: f64, footprint: Option<f64>) -> (usize, usize) {
    let Some(area) = footprint.filter(|a| *a > 0.0) else { return (MIN_RESOLUTION, MIN_RESOLUTION) };
    let side = area.sqrt();
    let n = |len: f64| ((len / side).ceil() as usize).clamp(MIN_RESOLUTION, MAX_RESOLUTION);
    (n(len_u), n(len_v))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::Sampler;

    fn square(n: usize) -> CausticMap {
        let v = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        CausticMap::new(&v, Vec3::Z, n, n)
    }

    /// Photons drawn from the density `2u` on the unit square (a ramp)
    /// with total energy 1: the reconstruction keeps the energy exactly,
    /// and away from the edges (where the kernel is clipped) the mean
    /// relative error over the pixels is within four standard errors of
    /// zero (the symmetric kernel is unbiased for a linear density).
    #[test]
    fn a_linear_density_is_reconstructed_without_bias() {
        let mut map = square(64);
        let n = 200_000;
        for i in 0..n {
            let mut s = Sampler::new(9, 0, i);
            let [a, b] = s.next_2d();
            map.deposit(Vec3::new(a.sqrt(), b, 0.0), Rgb::splat(1.0 / n as f64));
        }
        map.reconstruct(64);
        assert!((map.energy().g - 1.0).abs() < 1e-9, "{:?}", map.energy());
        let errors: Vec<f64> = (12..52)
            .flat_map(|j| (12..52).map(move |i| (i, j)))
            .map(|(i, j)| {
                let (u, v) = ((i as f64 + 0.5) / 64.0, (j as f64 + 0.5) / 64.0);
                map.irradiance(Vec3::new(u, v, 0.0)).g / (2.0 * u) - 1.0
            })
            .collect();
        let m = errors.len() as f64;
        let mean = errors.iter().sum::<f64>() / m;
        let sd = (errors.iter().map(|e| (e - mean) * (e - mean)).sum::<f64>() / (m - 1.0)).sqrt();
        // Neighbouring pixels share photons: the effective sample count is
        // about the number of kernels (area π h² ~ 64 photons) in the region.
        let kernels = (0.625f64 * 0.625) * n as f64 / 64.0;
        assert!(mean.abs() < 4.0 * sd / kernels.sqrt(), "mean relative error {mean}, sd {sd}");
        assert!(sd < 0.2, "noise {sd}");
    }

    /// At the centre of a Gaussian spot the adaptive kernels cancel the
    /// second-order bias a fixed cone of the same radius has (module
    /// docs): the estimate is within a quarter of that fixed-kernel bias
    /// of the true peak, and that bias is large enough to see.
    #[test]
    fn a_gaussian_peak_keeps_only_a_higher_order_bias() {
        let (sigma, n, k) = (0.05f64, 20_000u64, 4000usize);
        let peak = 1.0 / (2.0 * std::f64::consts::PI * sigma * sigma);
        let estimates: Vec<f64> = (0..8)
            .map(|set| {
                let mut map = square(256);
                for i in 0..n {
                    let mut s = Sampler::new(set, 1, i);
                    let [a, b] = s.next_2d();
                    let r = sigma * (-2.0 * (1.0 - a).ln()).sqrt();
                    let phi = 2.0 * std::f64::consts::PI * b;
                    map.deposit(
                        Vec3::new(0.5 + r * phi.cos(), 0.5 + r * phi.sin(), 0.0),
                        Rgb::splat(1.0 / n as f64),
                    );
                }
                map.reconstruct(k);
                map.irradiance(Vec3::new(0.5, 0.5, 0.0)).g / peak
            })
            .collect();
        let mean = estimates.iter().sum::<f64>() / 8.0;
        let sd = (estimates.iter().map(|e| (e - mean) * (e - mean)).sum::<f64>() / 7.0).sqrt();
        // The square holding k photons at the peak: (2h)² peak n = k; a
        // fixed cone's average of the Gaussian over radius h (midpoint rule).
        let h = 0.5 * (k as f64 / (peak * n as f64)).sqrt();
        let steps = 2000;
        let cone: f64 = (0..steps)
            .map(|i| {
                let r = (i as f64 + 0.5) * h / steps as f64;
                (1.0 - r / h) * (-r * r / (2.0 * sigma * sigma)).exp() * r * h / steps as f64
            })
            .sum::<f64>()
            / (h * h / 6.0);
        let second_order = 1.0 - 0.15 * (h / sigma).powi(2);
        assert!(
            cone < 0.97 && (cone - second_order).abs() < 0.01,
            "fixed-kernel bias {cone} vs {second_order}"
        );
        assert!((mean - 1.0).abs() < 0.25 * (1.0 - cone), "{mean} +- {sd}, fixed kernel {cone}");
    }
}
