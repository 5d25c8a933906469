//! [`HemicubeEngine`]: rows of form factors by the hemi-cube, in any of
//! the variants of [`Coherence`].
//!
//! One row: put the hemi-cube frame on the eye; take the candidate
//! polygons (all of them, or with SC those listed in grid cells in front
//! of the eye), transform each once into the frame and back-face eliminate
//! it (in parallel over fixed chunks of the candidate list, into a compact
//! array in list order); for each face, clear the buffers and draw the
//! front candidates (with FC only those not wholly outside one of the
//! face's frustum planes); then sum delta factors over the item buffer,
//! per pixel or with PC by runs ([`sum`]), or over the visible segments of
//! the span buffer with SB.
//!
//! The span buffer's five faces are independent (each has its own scan
//! lines and scratch) and are drawn in parallel; each face records which
//! polygons it drew, and the records and the factor sums are then merged
//! face by face in [`Face::ALL`] order, so a row is the same, bit for bit,
//! whatever the number of threads (the depth-buffer variants draw the
//! faces one after the other into one buffer). A row asked for from a
//! thread of the pool (a caller already computing rows in parallel, as the
//! heat solvers do) is computed on that thread alone: nesting only adds
//! waits there. All scratch memory lives
//! in the [`HemicubeWorkspace`]: a row allocates nothing once the span
//! lists have grown to the scene's size.
//!
//! [`Coherence`]: super::Coherence

use super::clip::{FacePolygon, clip_to_frustum};
use super::frame::{Face, HemicubeFrame, frustum_mask};
use super::grid::{FrontCells, SpatialGrid, auto_cells};
use super::raster::{DepthPlane, FaceTarget, ItemBuffer, ScreenPolygon};
use super::spans::{FaceSpans, SpanBuffer};
use super::{DeltaFormFactors, HemicubeError, HemicubeOptions, sum};
use crate::formfactor::{FormFactorEngine, FormFactorRow};
use crate::geom::{Mesh, Vec3};
use rayon::prelude::*;
use std::sync::{Arc, Mutex, OnceLock};

/// Near-plane distance as a fraction of the mesh diagonal (see [`super::clip`]).
pub const NEAR_FRACTION: f64 = 1e-7;
/// Geometric tolerance as a fraction of the mesh diagonal: back faces and
/// grid cells within it of the eye's plane count as in front, which only
/// keeps extra (empty) work, never drops coverage.
pub const TOLERANCE_FRACTION: f64 = 1e-12;
/// Candidates per parallel work item of the transform pass (a fixed split;
/// each candidate's result depends on it alone).
const PREPARE_CHUNK: usize = 512;

/// Hemi-cube form factors over one mesh.
#[derive(Clone, Debug)]
pub struct HemicubeEngine<'m> {
    mesh: &'m Mesh,
    options: HemicubeOptions,
    delta: DeltaFormFactors,
    grid: Option<SpatialGrid>,
    all: Vec<u32>,
    near: f64,
    tolerance: f64,
    spare: Spare,
}

/// The span buffers of dropped workspaces, handed to the next
/// [`FormFactorEngine::workspace`]: callers such as `visit_rows` make a
/// workspace per parallel job, and the scan lines are then allocated and
/// grown to the scene's busiest once per thread, not once per job. Holds
/// at most as many buffers as workspaces were alive at once, until the
/// engine is dropped. (Depth and item buffers are not kept: measured on
/// geometry 1 at R = 300, SW ran 20-30 % slower on reused ones than on
/// fresh allocations, and SW stays as it was.)
type Spare = Arc<Mutex<Vec<Buffers>>>;

/// A polygon in the hemi-cube frame of the current row.
#[derive(Clone, Copy, Debug, Default)]
struct LocalPolygon {
    vertices: [[f64; 3]; 4],
    len: usize,
    normal: [f64; 3],
}

/// Skip bits of a candidate that no face draws (a back face, or the
/// excluded patch): every face has some [`Face::frustum_bits`].
const SKIP_ALL: u16 = u16::MAX;

/// Where the faces are drawn.
#[derive(Clone, Debug)]
enum Buffers {
    /// Depth and item buffers (without SB).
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

/// The prepared candidates of a row, shared by the faces.
struct Candidates<'a> {
    ids: &'a [u32],
    local: &'a [LocalPolygon],
    skip: &'a [u16],
    /// The candidates that some face draws, in drawing order.
    order: &'a [u32],
    /// Whether to sum the coverage (unoccluded) factors.
    coverage: bool,
}

/// Per-thread scratch of a [`HemicubeEngine`].
#[derive(Clone, Debug)]
pub struct HemicubeWorkspace {
    buffers: Buffers,
    front: FrontCells,
    generation: u32,
    /// Per patch: generation (row) at which it was first drawn.
    drawn_at: Vec<u32>,
    /// The candidate ids of the row (grid cells in front of the eye).
    list: Vec<u32>,
    /// Per candidate (in `list` order, or id order without the grid): the
    /// polygon in the row's frame, and the face bits that skip it
    /// ([`SKIP_ALL`], or with face culling the [`frustum_mask`]
    /// half-spaces that every vertex lies outside).
    local: Vec<LocalPolygon>,
    skip: Vec<u16>,
    /// Per candidate: its solid angle from the eye, roughly (the drawing
    /// order of the span buffer, largest first).
    size: Vec<f32>,
    /// The candidates that some face draws, in drawing order.
    order: Vec<u32>,
    /// Per face: (id, coverage factor) of every polygon that covered a
    /// pixel centre, in drawing order.
    face_drawn: [Vec<(u32, f64)>; 5],
    drawn: Vec<u32>,
    visible: Vec<f64>,
    unoccluded: Vec<f64>,
    /// Where the buffers go when the workspace is dropped.
    spare: Spare,
}

impl Drop for HemicubeWorkspace {
    fn drop(&mut self) {
        if matches!(self.buffers, Buffers::Spans(..))
            && let Ok(mut spare) = self.spare.lock()
        {
            spare.push(std::mem::replace(&mut self.buffers, Buffers::Raster(ItemBuffer::new(0))));
        }
    }
}

impl HemicubeWorkspace {
    /// The item buffer of the last row (ids per pixel, for inspection).
    /// The span buffer (SB) keeps segment lists instead; for it
    /// the buffer is painted from the segments on the first call after a
    /// row (O(pixels), once), identical pixel for pixel to the depth
    /// buffer's ([`super::spans`]).
    pub fn item_buffer(&self) -> &ItemBuffer {
        match &self.buffers {
            Buffers::Raster(buffer) => buffer,
            Buffers::Spans(spans, painted) => painted.get_or_init(|| spans.item_buffer()),
        }
    }

    /// The polygons the last row sent to the faces with spatial
    /// coherence (those listed in grid cells in front of the eye, before
    /// back-face elimination; ascending without SB); empty without SC.
    pub fn candidates(&self) -> &[u32] {
        &self.list
    }

    /// The stamp of a new row; the stamps are reset before the counter
    /// wraps.
    fn begin_row(&mut self) -> u32 {
        if self.generation == u32::MAX {
            self.generation = 0;
            self.drawn_at.fill(0);
        }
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
        let grid = options.coherence.spatial.then(|| SpatialGrid::new(mesh, cells));
        let diagonal = mesh.bounds().extent().length();
        Ok(HemicubeEngine {
            mesh,
            options,
            delta,
            grid,
            all: (0..n as u32).collect(),
            near: NEAR_FRACTION * diagonal,
            tolerance: TOLERANCE_FRACTION * diagonal,
            spare: Spare::default(),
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
        self.grid.as_ref().map(SpatialGrid::cells_per_axis)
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
        let mut list = std::mem::take(&mut ws.list);
        if let Some(grid) = &self.grid {
            grid.classify(frame, self.tolerance, &mut ws.front);
            self.collect(grid, ws, &mut list);
        }
        let ids: &[u32] = if self.grid.is_some() { &list } else { &self.all };
        self.prepare_all(frame, ids, exclude, ws);
        order_candidates(ws);
        self.draw_faces(ids, coverage, ws);
        ws.list = list;
        self.merge_faces(row, ws);
        self.transfer(ws, visible, unoccluded);
    }

    /// [`HemicubeEngine::view_row`] with only the patches `ids` (ascending)
    /// as candidates: the row the hemi-cube gives with every other patch
    /// absent. The incremental update of an animation rasterises only the
    /// patches that can win a pixel the moved objects cover (Chen 1990).
    pub fn view_row_among(
        &self,
        frame: &HemicubeFrame,
        ids: &[u32],
        ws: &mut HemicubeWorkspace,
        visible: &mut FormFactorRow,
    ) {
        visible.clear();
        let row = ws.begin_row();
        self.prepare_all(frame, ids, None, ws);
        order_candidates(ws);
        self.draw_faces(ids, false, ws);
        self.merge_faces(row, ws);
        self.transfer(ws, visible, None);
    }

    /// The ids of patches listed in cells in front of the eye, ascending
    /// for the depth buffer (whose ties then resolve as in SW); the span
    /// buffer's result does not depend on the order.
    fn collect(&self, grid: &SpatialGrid, ws: &mut HemicubeWorkspace, list: &mut Vec<u32>) {
        list.clear();
        grid.front_patches(&ws.front, list);
        if matches!(ws.buffers, Buffers::Raster(_)) {
            list.sort_unstable();
        }
    }

    /// Every candidate `ids[k]` into the row's frame (`ws.local[k]`) with
    /// its skip bits (`ws.skip[k]`), in parallel over fixed chunks.
    fn prepare_all(
        &self,
        frame: &HemicubeFrame,
        ids: &[u32],
        exclude: Option<usize>,
        ws: &mut HemicubeWorkspace,
    ) {
        let cull = self.options.coherence.face_culling;
        ws.local.resize(ids.len(), LocalPolygon::default());
        ws.skip.resize(ids.len(), SKIP_ALL);
        ws.size.resize(ids.len(), 0.0);
        type Chunk<'c> = (((&'c mut [LocalPolygon], &'c mut [u16]), &'c mut [f32]), &'c [u32]);
        let chunk = |(((local, skip), size), ids): Chunk| {
            for (((local, skip), size), &j) in local.iter_mut().zip(skip).zip(size).zip(ids) {
                let j = j as usize;
                *skip = SKIP_ALL;
                if Some(j) != exclude
                    && let Some((polygon, outside, solid_angle)) = self.prepare(j, frame)
                {
                    *local = polygon;
                    *skip = if cull { outside } else { 0 };
                    *size = solid_angle;
                }
            }
        };
        let (local, skip, size) = (ws.local.as_mut_slice(), ws.skip.as_mut_slice(), ws.size.as_mut_slice());
        if nested() {
            chunk((((local, skip), size), ids));
        } else {
            let chunks = local.par_chunks_mut(PREPARE_CHUNK).zip(skip.par_chunks_mut(PREPARE_CHUNK));
            let chunks = chunks.zip(size.par_chunks_mut(PREPARE_CHUNK));
            chunks.zip(ids.par_chunks(PREPARE_CHUNK)).for_each(chunk);
        }
    }

    /// Patch j in the row's frame if the eye is in front of j's plane (the
    /// back-face test, Rushmeier, Baum & Hall 1991), with the frustum half-spaces its
    /// vertices all miss and its solid angle from the eye as a point
    /// source would subtend it, A h / d³ (h the eye's height over j's
    /// plane, d its distance to j's centroid; only an ordering key). A convex polygon with every vertex outside one
    /// of a face's frustum planes misses the face, and the clipper would
    /// drop it; the tolerance (the engine's, plus 1e-12 of the vertex's
    /// size for the rounding of the two evaluations) keeps the test
    /// conservative.
    fn prepare(&self, j: usize, frame: &HemicubeFrame) -> Option<(LocalPolygon, u16, f32)> {
        let patch = &self.mesh.patches()[j];
        let height = (frame.eye - patch.centroid).dot(patch.normal);
        if height <= self.tolerance {
            return None;
        }
        let distance = (frame.eye - patch.centroid).length();
        let solid_angle = (patch.area * height / (distance * distance * distance)) as f32;
        let v = patch.polygon.vertices();
        let mut local = LocalPolygon { len: v.len(), ..LocalPolygon::default() };
        let mut outside = u16::MAX;
        for (out, &p) in local.vertices.iter_mut().zip(v) {
            *out = frame.to_local(p);
            let size = out.iter().fold(0.0f64, |m, c| m.max(c.abs()));
            outside &= !frustum_mask(*out, self.tolerance + 1e-12 * size);
        }
        local.normal = frame.direction_to_local(patch.normal);
        Some((local, outside, solid_angle))
    }

    /// Clears the faces and draws the prepared candidates into them: the
    /// span buffer's faces in parallel, the depth buffer's in turn.
    fn draw_faces(&self, ids: &[u32], coverage: bool, ws: &mut HemicubeWorkspace) {
        let HemicubeWorkspace { buffers, local, skip, order, face_drawn, .. } = ws;
        let candidates = Candidates { ids, local, skip, order, coverage };
        match buffers {
            Buffers::Raster(buffer) => {
                for (face, drawn) in Face::ALL.into_iter().zip(face_drawn) {
                    let target = Target::Raster(buffer.clear_face(face));
                    self.draw_face(face, target, &candidates, drawn);
                }
            }
            Buffers::Spans(spans, painted) => {
                painted.take();
                let draw =
                    |((target, drawn), face)| self.draw_face(face, Target::Spans(target), &candidates, drawn);
                let targets = spans.clear_faces();
                if nested() {
                    targets.into_iter().zip(face_drawn.iter_mut()).zip(Face::ALL).for_each(draw);
                } else {
                    targets.into_par_iter().zip(face_drawn.par_iter_mut()).zip(Face::ALL).for_each(draw);
                }
            }
        }
    }

    /// Draws the candidates that the face does not skip into `target`,
    /// recording in `drawn` (cleared first) the id and coverage factor of
    /// every polygon that covered a pixel centre.
    fn draw_face(
        &self,
        face: Face,
        mut target: Target,
        candidates: &Candidates,
        drawn: &mut Vec<(u32, f64)>,
    ) {
        let (delta, cumulative) = (self.delta.face(face), self.delta.cumulative(face));
        let pixel = self.options.coherence.pixel;
        let bits = face.frustum_bits();
        drawn.clear();
        for &k in candidates.order {
            let k = k as usize;
            if candidates.skip[k] & bits != 0 {
                continue;
            }
            let Some((polygon, plane)) = self.project(&candidates.local[k], face) else { continue };
            let j = candidates.ids[k];
            let (mut hit, mut covered) = (false, 0.0);
            let on_span = |start, end| {
                hit = true;
                if candidates.coverage {
                    covered += sum::span(delta, cumulative, start, end, pixel);
                }
            };
            match &mut target {
                Target::Raster(t) => t.draw(&polygon, &plane, j, on_span),
                Target::Spans(t) => t.draw(&polygon, &plane, j, on_span),
            }
            if hit {
                drawn.push((j, covered));
            }
        }
    }

    /// Face by face in [`Face::ALL`] order: the polygons drawn (listed
    /// once, at their first face), their coverage, and the face's visible
    /// factor sums.
    fn merge_faces(&self, row: u32, ws: &mut HemicubeWorkspace) {
        for face in Face::ALL {
            let HemicubeWorkspace { face_drawn, drawn_at, drawn, unoccluded, .. } = &mut *ws;
            for &(j, covered) in &face_drawn[face.index()] {
                let j = j as usize;
                if drawn_at[j] != row {
                    drawn_at[j] = row;
                    drawn.push(j as u32);
                }
                unoccluded[j] += covered;
            }
            self.sum_face(face, ws);
        }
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

    /// Adds the face's delta factors into the workspace's visible sums:
    /// per pixel, by runs (PC), or per segment (SB).
    fn sum_face(&self, face: Face, ws: &mut HemicubeWorkspace) {
        let (delta, cumulative) = (self.delta.face(face), self.delta.cumulative(face));
        let pixel = self.options.coherence.pixel;
        let acc = &mut ws.visible;
        match &ws.buffers {
            Buffers::Raster(buffer) if pixel => sum::runs(buffer.items(face), cumulative, |j, f| acc[j] += f),
            Buffers::Raster(buffer) => sum::per_pixel(buffer.items(face), delta, |j, f| acc[j] += f),
            Buffers::Spans(spans, _) => sum::by_segments(spans, face, (delta, cumulative), pixel, acc),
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

/// The drawing order (`ws.order`): the candidates that some face draws,
/// in list order for the depth buffer (ascending ids: its ties go to the
/// first drawn), by decreasing solid angle for the span buffer, whose
/// result does not depend on the order: the big occluders first, so that
/// most of what they hide is rejected whole, against a single segment,
/// instead of being cut in and cut out again.
fn order_candidates(ws: &mut HemicubeWorkspace) {
    let HemicubeWorkspace { skip, size, order, buffers, .. } = ws;
    order.clear();
    order.extend((0..skip.len() as u32).filter(|&k| skip[k as usize] != SKIP_ALL));
    if matches!(buffers, Buffers::Spans(..)) {
        order.sort_unstable_by(|&a, &b| size[b as usize].total_cmp(&size[a as usize]));
    }
}

/// True on a thread of the rayon pool: the caller is already parallel.
fn nested() -> bool {
    rayon::current_thread_index().is_some()
}

impl FormFactorEngine for HemicubeEngine<'_> {
    type Workspace = HemicubeWorkspace;

    fn mesh(&self) -> &Mesh {
        self.mesh
    }

    fn workspace(&self) -> HemicubeWorkspace {
        let (n, r) = (self.mesh.patches().len(), self.delta.resolution() as usize);
        let spare = self.spare.lock().ok().and_then(|mut spare| spare.pop());
        HemicubeWorkspace {
            buffers: spare.unwrap_or_else(|| {
                if self.options.coherence.span_buffer {
                    Buffers::Spans(SpanBuffer::new(r), OnceLock::new())
                } else {
                    Buffers::Raster(ItemBuffer::new(r))
                }
            }),
            front: FrontCells::default(),
            generation: 0,
            drawn_at: vec![0; n],
            list: Vec::with_capacity(n),
            local: Vec::with_capacity(n),
            skip: Vec::with_capacity(n),
            size: Vec::with_capacity(n),
            order: Vec::with_capacity(n),
            face_drawn: Default::default(),
            drawn: Vec::with_capacity(n),
            visible: vec![0.0; n],
            unoccluded: vec![0.0; n],
            spare: Arc::clone(&self.spare),
        }
    }

    /// # Panics
    /// If `shooter` is not a patch index.
    fn row(&self, shooter: usize, workspace: &mut HemicubeWorkspace, row: &mut FormFactorRow) {
        let frame = HemicubeFrame::from_patch(&self.mesh.patches()[shooter]);
        self.view_row(&frame, Some(shooter), workspace, row, None);
    }
}
