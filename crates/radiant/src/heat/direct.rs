//! Dense direct solve of the net-radiation system by LU factorisation.
//!
//! (I - diag(ρ) F) J = e + ρ h, then H = F J + h: O(N³) time and O(N²)
//! memory (the conventional method Rushmeier, Baum & Hall 1991 contrast with), for small N and
//! as the reference the iterative solvers are tested against.

use super::factors::NodeFactors;
use super::gray::{GrayOutcome, GrayState, GraySystem};
use super::result::Termination;
use crate::formfactor::FormFactorEngine;
use nalgebra::{DMatrix, DVector};

/// Bytes the direct solve allocates for `nodes` nodes: the factors and the
/// system matrix, 2 x 8 N².
pub fn direct_memory_bytes(nodes: usize) -> u64 {
    16 * (nodes as u64) * (nodes as u64)
}

/// Solves the system exactly (to rounding); `None` when it is singular.
pub(crate) fn solve_direct<E: FormFactorEngine>(
    factors: &NodeFactors<E>,
    system: &GraySystem,
) -> Option<GrayOutcome> {
    let n = system.len();
    let f = factors.dense();
    let a =
        DMatrix::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.0 } - system.reflectance[i] * f[i * n + j]);
    let b = DVector::from_fn(n, |i, _| system.source(i));
    let radiosity: Vec<f64> = a.lu().solve(&b)?.iter().copied().collect();
    let irradiance = (0..n)
        .map(|i| {
            system.ambient[i] + f[i * n..(i + 1) * n].iter().zip(&radiosity).map(|(f, j)| f * j).sum::<f64>()
        })
        .collect();
    Some(GrayOutcome {
        state: GrayState { radiosity, irradiance },
        iterations: 1,
        termination: Termination::Converged,
    })
}
