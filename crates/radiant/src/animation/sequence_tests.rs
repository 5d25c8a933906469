//! Sequences against physics: incremental frames within the convergence
//! tolerance of solves from scratch, energy balance in every frame, and a
//! still scene giving the same frame again.

use super::*;
use crate::animation::update::shot_radiosity;
use crate::animation::update::tests::{options as hemicube, power_difference, sliding, unshot_power};
use crate::formfactor::FormFactorRow;
use crate::radiosity::Shooter;

fn options(start: Start, stop: f64) -> SequenceOptions {
    SequenceOptions {
        hemicube: hemicube(),
        stop: StopRule { unshot_fraction: stop, ..StopRule::default() },
        start,
        cache_bytes: 64 << 20,
    }
}

fn go(_: &ShotReport, _: &ProgressiveState) -> Flow {
    Flow::Continue
}

/// The largest, over bands, of |emitted - absorbed - unshot - lost| /
/// emitted, where lost = Σ_p S_p (A_p - Σ_e A_e F_{e→p}) is what the
/// shots so far sent past the elements (the factors' closure error): each
/// shot of X from p takes A_p X from the unshot power and gives
/// Σ_e A_e F_{e→p} X to the elements, ρ_e of it as unshot radiosity and
/// 1 - ρ_e absorbed, so the four balance exactly (to rounding).
fn energy_imbalance(system: &RadiosityScene, state: &ProgressiveState) -> f64 {
    let bands = system.bands();
    let elements = system.elements().patches();
    let patches = system.patches().patches();
    let shooter = HemicubeShooter::new(system, hemicube()).unwrap();
    let mut workspace = shooter.workspace();
    let mut row = FormFactorRow::new(elements.len());
    let shot = shot_radiosity(system, state);
    let mut balance = vec![0.0; bands];
    let mut emitted = vec![0.0; bands];
    for (p, patch) in patches.iter().enumerate() {
        for b in 0..bands {
            emitted[b] += patch.area * system.emission(p)[b];
            balance[b] += patch.area * (system.emission(p)[b] - state.unshot[p * bands + b]);
        }
        if shot[p * bands..][..bands].iter().any(|s| *s != 0.0) {
            shooter.receiver_factors(system, p, &mut workspace, &mut row);
            let received: f64 = row.nonzeros().map(|(e, f)| elements[e].area * f).sum();
            for b in 0..bands {
                balance[b] -= shot[p * bands + b] * (patch.area - received);
            }
        }
    }
    for (e, x) in elements.iter().enumerate() {
        let emission = system.emission(system.patch_of(e));
        for b in 0..bands {
            let rho = system.reflectance(e)[b];
            balance[b] -= x.area * (1.0 - rho) / rho * (state.radiosity[e * bands + b] - emission[b]);
        }
    }
    (0..bands).map(|b| balance[b].abs() / emitted[b]).fold(0.0, f64::max)
}

#[test]
fn every_incremental_frame_is_within_the_tolerance_of_a_solve_from_scratch() {
    let (posed, animation) = sliding();
    let mut incremental = Sequence::new(&posed, &animation, options(Start::Incremental, 0.01)).unwrap();
    let mut fresh = Sequence::new(&posed, &animation, options(Start::FromScratch, 0.01)).unwrap();
    let (mut rows_incremental, mut rows_fresh) = (0, 0);
    for k in 0..5 {
        let time = f64::from(k) * 0.25;
        let a = incremental.solve(time, go).unwrap();
        let b = fresh.solve(time, go).unwrap();
        assert_eq!(a.update.is_some(), k > 0);
        assert!(b.update.is_none());
        let (system, x) = incremental.last().unwrap();
        let (_, y) = fresh.last().unwrap();
        assert!(a.unshot_fraction <= 0.01 && b.unshot_fraction <= 0.01);
        // Each within ρ/(1-ρ) of its unshot power of the exact solution
        // (update_tests: every bounce keeps at most ρ_max = 0.6).
        let bound = 0.6 / 0.4 * (unshot_power(system, x) + unshot_power(system, y));
        let difference = power_difference(system, &x.radiosity, &y.radiosity);
        assert!(difference <= bound, "frame {k}: difference {difference:e} W, bound {bound:e} W");
        for state in [x, y] {
            let imbalance = energy_imbalance(system, state);
            assert!(imbalance < 1e-10, "frame {k}: energy imbalance {imbalance:e}");
        }
        if k > 0 {
            rows_incremental += a.rows_rasterised;
            rows_fresh += b.rows_rasterised;
        }
    }
    // The point of the update: the moved frames cost fewer hemi-cubes.
    assert!(rows_incremental < rows_fresh, "{rows_incremental} rows against {rows_fresh}");
}

#[test]
fn a_still_scene_gives_the_same_frame_again_at_no_cost() {
    let (posed, _) = sliding();
    let still = Animation::default();
    for start in [Start::Incremental, Start::FromScratch] {
        let mut sequence = Sequence::new(&posed, &still, options(start, 0.01)).unwrap();
        let first = sequence.solve(0.0, go).unwrap();
        assert!(first.shots > 0);
        let radiosity = sequence.last().unwrap().1.radiosity.clone();
        for k in 1..4 {
            let frame = sequence.solve(f64::from(k) / 24.0, go).unwrap();
            assert_eq!(sequence.last().unwrap().1.radiosity, radiosity, "{start:?} frame {k}");
            if start == Start::Incremental {
                assert_eq!((frame.shots, frame.rows_rasterised), (0, 0), "frame {k}");
                assert_eq!(frame.update.unwrap().reshot_patches, 0);
            }
        }
    }
}

#[test]
fn a_frame_stopped_by_its_observer_keeps_a_consistent_state() {
    let (posed, animation) = sliding();
    let mut sequence = Sequence::new(&posed, &animation, options(Start::Incremental, 1e-4)).unwrap();
    sequence.solve(0.0, go).unwrap();
    let mut seen = 0;
    let frame = sequence
        .solve(0.5, |_, _| {
            seen += 1;
            if seen == 3 { Flow::Stop } else { Flow::Continue }
        })
        .unwrap();
    assert_eq!((frame.reason, frame.shots), (StopReason::Interrupted, 3));
    let (system, state) = sequence.last().unwrap();
    assert!(energy_imbalance(system, state) < 1e-10);
    // A per-frame shot budget counts this frame's shots only.
    let budget = SequenceOptions {
        stop: StopRule { max_shots: Some(5), ..options(Start::Incremental, 0.0).stop },
        ..options(Start::Incremental, 0.0)
    };
    let mut sequence = Sequence::new(&posed, &animation, budget).unwrap();
    for time in [0.0, 0.5] {
        let frame = sequence.solve(time, go).unwrap();
        assert_eq!((frame.reason, frame.shots), (StopReason::ShotBudget, 5));
    }
}
