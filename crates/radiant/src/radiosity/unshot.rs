//! Blocked bookkeeping of the unshot power, so that choosing the next
//! shooter and the unshot fraction cost O(patches / [`BLOCK`]) per shot
//! plus O(blocks a shot touched), not O(patches).
//!
//! Patches are grouped in fixed blocks of [`BLOCK`] consecutive indices;
//! each block keeps Σ_p A_p Σ_b ΔB_pb over its patches (W, summed in index
//! order) and its patch of largest unshot power (lowest index on ties).
//! The total is the sum of the block sums in block order: the same
//! floating-point sum whether recomputed from scratch
//! ([`total_unshot_power`]) or kept up to date, so a resumed run sees
//! exactly the fractions of an uninterrupted one.

use super::{ProgressiveState, RadiosityScene};

/// Patches per block.
pub(super) const BLOCK: usize = 64;

/// Unshot power of patch `p`, summed over bands (W): A_p Σ_b |ΔB_pb|.
/// Unshot radiosity is negative where a progressive update took back more
/// than a patch had received (Chen 1990); shooting it is as urgent as
/// shooting positive radiosity, so the choice of shooter and the unshot
/// fraction count its magnitude. For the non-negative values of a plain
/// run this is the plain sum.
pub(super) fn patch_power(scene: &RadiosityScene, state: &ProgressiveState, p: usize) -> f64 {
    let bands = scene.bands();
    scene.patches().patches()[p].area
        * state.unshot[p * bands..][..bands].iter().map(|u| u.abs()).sum::<f64>()
}

/// Σ A_p ΔB_p over all patches (W), by blocks.
pub(super) fn total_unshot_power(scene: &RadiosityScene, state: &ProgressiveState) -> f64 {
    let patches = scene.patches().patches().len();
    (0..patches.div_ceil(BLOCK)).map(|k| block_stats(scene, state, k).0).sum()
}

/// A block's power sum and its patch of most unshot power (if any is > 0).
fn block_stats(scene: &RadiosityScene, state: &ProgressiveState, k: usize) -> (f64, Option<(usize, f64)>) {
    let end = ((k + 1) * BLOCK).min(scene.patches().patches().len());
    let mut sum = 0.0;
    let mut best: Option<(usize, f64)> = None;
    for p in k * BLOCK..end {
        let power = patch_power(scene, state, p);
        sum += power;
        if power > best.map_or(0.0, |(_, b)| b) {
            best = Some((p, power));
        }
    }
    (sum, best)
}

/// The per-block sums and maxima of one state.
#[derive(Clone, Debug)]
pub(super) struct UnshotBlocks {
    sums: Vec<f64>,
    best: Vec<Option<(usize, f64)>>,
    /// Blocks changed since the last refresh, and a flag per block.
    stale: Vec<usize>,
    is_stale: Vec<bool>,
}

impl UnshotBlocks {
    /// Every block computed from `state`.
    pub fn new(scene: &RadiosityScene, state: &ProgressiveState) -> UnshotBlocks {
        let blocks = scene.patches().patches().len().div_ceil(BLOCK);
        let (sums, best) = (0..blocks).map(|k| block_stats(scene, state, k)).unzip();
        UnshotBlocks { sums, best, stale: Vec::new(), is_stale: vec![false; blocks] }
    }

    /// Notes that the unshot radiosity of patch `p` changed.
    #[inline]
    pub fn touch(&mut self, p: usize) {
        let k = p / BLOCK;
        if !self.is_stale[k] {
            self.is_stale[k] = true;
            self.stale.push(k);
        }
    }

    /// Recomputes the touched blocks from `state`.
    pub fn refresh(&mut self, scene: &RadiosityScene, state: &ProgressiveState) {
        for k in self.stale.drain(..) {
            self.is_stale[k] = false;
            (self.sums[k], self.best[k]) = block_stats(scene, state, k);
        }
    }

    /// Σ A_p ΔB_p (W), equal to [`total_unshot_power`] of the state.
    pub fn total(&self) -> f64 {
        self.sums.iter().sum()
    }

    /// The patch with the most unshot power, the lowest index on ties.
    pub fn best(&self) -> Option<usize> {
        let mut best: Option<(usize, f64)> = None;
        for &(p, power) in self.best.iter().flatten() {
            if power > best.map_or(0.0, |(_, b)| b) {
                best = Some((p, power));
            }
        }
        best.map(|(p, _)| p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formfactor::hemicube::HemicubeOptions;
    use crate::geom::Subdivision;
    use crate::radiosity::{HemicubeShooter, ProgressiveRefinement};
    use crate::scene::SurfaceMode;

    /// The unit cube, 5 x 5 patches per wall (150: three blocks), gray
    /// ρ = 0.6, two walls emitting unequally.
    fn scene() -> RadiosityScene {
        let mesh =
            crate::scene::cube(SurfaceMode::Groups).subdivided(Subdivision { factor: 5, max_area: None });
        let n = mesh.surfaces().len();
        let emission: Vec<Vec<f64>> = (0..n).map(|s| vec![[1.0, 0.0, 0.0, 0.5, 0.0, 0.0][s % 6]]).collect();
        RadiosityScene::new(mesh, Subdivision { factor: 1, max_area: None }, &vec![vec![0.6]; n], &emission)
            .unwrap()
    }

    #[test]
    fn blocks_give_the_linear_scan_maximum_and_the_same_total() {
        let scene = scene();
        assert!(scene.patches().patches().len() > 2 * BLOCK);
        let options = HemicubeOptions { resolution: 32, ..HemicubeOptions::default() };
        let shooter = HemicubeShooter::new(&scene, options).unwrap();
        let mut prr = ProgressiveRefinement::new(&scene, &shooter);
        for _ in 0..60 {
            let powers: Vec<f64> =
                (0..scene.patches().patches().len()).map(|p| prr.unshot_power(p)).collect();
            // The first strict maximum: the lowest index on ties (the
            // emitting wall's equal patches at the start).
            let linear = powers.iter().enumerate().fold(None, |best: Option<(usize, f64)>, (p, &w)| {
                if w > best.map_or(0.0, |b| b.1) { Some((p, w)) } else { best }
            });
            assert_eq!(prr.next_shooter(), linear.map(|b| b.0));
            // Bitwise the state's own (from-scratch) blocked sum.
            assert_eq!(prr.unshot_fraction(), prr.state().unshot_fraction(&scene));
            // And the plain sum up to reordering of 150 positive terms
            // (each partial sum within 150 ε relative).
            let plain = powers.iter().sum::<f64>() / prr.state().initial_unshot_power;
            assert!((prr.unshot_fraction() - plain).abs() <= 150.0 * f64::EPSILON * plain);
            let Some((p, _)) = linear else { break };
            let before = prr.unshot_fraction();
            prr.shoot(p);
            // A closed enclosure absorbs 1 - ρ of every shot.
            assert!(prr.unshot_fraction() < before);
        }
    }
}
