//! The paper's HW method, one row per submission: draw the five faces,
//! copy the item buffer into a mapped buffer, read it back and sum delta
//! form factors on the host (Rushmeier, Baum & Hall 1991), per pixel or,
//! in HW+SC+PC, by runs with radiant's [`sum::runs`]. With spatial
//! coherence (HW+SC, HW+SC+PC) every face draws only the index ranges of
//! the grid cells in front of the shooter ([`crate::grid`]).

use crate::engine::{Eye, GpuHemicubeEngine, GpuMode, Phase};
use crate::raster::{FaceDraw, FaceTargets};
use radiant::formfactor::FormFactorRow;
use radiant::formfactor::hemicube::{Face, FrontCells, sum};
use std::ops::Range;
use std::time::Instant;

/// Buffer rows are copied with this byte alignment (WebGPU's rule).
const ROW_ALIGNMENT: u32 = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;

/// Host-side state of a HW-mode workspace.
pub struct HwWorkspace {
    readback: wgpu::Buffer,
    /// Bytes per item-buffer row in `readback` (R x 4, padded).
    stride: u32,
    /// Spatial coherence: the grid cells in front, and the index ranges
    /// the last row drew (every face the same).
    front: FrontCells,
    pub ranges: Vec<Range<u32>>,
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
        let pixels = 3 * (r * r) as usize;
        let (front, ranges) = (FrontCells::default(), Vec::new());
        HwWorkspace { readback, stride, front, ranges, items: vec![0; pixels] }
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
    if let Some(grid) = &engine.grid {
        grid.ranges(frame, &mut ws.front, &mut ws.ranges);
    }
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let r = engine.options.resolution;
    let faces = Face::ALL.map(|face| FaceDraw {
        tile: face.index() as u32,
        side: face.is_side(),
        indices: engine.grid.as_ref().map(|_| ws.ranges.as_slice()),
    });
    engine.raster.encode_faces(&mut encoder, targets, &faces, engine.grid.as_ref().map(|g| g.buffer()));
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
            sum::runs(face_items, engine.delta.cumulative(face), |j, f| row.add(j, f));
        } else {
            sum::per_pixel(face_items, engine.delta.face(face), |j, f| row.add(j, f));
        }
    }
}
