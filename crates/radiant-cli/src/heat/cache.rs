//! The view-factor cache of `radiant heat --cache DIR`: patch factor
//! matrices keyed by a hash of everything that changes them (the patch
//! geometry, its surfaces, the form-factor options and the program
//! version), so re-solving a case with new temperatures or emissivities
//! skips the factors, and a stale entry is never used.
//!
//! File `DIR/viewfactors-<key>.bin`: the magic `RADVF001`, the key (u64),
//! N (u64), N² f64 (row-major F_ij), then an FNV-1a hash of all of it.
//! A file that fails any check is ignored (and rewritten).

use crate::engines::MethodOptions;
use anyhow::{Context, Result};
use radiant::formfactor::DenseEngine;
use radiant::geom::Mesh;
use std::io::Write;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"RADVF001";

/// FNV-1a, 64-bit (Fowler, Noll & Vo).
fn fnv(bytes: &[u8], mut hash: u64) -> u64 {
    for b in bytes {
        hash = (hash ^ *b as u64).wrapping_mul(0x0100_0000_01b3);
    }
    hash
}

const FNV_START: u64 = 0xcbf2_9ce4_8422_2325;

/// The cache key of the patch factors of `mesh` under `options`.
pub fn key(mesh: &Mesh, options: &MethodOptions) -> u64 {
    let mut h = fnv(concat!("radiant-heat-factors ", env!("CARGO_PKG_VERSION")).as_bytes(), FNV_START);
    h = fnv(format!("{options:?}").as_bytes(), h);
    for s in mesh.surfaces() {
        h = fnv(s.name.as_bytes(), h);
        h = fnv(&[0], h);
    }
    for p in mesh.patches() {
        h = fnv(&p.surface.to_le_bytes(), h);
        for v in p.polygon.vertices() {
            for c in [v.x, v.y, v.z] {
                h = fnv(&c.to_le_bytes(), h);
            }
        }
    }
    h
}

/// The cache file for `key` in `dir`.
pub fn path(dir: &Path, key: u64) -> PathBuf {
    dir.join(format!("viewfactors-{key:016x}.bin"))
}

/// The cached factors for `mesh` and `key`, if a valid entry exists.
pub fn load(dir: &Path, key: u64, mesh: &Mesh) -> Option<DenseEngine> {
    let bytes = std::fs::read(path(dir, key)).ok()?;
    let n = mesh.patches().len();
    let header = MAGIC.len() + 16;
    if bytes.len() != header + 8 * n * n + 8 || &bytes[..MAGIC.len()] != MAGIC {
        return None;
    }
    let (body, check) = bytes.split_at(bytes.len() - 8);
    let word = |at: usize| u64::from_le_bytes(body[at..at + 8].try_into().unwrap_or_default());
    if fnv(body, FNV_START).to_le_bytes() != check || word(8) != key || word(16) != n as u64 {
        return None;
    }
    let values = body[header..].chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap_or_default()));
    DenseEngine::new(mesh.clone(), values.collect()).ok()
}

/// Stores the factors (row-major, `patches`²) under `key` (atomically).
pub fn store(dir: &Path, key: u64, factors: &[f64], patches: usize) -> Result<PathBuf> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("creating the cache directory {}", dir.display()))?;
    let mut bytes = Vec::with_capacity(32 + 8 * factors.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&key.to_le_bytes());
    bytes.extend_from_slice(&(patches as u64).to_le_bytes());
    factors.iter().for_each(|f| bytes.extend_from_slice(&f.to_le_bytes()));
    let check = fnv(&bytes, FNV_START);
    bytes.extend_from_slice(&check.to_le_bytes());
    let target = path(dir, key);
    let mut file = radiant::io::AtomicFile::create(&target)?;
    file.write_all(&bytes).with_context(|| format!("writing {}", target.display()))?;
    file.commit()?;
    Ok(target)
}
