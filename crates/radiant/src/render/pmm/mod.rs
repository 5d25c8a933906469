//! The progressive multi-pass method (Chen, Rushmeier, Miller & Turner
//! 1991, "A progressive multi-pass method for global illumination"): a
//! [`Technique`] of three passes shown to the user as they run.
//!
//! 1. Radiosity: interruptible progressive refinement with extended form
//!    factors through specular-like surfaces ([`prr`]), stopped by
//!    [`PrrStop`] (unshot fraction or time) or by the user; its image
//!    (I_int through the camera, specular-like surfaces ray traced) is
//!    displayed at once.
//! 2. High frequency: light source reclassification and negative light
//!    ([`sources`]), caustic maps by light ray tracing with adaptive-kernel
//!    reconstruction ([`caustic`], [`photons`]), then per-pixel trials of
//!    direct light, caustics and highlights until the standard error over
//!    the displayed radiance is below the accuracy ([`estimators`]).
//! 3. Low frequency: the radiosity solution continued to I_final (the
//!    linearity argument: the image is the I_int-based one plus the
//!    (I_final - I_int) part, which only the sources' lookups see), then
//!    path tracing whose second diffuse-like vertex takes I_prr, trial by
//!    trial until converged.
//!
//! The film's layers are the component images of the paper's Fig. 5:
//! `direct_prr` (5a), `indirect_prr` (5b), `direct` (5c), `caustic` (5d),
//! `indirect` (5e), with `emission` (lights and highlights seen from the
//! eye), `radiosity` (the first pass's image, Fig. 3a) and `hf` (the high
//! frequency trials' sum, whose statistics decide convergence). The
//! displayed image I_disp = I_approx + I_true is developed from them:
//! `radiosity` until a pixel has high-frequency trials, then `emission +
//! direct + caustic + indirect_prr`, `indirect_prr` giving way to
//! `indirect` once the low-frequency pass reaches the pixel.
//!
//! Deviations from the paper: the high-frequency trials sample all
//! sources at once (by power) rather than source by source, and the
//! negative light and caustic maps of all sources are made before the
//! first trial; trials are grouped in waves of every unconverged pixel
//! (the paper's "passes of one trial per unconverged pixel").

mod caustic;
pub(crate) mod estimators;
mod given;
pub(crate) mod photons;
mod prr;
pub(crate) mod sources;
pub(crate) mod world;

pub use caustic::{CausticMap, MAX_RESOLUTION, MIN_RESOLUTION};
pub use given::{GivenRadiosity, render_with_radiosity};

use super::film::{FilmLayout, LayerKind, Term};
use super::integrator::path_loop::{Limits, walk};
use super::integrator::technique::{PassPlan, Prepared, Replay, Stage, StageFlow, Technique};
use super::integrator::{Adaptive, Budget, RenderError, radiosity_key};
use crate::accel::Ray;
use crate::material::Rgb;
use crate::progress::Flow;
use crate::radiosity::{ProgressiveRefinement, ProgressiveState, RadiositySettings};
use crate::render::Sampler;
use crate::scene::Scene;
use estimators::{HighFrequency, HighFrequencyPass, LowFrequency, LowFrequencyPass, RadiosityView};
use photons::CausticLookup;
use prr::{Ended, ExtendedShooter};
use sources::Sources;
use std::f64::consts::PI;
use world::World;

/// Film layers of the method (see the module docs).
pub const RADIOSITY: &str = "radiosity";
pub const HIGH_FREQUENCY: &str = "hf";
pub const EMISSION: &str = "emission";
pub const DIRECT: &str = "direct";
pub const CAUSTIC: &str = "caustic";
pub const DIRECT_PRR: &str = "direct_prr";
pub const INDIRECT_PRR: &str = "indirect_prr";
pub const INDIRECT: &str = "indirect";
/// Every layer, in the film's (and the EXR's) order.
pub const LAYERS: [&str; 8] =
    [RADIOSITY, HIGH_FREQUENCY, EMISSION, DIRECT, CAUSTIC, DIRECT_PRR, INDIRECT_PRR, INDIRECT];

/// When the interruptible radiosity pass ends (whichever comes first).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrrStop {
    /// Unshot power over the initial (0..1).
    pub unshot_fraction: f64,
    /// Seconds of shooting.
    pub seconds: Option<f64>,
}

/// Settings of the progressive multi-pass method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PmmSettings {
    /// Meshing and hemi-cube of the radiosity pass (its `stop` is not
    /// used: see `prr_stop` and `final_fraction`).
    pub radiosity: RadiositySettings,
    /// The end of the radiosity pass (I_int).
    pub prr_stop: PrrStop,
    /// The unshot fraction the solution continues to before the low
    /// frequency pass (I_final).
    pub final_fraction: f64,
    /// Rays per shooting patch for the extended form factors.
    pub specular_rays: u32,
    /// Light rays per point or spot light through specular surfaces.
    pub delta_rays: u32,
    /// A patch whose radiosity is at least this fraction of the
    /// brightest patch's is a light source in the high-frequency pass.
    pub source_threshold: f64,
    /// Caustic photons, and the photons each reconstruction kernel covers.
    pub photons: u64,
    pub neighbours: u32,
    /// Samples per pixel of the radiosity pass's image.
    pub view_spp: u32,
    /// Trials of the high- and low-frequency passes (`None`: no low
    /// frequency pass).
    pub high: Adaptive,
    pub low: Option<Adaptive>,
    /// Longest eye path in segments.
    pub max_depth: u32,
}

impl Default for PmmSettings {
    fn default() -> Self {
        PmmSettings {
            radiosity: RadiositySettings {
                hemicube: crate::formfactor::hemicube::HemicubeOptions {
                    resolution: 100,
                    ..Default::default()
                },
                ..RadiositySettings::default()
            },
            prr_stop: PrrStop { unshot_fraction: 0.05, seconds: None },
            final_fraction: 0.002,
            specular_rays: 256,
            delta_rays: 65_536,
            source_threshold: 0.25,
            photons: 262_144,
            neighbours: 32,
            view_spp: 4,
            high: Adaptive { accuracy: 0.05, min_samples: 16, max_samples: 256 },
            low: Some(Adaptive { accuracy: 0.05, min_samples: 16, max_samples: 512 }),
            max_depth: 16,
        }
    }
}

impl PmmSettings {
    /// The settings as stable text (for checkpoints).
    pub fn key(&self) -> String {
        let a = |a: &Adaptive| format!("{} {}..{}", a.accuracy, a.min_samples, a.max_samples);
        format!(
            "pmm {} prr {} {:?} final {} rays {} {} threshold {} photons {} {} view {} high {} low {} depth {}",
            radiosity_key(&self.radiosity),
            self.prr_stop.unshot_fraction,
            self.prr_stop.seconds,
            self.final_fraction,
            self.specular_rays,
            self.delta_rays,
            self.source_threshold,
            self.photons,
            self.neighbours,
            self.view_spp,
            a(&self.high),
            self.low.as_ref().map_or("none".into(), a),
            self.max_depth
        )
    }

    /// Checks the numbers a user gives.
    pub fn check(&self) -> Result<(), RenderError> {
        let fraction = |x: f64| (0.0..1.0).contains(&x);
        let bad = |what: &str| Err(RenderError::Settings(format!("pmm: {what}")));
        if !fraction(self.prr_stop.unshot_fraction) || !fraction(self.final_fraction) {
            return bad("the unshot fractions must be in [0, 1)");
        }
        if self.prr_stop.seconds.is_some_and(|s| !(s > 0.0 && s.is_finite())) {
            return bad("the radiosity time must be a positive number of seconds");
        }
        if !(self.source_threshold > 0.0 && self.source_threshold.is_finite()) {
            return bad("the source threshold must be positive");
        }
        if self.neighbours == 0 || self.view_spp == 0 || self.max_depth == 0 {
            return bad("neighbours, view samples and depth must be at least 1");
        }
        Ok(())
    }
}

/// The method's state between passes.
pub(crate) struct Pmm {
    emitters: Vec<crate::scene::Emitter>,
    settings: PmmSettings,
    /// GSII: the detailed scene beside the (simplified) world.
    detail: Option<crate::render::gsii::Detail>,
    world: World,
    state: Option<ProgressiveState>,
    /// ΔB each patch shot (RGB, patch-major).
    shot_total: Vec<f64>,
    delta_irradiance: Vec<f64>,
    display_int: Vec<f64>,
    view: Vec<[Rgb; 3]>,
    sources: Option<Sources>,
    maps: Vec<Option<CausticMap>>,
    lookup: Vec<[Rgb; 3]>,
}

impl Pmm {
    pub fn new(scene: &Scene, settings: PmmSettings) -> Result<Pmm, RenderError> {
        settings.check()?;
        let world = World::new(scene, &settings.radiosity)?;
        Ok(Pmm::on(scene, settings, world))
    }

    /// The method on `world`, nothing solved yet.
    fn on(scene: &Scene, settings: PmmSettings, world: World) -> Pmm {
        let patches = world.system.patches().patches().len();
        Pmm {
            emitters: scene.emitters().to_vec(),
            settings,
            detail: None,
            world,
            state: None,
            shot_total: vec![0.0; patches * 3],
            delta_irradiance: Vec::new(),
            display_int: Vec::new(),
            view: Vec::new(),
            sources: None,
            maps: Vec::new(),
            lookup: Vec::new(),
        }
    }

    /// GSII (Rushmeier, Patterson & Veerasamy 1993): the radiosity passes
    /// on `simplified`'s scene, the camera passes on `detailed` with
    /// indirect rays seeing the detailed geometry within `r_close`.
    pub fn gsii(
        detailed: &Scene,
        simplified: &crate::render::gsii::Simplified,
        settings: PmmSettings,
        r_close: f64,
    ) -> Result<Pmm, RenderError> {
        let mut pmm = Pmm::new(&simplified.scene, settings)?;
        pmm.detail = Some(crate::render::gsii::Detail::new(detailed, simplified, &pmm.world, r_close)?);
        Ok(pmm)
    }

    fn shooter(&self) -> Result<ExtendedShooter<'_>, RenderError> {
        ExtendedShooter::new(&self.world, self.settings.radiosity.hemicube, self.settings.specular_rays)
            .map_err(RenderError::Prepass)
    }

    /// Shoots (pass 0: from the start to I_int; pass 2: on to I_final).
    fn radiate(
        &mut self,
        pass: usize,
        replay: Replay,
        control: &mut dyn FnMut(&Stage) -> StageFlow,
    ) -> Result<Prepared, RenderError> {
        control(&Stage::Begin { pass, name: "radiosity" });
        if self.state.is_none() {
            self.delta_irradiance =
                prr::delta_irradiance(&self.world, &self.emitters, self.settings.delta_rays);
            let mut state = ProgressiveState::initial(&self.world.system, "pmm".into());
            prr::add_delta_shot(&self.world.system, &mut state, &self.delta_irradiance);
            self.state = Some(state);
        }
        let (exact, floor) = match replay {
            Replay::Exactly(n) => (Some(n), 0),
            Replay::From(n) => (None, n),
            Replay::Fresh => (None, 0),
        };
        let rule = if pass == 0 {
            (exact, floor, self.settings.prr_stop.unshot_fraction, self.settings.prr_stop.seconds)
        } else {
            (exact, floor, self.settings.final_fraction, None)
        };
        let state = self.state.take().unwrap_or_default();
        let mut shot_total = std::mem::take(&mut self.shot_total);
        let shooter = self.shooter()?;
        let system = &self.world.system;
        let mut prr = ProgressiveRefinement::resume(system, &shooter, state);
        let ended =
            prr::shoot(&mut prr, rule, &mut shot_total, &mut |report, state| match control(&Stage::Shot {
                report,
                system,
                state,
            }) {
                StageFlow::Continue => (Flow::Continue, false),
                StageFlow::EndStage => (Flow::Stop, false),
                StageFlow::Stop => (Flow::Stop, true),
            });
        let summary = format!(
            "radiosity ({}): {} patches, {} elements, {} shots, unshot {:.3e}",
            if pass == 0 { "I_int" } else { "I_final" },
            system.patches().patches().len(),
            system.elements().patches().len(),
            prr.state().shots,
            prr.unshot_fraction()
        );
        let state = prr.into_state();
        let steps = state.shots;
        let display = state.display_radiosity(&self.world.system);
        drop(shooter);
        self.shot_total = shot_total;
        self.state = Some(state);
        if pass == 0 {
            let radiance: Vec<f64> = display.iter().map(|b| b / PI).collect();
            self.view = self.world.corners(&radiance);
            self.display_int = display;
        } else if let Some(sources) = &self.sources {
            let rest: Vec<f64> =
                display.iter().zip(&sources.nee_radiosity).map(|(b, nee)| (b - nee).max(0.0) / PI).collect();
            self.lookup = self.world.corners(&rest);
        }
        control(&Stage::Done { summary: &summary, warnings: &self.world.warnings });
        Ok(Prepared { steps, stopped: ended == Ended::Stopped })
    }

    /// Reclassification, negative light and caustic maps.
    fn high_frequency_prepass(
        &mut self,
        control: &mut dyn FnMut(&Stage) -> StageFlow,
    ) -> Result<Prepared, RenderError> {
        control(&Stage::Begin { pass: 1, name: "sources" });
        let shooter = self.shooter()?;
        let sources = Sources::new(
            &self.world,
            &shooter,
            &self.emitters,
            &self.display_int,
            &self.shot_total,
            &self.delta_irradiance,
            self.settings.source_threshold,
        );
        drop(shooter);
        if control(&Stage::Step { name: "caustic maps", fraction: 0.0 }) == StageFlow::Stop {
            return Ok(Prepared { steps: 0, stopped: true });
        }
        let s = &self.settings;
        self.maps = photons::caustic_maps(&self.world, &sources.lights, s.photons, s.neighbours as usize);
        let summary = format!(
            "sources: {} emitter and {} reflector patches, {} delta lights (negative light excess {:.1e}); {} caustic photons on {} maps",
            sources.emitters,
            sources.reflectors,
            self.emitters.iter().filter(|e| !matches!(e, crate::scene::Emitter::Area { .. })).count(),
            sources.excess,
            self.maps.iter().flatten().map(CausticMap::photons).sum::<usize>(),
            self.maps.iter().flatten().filter(|m| m.photons() > 0).count()
        );
        self.sources = Some(sources);
        control(&Stage::Done { summary: &summary, warnings: &[] });
        Ok(Prepared::default())
    }

    fn limits(&self) -> Limits {
        Limits { max_depth: self.settings.max_depth, rr_depth: u32::MAX }
    }
}

impl Technique for Pmm {
    fn layout(&self) -> FilmLayout {
        FilmLayout {
            layers: LAYERS.iter().map(|n| (n.to_string(), LayerKind::Camera)).collect(),
            develop: vec![
                Term::superseded(RADIOSITY, HIGH_FREQUENCY),
                Term::shown(EMISSION),
                Term::shown(DIRECT),
                Term::shown(CAUSTIC),
                Term::superseded(INDIRECT_PRR, INDIRECT),
                Term::shown(INDIRECT),
            ],
        }
    }

    fn passes(&self) -> Vec<PassPlan> {
        let mut passes = vec![
            PassPlan {
                name: "radiosity",
                camera_layers: vec![RADIOSITY],
                light_layer: None,
                budget: Budget::Samples(self.settings.view_spp),
            },
            PassPlan {
                name: "high frequency",
                camera_layers: vec![HIGH_FREQUENCY, EMISSION, DIRECT, CAUSTIC, DIRECT_PRR, INDIRECT_PRR],
                light_layer: None,
                budget: Budget::Adaptive(self.settings.high),
            },
        ];
        if let Some(low) = self.settings.low {
            passes.push(PassPlan {
                name: "low frequency",
                camera_layers: vec![INDIRECT],
                light_layer: None,
                budget: Budget::Adaptive(low),
            });
        }
        passes
    }

    fn prepare(
        &mut self,
        pass: usize,
        replay: Replay,
        control: &mut dyn FnMut(&Stage) -> StageFlow,
    ) -> Result<Prepared, RenderError> {
        match pass {
            0 | 2 => self.radiate(pass, replay, control),
            _ => self.high_frequency_prepass(control),
        }
    }

    fn sample(&self, pass: usize, ray: Ray, s: &mut Sampler, out: &mut [Rgb]) {
        match &self.detail {
            None => self.sample_in(pass, (&self.world.scene, &self.world.bvh, 0), None, ray, s, out),
            Some(d) => {
                let segments = d.segments(&self.world.bvh);
                self.sample_in(pass, (&d.scene, &segments, d.offset), Some(&segments), ray, s, out)
            }
        }
    }
}

impl Pmm {
    /// A camera sample of `pass` traced in `scene` by `caster`, whose
    /// triangles from `offset` on are the world's (GSII's detailed scene,
    /// or the world itself with offset 0); `gsii` switches the
    /// low-frequency pass to the GSII rule.
    fn sample_in<C: crate::accel::RayCaster>(
        &self,
        pass: usize,
        (scene, caster, offset): (&crate::render::RenderScene, &C, u32),
        gsii: Option<&crate::render::gsii::Segments>,
        ray: Ray,
        s: &mut Sampler,
        out: &mut [Rgb],
    ) {
        let limits = self.limits();
        match (pass, &self.sources) {
            (0, _) => {
                let (scene, bvh) = (&self.world.scene, &self.world.bvh);
                let mut l = Rgb::BLACK;
                walk(scene, bvh, ray, limits, s, &RadiosityView { radiance: &self.view }, &mut l);
                out[0] = l;
            }
            (1, Some(sources)) => {
                let caustics = CausticLookup { world: &self.world, maps: &self.maps };
                let policy = HighFrequencyPass {
                    offset,
                    sources: &sources.lights,
                    direct_prr: &sources.direct_prr,
                    indirect_prr: &sources.indirect_prr,
                    caustics: &caustics,
                };
                let mut t = HighFrequency::default();
                walk(scene, caster, ray, limits, s, &policy, &mut t);
                out[0] = t.emission + t.direct + t.caustic + t.indirect_prr;
                out[1..].copy_from_slice(&[t.emission, t.direct, t.caustic, t.direct_prr, t.indirect_prr]);
            }
            (2, Some(sources)) => {
                let mut t = LowFrequency::default();
                let low = LowFrequencyPass { lookup: &self.lookup, offset };
                match gsii {
                    None => walk(scene, caster, ray, limits, s, &low, &mut t),
                    Some(segments) => {
                        let policy = crate::render::gsii::GsiiLowFrequency {
                            low,
                            segments,
                            sources: &sources.lights,
                            reflector_nee: &sources.reflector_nee,
                            world: &self.world,
                        };
                        walk(scene, caster, ray, limits, s, &policy, &mut t)
                    }
                }
                out[0] = t.indirect;
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Subdivision;

    /// The negative light of the test room's sources (the area light
    /// shot by hemi-cube and specular rays, the spotlights by shadow and
    /// light rays) takes from each element exactly what the radiosity
    /// pass gave it from them: never more than its reflected radiosity.
    #[test]
    fn negative_light_cancels_what_the_sources_delivered() {
        let scene = crate::scene::builtin_scene("pmm-room").unwrap();
        let side = scene.mesh().bounds().extent().length() / 5.0;
        let mut settings =
            PmmSettings { specular_rays: 64, delta_rays: 2048, photons: 1000, ..PmmSettings::default() };
        settings.radiosity.patches = Subdivision { factor: 1, max_area: Some(side * side) };
        settings.radiosity.hemicube.resolution = 48;
        let mut pmm = Pmm::new(&scene, settings).unwrap();
        let mut go = |_: &Stage| StageFlow::Continue;
        pmm.prepare(0, Replay::Fresh, &mut go).unwrap();
        pmm.prepare(1, Replay::Fresh, &mut go).unwrap();
        let sources = pmm.sources.as_ref().unwrap();
        assert!(sources.emitters > 0);
        assert!(sources.excess < 1e-9, "negative light exceeds the delivered light by {}", sources.excess);
        let removed: f64 = sources.direct_prr.iter().flatten().map(|c| c.luminance()).sum();
        assert!(removed > 0.0);
    }
}
