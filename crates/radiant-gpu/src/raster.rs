//! Drawing patch ids into hemi-cube faces on the GPU: one render pipeline
//! (shaders/raster.wgsl) writing the patch id into an R32Uint atlas with a
//! Depth32Float test, one R x R tile per face (a "layer" in the reduction), all the faces of
//! a submission in one render pass with a viewport and scissor per tile.
//! (An array texture with a render pass per layer was tried first: on
//! lavapipe each pass then cost time proportional to the number of layers,
//! about 3 ms per pass at 80 layers against 0.5 ms at 5.)
//!
//! Conventions, matched to the CPU raster (radiant's `hemicube::raster`):
//! pixel (c, r) of a face is sampled at its centre; a side face is the
//! upper R/2 rows of its R x R tile (viewport R x R/2); the depth stored
//! is z = near / d, affine in screen space like the CPU's w = 1/d, and the
//! test is strict (`Greater`) with primitives in ascending patch id, so
//! exact ties go to the smaller id as on the CPU (Vulkan and WebGPU keep
//! primitive order for depth tests). The fill rule is the same top-left
//! rule on pixel centres; the differences are the precision of the edge
//! arithmetic: the hardware snaps vertices to a sub-pixel grid (8 bits on
//! lavapipe and most GPUs) and works from f32 positions, the CPU from f64,
//! so a pixel whose centre lies within about 1/256 pixel of an edge may go
//! to the other side of it, and depth ties between surfaces meeting at an
//! edge resolve from f32 rather than f64 interpolation.

use crate::GpuContext;
use crate::geometry::{Geometry, View};
use radiant::formfactor::hemicube::NONE;
use std::ops::Range;
use wgpu::util::DeviceExt;

/// Colour format of the item buffer.
pub const ITEM_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// Format of the depth buffer.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The pipeline and the geometry resident on the device.
pub struct IdRaster {
    pipeline: wgpu::RenderPipeline,
    vertices: wgpu::Buffer,
    planes: wgpu::Buffer,
    vertex_count: u32,
    resolution: u32,
}

/// The item and depth atlases of one workspace, with the views the tiles
/// are drawn from (one [`View`] per tile).
pub struct FaceTargets {
    pub items: wgpu::Texture,
    item_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    pub views: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    /// Tiles per atlas row.
    pub columns: u32,
    resolution: u32,
}

/// One face to draw: its tile (= view index) and, with spatial coherence,
/// the ranges of the index buffer listing its triangles.
pub struct FaceDraw<'a> {
    pub tile: u32,
    pub side: bool,
    pub indices: Option<&'a [Range<u32>]>,
}

/// Tiles per atlas row and atlas rows for `tiles` tiles of R x R within a
/// `limit`-pixel texture side; `None` if they do not fit.
pub fn atlas_shape(tiles: u32, resolution: u32, limit: u32) -> Option<(u32, u32)> {
    let columns = (limit / resolution).min(tiles).max(1);
    let rows = tiles.div_ceil(columns);
    (resolution <= limit && rows * resolution <= limit).then_some((columns, rows))
}

impl IdRaster {
    /// Uploads the geometry once and builds the pipeline for resolution R.
    pub fn new(ctx: &GpuContext, geometry: &Geometry, resolution: u32) -> IdRaster {
        let device = &ctx.device;
        let module = device.create_shader_module(wgpu::include_wgsl!("shaders/raster.wgsl"));
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Uint32];
        let layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<crate::geometry::Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &attributes,
        };
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("hemicube ids"),
            layout: None,
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vertex_main"),
                compilation_options: Default::default(),
                buffers: &[Some(layout)],
            },
            primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Greater),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fragment_main"),
                compilation_options: Default::default(),
                targets: &[Some(ITEM_FORMAT.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        let init = |label, contents: &[u8], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let vertices = init("vertices", bytemuck::cast_slice(&geometry.vertices), wgpu::BufferUsages::VERTEX);
        let planes = init("planes", bytemuck::cast_slice(&geometry.planes), wgpu::BufferUsages::STORAGE);
        IdRaster { pipeline, vertices, planes, vertex_count: geometry.vertices.len() as u32, resolution }
    }

    /// Targets for `tiles` faces, which [`atlas_shape`] must accept.
    pub fn targets(&self, ctx: &GpuContext, tiles: u32) -> FaceTargets {
        let device = &ctx.device;
        let r = self.resolution;
        let (columns, rows) =
            atlas_shape(tiles, r, ctx.limits.max_texture_dimension_2d).unwrap_or((1, tiles));
        let size = wgpu::Extent3d { width: columns * r, height: rows * r, depth_or_array_layers: 1 };
        let texture = |label, format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        use wgpu::TextureUsages as U;
        let items = texture("items", ITEM_FORMAT, U::RENDER_ATTACHMENT | U::COPY_SRC | U::TEXTURE_BINDING);
        let depth = texture("depth", DEPTH_FORMAT, U::RENDER_ATTACHMENT);
        let views = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("views"),
            size: (tiles as usize * std::mem::size_of::<View>()) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("raster"),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: views.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: self.planes.as_entire_binding() },
            ],
        });
        FaceTargets {
            item_view: items.create_view(&Default::default()),
            depth_view: depth.create_view(&Default::default()),
            items,
            views,
            bind_group,
            columns,
            resolution: r,
        }
    }

    /// Records one render pass that clears the atlases (items to [`NONE`],
    /// depth to 0) and draws each face of `faces` into its tile with view
    /// `tile` of `targets.views`: every triangle, or those whose vertex
    /// indices the face's ranges of `index_buffer` list.
    pub fn encode_faces(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        targets: &FaceTargets,
        faces: &[FaceDraw<'_>],
        index_buffer: Option<&wgpu::Buffer>,
    ) {
        let clear = wgpu::Color { r: NONE as f64, g: 0.0, b: 0.0, a: 0.0 };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("faces"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &targets.item_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Clear(clear), store: wgpu::StoreOp::Store },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &targets.bind_group, &[]);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        if let Some(buffer) = index_buffer {
            pass.set_index_buffer(buffer.slice(..), wgpu::IndexFormat::Uint32);
        }
        let r = self.resolution;
        for face in faces {
            let [x, y] = targets.origin(face.tile);
            let rows = if face.side { r / 2 } else { r };
            pass.set_viewport(x as f32, y as f32, r as f32, rows as f32, 0.0, 1.0);
            pass.set_scissor_rect(x, y, r, rows);
            let tile = face.tile..face.tile + 1;
            match (face.indices, index_buffer) {
                (Some(ranges), Some(_)) => {
                    ranges.iter().for_each(|range| pass.draw_indexed(range.clone(), 0, tile.clone()))
                }
                _ => pass.draw(0..self.vertex_count, tile),
            }
        }
    }
}

impl FaceTargets {
    /// The atlas pixel of the top-left corner of tile `tile`.
    pub fn origin(&self, tile: u32) -> [u32; 2] {
        [(tile % self.columns) * self.resolution, (tile / self.columns) * self.resolution]
    }

    /// The whole item atlas (for the reduction's `texture_2d<u32>`).
    pub fn item_atlas(&self) -> &wgpu::TextureView {
        &self.item_view
    }
}
