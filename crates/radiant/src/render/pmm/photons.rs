//! Building the caustic maps: their resolution from the view, and the
//! caustic photons traced from the sources (Chen et al. 1991,
//! "Caustics Reconstruction", steps one and two).
//!
//! Photons leave the sources by power; those whose first hit is
//! specular-like are followed through the specular-like parts (chosen by
//! Russian roulette with probability ρ_h) and deposited, with the flux
//! they carry, at every diffuse-like hit after that: the caustic paths
//! L s+ d. A photon's energy is its flux weight over the number of
//! photons traced.

use super::caustic::{CausticMap, resolution};
use super::prr::follow_specular;
use super::world::World;
use crate::accel::{Ray, RayCaster};
use crate::geom::Vec3;
use crate::material::Rgb;
use crate::render::integrator::path_loop::{spawn, vertex};
use crate::render::{LightSet, Sampler};
use rayon::prelude::*;

/// Photons per parallel chunk.
const CHUNK: u64 = 4096;

/// The smallest eye-ray footprint (world area) on each scene polygon:
/// rays through the pixel centres, followed through delta reflections
/// and refractions (the distance adding up along the chain).
fn footprints(world: &World) -> Vec<Option<f64>> {
    let camera = world.scene.camera();
    let (w, h) = (camera.width(), camera.height());
    let per_row: Vec<Vec<(usize, f64)>> = (0..h)
        .into_par_iter()
        .map(|y| {
            let mut out = Vec::new();
            for x in 0..w {
                let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                // The pixel's solid angle from the neighbouring ray's angle.
                let (d0, d1) = (camera.direction(px, py), camera.direction(px + 1.0, py));
                let angle = d0.angle_between(d1);
                let mut ray = camera.ray(px, py);
                let mut travelled = 0.0;
                for _ in 0..8 {
                    let Some(hit) = world.bvh.intersect(&ray) else { break };
                    travelled += hit.t as f64 * ray.direction.as_dvec3().length();
                    let v = vertex(&world.scene, &ray, hit.t, hit.triangle, [hit.u, hit.v]);
                    if !v.material.is_delta() {
                        let cos = v.wo.z.abs().max(0.05);
                        let side = travelled * angle;
                        out.push((world.polygon_of_element(world.element(hit.triangle)), side * side / cos));
                        break;
                    }
                    let Some(bs) = v.material.sample(v.wo, [0.0, 0.5, 0.5]) else { break };
                    ray = spawn(&world.scene, &v, v.frame.to_world(bs.wi));
                }
            }
            out
        })
        .collect();
    let mut smallest = vec![None; world.polygons.len()];
    for (p, a) in per_row.into_iter().flatten() {
        let s: &mut Option<f64> = &mut smallest[p];
        *s = Some(s.map_or(a, |b: f64| b.min(a)));
    }
    smallest
}

/// The caustic maps of every scene polygon with a diffuse-like part,
/// filled with `photons` photons from `sources` and reconstructed with
/// `neighbours`-photon kernels. `None` for polygons without a map.
pub(crate) fn caustic_maps(
    world: &World,
    sources: &LightSet,
    photons: u64,
    neighbours: usize,
) -> Vec<Option<CausticMap>> {
    let seen = footprints(world);
    let mut maps: Vec<Option<CausticMap>> = world
        .polygons
        .iter()
        .zip(&seen)
        .map(|(p, footprint)| {
            let material = &world.scene.materials()[world.surface_material[p.surface as usize]];
            if material.split().weak.is_black() {
                return None;
            }
            let probe = CausticMap::new(p.polygon.vertices(), p.normal, 1, 1);
            let (lu, lv) = probe.size();
            let (nu, nv) = resolution(lu, lv, *footprint);
            Some(CausticMap::new(p.polygon.vertices(), p.normal, nu, nv))
        })
        .collect();
    if !world.specular || sources.is_empty() || photons == 0 {
        return maps;
    }
    let chunks: Vec<Vec<(usize, Vec3, Rgb)>> = (0..photons.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut hits = Vec::new();
            for i in c * CHUNK..((c + 1) * CHUNK).min(photons) {
                let mut s = Sampler::new(0xca05_71c5, c, i - c * CHUNK);
                let Some(e) = sources.sample_emission(s.next_2d(), s.next_2d()) else { continue };
                let offset = e.normal.map_or(Vec3::ZERO, |n| world.scene.epsilon() * n);
                let ray = Ray::new((e.point + offset).as_vec3(), e.direction.as_vec3());
                let energy = e.weight / photons as f64;
                trace_photon(world, ray, energy, &mut s, &mut hits);
            }
            hits
        })
        .collect();
    for (polygon, p, energy) in chunks.into_iter().flatten() {
        if let Some(map) = &mut maps[polygon] {
            map.deposit(p, energy);
        }
    }
    maps.par_iter_mut().flatten().for_each(|m| m.reconstruct(neighbours));
    maps
}

/// One caustic photon: its deposits (polygon, point, energy).
fn trace_photon(world: &World, ray: Ray, energy: Rgb, s: &mut Sampler, hits: &mut Vec<(usize, Vec3, Rgb)>) {
    follow_specular(world, ray, 1.0, s, &mut |element, p, w| {
        hits.push((world.polygon_of_element(element), p, energy * w));
    });
}

/// The caustic maps as the passes read them: by the triangle hit.
pub(crate) struct CausticLookup<'a> {
    pub world: &'a World,
    pub maps: &'a [Option<CausticMap>],
}

impl CausticLookup<'_> {
    /// The caustic irradiance (W/m²) at point `p` of triangle `triangle`.
    /// Triangles below `offset` have no element (see
    /// [`super::estimators::HighFrequencyPass::offset`]).
    pub fn irradiance(&self, triangle: u32, offset: u32, p: Vec3) -> Rgb {
        let Some(triangle) = triangle.checked_sub(offset) else { return Rgb::BLACK };
        let polygon = self.world.polygon_of_element(self.world.element(triangle));
        self.maps[polygon].as_ref().map_or(Rgb::BLACK, |m| m.irradiance(p))
    }
}
