//! The render options every front end builds from plain values (`radiant
//! render`'s flags, `radiant.render(...)`'s keywords): the integrator and
//! its settings, the sample budget, the filter, the default light, checked
//! with the command line's messages (which name its flags), so both front
//! ends render the same image from the same inputs.

use crate::failure::bad_input_msg;
use anyhow::Result;
use radiant::geom::Subdivision;
use radiant::radiosity::{RadiositySettings, StopRule};
use radiant::render::gsii::{GsiiSettings, PAPER_TRIALS, SimplifyOptions};
use radiant::render::pmm::{PmmSettings, PrrStop};
use radiant::render::{Adaptive, Budget, Filter, Integrator, LightTracer, PathTracer, RenderOptions};
use radiant::scene::{RenderHints, Scene};
use std::time::Duration;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum IntegratorArg {
    /// Unidirectional path tracing with next-event estimation and MIS.
    Path,
    /// Progressive refinement radiosity of the scene (diffuse parts only),
    /// then the solution seen through the camera (L = B / π).
    Radiosity,
    /// Light tracing from the lights with connections to the camera.
    Light,
    /// The progressive multi-pass method (Chen et al. 1991): radiosity
    /// pass, high-frequency pass (direct light, caustic maps, highlights),
    /// low-frequency pass (path tracing with the radiosity solution).
    Pmm,
    /// Geometric simplification for indirect illumination (Rushmeier,
    /// Patterson & Veerasamy 1993): pmm with the radiosity solution on a
    /// simplified scene and the detailed one within r_close of each
    /// indirect ray's origin.
    Gsii,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FilterArg {
    /// Uniform over the pixel.
    Box,
    /// Gaussian, standard deviation 0.5 px (Mitsuba's default).
    Gaussian,
}

/// The progressive multi-pass method's settings (`--integrator pmm`).
#[derive(Clone, Debug, PartialEq)]
pub struct PmmRequest {
    /// The radiosity pass ends at this unshot fraction, or after these
    /// seconds with an `s` suffix (`--prr-stop`).
    pub prr_stop: String,
    /// The unshot fraction the solution goes on to (`--prr-final`).
    pub prr_final: f64,
    /// Source threshold, a fraction of the brightest patch's radiosity.
    pub source_threshold: f64,
    pub photons: u64,
    pub neighbours: u32,
    /// False: stop after the high-frequency pass (`--no-low-frequency`).
    pub low_frequency: bool,
}

impl Default for PmmRequest {
    fn default() -> Self {
        PmmRequest {
            prr_stop: "0.05".into(),
            prr_final: 0.002,
            source_threshold: 0.25,
            photons: 262_144,
            neighbours: 32,
            low_frequency: true,
        }
    }
}

/// Geometric simplification's settings (`--integrator gsii`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GsiiRequest {
    /// Surface classes and cluster boxes (Eq. 3's α, β and L).
    pub simplify: SimplifyOptions,
    /// The floating radius r_close in scene units (`None`: α L).
    pub r_close: Option<f64>,
}

/// A render's inputs besides the scene; [`Default`] is `radiant render`
/// without flags.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderRequest {
    pub integrator: IntegratorArg,
    /// Samples per pixel (`None`: the scene file's, else 64).
    pub spp: Option<u32>,
    /// Seconds to render for.
    pub time: Option<f64>,
    /// Adaptive per-pixel accuracy, with its fewest and most samples.
    pub accuracy: Option<f64>,
    pub min_spp: u32,
    pub max_spp: u32,
    pub seed: u64,
    /// Longest path in segments (`None`: the scene file's, else 65; 16
    /// for pmm).
    pub max_depth: Option<u32>,
    /// Pixel filter (`None`: the scene file's, else gaussian).
    pub filter: Option<FilterArg>,
    /// Lights a scene without emitters with a uniform white environment.
    pub default_light: bool,
    /// Radiosity: unshot fraction to stop at, largest shooting patch (a
    /// fraction of the bounds' diagonal), receiving elements per side.
    pub stop: f64,
    pub patch_size: f64,
    pub elements: u32,
    /// Radiosity: mirrors and glossy surfaces reflect directionally.
    pub directional: bool,
    pub pmm: PmmRequest,
    pub gsii: GsiiRequest,
}

impl Default for RenderRequest {
    fn default() -> Self {
        RenderRequest {
            integrator: IntegratorArg::Path,
            spp: None,
            time: None,
            accuracy: None,
            min_spp: 10,
            max_spp: 30,
            seed: 0,
            max_depth: None,
            filter: None,
            default_light: true,
            stop: 0.01,
            patch_size: 1.0 / 16.0,
            elements: 2,
            directional: false,
            pmm: PmmRequest::default(),
            gsii: GsiiRequest::default(),
        }
    }
}

/// A scene ready to render with its checked options.
pub struct Prepared {
    pub scene: Scene,
    pub options: RenderOptions,
    /// Why the default light was added (a warning for the user).
    pub warning: Option<String>,
}

impl RenderRequest {
    /// The film's layers: the image, and a pmm film's components.
    pub fn layers(&self) -> usize {
        match self.integrator {
            IntegratorArg::Pmm | IntegratorArg::Gsii => 1 + radiant::render::pmm::LAYERS.len(),
            _ => 1,
        }
    }

    /// Checks the image size, lights the scene by default and builds the
    /// options (`hints`: what the scene file asked for).
    pub fn prepare(&self, scene: Scene, hints: &RenderHints) -> Result<Prepared> {
        crate::preflight::image(scene.camera().width(), scene.camera().height(), self.layers())?;
        let (scene, warning) = if self.default_light { scene.with_default_light() } else { (scene, None) };
        let budget = self.budget(hints)?;
        let max_depth = self.max_depth.or(hints.max_depth).unwrap_or(65);
        if max_depth == 0 {
            return Err(bad_input_msg("--max-depth 0: give at least 1 path segment"));
        }
        let filter = match self.filter {
            Some(FilterArg::Box) => Filter::Box,
            Some(FilterArg::Gaussian) => Filter::Gaussian { stddev: 0.5 },
            None => hints.filter.unwrap_or_default(),
        };
        let integrator = match self.integrator {
            IntegratorArg::Path => Integrator::Path(PathTracer { max_depth, ..PathTracer::default() }),
            IntegratorArg::Radiosity => Integrator::Radiosity(self.radiosity_settings(&scene)?),
            IntegratorArg::Light => Integrator::Light(LightTracer { max_depth, ..LightTracer::default() }),
            IntegratorArg::Pmm => {
                let depth = self.max_depth.or(hints.max_depth).unwrap_or(16);
                Integrator::Pmm(self.pmm_settings(self.radiosity_settings(&scene)?, depth)?)
            }
            IntegratorArg::Gsii => {
                let depth = self.max_depth.or(hints.max_depth).unwrap_or(16);
                Integrator::Gsii(
                    self.gsii_settings(self.pmm_settings(self.radiosity_settings(&scene)?, depth)?)?,
                )
            }
        };
        let options = RenderOptions { integrator, budget, seed: self.seed, filter };
        Ok(Prepared { scene, options, warning })
    }

    fn budget(&self, hints: &RenderHints) -> Result<Budget> {
        if let Some(a) = self.accuracy {
            if !(a.is_finite() && a > 0.0) {
                return Err(bad_input_msg(format!("--accuracy {a}: give a positive fraction, e.g. 0.05")));
            }
            if self.min_spp == 0 || self.min_spp > self.max_spp {
                return Err(bad_input_msg(format!(
                    "--min-spp {} --max-spp {}: need 1 <= min <= max",
                    self.min_spp, self.max_spp
                )));
            }
            let adaptive = Adaptive { accuracy: a, min_samples: self.min_spp, max_samples: self.max_spp };
            return Ok(Budget::Adaptive(adaptive));
        }
        if let Some(t) = self.time {
            return Ok(Budget::Time(seconds("time", t)?));
        }
        match self.spp.or(hints.spp).unwrap_or(64) {
            0 => Err(bad_input_msg("--spp 0: give at least 1 sample per pixel")),
            n => Ok(Budget::Samples(n)),
        }
    }

    /// The radiosity settings, checked; patch sizes scale with the scene.
    fn radiosity_settings(&self, scene: &Scene) -> Result<RadiositySettings> {
        if !(self.stop.is_finite() && (0.0..1.0).contains(&self.stop)) {
            return Err(bad_input_msg(format!("--stop {}: give a fraction in [0, 1)", self.stop)));
        }
        if !(self.patch_size.is_finite() && self.patch_size > 0.0) {
            return Err(bad_input_msg(format!("--patch-size {}: give a positive fraction", self.patch_size)));
        }
        if self.elements == 0 || self.elements > 1000 {
            return Err(bad_input_msg(format!("--elements {}: give a number from 1 to 1000", self.elements)));
        }
        let side = self.patch_size * scene.mesh().bounds().extent().length();
        let patches = Subdivision { factor: 1, max_area: Some(side * side) };
        crate::preflight::subdivision(scene.mesh(), patches, self.elements, "--patch-size/--elements")?;
        let defaults = RadiositySettings::default();
        Ok(RadiositySettings {
            patches,
            elements: Subdivision { factor: self.elements, max_area: None },
            stop: StopRule { unshot_fraction: self.stop, ..defaults.stop },
            directional: self.directional,
            ..defaults
        })
    }

    /// The simplification's settings over the multi-pass ones `pmm`; the
    /// paper's trials (5 %, 10 to 30 per pixel) unless an accuracy is given.
    fn gsii_settings(&self, mut pmm: PmmSettings) -> Result<GsiiSettings> {
        if self.accuracy.is_none() {
            pmm.high = PAPER_TRIALS;
            pmm.low = pmm.low.map(|_| PAPER_TRIALS);
        }
        self.gsii.simplify.check().map_err(|e| bad_input_msg(e.to_string()))?;
        let settings = GsiiSettings { pmm, simplify: self.gsii.simplify, r_close: self.gsii.r_close };
        settings.check().map_err(|e| bad_input_msg(e.to_string()))?;
        Ok(settings)
    }

    /// The multi-pass settings: the radiosity meshing of `radiosity`,
    /// trials per the accuracy (default 5 %) with its fewest and most
    /// samples when given, the depth `max_depth`.
    fn pmm_settings(&self, radiosity: RadiositySettings, max_depth: u32) -> Result<PmmSettings> {
        let p = &self.pmm;
        let defaults = PmmSettings::default();
        let trials = |d: Adaptive| match self.accuracy {
            Some(accuracy) => Adaptive { accuracy, min_samples: self.min_spp, max_samples: self.max_spp },
            None => d,
        };
        let settings = PmmSettings {
            radiosity: RadiositySettings { hemicube: defaults.radiosity.hemicube, ..radiosity },
            prr_stop: prr_stop(&p.prr_stop)?,
            final_fraction: p.prr_final,
            source_threshold: p.source_threshold,
            photons: p.photons,
            neighbours: p.neighbours,
            high: trials(defaults.high),
            low: p.low_frequency.then(|| trials(defaults.low.unwrap_or(defaults.high))),
            max_depth,
            ..defaults
        };
        settings.check().map_err(|e| bad_input_msg(e.to_string()))?;
        Ok(settings)
    }
}

/// The scene with its camera's image resized to `width` x `height`
/// (either kept when `None`; the field of view keeps its axis).
pub fn sized(scene: Scene, width: Option<u32>, height: Option<u32>) -> Result<Scene> {
    if width.is_none() && height.is_none() {
        return Ok(scene);
    }
    let c = scene.camera();
    let (w, h) = (width.unwrap_or(c.width()), height.unwrap_or(c.height()));
    let camera = c.with_size(w, h).map_err(|e| bad_input_msg(format!("--width {w} --height {h}: {e}")))?;
    Ok(scene.with_camera(camera))
}

/// Positive finite seconds (`flag` names the option in the message).
pub fn seconds(flag: &str, s: f64) -> Result<Duration> {
    Duration::try_from_secs_f64(s)
        .ok()
        .filter(|d| !d.is_zero())
        .ok_or_else(|| bad_input_msg(format!("--{flag} {s}: give a positive number of seconds")))
}

/// `--prr-stop`: a fraction, or seconds with an `s` suffix.
fn prr_stop(text: &str) -> Result<PrrStop> {
    let bad =
        || bad_input_msg(format!("--prr-stop {text}: give an unshot fraction in [0, 1) or seconds like 2s"));
    match text.strip_suffix('s') {
        Some(t) => {
            let s: f64 = t.parse().map_err(|_| bad())?;
            if !(s > 0.0 && s.is_finite()) {
                return Err(bad());
            }
            Ok(PrrStop { unshot_fraction: 0.0, seconds: Some(s) })
        }
        None => {
            let f: f64 = text.parse().map_err(|_| bad())?;
            if !(0.0..1.0).contains(&f) {
                return Err(bad());
            }
            Ok(PrrStop { unshot_fraction: f, seconds: None })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prr_stop_reads_fractions_and_seconds() {
        assert_eq!(prr_stop("0.05").unwrap(), PrrStop { unshot_fraction: 0.05, seconds: None });
        assert_eq!(prr_stop("2s").unwrap(), PrrStop { unshot_fraction: 0.0, seconds: Some(2.0) });
        for bad in ["1", "-0.1", "0s", "xs", "nan"] {
            assert!(prr_stop(bad).unwrap_err().to_string().contains("--prr-stop"), "{bad}");
        }
    }

    #[test]
    fn a_zero_budget_is_refused_with_the_flag_named() {
        let request = RenderRequest { spp: Some(0), ..RenderRequest::default() };
        let scene = radiant::scene::builtin_scene("cornell-box").unwrap();
        let e = request.prepare(scene, &RenderHints::default()).err().unwrap();
        assert!(e.to_string().contains("--spp 0"), "{e}");
    }
}
