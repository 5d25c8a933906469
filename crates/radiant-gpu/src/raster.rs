//! Drawing patch ids into hemi-cube faces on the GPU: one render pipeline
//! (shaders/raster.wgsl) writing the patch id into an R32Uint layer of a
//! texture array with a Depth32Float test, one layer per face.
//!
//! Conventions, matched to the CPU raster (radiant's `hemicube::raster`):
//! pixel (c, r) of a face is sampled at its centre; a side face is the
//! upper R/2 rows of its R x R layer (viewport R x R/2); the depth stored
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

/// Item and depth layers of one workspace, with the views they are drawn
/// from (one [`View`] per layer).
pub struct FaceTargets {
    pub items: wgpu::Texture,
    item_layers: Vec<wgpu::TextureView>,
    depth_layers: Vec<wgpu::TextureView>,
    pub views: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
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

    /// Targets with `layers` faces.
    pub fn targets(&self, ctx: &GpuContext, layers: u32) -> FaceTargets {
        let device = &ctx.device;
        let size =
            wgpu::Extent3d { width: self.resolution, height: self.resolution, depth_or_array_layers: layers };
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
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let items = texture(
            "items",
            ITEM_FORMAT,
            usage | wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let depth = texture("depth", DEPTH_FORMAT, usage);
        let layer_views = |t: &wgpu::Texture| -> Vec<wgpu::TextureView> {
            (0..layers)
                .map(|k| {
                    t.create_view(&wgpu::TextureViewDescriptor {
                        dimension: Some(wgpu::TextureViewDimension::D2),
                        base_array_layer: k,
                        array_layer_count: Some(1),
                        ..Default::default()
                    })
                })
                .collect()
        };
        let views = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("views"),
            size: (layers as usize * std::mem::size_of::<View>()) as u64,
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
            item_layers: layer_views(&items),
            depth_layers: layer_views(&depth),
            items,
            views,
            bind_group,
        }
    }

    /// Records the drawing of layer `layer` with view `layer` of
    /// `targets.views`: cleared to [`NONE`] and depth 0, then every
    /// triangle, or only those whose vertex indices `indices` lists.
    pub fn encode_face(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        targets: &FaceTargets,
        layer: u32,
        side: bool,
        indices: Option<(&wgpu::Buffer, Range<u32>)>,
    ) {
        let clear = wgpu::Color { r: NONE as f64, g: 0.0, b: 0.0, a: 0.0 };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("face"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &targets.item_layers[layer as usize],
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Clear(clear), store: wgpu::StoreOp::Store },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth_layers[layer as usize],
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
        let r = self.resolution;
        let rows = if side { r / 2 } else { r };
        pass.set_viewport(0.0, 0.0, r as f32, rows as f32, 0.0, 1.0);
        pass.set_scissor_rect(0, 0, r, rows);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &targets.bind_group, &[]);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        match indices {
            None => pass.draw(0..self.vertex_count, layer..layer + 1),
            Some((buffer, range)) => {
                pass.set_index_buffer(buffer.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(range, 0, layer..layer + 1);
            }
        }
    }
}

impl FaceTargets {
    /// The view of every layer from the whole texture array (for the
    /// reduction's `texture_2d_array<u32>`).
    pub fn item_array(&self) -> wgpu::TextureView {
        self.items.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        })
    }
}
