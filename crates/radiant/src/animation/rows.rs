//! Receiver-factor rows kept for one frame's geometry, so that a patch's
//! row is rasterised once per frame however often it is used: by the
//! residual shots of the frame, and as the "old" row when the next frame's
//! update takes back what the patch delivered (Chen 1990).
//!
//! A cache only ever holds rows computed on the very system it belongs
//! to, and a row is a deterministic function of the system and the patch,
//! so whether a row comes from the cache or is computed again changes no
//! bit of the result: a resumed sequence, which starts with empty caches,
//! gives the numbers of an uninterrupted one.

use crate::formfactor::FormFactorRow;
use crate::radiosity::{RadiosityScene, Shooter};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// The non-zero factors F_{e→p} of one row, in ascending e.
type Row = Arc<[(u32, f64)]>;

/// Rows of one system by patch, up to a memory budget.
#[derive(Debug)]
pub struct RowCache {
    rows: Mutex<Vec<Option<Row>>>,
    /// Most (element, factor) entries held.
    capacity: usize,
    held: AtomicUsize,
    hits: AtomicUsize,
    misses: AtomicUsize,
}

/// Bytes per cached entry (a u32 index and an f64 factor, padded).
pub const ENTRY_BYTES: usize = 16;

impl RowCache {
    /// An empty cache for `patches` rows holding at most `bytes` of
    /// factors (rows past that are computed each time).
    pub fn new(patches: usize, bytes: usize) -> RowCache {
        RowCache {
            rows: Mutex::new(vec![None; patches]),
            capacity: bytes / ENTRY_BYTES,
            held: AtomicUsize::new(0),
            hits: AtomicUsize::new(0),
            misses: AtomicUsize::new(0),
        }
    }

    fn get(&self, patch: usize) -> Option<Row> {
        let rows = self.rows.lock().unwrap_or_else(|e| e.into_inner());
        rows.get(patch).cloned().flatten()
    }

    fn put(&self, patch: usize, row: &mut FormFactorRow) {
        let entries: Row = row.nonzeros().map(|(e, f)| (e as u32, f)).collect();
        if self.held.load(Ordering::Relaxed) + entries.len() > self.capacity {
            return;
        }
        let mut rows = self.rows.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(slot @ None) = rows.get_mut(patch) {
            self.held.fetch_add(entries.len(), Ordering::Relaxed);
            *slot = Some(entries);
        }
    }

    /// Rows served from the cache so far.
    pub fn hits(&self) -> usize {
        self.hits.load(Ordering::Relaxed)
    }

    /// Rows computed (not found in the cache) so far.
    pub fn misses(&self) -> usize {
        self.misses.load(Ordering::Relaxed)
    }
}

/// A shooter whose rows go through a [`RowCache`] of the system it
/// shoots on.
pub struct CachedShooter<'c, S> {
    pub inner: S,
    pub cache: &'c RowCache,
}

impl<S: Shooter> Shooter for CachedShooter<'_, S> {
    type Workspace = S::Workspace;

    fn workspace(&self) -> S::Workspace {
        self.inner.workspace()
    }

    fn options(&self) -> String {
        self.inner.options()
    }

    fn receiver_factors(
        &self,
        scene: &RadiosityScene,
        patch: usize,
        workspace: &mut S::Workspace,
        received: &mut FormFactorRow,
    ) {
        if let Some(row) = self.cache.get(patch) {
            self.cache.hits.fetch_add(1, Ordering::Relaxed);
            received.clear();
            row.iter().for_each(|&(e, f)| received.add(e as usize, f));
            return;
        }
        self.cache.misses.fetch_add(1, Ordering::Relaxed);
        self.inner.receiver_factors(scene, patch, workspace, received);
        self.cache.put(patch, received);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formfactor::hemicube::HemicubeOptions;
    use crate::geom::Subdivision;
    use crate::radiosity::HemicubeShooter;
    use crate::scene::SurfaceMode;

    #[test]
    fn cached_rows_are_the_computed_rows_bit_for_bit() {
        let mesh =
            crate::scene::cube(SurfaceMode::Groups).subdivided(Subdivision { factor: 2, max_area: None });
        let n = mesh.surfaces().len();
        let emission: Vec<Vec<f64>> = (0..n).map(|s| vec![if s == 0 { 1.0 } else { 0.0 }]).collect();
        let sub = Subdivision { factor: 2, max_area: None };
        let scene = RadiosityScene::new(mesh, sub, &vec![vec![0.5]; n], &emission).unwrap();
        let options = HemicubeOptions { resolution: 24, ..HemicubeOptions::default() };
        let plain = HemicubeShooter::new(&scene, options).unwrap();
        let cache = RowCache::new(scene.patches().patches().len(), 1 << 20);
        let cached = CachedShooter { inner: HemicubeShooter::new(&scene, options).unwrap(), cache: &cache };
        let elements = scene.elements().patches().len();
        let (mut a, mut b) = (FormFactorRow::new(elements), FormFactorRow::new(elements));
        let (mut wa, mut wb) = (plain.workspace(), cached.workspace());
        for round in 0..2 {
            for p in 0..scene.patches().patches().len() {
                plain.receiver_factors(&scene, p, &mut wa, &mut a);
                cached.receiver_factors(&scene, p, &mut wb, &mut b);
                assert_eq!(
                    a.nonzeros().collect::<Vec<_>>(),
                    b.nonzeros().collect::<Vec<_>>(),
                    "round {round}"
                );
            }
        }
        assert_eq!(cache.misses(), scene.patches().patches().len());
        assert_eq!(cache.hits(), scene.patches().patches().len());
        // A cache of no bytes keeps nothing and still gives the rows.
        let empty = RowCache::new(scene.patches().patches().len(), 0);
        let uncached = CachedShooter { inner: plain, cache: &empty };
        uncached.receiver_factors(&scene, 3, &mut wa, &mut a);
        uncached.receiver_factors(&scene, 3, &mut wa, &mut a);
        assert_eq!((empty.hits(), empty.misses()), (0, 2));
    }
}
