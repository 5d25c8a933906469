//! Light from infinitely far away: a uniform environment, an
//! equirectangular environment map, and parallel (directional) light.
//!
//! The map follows Mitsuba 3's `envmap` conventions, so that one file
//! lights a scene the same way in both: in map space, `y` is up and the
//! direction `d` has texture coordinates
//! `u = atan2(d_x, -d_z) / (2 pi)` (wrapped to `[0, 1)`),
//! `v = acos(d_y) / pi`; the image is interpolated bilinearly, periodic
//! in `u` with texel centres at `u = (i + 1/2) / width`, and with its first
//! and last rows at the poles (`v = j / (height - 1)`).
//!
//! Sampling (pbrt-v4 section 12.5.2): a piecewise-constant density over the
//! cells between texel centres, each weighted by the largest luminance of
//! its four corners times `sin(theta)` at its centre, turned into a
//! solid-angle density by the Jacobian `dw = 2 pi^2 sin(theta) du dv`.

use super::distribution::Distribution2d;
use super::light::LightSample;
use crate::geom::Vec3;
use crate::material::{Bitmap, Rgb, Wrap};
use crate::scene::Emitter;
use glam::DMat3;
use std::f64::consts::PI;
use std::sync::Arc;

/// An equirectangular map of incident radiance, as a scene describes it.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentMap {
    bitmap: Arc<Bitmap>,
    /// Multiplies every texel (radiance in W/(m^2 sr) per band).
    scale: f64,
    world_from_map: DMat3,
}

impl EnvironmentMap {
    /// A map rotated into the world by `world_from_map` (a rotation, to
    /// 1e-4) and scaled by `scale >= 0`.
    pub fn new(bitmap: Arc<Bitmap>, scale: f64, world_from_map: DMat3) -> Result<EnvironmentMap, String> {
        if !(scale >= 0.0 && scale.is_finite()) {
            return Err(format!("the environment's scale must be finite and >= 0, got {scale}"));
        }
        let m = world_from_map;
        let orthonormal =
            (m.transpose() * m - DMat3::IDENTITY).to_cols_array().iter().all(|x| x.abs() < 1e-4);
        if !orthonormal || m.determinant() < 0.0 {
            return Err("the environment's transform must be a rotation (no scale, shear or mirror)".into());
        }
        if bitmap.height() < 2 {
            return Err(format!("{}: an environment map needs at least 2 rows", bitmap.name()));
        }
        Ok(EnvironmentMap { bitmap, scale, world_from_map })
    }

    pub fn bitmap(&self) -> &Bitmap {
        &self.bitmap
    }

    pub fn scale(&self) -> f64 {
        self.scale
    }

    pub fn world_from_map(&self) -> DMat3 {
        self.world_from_map
    }

    /// Texture coordinates of the world direction `d` (unit length).
    pub fn uv(&self, d: Vec3) -> [f64; 2] {
        let m = self.world_from_map.transpose() * d;
        let u = (m.x.atan2(-m.z) / (2.0 * PI)).rem_euclid(1.0);
        [u, m.y.clamp(-1.0, 1.0).acos() / PI]
    }

    /// The world direction at texture coordinates `uv`.
    pub fn direction(&self, uv: [f64; 2]) -> Vec3 {
        let (theta, phi) = (uv[1] * PI, uv[0] * 2.0 * PI);
        let (s, c) = theta.sin_cos();
        self.world_from_map * Vec3::new(phi.sin() * s, c, -phi.cos() * s)
    }

    /// Radiance arriving from direction `d` (pointing away from the scene).
    pub fn radiance(&self, d: Vec3) -> Rgb {
        self.radiance_uv(self.uv(d))
    }

    fn radiance_uv(&self, uv: [f64; 2]) -> Rgb {
        let (w, h) = (self.bitmap.width(), self.bitmap.height());
        let x = uv[0] * w as f64 - 0.5;
        let y = (uv[1] * (h - 1) as f64).clamp(0.0, (h - 1) as f64);
        let (x0, y0) = (x.floor(), y.floor().min((h - 2) as f64));
        let (fx, fy) = (x - x0, y - y0);
        let (i, j) = (x0 as i64, y0 as i64);
        let b = &self.bitmap;
        let row = |j| b.texel(i, j, Wrap::Repeat) * (1.0 - fx) + b.texel(i + 1, j, Wrap::Repeat) * fx;
        (row(j) * (1.0 - fy) + row(j + 1) * fy) * self.scale
    }
}

/// An environment map ready to be sampled.
#[derive(Clone, Debug)]
pub(crate) struct SampledEnvironment {
    map: EnvironmentMap,
    distribution: Distribution2d,
    /// Mean radiance over the sphere's directions (for light selection).
    mean_luminance: f64,
}

impl SampledEnvironment {
    pub(crate) fn new(map: EnvironmentMap) -> SampledEnvironment {
        let (w, h) = (map.bitmap.width(), map.bitmap.height());
        let lum = |i: usize, j: usize| map.bitmap.texel(i as i64, j as i64, Wrap::Repeat).luminance();
        let mut weights = Vec::with_capacity(w * (h - 1));
        let mut mean = 0.0;
        for j in 0..h - 1 {
            let sin = ((j as f64 + 0.5) / (h - 1) as f64 * PI).sin();
            for i in 0..w {
                let corners = [lum(i, j), lum(i + 1, j), lum(i, j + 1), lum(i + 1, j + 1)];
                weights.push(corners.into_iter().fold(0.0, f64::max).max(0.0) * sin);
                mean += corners.iter().sum::<f64>() / 4.0 * sin;
            }
        }
        // Mean over directions: sum of L sin(theta) du dv / (integral of sin dv = 2/pi).
        let mean_luminance = mean / (w * (h - 1)) as f64 * PI / 2.0 * map.scale;
        SampledEnvironment { distribution: Distribution2d::new(&weights, w), map, mean_luminance }
    }

    pub(crate) fn radiance(&self, d: Vec3) -> Rgb {
        self.map.radiance(d)
    }

    pub(crate) fn mean_luminance(&self) -> f64 {
        self.mean_luminance
    }

    /// Distribution coordinates `(s, t)` to texture coordinates.
    fn uv_of(&self, st: [f64; 2]) -> [f64; 2] {
        [(st[0] + 0.5 / self.map.bitmap.width() as f64).rem_euclid(1.0), st[1]]
    }

    /// A direction, its radiance and its solid-angle density.
    pub(crate) fn sample(&self, u: [f64; 2]) -> Option<(Vec3, Rgb, f64)> {
        let (st, pdf_st) = self.distribution.sample(u);
        let uv = self.uv_of(st);
        let sin = (uv[1] * PI).sin();
        if pdf_st <= 0.0 || sin <= 0.0 {
            return None;
        }
        let d = self.map.direction(uv);
        Some((d, self.map.radiance_uv(uv), pdf_st / (2.0 * PI * PI * sin)))
    }

    /// The solid-angle density of [`SampledEnvironment::sample`] at `d`.
    pub(crate) fn pdf(&self, d: Vec3) -> f64 {
        let uv = self.map.uv(d);
        let sin = (uv[1] * PI).sin();
        if sin <= 0.0 {
            return 0.0;
        }
        let s = (uv[0] - 0.5 / self.map.bitmap.width() as f64).rem_euclid(1.0);
        self.distribution.pdf([s, uv[1]]) / (2.0 * PI * PI * sin)
    }
}

/// A light at infinity as the light sampler sees it.
#[derive(Clone, Debug)]
pub(crate) enum Infinite {
    /// Uniform radiance from every direction.
    Constant(Rgb),
    Map(Box<SampledEnvironment>),
    /// Parallel light of irradiance `irradiance` arriving from `towards`
    /// (unit vector from the scene to the light).
    Directional {
        towards: Vec3,
        irradiance: Rgb,
    },
}

/// The sphere bounding the scene: where samples of lights at infinity are
/// placed beyond.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Bounds {
    pub centre: Vec3,
    pub radius: f64,
}

impl Infinite {
    /// The light of an [`Emitter`] at infinity, if it is one.
    pub(crate) fn of(e: &Emitter) -> Option<Infinite> {
        match e {
            Emitter::Constant { radiance } => Some(Infinite::Constant(*radiance)),
            Emitter::Environment { map } => {
                Some(Infinite::Map(Box::new(SampledEnvironment::new(map.clone()))))
            }
            Emitter::Directional { direction, irradiance } => {
                Some(Infinite::Directional { towards: -direction.normalize(), irradiance: *irradiance })
            }
            _ => None,
        }
    }

    /// Power estimate for light selection: the flux through the bounding
    /// sphere's cross-section (pbrt-v4's `Phi` of infinite lights,
    /// `4 pi^2 r^2 L` and `pi r^2 E`).
    pub(crate) fn power(&self, bounds: Bounds) -> f64 {
        let disk = PI * bounds.radius * bounds.radius;
        match self {
            Infinite::Constant(l) => 4.0 * PI * disk * l.luminance(),
            Infinite::Map(m) => 4.0 * PI * disk * m.mean_luminance(),
            Infinite::Directional { irradiance, .. } => disk * irradiance.luminance(),
        }
    }

    /// Radiance arriving along `-d` (from direction `d`) on a ray that
    /// leaves the scene; the directional light is never hit.
    pub(crate) fn radiance(&self, d: Vec3) -> Rgb {
        match self {
            Infinite::Constant(l) => *l,
            Infinite::Map(m) => m.radiance(d),
            Infinite::Directional { .. } => Rgb::BLACK,
        }
    }

    /// The solid-angle density with which `sample` picks direction `d`.
    pub(crate) fn pdf(&self, d: Vec3) -> f64 {
        match self {
            Infinite::Constant(_) => 1.0 / (4.0 * PI),
            Infinite::Map(m) => m.pdf(d),
            Infinite::Directional { .. } => 0.0,
        }
    }

    /// A light sample seen from `p`, chosen with probability `select`; its
    /// point lies beyond the bounding sphere.
    pub(crate) fn sample(&self, p: Vec3, u: [f64; 2], select: f64, bounds: Bounds) -> Option<LightSample> {
        let (wi, radiance, pdf, delta) = match self {
            Infinite::Constant(l) => (uniform_sphere(u), *l, 1.0 / (4.0 * PI), false),
            Infinite::Map(m) => {
                let (d, l, pdf) = m.sample(u)?;
                (d, l, pdf, false)
            }
            Infinite::Directional { towards, irradiance } => (*towards, *irradiance, 1.0, true),
        };
        let distance = 2.0 * (bounds.radius + p.distance(bounds.centre)).max(1e-3);
        let point = p + wi * distance;
        Some(LightSample { wi, point, distance, radiance, pdf: select * pdf, delta })
    }
}

/// A uniform direction on the unit sphere; density `1 / (4 pi)`.
pub(crate) fn uniform_sphere(u: [f64; 2]) -> Vec3 {
    let z = 1.0 - 2.0 * u[0];
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * u[1];
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 16 x 9 map whose texels vary strongly (a bright spot).
    fn map() -> EnvironmentMap {
        let (w, h) = (16, 9);
        let texels = (0..w * h)
            .map(|k| {
                let (i, j) = (k % w, k / w);
                let spot = if (i, j) == (5, 3) { 40.0 } else { 0.0 };
                Rgb::new(0.2 + spot + i as f64 * 0.05, 0.1 + j as f64 * 0.1, 0.3 + spot)
            })
            .collect();
        let bitmap = Arc::new(Bitmap::new(w, h, texels, "test").unwrap());
        let rotation = DMat3::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
        EnvironmentMap::new(bitmap, 2.0, rotation).unwrap()
    }

    #[test]
    fn directions_and_texture_coordinates_invert() {
        let m = map();
        for uv in [[0.1, 0.2], [0.73, 0.5], [0.999, 0.9]] {
            let back = m.uv(m.direction(uv));
            assert!((back[0] - uv[0]).abs() < 1e-12 && (back[1] - uv[1]).abs() < 1e-12, "{uv:?} {back:?}");
        }
        // Map-space +y is the top row (v = 0); the centre column looks down -z.
        let flat = EnvironmentMap::new(m.bitmap.clone(), 1.0, DMat3::IDENTITY).unwrap();
        assert!(flat.uv(Vec3::Y)[1] < 1e-12);
        assert!((flat.uv(-Vec3::Z)[0]).abs() < 1e-12 && (flat.uv(Vec3::X)[0] - 0.25).abs() < 1e-12);
        let pole = flat.bitmap.texel(0, 0, Wrap::Repeat) * 0.5 + flat.bitmap.texel(-1, 0, Wrap::Repeat) * 0.5;
        assert!((flat.radiance(Vec3::Y) - pole).max_component().abs() < 1e-12);
    }

    /// The sampling density integrates to one over the sphere and agrees
    /// with the density of the samples it draws; and the estimator
    /// `L / pdf` of the irradiance-like integral `int L dw` agrees with a
    /// uniform-sphere estimate.
    #[test]
    fn sampling_density_is_normalised_and_unbiased() {
        let env = SampledEnvironment::new(map());
        let n = 400;
        let (mut total, mut uniform) = (0.0, Rgb::BLACK);
        for a in 0..n {
            for b in 0..n {
                let d = uniform_sphere([(a as f64 + 0.5) / n as f64, (b as f64 + 0.5) / n as f64]);
                total += env.pdf(d) * 4.0 * PI;
                uniform += env.radiance(d) * 4.0 * PI;
            }
        }
        let cells = (n * n) as f64;
        assert!((total / cells - 1.0).abs() < 2e-3, "{}", total / cells);
        let mut sampled = Rgb::BLACK;
        for a in 0..n {
            for b in 0..n {
                let u = [(a as f64 + 0.5) / n as f64, (b as f64 + 0.5) / n as f64];
                let (d, l, pdf) = env.sample(u).unwrap();
                assert!((pdf - env.pdf(d)).abs() <= 1e-6 * pdf, "{pdf} vs {}", env.pdf(d));
                assert!((l - env.radiance(d)).map(f64::abs).max_component() < 1e-9 * l.max_component());
                sampled += l / pdf;
            }
        }
        let (sampled, uniform) = (sampled / cells, uniform / cells);
        assert!((sampled - uniform).map(f64::abs).max_component() < 5e-3 * uniform.max_component());
        let mean = uniform.luminance() / (4.0 * PI);
        assert!((env.mean_luminance() - mean).abs() < 0.02 * mean, "{} vs {mean}", env.mean_luminance());
    }

    #[test]
    fn a_scaled_transform_is_refused() {
        let m = map();
        assert!(EnvironmentMap::new(m.bitmap.clone(), 1.0, DMat3::from_diagonal(Vec3::splat(2.0))).is_err());
        assert!(EnvironmentMap::new(m.bitmap.clone(), -1.0, DMat3::IDENTITY).is_err());
    }
}
