//! Light sampling for next-event estimation.
//!
//! One light is chosen with probability proportional to its emitted power
//! (area triangles `pi A lum(L_e)`, point lights `4 pi lum(I)`, spot lights
//! `2 pi (1 - (cos_start + cos_total) / 2) lum(I)`, pbrt-v4's estimate);
//! a point is chosen uniformly on a triangle (Turk 1990's square-root
//! parametrisation), and its area density is turned into a solid-angle
//! density `p_A d^2 / cos(theta_l)` for multiple importance sampling.

use super::geometry::TriangleInfo;
use crate::geom::Vec3;
use crate::material::Rgb;
use crate::scene::Emitter;
use std::f64::consts::PI;

#[derive(Clone, Debug)]
enum Light {
    Triangle { corner: Vec3, e1: Vec3, e2: Vec3, normal: Vec3, area: f64, radiance: Rgb },
    Point { position: Vec3, intensity: Rgb },
    Spot { position: Vec3, axis: Vec3, intensity: Rgb, cos_total: f64, cos_start: f64 },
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
}

fn smoothstep(a: f64, b: f64, x: f64) -> f64 {
    if a == b {
        return if x < a { 0.0 } else { 1.0 };
    }
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

impl Light {
    fn power(&self) -> f64 {
        match self {
            Light::Triangle { area, radiance, .. } => PI * area * radiance.luminance(),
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
        let mut owner = Vec::new();
        for (k, (c, i)) in corners.iter().zip(info).enumerate() {
            if !i.emission.is_black() {
                let (e1, e2) = (c[1] - c[0], c[2] - c[0]);
                let area = 0.5 * e1.cross(e2).length();
                lights.push(Light::Triangle {
                    corner: c[0],
                    e1,
                    e2,
                    normal: i.normal,
                    area,
                    radiance: i.emission,
                });
                owner.push(Some(k));
            }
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
            };
            lights.push(light);
            owner.push(None);
        }
        let total: f64 = lights.iter().map(Light::power).sum();
        let mut triangle_probability = vec![0.0; corners.len()];
        let mut cdf = Vec::with_capacity(lights.len());
        let mut acc = 0.0;
        for (l, o) in lights.iter().zip(&owner) {
            let p = if total > 0.0 { l.power() / total } else { 1.0 / lights.len() as f64 };
            acc += p;
            cdf.push(acc);
            if let Some(k) = o {
                triangle_probability[*k] = p;
            }
        }
        if let Some(last) = cdf.last_mut() {
            *last = 1.0;
        }
        LightSet { lights, cdf, triangle_probability }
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
        let k = self.cdf.partition_point(|c| *c <= u[0]).min(self.lights.len().checked_sub(1)?);
        let below = if k == 0 { 0.0 } else { self.cdf[k - 1] };
        let select = self.cdf[k] - below;
        let u0 = ((u[0] - below) / select).clamp(0.0, 1.0);
        match self.lights[k] {
            Light::Triangle { corner, e1, e2, normal, area, radiance } => {
                let su = u0.sqrt();
                let point = corner + (1.0 - u[1]) * su * e1 + u[1] * su * e2;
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
        }
    }

    /// The solid-angle density with which [`LightSet::sample`] would have
    /// chosen the point at distance `distance` on triangle `t`, seen at
    /// cosine `cos_l` from its normal (for MIS of BSDF-sampled hits).
    pub fn pdf_triangle(&self, t: u32, area: f64, distance: f64, cos_l: f64) -> f64 {
        let select = self.triangle_probability.get(t as usize).copied().unwrap_or(0.0);
        if select == 0.0 || cos_l <= 0.0 { 0.0 } else { select * distance * distance / (cos_l * area) }
    }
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
