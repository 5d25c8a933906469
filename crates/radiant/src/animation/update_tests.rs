//! The progressive update against solves from scratch of the new frame.

use super::*;
use crate::animation::motion::{Animation, Motion, Target, Trs, TrsTracks};
use crate::animation::pose::PosedSystem;
use crate::animation::track::{Interpolation, Track};
use crate::formfactor::hemicube::HemicubeOptions;
use crate::geom::{Mesh, Subdivision};
use crate::progress::Flow;
use crate::radiosity::{HemicubeShooter, StopReason, StopRule};
use crate::scene::SurfaceMode;
use glam::DVec3;

/// Adds the box [min, max] as surface `name`, faces outward.
fn add_block(mesh: &mut Mesh, name: &str, min: Vec3, max: Vec3) {
    let s = mesh.add_surface(name);
    for quad in crate::scene::box_polygons(min, max) {
        mesh.add_polygon(s, &quad).unwrap();
    }
}

/// The unit room (walls inward, the ceiling y = 1 emitting), a still
/// block near +x and a block on the floor that slides 0.3 along +x over
/// one second; grey ρ = 0.6 (two bands: 0.6 and 0.3).
pub(crate) fn sliding() -> (PosedSystem, Animation) {
    let mut mesh = crate::scene::cube(SurfaceMode::Groups);
    add_block(&mut mesh, "still", Vec3::new(0.75, 0.0, 0.4), Vec3::new(0.9, 0.3, 0.6));
    add_block(&mut mesh, "slider", Vec3::new(0.1, 0.0, 0.3), Vec3::new(0.3, 0.2, 0.5));
    let n = mesh.surfaces().len();
    let ceiling = mesh.surfaces().iter().position(|s| s.name == "wall_y1").unwrap();
    let emission: Vec<Vec<f64>> =
        (0..n).map(|s| if s == ceiling { vec![1.0, 2.0] } else { vec![0.0, 0.0] }).collect();
    let patches = mesh.subdivided(Subdivision { factor: 3, max_area: None });
    let posed = PosedSystem::new(
        patches,
        Subdivision { factor: 2, max_area: None },
        vec![vec![0.6, 0.3]; n],
        emission,
    )
    .unwrap();
    let translation =
        Track::new(vec![0.0, 1.0], vec![DVec3::ZERO, DVec3::new(0.3, 0.0, 0.0)], Interpolation::Linear)
            .unwrap();
    let tracks =
        TrsTracks { rest: Trs::IDENTITY, translation: Some(translation), rotation: None, scale: None };
    let animation = Animation {
        motions: vec![(Target::Surfaces(vec![(n - 1) as u32]), Motion::about_pivot(tracks, DVec3::ZERO))],
    };
    (posed, animation)
}

pub(crate) fn options() -> HemicubeOptions {
    HemicubeOptions { resolution: 40, ..HemicubeOptions::default() }
}

fn rule(unshot_fraction: f64) -> StopRule {
    StopRule { unshot_fraction, ..StopRule::default() }
}

/// A solve of `system` from scratch to `stop`.
fn from_scratch(system: &RadiosityScene, stop: f64) -> ProgressiveState {
    let shooter = HemicubeShooter::new(system, options()).unwrap();
    let mut prr = ProgressiveRefinement::new(system, &shooter);
    assert_eq!(prr.run(&rule(stop), |_, _| Flow::Continue), StopReason::Converged);
    prr.into_state()
}

/// Frame 0 solved to `stop`, carried to `new` with `carry`, solved to
/// `stop` again.
fn updated(
    old: &RadiosityScene,
    new: &RadiosityScene,
    stop: f64,
    changed: Option<&[bool]>,
) -> (ProgressiveState, UpdateReport) {
    let before = from_scratch(old, stop);
    let (a, b) =
        (HemicubeShooter::new(old, options()).unwrap(), HemicubeShooter::new(new, options()).unwrap());
    let (state, report) = match changed {
        None => carry_over((old, &a), (new, &b), before),
        Some(changed) => carry_over_rows((old, &a), (new, &b), before, changed, None),
    };
    let mut prr = ProgressiveRefinement::resume(new, &b, state);
    let reason = prr.run(&rule(stop), |_, _| Flow::Continue);
    assert!(matches!(reason, StopReason::Converged | StopReason::NothingToShoot));
    (prr.into_state(), report)
}

/// Σ_e A_e Σ_b |x_eb - y_eb| (W).
pub(crate) fn power_difference(system: &RadiosityScene, x: &[f64], y: &[f64]) -> f64 {
    let bands = system.bands();
    let elements = system.elements().patches();
    (0..elements.len())
        .map(|e| {
            elements[e].area * (0..bands).map(|b| (x[e * bands + b] - y[e * bands + b]).abs()).sum::<f64>()
        })
        .sum()
}

/// Σ_p A_p Σ_b |ΔB_pb| (W).
pub(crate) fn unshot_power(system: &RadiosityScene, state: &ProgressiveState) -> f64 {
    (0..system.patches().patches().len()).map(|p| state.unshot_power(system, p)).sum()
}

#[test]
fn the_update_converges_to_the_solve_from_scratch() {
    let (posed, animation) = sliding();
    let old = posed.at(&animation, 0.0).unwrap();
    let new = posed.at(&animation, 0.5).unwrap();
    let (state, report) = updated(&old, &new, 1e-11, None);
    let scratch = from_scratch(&new, 1e-11);
    let scale = scratch.radiosity.iter().fold(0.0f64, |m, b| m.max(b.abs()));
    let worst =
        state.radiosity.iter().zip(&scratch.radiosity).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-8 * scale, "largest difference {worst:e} of {scale:e}");
    assert_eq!(report.moved_patches, 6 * 9);
    assert!(report.reshot_patches > 0 && report.reshot_patches <= report.changed_rows);
    // Some rows of the still block face away from the slider.
    assert!(report.changed_rows < new.patches().patches().len());
}

#[test]
fn at_the_default_tolerance_the_two_differ_by_no_more_than_their_unshot_power_allows() {
    // Each solution is within ρ/(1-ρ) of its unshot power (W) of the exact
    // one (every bounce keeps at most ρ_max of the power, Σ_e A_e F_{e→p}
    // <= A_p), so the two are within the sum of their bounds.
    let (posed, animation) = sliding();
    let old = posed.at(&animation, 0.0).unwrap();
    let new = posed.at(&animation, 1.0).unwrap();
    let (state, _) = updated(&old, &new, 0.01, None);
    let scratch = from_scratch(&new, 0.01);
    let rho: f64 = 0.6;
    let bound = rho / (1.0 - rho) * (unshot_power(&new, &state) + unshot_power(&new, &scratch));
    let difference = power_difference(&new, &state.radiosity, &scratch.radiosity);
    assert!(difference <= bound, "difference {difference:e} W, bound {bound:e} W");
    assert!(state.unshot_fraction(&new) <= 0.01);
}

#[test]
fn shooting_again_only_the_moved_patches_misses_the_shadows() {
    // The still patches that see the slider deliver differently too (it
    // shadows and reflects): leaving their rows alone converges elsewhere.
    let (posed, animation) = sliding();
    let old = posed.at(&animation, 0.0).unwrap();
    let new = posed.at(&animation, 1.0).unwrap();
    let moved = moved_patches(&old, &new);
    let (state, _) = updated(&old, &new, 1e-9, Some(&moved));
    let scratch = from_scratch(&new, 1e-9);
    let difference = power_difference(&new, &state.radiosity, &scratch.radiosity);
    assert!(difference > 1e-3 * emitted_power(&new), "difference {difference:e} W");
}

#[test]
fn rows_left_alone_are_the_rows_of_the_new_geometry() {
    let (posed, animation) = sliding();
    let old = posed.at(&animation, 0.0).unwrap();
    let new = posed.at(&animation, 1.0).unwrap();
    let changed = changed_rows(&old, &new);
    let (a, b) =
        (HemicubeShooter::new(&old, options()).unwrap(), HemicubeShooter::new(&new, options()).unwrap());
    let (mut wa, mut wb) = (a.workspace(), b.workspace());
    let n = new.elements().patches().len();
    let (mut ra, mut rb) = (FormFactorRow::new(n), FormFactorRow::new(n));
    let mut still = 0;
    for p in (0..changed.len()).filter(|&p| !changed[p]) {
        a.receiver_factors(&old, p, &mut wa, &mut ra);
        b.receiver_factors(&new, p, &mut wb, &mut rb);
        for (x, y) in ra.values().iter().zip(rb.values()) {
            assert!((x - y).abs() <= 1e-12 * x.abs().max(1e-300), "patch {p}: {x} vs {y}");
        }
        still += 1;
    }
    assert!(still >= 9, "the still block's +x face (9 patches) faces away from the slider");
}

#[test]
fn shot_radiosity_is_what_the_patches_shot() {
    let (posed, _) = sliding();
    let system = posed.rest().clone();
    let shooter = HemicubeShooter::new(&system, options()).unwrap();
    let mut prr = ProgressiveRefinement::new(&system, &shooter);
    assert!(shot_radiosity(&system, prr.state()).iter().all(|s| *s == 0.0));
    let first = prr.next_shooter().unwrap();
    let shot = prr.shoot(first);
    let second = prr.next_shooter().unwrap();
    let shot2 = prr.shoot(second);
    let s = shot_radiosity(&system, prr.state());
    for b in 0..2 {
        assert!((s[first * 2 + b] - shot[b]).abs() <= 1e-12 * shot[b].abs().max(1.0));
        assert!((s[second * 2 + b] - shot2[b]).abs() <= 1e-12 * shot2[b].abs().max(1.0));
    }
    let others = (0..system.patches().patches().len()).filter(|p| *p != first && *p != second);
    assert!(others.flat_map(|p| [s[p * 2], s[p * 2 + 1]]).all(|x| x == 0.0));
}

#[test]
fn windowed_rows_give_the_update_of_whole_rows() {
    // Chen 1990: the rows among the elements that can win a pixel the
    // slider covers change as the whole rows do, pixel by pixel; the two
    // updates differ by rounding only, with far fewer elements drawn.
    let (posed, animation) = sliding();
    let old = posed.at(&animation, 0.0).unwrap();
    let new = posed.at(&animation, 0.4).unwrap();
    let before = from_scratch(&old, 0.01);
    let (a, b) =
        (HemicubeShooter::new(&old, options()).unwrap(), HemicubeShooter::new(&new, options()).unwrap());
    let (whole, whole_report) = carry_over((&old, &a), (&new, &b), before.clone());
    let (windowed, report) = carry_over_windowed((&old, &a), (&new, &b), before, options()).unwrap();
    assert_eq!(report.reshot_patches, whole_report.reshot_patches);
    assert!(report.windowed_patches <= report.reshot_patches);
    let elements = new.elements().patches().len();
    assert!(report.windowed_patches > 0);
    assert!(
        report.windowed_elements < report.windowed_patches * elements / 2,
        "{} elements drawn for {} patches of {elements}",
        report.windowed_elements,
        report.windowed_patches
    );
    let scale = whole.radiosity.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (x, y) in [(&whole.radiosity, &windowed.radiosity), (&whole.unshot, &windowed.unshot)] {
        let worst = x.iter().zip(y).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-12 * scale, "largest difference {worst:e} of {scale:e}");
    }
}
