//! Uniform spatial subdivision: the scene box split into `nx * ny * nz`
//! equal cells, each listing the triangles whose bounds overlap it. GSII
//! cast all its rays through a 12x12x12 grid (Rushmeier, Patterson & Veerasamy 1993); rays walk
//! the cells they pierce in order with the 3D-DDA of Amanatides & Woo
//! (1987, "A Fast Voxel Traversal Algorithm for Ray Tracing").
//!
//! A triangle spanning several cells is listed in each. Instead of
//! mailboxes, the closest-hit walk keeps the best hit across cells and
//! stops only once that hit lies before the exit of the current cell: every
//! closer hit would lie in a cell already visited.

use super::aabb::{Aabb3f, SlabRay};
use super::triangle::WatertightRay;
use super::{Hit, Ray, RayCaster, Vec3f};

/// GSII's resolution (Rushmeier, Patterson & Veerasamy 1993).
pub const GSII_RESOLUTION: [u32; 3] = [12, 12, 12];

/// Triangles binned into a uniform grid of cells.
#[derive(Clone, Debug)]
pub struct UniformGrid {
    triangles: Vec<[Vec3f; 3]>,
    bounds: Aabb3f,
    resolution: [u32; 3],
    cell_size: Vec3f,
    /// Cell c lists `items[starts[c]..starts[c + 1]]` (compressed rows).
    starts: Vec<u32>,
    items: Vec<u32>,
}

impl UniformGrid {
    /// Bins `triangles` into `resolution` cells (each at least 1) over their
    /// bounding box, padded slightly so flat scenes get a real volume.
    pub fn new(triangles: &[[Vec3f; 3]], resolution: [u32; 3]) -> UniformGrid {
        let resolution = resolution.map(|n| n.max(1));
        let tight = triangles.iter().fold(Aabb3f::EMPTY, |b, t| b.union(Aabb3f::of_triangle(t)));
        let bounds = if tight.is_empty() {
            Aabb3f { min: Vec3f::ZERO, max: Vec3f::ONE }
        } else {
            let pad = Vec3f::splat(1e-4 * (tight.max - tight.min).max_element() + 1e-6);
            Aabb3f { min: tight.min - pad, max: tight.max + pad }
        };
        let cell_size = (bounds.max - bounds.min) / Vec3f::from(resolution.map(|n| n as f32));
        let mut grid = UniformGrid {
            triangles: triangles.to_vec(),
            bounds,
            resolution,
            cell_size,
            starts: Vec::new(),
            items: Vec::new(),
        };
        grid.bin();
        grid
    }

    /// Fills the cell lists (counting pass, then filling pass).
    fn bin(&mut self) {
        let cells = self.resolution.iter().map(|&n| n as usize).product::<usize>();
        let mut counts = vec![0u32; cells + 1];
        self.for_each_overlap(|c, _| counts[c + 1] += 1);
        for c in 0..cells {
            counts[c + 1] += counts[c];
        }
        let mut next = counts.clone();
        let mut items = vec![0u32; counts[cells] as usize];
        self.for_each_overlap(|c, t| {
            items[next[c] as usize] = t;
            next[c] += 1;
        });
        self.starts = counts;
        self.items = items;
    }

    /// Calls `f(cell, triangle)` for every cell a triangle's bounds (widened
    /// by a relative epsilon, to cover rounding at cell faces) overlap.
    fn for_each_overlap(&self, mut f: impl FnMut(usize, u32)) {
        let eps = 1e-5 * self.cell_size;
        for (t, tri) in self.triangles.iter().enumerate() {
            let b = Aabb3f::of_triangle(tri);
            let lo = self.cell_of(b.min - eps);
            let hi = self.cell_of(b.max + eps);
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        f(self.cell_index([x, y, z]), t as u32);
                    }
                }
            }
        }
    }

    /// The cell holding `p`, clamped to the grid.
    fn cell_of(&self, p: Vec3f) -> [u32; 3] {
        let rel = (p - self.bounds.min) / self.cell_size;
        [0, 1, 2].map(|a| (rel[a].max(0.0) as u32).min(self.resolution[a] - 1))
    }

    fn cell_index(&self, [x, y, z]: [u32; 3]) -> usize {
        let [nx, ny, _] = self.resolution.map(|n| n as usize);
        x as usize + nx * (y as usize + ny * z as usize)
    }

    fn cell_triangles(&self, cell: [u32; 3]) -> &[u32] {
        let c = self.cell_index(cell);
        &self.items[self.starts[c] as usize..self.starts[c + 1] as usize]
    }

    /// Walks the cells the ray pierces within `(t_min, t_max)` in order,
    /// calling `visit(cell triangles, cell exit t)` until it returns true.
    fn walk(&self, ray: &Ray, mut visit: impl FnMut(&[u32], f32) -> bool) {
        let slab = SlabRay::new(ray);
        let Some(t_enter) = slab.hit(self.bounds.min, self.bounds.max, ray.t_max) else { return };
        let d = ray.direction;
        let mut cell = self.cell_of(ray.at(t_enter));
        let step = [0, 1, 2].map(|a| if d[a] > 0.0 { 1i64 } else { -1 });
        let delta = [0, 1, 2].map(|a| (self.cell_size[a] * slab.inv_dir[a]).abs());
        let mut next = [0, 1, 2].map(|a| {
            let face = cell[a] + (d[a] > 0.0) as u32;
            let plane = self.bounds.min[a] + face as f32 * self.cell_size[a];
            if d[a] == 0.0 { f32::INFINITY } else { (plane - ray.origin[a]) * slab.inv_dir[a] }
        });
        loop {
            let axis = if next[0] < next[1] {
                if next[0] < next[2] { 0 } else { 2 }
            } else if next[1] < next[2] {
                1
            } else {
                2
            };
            let exit = next[axis];
            if visit(self.cell_triangles(cell), exit) || exit >= ray.t_max {
                return;
            }
            let moved = cell[axis] as i64 + step[axis];
            if moved < 0 || moved >= self.resolution[axis] as i64 {
                return;
            }
            cell[axis] = moved as u32;
            next[axis] += delta[axis];
        }
    }
}

impl RayCaster for UniformGrid {
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let w = WatertightRay::new(ray)?;
        let mut best: Option<Hit> = None;
        self.walk(ray, |cell, exit| {
            for &t in cell {
                let t_max = best.map_or(ray.t_max, |b| b.t);
                if let Some(h) = w.intersect(&self.triangles[t as usize], t_max) {
                    best = Some(Hit { t: h.t, triangle: t, u: h.u, v: h.v });
                }
            }
            best.is_some_and(|b| b.t <= exit)
        });
        best
    }

    fn occluded(&self, ray: &Ray) -> bool {
        let Some(w) = WatertightRay::new(ray) else { return false };
        let mut hit = false;
        self.walk(ray, |cell, _| {
            hit = cell.iter().any(|&t| w.intersect(&self.triangles[t as usize], ray.t_max).is_some());
            hit
        });
        hit
    }
}
