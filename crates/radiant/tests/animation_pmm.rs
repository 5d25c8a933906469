//! Animation frames drawn by the progressive multi-pass method (`radiant
//! animate --integrator pmm`): the frame's incremental radiosity solution
//! is the method's radiosity pass. On a frame of `cornell-slide` solved
//! incrementally to 0.2 % unshot, the method shoots nothing more, and its
//! radiosity image and final image agree with the method run on the same
//! posed scene from scratch to the same tolerance.

use radiant::animation::{PosedSystem, Sequence, SequenceOptions, Start, cornell_slide};
use radiant::formfactor::hemicube::HemicubeOptions;
use radiant::geom::Subdivision;
use radiant::radiosity::{DiffuseOptics, RadiositySettings, StopRule};
use radiant::render::pmm::{GivenRadiosity, PmmSettings, PrrStop, RADIOSITY, render_with_radiosity};
use radiant::render::{
    Adaptive, Budget, Film, Filter, Flow, Integrator, Observer, Progress, RenderOptions, Stage, StageFlow,
    Start as RenderStart, render_scene,
};

const STOP: f64 = 0.002;

/// Counts the radiosity shots the render makes.
#[derive(Default)]
struct Shots(u64);

impl Observer for Shots {
    fn wave(&mut self, _: &Progress, _: &Film) -> Flow {
        Flow::Continue
    }
    fn stage(&mut self, stage: &Stage) -> StageFlow {
        if matches!(stage, Stage::Shot { .. }) {
            self.0 += 1;
        }
        StageFlow::Continue
    }
}

fn mean(film: &Film, layer: Option<&str>) -> f64 {
    let values: Vec<f64> = match layer {
        Some(name) => film.layer(name).unwrap().pixels().iter().map(|p| p.mean().luminance()).collect(),
        None => film.display_image().pixels.iter().map(|p| p.luminance()).collect(),
    };
    values.iter().sum::<f64>() / values.len() as f64
}

#[test]
fn a_frames_incremental_solution_is_the_radiosity_pass() {
    let mut animated = cornell_slide();
    let camera = animated.scene.camera().with_size(24, 24).unwrap();
    animated.scene = animated.scene.with_camera(camera);
    let optics = DiffuseOptics::of(&animated.scene);
    let (patches, elements) =
        (Subdivision { factor: 2, max_area: None }, Subdivision { factor: 1, max_area: None });
    let (mesh, polygon_of_patch) = animated.scene.mesh().subdivided_with_parents(patches);
    let posed = PosedSystem::new(mesh, elements, optics.reflectance, optics.emission).unwrap();
    let hemicube = HemicubeOptions { resolution: 48, ..HemicubeOptions::default() };
    let options = SequenceOptions {
        hemicube,
        stop: StopRule { unshot_fraction: STOP, ..StopRule::default() },
        start: Start::Incremental,
        cache_bytes: 64 << 20,
    };
    let mut sequence = Sequence::new(&posed, &animated.animation, options).unwrap();
    let time = 1.0;
    for t in [0.0, 0.5, time] {
        sequence.solve(t, |_, _| Flow::Continue).unwrap();
    }
    let (system, state) = sequence.last().unwrap();
    assert!(state.unshot_fraction(system) <= STOP);
    let given = GivenRadiosity { system: system.clone(), polygon_of_patch, state: state.clone() };

    let defaults = PmmSettings::default();
    let settings = PmmSettings {
        radiosity: RadiositySettings { hemicube, patches, elements, ..defaults.radiosity },
        prr_stop: PrrStop { unshot_fraction: STOP, seconds: None },
        final_fraction: STOP,
        photons: 4000,
        delta_rays: 1024,
        specular_rays: 16,
        high: Adaptive { accuracy: 0.05, min_samples: 16, max_samples: 64 },
        low: None,
        ..defaults
    };
    let render_options = RenderOptions {
        integrator: Integrator::Pmm(settings),
        budget: Budget::Samples(1),
        seed: 3,
        filter: Filter::Box,
    };
    let scene = animated.at(time).unwrap();
    let mut shots = Shots::default();
    let frame = render_with_radiosity(&scene, given, &render_options, &mut shots).unwrap();
    assert_eq!(shots.0, 0, "the frame's solution already meets the stop fraction");
    let mut fresh_shots = Shots::default();
    let fresh = render_scene(&scene, &render_options, RenderStart::default(), &mut fresh_shots).unwrap();
    assert!(fresh_shots.0 > 0);
    // Both solutions are within 0.2 % unshot power of the converged one,
    // which the reflectances (at most 0.8) amplify at most fivefold: the
    // radiosity images' means agree to 1 %. The final images add the
    // high-frequency trials (5 % standard error per pixel, 576 pixels:
    // 0.2 % on the mean, and the same seed): 2 %.
    for (layer, tolerance) in [(Some(RADIOSITY), 0.01), (None, 0.02)] {
        let (a, b) = (mean(&frame.film, layer), mean(&fresh.film, layer));
        assert!(a > 0.0 && (a - b).abs() <= tolerance * b, "{layer:?}: given {a}, from scratch {b}");
    }
}
