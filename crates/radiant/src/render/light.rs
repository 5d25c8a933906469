//! Light sampling for next-event estimation.
//!
//! One light is chosen with probability proportional to its emitted power
//! (area triangles `pi A lum(L_e)`, point lights `4 pi lum(I)`, spot lights
//! `2 pi (1 - (cos_start + cos_total) / 2) lum(I)`, pbrt-v4's estimate);
//! a point is chosen uniformly on a triangle (Turk 1990's square-root
//! parametrisation) or, where the two fan triangles of one quadrilateral
//! patch form a parallelogram, on the parallelogram (`a + u e1 + v e2`:
//! the unit square's stratification carried over undistorted, and no
//! square root); its area density is turned into a solid-angle density
//! `p_A d^2 / cos(theta_l)` for multiple importance sampling.

use super::environment::{Bounds, Infinite};
mod emission;

pub use emission::EmissionSample;

use super::geometry::TriangleInfo;
use crate::geom::Vec3;
use crate::material::Rgb;
use crate::scene::Emitter;
use std::f64::consts::PI;

#[derive(Clone, Debug)]
enum Light {
    /// The triangle `corner + (e1, e2)`, or the parallelogram they span.
    Area {
        corner: Vec3,
        e1: Vec3,
        e2: Vec3,
        normal: Vec3,
        area: f64,
        radiance: Rgb,
        parallelogram: bool,
    },
    Point {
        position: Vec3,
        intensity: Rgb,
    },
    Spot {
        position: Vec3,
        axis: Vec3,
        intensity: Rgb,
        cos_total: f64,
        cos_start: f64,
    },
    /// A light at infinity (environment or directional).
    Infinite(Infinite),
}

/// Light arriving at a shading point from a sampled light point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit direction from the shading point to the light point (world).
    pub wi: Vec3,
    /// The light point.
    pub point: Vec3,
    pub distance: f64,
    /// Incident radiance (area lights) or `I / d^2` (point and spot lights).
    pub radiance: Rgb,
    /// Solid-angle density (area lights) or the selection probability
    /// (point and spot lights, `delta`).
    pub pdf: f64,
    pub delta: bool,
}

/// All lights of a scene with their selection distribution.
#[derive(Clone, Debug, Default)]
pub struct LightSet {
    lights: Vec<Light>,
    /// Cumulative selection probabilities; the last is 1.
    cdf: Vec<f64>,
    /// Selection probability of each triangle as a light (0 if it emits not).
    triangle_probability: Vec<f64>,
    /// The lights at infinity that rays leaving the scene see, with their
    /// selection probabilities.
    environment: Vec<(usize, f64)>,
    bounds: Bounds,
}

fn smoothstep(a: f64, b: f64, x: f64) -> f64 {
    if a == b {
        return if x < a { 0.0 } else { 1.0 };
    }
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

impl Light {
    /// Emitting area (zero for point and spot lights).
    fn area(&self) -> f64 {
        if let Light::Area { area, .. } = self { *area } else { 0.0 }
    }

    fn power(&self, bounds: Bounds) -> f64 {
        match self {
            Light::Infinite(i) => i.power(bounds),
            Light::Area { area, radiance, .. } => PI * area * radiance.luminance(),
            Light::Point { intensity, .. } => 4.0 * PI * intensity.luminance(),
            Light::Spot { intensity, cos_total, cos_start, .. } => {
                2.0 * PI * (1.0 - 0.5 * (cos_start + cos_total)) * intensity.luminance()
            }
        }
    }
}

impl LightSet {
    /// Lights from emissive triangles (`corners[k]`, `info[k]`) and the
    /// point and spot emitters.
    pub(crate) fn new(corners: &[[Vec3; 3]], info: &[TriangleInfo], emitters: &[Emitter]) -> LightSet {
        let mut lights = Vec::new();
        // The triangles `k..k + n` each light covers (none for point lights).
        let mut owner = Vec::new();
        let mut k = 0;
        while k < corners.len() {
            let (c, i) = (&corners[k], &info[k]);
            let pair = (k + 1 < corners.len()
                && info[k + 1] == TriangleInfo { area: info[k + 1].area, ..*i })
            .then(|| parallelogram(c, &corners[k + 1]))
            .flatten();
            let n = if pair.is_some() { 2 } else { 1 };
            if !i.emission.is_black() {
                let (corner, e1, e2) = pair.unwrap_or((c[0], c[1] - c[0], c[2] - c[0]));
                let area = e1.cross(e2).length() * if pair.is_some() { 1.0 } else { 0.5 };
                let (normal, radiance, parallelogram) = (i.normal, i.emission, pair.is_some());
                lights.push(Light::Area { corner, e1, e2, normal, area, radiance, parallelogram });
                owner.push(k..k + n);
            }
            k += n;
        }
        for e in emitters {
            let light = match *e {
                Emitter::Point { position, intensity } => Light::Point { position, intensity },
                Emitter::Spot { position, direction, intensity, cone_angle_deg, falloff_start_deg } => {
                    Light::Spot {
                        position,
                        axis: direction.normalize(),
                        intensity,
                        cos_total: cone_angle_deg.to_radians().cos(),
                        cos_start: falloff_start_deg.to_radians().cos(),
                    }
                }
                Emitter::Area { .. } => continue,
                _ => match Infinite::of(e) {
                    Some(i) => Light::Infinite(i),
                    None => continue,
                },
            };
            lights.push(light);
            owner.push(0..0);
        }
        let bounds = bounding_sphere(corners);
        let total: f64 = lights.iter().map(|l| l.power(bounds)).sum();
        let mut triangle_probability = vec![0.0; corners.len()];
        let mut cdf = Vec::with_capacity(lights.len());
        let mut acc = 0.0;
        for (l, o) in lights.iter().zip(&owner) {
            let p = if total > 0.0 { l.power(bounds) / total } else { 1.0 / lights.len() as f64 };
            acc += p;
            cdf.push(acc);
            // Each triangle's share of its light's choice, by area, so that
            // `pdf_triangle` gives the light's own density `p / A_light`.
            for k in o.clone() {
                triangle_probability[k] = p * info[k].area / l.area();
            }
        }
        if let Some(last) = cdf.last_mut() {
            *last = 1.0;
        }
        let environment = (lights.iter().enumerate())
            .filter(|(_, l)| matches!(l, Light::Infinite(i) if !matches!(i, Infinite::Directional { .. })))
            .map(|(k, _)| (k, cdf[k] - if k == 0 { 0.0 } else { cdf[k - 1] }))
            .collect();
        LightSet { lights, cdf, triangle_probability, environment, bounds }
    }

    pub fn is_empty(&self) -> bool {
        self.lights.is_empty()
    }

    /// Samples a light for the shading point `p` from one 2D point `u`.
    /// The light is chosen by `u[0]`, which is then rescaled to [0, 1)
    /// within the chosen light's interval of the CDF (pbrt-v4's sample
    /// remapping), so the point on the light keeps the stratification of
    /// `u` across the lights (both triangles of a quad light, for one).
    pub fn sample(&self, p: Vec3, u: [f64; 2]) -> Option<LightSample> {
        let (k, select, u0) = self.choose(u[0])?;
        match self.lights[k] {
            Light::Area { corner, e1, e2, normal, area, radiance, parallelogram } => {
                let (a, b) = if parallelogram {
                    (u0, u[1])
                } else {
                    let su = u0.sqrt();
                    ((1.0 - u[1]) * su, u[1] * su)
                };
                let point = corner + a * e1 + b * e2;
                let d = point - p;
                let distance = d.length();
                let wi = d / distance;
                let cos_l = -wi.dot(normal);
                if cos_l <= 0.0 || distance == 0.0 {
                    return None;
                }
                let pdf = select * distance * distance / (cos_l * area);
                Some(LightSample { wi, point, distance, radiance, pdf, delta: false })
            }
            Light::Point { position, intensity } => Some(delta_sample(p, position, intensity, select)),
            Light::Spot { position, axis, intensity, cos_total, cos_start } => {
                let s = delta_sample(p, position, intensity, select);
                let falloff = smoothstep(cos_total, cos_start, (-s.wi).dot(axis));
                (falloff > 0.0).then_some(LightSample { radiance: s.radiance * falloff, ..s })
            }
            Light::Infinite(ref i) => i.sample(p, [u0, u[1]], select, self.bounds),
        }
    }

    /// Radiance arriving from direction `d` (world, unit) on a ray that
    /// leaves the scene: the sum of the environment lights.
    pub fn environment_radiance(&self, d: Vec3) -> Rgb {
        self.environment.iter().fold(Rgb::BLACK, |acc, &(k, _)| match &self.lights[k] {
            Light::Infinite(i) => acc + i.radiance(d),
            _ => acc,
        })
    }

    /// The solid-angle density with which [`LightSet::sample`] would have
    /// chosen direction `d` on an environment light (for MIS of
    /// BSDF-sampled rays that leave the scene).
    pub fn pdf_environment(&self, d: Vec3) -> f64 {
        self.environment.iter().fold(0.0, |acc, &(k, select)| match &self.lights[k] {
            Light::Infinite(i) => acc + select * i.pdf(d),
            _ => acc,
        })
    }

    /// The light `u0` chooses, its selection probability and `u0`
    /// rescaled to [0, 1) within its interval of the CDF.
    fn choose(&self, u0: f64) -> Option<(usize, f64, f64)> {
        let k = self.cdf.partition_point(|c| *c <= u0).min(self.lights.len().checked_sub(1)?);
        let below = if k == 0 { 0.0 } else { self.cdf[k - 1] };
        let select = self.cdf[k] - below;
        Some((k, select, ((u0 - below) / select).clamp(0.0, 1.0)))
    }

    /// The solid-angle density with which [`LightSet::sample`] would have
    /// chosen the point at distance `distance` on triangle `t`, seen at
    /// cosine `cos_l` from its normal (for MIS of BSDF-sampled hits).
    pub fn pdf_triangle(&self, t: u32, area: f64, distance: f64, cos_l: f64) -> f64 {
        let select = self.triangle_probability.get(t as usize).copied().unwrap_or(0.0);
        if select == 0.0 || cos_l <= 0.0 { 0.0 } else { select * distance * distance / (cos_l * area) }
    }
}

/// The sphere around the triangles' bounding box.
fn bounding_sphere(corners: &[[Vec3; 3]]) -> Bounds {
    let (mut lo, mut hi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
    for v in corners.iter().flatten() {
        (lo, hi) = (lo.min(*v), hi.max(*v));
    }
    if corners.is_empty() {
        return Bounds::default();
    }
    Bounds { centre: 0.5 * (lo + hi), radius: 0.5 * lo.distance(hi) }
}

/// The parallelogram `(corner, e1, e2)` that fan triangles `t = (a, b, c)`
/// and `s = (a, c, d)` of one quadrilateral make when `a + c = b + d`
/// (to 1e-9 of the diagonal, far below `f32` rounding of the rays).
fn parallelogram(t: &[Vec3; 3], s: &[Vec3; 3]) -> Option<(Vec3, Vec3, Vec3)> {
    let ([a, b, c], d) = (*t, s[2]);
    let fan = s[0] == a && s[1] == c;
    (fan && (a + c - b - d).length() <= 1e-9 * (c - a).length()).then_some((a, b - a, d - a))
}

fn delta_sample(p: Vec3, position: Vec3, intensity: Rgb, select: f64) -> LightSample {
    let d = position - p;
    let distance = d.length();
    LightSample {
        wi: d / distance,
        point: position,
        distance,
        radiance: intensity / (distance * distance),
        pdf: select,
        delta: true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::SurfaceId;

    fn info(patch: u32, corners: &[Vec3; 3]) -> TriangleInfo {
        let normal = -Vec3::Z;
        let frame = crate::material::Frame::from_z(normal);
        let area = 0.5 * (corners[1] - corners[0]).cross(corners[2] - corners[0]).length();
        TriangleInfo {
            patch,
            surface: 0 as SurfaceId,
            normal,
            frame,
            material: 0,
            emission: Rgb::WHITE,
            area,
        }
    }

    /// A light of two triangles (areas 1 and 3, so chosen 1/4 and 3/4 of
    /// the time) sampled on a stratified n x n grid of 2D points: the
    /// remapped choice keeps the points uniform over the whole light, so
    /// the counts per triangle and the mean point are those of the area,
    /// up to the grid's O(1/n) discretisation, and every pdf is
    /// `select d^2 / (cos A)` with the same `select` the MIS lookup uses.
    #[test]
    fn remapped_choice_keeps_the_light_points_uniform() {
        let down = -Vec3::Z;
        // Two patches: trapezoid (0,0)-(2,0)-(6,1)-(0,1) at z = 1 facing down, cut by
        // x + 2 y = 2 into triangles of areas 1 and 3.
        let corners = [
            [Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 1.0, 1.0), Vec3::new(2.0, 0.0, 1.0)],
            [Vec3::new(2.0, 0.0, 1.0), Vec3::new(0.0, 1.0, 1.0), Vec3::new(6.0, 1.0, 1.0)],
        ];
        let lights = LightSet::new(&corners, &[info(0, &corners[0]), info(1, &corners[1])], &[]);
        let n = 64;
        let (mut first, mut mean) = (0usize, Vec3::ZERO);
        for i in 0..n {
            for j in 0..n {
                let u = [(i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64];
                let s = lights.sample(Vec3::new(1.0, 0.5, 0.0), u).unwrap();
                first += usize::from(s.point.x + 2.0 * s.point.y < 2.0);
                mean += s.point / (n * n) as f64;
                let t = if s.point.x + 2.0 * s.point.y < 2.0 { 0 } else { 1 };
                let area = if t == 0 { 1.0 } else { 3.0 };
                let expected = lights.pdf_triangle(t, area, s.distance, -s.wi.dot(down));
                assert!((s.pdf - expected).abs() < 1e-12 * expected);
            }
        }
        assert_eq!(first, n * n / 4);
        // The area centroid ((1 (2/3, 1/3) + 3 (8/3, 2/3)) / 4 = (13/6, 7/12)):
        // the grid's midpoint rule misses it by O(1/n).
        assert!((mean - Vec3::new(13.0 / 6.0, 7.0 / 12.0, 1.0)).length() < 1.0 / n as f64, "{mean}");
    }

    /// The two fan triangles of a square patch are one parallelogram light:
    /// a grid of 2D points lands on the same grid on the light (the
    /// identity map), and the MIS density of either triangle is the
    /// sample's `d^2 / (cos A)` with the square's area.
    #[test]
    fn a_quad_patch_is_sampled_as_one_parallelogram() {
        let v = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)].map(|(x, y)| Vec3::new(x, y, 1.0));
        let corners = [[v[0], v[1], v[2]], [v[0], v[2], v[3]]];
        let lights = LightSet::new(&corners, &[info(7, &corners[0]), info(7, &corners[1])], &[]);
        for u in [[0.1, 0.2], [0.7, 0.3], [0.45, 0.95]] {
            let s = lights.sample(Vec3::new(0.5, 1.5, 0.0), u).unwrap();
            assert!((s.point - Vec3::new(2.0 * u[0], 2.0 * u[1], 1.0)).length() < 1e-12);
            let expected = s.distance * s.distance / (-s.wi.dot(-Vec3::Z) * 4.0);
            assert!((s.pdf - expected).abs() < 1e-12 * expected);
            for t in 0..2 {
                let mis = lights.pdf_triangle(t, 2.0, s.distance, -s.wi.dot(-Vec3::Z));
                assert!((mis - expected).abs() < 1e-12 * expected);
            }
        }
        // A non-parallelogram quad (a kite) stays two triangle lights.
        let kite = [[v[0], v[1], Vec3::new(3.0, 3.0, 1.0)], [v[0], Vec3::new(3.0, 3.0, 1.0), v[3]]];
        let lights = LightSet::new(&kite, &[info(7, &kite[0]), info(7, &kite[1])], &[]);
        assert_eq!(lights.lights.len(), 2);
    }
}
