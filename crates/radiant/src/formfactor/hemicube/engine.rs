//! [`HemicubeEngine`]: rows of form factors by the hemi-cube, with the
//! coherence variants of [`Coherence`].
//!
//! One row: put the hemi-cube frame on the eye; for each face, clear the
//! buffers and draw every candidate polygon (all of them, or those listed
//! in grid cells in front of the eye and, with face culling, only those
//! not wholly outside one of the face's frustum planes), each polygon
//! transformed at most once per row and back-face eliminated first; then
//! sum delta factors over the item buffer ([`Coherence::None`],
//! [`Coherence::Spatial`]) or the visible segments of the span buffer
//! ([`Coherence::Pixel`], [`Coherence::Both`]). All scratch memory lives
//! in the [`HemicubeWorkspace`]: a row allocates nothing once the span
//! lists have grown to the scene's size.
//!
//! [`Coherence`]: super::Coherence
//! [`Coherence::None`]: super::Coherence::None
//! [`Coherence::Spatial`]: super::Coherence::Spatial
//! [`Coherence::Pixel`]: super::Coherence::Pixel
//! [`Coherence::Both`]: super::Coherence::Both

use super::clip::{FacePolygon, clip_to_frustum};
use super::frame::{Face, HemicubeFrame, frustum_mask};
use super::grid::{FrontCells, UniformGrid, auto_cells};
use super::raster::{DepthPlane, FaceTarget, ItemBuffer, ScreenPolygon};
use super::spans::{FaceSpans, SpanBuffer};
use super::{DeltaFormFactors, HemicubeError, HemicubeOptions, sum};
use crate::formfactor::{FormFactorEngine, FormFactorRow};
use crate::geom::{Mesh, Vec3};
use std::sync::OnceLock;

/// Near-plane distance as a fraction of the mesh diagonal (see [`super::clip`]).
pub const NEAR_FRACTION: f64 = 1e-7;
/// Geometric tolerance as a fraction of the mesh diagonal: back faces and
/// grid cells within it of the eye's plane count as in front, which only
/// keeps extra (empty) work, never drops coverage.
pub const TOLERANCE_FRACTION: f64 = 1e-12;

/// Hemi-cube form factors over one mesh.
#[derive(Clone, Debug)]
pub struct HemicubeEngine<'m> {
    mesh: &'m Mesh,
    options: HemicubeOptions,
    delta: DeltaFormFactors,
    grid: Option<UniformGrid>,
    all: Vec<u32>,
    near: f64,
    tolerance: f64,
}

/// A polygon in the hemi-cube frame of the current row.
#[derive(Clone, Copy, Debug, Default)]
struct LocalPolygon {
    vertices: [[f64; 3]; 4],
    len: usize,
    normal: [f64; 3],
    front: bool,
    /// The [`frustum_mask`] half-spaces that every vertex lies outside.
    outside: u16,
}

/// Where the faces are drawn.
#[derive(Clone, Debug)]
enum Buffers {
    /// Depth and item buffers ([`Coherence::None`], [`Coherence::Spatial`]).
    ///
    /// [`Coherence::None`]: super::Coherence::None
    /// [`Coherence::Spatial`]: super::Coherence::Spatial
    Raster(ItemBuffer),
    /// Segment lists ([`super::spans`]), and the item buffer painted from
    /// them when asked for (reset every row).
    Spans(SpanBuffer, OnceLock<ItemBuffer>),
}

/// One face of [`Buffers`], borrowed for drawing.
enum Target<'a> {
    Raster(FaceTarget<'a>),
    Spans(FaceSpans<'a>),
}

/// Per-thread scratch of a [`HemicubeEngine`].
#[derive(Clone, Debug)]
pub struct HemicubeWorkspace {
    buffers: Buffers,
    front: FrontCells,
    generation: u32,
    /// Per patch: generation at which it was last put in a candidate list,
    /// transformed, and first drawn.
    listed: Vec<u32>,
    prepared: Vec<u32>,
    drawn_at: Vec<u32>,
    local: Vec<LocalPolygon>,
    list: Vec<u32>,
    drawn: Vec<u32>,
    visible: Vec<f64>,
    unoccluded: Vec<f64>,
}

impl HemicubeWorkspace {
    /// The item buffer of the last row (ids per pixel, for inspection).
    /// The pixel-coherent variants keep segment lists instead; for them
    /// the buffer is painted from the segments on the first call after a
    /// row (O(pixels), once), identical pixel for pixel to the depth
    /// buffer's ([`super::spans`]).
    pub fn item_buffer(&self) -> &ItemBuffer {
        match &self.buffers {
            Buffers::Raster(buffer) => buffer,
            Buffers::Spans(spans, painted) => painted.get_or_init(|| spans.item_buffer()),
        }
    }

    /// The stamp of a new row; the stamp arrays are reset before the
    /// counter could wrap within a row (a row takes at most 6 stamps).
    fn begin_row(&mut self) -> u32 {
        if self.generation > u32::MAX - 8 {
            self.generation = 0;
            for stamps in [&mut self.listed, &mut self.prepared, &mut self.drawn_at] {
                stamps.fill(0);
            }
        }
        self.next_generation()
    }

    fn next_generation(&mut self) -> u32 {
        self.generation += 1;
        self.generation
    }
}

impl<'m> HemicubeEngine<'m> {
    /// Builds the engine: delta factors for the resolution and, with
    /// spatial coherence, the grid.
    pub fn new(mesh: &'m Mesh, options: HemicubeOptions) -> Result<HemicubeEngine<'m>, HemicubeError> {
        let n = mesh.patches().len();
        if n == 0 {
            return Err(HemicubeError::EmptyMesh);
        }
        if n >= super::NONE as usize {
            return Err(HemicubeError::TooManyPatches(n));
        }
        let cells = match options.grid_cells {
            Some(g) if g == 0 || g > super::MAX_CELLS_PER_AXIS => return Err(HemicubeError::GridCells(g)),
            Some(g) => g,
            None => auto_cells(n),
        };
        let delta = DeltaFormFactors::new(options.resolution)?;
        let grid = options.coherence.spatial().then(|| UniformGrid::new(mesh, cells));
        let diagonal = mesh.bounds().extent().length();
        Ok(HemicubeEngine {
            mesh,
            options,
            delta,
            grid,
            all: (0..n as u32).collect(),
            near: NEAR_FRACTION * diagonal,
            tolerance: TOLERANCE_FRACTION * diagonal,
        })
    }

    /// The options it was built with (`grid_cells` as given).
    pub fn options(&self) -> &HemicubeOptions {
        &self.options
    }

    /// The delta form factors in use.
    pub fn delta_form_factors(&self) -> &DeltaFormFactors {
        &self.delta
    }

    /// Grid cells per axis in use (`None` without spatial coherence).
    pub fn grid_cells(&self) -> Option<usize> {
        self.grid.as_ref().map(UniformGrid::cells_per_axis)
    }

    /// Row i into `visible`, and into `unoccluded` the factor of every
    /// patch j whose projection covers a pixel, ignoring depth (the
    /// unoccluded hemi-cube factor: the sum of delta factors over all
    /// pixels j covers). `unoccluded[j] >= visible[j]` up to rounding.
    ///
    /// # Panics
    /// If `shooter` is not a patch index.
    pub fn row_with_coverage(
        &self,
        shooter: usize,
        workspace: &mut HemicubeWorkspace,
        visible: &mut FormFactorRow,
        unoccluded: &mut FormFactorRow,
    ) {
        let frame = HemicubeFrame::from_patch(&self.mesh.patches()[shooter]);
        self.view_row(&frame, Some(shooter), workspace, visible, Some(unoccluded));
    }

    /// The row from a differential area at `eye` with unit normal `normal`
    /// (frame by [`HemicubeFrame::from_normal`]), optionally never drawing
    /// patch `exclude` (the patch the point lies on).
    pub fn row_from_point(
        &self,
        eye: Vec3,
        normal: Vec3,
        exclude: Option<usize>,
        workspace: &mut HemicubeWorkspace,
        visible: &mut FormFactorRow,
        unoccluded: Option<&mut FormFactorRow>,
    ) {
        let frame = HemicubeFrame::from_normal(eye, normal);
        self.view_row(&frame, exclude, workspace, visible, unoccluded);
    }

    /// The row seen from any hemi-cube frame: F from the differential area
    /// at `frame.eye` (normal `frame.n`) to every patch but `exclude`.
    pub fn view_row(
        &self,
        frame: &HemicubeFrame,
        exclude: Option<usize>,
        ws: &mut HemicubeWorkspace,
        visible: &mut FormFactorRow,
        mut unoccluded: Option<&mut FormFactorRow>,
    ) {
        visible.clear();
        if let Some(u) = unoccluded.as_deref_mut() {
            u.clear();
        }
        let coverage = unoccluded.is_some();
        let row = ws.begin_row();
        if let Buffers::Spans(_, painted) = &mut ws.buffers {
            painted.take();
        }
        let mut list = std::mem::take(&mut ws.list);
        if let Some(grid) = &self.grid {
            grid.classify(frame, self.tolerance, &mut ws.front);
            self.collect(grid, ws, &mut list);
        }
        let ids: &[u32] = if self.grid.is_some() { &list } else { &self.all };
        for face in Face::ALL {
            self.draw_face(face, frame, ids, exclude, row, coverage, ws);
            self.sum_face(face, ws);
        }
        ws.list = list;
        self.transfer(ws, visible, unoccluded);
    }

    /// The ids of patches listed in cells in front of the eye, ascending
    /// for the depth buffer (whose ties then resolve as in `None`); the
    /// span buffer's result does not depend on the order.
    fn collect(&self, grid: &UniformGrid, ws: &mut HemicubeWorkspace, list: &mut Vec<u32>) {
        let stamp = ws.next_generation();
        list.clear();
        for (k, &front) in ws.front.cells().iter().enumerate() {
            if front {
                for &j in grid.cell(k) {
                    if ws.listed[j as usize] != stamp {
                        ws.listed[j as usize] = stamp;
                        list.push(j);
                    }
                }
            }
        }
        if matches!(ws.buffers, Buffers::Raster(_)) {
            list.sort_unstable();
        }
    }

    /// Clears one face and draws the polygons `ids` into it.
    #[allow(clippy::too_many_arguments)]
    fn draw_face(
        &self,
        face: Face,
        frame: &HemicubeFrame,
        ids: &[u32],
        exclude: Option<usize>,
        row: u32,
        coverage: bool,
        ws: &mut HemicubeWorkspace,
    ) {
        let (delta, cumulative) = (self.delta.face(face), self.delta.cumulative(face));
        let cull = self.grid.is_some() && self.options.face_culling;
        let HemicubeWorkspace { buffers, prepared, local, drawn_at, drawn, unoccluded, .. } = ws;
        let (mut target, runs) = match buffers {
            Buffers::Raster(buffer) => (Target::Raster(buffer.clear_face(face)), false),
            Buffers::Spans(spans, _) => (Target::Spans(spans.clear_face(face)), true),
        };
        for &j in ids {
            let j = j as usize;
            if Some(j) == exclude {
                continue;
            }
            if prepared[j] != row {
                prepared[j] = row;
                local[j] = self.prepare(j, frame);
            }
            let local = &local[j];
            if !local.front || (cull && local.outside & face.frustum_bits() != 0) {
                continue;
            }
            let Some((polygon, plane)) = self.project(local, face) else { continue };
            let on_span = |start, end| {
                if drawn_at[j] != row {
                    drawn_at[j] = row;
                    drawn.push(j as u32);
                }
                if coverage {
                    unoccluded[j] += sum::span(delta, cumulative, start, end, runs);
                }
            };
            match &mut target {
                Target::Raster(t) => t.draw(&polygon, &plane, j as u32, on_span),
                Target::Spans(t) => t.draw(&polygon, &plane, j as u32, on_span),
            }
        }
    }

    /// Patch j in the row's frame, with its back-face test: kept only if
    /// the eye is in front of j's plane (seed line ~310), and the frustum
    /// half-spaces its vertices all miss. A convex polygon with every
    /// vertex outside one of a face's frustum planes misses the face, and
    /// the clipper would drop it; the tolerance (the engine's, plus 1e-12
    /// of the vertex's size for the rounding of the two evaluations) keeps
    /// the test conservative.
    fn prepare(&self, j: usize, frame: &HemicubeFrame) -> LocalPolygon {
        let patch = &self.mesh.patches()[j];
        let front = (frame.eye - patch.centroid).dot(patch.normal) > self.tolerance;
        let mut local = LocalPolygon { front, ..LocalPolygon::default() };
        if front {
            let v = patch.polygon.vertices();
            local.len = v.len();
            local.outside = u16::MAX;
            for (out, &p) in local.vertices.iter_mut().zip(v) {
                *out = frame.to_local(p);
                let size = out.iter().fold(0.0f64, |m, c| m.max(c.abs()));
                local.outside &= !frustum_mask(*out, self.tolerance + 1e-12 * size);
            }
            local.normal = frame.direction_to_local(patch.normal);
        }
        local
    }

    /// Clips a polygon to a face and projects it to pixel coordinates with
    /// its 1/d plane; `None` when it misses the face.
    fn project(&self, local: &LocalPolygon, face: Face) -> Option<(ScreenPolygon, DepthPlane)> {
        let mut view = [[0.0; 3]; 4];
        for (out, &v) in view.iter_mut().zip(&local.vertices[..local.len]) {
            *out = face.view(v);
        }
        let clipped = clip_to_frustum(&FacePolygon::new(&view[..local.len]), face.is_side(), self.near)?;
        let half = 0.5 * self.delta.resolution() as f64;
        let offset = if face.is_side() { 0.0 } else { 1.0 };
        let mut screen = ScreenPolygon { points: [[0.0; 2]; super::clip::MAX_CLIPPED], len: clipped.len };
        for (out, [a, b, d]) in screen.points.iter_mut().zip(clipped.vertices()) {
            *out = [(a / d + 1.0) * half, (b / d + offset) * half];
        }
        // n·p = k on the plane; with p = d (s_a, s_b, 1):
        // 1/d = (n_a s_a + n_b s_b + n_d) / k, s_a = x/half - 1, s_b = y/half - offset.
        let [na, nb, nd] = face.view(local.normal);
        let p0 = view[0];
        let k = na * p0[0] + nb * p0[1] + nd * p0[2];
        let plane = DepthPlane {
            x_coef: na / (half * k),
            y_coef: nb / (half * k),
            constant: (nd - na - offset * nb) / k,
        };
        Some((screen, plane))
    }

    /// Adds the face's delta factors into the workspace's visible sums.
    fn sum_face(&self, face: Face, ws: &mut HemicubeWorkspace) {
        match &ws.buffers {
            Buffers::Raster(buffer) => {
                sum::per_pixel(buffer.items(face), self.delta.face(face), &mut ws.visible)
            }
            Buffers::Spans(spans, _) => {
                sum::by_segments(spans, face, self.delta.cumulative(face), &mut ws.visible)
            }
        }
    }

    /// Moves the sums of the patches drawn this row into the output rows
    /// and zeroes them in the workspace.
    fn transfer(
        &self,
        ws: &mut HemicubeWorkspace,
        visible: &mut FormFactorRow,
        mut unoccluded: Option<&mut FormFactorRow>,
    ) {
        for &j in &ws.drawn {
            let j = j as usize;
            visible.add(j, std::mem::take(&mut ws.visible[j]));
            let u = std::mem::take(&mut ws.unoccluded[j]);
            if let Some(row) = unoccluded.as_deref_mut() {
                row.add(j, u);
            }
        }
        ws.drawn.clear();
    }
}

impl FormFactorEngine for HemicubeEngine<'_> {
    type Workspace = HemicubeWorkspace;

    fn mesh(&self) -> &Mesh {
        self.mesh
    }

    fn workspace(&self) -> HemicubeWorkspace {
        let (n, r) = (self.mesh.patches().len(), self.delta.resolution() as usize);
        HemicubeWorkspace {
            buffers: if self.options.coherence.pixel() {
                Buffers::Spans(SpanBuffer::new(r), OnceLock::new())
            } else {
                Buffers::Raster(ItemBuffer::new(r))
            },
            front: FrontCells::default(),
            generation: 0,
            listed: vec![0; n],
            prepared: vec![0; n],
            drawn_at: vec![0; n],
            local: vec![LocalPolygon::default(); n],
            list: Vec::with_capacity(n),
            drawn: Vec::with_capacity(n),
            visible: vec![0.0; n],
            unoccluded: vec![0.0; n],
        }
    }

    /// # Panics
    /// If `shooter` is not a patch index.
    fn row(&self, shooter: usize, workspace: &mut HemicubeWorkspace, row: &mut FormFactorRow) {
        let frame = HemicubeFrame::from_patch(&self.mesh.patches()[shooter]);
        self.view_row(&frame, Some(shooter), workspace, row, None);
    }
}
