//! The progressive update from one frame to the next: each frame's
//! solution starts from the previous frame's, and only the change is shot
//! (Chen 1990, "Incremental radiosity"; George, Sillion & Greenberg 1990).
//!
//! A progressive-refinement state is fixed by what every patch has shot
//! so far, S_p (W/m² per band), and the geometry's factors F_{e→p}:
//!
//!   B_e = E_e + ρ_e Σ_p F_{e→p} S_p,   ΔB_p = B̄_p - S_p,
//!
//! with B̄_p the area-weighted mean of p's elements (so S_p = B̄_p - ΔB_p
//! can be read back from any state). When objects move, the same S_p
//! with the new factors F' is again such a state, of the new geometry:
//! for every patch whose row F_{·→p} can have changed, shoot -S_p through
//! the old row (take back what it delivered) and +S_p through the new one
//! ([`ProgressiveRefinement::deliver`]), leaving ΔB_p and S_p alone.
//! Receivers gain or lose radiosity and their patches signed unshot
//! radiosity; progressive refinement then shoots the unshot radiosity,
//! negative included, until the stop rule holds, and converges to the
//! new frame's solution as a solve from scratch does.
//!
//! Which rows can change: every row of a moved patch (it sees everything
//! from elsewhere), and the row of a still patch p whose hemisphere the
//! moved geometry enters, in its old or new place. A row of p depends
//! only on what lies in front of p's plane, so when every moved patch,
//! before and after, lies behind that plane (checked on the corners of
//! their bounding boxes), p's row is the same and is not shot again.
//! Patches that never shot (S_p at rounding level) have nothing to take
//! back.
//!
//! [`carry_over_windowed`] re-shoots a still patch through the rows of
//! only the elements its hemi-cube can see change ([`super::window`]);
//! [`carry_over`], through its whole old and new rows, is its slow twin.

use super::rows::{CachedShooter, RowCache};
use super::window::Window;
use crate::formfactor::FormFactorRow;
use crate::formfactor::hemicube::{HemicubeError, HemicubeOptions};
use crate::geom::{Aabb, Vec3};
use crate::radiosity::{ProgressiveRefinement, ProgressiveState, RadiosityScene, Shooter};
use rayon::prelude::*;

/// Rows computed in parallel per step of an update (their deliveries
/// follow in patch order, so the result does not depend on the threads).
const ROW_CHUNK: usize = 32;

/// |S_p| at or below this fraction of |B̄_p| + |ΔB_p| is rounding: the
/// patch never shot.
const NEVER_SHOT: f64 = 1e-12;

/// What an update did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UpdateReport {
    /// Patches that moved.
    pub moved_patches: usize,
    /// Patches whose rows can have changed.
    pub changed_rows: usize,
    /// Of those, patches that had shot and were shot again (two rows each,
    /// old and new).
    pub reshot_patches: usize,
    /// Of those, still patches re-shot through windowed rows
    /// ([`carry_over_windowed`]), and the elements their hemi-cubes drew
    /// (summed over the patches, old and new alike).
    pub windowed_patches: usize,
    pub windowed_elements: usize,
}

/// S_p = B̄_p - ΔB_p: the radiosity each patch has shot so far (W/m², per
/// patch and band), zero where it is at rounding level.
pub fn shot_radiosity(system: &RadiosityScene, state: &ProgressiveState) -> Vec<f64> {
    let bands = system.bands();
    let elements = system.elements().patches();
    let patches = system.patches().patches();
    let mut shot = vec![0.0; patches.len() * bands];
    for (p, patch) in patches.iter().enumerate() {
        for b in 0..bands {
            let mean: f64 =
                system.elements_of(p).map(|e| elements[e].area * state.radiosity[e * bands + b]).sum::<f64>()
                    / patch.area;
            let unshot = state.unshot[p * bands + b];
            let s = mean - unshot;
            if s.abs() > NEVER_SHOT * (mean.abs() + unshot.abs()) {
                shot[p * bands + b] = s;
            }
        }
    }
    shot
}

/// The patches whose polygons differ between the two systems.
fn moved_patches(old: &RadiosityScene, new: &RadiosityScene) -> Vec<bool> {
    let (a, b) = (old.patches().patches(), new.patches().patches());
    a.iter().zip(b).map(|(x, y)| x.polygon.vertices() != y.polygon.vertices()).collect()
}

/// The box around the moved patches of `system`.
fn moved_bounds(system: &RadiosityScene, moved: &[bool]) -> Aabb {
    let patches = system.patches().patches();
    moved.iter().zip(patches).filter(|(m, _)| **m).fold(Aabb::EMPTY, |b, (_, p)| b.union(p.polygon.bounds()))
}

/// True when some corner of `bounds` is not strictly behind the plane
/// through `point` with normal `normal` (by more than `margin`).
fn reaches_front(bounds: &Aabb, point: Vec3, normal: Vec3, margin: f64) -> bool {
    if bounds.is_empty() {
        return false;
    }
    bounds.corners().iter().any(|&corner| (corner - point).dot(normal) >= -margin)
}

/// For each patch, whether its row can differ between `old` and `new`
/// (module docs).
pub fn changed_rows(old: &RadiosityScene, new: &RadiosityScene) -> Vec<bool> {
    let moved = moved_patches(old, new);
    let boxes = [moved_bounds(old, &moved), moved_bounds(new, &moved)];
    let margin = 1e-9 * old.patches().bounds().union(new.patches().bounds()).extent().length();
    old.patches()
        .patches()
        .iter()
        .zip(&moved)
        .map(|(p, &m)| m || boxes.iter().any(|b| reaches_front(b, p.centroid, p.normal, margin)))
        .collect()
}

/// Σ_p A_p Σ_b E_pb of `system` (W): the initial unshot power of a solve
/// from scratch, which the stop rule's fraction is measured against.
pub fn emitted_power(system: &RadiosityScene) -> f64 {
    let patches = system.patches().patches();
    (0..patches.len()).map(|p| patches[p].area * system.emission(p).iter().sum::<f64>()).sum()
}

/// Carries `state`, a progressive state of `old`, to `new` (the same
/// patches and elements, some moved) by shooting only the change (module
/// docs). The shooters give the rows of each system.
pub fn carry_over<A: Shooter, B: Shooter>(
    old: (&RadiosityScene, &A),
    new: (&RadiosityScene, &B),
    state: ProgressiveState,
) -> (ProgressiveState, UpdateReport) {
    let changed = changed_rows(old.0, new.0);
    carry_over_rows(old, new, state, &changed, None)
}

/// [`carry_over`] with the rows of still patches restricted to what the
/// motion can change ([`super::window`], Chen 1990): the same result up
/// to rounding, with hemi-cubes of `options` drawing far fewer elements.
/// The shooters give the whole rows of the patches that moved.
pub fn carry_over_windowed<A: Shooter, B: Shooter>(
    old: (&RadiosityScene, &A),
    new: (&RadiosityScene, &B),
    state: ProgressiveState,
    options: HemicubeOptions,
) -> Result<(ProgressiveState, UpdateReport), HemicubeError> {
    let changed = changed_rows(old.0, new.0);
    let window = Window::new(old.0, new.0, &moved_patches(old.0, new.0), options)?;
    Ok(carry_over_rows(old, new, state, &changed, Some(&window)))
}

/// [`carry_over`] shooting again the patches `changed` marks (and that
/// have shot).
fn carry_over_rows<A: Shooter, B: Shooter>(
    (old, old_shooter): (&RadiosityScene, &A),
    (new, new_shooter): (&RadiosityScene, &B),
    state: ProgressiveState,
    changed: &[bool],
    window: Option<&Window>,
) -> (ProgressiveState, UpdateReport) {
    let bands = new.bands();
    let shot = shot_radiosity(old, &state);
    let todo: Vec<usize> = (0..changed.len())
        .filter(|&p| changed[p] && shot[p * bands..][..bands].iter().any(|s| *s != 0.0))
        .collect();
    let state = ProgressiveState {
        fingerprint: new.fingerprint(),
        initial_unshot_power: emitted_power(new),
        ..state
    };
    let mut prr = ProgressiveRefinement::resume(new, new_shooter, state);
    let elements = new.elements().patches().len();
    let moved = moved_patches(old, new);
    let (mut windowed_patches, mut windowed_elements) = (0, 0);
    for chunk in todo.chunks(ROW_CHUNK) {
        let rows: Vec<(FormFactorRow, FormFactorRow, Option<usize>)> = chunk
            .par_iter()
            .map_init(
                || (old_shooter.workspace(), new_shooter.workspace(), window.map(Window::workspace)),
                |(old_ws, new_ws, window_ws), &p| {
                    let (mut before, mut after) =
                        (FormFactorRow::new(elements), FormFactorRow::new(elements));
                    if let (Some(window), Some(ws), false) = (window, window_ws.as_mut(), moved[p]) {
                        let drawn = window.rows(p, ws, &mut before, &mut after);
                        return (before, after, Some(drawn));
                    }
                    old_shooter.receiver_factors(old, p, old_ws, &mut before);
                    new_shooter.receiver_factors(new, p, new_ws, &mut after);
                    (before, after, None)
                },
            )
            .collect();
        for (&p, (mut before, mut after, drawn)) in chunk.iter().zip(rows) {
            if let Some(drawn) = drawn {
                windowed_patches += 1;
                windowed_elements += drawn;
            }
            let amount = &shot[p * bands..][..bands];
            let negative: Vec<f64> = amount.iter().map(|s| -s).collect();
            prr.deliver(&negative, &mut before);
            prr.deliver(amount, &mut after);
        }
    }
    let report = UpdateReport {
        moved_patches: moved.iter().filter(|m| **m).count(),
        changed_rows: changed.iter().filter(|c| **c).count(),
        reshot_patches: todo.len(),
        windowed_patches,
        windowed_elements,
    };
    (prr.into_state(), report)
}

/// A system with the cache of its rows.
pub struct CachedSystem {
    pub system: RadiosityScene,
    pub cache: RowCache,
}

impl CachedSystem {
    /// `system` with an empty cache of at most `bytes`.
    pub fn new(system: RadiosityScene, bytes: usize) -> CachedSystem {
        let cache = RowCache::new(system.patches().patches().len(), bytes);
        CachedSystem { system, cache }
    }

    /// A shooter on this system through its cache.
    pub fn shooter<S>(&self, inner: S) -> CachedShooter<'_, S> {
        CachedShooter { inner, cache: &self.cache }
    }
}

#[cfg(test)]
#[path = "update_tests.rs"]
pub(crate) mod tests;
