//! Radiation form factors between the patches of a mesh.
//!
//! F_ij is the fraction of the energy leaving patch i diffusely that arrives
//! at patch j (Rushmeier, Baum & Hall 1991):
//!
//! F_ij = (1 / A_i) ∫_{A_i} ∫_{A_j} cos θ_i cos θ_j / (π r²) V dA_j dA_i,
//!
//! with V the visibility between the two points. Every engine fills one row
//! F_i* at a time, so a full matrix costs O(N) memory per thread and rows can
//! be streamed, used in Gauss-Seidel sweeps or shot from (Rushmeier, Baum & Hall 1991).

pub mod analytic;
pub mod closed_form;
mod compare;
mod dense;
pub mod exact;
pub mod hemicube;
pub mod hybrid;
pub(crate) mod matrix;
pub mod occluder;
pub mod raycast;
mod repair;
mod row;
pub mod rules;
pub mod shaft;
mod stats;
pub mod visible;

pub use analytic::AnalyticEngine;
pub use compare::{MatrixError, matrix_error};
pub use dense::{DenseEngine, DenseError};
pub use exact::{ExactEngine, ExactOptions};
pub use hemicube::{Coherence, HemicubeEngine, HemicubeError, HemicubeOptions, HemicubeWorkspace};
pub use matrix::{
    Interrupted, PatchTable, SurfaceMatrix, SurfacePartial, SurfaceSums, row_order, surface_matrix,
    visit_rows, visit_rows_in,
};
pub use raycast::RayCastEngine;
pub use repair::{RepairError, RepairReport, RowRepairError, repair_closure, repair_exchange};
pub use row::FormFactorRow;
pub use stats::{MatrixStats, matrix_stats, planar_surfaces};

use crate::geom::Mesh;

/// A way of computing rows of form factors over one mesh.
///
/// Engines are built for a mesh (and whatever acceleration structure they
/// need) and then asked for rows from many threads; each thread owns a
/// [`FormFactorEngine::Workspace`] holding its buffers.
pub trait FormFactorEngine: Sync {
    /// Per-thread scratch memory (item buffers, random streams, ...).
    type Workspace: Send;

    /// The mesh whose patches the rows index.
    fn mesh(&self) -> &Mesh;

    /// Fresh scratch memory for one thread.
    fn workspace(&self) -> Self::Workspace;

    /// Computes the row F_i* for `shooter` = i into `row`, which is cleared
    /// first and has one entry per patch of [`FormFactorEngine::mesh`].
    fn row(&self, shooter: usize, workspace: &mut Self::Workspace, row: &mut FormFactorRow);

    /// True when the engine's factors are reciprocal by construction,
    /// A_i F_ij = A_j F_ji to rounding, so that a full matrix needs only
    /// the pairs j > i ([`FormFactorEngine::upper_row`]).
    fn reciprocal(&self) -> bool {
        false
    }

    /// The entries F_ij with j > `shooter` of the row (others may be left
    /// out). Engines that are [`FormFactorEngine::reciprocal`] compute only
    /// those; the default computes the whole row.
    fn upper_row(&self, shooter: usize, workspace: &mut Self::Workspace, row: &mut FormFactorRow) {
        self.row(shooter, workspace, row);
    }
}
