//! The surface-to-surface view-factor matrix, computed row by row in
//! parallel from any [`FormFactorEngine`].
//!
//! Patch rows F_i* are aggregated to surface rows as the area-weighted sum
//! (Siegel & Howell's subdivision rules):
//!
//! F_IJ = Σ_{i∈I} (A_i / A_I) Σ_{j∈J} F_ij.
//!
//! Rows are computed in blocks; inside a block in parallel (asking the
//! progress sink before each row whether to stop, so a stop is seen
//! within one row), and the block is added to the surface matrix in a
//! fixed order, so the result does not depend on the number of threads.
//! Memory: one block of patch rows and the S x S output.

use super::{FormFactorEngine, FormFactorRow};
use crate::geom::Mesh;
use crate::progress::{Flow, Progress};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Patch rows computed in parallel between two progress reports, per thread.
const ROWS_PER_THREAD_PER_BLOCK: usize = 16;

/// A dense S x S matrix of surface-to-surface view factors F_IJ, with the
/// surfaces' names and areas.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceMatrix {
    names: Vec<String>,
    areas: Vec<f64>,
    values: Vec<f64>,
    /// Per row: the engine's own estimate of Σ_J |error of F_IJ| (zeros
    /// for engines that give none).
    row_errors: Vec<f64>,
}

/// The computation was stopped before every row was done.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("stopped after {rows_done} of {rows_total} patch rows")]
pub struct Interrupted {
    pub rows_done: usize,
    pub rows_total: usize,
}

impl SurfaceMatrix {
    /// A matrix from row-major values; `values.len()` must be `names.len()²`.
    pub fn from_values(names: Vec<String>, areas: Vec<f64>, values: Vec<f64>) -> SurfaceMatrix {
        assert_eq!(names.len(), areas.len());
        assert_eq!(values.len(), names.len() * names.len());
        let row_errors = vec![0.0; names.len()];
        SurfaceMatrix { names, areas, values, row_errors }
    }

    /// Per row I, the engine's estimate of Σ_J |error of F_IJ| (0 where
    /// the engine gives none).
    pub fn row_errors(&self) -> &[f64] {
        &self.row_errors
    }

    /// Number of surfaces S.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// True for a matrix over no surfaces.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Surface names, in row order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Surface areas (length unit squared), in row order.
    pub fn areas(&self) -> &[f64] {
        &self.areas
    }

    /// Row I: F_IJ for every J.
    pub fn row(&self, i: usize) -> &[f64] {
        let s = self.len();
        &self.values[i * s..(i + 1) * s]
    }

    /// Mutable row I.
    pub fn row_mut(&mut self, i: usize) -> &mut [f64] {
        let s = self.len();
        &mut self.values[i * s..(i + 1) * s]
    }

    /// F_IJ.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.values[i * self.len() + j]
    }

    /// The values, row-major.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// All rows in order.
    pub fn rows(&self) -> impl Iterator<Item = &[f64]> {
        self.values.chunks_exact(self.len().max(1))
    }
}

/// The order rows are computed in: a fixed permutation that mixes rows
/// from all over the mesh, so that every block costs about the same (the
/// upper rows of reciprocal engines shrink from N - 1 pairs to none, and
/// neighbouring patches are alike) and progress is even from the start.
/// Row k is (k · stride) mod N with stride coprime to N, near N / φ.
pub fn row_order(n: usize) -> impl Iterator<Item = usize> {
    let mut stride = ((n as f64) * 0.618_033_988_749_895) as usize;
    while n > 1 && gcd(stride.max(1), n) != 1 {
        stride += 1;
    }
    let stride = stride.max(1);
    (0..n).map(move |k| ((k as u128 * stride as u128) % n as u128) as usize)
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// Computes every row of `engine` (only the entries j > i when `upper`)
/// in parallel blocks in [`row_order`], and hands each to `visit` on the
/// calling thread, block by block in that order, so what `visit` builds
/// does not depend on the number of threads. Reports progress in rows.
/// Memory: one block of rows (16 per thread).
pub fn visit_rows<E: FormFactorEngine>(
    engine: &E,
    upper: bool,
    progress: &dyn Progress,
    visit: &mut dyn FnMut(usize, &mut FormFactorRow),
) -> Result<(), Interrupted> {
    let order: Vec<usize> = row_order(engine.mesh().patches().len()).collect();
    visit_rows_in(engine, upper, &order, progress, visit)
}

/// [`visit_rows`] over the rows `order` (each at most once), in that order
/// (streamed output needs patch order).
pub fn visit_rows_in<E: FormFactorEngine>(
    engine: &E,
    upper: bool,
    order: &[usize],
    progress: &dyn Progress,
    visit: &mut dyn FnMut(usize, &mut FormFactorRow),
) -> Result<(), Interrupted> {
    let n = engine.mesh().patches().len();
    let total = order.len();
    let block = ROWS_PER_THREAD_PER_BLOCK * rayon::current_num_threads();
    let mut rows: Vec<FormFactorRow> = Vec::new();
    // Asked before every row (rows can take a second each), so a stop is
    // seen within one row; the rest of the block is skipped.
    let stopped = AtomicBool::new(false);
    for (b, chunk) in order.chunks(block.max(1)).enumerate() {
        let before = b * block;
        let stop = || stopped.load(Ordering::Relaxed) || progress.advance(before, total) == Flow::Stop;
        rows.resize_with(chunk.len().max(rows.len()), || FormFactorRow::new(n));
        rows[..chunk.len()].par_iter_mut().zip(chunk.par_iter()).for_each_init(
            || engine.workspace(),
            |workspace, (row, &i)| {
                if stop() {
                    stopped.store(true, Ordering::Relaxed);
                    return;
                }
                if upper {
                    engine.upper_row(i, workspace, row);
                } else {
                    engine.row(i, workspace, row);
                }
            },
        );
        if stopped.load(Ordering::Relaxed) {
            return Err(Interrupted { rows_done: before, rows_total: total });
        }
        for (row, &i) in rows.iter_mut().zip(chunk) {
            visit(i, row);
        }
        let done = (b * block + chunk.len()).min(total);
        if done < total && progress.advance(done, total) == Flow::Stop {
            return Err(Interrupted { rows_done: done, rows_total: total });
        }
    }
    progress.advance(total, total);
    Ok(())
}

/// Computes the surface matrix of `engine`'s mesh with the current rayon
/// thread pool, reporting progress in patch rows. A reciprocal engine
/// computes each pair once: F_JI gets A_i F_ij / A_J for every j > i.
/// The engine's error estimates, summed the same way, give each surface
/// row's estimated L1 error ([`SurfaceMatrix::row_errors`]).
pub fn surface_matrix<E: FormFactorEngine>(
    engine: &E,
    progress: &dyn Progress,
) -> Result<SurfaceMatrix, Interrupted> {
    let table = PatchTable::of_mesh(engine.mesh(), engine.reciprocal());
    let upper = table.upper;
    let mut sums = SurfaceSums::new(table);
    visit_rows(engine, upper, progress, &mut |i, row| {
        let partials = sums.table().partials(i, row.estimates());
        sums.add(i, &partials);
    })?;
    Ok(sums.finish())
}

/// What the surface sums need of a mesh: each patch's surface and area,
/// each surface's name and area, and whether rows are upper rows (a
/// reciprocal engine's entries j > i only).
#[derive(Clone, Debug, PartialEq)]
pub struct PatchTable {
    pub names: Vec<String>,
    /// Surface areas (length unit squared).
    pub surface_areas: Vec<f64>,
    pub patch_surfaces: Vec<u32>,
    /// Patch areas (length unit squared).
    pub patch_areas: Vec<f64>,
    pub upper: bool,
}

/// Patch row i's contribution to the cells of one surface J: the row's
/// entries into J summed in ascending j, (Σ_j A_i F_ij / A_I, its error
/// estimate) for cell (I, J) and, for upper rows, (Σ_j A_i F_ij / A_J,
/// error) for the reciprocal cell (J, I).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SurfacePartial {
    pub surface: u32,
    pub forward: [f64; 2],
    pub reciprocal: [f64; 2],
}

impl PatchTable {
    pub fn of_mesh(mesh: &Mesh, upper: bool) -> PatchTable {
        let surfaces = mesh.surfaces();
        PatchTable {
            names: surfaces.iter().map(|x| x.name.clone()).collect(),
            surface_areas: surfaces.iter().map(|x| x.area).collect(),
            patch_surfaces: mesh.patches().iter().map(|p| p.surface).collect(),
            patch_areas: mesh.patches().iter().map(|p| p.area).collect(),
            upper,
        }
    }

    /// Patch row `i` (entries (j, F_ij, error of F_ij), ascending j; with
    /// upper rows those with j <= i are skipped) summed per receiving
    /// surface, in ascending surface order.
    pub fn partials(
        &self,
        i: usize,
        entries: impl Iterator<Item = (usize, f64, f64)>,
    ) -> Vec<SurfacePartial> {
        let from = self.patch_surfaces[i] as usize;
        let a_i = self.patch_areas[i];
        let mut out: Vec<SurfacePartial> = Vec::new();
        let mut slot: std::collections::HashMap<u32, usize> = std::collections::HashMap::new();
        for (j, f, e) in entries {
            if self.upper && j <= i {
                continue;
            }
            let to = self.patch_surfaces[j];
            // A surface's patches are usually consecutive: the last slot.
            let k = match out.last() {
                Some(last) if last.surface == to => out.len() - 1,
                _ => *slot.entry(to).or_insert_with(|| {
                    out.push(SurfacePartial { surface: to, ..SurfacePartial::default() });
                    out.len() - 1
                }),
            };
            let (exchange, error) = (a_i * f, a_i * e);
            let p = &mut out[k];
            p.forward[0] += exchange / self.surface_areas[from];
            p.forward[1] += error / self.surface_areas[from];
            if self.upper {
                p.reciprocal[0] += exchange / self.surface_areas[to as usize];
                p.reciprocal[1] += error / self.surface_areas[to as usize];
            }
        }
        out.sort_unstable_by_key(|p| p.surface);
        out
    }
}

/// The sums of [`surface_matrix`]: F_IJ = Σ_{i∈I} A_i Σ_{j∈J} F_ij / A_I
/// (and, for a reciprocal engine's upper rows, F_JI gets A_i F_ij / A_J),
/// each patch row first summed per receiving surface
/// ([`PatchTable::partials`]), those partial sums added to the cells
/// with the rows in [`row_order`]. Partials computed elsewhere (a sharded
/// run) and added in the same order give the same matrix bit for bit.
#[derive(Clone, Debug)]
pub struct SurfaceSums {
    table: PatchTable,
    values: Vec<f64>,
    errors: Vec<f64>,
}

impl SurfaceSums {
    /// Empty sums over the table's surfaces.
    pub fn new(table: PatchTable) -> SurfaceSums {
        let s = table.names.len();
        SurfaceSums { table, values: vec![0.0; s * s], errors: vec![0.0; s] }
    }

    pub fn table(&self) -> &PatchTable {
        &self.table
    }

    /// Adds patch row `i`'s partial sums.
    pub fn add(&mut self, i: usize, partials: &[SurfacePartial]) {
        let s = self.table.names.len();
        let from = self.table.patch_surfaces[i] as usize;
        for p in partials {
            let to = p.surface as usize;
            self.values[from * s + to] += p.forward[0];
            self.errors[from] += p.forward[1];
            if self.table.upper {
                self.values[to * s + from] += p.reciprocal[0];
                self.errors[to] += p.reciprocal[1];
            }
        }
    }

    /// The surface matrix of the rows added.
    pub fn finish(self) -> SurfaceMatrix {
        SurfaceMatrix {
            names: self.table.names,
            areas: self.table.surface_areas,
            values: self.values,
            row_errors: self.errors,
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::formfactor::DenseEngine;
    use crate::geom::{Mesh, Vec3};
    use crate::progress::Silent;

    fn square(x0: f64, side: f64) -> [Vec3; 4] {
        [
            Vec3::new(x0, 0.0, 0.0),
            Vec3::new(x0 + side, 0.0, 0.0),
            Vec3::new(x0 + side, side, 0.0),
            Vec3::new(x0, side, 0.0),
        ]
    }

    /// Two surfaces: "a" of two unit patches, "b" of one patch of area 4.
    pub(crate) fn two_surface_mesh() -> Mesh {
        let mut mesh = Mesh::new();
        let a = mesh.add_surface("a");
        let b = mesh.add_surface("b");
        mesh.add_polygon(a, &square(0.0, 1.0)).unwrap();
        mesh.add_polygon(a, &square(1.0, 1.0)).unwrap();
        mesh.add_polygon(b, &square(5.0, 2.0)).unwrap();
        mesh
    }

    #[test]
    fn aggregates_area_weighted_and_independent_of_threads() {
        let rows = vec![0.0, 0.25, 0.5, 0.125, 0.0, 0.75, 0.1, 0.2, 0.0];
        let engine = DenseEngine::new(two_surface_mesh(), rows).unwrap();
        let m = surface_matrix(&engine, &Silent).unwrap();
        assert_eq!(m.names(), &["a".to_string(), "b".to_string()]);
        // F_aa = (1/2)(0.25) + (1/2)(0.125); F_ab = (1/2)(0.5 + 0.75); F_ba = 0.3.
        assert_eq!(m.get(0, 0), 0.1875);
        assert_eq!(m.get(0, 1), 0.625);
        assert!((m.get(1, 0) - 0.3).abs() < 1e-15);
        assert_eq!(m.get(1, 1), 0.0);
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        assert_eq!(one.install(|| surface_matrix(&engine, &Silent)).unwrap(), m);
    }

    #[test]
    fn stops_when_asked() {
        struct StopNow;
        impl Progress for StopNow {
            fn advance(&self, _: usize, _: usize) -> Flow {
                Flow::Stop
            }
        }
        let mesh = two_surface_mesh().subdivided(crate::geom::Subdivision { factor: 20, max_area: None });
        let n = mesh.patches().len();
        let engine = DenseEngine::new(mesh, vec![0.0; n * n]).unwrap();
        let err = surface_matrix(&engine, &StopNow).unwrap_err();
        assert!(err.rows_done < err.rows_total);
    }
}
