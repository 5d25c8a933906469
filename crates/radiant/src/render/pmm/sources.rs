//! After the radiosity pass: light source reclassification and "negative
//! light" (Chen et al. 1991, "Light Source Reclassification" and the
//! high-frequency pass).
//!
//! A radiosity patch is a source when its mean radiosity (luminance) is
//! at least `threshold` times the brightest patch's: bright reflectors
//! become sources (a wall lit by a spotlight, the paper's Fig. 8), dim
//! emitters do not. Point and spot lights are always sources. A source's
//! next-event radiance is `L_e` for an emitter and `B_int / π` for a
//! reflector (per element).
//!
//! Negative light removes from every element what the sources delivered
//! to it in the radiosity pass, `ρ_e Σ_g F_{e→g} ΔB_g` (direct and through
//! specular-like surfaces, the extended factors of the shots; `ΔB_g` what
//! g shot) plus the delta lights' shot, leaving in `I_prr` the light of
//! non-sources only: that is the radiosity estimate of the
//! interreflections (Fig. 5b), what was removed the radiosity estimate of
//! the direct light and caustics (Fig. 5a). Both are shown through their
//! per-element values interpolated over the triangles.

use super::prr::ExtendedShooter;
use super::world::World;
use crate::formfactor::FormFactorRow;
use crate::geom::Vec3;
use crate::material::Rgb;
use crate::radiosity::Shooter;
use crate::render::{LightSet, TriangleInfo};
use crate::scene::Emitter;
use rayon::prelude::*;
use std::f64::consts::PI;

/// The sources and the radiosity estimates of the high-frequency pass.
pub(crate) struct Sources {
    /// Next-event and caustic-photon sources.
    pub lights: LightSet,
    /// π L of each element as a source (0 for non-sources), W/m² RGB,
    /// element-major: what next-event estimation covers of its radiosity.
    pub nee_radiosity: Vec<f64>,
    /// Per element, the radiance next-event estimation covers of a
    /// reflector source (`B_int / π`; black for emitters and non-sources):
    /// what a path-traced vertex on it must not count again (GSII).
    pub reflector_nee: Vec<Rgb>,
    /// Per triangle corner radiance of Fig. 5a (removed by negative
    /// light) and Fig. 5b (what stays), W/(m² sr).
    pub direct_prr: Vec<[Rgb; 3]>,
    pub indirect_prr: Vec<[Rgb; 3]>,
    /// The largest excess of the negative light over the reflected
    /// radiosity of an element, relative to the largest reflected
    /// radiosity: zero up to rounding when the negative light removes
    /// exactly what the sources delivered.
    pub excess: f64,
    /// Counts for the summary: reflector and emitter source patches.
    pub reflectors: usize,
    pub emitters: usize,
}

/// Mean display radiosity (luminance) of each radiosity patch.
fn patch_luminance(world: &World, display: &[f64]) -> Vec<f64> {
    let system = &world.system;
    (0..system.patches().patches().len())
        .map(|p| {
            let range = system.elements_of(p);
            let area: f64 = range.clone().map(|e| system.elements().patches()[e].area).sum();
            let sum: f64 = range
                .map(|e| {
                    let b = Rgb::new(display[e * 3], display[e * 3 + 1], display[e * 3 + 2]);
                    system.elements().patches()[e].area * b.luminance()
                })
                .sum();
            sum / area.max(1e-300)
        })
        .collect()
}

impl Sources {
    /// Classifies, and shoots the negative light of the sources with the
    /// factors of `shooter` (the radiosity pass's), from the shots
    /// `shot_total` (per patch, RGB) and the delta lights' irradiance.
    pub fn new(
        world: &World,
        shooter: &ExtendedShooter,
        emitters: &[Emitter],
        display: &[f64],
        shot_total: &[f64],
        delta_irradiance: &[f64],
        threshold: f64,
    ) -> Sources {
        let system = &world.system;
        let lum = patch_luminance(world, display);
        let brightest = lum.iter().copied().fold(0.0, f64::max);
        let is_source: Vec<bool> = lum.iter().map(|&b| b > 0.0 && b >= threshold * brightest).collect();
        let emits = |p: usize| system.emission(p).iter().any(|e| *e > 0.0);
        let elements = system.elements().patches();
        let mut nee_radiosity = vec![0.0; elements.len() * 3];
        for (e, value) in nee_radiosity.chunks_exact_mut(3).enumerate() {
            let p = system.patch_of(e);
            if is_source[p] {
                let b = if emits(p) { system.emission(p) } else { &display[e * 3..e * 3 + 3] };
                value.copy_from_slice(b);
            }
        }
        let reflector_nee = (0..elements.len())
            .map(|e| {
                let p = system.patch_of(e);
                let b = &nee_radiosity[e * 3..e * 3 + 3];
                if emits(p) { Rgb::BLACK } else { Rgb::new(b[0], b[1], b[2]) / PI }
            })
            .collect();
        let negative = negative_light(world, shooter, &is_source, shot_total, delta_irradiance);
        let reflected: Vec<f64> = (0..elements.len() * 3)
            .map(|i| (display[i] - system.emission(system.patch_of(i / 3))[i % 3]).max(0.0))
            .collect();
        let largest = reflected.iter().copied().fold(0.0, f64::max).max(f64::MIN_POSITIVE);
        let excess = reflected.iter().zip(&negative).map(|(r, n)| (n - r) / largest).fold(0.0, f64::max);
        let kept: Vec<f64> = reflected.iter().zip(&negative).map(|(r, n)| ((r - n).max(0.0)) / PI).collect();
        let removed: Vec<f64> =
            reflected.iter().zip(&negative).map(|(r, n)| n.min(*r).max(0.0) / PI).collect();
        let lights = source_lights(world, &nee_radiosity, emitters);
        let reflectors = (0..is_source.len()).filter(|&p| is_source[p] && !emits(p)).count();
        let emitters = (0..is_source.len()).filter(|&p| is_source[p] && emits(p)).count();
        Sources {
            lights,
            nee_radiosity,
            reflector_nee,
            direct_prr: world.corners(&removed),
            indirect_prr: world.corners(&kept),
            excess,
            reflectors,
            emitters,
        }
    }
}

/// `ρ_e (Σ_g F_{e→g} ΔB_g + E_delta,e)` per element and band.
fn negative_light(
    world: &World,
    shooter: &ExtendedShooter,
    is_source: &[bool],
    shot_total: &[f64],
    delta_irradiance: &[f64],
) -> Vec<f64> {
    let system = &world.system;
    let n = system.elements().patches().len();
    let sources: Vec<usize> = (0..is_source.len()).filter(|&p| is_source[p]).collect();
    let rows: Vec<Vec<(usize, f64)>> = sources
        .par_iter()
        .map_init(
            || (shooter.workspace(), FormFactorRow::new(n)),
            |(ws, row), &p| {
                shooter.receiver_factors(system, p, ws, row);
                row.nonzeros().collect()
            },
        )
        .collect();
    let mut negative: Vec<f64> = delta_irradiance.to_vec();
    for (&p, row) in sources.iter().zip(&rows) {
        for &(e, f) in row {
            for b in 0..3 {
                negative[e * 3 + b] += f * shot_total[p * 3 + b];
            }
        }
    }
    for (e, values) in negative.chunks_exact_mut(3).enumerate() {
        values.iter_mut().zip(system.reflectance(e)).for_each(|(v, rho)| *v *= rho);
    }
    negative
}

/// The sources as a light set over the element triangles (emission `π L
/// / π` per element where it is a source) and the delta lights.
fn source_lights(world: &World, nee_radiosity: &[f64], emitters: &[Emitter]) -> LightSet {
    let mut corners: Vec<[Vec3; 3]> = Vec::new();
    let mut info: Vec<TriangleInfo> = Vec::new();
    for (e, x) in world.system.elements().patches().iter().enumerate() {
        let l = Rgb::new(nee_radiosity[e * 3], nee_radiosity[e * 3 + 1], nee_radiosity[e * 3 + 2]) / PI;
        for t in x.polygon.triangles() {
            let k = info.len() as u32;
            corners.push(t);
            info.push(TriangleInfo { emission: l, ..*world.scene.triangle(k) });
        }
    }
    let delta: Vec<Emitter> =
        emitters.iter().filter(|e| !matches!(e, Emitter::Area { .. })).cloned().collect();
    LightSet::new(&corners, &info, &delta)
}
