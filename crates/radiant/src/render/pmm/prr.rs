//! The radiosity pass: interruptible progressive refinement (Chen et al.
//! 1991, "Interruptible PRR") with extended form factors through
//! specular-like surfaces found by ray tracing, as the paper's test scene
//! was solved (hemi-cube factors for the direct diffuse exchange, rays
//! for reflection and refraction).
//!
//! [`ExtendedShooter`] adds to the hemi-cube's F_{e→p} the factor of the
//! paths p → s+ → e: rays leave the shooting patch from uniform points in
//! cosine-distributed directions; a ray whose first hit is specular-like
//! is followed through the specular-like parts (mirror reflection,
//! refraction, glossy lobes) and every later diffuse-like hit receives
//! its weight, so F_{p→e,ext} = (1/N) Σ (throughput of the rays reaching
//! e), and F_{e→p} = F_{p→e} A_p / A_e by reciprocity. A ray's first hit
//! is the hemi-cube's, so it adds nothing there. The rays of a patch are
//! seeded by the patch alone: every shot of p uses the same factors, so
//! "negative light" removes exactly what p delivered.
//!
//! Point and spot lights have no patch: they shoot once, before the
//! patches, to every element centre (a shadow ray, `ΔB_e = ρ_e I cos θ /
//! d²`) and by light rays through the specular-like surfaces.
//!
//! The state after any shot is I_int; shooting on from it reaches I_final
//! (the linearity of transport: the later shots only add).

use super::world::{World, part_weights, point_on, strong_part};
use crate::accel::{Ray, RayCaster};
use crate::formfactor::FormFactorRow;
use crate::formfactor::hemicube::HemicubeOptions;
use crate::material::{Frame, Rgb, cosine_hemisphere};
use crate::progress::Flow;
use crate::radiosity::{
    HemicubeShooter, HemicubeShooterWorkspace, ProgressiveState, RadiosityScene, Shooter,
};
use crate::render::integrator::light::flux_scale;
use crate::render::integrator::path_loop::{spawn, vertex};
use crate::render::{LightSet, Sampler};
use crate::scene::Emitter;
use rayon::prelude::*;

/// Longest specular chain a form-factor or light ray follows.
const MAX_BOUNCES: u32 = 12;

/// Seed of the form-factor rays (fixed: the factors are part of the
/// solution, not of a render's seed).
const RAY_SEED: u64 = 0x5eed_f0f0;

/// The hemi-cube shooter plus ray-traced factors through specular-like
/// surfaces.
pub(crate) struct ExtendedShooter<'w> {
    hemicube: HemicubeShooter<'w>,
    world: &'w World,
    rays: u32,
}

pub(crate) struct ExtendedWorkspace {
    hemicube: HemicubeShooterWorkspace,
}

impl<'w> ExtendedShooter<'w> {
    pub fn new(world: &'w World, hemicube: HemicubeOptions, rays: u32) -> Result<Self, String> {
        let hemicube = HemicubeShooter::new(&world.system, hemicube).map_err(|e| e.to_string())?;
        Ok(ExtendedShooter { hemicube, world, rays: if world.specular { rays } else { 0 } })
    }

    /// F_{p→e} through specular-like surfaces: (element, throughput per
    /// band over the ray count) per ray arriving, the fraction of p's
    /// power.
    fn specular_factors(&self, patch: usize) -> Vec<(usize, Rgb)> {
        let polygon = &self.world.system.patches().patches()[patch];
        let frame = Frame::from_z(polygon.normal);
        let scene = &self.world.scene;
        let mut hits = Vec::new();
        for i in 0..self.rays {
            let mut s = Sampler::new(RAY_SEED, patch as u64, i as u64);
            let p = point_on(polygon.polygon.vertices(), s.next_2d());
            let d = frame.to_world(cosine_hemisphere(s.next_2d()));
            let ray = Ray::new((p + scene.epsilon() * polygon.normal).as_vec3(), d.as_vec3());
            follow_specular(self.world, ray, 1.0 / self.rays as f64, &mut s, &mut |e, _, w| {
                hits.push((e, w))
            });
        }
        hits
    }
}

/// Follows a ray whose energy share is `weight` through specular-like
/// surfaces, calling `deposit(element, point, weight)` at every diffuse-like hit
/// after the first (the first hit is direct, not via a specular
/// surface). The specular-like part is chosen with probability ρ_h
/// (Russian roulette, Chen et al. 1991).
pub(crate) fn follow_specular(
    world: &World,
    ray: Ray,
    weight: f64,
    s: &mut Sampler,
    deposit: &mut dyn FnMut(usize, crate::geom::Vec3, Rgb),
) {
    let scene = &world.scene;
    let (mut ray, mut beta) = (ray, Rgb::splat(weight));
    for bounce in 0..MAX_BOUNCES {
        let Some(hit) = world.bvh.intersect(&ray) else { return };
        let v = vertex(scene, &ray, hit.t, hit.triangle, [hit.u, hit.v]);
        if !v.faces_path() {
            return;
        }
        let (rho_l, rho_h) = part_weights(&v.material);
        if bounce > 0 && rho_l > 0.0 {
            deposit(world.element(hit.triangle), v.p, beta);
        }
        let Some(strong) = strong_part(&v.material) else { return };
        if s.next_1d() >= rho_h.min(1.0) {
            return;
        }
        let Some(bs) = strong.sample(v.wo, s.next_3d()) else { return };
        beta = beta * bs.weight * (flux_scale(&strong, v.wo, bs.wi) / rho_h.min(1.0));
        ray = spawn(scene, &v, v.frame.to_world(bs.wi));
    }
}

impl Shooter for ExtendedShooter<'_> {
    type Workspace = ExtendedWorkspace;

    fn workspace(&self) -> ExtendedWorkspace {
        ExtendedWorkspace { hemicube: self.hemicube.workspace() }
    }

    fn options(&self) -> String {
        format!("{} + {} specular rays per patch", self.hemicube.options(), self.rays)
    }

    fn receiver_factors(
        &self,
        scene: &RadiosityScene,
        patch: usize,
        ws: &mut ExtendedWorkspace,
        received: &mut FormFactorRow,
    ) {
        self.hemicube.receiver_factors(scene, patch, &mut ws.hemicube, received);
        if self.rays == 0 {
            return;
        }
        let a_p = scene.patches().patches()[patch].area;
        let elements = scene.elements().patches();
        for (e, w) in self.specular_factors(patch) {
            // The form factor is per unit of the luminance-averaged
            // throughput (the system has one factor for all bands).
            received.add(e, w.luminance() * a_p / elements[e].area);
        }
    }
}

/// What the point and spot lights deliver to each element in their one
/// shot, W/m² per band (element-major): directly by a shadow ray to the
/// element centre, and through specular-like surfaces by `rays` light
/// rays per light. Returns (direct + specular received radiosity ρ E,
/// before reflection is applied: irradiance), to be multiplied by ρ_e.
pub(crate) fn delta_irradiance(world: &World, emitters: &[Emitter], rays: u32) -> Vec<f64> {
    let elements = world.system.elements().patches();
    let mut irradiance = vec![0.0; elements.len() * 3];
    for (k, e) in emitters.iter().enumerate() {
        if matches!(e, Emitter::Area { .. }) {
            continue;
        }
        let lights = LightSet::new(&[], &[], std::slice::from_ref(e));
        let direct: Vec<Rgb> = elements
            .par_iter()
            .map(|x| {
                let ls = lights.sample(x.centroid + world.scene.epsilon() * x.normal, [0.5, 0.5]);
                let Some(ls) = ls else { return Rgb::BLACK };
                let cos = ls.wi.dot(x.normal);
                let from =
                    Ray::new((x.centroid + world.scene.epsilon() * x.normal).as_vec3(), ls.wi.as_vec3());
                if cos <= 0.0
                    || !crate::render::integrator::path_loop::visible(
                        &world.scene,
                        &world.bvh,
                        &from,
                        ls.point,
                    )
                {
                    return Rgb::BLACK;
                }
                ls.radiance * cos
            })
            .collect();
        for (x, d) in direct.iter().enumerate() {
            for (b, v) in d.to_array().into_iter().enumerate() {
                irradiance[x * 3 + b] += v;
            }
        }
        if !world.specular {
            continue;
        }
        for i in 0..rays {
            let mut s = Sampler::new(RAY_SEED ^ 0xde17a, k as u64, i as u64);
            let Some(es) = lights.sample_emission(s.next_2d(), s.next_2d()) else { continue };
            let ray = Ray::new(es.point.as_vec3(), es.direction.as_vec3());
            let flux = es.weight / rays as f64;
            follow_specular(world, ray, 1.0, &mut s, &mut |x, _, w| {
                for (b, v) in (flux * w).to_array().into_iter().enumerate() {
                    irradiance[x * 3 + b] += v / elements[x].area;
                }
            });
        }
    }
    irradiance
}

/// Adds the delta lights' shot to a fresh state: each element gains
/// `ρ_e E_e` (total and, through its patch, unshot radiosity), and the
/// initial unshot power becomes everything there is to shoot.
pub(crate) fn add_delta_shot(system: &RadiosityScene, state: &mut ProgressiveState, irradiance: &[f64]) {
    let elements = system.elements().patches();
    let patches = system.patches().patches();
    for (e, x) in elements.iter().enumerate() {
        let owner = system.patch_of(e);
        let rho = system.reflectance(e);
        for b in 0..3 {
            let delta = rho[b] * irradiance[e * 3 + b];
            state.radiosity[e * 3 + b] += delta;
            state.unshot[owner * 3 + b] += delta * x.area / patches[owner].area;
        }
    }
    state.initial_unshot_power = patches
        .iter()
        .enumerate()
        .map(|(p, x)| x.area * state.unshot[p * 3..][..3].iter().sum::<f64>())
        .sum();
}

/// Why a shooting stage ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Ended {
    Rule,
    Observer,
    Stopped,
}

/// Shoots from `prr`'s state: at least `floor` shots (an interrupted
/// stage's), exactly `exact` when given, else until the unshot fraction
/// is at most `stop` or `seconds` have passed or `observe` ends it;
/// `shot_total` (per patch and band) gathers what each patch shot.
pub(crate) fn shoot<S: Shooter>(
    prr: &mut crate::radiosity::ProgressiveRefinement<S>,
    rule: (Option<u64>, u64, f64, Option<f64>),
    shot_total: &mut [f64],
    observe: &mut dyn FnMut(&crate::radiosity::ShotReport, &ProgressiveState) -> (Flow, bool),
) -> Ended {
    let (exact, floor, stop, seconds) = rule;
    let start = std::time::Instant::now();
    loop {
        let shots = prr.state().shots;
        match exact {
            Some(n) if shots >= n => return Ended::Rule,
            Some(_) => {}
            None if shots >= floor
                && (prr.unshot_fraction() <= stop
                    || seconds.is_some_and(|t| start.elapsed().as_secs_f64() >= t)) =>
            {
                return Ended::Rule;
            }
            None => {}
        }
        let Some(patch) = prr.next_shooter() else { return Ended::Rule };
        let shot = prr.shoot(patch);
        shot_total[patch * 3..][..3].iter_mut().zip(&shot).for_each(|(t, s)| *t += s);
        let report = crate::radiosity::ShotReport {
            shots: prr.state().shots,
            patch,
            unshot_fraction: prr.unshot_fraction(),
            seconds: start.elapsed().as_secs_f64(),
        };
        match observe(&report, prr.state()) {
            (Flow::Stop, true) => return Ended::Stopped,
            (Flow::Stop, false) if exact.is_none() && report.shots >= floor => return Ended::Observer,
            _ => {}
        }
    }
}
