//! Tests of adaptive subdivision: where it refines, energy, resume.

use super::*;
use crate::formfactor::hemicube::{Coherence, HemicubeOptions};
use crate::geom::{Mesh, Subdivision};
use crate::radiosity::ReceiverVisibility;
use crate::radiosity::system::tests::{box_scene, cube_scene};

fn hemicube(resolution: u32) -> HemicubeOptions {
    HemicubeOptions { resolution, coherence: Coherence::ALL_ON, grid_cells: None }
}

fn quad(corners: [(f64, f64); 4], z: f64) -> Vec<Vec3> {
    corners.iter().map(|&(x, y)| Vec3::new(x, y, z)).collect()
}

/// A floor [0, 4] × [0, 1] (4 patches of 4 × 4 elements), a small light
/// at height 2 above x = 1 facing down, and a blocker at height 1 over
/// x > 1.75 facing the light: the light's shadow edge on the floor is the
/// line x = 1 + 2 × 0.75 = 2.5, inside the third patch; x < 1.75 is lit
/// without occlusion, where neighbours differ by under 20 % (the
/// irradiance ∝ h² / r⁴ changes by that much over an element 0.25 wide).
fn shadow_scene() -> RadiosityScene {
    let mut mesh = Mesh::new();
    let floor = mesh.add_surface("floor");
    for k in 0..4 {
        let x = k as f64;
        mesh.add_polygon(floor, &quad([(x, 0.0), (x + 1.0, 0.0), (x + 1.0, 1.0), (x, 1.0)], 0.0)).unwrap();
    }
    let light = mesh.add_surface("light");
    mesh.add_polygon(light, &quad([(0.95, 0.45), (0.95, 0.55), (1.05, 0.55), (1.05, 0.45)], 2.0)).unwrap();
    let blocker = mesh.add_surface("blocker");
    mesh.add_polygon(blocker, &quad([(1.75, -2.0), (6.0, -2.0), (6.0, 3.0), (1.75, 3.0)], 1.0)).unwrap();
    let rho = [vec![0.5], vec![0.0], vec![0.0]];
    let emission = [vec![0.0], vec![100.0], vec![0.0]];
    RadiosityScene::new(mesh, Subdivision { factor: 4, max_area: None }, &rho, &emission).unwrap()
}

#[test]
fn a_shadow_boundary_gets_finer_elements_than_a_lit_region() {
    let kind = ShooterKind::Receiver(ReceiverVisibility::Ray, hemicube(64));
    let options = AdaptiveOptions { threshold: 0.5, max_depth: 3 };
    let mut run = AdaptiveRefinement::new(shadow_scene(), kind, Some(options));
    let rule = StopRule { unshot_fraction: 1e-3, ..StopRule::default() };
    assert_eq!(run.run(&rule, |_, _, _| Flow::Continue).unwrap(), StopReason::Converged);
    let scene = run.scene();
    let floor: Vec<usize> = (0..scene.elements().patches().len())
        .filter(|&e| scene.elements().patches()[e].surface == 0)
        .collect();
    let x = |e: usize| scene.elements().patches()[e].centroid.x;
    let level_near = floor.iter().filter(|&&e| (x(e) - 2.5).abs() < 0.2).map(|&e| scene.element_level(e));
    assert_eq!(level_near.max(), Some(3), "the shadow edge is refined to the maximum depth");
    assert!(floor.iter().filter(|&&e| x(e) < 1.7).all(|&e| scene.element_level(e) == 0), "lit region");
    // Deep in the shadow (x > 3) nothing arrives: no gradient, no split.
    assert!(floor.iter().filter(|&&e| x(e) > 3.0).all(|&e| scene.element_level(e) == 0), "umbra");
    assert!(scene.elements().patches().len() > shadow_scene().elements().patches().len());
}

/// (emitted - absorbed - unshot) / emitted in band 0 of the unit cube.
fn imbalance(scene: &RadiosityScene, state: &ProgressiveState) -> f64 {
    let elements = scene.elements().patches();
    let patches = scene.patches().patches();
    let emitted: f64 = (0..patches.len()).map(|p| patches[p].area * scene.emission(p)[0]).sum();
    let absorbed: f64 = (0..elements.len())
        .map(|e| {
            let rho = scene.reflectance(e)[0];
            let reflected = state.radiosity[e * 2] - scene.emission(scene.patch_of(e))[0];
            elements[e].area * reflected * (1.0 - rho) / rho
        })
        .sum();
    let unshot: f64 = (0..patches.len()).map(|p| patches[p].area * state.unshot[p * 2]).sum();
    (emitted - absorbed - unshot) / emitted
}

#[test]
fn energy_balance_holds_in_a_closed_box_while_elements_split() {
    // The hemi-cube's factors from a patch sum to 1 in a closed box (its
    // delta factors cover the whole hemisphere), so every shot's power is
    // absorbed or unshot up to round-off; the adaptive bookkeeping must
    // not add to that. The box is not a unit cube: there, element edges
    // project exactly onto pixel centres, and at a T-junction (a split
    // element beside an unsplit one) such a pixel is claimed by neither
    // side, a rasterization tie (~4e-5 of the power lost) that a generic
    // box never meets.
    let size = Vec3::new(1.0, 1.13, 0.87);
    let kind = ShooterKind::Hemicube(hemicube(100));
    let rule = StopRule { unshot_fraction: 1e-4, ..StopRule::default() };
    let mut plain = AdaptiveRefinement::new(box_scene(size, [0.5, 0.5], 2), kind, None);
    plain.run(&rule, |_, _, _| Flow::Continue).unwrap();
    let options = AdaptiveOptions { threshold: 0.1, max_depth: 2 };
    let mut adaptive = AdaptiveRefinement::new(box_scene(size, [0.5, 0.5], 2), kind, Some(options));
    let mut worst: f64 = 0.0;
    adaptive
        .run(&rule, |_, scene, state| {
            worst = worst.max(imbalance(scene, state).abs());
            Flow::Continue
        })
        .unwrap();
    let (elements, initial) = (adaptive.scene().elements().patches().len(), 24 * 4);
    assert!(elements > initial + 50, "{elements} elements: the walls' gradients split some");
    let reference = imbalance(plain.scene(), plain.state()).abs();
    assert!(worst < 1e-12, "worst imbalance {worst:e}, without splitting {reference:e}");
}

#[test]
fn without_splitting_it_is_the_plain_solver() {
    let scene = cube_scene([0.6, 0.3], 2);
    let kind = ShooterKind::Hemicube(hemicube(64));
    let rule = StopRule { unshot_fraction: 1e-3, ..StopRule::default() };
    let shooter = kind.build(&scene).unwrap();
    let mut plain = ProgressiveRefinement::new(&scene, &shooter);
    plain.run(&rule, |_, _| Flow::Continue);
    let mut driver = AdaptiveRefinement::new(scene.clone(), kind, None);
    driver.run(&rule, |_, _, _| Flow::Continue).unwrap();
    assert_eq!(driver.state().radiosity, plain.state().radiosity);
    assert_eq!(driver.state().unshot, plain.state().unshot);
    // A threshold no pair can exceed never splits either.
    let never = AdaptiveOptions { threshold: 1.0, max_depth: 4 };
    let mut driver = AdaptiveRefinement::new(scene.clone(), kind, Some(never));
    driver.run(&rule, |_, _, _| Flow::Continue).unwrap();
    assert_eq!(driver.state().radiosity, plain.state().radiosity);
}

#[test]
fn resuming_a_checkpoint_reproduces_the_uninterrupted_run() {
    let base = shadow_scene();
    let kind = ShooterKind::Hemicube(hemicube(64));
    let options = Some(AdaptiveOptions { threshold: 0.3, max_depth: 2 });
    let rule = StopRule { unshot_fraction: 1e-4, ..StopRule::default() };
    let mut whole = AdaptiveRefinement::new(base.clone(), kind, options);
    whole.run(&rule, |_, _, _| Flow::Continue).unwrap();
    let mut first = AdaptiveRefinement::new(base.clone(), kind, options);
    let mut saved = Vec::new();
    let reason = first
        .run(&rule, |report, scene, state| {
            saved = state.to_bytes(scene);
            if report.shots == 2 { Flow::Stop } else { Flow::Continue }
        })
        .unwrap();
    assert_eq!(reason, StopReason::Interrupted);
    let (scene, state) = ProgressiveState::from_bytes(&saved, &base).unwrap();
    assert!(scene.elements().patches().len() > base.elements().patches().len(), "split before the stop");
    let mut second = AdaptiveRefinement::resume(scene, kind, options, state.clone()).unwrap();
    second.run(&rule, |_, _, _| Flow::Continue).unwrap();
    assert_eq!(second.scene().elements(), whole.scene().elements());
    assert_eq!(second.state(), whole.state());
    // Other options are refused.
    let other = AdaptiveRefinement::resume(base, kind, None, state).err();
    assert!(matches!(other, Some(CheckpointError::OtherOptions { .. })), "{other:?}");
}
