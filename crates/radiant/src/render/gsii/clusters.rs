//! Clusters of complex surfaces (Rushmeier, Patterson & Veerasamy 1993,
//! section 3.2 "Clusters of Small Surfaces"; the crude/detailed object
//! descriptions of the report's introduction).
//!
//! A cluster is given by the scene, as in the paper's modeller: complex
//! surfaces whose names share the part before the first `/` (an OBJ group
//! `plant/leaf_12`, a recipe part `plant/...`) are one object. The others
//! are clustered automatically, bottom up (the paper's future work): two
//! complex surfaces are linked when their bounding boxes come within the
//! link distance `r_close / 4` along every axis, and a cluster is a
//! connected set of links (single linkage, found with a uniform grid of
//! cells of that size, so it does not depend on surface order). A cluster
//! whose surfaces add up to less than `A_min` is a small isolated group
//! and is dropped from the simplified scene, like an isolated complex
//! surface.

use super::classes::{SurfaceClass, Thresholds};
use crate::geom::{Aabb, SurfaceId};
use crate::scene::Scene;
use std::collections::{BTreeMap, HashMap};

/// Complex surfaces replaced together by one box.
#[derive(Clone, Debug, PartialEq)]
pub struct Cluster {
    /// The group name, or `auto_<k>` for a cluster found automatically.
    pub name: String,
    /// Its surfaces, ascending.
    pub surfaces: Vec<SurfaceId>,
    /// True when the scene's names gave it.
    pub from_group: bool,
    /// Total area of its surfaces.
    pub area: f64,
}

/// The clusters of the complex surfaces and the complex surfaces dropped
/// (isolated, or in a cluster under `A_min`), both in a fixed order.
pub fn find_clusters(
    scene: &Scene,
    classes: &[SurfaceClass],
    t: &Thresholds,
    auto: bool,
) -> (Vec<Cluster>, Vec<SurfaceId>) {
    let surfaces = scene.mesh().surfaces();
    let mut groups: BTreeMap<&str, Vec<SurfaceId>> = BTreeMap::new();
    let mut loose = Vec::new();
    for (s, class) in classes.iter().enumerate() {
        if *class != SurfaceClass::Complex {
            continue;
        }
        match surfaces[s].name.split_once('/') {
            Some((group, _)) if !group.is_empty() => groups.entry(group).or_default().push(s as SurfaceId),
            _ => loose.push(s as SurfaceId),
        }
    }
    let area = |members: &[SurfaceId]| members.iter().map(|&s| surfaces[s as usize].area).sum::<f64>();
    let mut candidates: Vec<Cluster> = groups
        .into_iter()
        .map(|(name, members)| Cluster {
            name: name.into(),
            area: area(&members),
            surfaces: members,
            from_group: true,
        })
        .collect();
    if auto {
        let sets = link(&surface_bounds(scene), &loose, 0.25 * t.r_close);
        candidates.extend(sets.into_iter().enumerate().map(|(k, members)| Cluster {
            name: format!("auto_{k}"),
            area: area(&members),
            surfaces: members,
            from_group: false,
        }));
    } else {
        candidates.extend(loose.iter().map(|&s| Cluster {
            name: surfaces[s as usize].name.clone(),
            surfaces: vec![s],
            from_group: false,
            area: surfaces[s as usize].area,
        }));
    }
    let mut dropped = Vec::new();
    let mut kept = Vec::new();
    for c in candidates {
        if c.area < t.a_min {
            dropped.extend_from_slice(&c.surfaces);
        } else {
            kept.push(c);
        }
    }
    dropped.sort_unstable();
    (kept, dropped)
}

/// Bounding box of each surface's polygons.
pub(crate) fn surface_bounds(scene: &Scene) -> Vec<Aabb> {
    let mut bounds = vec![Aabb::EMPTY; scene.mesh().surfaces().len()];
    for p in scene.mesh().patches() {
        let b = &mut bounds[p.surface as usize];
        *b = b.union(p.polygon.bounds());
    }
    bounds
}

/// Single-linkage sets of `members` whose boxes come within `gap` along
/// every axis; each set ascending, the sets by their smallest member.
fn link(bounds: &[Aabb], members: &[SurfaceId], gap: f64) -> Vec<Vec<SurfaceId>> {
    let mut parent: Vec<usize> = (0..members.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let cell = |x: f64| (x / gap.max(f64::MIN_POSITIVE)).floor() as i64;
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (i, &s) in members.iter().enumerate() {
        let b = &bounds[s as usize];
        let (lo, hi) = (b.min - 0.5 * gap, b.max + 0.5 * gap);
        for x in cell(lo.x)..=cell(hi.x) {
            for y in cell(lo.y)..=cell(hi.y) {
                for z in cell(lo.z)..=cell(hi.z) {
                    grid.entry([x, y, z]).or_default().push(i);
                }
            }
        }
    }
    let near = |a: &Aabb, b: &Aabb| (0..3).all(|k| a.min[k] - gap <= b.max[k] && b.min[k] - gap <= a.max[k]);
    for items in grid.values() {
        for (k, &i) in items.iter().enumerate() {
            for &j in &items[k + 1..] {
                let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
                if ri != rj && near(&bounds[members[i] as usize], &bounds[members[j] as usize]) {
                    parent[ri.max(rj)] = ri.min(rj);
                }
            }
        }
    }
    let mut sets: BTreeMap<usize, Vec<SurfaceId>> = BTreeMap::new();
    for (i, &s) in members.iter().enumerate() {
        let r = root(&mut parent, i);
        sets.entry(r).or_default().push(s);
    }
    let mut sets: Vec<Vec<SurfaceId>> = sets.into_values().collect();
    sets.iter_mut().for_each(|s| s.sort_unstable());
    sets.sort_unstable_by_key(|s| s[0]);
    sets
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Vec3;

    fn cube(c: Vec3, h: f64) -> Aabb {
        Aabb { min: c - h, max: c + h }
    }

    #[test]
    fn linking_is_single_linkage_and_order_free() {
        // A chain of three boxes 0.05 apart and one far away.
        let bounds = vec![
            cube(Vec3::ZERO, 0.01),
            cube(Vec3::X * 0.06, 0.01),
            cube(Vec3::X * 0.12, 0.01),
            cube(Vec3::ONE, 0.01),
        ];
        let sets = link(&bounds, &[0, 1, 2, 3], 0.05);
        assert_eq!(sets, vec![vec![0, 1, 2], vec![3]]);
        assert_eq!(link(&bounds, &[3, 2, 1, 0], 0.05), sets);
        assert_eq!(link(&bounds, &[0, 1, 2, 3], 0.03), vec![vec![0], vec![1], vec![2], vec![3]]);
    }
}
