//! Exchange factors between the nodes of a net-radiation problem.
//!
//! Nodes are surfaces (one radiosity per surface, the textbook model) or
//! patches. Surface factors are area-weighted sums of patch factors,
//!
//! F_IJ = Σ_{i∈I} A_i Σ_{j∈J} F_ij / A_I,
//!
//! computed in one pass over the patch rows and kept (S² doubles). Patch
//! factors are never stored: every solver asks the engine for the rows it
//! needs, one per thread (Rushmeier, Baum & Hall 1991: O(N) memory).

use super::result::Closure;
use crate::formfactor::{FormFactorEngine, FormFactorRow};
use rayon::prelude::*;

/// Patches per parallel work item when summing surface factors; fixed so
/// that the floating-point sums do not depend on the thread count.
const CHUNK: usize = 64;

/// What the unknowns of the problem are.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Nodes {
    /// One node per mesh surface (uniform radiosity and temperature).
    #[default]
    Surfaces,
    /// One node per mesh patch; surface results are totals.
    Patches,
}

/// One thread's buffers for computing rows.
pub(crate) struct RowSlot<W> {
    workspace: W,
    pub row: FormFactorRow,
}

/// Node areas, factor rows and row sums over one engine.
pub(crate) struct NodeFactors<'e, E: FormFactorEngine> {
    engine: &'e E,
    /// Dense S x S surface factors (row-major) when nodes are surfaces.
    surface_factors: Option<Vec<f64>>,
    areas: Vec<f64>,
    surface_of: Vec<u32>,
    row_sums: Vec<f64>,
    closure: Closure,
}

impl<'e, E: FormFactorEngine> NodeFactors<'e, E> {
    /// Prepares the nodes: one parallel pass over every patch row (row sums
    /// for the closure check, and the surface factors when `nodes` are
    /// surfaces).
    pub fn new(engine: &'e E, nodes: Nodes) -> NodeFactors<'e, E> {
        let mesh = engine.mesh();
        let patch_areas: Vec<f64> = mesh.patches().iter().map(|p| p.area).collect();
        let (patch_sums, weighted) = patch_pass(engine, nodes == Nodes::Surfaces);
        let closure = Closure::from_row_sums(&patch_sums, &patch_areas);
        match nodes {
            Nodes::Patches => NodeFactors {
                engine,
                surface_factors: None,
                surface_of: mesh.patches().iter().map(|p| p.surface).collect(),
                areas: patch_areas,
                row_sums: patch_sums,
                closure,
            },
            Nodes::Surfaces => {
                let areas: Vec<f64> = mesh.surfaces().iter().map(|s| s.area).collect();
                let s = areas.len();
                let factors: Vec<f64> = weighted.iter().enumerate().map(|(k, w)| w / areas[k / s]).collect();
                let row_sums = factors.chunks(s.max(1)).map(|r| r.iter().sum()).collect();
                NodeFactors {
                    engine,
                    surface_factors: Some(factors),
                    surface_of: (0..s as u32).collect(),
                    areas,
                    row_sums,
                    closure,
                }
            }
        }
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

    /// Σ_j F_ij per node.
    pub fn row_sums(&self) -> &[f64] {
        &self.row_sums
    }

    /// Closure of the patch rows.
    pub fn closure(&self) -> Closure {
        self.closure
    }

    /// Fresh buffers for one thread.
    pub fn slot(&self) -> RowSlot<E::Workspace> {
        RowSlot { workspace: self.engine.workspace(), row: FormFactorRow::new(self.len()) }
    }

    /// Fills `slots[k].row` with the row of node `nodes[k]`, in parallel.
    pub fn rows(&self, nodes: &[usize], slots: &mut [RowSlot<E::Workspace>]) {
        let fill = |(slot, &i): (&mut RowSlot<E::Workspace>, &usize)| self.row(i, slot);
        if nodes.len() == 1 {
            fill((&mut slots[0], &nodes[0]));
        } else {
            slots.par_iter_mut().zip(nodes.par_iter()).for_each(fill);
        }
    }

    fn row(&self, i: usize, slot: &mut RowSlot<E::Workspace>) {
        match &self.surface_factors {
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
        if let Some(f) = &self.surface_factors {
            return f.clone();
        }
        let n = self.len();
        let mut out = vec![0.0; n * n];
        out.par_chunks_mut(n.max(1)).enumerate().for_each_init(
            || self.slot(),
            |slot, (i, dst)| {
                self.row(i, slot);
                dst.copy_from_slice(slot.row.values());
            },
        );
        out
    }
}

/// One chunk's patch row sums and its (surface, Σ A_i F_i,J) partials.
type ChunkSums = (Vec<f64>, Vec<(usize, Vec<f64>)>);

/// Every patch row once: the patch row sums and, if `by_surface`, the
/// surface sums A_i F_ij accumulated into an S x S matrix (row-major).
fn patch_pass<E: FormFactorEngine>(engine: &E, by_surface: bool) -> (Vec<f64>, Vec<f64>) {
    let mesh = engine.mesh();
    let patches = mesh.patches();
    let s = mesh.surfaces().len();
    let n = patches.len();
    let chunks: Vec<ChunkSums> = (0..n)
        .into_par_iter()
        .chunks(CHUNK)
        .map_init(
            || (engine.workspace(), FormFactorRow::new(n)),
            |(workspace, row), chunk| {
                let mut sums = Vec::with_capacity(chunk.len());
                let mut partial: Vec<(usize, Vec<f64>)> = Vec::new();
                for i in chunk {
                    engine.row(i, workspace, row);
                    sums.push(row.sum());
                    if by_surface {
                        let from = patches[i].surface as usize;
                        if partial.last().is_none_or(|(k, _)| *k != from) {
                            partial.push((from, vec![0.0; s]));
                        }
                        if let Some((_, acc)) = partial.last_mut() {
                            let a = patches[i].area;
                            row.nonzeros().for_each(|(j, f)| acc[patches[j].surface as usize] += a * f);
                        }
                    }
                }
                (sums, partial)
            },
        )
        .collect();
    let mut sums = Vec::with_capacity(n);
    let mut weighted = vec![0.0; if by_surface { s * s } else { 0 }];
    for (chunk_sums, partial) in chunks {
        sums.extend(chunk_sums);
        for (from, v) in partial {
            weighted[from * s..(from + 1) * s].iter_mut().zip(v).for_each(|(w, x)| *w += x);
        }
    }
    (sums, weighted)
}
