//! Gauss-Seidel gathering with factor rows recomputed in every sweep.
//!
//! The method of Rushmeier, Baum & Hall 1991: rather than storing N² factors and
//! inverting, compute the factors of one node at a time and use them at
//! once in a Gauss-Seidel update,
//!
//! J_i ← (e_i + ρ_i (h_i + Σ_{j≠i} F_ij J_j)) / (1 - ρ_i F_ii),
//!
//! O(N²) time per sweep and O(N) memory per thread. Rows for a block of
//! nodes (one per thread) are computed in parallel, then applied in node
//! order, so the iterates are exactly sequential Gauss-Seidel's whatever
//! the thread count. The residual of a sweep is max_i |ΔJ_i| / max_i |J_i|;
//! the system matrix I - ρF is an M-matrix (row sums of ρF ≤ 1, < 1 at
//! absorbing or open nodes), so the sweeps converge whenever the problem is
//! determined.

use super::factors::NodeFactors;
use super::gray::{GrayOutcome, GrayState, GraySystem, Observe, max_abs, relative};
use super::result::Termination;
use crate::formfactor::FormFactorEngine;
use crate::progress::Flow;

/// Sweeps until the residual is at most `tolerance` or `max_sweeps` pass.
pub(crate) fn gauss_seidel<E: FormFactorEngine>(
    factors: &NodeFactors<E>,
    system: &GraySystem,
    tolerance: f64,
    max_sweeps: usize,
    observe: &mut Observe,
) -> GrayOutcome {
    let n = system.len();
    let mut state = GrayState { radiosity: vec![0.0; n], irradiance: system.ambient.clone() };
    let block = rayon::current_num_threads().clamp(1, n.max(1));
    let mut slots: Vec<_> = (0..block).map(|_| factors.slot()).collect();
    let nodes: Vec<usize> = (0..n).collect();
    for sweep in 1..=max_sweeps {
        let mut change: f64 = 0.0;
        for chunk in nodes.chunks(block) {
            factors.rows(chunk, &mut slots[..chunk.len()]);
            for (slot, &i) in slots.iter_mut().zip(chunk) {
                change = change.max(update(i, slot.row.nonzeros(), system, &mut state));
            }
        }
        let residual = relative(change, max_abs(&state.radiosity));
        if observe(sweep, residual, &state) == Flow::Stop {
            return GrayOutcome { state, iterations: sweep, termination: Termination::Stopped };
        }
        if residual <= tolerance {
            return GrayOutcome { state, iterations: sweep, termination: Termination::Converged };
        }
    }
    GrayOutcome { state, iterations: max_sweeps, termination: Termination::IterationLimit }
}

/// One Gauss-Seidel update of node i from its row; returns |ΔJ_i|.
fn update(
    i: usize,
    row: impl Iterator<Item = (usize, f64)>,
    system: &GraySystem,
    state: &mut GrayState,
) -> f64 {
    let mut gathered = system.ambient[i];
    let mut self_factor = 0.0;
    for (j, f) in row {
        if j == i {
            self_factor = f;
        } else {
            gathered += f * state.radiosity[j];
        }
    }
    let rho = system.reflectance[i];
    let new = (system.emission[i] + rho * gathered) / (1.0 - rho * self_factor);
    state.irradiance[i] = gathered + self_factor * new;
    let change = (new - state.radiosity[i]).abs();
    state.radiosity[i] = new;
    change
}
