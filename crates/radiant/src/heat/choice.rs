//! The solver chosen by problem size (Rushmeier, Baum & Hall 1991): the
//! conventional route stores all N² factors and solves the system directly,
//! O(N²) memory and O(N³) time; computing one row of factors at a time and
//! using it at once in a Gauss-Seidel sweep needs O(N) memory, the row
//! being dropped after its update, at O(N²) time per sweep. Small systems
//! are solved directly (exact, and faster while the matrix is small);
//! above [`DIRECT_MAX_NODES`] nodes, by the row-at-a-time Gauss-Seidel.

use super::direct::direct_memory_bytes;
use super::result::Method;

/// Most nodes solved directly by the size-based choice: the direct solve's
/// two N x N matrices then take at most 16 N² bytes = 256 MiB (the
/// default limit of [`super::SolveOptions::max_direct_nodes`]). Measured
/// on the test box at 4056 patch nodes (docs/BENCHMARKS-heat.md), the
/// direct solve is still the faster (its LU is O(N³) but the sweeps
/// recompute all N rows each time); its memory is what rules it out.
pub const DIRECT_MAX_NODES: usize = 4096;

/// The solver for `nodes` unknowns: [`Method::Direct`] up to
/// [`DIRECT_MAX_NODES`], [`Method::GaussSeidel`] above.
pub fn method_for_size(nodes: usize) -> Method {
    if nodes <= DIRECT_MAX_NODES { Method::Direct } else { Method::GaussSeidel }
}

/// One line saying what the size-based choice picked and why.
pub fn size_choice_note(nodes: usize) -> String {
    let mib = |n: usize| direct_memory_bytes(n) as f64 / (1u64 << 20) as f64;
    match method_for_size(nodes) {
        Method::Direct => format!(
            "solver chosen by size: direct ({nodes} nodes <= {DIRECT_MAX_NODES}; its matrices take {:.1} MiB)",
            mib(nodes)
        ),
        _ => format!(
            "solver chosen by size: row-at-a-time Gauss-Seidel, O(N) memory ({nodes} nodes > {DIRECT_MAX_NODES}; \
             a direct solve would take {:.1} MiB)",
            mib(nodes)
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_systems_are_solved_directly_large_ones_row_by_row() {
        assert_eq!(method_for_size(1), Method::Direct);
        assert_eq!(method_for_size(DIRECT_MAX_NODES), Method::Direct);
        assert_eq!(method_for_size(DIRECT_MAX_NODES + 1), Method::GaussSeidel);
        assert!(direct_memory_bytes(DIRECT_MAX_NODES) <= 256 << 20);
        assert_eq!(DIRECT_MAX_NODES, super::super::SolveOptions::default().max_direct_nodes);
        assert!(size_choice_note(10).contains("direct"));
        assert!(size_choice_note(100_000).contains("Gauss-Seidel"));
    }
}
