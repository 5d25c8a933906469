//! A view-factor matrix too large to hold, streamed row by row to a
//! sparse `.npz`: patch rows are computed in parallel blocks in patch
//! order, summed into surface rows (a surface's patches are consecutive)
//! and written as they complete, so memory is one block of rows and the
//! file's row pointers, O(N), whatever the number of entries.

use crate::engines::{AnyEngine, EngineVisitor};
use crate::failure::InputContext;
use anyhow::Result;
use radiant::formfactor::{FormFactorEngine, FormFactorRow, Interrupted, visit_rows_in};
use radiant::geom::Mesh;
use radiant::io::NpzWriter;
use radiant::progress::Progress;
use std::ops::Range;
use std::path::Path;

/// What a streamed run wrote.
#[derive(Clone, Debug, serde::Serialize)]
pub struct StreamReport {
    pub rows: usize,
    /// Entries written (at or above the threshold).
    pub kept: u64,
    pub row_sum_min: f64,
    pub row_sum_max: f64,
    /// Largest row mass dropped by the threshold.
    pub dropped_max: f64,
}

/// True when every surface's patches are consecutive in the mesh.
pub fn surfaces_contiguous(mesh: &Mesh) -> bool {
    let mut seen = vec![false; mesh.surfaces().len()];
    let mut last = None;
    for p in mesh.patches() {
        if last != Some(p.surface) {
            if seen[p.surface as usize] {
                return false;
            }
            seen[p.surface as usize] = true;
            last = Some(p.surface);
        }
    }
    true
}

/// Streams the surface matrix of `engine` over `mesh` to the `.npz` at
/// `path`, dropping entries below `threshold`. An interruption (Ctrl-C)
/// leaves no file. The outer error is the interruption; the inner one a
/// write failure.
pub fn to_npz(
    engine: &AnyEngine,
    mesh: &Mesh,
    path: &Path,
    threshold: f64,
    progress: &dyn Progress,
) -> Result<Result<StreamReport>, Interrupted> {
    let names: Vec<String> = mesh.surfaces().iter().map(|s| s.name.clone()).collect();
    let mut writer = match NpzWriter::create(path, names, threshold).input() {
        Ok(w) => w,
        Err(e) => return Ok(Err(e)),
    };
    let all = 0..mesh.surfaces().len();
    let sums =
        match surface_rows(engine, mesh, all, progress, &mut |row| writer.write_sparse_row(row).input())? {
            Ok(sums) => sums,
            Err(e) => return Ok(Err(e)),
        };
    let (rows, kept) = (mesh.surfaces().len(), writer.kept());
    Ok(writer.finish().input().map(|dropped| StreamReport {
        rows,
        kept,
        row_sum_min: sums.0,
        row_sum_max: sums.1,
        dropped_max: dropped.iter().copied().fold(0.0, f64::max),
    }))
}

/// Takes one finished surface row: its entries in ascending column.
pub type RowSink<'a> = dyn FnMut(&[(usize, f64)]) -> Result<()> + 'a;

/// Hands the rows of surfaces `surfaces` (their entries in ascending
/// column) to `sink` in order, each summed from its patch rows; returns
/// the smallest and largest row sum. The outer error is an interruption,
/// the inner one the first failure of `sink` (later rows are not given).
pub fn surface_rows(
    engine: &AnyEngine,
    mesh: &Mesh,
    surfaces: Range<usize>,
    progress: &dyn Progress,
    sink: &mut RowSink,
) -> Result<Result<(f64, f64)>, Interrupted> {
    struct Stream<'a> {
        mesh: &'a Mesh,
        surfaces: Range<usize>,
        progress: &'a dyn Progress,
        sink: &'a mut RowSink<'a>,
    }
    impl EngineVisitor for Stream<'_> {
        type Output = Result<Result<(f64, f64)>, Interrupted>;
        fn visit<E: FormFactorEngine>(self, engine: &E) -> Self::Output {
            stream(engine, self.mesh, self.surfaces, self.progress, self.sink)
        }
    }
    engine.visit(Stream { mesh, surfaces, progress, sink })
}

fn stream<E: FormFactorEngine>(
    engine: &E,
    mesh: &Mesh,
    surfaces: Range<usize>,
    progress: &dyn Progress,
    sink: &mut RowSink,
) -> Result<Result<(f64, f64)>, Interrupted> {
    let mut row = SurfaceRow::new(mesh.surfaces().len());
    let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut failure = None;
    let patches = mesh.patches();
    let order: Vec<usize> =
        (0..patches.len()).filter(|&i| surfaces.contains(&(patches[i].surface as usize))).collect();
    let mut flush = |row: &mut SurfaceRow, failure: &mut Option<anyhow::Error>| {
        let sum = row.sum();
        min = min.min(sum);
        max = max.max(sum);
        let entries = row.take();
        if failure.is_none()
            && let Err(e) = sink(&entries)
        {
            *failure = Some(e);
        }
    };
    visit_rows_in(engine, false, &order, progress, &mut |i, patch_row: &mut FormFactorRow| {
        let surface = patches[i].surface;
        if row.surface.is_some_and(|s| s != surface) {
            flush(&mut row, &mut failure);
        }
        row.add(surface, patches[i].area / mesh.surfaces()[surface as usize].area, patch_row, patches);
    })?;
    if row.surface.is_some() {
        flush(&mut row, &mut failure);
    }
    Ok(match failure {
        Some(e) => Err(e),
        None => Ok((min, max)),
    })
}

/// One surface row being summed from its patch rows.
struct SurfaceRow {
    surface: Option<u32>,
    sums: Vec<f64>,
    touched: Vec<u32>,
}

impl SurfaceRow {
    fn new(surfaces: usize) -> SurfaceRow {
        SurfaceRow { surface: None, sums: vec![0.0; surfaces], touched: Vec::new() }
    }

    /// Adds `weight` × the patch row (summed over each surface's patches).
    fn add(&mut self, surface: u32, weight: f64, row: &mut FormFactorRow, patches: &[radiant::geom::Patch]) {
        self.surface = Some(surface);
        for (j, f) in row.nonzeros() {
            let to = patches[j].surface as usize;
            if self.sums[to] == 0.0 {
                self.touched.push(to as u32);
            }
            self.sums[to] += weight * f;
        }
    }

    fn sum(&self) -> f64 {
        self.touched.iter().map(|&j| self.sums[j as usize]).sum()
    }

    /// The entries in ascending column, and a cleared row.
    fn take(&mut self) -> Vec<(usize, f64)> {
        self.touched.sort_unstable();
        let out = self.touched.iter().map(|&j| (j as usize, self.sums[j as usize])).collect();
        for &j in &self.touched {
            self.sums[j as usize] = 0.0;
        }
        self.touched.clear();
        self.surface = None;
        out
    }
}
