//! The thin ash layer: the only module that calls Vulkan directly.
//!
//! * `context`: headless instance, device, queue, allocator, one-shot submissions, validation capture;
//! * `buffer`: storage buffers through gpu-allocator, staging uploads and readbacks;
//! * `pipeline`: compute pipelines with push descriptors and push constants, 1-D dispatch splitting;
//! * `barrier`: memory barriers named by intent;
//! * `timestamps`: GPU timestamp queries.
//!
//! Everything is RAII: objects hold an `Arc<Device>` and free themselves in `Drop`.
mod barrier;
mod buffer;
mod context;
mod pipeline;
pub mod rt;
mod timestamps;


pub use buffer::{Buffer, BufferUsage};
pub use context::{list_devices, Context, Device, DeviceInfo, DeviceSelect};
pub use pipeline::Kernel;
pub use timestamps::Timestamps;

/// A command buffer being recorded; only the Vulkan layer looks inside.
#[derive(Clone, Copy)]
pub struct Cmd(pub(crate) ash::vk::CommandBuffer);

impl Cmd {
    /// Wraps an engine's command buffer (in the recording state) for the crate's `record_*` calls.
    pub fn from_raw(cb: ash::vk::CommandBuffer) -> Cmd {
        Cmd(cb)
    }
}

impl Buffer {
    /// The raw handle, for binding the crate's outputs in an engine's own descriptor sets.
    pub fn raw(&self) -> ash::vk::Buffer {
        self.raw
    }
}

pub(crate) fn vk_err(call: &'static str) -> impl FnOnce(ash::vk::Result) -> crate::Error {
    move |r| crate::Error::Vulkan { call, result: format!("{r:?}") }
}
