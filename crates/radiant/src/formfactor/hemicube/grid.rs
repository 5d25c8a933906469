//! The uniform spatial grid of the spatial-coherence variant (Rushmeier, Baum & Hall 1991
//! ~560-640): polygons are sorted into a fixed grid over the enclosure's
//! bounds by their bounding boxes; for a shooter only polygons in cells at
//! least partly in front of its plane are sent to the hemi-cube ("If any
//! of the dot products is positive, the grid volume is at least partially
//! in front of the surface"). Per-face culling (the paper's proposal at
//! Rushmeier, Baum & Hall 1991, not built there) is done by the engine per polygon
//! of this list, against each face's frustum planes.
//!
//! Per row a cell is in front when its corner farthest along the normal
//! n is: z_max = n · (corner - eye) >= -tolerance. n · (corner - eye) is
//! affine in the corner's lattice indices, so z_max is a sum of one term
//! per axis, tabulated per row (O(G) work, then one addition chain per
//! cell). This is conservative: a cell with any point in front has its
//! farthest corner in front, so no polygon that could cover a pixel is
//! ever culled.

use super::frame::HemicubeFrame;
use crate::geom::{Aabb, Mesh};

/// Largest number of cells per axis accepted.
pub const MAX_CELLS_PER_AXIS: u32 = 256;

/// Polygons sorted into G x G x G cells over the mesh bounds.
#[derive(Clone, Debug)]
pub struct UniformGrid {
    cells: usize,
    origin: [f64; 3],
    size: [f64; 3],
    /// Patch ids of cell k: `items[starts[k]..starts[k + 1]]`, ascending.
    starts: Vec<u32>,
    items: Vec<u32>,
}

/// Calls `f` with the index of every cell in the inclusive ranges `r`.
fn for_cells(g: usize, r: &[[usize; 2]; 3], mut f: impl FnMut(usize)) {
    for z in r[2][0]..=r[2][1] {
        for y in r[1][0]..=r[1][1] {
            for x in r[0][0]..=r[0][1] {
                f((z * g + y) * g + x);
            }
        }
    }
}

/// Per-row scratch of the grid: which cells are in front of the eye.
#[derive(Clone, Debug, Default)]
pub struct FrontCells {
    terms: [Vec<f64>; 3],
    cells: Vec<bool>,
}

/// The automatic cells per axis: about one cell per polygon,
/// G = round(∛N) clamped to 1..=32. Finer grids cull more behind each
/// face, but the per-row lattice work grows as G³ and polygons straddling
/// cells are listed more than once.
pub fn auto_cells(patches: usize) -> u32 {
    ((patches as f64).cbrt().round() as u32).clamp(1, 32)
}

impl UniformGrid {
    /// Sorts the mesh's patches into `cells`³ cells (1..=[`MAX_CELLS_PER_AXIS`]).
    pub fn new(mesh: &Mesh, cells: u32) -> UniformGrid {
        let g = cells.clamp(1, MAX_CELLS_PER_AXIS) as usize;
        let bounds = mesh.bounds();
        let diagonal = bounds.extent().length().max(f64::MIN_POSITIVE);
        // Pad so no polygon sits on the outer faces, and give flat axes a
        // thickness.
        let pad = 1e-6 * diagonal;
        let origin = (bounds.min - pad).to_array();
        let size = ((bounds.extent() + 2.0 * pad) / g as f64).to_array();
        let mut grid =
            UniformGrid { cells: g, origin, size, starts: vec![0; g * g * g + 1], items: Vec::new() };
        grid.fill(mesh);
        grid
    }

    /// Cells per axis.
    pub fn cells_per_axis(&self) -> usize {
        self.cells
    }

    fn fill(&mut self, mesh: &Mesh) {
        let g = self.cells;
        let ranges: Vec<[[usize; 2]; 3]> =
            mesh.patches().iter().map(|p| self.cell_range(p.polygon.bounds())).collect();
        let mut starts = vec![0u32; g * g * g + 1];
        for r in &ranges {
            for_cells(g, r, |k| starts[k + 1] += 1);
        }
        for k in 0..g * g * g {
            starts[k + 1] += starts[k];
        }
        let mut cursor = starts.clone();
        let mut items = vec![0; starts[g * g * g] as usize];
        for (id, r) in ranges.iter().enumerate() {
            for_cells(g, r, |k| {
                items[cursor[k] as usize] = id as u32;
                cursor[k] += 1;
            });
        }
        self.starts = starts;
        self.items = items;
    }

    /// The inclusive cell index range on each axis that a box overlaps.
    fn cell_range(&self, b: Aabb) -> [[usize; 2]; 3] {
        let (lo, hi) = (b.min.to_array(), b.max.to_array());
        std::array::from_fn(|a| {
            let index = |v: f64| {
                (((v - self.origin[a]) / self.size[a]).floor().max(0.0) as usize).min(self.cells - 1)
            };
            [index(lo[a]), index(hi[a])]
        })
    }

    /// The patch ids listed in cell `k`.
    pub fn cell(&self, k: usize) -> &[u32] {
        &self.items[self.starts[k] as usize..self.starts[k + 1] as usize]
    }

    /// Marks every cell at least partly in front of the plane through
    /// `frame.eye` with normal `frame.n` (within `tolerance`, length unit).
    pub fn classify(&self, frame: &HemicubeFrame, tolerance: f64, front: &mut FrontCells) {
        let g = self.cells;
        let n = frame.n.to_array();
        let origin = frame.to_local(crate::geom::Vec3::from_array(self.origin))[2];
        for (a, terms) in front.terms.iter_mut().enumerate() {
            let step = self.size[a] * n[a];
            let far = usize::from(step > 0.0);
            terms.clear();
            terms.extend((0..g).map(|i| (i + far) as f64 * step));
        }
        let [tx, ty, tz] = &front.terms;
        front.cells.clear();
        for z in tz {
            for y in ty {
                front.cells.extend(tx.iter().map(|x| origin + z + y + x >= -tolerance));
            }
        }
    }
}

impl FrontCells {
    /// Per cell (x fastest, then y, z): in front, from the last
    /// [`UniformGrid::classify`].
    pub fn cells(&self) -> &[bool] {
        &self.cells
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Vec3;

    fn two_quads() -> Mesh {
        let mut m = Mesh::new();
        let s = m.add_surface("s");
        let quad = |x: f64| [x, x + 0.2].map(|a| [Vec3::new(a, 0.0, 0.0), Vec3::new(a, 1.0, 0.0)]);
        for x in [0.0, 0.8] {
            let [[a, b], [c, d]] = quad(x);
            m.add_polygon(s, &[a, c, d, b]).unwrap();
        }
        m
    }

    #[test]
    fn polygons_land_in_the_cells_their_boxes_overlap() {
        let m = two_quads();
        let grid = UniformGrid::new(&m, 4);
        let listed: Vec<Vec<u32>> =
            (0..64).map(|k| grid.cell(k).to_vec()).filter(|c| !c.is_empty()).collect();
        // x: cells 0 and 3; y: all four; z: flat, one cell.
        assert_eq!(listed.len(), 8);
        assert_eq!(listed.iter().filter(|c| c == &&vec![0]).count(), 4);
        assert_eq!(listed.iter().filter(|c| c == &&vec![1]).count(), 4);
        assert_eq!(auto_cells(390), 7);
        assert_eq!(auto_cells(0), 1);
    }

    #[test]
    fn cells_behind_the_shooter_are_marked() {
        let m = two_quads();
        let grid = UniformGrid::new(&m, 4);
        let frame = HemicubeFrame::from_normal(Vec3::new(0.6, 0.5, 0.0), Vec3::X);
        let mut cells = FrontCells::default();
        grid.classify(&frame, 0.0, &mut cells);
        let front: Vec<usize> = (0..64).filter(|&k| cells.cells()[k]).collect();
        // Cells of x index 2 (0.5..0.75) and 3 reach past x = 0.6.
        assert!(front.iter().all(|k| k % 4 >= 2));
        assert_eq!(front.len(), 32);
    }
}
