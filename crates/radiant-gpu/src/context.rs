//! The wgpu device a GPU engine draws with, and why one could not be had.

use radiant::formfactor::hemicube::HemicubeError;
use thiserror::Error;

/// Why a GPU engine could not be built.
#[derive(Debug, Error)]
pub enum GpuError {
    #[error(
        "no graphics adapter found ({0}); install a Vulkan driver, e.g. `apt-get install mesa-vulkan-drivers` for the software one (lavapipe)"
    )]
    NoAdapter(String),
    #[error("the graphics adapter {adapter} refused a device: {reason}")]
    Device { adapter: String, reason: String },
    #[error(transparent)]
    Hemicube(#[from] HemicubeError),
    #[error(
        "hemi-cube resolution {resolution}: five faces do not fit the device's largest texture ({limit} pixels a side)"
    )]
    ResolutionTooLarge { resolution: u32, limit: u32 },
    #[error("batch size must be at least 1 shooter")]
    EmptyBatch,
    #[error("{tiles} faces per batch exceed the device's limit of {limit}; use a smaller batch")]
    BatchTooLarge { tiles: u32, limit: u32 },
}

/// A device and queue with the description of the adapter behind them.
#[derive(Clone, Debug)]
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
}

impl GpuContext {
    /// The first adapter wgpu offers (high-performance preference, no
    /// surface), with the adapter's own limits: real GPUs first, a software
    /// rasteriser (lavapipe, llvmpipe) when that is all there is.
    pub fn new() -> Result<GpuContext, GpuError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let options = wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            ..Default::default()
        };
        let adapter = pollster::block_on(instance.request_adapter(&options))
            .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let limits = adapter.limits();
        let descriptor = wgpu::DeviceDescriptor {
            label: Some("radiant-gpu"),
            required_limits: limits.clone(),
            ..wgpu::DeviceDescriptor::default()
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&descriptor))
            .map_err(|e| GpuError::Device { adapter: info.name.clone(), reason: e.to_string() })?;
        Ok(GpuContext { device, queue, info, limits })
    }

    /// "name (backend, device type)", for tables and logs.
    pub fn describe(&self) -> String {
        format!("{} ({:?}, {:?})", self.info.name, self.info.backend, self.info.device_type)
    }
}
