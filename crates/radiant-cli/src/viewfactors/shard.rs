//! `radiant viewfactors --shard I/N` and the merge of its parts.
//!
//! A matrix held whole (every output format) is sharded by **patch rows**:
//! shard I computes the patch rows of its block (contiguous in patch
//! order, balanced by the pairs each row evaluates: N - 1 - i for the
//! upper rows of a reciprocal engine, N - 1 otherwise) and stores each
//! row's partial sums per receiving surface (what a single run adds to
//! the cells, [`PatchTable::partials`]; at most one per surface, however
//! finely the surfaces are subdivided) bit-exactly, with the mesh's
//! surface and patch table. The merge adds them into the surface sums in
//! the single run's [`row_order`], so the sums, and the file written from
//! them, are the single run's bit for bit.
//!
//! A matrix streamed to a sparse `.npz` (too large to hold) is sharded by
//! **surface rows**, balanced by patch count (each patch row costs about
//! the same, N pairs): each shard stores its surface rows' entries kept
//! by `--threshold`, and the merge writes them in order through the same
//! writer a single run uses.

use super::stream;
use crate::engines::{AnyEngine, EngineVisitor};
use crate::failure::{InputContext, Stopped, bad_input_msg};
use crate::progress::Bar;
use crate::shard::{Fnv, Header, Part, PartWriter, Shard, balanced_range};
use anyhow::{Context, Result};
use radiant::formfactor::{
    FormFactorEngine, PatchTable, SurfaceMatrix, SurfacePartial, SurfaceSums, row_order, visit_rows_in,
};
use radiant::geom::Mesh;
use std::path::Path;

/// What a patch-row part holds.
pub const PATCH_ROWS: &str = "patch rows";
/// What a streamed (sparse) part holds.
pub const SURFACE_ROWS: &str = "surface rows";

/// Computes shard `shard` of `engine`'s matrix into the part at `path`.
/// `header` carries the run's fingerprint and options; the rows are
/// filled in here.
pub fn compute(
    engine: &AnyEngine,
    patches: &Mesh,
    streamed: bool,
    (threshold, repair): (f64, bool),
    (shard, path): (Shard, &Path),
    mut header: Header,
    quiet: bool,
) -> Result<Header> {
    let n = patches.patches().len();
    if streamed {
        let costs: Vec<u64> = surface_patch_counts(patches).iter().map(|&c| c * n as u64).collect();
        let rows = balanced_range(&costs, shard);
        header.units = SURFACE_ROWS.into();
        (header.start, header.end, header.total) = (rows.start as u64, rows.end as u64, costs.len() as u64);
        let mut part = PartWriter::create(path, &header)?;
        write_names(&mut part, patches)?;
        part.f64(threshold)?;
        let bar = Bar::new(costs[rows.clone()].iter().sum::<u64>() as usize / n.max(1), "patch rows", quiet);
        let mut sink = |entries: &[(usize, f64)]| {
            let kept: Vec<&(usize, f64)> =
                entries.iter().filter(|(_, v)| !(*v == 0.0 || v.abs() < threshold)).collect();
            part.u64(kept.len() as u64)?;
            kept.iter().try_for_each(|&&(j, v)| part.u32(j as u32).and_then(|()| part.f64(v)))
        };
        let done = stream::surface_rows(engine, patches, rows, &bar, &mut sink);
        bar.finish();
        done.map_err(interrupted)??;
        part.finish()?;
    } else {
        let upper = engine.visit(Reciprocal);
        let table = PatchTable::of_mesh(patches, upper);
        let costs: Vec<u64> =
            (0..n).map(|i| if upper { (n - 1 - i) as u64 } else { n as u64 - 1 } + 1).collect();
        let rows = balanced_range(&costs, shard);
        header.units = PATCH_ROWS.into();
        (header.start, header.end, header.total) = (rows.start as u64, rows.end as u64, n as u64);
        let mut part = PartWriter::create(path, &header)?;
        write_names(&mut part, patches)?;
        for s in patches.surfaces() {
            part.f64(s.area)?;
        }
        for p in patches.patches() {
            part.u32(p.surface)?;
            part.f64(p.area)?;
        }
        part.u32(upper as u32)?;
        part.f64(threshold)?;
        part.u32(repair as u32)?;
        let bar = Bar::new(rows.len(), "patch rows", quiet);
        let order: Vec<usize> = rows.collect();
        let done = patch_rows(engine, &table, &order, &bar, &mut part);
        bar.finish();
        done.map_err(interrupted)??;
        part.finish()?;
    }
    Ok(header)
}

/// Whether the engine computes each pair once (upper rows).
struct Reciprocal;

impl EngineVisitor for Reciprocal {
    type Output = bool;
    fn visit<E: FormFactorEngine>(self, engine: &E) -> bool {
        engine.reciprocal()
    }
}

fn interrupted(e: radiant::formfactor::Interrupted) -> anyhow::Error {
    Stopped(format!("interrupted: view factors {e}; no part was written (run the shard again)")).into()
}

/// Patches of each surface.
fn surface_patch_counts(mesh: &Mesh) -> Vec<u64> {
    let mut counts = vec![0u64; mesh.surfaces().len()];
    mesh.patches().iter().for_each(|p| counts[p.surface as usize] += 1);
    counts
}

fn write_names(part: &mut PartWriter, mesh: &Mesh) -> Result<()> {
    part.u64(mesh.surfaces().len() as u64)?;
    mesh.surfaces().iter().try_for_each(|s| part.text(&s.name))
}

/// Computes patch rows `order` and writes each one's partial sums per
/// receiving surface ([`PatchTable::partials`]).
fn patch_rows(
    engine: &AnyEngine,
    table: &PatchTable,
    order: &[usize],
    bar: &Bar,
    part: &mut PartWriter,
) -> Result<Result<()>, radiant::formfactor::Interrupted> {
    struct Rows<'a> {
        table: &'a PatchTable,
        order: &'a [usize],
        bar: &'a Bar,
        part: &'a mut PartWriter,
    }
    impl EngineVisitor for Rows<'_> {
        type Output = Result<Result<()>, radiant::formfactor::Interrupted>;
        fn visit<E: FormFactorEngine>(self, engine: &E) -> Self::Output {
            let mut failure = Ok(());
            let (part, table) = (self.part, self.table);
            visit_rows_in(engine, table.upper, self.order, self.bar, &mut |i, row| {
                let partials = table.partials(i, row.estimates());
                if failure.is_ok() {
                    failure = write_partials(part, &partials);
                }
            })?;
            Ok(failure)
        }
    }
    engine.visit(Rows { table, order, bar, part })
}

/// Bytes of one stored partial: surface u32, four f64.
const PARTIAL_BYTES: usize = 4 + 4 * 8;

fn write_partials(part: &mut PartWriter, partials: &[SurfacePartial]) -> Result<()> {
    part.u64(partials.len() as u64)?;
    for p in partials {
        part.u32(p.surface)?;
        for x in p.forward.iter().chain(&p.reciprocal) {
            part.f64(*x)?;
        }
    }
    Ok(())
}

/// Joins `parts` (sorted by shard, checked to be one complete run) and
/// writes the matrix to `out` in the format its extension names, as the
/// single run would have; returns what was written, for the summary.
pub fn merge(parts: &[Part], out: &Path) -> Result<String> {
    let format = radiant::io::MatrixFormat::from_path(out).input()?;
    match parts[0].header.units.as_str() {
        PATCH_ROWS => {
            let (mut matrix, threshold, repair) = merge_patch_rows(parts)?;
            if repair {
                radiant::formfactor::repair_closure(&mut matrix).context("--repair failed")?;
            }
            let options = radiant::io::MatrixOptions { sparse_threshold: threshold };
            radiant::io::write_matrix(out, matrix.names(), matrix.values(), options).input()?;
            Ok(format!("a {0} x {0} view-factor matrix", matrix.len()))
        }
        SURFACE_ROWS if format != radiant::io::MatrixFormat::Npz => Err(bad_input_msg(format!(
            "{}: these parts hold a matrix too large to hold whole, streamed as sparse rows: merge it to a .npz",
            out.display()
        ))),
        SURFACE_ROWS => merge_surface_rows(parts, out),
        other => Err(bad_input_msg(format!(
            "{}: unknown view-factor part kind {other:?}",
            parts[0].path.display()
        ))),
    }
}

fn merge_patch_rows(parts: &[Part]) -> Result<(SurfaceMatrix, f64, bool)> {
    let mut r = parts[0].reader();
    let names = read_names(&mut r)?;
    let s = names.len();
    let areas = (0..s).map(|_| r.f64()).collect::<Result<Vec<_>>>()?;
    let n = parts[0].header.total as usize;
    let (mut surfaces, mut patch_areas) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..n {
        let surface = r.u32()?;
        if surface as usize >= s {
            return Err(bad_input_msg(format!(
                "{}: corrupt: patch of surface {surface}",
                parts[0].path.display()
            )));
        }
        surfaces.push(surface);
        patch_areas.push(r.f64()?);
    }
    let upper = r.u32()? == 1;
    let threshold = r.f64()?;
    let repair = r.u32()? == 1;
    // Where each patch row's entries start: (part, byte offset).
    let mut rows: Vec<Option<(usize, usize)>> = vec![None; n];
    let mut readers = Vec::with_capacity(parts.len());
    for (k, part) in parts.iter().enumerate() {
        let mut r = part.reader();
        skip_table(&mut r, s, n)?;
        let start = part.payload.len() - r.rest_len();
        let mut at = start;
        for row in rows.iter_mut().take(part.header.end as usize).skip(part.header.start as usize) {
            let m = r.count(PARTIAL_BYTES)?;
            *row = Some((k, at));
            r.skip(m * PARTIAL_BYTES)?;
            at = part.payload.len() - r.rest_len();
        }
        if !r.is_done() {
            return Err(bad_input_msg(format!("{}: corrupt: bytes after the last row", part.path.display())));
        }
        readers.push(part);
    }
    let table = PatchTable { names, surface_areas: areas, patch_surfaces: surfaces, patch_areas, upper };
    let mut sums = SurfaceSums::new(table);
    for i in row_order(n) {
        let (k, at) = rows[i].ok_or_else(|| bad_input_msg(format!("patch row {i} is in no part")))?;
        let mut r = readers[k].reader();
        r.skip(at)?;
        let m = r.count(PARTIAL_BYTES)?;
        let mut partials = Vec::with_capacity(m);
        for _ in 0..m {
            let surface = r.u32()?;
            if surface as usize >= s {
                return Err(bad_input_msg(format!(
                    "{}: corrupt: surface {surface}",
                    readers[k].path.display()
                )));
            }
            let mut x = [0.0; 4];
            for v in &mut x {
                *v = r.f64()?;
            }
            partials.push(SurfacePartial { surface, forward: [x[0], x[1]], reciprocal: [x[2], x[3]] });
        }
        sums.add(i, &partials);
    }
    Ok((sums.finish(), threshold, repair))
}

fn read_names(r: &mut crate::shard::Reader) -> Result<Vec<String>> {
    let s = r.count(8)?;
    (0..s).map(|_| r.text()).collect()
}

/// Skips the surface and patch table at the start of a patch-row payload.
fn skip_table(r: &mut crate::shard::Reader, s: usize, n: usize) -> Result<()> {
    read_names(r)?;
    r.skip(8 * s + 12 * n + 16)
}

fn merge_surface_rows(parts: &[Part], out: &Path) -> Result<String> {
    let mut r = parts[0].reader();
    let names = read_names(&mut r)?;
    let threshold = r.f64()?;
    let rows = names.len();
    let mut writer = radiant::io::NpzWriter::create(out, names, threshold).input()?;
    for part in parts {
        let mut r = part.reader();
        read_names(&mut r)?;
        r.f64()?;
        for _ in part.header.start..part.header.end {
            let m = r.count(12)?;
            let entries =
                (0..m).map(|_| Ok((r.u32()? as usize, r.f64()?))).collect::<Result<Vec<(usize, f64)>>>()?;
            writer
                .write_sparse_row(&entries)
                .map_err(|e| bad_input_msg(format!("{}: {e}", part.path.display())))?;
        }
        if !r.is_done() {
            return Err(bad_input_msg(format!("{}: corrupt: bytes after the last row", part.path.display())));
        }
    }
    let kept = writer.kept();
    writer.finish().input()?;
    Ok(format!("a sparse {rows} x {rows} view-factor matrix of {kept} entries"))
}

/// The header of this run's parts: the fingerprint of the input (file
/// bytes or built-in name), the patches and every option that changes the
/// matrix or its file.
pub fn header(
    args: &super::Args,
    patches: &Mesh,
    options: &crate::engines::MethodOptions,
    streamed: bool,
    shard: Shard,
) -> Result<Header> {
    let text = format!(
        "{options:?} surfaces={:?} non_planar={:?} subdivide={} max_area={:?} threshold={} repair={} streamed={streamed}",
        args.surfaces, args.non_planar, args.subdivide, args.max_area, args.threshold, args.repair
    );
    let mut h = Fnv::default();
    h.text(concat!("radiant viewfactors ", env!("CARGO_PKG_VERSION")));
    match (&args.mesh, &args.builtin) {
        (Some(path), _) => h.file(path)?,
        (None, name) => h.text(name.as_deref().unwrap_or_default()),
    };
    h.text(&text).mesh(patches);
    Ok(Header {
        command: "viewfactors".into(),
        fingerprint: h.hex(),
        options: text,
        shard: shard.index,
        count: shard.count,
        start: 0,
        end: 0,
        total: 0,
        units: String::new(),
    })
}
