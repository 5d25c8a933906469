//! Spatial coherence of the paper's HW+SC (Rushmeier, Baum & Hall 1991):
//! the host sends only the polygons listed in grid cells at least partly
//! in front of the shooter, through radiant's [`SpatialGrid`], the grid the
//! CPU engine's SC uses (same cells, same classification, same tolerance),
//! so both send the same polygons.
//!
//! The grid keeps per octant of the normal each polygon listed once, in a
//! corner cell, cell-major; here each octant's lists become one stretch of
//! a static index buffer (the listed polygons' triangle corners, cell by
//! cell), uploaded once. A row classifies the G³ cells and draws the index
//! ranges of the runs of consecutive front cells: host work O(cells) per
//! row, independent of the number of polygons, and no upload but the views.

use crate::geometry::Geometry;
use radiant::formfactor::hemicube::{FrontCells, HemicubeFrame, SpatialGrid, TOLERANCE_FRACTION, auto_cells};
use radiant::geom::Mesh;
use std::ops::Range;
use wgpu::util::DeviceExt;

/// The grid and its index buffer on the device.
pub struct GridIndices {
    grid: SpatialGrid,
    /// The CPU engine's cell tolerance (length unit).
    tolerance: f64,
    /// Per octant, the offset in `indices` of each cell's triangle
    /// corners, and one past the last cell.
    starts: [Vec<u32>; 8],
    /// Vertex indices, octant after octant (host copy of `buffer`).
    indices: Vec<u32>,
    buffer: wgpu::Buffer,
}

impl GridIndices {
    /// The grid of [`auto_cells`] cells per axis (as the CPU's default)
    /// over `mesh`, with its index buffer uploaded to `device`.
    pub fn new(device: &wgpu::Device, mesh: &Mesh, geometry: &Geometry) -> GridIndices {
        let grid = SpatialGrid::new(mesh, auto_cells(mesh.patches().len()));
        let mut indices = Vec::new();
        let starts = std::array::from_fn(|octant| {
            let lists = grid.octant(octant);
            let cells = lists.starts().len() - 1;
            let mut starts = Vec::with_capacity(cells + 1);
            for k in 0..cells {
                starts.push(indices.len() as u32);
                for &j in lists.of_cells(k..k + 1) {
                    let (first, count) = geometry.ranges[j as usize];
                    indices.extend(first..first + count);
                }
            }
            starts.push(indices.len() as u32);
            starts
        });
        let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("grid indices"),
            contents: bytemuck::cast_slice(if indices.is_empty() { &[0u32] } else { &indices }),
            usage: wgpu::BufferUsages::INDEX,
        });
        let tolerance = TOLERANCE_FRACTION * mesh.bounds().extent().length();
        GridIndices { grid, tolerance, starts, indices, buffer }
    }

    /// The index buffer the ranges refer to.
    pub fn buffer(&self) -> &wgpu::Buffer {
        &self.buffer
    }

    /// Into `out` (cleared first): the index ranges of the polygons in
    /// cells in front of `frame`, one per run of consecutive front cells
    /// (empty runs left out).
    pub fn ranges(&self, frame: &HemicubeFrame, front: &mut FrontCells, out: &mut Vec<Range<u32>>) {
        out.clear();
        self.grid.classify(frame, self.tolerance, front);
        let starts = &self.starts[front.octant()];
        out.extend(
            front.runs().map(|cells| starts[cells.start]..starts[cells.end]).filter(|r| !r.is_empty()),
        );
    }

    /// The patches whose triangles `ranges` draw, ascending, each once.
    pub fn patches(&self, geometry: &Geometry, ranges: &[Range<u32>]) -> Vec<u32> {
        let mut ids: Vec<u32> = ranges
            .iter()
            .flat_map(|r| &self.indices[r.start as usize..r.end as usize])
            .map(|&v| geometry.vertices[v as usize].patch)
            .collect();
        ids.sort_unstable();
        ids.dedup();
        ids
    }
}
