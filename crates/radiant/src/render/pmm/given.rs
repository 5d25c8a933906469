//! The method on a radiosity solution computed elsewhere: an animation
//! frame's, carried from the previous frame by the incremental update
//! ([`crate::animation::update`]), is the frame's radiosity pass.
//!
//! The given state is a progressive state of the given system (diffuse
//! rows; the update does not follow specular-like surfaces); the delta
//! lights' shot (point and spot lights, which the animation's solve leaves
//! out) is added to it as to a fresh state, and the initial unshot power
//! grows by the power it adds, so the stop fractions keep their meaning.
//! The passes then run as in [`super`]: the radiosity passes shoot only
//! while the unshot fraction is above `prr_stop` and `final_fraction`, so
//! a solution already below both is used as it is.

use super::{Pmm, World, prr};
use crate::radiosity::{ProgressiveState, RadiosityScene};
use crate::render::integrator::{
    Integrator, Observer, RenderError, RenderOptions, RenderOutput, Start, drive,
};
use crate::scene::Scene;

/// A radiosity system of a scene, the polygon of the scene's mesh each
/// patch was cut from, and a progressive state of that system.
pub struct GivenRadiosity {
    pub system: RadiosityScene,
    pub polygon_of_patch: Vec<u32>,
    pub state: ProgressiveState,
}

/// Σ_p A_p Σ_b ΔB_pb (W, signed).
fn unshot_power(system: &RadiosityScene, state: &ProgressiveState) -> f64 {
    let patches = system.patches().patches();
    patches.iter().enumerate().map(|(p, x)| x.area * state.unshot[p * 3..][..3].iter().sum::<f64>()).sum()
}

impl Pmm {
    /// The method on `given` (module docs).
    fn with_radiosity(
        scene: &Scene,
        settings: super::PmmSettings,
        given: GivenRadiosity,
    ) -> Result<Pmm, RenderError> {
        settings.check()?;
        let GivenRadiosity { system, polygon_of_patch, mut state } = given;
        if system.bands() != 3 || state.fingerprint != system.fingerprint() {
            return Err(RenderError::Prepass("the given solution is not one of the given RGB system".into()));
        }
        let world = World::with_system(scene, system, polygon_of_patch)?;
        let mut pmm = Pmm::on(scene, settings, world);
        pmm.shot_total = crate::animation::shot_radiosity(&pmm.world.system, &state);
        pmm.delta_irradiance = prr::delta_irradiance(&pmm.world, &pmm.emitters, settings.delta_rays);
        let (initial, before) = (state.initial_unshot_power, unshot_power(&pmm.world.system, &state));
        prr::add_delta_shot(&pmm.world.system, &mut state, &pmm.delta_irradiance);
        state.initial_unshot_power = initial + (unshot_power(&pmm.world.system, &state) - before);
        pmm.state = Some(state);
        Ok(pmm)
    }
}

/// Renders `scene` with the progressive multi-pass method of
/// `options.integrator`, its radiosity pass being `given` (module docs).
pub fn render_with_radiosity(
    scene: &Scene,
    given: GivenRadiosity,
    options: &RenderOptions,
    observer: &mut dyn Observer,
) -> Result<RenderOutput, RenderError> {
    options.check()?;
    let Integrator::Pmm(settings) = options.integrator else {
        return Err(RenderError::Settings("render_with_radiosity runs the pmm integrator".into()));
    };
    let mut technique = Pmm::with_radiosity(scene, settings, given)?;
    drive(&mut technique, scene.camera(), options, Start::default(), observer)
}
