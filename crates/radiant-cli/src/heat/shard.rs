//! `radiant heat --shard I/N`: the form-factor pass of the view-factor
//! cache, split by patch rows (each full row costs about the same, N
//! pairs, so blocks are of equal length). Each part holds its rows' F_ij
//! bit-exactly under the cache key; the merge writes the cache file
//! `DIR/viewfactors-<key>.bin` that a single `radiant heat --cache DIR`
//! run would have stored, byte for byte, and that run then finds it.

use super::{CACHE_LIMIT_BYTES, cache};
use crate::engines::{AnyEngine, EngineVisitor, MethodOptions};
use crate::failure::{Stopped, bad_input_msg};
use crate::progress::Bar;
use crate::shard::{Header, Part, PartWriter, Shard, balanced_range};
use anyhow::Result;
use radiant::formfactor::{DenseEngine, FormFactorEngine, Interrupted, visit_rows_in};
use radiant::geom::Mesh;
use std::path::Path;

/// Computes shard `shard` of the factor matrix of `patches` into the
/// part at `path` (skipped with `resume` when it is already there).
pub fn run(
    patches: &Mesh,
    options: &MethodOptions,
    (shard, path): (Shard, &Path),
    resume: bool,
    common: &crate::Common,
) -> Result<()> {
    let n = patches.patches().len();
    let bytes = DenseEngine::memory_bytes(n);
    if bytes > CACHE_LIMIT_BYTES {
        return Err(bad_input_msg(format!(
            "--shard: the factor cache of {n} patches would take {:.1} GiB, more than the cache holds ({} GiB)",
            bytes as f64 / (1u64 << 30) as f64,
            CACHE_LIMIT_BYTES >> 30
        )));
    }
    let key = cache::key(patches, options);
    let rows = balanced_range(&vec![1; n], shard);
    let header = Header {
        command: "heat".into(),
        fingerprint: format!("{key:016x}"),
        options: format!("{options:?} patches={n}"),
        shard: shard.index,
        count: shard.count,
        start: rows.start as u64,
        end: rows.end as u64,
        total: n as u64,
        units: "patch rows".into(),
    };
    if resume && crate::shard::already_done(path, &header, common.quiet) {
        return Ok(());
    }
    let engine = AnyEngine::new(patches, options)?;
    let mut part = PartWriter::create(path, &header)?;
    part.u64(key)?;
    part.u64(n as u64)?;
    let bar = Bar::heat(rows.len(), common.quiet);
    let order: Vec<usize> = rows.collect();
    let done = engine.visit(Rows { order: &order, bar: &bar, part: &mut part });
    bar.finish();
    done.map_err(|e| {
        Stopped(format!("interrupted: view factors {e}; no part was written (run the shard again)"))
    })??;
    part.finish()?;
    crate::shard::report(&header, path, common.json, common.quiet)
}

/// Writes the full rows `order`, each N f64.
struct Rows<'a> {
    order: &'a [usize],
    bar: &'a Bar,
    part: &'a mut PartWriter,
}

impl EngineVisitor for Rows<'_> {
    type Output = Result<Result<()>, Interrupted>;
    fn visit<E: FormFactorEngine>(self, engine: &E) -> Self::Output {
        let mut failure = Ok(());
        let part = self.part;
        visit_rows_in(engine, false, self.order, self.bar, &mut |_, row| {
            if failure.is_ok() {
                failure = row.values().iter().try_for_each(|&f| part.f64(f));
            }
        })?;
        Ok(failure)
    }
}

/// Joins `parts` (sorted, complete) into the cache directory `dir`.
pub fn merge(parts: &[Part], dir: &Path) -> Result<String> {
    let n = parts[0].header.total as usize;
    let mut factors = Vec::with_capacity(n * n);
    let mut key = None;
    for part in parts {
        let mut r = part.reader();
        let (k, size) = (r.u64()?, r.u64()?);
        let rows = (part.header.end - part.header.start) as usize;
        let corrupt = |why: &str| bad_input_msg(format!("{}: corrupt: {why}", part.path.display()));
        if size as usize != n
            || key.is_some_and(|first| first != k)
            || format!("{k:016x}") != part.header.fingerprint
        {
            return Err(corrupt("its cache key or size does not match its header"));
        }
        key = Some(k);
        if r.rest_len() != rows * n * 8 {
            return Err(corrupt("the payload is not its rows"));
        }
        for _ in 0..rows * n {
            let f = r.f64()?;
            if !(f.is_finite() && f >= 0.0) {
                return Err(corrupt(&format!("a view factor {f}")));
            }
            factors.push(f);
        }
    }
    let stored = cache::store(dir, key.unwrap_or_default(), &factors, n)
        .map_err(|e| bad_input_msg(format!("{}: {e:#}", dir.display())))?;
    Ok(format!(
        "the view-factor cache {} ({n} patches); use it with radiant heat CASE --cache {}",
        stored.display(),
        dir.display()
    ))
}
