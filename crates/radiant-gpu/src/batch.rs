//! The batched mode: the five faces of up to B shooters drawn per
//! submission into the tiles of one atlas texture from the resident
//! geometry, reduced on the GPU to per-patch fixed-point sums
//! ([`crate::reduce`]), and only those sums read back, once per batch.
//!
//! The form-factor trait asks for one row at a time; a workspace asked for
//! row i that it does not hold computes rows i..i+B at once and serves the
//! following requests from them (the matrix builders ask for ascending
//! rows per thread, so little is computed twice).

use crate::engine::{Eye, GpuHemicubeEngine, Phase};
use crate::raster::{FaceDraw, FaceTargets};
use crate::reduce::{FIXED_POINT_SCALE, ReduceBinding, Reduction};
use radiant::formfactor::FormFactorRow;
use radiant::formfactor::hemicube::{Face, frustum_mask};
use std::time::Instant;

/// Device buffers and the last batch's sums.
pub struct BatchWorkspace {
    sums: wgpu::Buffer,
    readback: wgpu::Buffer,
    binding: ReduceBinding,
    /// Vertex indices each tile draws (spatial coherence), and their
    /// host copy.
    indices: wgpu::Buffer,
    scratch: Vec<u32>,
    /// Rows first..first + len are in `values` (len = 0: none yet).
    first: usize,
    len: usize,
    /// Fixed-point sums, one row of N per shooter of the batch.
    values: Vec<u32>,
}

impl BatchWorkspace {
    pub fn new(
        engine: &GpuHemicubeEngine<'_>,
        reduction: &Reduction,
        targets: &FaceTargets,
    ) -> BatchWorkspace {
        let size = reduction.sums_size(engine.batch);
        let buffer = |label, usage| {
            engine.ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        use wgpu::BufferUsages as U;
        let sums = buffer("sums", U::STORAGE | U::COPY_SRC | U::COPY_DST);
        let readback = buffer("sums readback", U::MAP_READ | U::COPY_DST);
        let binding = reduction.bind(&engine.ctx, targets, &sums);
        // At most every vertex in every tile of a batch.
        let index_bytes = 4 * 5 * engine.batch as u64 * engine.geometry.vertices.len().max(1) as u64;
        let indices = engine.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("batch face indices"),
            size: index_bytes,
            usage: U::INDEX | U::COPY_DST,
            mapped_at_creation: false,
        });
        BatchWorkspace {
            sums,
            readback,
            binding,
            indices,
            scratch: Vec::new(),
            first: 0,
            len: 0,
            values: Vec::new(),
        }
    }
}

/// Row `shooter` into `row` (already cleared), from the workspace's batch
/// or from a new one starting at `shooter`.
pub fn row(
    engine: &GpuHemicubeEngine<'_>,
    shooter: usize,
    targets: &FaceTargets,
    ws: &mut BatchWorkspace,
    row: &mut FormFactorRow,
) {
    if !(ws.first..ws.first + ws.len).contains(&shooter) {
        let len = (engine.batch as usize).min(engine.mesh.patches().len() - shooter);
        let eyes: Vec<Eye> = (shooter..shooter + len).map(|i| Eye::on_patch(engine.mesh, i)).collect();
        draw(engine, &eyes, targets, ws);
        (ws.first, ws.len) = (shooter, len);
    }
    fill(engine, ws, shooter - ws.first, row);
}

/// The row seen from `eye` into `row` (already cleared): a batch of one,
/// which replaces the workspace's batch.
pub fn view_row(
    engine: &GpuHemicubeEngine<'_>,
    eye: &Eye,
    targets: &FaceTargets,
    ws: &mut BatchWorkspace,
    row: &mut FormFactorRow,
) {
    draw(engine, std::slice::from_ref(eye), targets, ws);
    ws.len = 0;
    fill(engine, ws, 0, row);
}

/// Row `k` of the sums in the workspace into `row`.
fn fill(engine: &GpuHemicubeEngine<'_>, ws: &BatchWorkspace, k: usize, row: &mut FormFactorRow) {
    let start = Instant::now();
    let n = engine.mesh.patches().len();
    for (j, &s) in ws.values[k * n..][..n].iter().enumerate() {
        if s > 0 {
            row.add(j, s as f64 / FIXED_POINT_SCALE);
        }
    }
    engine.clocks.lap(Phase::Sum, start);
}

/// Draws and reduces the hemi-cubes of `eyes` (at most the batch size) and
/// reads their sums back into the workspace, one row per eye.
fn draw(engine: &GpuHemicubeEngine<'_>, eyes: &[Eye], targets: &FaceTargets, ws: &mut BatchWorkspace) {
    let start = Instant::now();
    let len = eyes.len();
    let views: Vec<_> = eyes
        .iter()
        .flat_map(|eye| {
            Face::ALL.map(|f| {
                engine.geometry.view(&eye.frame, f, eye.excluded_id(), engine.near, engine.tolerance)
            })
        })
        .collect();
    let ctx = &engine.ctx;
    ctx.queue.write_buffer(&targets.views, 0, bytemuck::cast_slice(&views));
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    encoder.clear_buffer(&ws.sums, 0, None);
    ws.scratch.clear();
    let ranges: Vec<_> = eyes.iter().flat_map(|eye| cull(engine, eye, &mut ws.scratch)).collect();
    if !ws.scratch.is_empty() {
        ctx.queue.write_buffer(&ws.indices, 0, bytemuck::cast_slice(&ws.scratch));
    }
    let faces: Vec<FaceDraw> = (0..5 * len as u32)
        .zip(&ranges)
        .map(|(tile, range)| FaceDraw {
            tile,
            side: tile % 5 != 0,
            indices: Some(std::slice::from_ref(range)),
        })
        .collect();
    engine.raster.encode_faces(&mut encoder, targets, &faces, Some(&ws.indices));
    let reduction = engine.reduction.as_ref().expect("a batched workspace comes with the engine's reduction");
    reduction.encode(ctx, &mut encoder, &ws.binding, targets, 5 * len as u32);
    let bytes = reduction.sums_size(len as u32);
    encoder.copy_buffer_to_buffer(&ws.sums, 0, &ws.readback, 0, Some(bytes));
    let submission = ctx.queue.submit([encoder.finish()]);
    let submitted = engine.clocks.lap(Phase::Prepare, start);
    let waited = engine.map(&ws.readback, submission, submitted);
    {
        let mapped = crate::engine::mapped(&ws.readback, bytes);
        ws.values.clear();
        ws.values.extend_from_slice(bytemuck::cast_slice(&mapped));
    }
    ws.readback.unmap();
    engine.clocks.lap(Phase::Readback, waited);
}

/// The batched mode's culling on the host: per face, the vertex indices of
/// the patches but the excluded one in front of the eye (f64 test, the
/// GPU's tolerance) and not wholly outside one of the face's frustum
/// planes (radiant's `frustum_mask`, conservative by the same tolerance),
/// appended to `indices`; returns each face's range of `indices`. O(N)
/// per shooter, unlike HW+SC's grid ([`crate::grid`]).
fn cull(engine: &GpuHemicubeEngine<'_>, eye: &Eye, indices: &mut Vec<u32>) -> [std::ops::Range<u32>; 5] {
    let frame = &eye.frame;
    let mut faces: [Vec<u32>; 5] = Default::default();
    for (j, patch) in engine.mesh.patches().iter().enumerate() {
        if Some(j) == eye.exclude || (frame.eye - patch.centroid).dot(patch.normal) <= engine.tolerance {
            continue;
        }
        let outside = patch
            .polygon
            .vertices()
            .iter()
            .fold(u16::MAX, |out, &p| out & !frustum_mask(frame.to_local(p), engine.tolerance));
        let (first, count) = engine.geometry.ranges[j];
        for face in Face::ALL {
            if outside & face.frustum_bits() == 0 {
                faces[face.index()].extend(first..first + count);
            }
        }
    }
    faces.each_ref().map(|f| {
        let begin = indices.len() as u32;
        indices.extend_from_slice(f);
        begin..indices.len() as u32
    })
}
