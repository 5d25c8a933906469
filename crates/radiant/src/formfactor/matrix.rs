//! The surface-to-surface view-factor matrix, computed row by row in
//! parallel from any [`FormFactorEngine`].
//!
//! Patch rows F_i* are aggregated to surface rows as the area-weighted sum
//! (Siegel & Howell's subdivision rules):
//!
//! F_IJ = Σ_{i∈I} (A_i / A_I) Σ_{j∈J} F_ij.
//!
//! Rows are computed in blocks; inside a block in parallel (asking the
//! progress sink before each row whether to stop), and the block is
//! added to the surface matrix in patch order, so the result does not depend
//! on the number of threads. Memory: one patch row and one surface row per
//! thread, one block of sparse surface rows, and the S x S output.

use super::{FormFactorEngine, FormFactorRow};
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
        SurfaceMatrix { names, areas, values }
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

/// Computes the surface matrix of `engine`'s mesh with the current rayon
/// thread pool, reporting progress in patch rows.
pub fn surface_matrix<E: FormFactorEngine>(
    engine: &E,
    progress: &dyn Progress,
) -> Result<SurfaceMatrix, Interrupted> {
    let mesh = engine.mesh();
    let patches = mesh.patches();
    let surfaces = mesh.surfaces();
    let (n, s) = (patches.len(), surfaces.len());
    let mut values = vec![0.0; s * s];
    let block = ROWS_PER_THREAD_PER_BLOCK * rayon::current_num_threads();
    // Asked before every row (rows can take a second each), so a stop is
    // seen within one row; the rest of the block is skipped.
    let stopped = AtomicBool::new(false);
    let stop = |done| stopped.load(Ordering::Relaxed) || progress.advance(done, n) == Flow::Stop;
    let mut start = 0;
    while start < n {
        let end = (start + block).min(n);
        let rows: Vec<Vec<(u32, f64)>> = (start..end)
            .into_par_iter()
            .map_init(
                || (engine.workspace(), FormFactorRow::new(n), SurfaceRow::new(s)),
                |(workspace, row, surface_row), i| {
                    if stop(start) {
                        stopped.store(true, Ordering::Relaxed);
                        return Vec::new();
                    }
                    engine.row(i, workspace, row);
                    let weight = patches[i].area / surfaces[patches[i].surface as usize].area;
                    surface_row.aggregate(row, |j| patches[j].surface, weight)
                },
            )
            .collect();
        if stopped.load(Ordering::Relaxed) {
            return Err(Interrupted { rows_done: start, rows_total: n });
        }
        for (i, entries) in (start..end).zip(rows) {
            let target = &mut values[patches[i].surface as usize * s..][..s];
            for (j, f) in entries {
                target[j as usize] += f;
            }
        }
        start = end;
        if start < n && progress.advance(start, n) == Flow::Stop {
            return Err(Interrupted { rows_done: start, rows_total: n });
        }
    }
    progress.advance(n, n);
    Ok(SurfaceMatrix {
        names: surfaces.iter().map(|x| x.name.clone()).collect(),
        areas: surfaces.iter().map(|x| x.area).collect(),
        values,
    })
}

/// Scratch for summing one patch row into surfaces.
struct SurfaceRow {
    sums: Vec<f64>,
    touched: Vec<u32>,
}

impl SurfaceRow {
    fn new(surfaces: usize) -> SurfaceRow {
        SurfaceRow { sums: vec![0.0; surfaces], touched: Vec::new() }
    }

    /// `weight * Σ_{j∈J} F_ij` for each surface J, sparse, in ascending J.
    fn aggregate(
        &mut self,
        row: &mut FormFactorRow,
        surface_of: impl Fn(usize) -> u32,
        weight: f64,
    ) -> Vec<(u32, f64)> {
        for (j, f) in row.nonzeros() {
            let surface = surface_of(j);
            if self.sums[surface as usize] == 0.0 {
                self.touched.push(surface);
            }
            self.sums[surface as usize] += f;
        }
        self.touched.sort_unstable();
        let out = self.touched.iter().map(|&j| (j, weight * self.sums[j as usize])).collect();
        for &j in &self.touched {
            self.sums[j as usize] = 0.0;
        }
        self.touched.clear();
        out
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
