//! The batched mode's reduction on the GPU: item buffers to per-patch
//! form factors without reading a pixel back (shaders/reduce.wgsl).
//!
//! Sums are u32 fixed point with [`FIXED_POINT_SCALE`] = 2^31 units per
//! unit of form factor, added with `atomicAdd` (WGSL has no f32 atomics).
//! Rounding every pixel's delta factor would cost up to 2^-32 per pixel;
//! instead each face has an exclusive prefix table E[q] = round(2^31 C_q),
//! C_q the sum of the face's exact delta factors before pixel q in scan
//! order (radiant's `DeltaFormFactors::cumulative`), and a run of equal ids
//! from q0 to q1 adds E[q1] - E[q0]. The sum over a patch's runs then
//! differs from the exact sum of its delta factors by at most one rounding
//! per run end: |F_ij(GPU) - F_ij(exact sum)| <= 2^-31 x (runs of j in
//! the row's item buffers) + the f64 prefix error (a few ε). A row's total
//! is at most E[end] of the five faces, round(2^31 x 1.0) < 2^32, so the
//! u32 sums cannot overflow. Atomics are integer additions, so the result
//! does not depend on the order the GPU runs the invocations in.

use crate::GpuContext;
use crate::raster::FaceTargets;
use bytemuck::{Pod, Zeroable};
use radiant::formfactor::hemicube::{DeltaFormFactors, Face};
use wgpu::util::DeviceExt;

/// Fixed-point units per unit of form factor in the GPU sums.
pub const FIXED_POINT_SCALE: f64 = 2_147_483_648.0;

const WORKGROUP: u32 = 64;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Params {
    resolution: u32,
    patches: u32,
    layers: u32,
    side_offset: u32,
    columns: u32,
    padding: [u32; 3],
}

/// The reduction pipeline and its prefix tables.
pub struct Reduction {
    pipeline: wgpu::ComputePipeline,
    prefix: wgpu::Buffer,
    resolution: u32,
    patches: u32,
    side_offset: u32,
}

/// The exclusive fixed-point prefix table of one face: len + 1 entries.
fn prefix_table(cumulative: &[f64]) -> impl Iterator<Item = u32> + '_ {
    std::iter::once(0).chain(cumulative.iter().map(|&c| (c * FIXED_POINT_SCALE).round() as u32))
}

impl Reduction {
    pub fn new(ctx: &GpuContext, delta: &DeltaFormFactors, patches: u32) -> Reduction {
        let device = &ctx.device;
        let module = device.create_shader_module(wgpu::include_wgsl!("shaders/reduce.wgsl"));
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("reduce"),
            layout: None,
            module: &module,
            entry_point: Some("reduce_main"),
            compilation_options: Default::default(),
            cache: None,
        });
        let top: Vec<u32> = prefix_table(delta.cumulative(Face::Top)).collect();
        let side_offset = top.len() as u32;
        let table: Vec<u32> = top.into_iter().chain(prefix_table(delta.cumulative(Face::PosX))).collect();
        let prefix = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("prefix"),
            contents: bytemuck::cast_slice(&table),
            usage: wgpu::BufferUsages::STORAGE,
        });
        Reduction { pipeline, prefix, resolution: delta.resolution(), patches, side_offset }
    }

    /// Sums buffer for `shooters` rows (u32 per patch per shooter).
    pub fn sums_size(&self, shooters: u32) -> u64 {
        shooters as u64 * self.patches as u64 * 4
    }

    /// The bindings reducing `targets` into `sums`.
    pub fn bind(&self, ctx: &GpuContext, targets: &FaceTargets, sums: &wgpu::Buffer) -> ReduceBinding {
        let params = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("reduce params"),
            size: std::mem::size_of::<Params>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("reduce"),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(targets.item_atlas()),
                },
                wgpu::BindGroupEntry { binding: 1, resource: self.prefix.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: sums.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 3, resource: params.as_entire_binding() },
            ],
        });
        ReduceBinding { bind_group, params }
    }

    /// Records the reduction of the first `layers` tiles into the sums
    /// (which must be cleared before).
    pub fn encode(
        &self,
        ctx: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        binding: &ReduceBinding,
        targets: &FaceTargets,
        layers: u32,
    ) {
        let params = Params {
            resolution: self.resolution,
            patches: self.patches,
            layers,
            side_offset: self.side_offset,
            columns: targets.columns,
            padding: [0; 3],
        };
        ctx.queue.write_buffer(&binding.params, 0, bytemuck::bytes_of(&params));
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("reduce"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &binding.bind_group, &[]);
        pass.dispatch_workgroups((layers * self.resolution).div_ceil(WORKGROUP), 1, 1);
    }
}

/// A workspace's bind group for [`Reduction::encode`] and its parameters.
pub struct ReduceBinding {
    bind_group: wgpu::BindGroup,
    params: wgpu::Buffer,
}
