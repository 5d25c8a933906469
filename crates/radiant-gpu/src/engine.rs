//! [`GpuHemicubeEngine`]: rows of hemi-cube form factors drawn on the GPU,
//! in the paper's HW variants or batched ([`GpuMode`]).

use crate::geometry::Geometry;
use crate::grid::GridIndices;
use crate::raster::{FaceTargets, IdRaster};
use crate::reduce::Reduction;
use crate::{GpuContext, GpuError, batch, hw};
use radiant::formfactor::hemicube::{
    DeltaFormFactors, HemicubeError, HemicubeFrame, NEAR_FRACTION, NONE, validate_resolution,
};
use radiant::formfactor::{FormFactorEngine, FormFactorRow};
use radiant::geom::Mesh;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// The back-face tolerance of the GPU's f32 test, as a fraction of the mesh
/// diagonal: a few times the f32 rounding of (eye - centroid) · normal.
/// Patches whose plane passes closer to the eye are not drawn; they are
/// seen edge-on and cover (almost) no pixel centre.
const TOLERANCE_FRACTION: f64 = 1e-6;

/// Texture memory (items + depth) a batched workspace may take by default.
const BATCH_MEMORY: u64 = 128 << 20;

/// Most shooters per batch by default: radiant's matrix builder hands each
/// thread runs of up to 16 consecutive rows, so a larger batch would draw
/// rows another thread computes too.
const BATCH_ROWS: u32 = 16;

/// Shooters per batch by default on a software rasteriser: on lavapipe the
/// cost of a draw grows with the atlas it draws into (geometry 1, R = 50:
/// 0.52 s with 1 shooter per batch, 2.2 s with 4, 3 s with 16), so there a
/// batch is one shooter (still reduced on the GPU, rows read back alone).
const BATCH_ROWS_SOFTWARE: u32 = 1;

/// Which variant of the GPU hemi-cube (Rushmeier, Baum & Hall 1991, Table 1's HW columns, and ours).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GpuMode {
    /// HW: every polygon sent to every face, item buffers read back, delta
    /// factors summed on the host pixel by pixel.
    Hw,
    /// HW+SC: the host sends only the polygons listed in cells of the
    /// CPU's uniform grid in front of the shooter (the same polygons as
    /// the CPU's SC; host work per row proportional to the cells).
    HwSpatial,
    /// HW+SC+PC: as HW+SC, summed on the host by runs of equal ids with
    /// cumulative factors.
    HwSpatialPixel,
    /// Geometry resident, the five faces of a batch of shooters drawn per
    /// submission into the tiles of one atlas, reduced on the GPU; one readback
    /// of the rows per batch.
    Batched,
}

impl std::fmt::Display for GpuMode {
    /// The CLI's names: "batched", "hw", "hw-sc", "hw-sc-pc".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            GpuMode::Hw => "hw",
            GpuMode::HwSpatial => "hw-sc",
            GpuMode::HwSpatialPixel => "hw-sc-pc",
            GpuMode::Batched => "batched",
        })
    }
}

/// How to build a [`GpuHemicubeEngine`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GpuOptions {
    /// Pixels along the top face's edge, R (even).
    pub resolution: u32,
    pub mode: GpuMode,
    /// Shooters per submission in [`GpuMode::Batched`]; `None` picks 16
    /// (1 on a software rasteriser), or fewer where 16 would take more
    /// than 128 MiB of textures or exceed the device's limits.
    pub batch: Option<u32>,
}

impl Default for GpuOptions {
    fn default() -> Self {
        GpuOptions { resolution: 100, mode: GpuMode::Batched, batch: None }
    }
}

/// Seconds spent in each phase, summed over rows (and threads).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// Host work before submission: views, culling, index upload, encoding.
    pub prepare: f64,
    /// From submission until the GPU has finished (drawing, reduction,
    /// the copy into the readback buffer).
    pub gpu: f64,
    /// Mapping the readback buffer and copying out of it.
    pub readback: f64,
    /// Host summation: delta factors into rows (HW), or fixed-point sums
    /// into rows (batched).
    pub sum: f64,
}

impl PhaseTimes {
    /// Sum of the phases.
    pub fn total(&self) -> f64 {
        self.prepare + self.gpu + self.readback + self.sum
    }
}

/// Phase clocks in nanoseconds, shared by the workspaces of all threads.
#[derive(Debug, Default)]
pub(crate) struct PhaseClocks([AtomicU64; 4]);

/// The phases, as indices into [`PhaseClocks`].
#[derive(Clone, Copy)]
pub(crate) enum Phase {
    Prepare,
    Gpu,
    Readback,
    Sum,
}

impl PhaseClocks {
    /// Adds the time since `since` to `phase` and returns now.
    pub fn lap(&self, phase: Phase, since: Instant) -> Instant {
        let now = Instant::now();
        let nanos = now.duration_since(since).as_nanos() as u64;
        self.0[phase as usize].fetch_add(nanos, Ordering::Relaxed);
        now
    }

    fn seconds(&self, phase: Phase) -> f64 {
        Duration::from_nanos(self.0[phase as usize].load(Ordering::Relaxed)).as_secs_f64()
    }
}

/// Hemi-cube form factors over one mesh, drawn with a wgpu device.
pub struct GpuHemicubeEngine<'m> {
    pub(crate) mesh: &'m Mesh,
    pub(crate) ctx: GpuContext,
    pub(crate) options: GpuOptions,
    pub(crate) delta: DeltaFormFactors,
    pub(crate) geometry: Geometry,
    pub(crate) raster: IdRaster,
    pub(crate) reduction: Option<Reduction>,
    /// The grid and its index buffer (HW+SC, HW+SC+PC).
    pub(crate) grid: Option<GridIndices>,
    pub(crate) batch: u32,
    /// Near plane and back-face tolerance (length unit).
    pub(crate) near: f64,
    pub(crate) tolerance: f64,
    pub(crate) clocks: PhaseClocks,
}

/// Where a hemi-cube is drawn from: its frame, and the patch never drawn
/// (the eye's own, when the eye sits on a patch of the mesh).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Eye {
    pub frame: HemicubeFrame,
    pub exclude: Option<usize>,
}

impl Eye {
    /// The frame on patch `shooter` of `mesh`, excluding it.
    pub fn on_patch(mesh: &Mesh, shooter: usize) -> Eye {
        Eye { frame: HemicubeFrame::from_patch(&mesh.patches()[shooter]), exclude: Some(shooter) }
    }

    /// The id the vertex shader never draws (`u32::MAX`: none).
    pub fn excluded_id(&self) -> u32 {
        self.exclude.map_or(u32::MAX, |j| j as u32)
    }
}

/// Per-thread GPU targets and host buffers of a [`GpuHemicubeEngine`].
pub struct GpuWorkspace {
    pub(crate) targets: FaceTargets,
    pub(crate) mode: ModeWorkspace,
}

/// The mode-specific part of a [`GpuWorkspace`].
pub(crate) enum ModeWorkspace {
    Hw(hw::HwWorkspace),
    Batched(batch::BatchWorkspace),
}

impl GpuWorkspace {
    /// The item buffer of the last row in a HW mode: the five faces flat in
    /// `Face::ALL` order, each in scan order (R x R, then R x R/2 each),
    /// the layout of radiant's `ItemBuffer`. `None` in batched mode, whose
    /// item buffers never leave the GPU.
    pub fn items(&self) -> Option<&[u32]> {
        match &self.mode {
            ModeWorkspace::Hw(w) => Some(&w.items),
            ModeWorkspace::Batched(_) => None,
        }
    }
}

impl<'m> GpuHemicubeEngine<'m> {
    /// Builds the engine on `ctx`: uploads the geometry, the pipelines and
    /// (batched) the fixed-point prefix tables.
    pub fn new(
        mesh: &'m Mesh,
        ctx: GpuContext,
        options: GpuOptions,
    ) -> Result<GpuHemicubeEngine<'m>, GpuError> {
        let n = mesh.patches().len();
        if n == 0 {
            return Err(HemicubeError::EmptyMesh.into());
        }
        if n >= NONE as usize {
            return Err(HemicubeError::TooManyPatches(n).into());
        }
        validate_resolution(options.resolution)?;
        let limit = ctx.limits.max_texture_dimension_2d;
        if crate::raster::atlas_shape(5, options.resolution, limit).is_none() {
            return Err(GpuError::ResolutionTooLarge { resolution: options.resolution, limit });
        }
        let batch = batch_size(&ctx, &options)?;
        let delta = DeltaFormFactors::new(options.resolution)?;
        let geometry = Geometry::new(mesh);
        let raster = IdRaster::new(&ctx, &geometry, options.resolution);
        let reduction = (options.mode == GpuMode::Batched).then(|| Reduction::new(&ctx, &delta, n as u32));
        let spatial = matches!(options.mode, GpuMode::HwSpatial | GpuMode::HwSpatialPixel);
        let grid = spatial.then(|| GridIndices::new(&ctx.device, mesh, &geometry));
        let diagonal = mesh.bounds().extent().length();
        Ok(GpuHemicubeEngine {
            mesh,
            ctx,
            options,
            delta,
            geometry,
            raster,
            reduction,
            grid,
            batch,
            near: NEAR_FRACTION * diagonal,
            tolerance: TOLERANCE_FRACTION * diagonal,
            clocks: PhaseClocks::default(),
        })
    }

    /// The options it was built with.
    pub fn options(&self) -> &GpuOptions {
        &self.options
    }

    /// The device it draws with.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// Shooters per submission (1 in the HW modes).
    pub fn batch(&self) -> u32 {
        self.batch
    }

    /// Time per phase since the engine was built (or last reset).
    pub fn phase_times(&self) -> PhaseTimes {
        let c = &self.clocks;
        PhaseTimes {
            prepare: c.seconds(Phase::Prepare),
            gpu: c.seconds(Phase::Gpu),
            readback: c.seconds(Phase::Readback),
            sum: c.seconds(Phase::Sum),
        }
    }

    /// The patches whose triangles the last row of `workspace` sent to the
    /// GPU in HW+SC or HW+SC+PC (ascending, each once; back faces and the
    /// shooter are then rejected by the vertex shader); `None` in the
    /// other modes.
    pub fn sent_patches(&self, workspace: &GpuWorkspace) -> Option<Vec<u32>> {
        match (&self.grid, &workspace.mode) {
            (Some(grid), ModeWorkspace::Hw(w)) => Some(grid.patches(&self.geometry, &w.ranges)),
            _ => None,
        }
    }

    /// Zeroes the phase clocks.
    pub fn reset_phase_times(&self) {
        for clock in &self.clocks.0 {
            clock.store(0, Ordering::Relaxed);
        }
    }

    /// The row seen from any hemi-cube frame: F from the differential area
    /// at `frame.eye` (normal `frame.n`) to every patch but `exclude`, the
    /// GPU twin of radiant's `HemicubeEngine::view_row` (a point-to-patch
    /// row, e.g. from a patch of another mesh over the same space).
    /// [`FormFactorEngine::row`] is this with the shooter's own frame and
    /// the shooter excluded; in batched mode this draws a batch of one.
    ///
    /// # Panics
    /// If `exclude` is not a patch index, or the device is lost.
    pub fn view_row(
        &self,
        frame: &HemicubeFrame,
        exclude: Option<usize>,
        workspace: &mut GpuWorkspace,
        row: &mut FormFactorRow,
    ) {
        row.clear();
        let eye = Eye { frame: *frame, exclude };
        let GpuWorkspace { targets, mode } = workspace;
        match mode {
            ModeWorkspace::Hw(w) => hw::row(self, &eye, targets, w, row),
            ModeWorkspace::Batched(w) => batch::view_row(self, &eye, targets, w, row),
        }
    }

    /// Waits for the GPU and maps `buffer` for reading.
    ///
    /// # Panics
    /// If the device is lost (a driver failure, not an input error).
    pub(crate) fn map(
        &self,
        buffer: &wgpu::Buffer,
        submission: wgpu::SubmissionIndex,
        since: Instant,
    ) -> Instant {
        let (sender, receiver) = std::sync::mpsc::channel();
        buffer.slice(..).map_async(wgpu::MapMode::Read, move |result| {
            let _ = sender.send(result);
        });
        let wait = wgpu::PollType::Wait { submission_index: Some(submission), timeout: None };
        if let Err(e) = self.ctx.device.poll(wait) {
            panic!("GPU device lost while drawing a hemi-cube: {e}");
        }
        match receiver.recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => panic!("mapping the hemi-cube readback failed: {e}"),
            Err(e) => panic!("mapping the hemi-cube readback never completed: {e}"),
        }
        self.clocks.lap(Phase::Gpu, since)
    }
}

/// The first `bytes` of a mapped buffer.
///
/// # Panics
/// If the buffer is not mapped (a bug in this crate).
pub(crate) fn mapped(buffer: &wgpu::Buffer, bytes: u64) -> wgpu::BufferView {
    match buffer.slice(..bytes).get_mapped_range() {
        Ok(view) => view,
        Err(e) => panic!("the hemi-cube readback is not mapped: {e}"),
    }
}

/// Shooters per batch: 1 outside batched mode; else as asked or as many
/// as fit [`BATCH_MEMORY`] and [`BATCH_ROWS`] ([`BATCH_ROWS_SOFTWARE`] on
/// a CPU adapter), within the device's texture-size and dispatch limits.
fn batch_size(ctx: &GpuContext, options: &GpuOptions) -> Result<u32, GpuError> {
    if options.mode != GpuMode::Batched {
        return Ok(1);
    }
    let r = options.resolution as u64;
    let side = (ctx.limits.max_texture_dimension_2d as u64 / r).pow(2);
    let dispatch_limit = ctx.limits.max_compute_workgroups_per_dimension as u64 * 64 / r;
    let fit = (side.min(dispatch_limit) / 5) as u32;
    match options.batch {
        Some(0) => Err(GpuError::EmptyBatch),
        Some(b) if b > fit => Err(GpuError::BatchTooLarge { tiles: 5 * b, limit: 5 * fit }),
        Some(b) => Ok(b),
        None => {
            let rows =
                if ctx.info.device_type == wgpu::DeviceType::Cpu { BATCH_ROWS_SOFTWARE } else { BATCH_ROWS };
            Ok(((BATCH_MEMORY / (5 * r * r * 8)) as u32).clamp(1, fit.clamp(1, rows)))
        }
    }
}

impl FormFactorEngine for GpuHemicubeEngine<'_> {
    type Workspace = GpuWorkspace;

    fn mesh(&self) -> &Mesh {
        self.mesh
    }

    fn workspace(&self) -> GpuWorkspace {
        let targets = self.raster.targets(&self.ctx, 5 * self.batch);
        let mode = match &self.reduction {
            Some(reduction) => ModeWorkspace::Batched(batch::BatchWorkspace::new(self, reduction, &targets)),
            None => ModeWorkspace::Hw(hw::HwWorkspace::new(self)),
        };
        GpuWorkspace { targets, mode }
    }

    /// # Panics
    /// If `shooter` is not a patch index, or the device is lost.
    fn row(&self, shooter: usize, workspace: &mut GpuWorkspace, row: &mut FormFactorRow) {
        if let ModeWorkspace::Batched(w) = &mut workspace.mode {
            row.clear();
            return batch::row(self, shooter, &workspace.targets, w, row);
        }
        let eye = Eye::on_patch(self.mesh, shooter);
        self.view_row(&eye.frame, eye.exclude, workspace, row);
    }
}
