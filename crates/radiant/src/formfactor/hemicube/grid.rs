//! The fixed uniform spatial grid of spatial coherence (Rushmeier, Baum &
//! Hall 1991): polygons are sorted into a G x G x G grid over the
//! enclosure's bounds by their bounding boxes, and for a shooter only the
//! polygons listed in cells at least partly in front of its plane are
//! sent to the hemi-cube ("if any of the dot products is positive, the
//! grid volume is at least partially in front of the surface"). The CPU
//! engine and the GPU crate's HW+SC mode both cull through this type.
//!
//! Per row a cell is in front when its corner farthest along the normal
//! n is: z_max = n · (corner - eye) >= -tolerance. n · (corner - eye) is
//! affine in the corner's lattice indices, so z_max is a sum of one term
//! per axis, tabulated per row (O(G) work, then one addition chain per
//! cell). This is conservative: a cell with any point in front has its
//! farthest corner in front, so no polygon that could cover a pixel is
//! ever culled.
//!
//! Listing without duplicates: the paper lists a polygon in every cell its
//! box overlaps and marks the listed polygons of every front cell. The
//! cells a box overlaps form a box of cells, and along each axis the cell
//! terms are monotone in the index (non-decreasing when n's component is
//! positive, non-increasing otherwise; floating-point addition keeps the
//! order), so the box has a cell in front exactly when its corner cell
//! farthest along n is in front. That corner depends only on the signs of
//! n's components, the normal's octant: the grid keeps, per octant, each
//! polygon listed once in that corner cell, cell-major. A row then takes
//! the lists of its octant over the runs of consecutive front cells:
//! O(cells) work plus the ids copied, each polygon once, and the same set
//! as the paper's marking (tested against it).

use super::frame::HemicubeFrame;
use crate::geom::{Aabb, Mesh, Vec3};
use std::ops::Range;

/// Largest number of cells per axis accepted (8 octant lists of G³ cell
/// offsets: 64 MiB at 128).
pub const MAX_CELLS_PER_AXIS: u32 = 128;

/// Polygons sorted into G x G x G cells over the mesh bounds.
#[derive(Clone, Debug)]
pub struct SpatialGrid {
    cells: usize,
    origin: [f64; 3],
    size: [f64; 3],
    /// Per octant, the patch ids by corner cell.
    octants: Box<[CellLists; 8]>,
}

/// Patch ids per cell: those of cell k are `items[starts[k]..starts[k + 1]]`,
/// ascending.
#[derive(Clone, Debug, Default)]
pub struct CellLists {
    starts: Vec<u32>,
    items: Vec<u32>,
}

impl CellLists {
    /// Offsets into [`CellLists::items`], one per cell and one past the end.
    pub fn starts(&self) -> &[u32] {
        &self.starts
    }

    /// All listed ids, cell-major.
    pub fn items(&self) -> &[u32] {
        &self.items
    }

    /// The ids of cells `cells` (a range of cell indices).
    pub fn of_cells(&self, cells: Range<usize>) -> &[u32] {
        &self.items[self.starts[cells.start] as usize..self.starts[cells.end] as usize]
    }
}

/// Per-row scratch of the grid: which cells are in front of the eye, and
/// the octant of the eye's normal.
#[derive(Clone, Debug, Default)]
pub struct FrontCells {
    terms: [Vec<f64>; 3],
    cells: Vec<bool>,
    octant: usize,
}

/// The automatic cells per axis: about one cell per polygon,
/// G = round(∛N) clamped to 1..=32. Finer grids cull more behind each
/// face, but the per-row lattice work grows as G³.
pub fn auto_cells(patches: usize) -> u32 {
    ((patches as f64).cbrt().round() as u32).clamp(1, 32)
}

/// Cell index of lattice position (x, y, z): x fastest.
fn cell_index(g: usize, [x, y, z]: [usize; 3]) -> usize {
    (z * g + y) * g + x
}

impl SpatialGrid {
    /// Sorts the mesh's patches into `cells`³ cells (1..=[`MAX_CELLS_PER_AXIS`]).
    pub fn new(mesh: &Mesh, cells: u32) -> SpatialGrid {
        let g = cells.clamp(1, MAX_CELLS_PER_AXIS) as usize;
        let bounds = mesh.bounds();
        let diagonal = bounds.extent().length().max(f64::MIN_POSITIVE);
        // Pad so no polygon sits on the outer faces, and give flat axes a
        // thickness.
        let pad = 1e-6 * diagonal;
        let origin = (bounds.min - pad).to_array();
        let size = ((bounds.extent() + 2.0 * pad) / g as f64).to_array();
        let mut grid = SpatialGrid { cells: g, origin, size, octants: Default::default() };
        let ranges: Vec<[[usize; 2]; 3]> =
            mesh.patches().iter().map(|p| grid.cell_range(p.polygon.bounds())).collect();
        grid.octants = Box::new(std::array::from_fn(|octant| {
            let corner = |r: &[[usize; 2]; 3]| cell_index(g, std::array::from_fn(|a| r[a][octant >> a & 1]));
            lists(g * g * g, ranges.iter().map(corner))
        }));
        grid
    }

    /// Cells per axis.
    pub fn cells_per_axis(&self) -> usize {
        self.cells
    }

    /// The inclusive cell index range on each axis that a box overlaps.
    pub fn cell_range(&self, b: Aabb) -> [[usize; 2]; 3] {
        let (lo, hi) = (b.min.to_array(), b.max.to_array());
        std::array::from_fn(|a| {
            let index = |v: f64| {
                (((v - self.origin[a]) / self.size[a]).floor().max(0.0) as usize).min(self.cells - 1)
            };
            [index(lo[a]), index(hi[a])]
        })
    }

    /// The lists of octant `octant` (bit a set: the normal's component a
    /// is positive), each patch once, in its corner cell.
    pub fn octant(&self, octant: usize) -> &CellLists {
        &self.octants[octant]
    }

    /// Marks every cell at least partly in front of the plane through
    /// `frame.eye` with normal `frame.n` (within `tolerance`, length unit),
    /// and the normal's octant.
    pub fn classify(&self, frame: &HemicubeFrame, tolerance: f64, front: &mut FrontCells) {
        let g = self.cells;
        let n = frame.n.to_array();
        let origin = frame.to_local(Vec3::from_array(self.origin))[2];
        front.octant = 0;
        for (a, terms) in front.terms.iter_mut().enumerate() {
            let step = self.size[a] * n[a];
            let far = usize::from(step > 0.0);
            front.octant |= far << a;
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

    /// The ids of the patches listed in cells in front (of the last
    /// [`SpatialGrid::classify`] into `front`), appended to `out`, each once.
    pub fn front_patches(&self, front: &FrontCells, out: &mut Vec<u32>) {
        let lists = self.octant(front.octant());
        for run in front.runs() {
            out.extend_from_slice(lists.of_cells(run));
        }
    }
}

/// Lists of ids 0..n by their cell (`cell_of`), counting sort.
fn lists(cells: usize, cell_of: impl Iterator<Item = usize> + Clone) -> CellLists {
    let mut starts = vec![0u32; cells + 1];
    for k in cell_of.clone() {
        starts[k + 1] += 1;
    }
    for k in 0..cells {
        starts[k + 1] += starts[k];
    }
    let mut cursor = starts.clone();
    let mut items = vec![0; starts[cells] as usize];
    for (id, k) in cell_of.enumerate() {
        items[cursor[k] as usize] = id as u32;
        cursor[k] += 1;
    }
    CellLists { starts, items }
}

impl FrontCells {
    /// Per cell (x fastest, then y, z): in front, from the last
    /// [`SpatialGrid::classify`].
    pub fn cells(&self) -> &[bool] {
        &self.cells
    }

    /// The octant of the last classified normal (see [`SpatialGrid::octant`]).
    pub fn octant(&self) -> usize {
        self.octant
    }

    /// The maximal runs of consecutive cells in front, ascending.
    pub fn runs(&self) -> impl Iterator<Item = Range<usize>> + '_ {
        let cells = &self.cells;
        let mut k = 0;
        std::iter::from_fn(move || {
            let start = k + cells[k..].iter().position(|&f| f)?;
            let end = start + cells[start..].iter().position(|&f| !f).unwrap_or(cells.len() - start);
            k = end;
            Some(start..end)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn each_octant_lists_every_polygon_once_in_its_corner_cell() {
        let m = two_quads();
        let grid = SpatialGrid::new(&m, 4);
        for octant in 0..8 {
            let lists = grid.octant(octant);
            let mut ids = lists.items().to_vec();
            ids.sort_unstable();
            assert_eq!(ids, [0, 1]);
            // Quad 0 spans x cells 0..=0, y 0..=3; quad 1 x 3..=3; both lie
            // in one z cell (the flat axis is padded around them).
            let [x0, y0, z0] = grid.cell_range(m.patches()[0].polygon.bounds());
            assert_eq!((x0, y0, z0[0]), ([0, 0], [0, 3], z0[1]));
            assert_eq!(grid.cell_range(m.patches()[1].polygon.bounds())[0], [3, 3]);
            let (y, z) = (if octant & 2 != 0 { 3 } else { 0 }, z0[0]);
            let one = |x: usize| cell_index(4, [x, y, z])..cell_index(4, [x, y, z]) + 1;
            assert_eq!(lists.of_cells(one(0)), [0]);
            assert_eq!(lists.of_cells(one(3)), [1]);
        }
        assert_eq!(auto_cells(390), 7);
        assert_eq!(auto_cells(0), 1);
    }

    #[test]
    fn cells_behind_the_shooter_are_marked() {
        let m = two_quads();
        let grid = SpatialGrid::new(&m, 4);
        let frame = HemicubeFrame::from_normal(Vec3::new(0.6, 0.5, 0.0), Vec3::X);
        let mut cells = FrontCells::default();
        grid.classify(&frame, 0.0, &mut cells);
        let front: Vec<usize> = (0..64).filter(|&k| cells.cells()[k]).collect();
        // Cells of x index 2 (0.5..0.75) and 3 reach past x = 0.6.
        assert!(front.iter().all(|k| k % 4 >= 2));
        assert_eq!(front.len(), 32);
        assert_eq!(cells.octant(), 1);
        assert_eq!(cells.runs().count(), 16, "one run of two cells per (y, z) line");
        let mut listed = Vec::new();
        grid.front_patches(&cells, &mut listed);
        assert_eq!(listed, [1]);
    }

    /// The paper's marking: a patch is sent when any cell its box overlaps
    /// is in front.
    fn marked(grid: &SpatialGrid, mesh: &Mesh, front: &FrontCells) -> Vec<u32> {
        let g = grid.cells_per_axis();
        let in_front = |r: [[usize; 2]; 3]| {
            (r[2][0]..=r[2][1]).any(|z| {
                (r[1][0]..=r[1][1])
                    .any(|y| (r[0][0]..=r[0][1]).any(|x| front.cells()[cell_index(g, [x, y, z])]))
            })
        };
        (0..mesh.patches().len() as u32)
            .filter(|&j| in_front(grid.cell_range(mesh.patches()[j as usize].polygon.bounds())))
            .collect()
    }

    #[test]
    fn front_lists_are_the_papers_marked_set() {
        use rand::{RngExt, SeedableRng};
        let mesh = super::super::tests::geometry1();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let mut front = FrontCells::default();
        for cells in [1, 3, 7, 16] {
            let grid = SpatialGrid::new(&mesh, cells);
            let mut culled = 0;
            for _ in 0..40 {
                let eye = Vec3::new(rng.random(), rng.random(), rng.random());
                let mut normal = Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), 0.0);
                // Some normals along an axis (zero components: any corner).
                normal.z = if rng.random::<f64>() < 0.3 { 0.0 } else { rng.random_range(-1.0..1.0) };
                let frame = HemicubeFrame::from_normal(eye, normal.normalize());
                grid.classify(&frame, 1e-12, &mut front);
                let mut listed = Vec::new();
                grid.front_patches(&front, &mut listed);
                listed.sort_unstable();
                assert!(listed.windows(2).all(|w| w[0] < w[1]), "each patch once");
                assert_eq!(listed, marked(&grid, &mesh, &front), "G = {cells}, eye {eye}, n {normal}");
                culled += mesh.patches().len() - listed.len();
            }
            assert!(cells == 1 || culled > 0, "G = {cells} culls nothing");
        }
    }
}
