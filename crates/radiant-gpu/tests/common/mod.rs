//! The GPU tests' one convention for getting a device, shared by every GPU
//! test file (also radiant-cli's, by path) so that a change covers all.
//!
//! The tests need a graphics adapter; CI has Mesa's lavapipe. Without one
//! they fail with a message saying so, unless RADIANT_SKIP_GPU_TESTS=1.

use radiant_gpu::GpuContext;

/// The device, or `None` (skip) when RADIANT_SKIP_GPU_TESTS=1.
pub fn context() -> Option<GpuContext> {
    if std::env::var("RADIANT_SKIP_GPU_TESTS").is_ok_and(|v| v == "1") {
        eprintln!("RADIANT_SKIP_GPU_TESTS=1: GPU test skipped");
        return None;
    }
    match GpuContext::new() {
        Ok(ctx) => Some(ctx),
        Err(e) => panic!(
            "{e}\nThe GPU tests need a graphics adapter: install mesa-vulkan-drivers (lavapipe), \
             or set RADIANT_SKIP_GPU_TESTS=1 to skip them."
        ),
    }
}
