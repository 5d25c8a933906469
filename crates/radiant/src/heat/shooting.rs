//! Progressive shooting of unshot radiosity (Southwell relaxation).
//!
//! Every node starts with J_i = e_i + ρ_i h_i, all of it unshot. A shot
//! from node i sends its unshot power ΔJ_i A_i along its row: node j gets
//! irradiance ΔH_j = ΔJ_i A_i F_ij / A_j (= ΔJ_i F_ji by reciprocity) and
//! reflects ρ_j ΔH_j, which joins its radiosity and its unshot radiosity
//! (Cohen, Chen, Wallace & Greenberg 1988).
//! Shooters are taken in order of largest |unshot power|, a block of
//! [`SHOOTERS_PER_BLOCK`] at a time so their rows are computed in parallel;
//! the block does not depend on the thread count, so neither do the
//! results (bit for bit). The
//! residual is max_i |ΔJ_i| / max_i |J_i|, which bounds the Gauss-Seidel
//! residual when the factors are reciprocal.
//!
//! Shooting uses F_ij as the fraction of i's energy arriving at j,
//! gathering uses it as the view of j from i; the two agree when
//! A_i F_ij = A_j F_ji, and differ by the reciprocity error otherwise.

use super::factors::NodeFactors;
use super::gray::{GrayOutcome, GrayState, GraySystem, Observe, max_abs, relative};
use super::result::Termination;
use crate::formfactor::FormFactorEngine;
use crate::progress::Flow;

/// Most shooters chosen at once (their rows computed in parallel); a
/// block is also at most 1/16 of the nodes, so that its shooters are all
/// among the largest unshot powers (a small enclosure shoots one at a
/// time, as Southwell's relaxation does).
const SHOOTERS_PER_BLOCK: usize = 8;

/// Shoots until the residual is at most `tolerance` or `max_shots` are
/// done; `observe` is called after every shot.
pub(crate) fn shoot<E: FormFactorEngine>(
    factors: &NodeFactors<E>,
    system: &GraySystem,
    tolerance: f64,
    max_shots: usize,
    observe: &mut Observe,
) -> GrayOutcome {
    let n = system.len();
    let radiosity: Vec<f64> = (0..n).map(|i| system.source(i)).collect();
    let mut unshot = radiosity.clone();
    let mut state = GrayState { radiosity, irradiance: system.ambient.clone() };
    let areas = factors.areas();
    let block = (n / 16).clamp(1, SHOOTERS_PER_BLOCK);
    let mut slots: Vec<_> = (0..block).map(|_| factors.slot()).collect();
    let mut shots = 0;
    while shots < max_shots {
        if relative(max_abs(&unshot), max_abs(&state.radiosity)) <= tolerance {
            return GrayOutcome { state, iterations: shots, termination: Termination::Converged };
        }
        let shooters = largest_unshot(&unshot, areas, block);
        factors.rows(&shooters, &mut slots[..shooters.len()]);
        for (slot, &i) in slots.iter_mut().zip(&shooters) {
            let power = std::mem::take(&mut unshot[i]) * areas[i];
            for (j, f) in slot.row.nonzeros() {
                let received = power * f / areas[j];
                state.irradiance[j] += received;
                state.radiosity[j] += system.reflectance[j] * received;
                unshot[j] += system.reflectance[j] * received;
            }
            shots += 1;
            let residual = relative(max_abs(&unshot), max_abs(&state.radiosity));
            if observe(shots, residual, &state) == Flow::Stop {
                return GrayOutcome { state, iterations: shots, termination: Termination::Stopped };
            }
        }
    }
    let converged = relative(max_abs(&unshot), max_abs(&state.radiosity)) <= tolerance;
    let termination = if converged { Termination::Converged } else { Termination::IterationLimit };
    GrayOutcome { state, iterations: shots, termination }
}

/// The (at most) `count` nodes with the largest non-zero |ΔJ_i| A_i, largest
/// first.
fn largest_unshot(unshot: &[f64], areas: &[f64], count: usize) -> Vec<usize> {
    let mut chosen: Vec<usize> = Vec::with_capacity(count);
    for _ in 0..count {
        let best = (0..unshot.len())
            .filter(|i| !chosen.contains(i))
            .map(|i| (i, (unshot[i] * areas[i]).abs()))
            .filter(|(_, p)| *p > 0.0)
            .max_by(|a, b| a.1.total_cmp(&b.1));
        match best {
            Some((i, _)) => chosen.push(i),
            None => break,
        }
    }
    chosen
}
