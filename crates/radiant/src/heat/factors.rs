//! Exchange factors between the nodes of a net-radiation problem.
//!
//! Nodes are surfaces (one radiosity per surface, the textbook model) or
//! patches. Surface factors are area-weighted sums of patch factors,
//!
//! F_IJ = Σ_{i∈I} A_i Σ_{j∈J} F_ij / A_I,
//!
//! computed in one pass over the patch rows and kept (S² doubles). Patch
//! factors are kept too when the matrix is small enough; otherwise every
//! solver asks the engine for the rows it needs, one per thread (Rushmeier,
//! Baum & Hall 1991: O(N) memory). A reciprocal engine computes each pair once.
//!
//! In a closed enclosure the kept matrix is corrected to be exactly
//! reciprocal and closed ([`crate::formfactor::repair_exchange`], the least
//! weighted change), so that the heat rates balance; what the raw matrix
//! lacked is reported ([`FactorCorrection`]).

use super::result::{Closure, CorrectionOutcome, FactorCorrection};
use super::specular::{SpecularOptions, SpecularReport, trace};
use crate::formfactor::{FormFactorEngine, FormFactorRow, repair_exchange, visit_rows};
use crate::geom::Mesh;
use crate::progress::Silent;

/// What the unknowns of the problem are.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Nodes {
    /// One node per mesh surface (uniform radiosity and temperature).
    #[default]
    Surfaces,
    /// One node per mesh patch; surface results are totals.
    Patches,
}

/// How the node factors are kept and corrected.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FactorPolicy<'s> {
    /// The geometry is a closed enclosure: correct the kept matrix.
    pub closed: bool,
    /// Keep the patch matrix (patch nodes) instead of recomputing rows.
    pub keep_patch_matrix: bool,
    /// Specular reflectance ρˢ per mesh surface and how to trace, when
    /// some ρˢ > 0: the factors are then the specular exchange factors
    /// E_ij of [`super::specular`] (the matrix is always kept).
    pub specular: Option<(&'s [f64], &'s SpecularOptions)>,
}

/// One thread's buffers for computing rows.
pub(crate) struct RowSlot<W> {
    workspace: W,
    pub row: FormFactorRow,
}

/// Node areas, factor rows and row sums over one engine.
pub(crate) struct NodeFactors<'e, E: FormFactorEngine> {
    engine: &'e E,
    /// Dense node factors (row-major) when kept.
    matrix: Option<Vec<f64>>,
    areas: Vec<f64>,
    surface_of: Vec<u32>,
    row_sums: Vec<f64>,
    closure: Closure,
    correction: FactorCorrection,
    /// A_j − Σ_i A_i (1 - ρˢ_i) F_ij of the raw node factors: the exchange
    /// area node j receives too little (negative: too much) by reciprocity
    /// and closure.
    column_defect: Vec<f64>,
    /// What tracing the specular paths did (specular problems).
    specular: Option<SpecularReport>,
}

impl<'e, E: FormFactorEngine> NodeFactors<'e, E> {
    /// Prepares the nodes: one parallel pass over every patch row (row sums
    /// for the closure, the surface factors or the patch matrix), then the
    /// correction of a kept matrix in a closed enclosure.
    pub fn new(engine: &'e E, nodes: Nodes, policy: FactorPolicy) -> Result<NodeFactors<'e, E>, String> {
        let mesh = engine.mesh();
        let patch_areas: Vec<f64> = mesh.patches().iter().map(|p| p.area).collect();
        let keep = match nodes {
            Nodes::Surfaces => Kept::Surfaces,
            Nodes::Patches if policy.keep_patch_matrix || policy.specular.is_some() => Kept::Patches,
            Nodes::Patches => Kept::Nothing,
        };
        let pass = patch_pass(engine, keep);
        let closure = Closure::from_row_sums(&pass.sums, &patch_areas);
        let (areas, surface_of): (Vec<f64>, Vec<u32>) = match nodes {
            Nodes::Patches => (patch_areas, mesh.patches().iter().map(|p| p.surface).collect()),
            Nodes::Surfaces => (
                mesh.surfaces().iter().map(|s| s.area).collect(),
                (0..mesh.surfaces().len() as u32).collect(),
            ),
        };
        let mut matrix = pass.matrix;
        if let (Kept::Surfaces, Some(m)) = (keep, matrix.as_mut()) {
            // The pass summed exchange areas A_i F_ij; divide by A_I.
            let s = areas.len();
            m.iter_mut().enumerate().for_each(|(k, w)| *w /= areas[k / s.max(1)]);
        }
        // Specular: E = F + S, corrected as G_ij = (1 - ρˢ_j) E_ij over the
        // weights A'_i = (1 - ρˢ_i) A_i, which close and are reciprocal
        // exactly when E is (see super::specular).
        let mut specular = None;
        let mut weights = areas.clone();
        if let (Some((reflectance, options)), Some(m)) = (policy.specular, matrix.as_mut()) {
            let traced = trace(mesh, reflectance, &node_of_patches(mesh, nodes), areas.len(), options)?;
            let kept: Vec<f64> = surface_of.iter().map(|&s| 1.0 - reflectance[s as usize]).collect();
            let n = areas.len();
            for (k, e) in m.iter_mut().enumerate() {
                *e = (*e + traced.exchange_area[k] / areas[k / n]) * kept[k % n];
            }
            weights.iter_mut().zip(&kept).for_each(|(a, k)| *a *= k);
            specular = Some((traced.report, kept));
        }
        let mut correction = FactorCorrection::measure(matrix.as_deref(), &weights, closure, policy.closed);
        let mut column_defect = match &matrix {
            Some(m) => column_defect(m, &weights),
            None => vec![0.0; areas.len()],
        };
        correction.outcome = match (&mut matrix, policy.closed) {
            (_, false) => CorrectionOutcome::Open,
            (None, true) => CorrectionOutcome::RowsRecomputed,
            (Some(m), true) => match repair_exchange(&weights, m) {
                Ok(report) => CorrectionOutcome::Applied { max_change: report.max_change },
                Err(e) => CorrectionOutcome::Failed(format!("{e:?}")),
            },
        };
        let row_sums = match &matrix {
            Some(m) => m.chunks(areas.len().max(1)).map(|r| r.iter().sum()).collect(),
            None => pass.sums,
        };
        let specular = specular.map(|(mut report, kept)| {
            report.closure_before = correction.closure_before;
            report.reciprocity_before = correction.reciprocity_before;
            // Back from G to E (the matrix is kept for specular problems).
            let n = areas.len();
            if let Some(m) = matrix.as_mut() {
                m.iter_mut().enumerate().for_each(|(k, g)| *g /= kept[k % n]);
            }
            column_defect.iter_mut().zip(&kept).for_each(|(d, k)| *d /= k);
            report
        });
        Ok(NodeFactors {
            engine,
            matrix,
            areas,
            surface_of,
            row_sums,
            closure,
            correction,
            column_defect,
            specular,
        })
    }

    pub fn len(&self) -> usize {
        self.areas.len()
    }

    /// Node areas (m²).
    pub fn areas(&self) -> &[f64] {
        &self.areas
    }

    /// The mesh surface of each node.
    pub fn surface_of(&self) -> &[u32] {
        &self.surface_of
    }

    /// What tracing the specular paths did, for specular problems.
    pub fn specular(&self) -> Option<&SpecularReport> {
        self.specular.as_ref()
    }

    /// Σ_j (1 - ρˢ_j) F_ij per node, of the factors the solvers use: the
    /// share of a node's leaving energy that ends on surfaces (the rest
    /// leaves through openings).
    pub fn row_sums(&self) -> &[f64] {
        &self.row_sums
    }

    /// Closure of the raw patch rows.
    pub fn closure(&self) -> Closure {
        self.closure
    }

    /// What the correction found and did.
    pub fn correction(&self) -> &FactorCorrection {
        &self.correction
    }

    /// A_j − Σ_i A_i F_ij of the raw node factors (zeros when the matrix is
    /// not kept).
    pub fn column_defect(&self) -> &[f64] {
        &self.column_defect
    }

    /// Fresh buffers for one thread.
    pub fn slot(&self) -> RowSlot<E::Workspace> {
        RowSlot { workspace: self.engine.workspace(), row: FormFactorRow::new(self.len()) }
    }

    /// Fills `slots[k].row` with the row of node `nodes[k]`, in parallel.
    pub fn rows(&self, nodes: &[usize], slots: &mut [RowSlot<E::Workspace>]) {
        use rayon::prelude::*;
        let fill = |(slot, &i): (&mut RowSlot<E::Workspace>, &usize)| self.row(i, slot);
        if nodes.len() == 1 {
            fill((&mut slots[0], &nodes[0]));
        } else {
            slots.par_iter_mut().zip(nodes.par_iter()).for_each(fill);
        }
    }

    fn row(&self, i: usize, slot: &mut RowSlot<E::Workspace>) {
        match &self.matrix {
            Some(f) => {
                slot.row.clear();
                let s = self.len();
                f[i * s..(i + 1) * s].iter().enumerate().for_each(|(j, &v)| slot.row.add(j, v));
            }
            None => self.engine.row(i, &mut slot.workspace, &mut slot.row),
        }
    }

    /// The whole node matrix, row-major (N² doubles: callers check memory).
    pub fn dense(&self) -> Vec<f64> {
        if let Some(f) = &self.matrix {
            return f.clone();
        }
        patch_pass(self.engine, Kept::Patches).matrix.unwrap_or_default()
    }
}

/// The node of every patch: the patch itself, or its surface.
fn node_of_patches(mesh: &Mesh, nodes: Nodes) -> Vec<u32> {
    match nodes {
        Nodes::Patches => (0..mesh.patches().len() as u32).collect(),
        Nodes::Surfaces => mesh.patches().iter().map(|p| p.surface).collect(),
    }
}

/// A_j − Σ_i A_i F_ij for the row-major matrix `m` over `areas`.
fn column_defect(m: &[f64], areas: &[f64]) -> Vec<f64> {
    let n = areas.len();
    let mut received = vec![0.0; n];
    for (i, row) in m.chunks(n.max(1)).enumerate() {
        received.iter_mut().zip(row).for_each(|(r, f)| *r += areas[i] * f);
    }
    areas.iter().zip(received).map(|(a, r)| a - r).collect()
}

/// Which matrix the pass keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kept {
    Nothing,
    /// S x S sums of A_i F_ij.
    Surfaces,
    /// N x N patch factors F_ij.
    Patches,
}

/// What one pass over the patch rows gives.
struct Pass {
    /// Σ_j F_ij per patch.
    sums: Vec<f64>,
    matrix: Option<Vec<f64>>,
}

/// Every patch row once (the pairs j > i once for a reciprocal engine,
/// with F_ji = A_i F_ij / A_j), in a fixed order, so the sums do not depend
/// on the thread count.
fn patch_pass<E: FormFactorEngine>(engine: &E, keep: Kept) -> Pass {
    let mesh = engine.mesh();
    let patches = mesh.patches();
    let (n, s) = (patches.len(), mesh.surfaces().len());
    let mut sums = vec![0.0; n];
    let mut matrix = match keep {
        Kept::Nothing => None,
        Kept::Surfaces => Some(vec![0.0; s * s]),
        Kept::Patches => Some(vec![0.0; n * n]),
    };
    let upper = engine.reciprocal();
    // Silent: the solvers' bars count the rows the engine computes.
    let _ = visit_rows(engine, upper, &Silent, &mut |i, row| {
        let a_i = patches[i].area;
        for (j, f) in row.nonzeros() {
            if upper && j <= i {
                continue;
            }
            sums[i] += f;
            let back = a_i * f / patches[j].area;
            if upper {
                sums[j] += back;
            }
            match (keep, matrix.as_mut()) {
                (Kept::Surfaces, Some(m)) => {
                    let (from, to) = (patches[i].surface as usize, patches[j].surface as usize);
                    m[from * s + to] += a_i * f;
                    if upper {
                        m[to * s + from] += a_i * f;
                    }
                }
                (Kept::Patches, Some(m)) => {
                    m[i * n + j] = f;
                    if upper {
                        m[j * n + i] = back;
                    }
                }
                _ => {}
            }
        }
    });
    Pass { sums, matrix }
}
