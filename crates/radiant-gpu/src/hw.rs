//! The paper's HW method, one row per submission: draw the five faces,
//! copy the item buffer into a mapped buffer, read it back and sum delta
//! form factors on the host (Rushmeier, Baum & Hall 1991, the hardware method). With spatial
//! coherence the host first picks, per face, the patches in front of the
//! shooter and not wholly outside one of the face's frustum planes, and
//! sends only their triangles (an index buffer per row).

use crate::engine::{Eye, GpuHemicubeEngine, GpuMode, Phase};
use crate::raster::{FaceDraw, FaceTargets};
use crate::sum;
use radiant::formfactor::FormFactorRow;
use radiant::formfactor::hemicube::{Face, frustum_mask};
use std::time::Instant;

/// Buffer rows are copied with this byte alignment (WebGPU's rule).
const ROW_ALIGNMENT: u32 = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;

/// Host-side state of a HW-mode workspace.
pub struct HwWorkspace {
    readback: wgpu::Buffer,
    /// Bytes per item-buffer row in `readback` (R x 4, padded).
    stride: u32,
    indices: wgpu::Buffer,
    /// Per face, the vertex indices to draw (spatial coherence).
    scratch: Vec<u32>,
    /// The last row's item buffer, unpadded (see `GpuWorkspace::items`).
    pub items: Vec<u32>,
}

impl HwWorkspace {
    pub fn new(engine: &GpuHemicubeEngine<'_>) -> HwWorkspace {
        let r = engine.options.resolution;
        let stride = (4 * r).div_ceil(ROW_ALIGNMENT) * ROW_ALIGNMENT;
        let rows = 3 * r as u64; // R (top) + 4 x R/2 (sides)
        let device = &engine.ctx.device;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("item readback"),
            size: rows * stride as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let spatial = engine.options.mode != GpuMode::Hw;
        let index_count = if spatial { 5 * engine.geometry.vertices.len() as u64 } else { 1 };
        let indices = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("face indices"),
            size: 4 * index_count,
            usage: wgpu::BufferUsages::INDEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let pixels = 3 * (r * r) as usize;
        HwWorkspace { readback, stride, indices, scratch: Vec::new(), items: vec![0; pixels] }
    }
}

/// First buffer row of each face in the readback (and the item layout).
fn first_row(face: Face, r: u32) -> u32 {
    if face == Face::Top { 0 } else { r + (face.index() as u32 - 1) * r / 2 }
}

/// The row seen from `eye` by the HW method into `row` (already cleared).
pub fn row(
    engine: &GpuHemicubeEngine<'_>,
    eye: &Eye,
    targets: &FaceTargets,
    ws: &mut HwWorkspace,
    row: &mut FormFactorRow,
) {
    let start = Instant::now();
    let frame = &eye.frame;
    let views =
        Face::ALL.map(|f| engine.geometry.view(frame, f, eye.excluded_id(), engine.near, engine.tolerance));
    let ctx = &engine.ctx;
    ctx.queue.write_buffer(&targets.views, 0, bytemuck::cast_slice(&views));
    let ranges = (engine.options.mode != GpuMode::Hw).then(|| {
        ws.scratch.clear();
        let ranges = cull(engine, eye, &mut ws.scratch);
        if !ws.scratch.is_empty() {
            ctx.queue.write_buffer(&ws.indices, 0, bytemuck::cast_slice(&ws.scratch));
        }
        ranges
    });
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let r = engine.options.resolution;
    let faces = Face::ALL.map(|face| FaceDraw {
        tile: face.index() as u32,
        side: face.is_side(),
        indices: ranges.as_ref().map(|ranges| ranges[face.index()].clone()),
    });
    engine.raster.encode_faces(&mut encoder, targets, &faces, ranges.as_ref().map(|_| &ws.indices));
    for face in Face::ALL {
        let [x, y] = targets.origin(face.index() as u32);
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &targets.items,
                mip_level: 0,
                origin: wgpu::Origin3d { x, y, z: 0 },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &ws.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: first_row(face, r) as u64 * ws.stride as u64,
                    bytes_per_row: Some(ws.stride),
                    rows_per_image: None,
                },
            },
            wgpu::Extent3d { width: r, height: face.rows(r as usize) as u32, depth_or_array_layers: 1 },
        );
    }
    let submission = ctx.queue.submit([encoder.finish()]);
    let mapped = engine.clocks.lap(Phase::Prepare, start);
    let waited = engine.map(&ws.readback, submission, mapped);
    unpad(&ws.readback, ws.stride, r, &mut ws.items);
    ws.readback.unmap();
    let read = engine.clocks.lap(Phase::Readback, waited);
    sum_faces(engine, &ws.items, row);
    engine.clocks.lap(Phase::Sum, read);
}

/// Copies the mapped rows (stride bytes apart) into `items`, R per row.
fn unpad(readback: &wgpu::Buffer, stride: u32, r: u32, items: &mut [u32]) {
    let bytes = crate::engine::mapped(readback, readback.size());
    let width = 4 * r as usize;
    for (k, out) in items.chunks_exact_mut(r as usize).enumerate() {
        let line = &bytes[k * stride as usize..][..width];
        out.copy_from_slice(bytemuck::cast_slice(line));
    }
}

/// The host sums over the read-back faces, per pixel or by runs.
fn sum_faces(engine: &GpuHemicubeEngine<'_>, items: &[u32], row: &mut FormFactorRow) {
    let r = engine.options.resolution as usize;
    for face in Face::ALL {
        let first = first_row(face, r as u32) as usize * r;
        let face_items = &items[first..first + r * face.rows(r)];
        if engine.options.mode == GpuMode::HwSpatialPixel {
            sum::by_runs(face_items, engine.delta.cumulative(face), row);
        } else {
            sum::per_pixel(face_items, engine.delta.face(face), row);
        }
    }
}

/// Spatial coherence on the host: per face, the vertex indices of the
/// patches but the excluded one in front of the eye (f64 test, the GPU's tolerance) and not
/// wholly outside one of the face's frustum planes (radiant's
/// `frustum_mask`, conservative by the same tolerance), appended to
/// `indices`; returns each face's range of `indices`. Used per row by HW+SC
/// and per shooter of a batch by the batched mode.
pub fn cull(engine: &GpuHemicubeEngine<'_>, eye: &Eye, indices: &mut Vec<u32>) -> [std::ops::Range<u32>; 5] {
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
