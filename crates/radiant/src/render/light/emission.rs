//! Emission sampling for light tracing: the start of a light path (a
//! point and direction on a light, with the flux weight it carries),
//! from the same power-proportional choice of light as next-event
//! estimation.
//!
//! Area lights: a uniform point, a cosine-weighted direction
//! (`p_ω = cos θ / π`), weight `L_e cos θ / (p_select p_A p_ω) = π A L_e /
//! p_select`. Point lights: a uniform direction on the sphere, weight
//! `4 π I / p_select`. Spot lights: a uniform direction inside the cone
//! (`p_ω = 1 / (2 π (1 - cos θ_max))`), weight `I falloff(θ) / (p_select
//! p_ω)`. The expected sum of the weights of paths reaching a region is
//! the flux (W) emitted toward it.

use super::{Light, LightSet, smoothstep};
use crate::geom::Vec3;
use crate::material::{Frame, Rgb, cosine_hemisphere, spherical};
use std::f64::consts::PI;

/// The start of a light path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmissionSample {
    pub point: Vec3,
    /// Unit direction of the emitted ray (world).
    pub direction: Vec3,
    /// The light's front normal at the point (area lights).
    pub normal: Option<Vec3>,
    /// Flux weight (W per band; see the module docs).
    pub weight: Rgb,
    /// For area lights `L_e / (p_select p_A)`: the emitted radiance per
    /// area density, to connect the light point itself to a camera.
    pub emitted: Option<Rgb>,
}

impl LightSet {
    /// Samples a light (by power, as [`LightSet::sample`]), a point on it
    /// from `u` and a direction from `v`.
    pub fn sample_emission(&self, u: [f64; 2], v: [f64; 2]) -> Option<EmissionSample> {
        let (k, select, u0) = self.choose(u[0])?;
        match self.lights[k] {
            Light::Area { corner, e1, e2, normal, area, radiance, parallelogram } => {
                let (a, b) = if parallelogram {
                    (u0, u[1])
                } else {
                    let su = u0.sqrt();
                    ((1.0 - u[1]) * su, u[1] * su)
                };
                let direction = Frame::from_z(normal).to_world(cosine_hemisphere(v));
                let emitted = radiance * (area / select);
                Some(EmissionSample {
                    point: corner + a * e1 + b * e2,
                    direction,
                    normal: Some(normal),
                    weight: emitted * PI,
                    emitted: Some(emitted),
                })
            }
            Light::Point { position, intensity } => {
                let direction = spherical(1.0 - 2.0 * v[0], 2.0 * PI * v[1]);
                let weight = intensity * (4.0 * PI / select);
                Some(EmissionSample { point: position, direction, normal: None, weight, emitted: None })
            }
            Light::Spot { position, axis, intensity, cos_total, cos_start } => {
                let cos = 1.0 - v[0] * (1.0 - cos_total);
                let direction = Frame::from_z(axis).to_world(spherical(cos, 2.0 * PI * v[1]));
                let solid_angle = 2.0 * PI * (1.0 - cos_total);
                let weight = intensity * (smoothstep(cos_total, cos_start, cos) * solid_angle / select);
                Some(EmissionSample { point: position, direction, normal: None, weight, emitted: None })
            }
            // Lights at infinity emit no light paths here (light tracing
            // and caustic photons see only the lights in the scene).
            Light::Infinite(_) => None,
        }
    }

    /// Total emitted power (W, luminance) of the lights.
    pub fn total_power(&self) -> f64 {
        self.lights.iter().map(|l| l.power(self.bounds)).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A spot light's weights average to its power (the integral of
    /// `I falloff` over the cone), a point light's to `4 π I`.
    #[test]
    fn weights_average_to_the_emitted_power() {
        use crate::scene::Emitter;
        let spot = Emitter::Spot {
            position: Vec3::ZERO,
            direction: Vec3::Z,
            intensity: Rgb::splat(2.0),
            cone_angle_deg: 40.0,
            falloff_start_deg: 25.0,
        };
        let point = Emitter::Point { position: Vec3::X, intensity: Rgb::splat(3.0) };
        for (e, expected) in [(spot, None), (point, Some(4.0 * PI * 3.0))] {
            let lights = LightSet::new(&[], &[], &[e]);
            let n = 200_000;
            let mut sum = 0.0;
            for i in 0..n {
                let v = [(i as f64 + 0.5) / n as f64, ((i * 7919) % n) as f64 / n as f64];
                sum += lights.sample_emission([0.3, 0.6], v).unwrap().weight.g;
            }
            let expected = expected.unwrap_or(lights.total_power());
            assert!((sum / n as f64 - expected).abs() < 1e-3 * expected, "{} vs {expected}", sum / n as f64);
        }
    }
}
