//! The radiosity pass of `radiant render --integrator radiosity --serve`:
//! the library's `solve_radiosity` (progressive refinement with hemi-cube
//! shooters, Cohen, Chen, Wallace & Greenberg 1988; seed lines 1412-1418),
//! with each shot's solution shown in the preview, so the user can watch
//! it and interrupt it (seed lines 1772-1830). The library's observer sees
//! only the shot report, not the radiosities.

use super::{Gate, Preview};
use radiant::io::CellMesh;
use radiant::progress::Flow;
use radiant::radiosity::{HemicubeShooter, ProgressiveRefinement, RadiosityScene, ShotReport};
use radiant::render::{
    DiffuseOptics, Filter, RadiosityError, RadiositySettings, RadiositySolution, RadiosityView,
};
use radiant::scene::Scene;

/// Meshes `scene`, shoots until `settings.stop`, `observe` (called after
/// every shot) or the user's interrupt or stop says stop, and returns the
/// display radiosity as a view.
pub fn solve_radiosity(
    scene: &Scene,
    settings: &RadiositySettings,
    filter: Filter,
    preview: &Preview,
    observe: &mut dyn FnMut(&ShotReport) -> Flow,
) -> Result<RadiositySolution, RadiosityError> {
    let optics = DiffuseOptics::of(scene);
    let patches = scene.mesh().subdivided(settings.patches);
    let system = RadiosityScene::new(patches, settings.elements, &optics.reflectance, &optics.emission)?;
    let shooter = HemicubeShooter::new(&system, settings.hemicube)?;
    let mut prr = ProgressiveRefinement::new(&system, &shooter);
    preview.begin_radiosity(*scene.camera(), filter);
    let reason = prr.run(&settings.stop, |report, state| {
        let gate = preview.shot(report, &system, state);
        if observe(report) == Flow::Stop || gate != Gate::Go { Flow::Stop } else { Flow::Continue }
    });
    preview.radiosity_frame(&system, prr.state(), true);
    let cells = CellMesh::welded(system.elements());
    Ok(RadiositySolution {
        view: RadiosityView::new(&cells, system.bands(), &prr.display_radiosity()),
        patches: system.patches().patches().len(),
        elements: system.elements().patches().len(),
        shots: prr.state().shots,
        unshot_fraction: prr.unshot_fraction(),
        reason,
        warnings: optics.warnings,
    })
}
