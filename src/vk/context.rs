//! `Context`: a device ready for the crate's work, opened by the crate (`Context::new`: instance,
//! physical-device choice, device) or over an engine's handles (`Context::from_raw`); both end in
//! `Device::adopt`. `Context::submit` records a one-time command buffer, submits it and waits for it
//! (bounded: see `submit.rs`); a context is safe to share between threads. With
//! `KDTREE_VALIDATION=1` the Khronos validation layer (with synchronization validation) is on and
//! every message it sends is collected; `submit` and `check_validation` turn them into
//! `Error::Validation`.
use super::caps::Caps;
use super::device::{make_allocator, Adopt, Device};
use super::instance::{
    load_entry, make_instance, make_messenger, rank, validation_requested, Debug, DeviceSelect, Messages,
};
use super::submit::{lock, QueueLock};
use super::Cmd;
use crate::{Error, Result};
use ash::vk;
use gpu_allocator::vulkan::Allocator;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// An engine's Vulkan objects, for `Context::from_raw`.
pub struct RawDevice<'a> {
    /// The loader.
    pub entry: ash::Entry,
    /// The engine's instance.
    pub instance: ash::Instance,
    /// The engine's device.
    pub device: ash::Device,
    /// Its physical device.
    pub physical: vk::PhysicalDevice,
    /// The queue family the crate's command buffers are recorded for.
    pub queue_family: u32,
    /// A queue of that family for the context's own one-shot work (uploads, readbacks), or None.
    pub queue: Option<vk::Queue>,
    /// The lock the engine takes around its own use of `queue` (`vkQueueSubmit`,
    /// `vkQueueWaitIdle`, ...); the context takes it around each of its submissions, so the two
    /// never overlap, as Vulkan requires of a queue. None: the context makes its own, and the
    /// engine must not use `queue` while the context may submit.
    pub queue_lock: Option<QueueLock>,
    /// The engine's allocator over `device`, or None for one of the crate's own.
    pub allocator: Option<Arc<Mutex<Allocator>>>,
    /// The device extensions the device was created with (Vulkan cannot report them).
    pub enabled_extensions: &'a [&'a std::ffi::CStr],
    /// The core features the device was created with.
    pub enabled_features: vk::PhysicalDeviceFeatures,
}

/// A headless Vulkan context: the device and everything needed to run compute work on it.
#[derive(Clone)]
pub struct Context {
    pub(crate) dev: Arc<Device>,
    /// a lower maxStorageBufferRange to enforce than the device's (tests of the size checks)
    range_limit: Option<u64>,
    /// lower compute limits to enforce than the device's (test-hooks: shared memory bytes,
    /// workgroup invocations)
    compute_caps: Option<(u32, u32)>,
}

/// Destroys what `Context::with_validation` made before the device took it over.
fn destroy_instance(instance: &ash::Instance, debug: Option<Debug>) {
    unsafe {
        if let Some((du, m)) = debug {
            du.destroy_debug_utils_messenger(m, None);
        }
        instance.destroy_instance(None);
    }
}

impl Context {
    /// Opens a device. Validation follows `KDTREE_VALIDATION`.
    pub fn new(select: DeviceSelect) -> Result<Context> {
        Self::with_validation(select, validation_requested())
    }

    /// Opens a device with the validation layer on or off.
    pub fn with_validation(select: DeviceSelect, validation: bool) -> Result<Context> {
        let entry = load_entry()?;
        let instance = make_instance(&entry, validation)?;
        let messages = Box::new(Messages { list: Mutex::new(Vec::new()) });
        let debug = match validation.then(|| make_messenger(&entry, &instance, &messages)).transpose() {
            Ok(d) => d,
            Err(e) => {
                destroy_instance(&instance, None);
                return Err(e);
            }
        };
        // from here on, a failure must destroy what was made
        let opened = (|| {
            let pds = unsafe { instance.enumerate_physical_devices() }
                .map_err(super::vk_err("vkEnumeratePhysicalDevices"))?;
            let (physical, caps) = match select {
                DeviceSelect::Index(i) => {
                    let &pd = pds.get(i).ok_or_else(|| {
                        Error::NoDevice(format!(
                            "--device {i}: only {} device(s) found (see `kdtree-vk devices`)",
                            pds.len()
                        ))
                    })?;
                    let caps = Caps::query(&instance, pd);
                    if let Some(why) = caps.unusable() {
                        return Err(Error::NoDevice(format!("device {i} cannot be used: {why}")));
                    }
                    (pd, caps)
                }
                DeviceSelect::Auto => {
                    let mut c: Vec<(vk::PhysicalDevice, Caps)> = pds
                        .iter()
                        .map(|&pd| (pd, Caps::query(&instance, pd)))
                        .filter(|(_, c)| c.unusable().is_none())
                        .collect();
                    c.sort_by_key(|(_, c)| rank(c.props.device_type));
                    c.into_iter().next().ok_or_else(|| {
                        Error::NoDevice(if pds.is_empty() {
                            "the Vulkan loader found no devices (install mesa-vulkan-drivers for lavapipe)".into()
                        } else {
                            "no device supports Vulkan 1.2 compute with push descriptors and subgroup operations \
                             (see `kdtree-vk devices`)"
                                .into()
                        })
                    })?
                }
            };
            let (raw, queue_family, ray_tracing, memory_budget, f64) = Device::create_raw(&instance, physical, &caps)?;
            let allocator = match make_allocator(&instance, &raw, physical, caps.bda) {
                Ok(a) => a,
                Err(e) => {
                    unsafe { raw.destroy_device(None) };
                    return Err(e);
                }
            };
            let queue = unsafe { raw.get_device_queue(queue_family, 0) };
            Ok((raw, physical, caps, queue_family, queue, allocator, ray_tracing, memory_budget, f64))
        })();
        match opened {
            Err(e) => {
                destroy_instance(&instance, debug);
                Err(e)
            }
            Ok((raw, physical, caps, queue_family, queue, allocator, ray_tracing, memory_budget, f64)) => {
                let a = Adopt {
                    entry,
                    instance,
                    raw,
                    physical,
                    queue_family,
                    queue: Some(queue),
                    queue_lock: None,
                    allocator,
                    owned: true,
                    ray_tracing,
                    memory_budget,
                    bda: caps.bda,
                    f64,
                    debug,
                    messages,
                };
                Ok(Context { dev: Arc::new(Device::adopt(a, &caps)), range_limit: None, compute_caps: None })
            }
        }
    }

    /// A context over an engine's own Vulkan objects (`RawDevice`). Nothing is created but what
    /// the crate's work needs later (pipelines, buffers through the engine's allocator or a new one
    /// over its device), and on drop only those are destroyed: the instance, device and queue stay
    /// the engine's. With a queue the context can also submit its own one-shot work (uploads,
    /// readbacks); without one, use only the `record_*` functions in the engine's command buffers.
    /// `requirements()` says what the engine's device must enable.
    ///
    /// # Safety
    /// The handles are valid, belong together and outlive the context and everything made from it;
    /// `enabled_extensions` and `enabled_features` are what the device was created with. The queue,
    /// if given, is a queue of `queue_family`, used by the engine only under `queue_lock` (or not at
    /// all while the context may submit). The allocator, if given, allocates from the device.
    ///
    /// # Errors
    /// `Error::NoDevice` naming every requirement the physical device or the enabled extensions and
    /// features miss; `Error::Invalid` if `queue_family` does not exist or has no compute;
    /// `Error::OutOfMemory` if no allocator is given and one cannot be created.
    pub unsafe fn from_raw(raw: RawDevice<'_>) -> Result<Context> {
        let RawDevice { entry, instance, device, physical, queue_family, queue, queue_lock, allocator, .. } = raw;
        let caps = Caps::query(&instance, physical);
        let mut unmet = caps.unmet();
        unmet.extend(super::requirements::unmet_enabled(&caps, raw.enabled_extensions, &raw.enabled_features));
        if !unmet.is_empty() {
            return Err(Error::NoDevice(format!("{} cannot be used: {}", caps.name, unmet.join("; "))));
        }
        let qf = caps
            .queue_families
            .get(queue_family as usize)
            .ok_or_else(|| Error::Invalid(format!("queue family {queue_family} does not exist")))?;
        if !qf.queue_flags.contains(vk::QueueFlags::COMPUTE) {
            return Err(Error::Invalid(format!("queue family {queue_family} has no compute")));
        }
        let allocator = match allocator {
            Some(a) => a,
            None => make_allocator(&instance, &device, physical, false)?,
        };
        let memory_budget = raw.enabled_extensions.contains(&ash::ext::memory_budget::NAME);
        let a = Adopt {
            entry,
            instance,
            raw: device,
            physical,
            queue_family,
            queue,
            queue_lock,
            allocator,
            owned: false,
            // the benchmark's anchors only on devices the crate opened
            ray_tracing: false,
            memory_budget,
            // whether the engine enabled bufferDeviceAddress is not reported: the build of scenes
            // beyond maxStorageBufferRange is for devices the crate opened
            bda: false,
            // the f64 trace (and its ablation) is for devices the crate opened: an engine's chain is
            // checked for what the crate needs, which shaderFloat64 is not
            f64: false,
            debug: None,
            messages: Box::new(Messages { list: Mutex::new(Vec::new()) }),
        };
        Ok(Context { dev: Arc::new(Device::adopt(a, &caps)), range_limit: None, compute_caps: None })
    }

    /// The allocator the context allocates from (an engine may share it).
    pub fn allocator(&self) -> Arc<Mutex<Allocator>> {
        (*self.dev.allocator).clone()
    }

    /// The device's name, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)" or "NVIDIA H100 80GB HBM3".
    pub fn device_name(&self) -> &str {
        &self.dev.name
    }
    /// Whether the device is a CPU driver (lavapipe, SwiftShader).
    pub fn is_cpu(&self) -> bool {
        self.dev.device_type == vk::PhysicalDeviceType::CPU
    }
    /// The device's subgroup size.
    pub fn subgroup_size(&self) -> u32 {
        self.dev.subgroup_size
    }
    /// The largest storage buffer the device binds (maxStorageBufferRange, or a lower test limit).
    pub fn max_storage_buffer_range(&self) -> u64 {
        let dev = self.dev.limits.max_storage_buffer_range as u64;
        self.range_limit.map_or(dev, |l| l.min(dev))
    }

    /// The same device, but buffers above `bytes` are refused as if that were the device's
    /// maxStorageBufferRange (to exercise size checks without giant inputs).
    pub fn with_storage_range_limit(&self, bytes: u64) -> Context {
        Context { dev: self.dev.clone(), range_limit: Some(bytes), compute_caps: self.compute_caps }
    }

    /// Test hook: compute pipelines made on this device so far.
    #[cfg(feature = "test-hooks")]
    pub fn pipelines_made(&self) -> u64 {
        self.dev.pipelines_made.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Test hook: the same device, but reporting at most `shared_bytes` of shared memory and
    /// `invocations` threads a workgroup (as a smaller device would); every kernel is chosen and
    /// checked against these.
    #[cfg(feature = "test-hooks")]
    pub fn with_compute_limits(&self, shared_bytes: u32, invocations: u32) -> Context {
        Context {
            dev: self.dev.clone(),
            range_limit: self.range_limit,
            compute_caps: Some((shared_bytes, invocations)),
        }
    }
    /// maxComputeWorkGroupCount.x.
    pub fn max_workgroup_count_x(&self) -> u32 {
        self.dev.limits.max_compute_work_group_count[0]
    }
    /// The most threads one 1-D workgroup can have (maxComputeWorkGroupInvocations and
    /// maxComputeWorkGroupSize.x).
    pub fn max_workgroup_invocations(&self) -> u32 {
        let dev =
            self.dev.limits.max_compute_work_group_invocations.min(self.dev.limits.max_compute_work_group_size[0]);
        self.compute_caps.map_or(dev, |(_, i)| i.min(dev))
    }
    /// maxComputeSharedMemorySize (or a lower test limit).
    pub fn max_shared_memory(&self) -> u32 {
        let dev = self.dev.limits.max_compute_shared_memory_size;
        self.compute_caps.map_or(dev, |(s, _)| s.min(dev))
    }
    /// maxComputeWorkGroupCount.y.
    pub fn max_workgroup_count_y(&self) -> u32 {
        self.dev.limits.max_compute_work_group_count[1]
    }
    /// Size of the largest device-local heap.
    pub fn device_local_bytes(&self) -> u64 {
        self.dev.device_local_bytes
    }
    /// Whether bufferDeviceAddress is enabled (the crate opened the device and it has the feature):
    /// then a build may exceed maxStorageBufferRange.
    pub fn buffer_device_address(&self) -> bool {
        self.dev.bda
    }

    /// Whether the device was created with shaderFloat64 (where offered: a device of
    /// `f64_trace`, or KDTREE_F64=1 for the benchmark's f64 ablation; never with KDTREE_NO_F64=1).
    pub fn float64_enabled(&self) -> bool {
        self.dev.f64
    }

    /// Whether shaders may read the SM's cycle counter (VK_KHR_shader_clock, enabled with
    /// KDTREE_SHADER_CLOCK where offered): the subtree pass's stage clock (`st-clock`).
    pub fn shader_clock(&self) -> bool {
        self.dev.shader_clock
    }

    /// Whether the shipped trace kernel is the f64 one: the device was created with shaderFloat64
    /// and is one where that measurably pays (GH100: H100, H200). Everywhere else, and with
    /// KDTREE_NO_F64=1, the f64-free kernel ships.
    pub fn f64_trace(&self) -> bool {
        self.dev.f64 && super::device::f64_trace_pays(self.device_name())
    }

    /// Whether the device has the driver's ray tracing enabled (the benchmark's anchors).
    pub fn ray_tracing_supported(&self) -> bool {
        self.dev.rt.is_some()
    }
    /// Whether the validation layer is on.
    pub fn validation_enabled(&self) -> bool {
        self.dev.debug.is_some()
    }
    /// Nanoseconds per timestamp tick.
    pub fn timestamp_period(&self) -> f64 {
        self.dev.limits.timestamp_period as f64
    }

    /// Validation messages collected so far (emptied by the call).
    pub fn take_validation_messages(&self) -> Vec<String> {
        std::mem::take(&mut *lock(&self.dev.messages.list))
    }

    /// `Err(Validation)` if the layer has said anything since the last check.
    pub fn check_validation(&self) -> Result<()> {
        let m = self.take_validation_messages();
        if m.is_empty() {
            Ok(())
        } else {
            Err(Error::Validation { count: m.len(), first: m[0].clone() })
        }
    }

    /// Records with `f` into a command buffer of its own, submits it and waits for the GPU, at most
    /// the wait limit (`set_wait_limit`). `what` names the submission in errors. Any number of
    /// threads may submit at once.
    ///
    /// # Errors
    /// `Error::Timeout` or `Error::DeviceLost` (then this and every later call fail:
    /// `Error::ContextUnusable`), what `f` returns, `Error::Validation` for validation messages.
    pub fn submit<R>(&self, what: &str, f: impl FnOnce(Cmd) -> Result<R>) -> Result<R> {
        let s = self.dev.submitter.as_ref().ok_or_else(|| {
            Error::Invalid(
                "this context wraps an engine's device without a queue: record into the engine's command buffer \
                 instead"
                    .into(),
            )
        })?;
        let r = s.run(&self.dev.raw, what, |cb| f(Cmd(cb)))?;
        self.check_validation()?;
        Ok(r)
    }

    /// The most a submission may take before it fails with `Error::Timeout` (default
    /// `DEFAULT_WAIT_LIMIT`, or `KDTREE_WAIT_LIMIT_MS`); shared by every clone of the context.
    pub fn set_wait_limit(&self, limit: Duration) {
        if let Some(s) = &self.dev.submitter {
            s.set_limit(limit);
        }
    }

    /// The wait limit in force.
    pub fn wait_limit(&self) -> Duration {
        self.dev.submitter.as_ref().map_or(super::submit::DEFAULT_WAIT_LIMIT, |s| s.limit())
    }

    /// Why the context can no longer be used (after a timeout or a lost device), or None.
    pub fn unusable_reason(&self) -> Option<String> {
        self.dev.submitter.as_ref().and_then(|s| s.poisoned())
    }

    /// The lock that serializes submissions to the context's queue (the engine's, if it gave one).
    pub fn queue_lock(&self) -> Option<QueueLock> {
        self.dev.submitter.as_ref().map(|s| s.queue_lock())
    }

    pub(crate) fn check_usable(&self) -> Result<()> {
        match self.dev.submitter.as_ref().and_then(|s| s.poisoned_error()) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    pub(crate) fn set_name(&self, handle: impl vk::Handle, name: &str) {
        if let Some(du) = &self.dev.debug_device {
            if let Ok(c) = std::ffi::CString::new(name) {
                let info = vk::DebugUtilsObjectNameInfoEXT::default().object_handle(handle).object_name(&c);
                let _ = unsafe { du.set_debug_utils_object_name(&info) };
            }
        }
    }
}
