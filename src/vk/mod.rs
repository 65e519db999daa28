//! The thin ash layer: the only module that calls Vulkan directly.
//!
//! * `instance`: the loader, the instance, the validation layer's message capture, `list_devices`;
//! * `caps`: one query of what a physical device offers, and whether the crate can use it;
//! * `device`: the logical device every object keeps alive, made (or adopted) one way;
//! * `context`: `Context`, over a device the crate opened or an engine's handles;
//! * `requirements`: what the crate needs of a device, for engines, and the checks of it;
//! * `submit`: one-shot submissions from any thread, bounded waits, poisoning after a timeout;
//! * `memory`: bytes held and available, the context's memory limit;
//! * `buffer`: storage buffers through gpu-allocator, staging uploads and readbacks;
//! * `pipeline`: compute pipelines with push descriptors and push constants, 1-D dispatch splitting;
//! * `barrier`: memory barriers named by intent;
//! * `timestamps`: GPU timestamp queries.
//!
//! Everything is RAII: objects hold an `Arc<Device>` and free themselves in `Drop`.
mod barrier;
mod buffer;
mod caps;
mod context;
mod device;
mod instance;
mod memory;
mod pipeline;
mod requirements;
pub mod rt;
mod spirv;
mod submit;
mod timestamps;

pub use buffer::{Buffer, BufferUsage};
pub use context::Context;
pub use context::RawDevice;
pub use device::Device;
pub use instance::{list_devices, DeviceInfo, DeviceSelect};
pub use memory::MemoryReport;
pub use pipeline::{check_table, find_spec, Kernel, KernelSpec, Statistics};
pub use requirements::{requirements, unmet_requirements, Requirements};
pub use submit::{QueueLock, DEFAULT_WAIT_LIMIT};
pub(crate) use timestamps::QueryPool;
pub use timestamps::Timestamps;

/// A command buffer being recorded; only the Vulkan layer looks inside.
#[derive(Clone, Copy)]
pub struct Cmd(pub(crate) ash::vk::CommandBuffer);

impl Cmd {
    /// Wraps an engine's command buffer (in the recording state) for the crate's `record_*` calls.
    ///
    /// # Safety
    /// `cb` is a valid command buffer in the recording state, of the device the `Cmd` is used
    /// with, and no other thread records into it (or its pool) while the `Cmd` is in use.
    pub unsafe fn from_raw(cb: ash::vk::CommandBuffer) -> Cmd {
        Cmd(cb)
    }
    /// The raw handle, for an engine's own recording into a submission the crate made
    /// (`Context::submit`).
    pub fn raw(self) -> ash::vk::CommandBuffer {
        self.0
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
