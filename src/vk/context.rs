//! Instance, physical-device choice, logical device, queue and allocator; headless (no surface).
//! `Context::submit` records a one-time command buffer, submits it and waits for it (bounded: see
//! `submit.rs`); a context is safe to share between threads, each submission has its own command
//! pool, command buffer and fence, and only `vkQueueSubmit` is serialized. With
//! `KDTREE_VALIDATION=1` the Khronos validation layer (with synchronization validation) is on and every
//! message it sends is collected;
//! `submit` and `check_validation` turn collected messages into `Error::Validation`.
use super::{vk_err, Cmd};
use crate::{Error, Result};
use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use std::ffi::{c_void, CStr};
use std::mem::ManuallyDrop;
use super::submit::{lock, QueueLock, Submitter};
use std::sync::atomic::AtomicU64;
use std::sync::{Arc, Mutex};
use std::time::Duration;

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Description of one physical device, as `devices` lists it.
#[derive(Clone, Debug)]
pub struct DeviceInfo {
    /// Index for `--device`.
    pub index: usize,
    /// Name used in messages.
    pub name: String,
    /// Discrete GPU, integrated GPU, CPU, ...
    pub kind: String,
    /// Vulkan version the device reports.
    pub api_version: String,
    /// Whether the crate can use it.
    pub usable: bool,
    /// Why it cannot be used.
    pub why_not: Option<String>,
}

/// Which device to open.
#[derive(Clone, Copy, Debug, Default)]
pub enum DeviceSelect {
    /// Discrete GPU, else integrated, else virtual, else CPU (lavapipe).
    #[default]
    Auto,
    /// The device at this index of `kdtree-vk devices`.
    Index(usize),
}

pub(crate) struct Messages {
    list: Mutex<Vec<String>>,
}

/// Shared core that every Vulkan object keeps alive.
#[allow(dead_code)] // physical and queue_family are kept for engines embedding the context
pub struct Device {
    pub(crate) _entry: ash::Entry,
    pub(crate) instance: ash::Instance,
    pub(crate) physical: vk::PhysicalDevice,
    pub(crate) raw: ash::Device,
    pub(crate) push_desc: ash::khr::push_descriptor::Device,
    /// ray-tracing entry points and properties, where the device has them
    pub(crate) rt: Option<super::rt::RtDevice>,
    pub(crate) queue: vk::Queue,
    pub(crate) queue_family: u32,
    /// ours, or the engine's (shared)
    pub(crate) allocator: ManuallyDrop<Arc<Mutex<Allocator>>>,
    /// false for a context made from an engine's handles: then nothing but our own objects is destroyed
    pub(crate) owned: bool,
    pub(crate) limits: vk::PhysicalDeviceLimits,
    pub(crate) name: String,
    pub(crate) subgroup_size: u32,
    pub(crate) timestamp_valid_bits: u32,
    pub(crate) debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    pub(crate) debug_device: Option<ash::ext::debug_utils::Device>,
    pub(crate) messages: Box<Messages>,
    /// one-shot submissions; None for a context over an engine's device without a queue
    pub(crate) submitter: Option<Submitter>,
    pub(crate) device_local_bytes: u64,
    /// index of the largest device-local heap (the one `Storage` buffers come from)
    pub(crate) device_heap: u32,
    /// whether VK_EXT_memory_budget is enabled (live budget and usage per heap)
    pub(crate) memory_budget_ext: bool,
    /// bytes of live `Buffer`s (counted at allocation and free)
    pub(crate) allocated: AtomicU64,
    /// the most bytes of `Buffer`s the context may hold (`Context::set_memory_limit`); u64::MAX: none
    pub(crate) memory_limit: AtomicU64,
    /// destructions put off because a timed-out submission may still use the object (see `retire`)
    pub(crate) graveyard: Mutex<Vec<Retired>>,
}

/// A destruction put off until the device is idle.
pub(crate) type Retired = Box<dyn FnOnce(&Device) + Send>;

impl Device {
    /// Destroys an object now, or, once the context is unusable (a submission that may still be
    /// running on the GPU was given up on), when the device is dropped and idle: freeing what a
    /// pending submission reads would be a use-after-free on the GPU.
    pub(crate) fn retire(&self, f: Retired) {
        match self.submitter.as_ref().and_then(|s| s.poisoned()) {
            None => f(self),
            Some(_) => lock(&self.graveyard).push(f),
        }
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        unsafe {
            // an engine's device is the engine's to wait for; ours is waited idle (all queues are
            // ours, and this is the last reference, so nothing else can use the queue meanwhile)
            // (a lost device counts as idle: the spec lets its objects be destroyed)
            let idle = self.owned && matches!(self.raw.device_wait_idle(), Ok(()) | Err(vk::Result::ERROR_DEVICE_LOST));
            let done = match self.submitter.as_mut() {
                Some(s) => s.destroy_all(&self.raw, idle),
                None => true,
            };
            let retired = std::mem::take(&mut *lock(&self.graveyard));
            if done {
                for f in retired {
                    f(self);
                }
            } else {
                // the engine's device with work of ours still pending: leak rather than free it
                std::mem::forget(retired);
            }
            ManuallyDrop::drop(&mut self.allocator);
            if self.owned {
                self.raw.destroy_device(None);
                if let Some((du, m)) = self.debug.take() {
                    du.destroy_debug_utils_messenger(m, None);
                }
                self.instance.destroy_instance(None);
            }
        }
    }
}

/// A headless Vulkan context: the device and everything needed to run compute work on it.
#[derive(Clone)]
pub struct Context {
    pub(crate) dev: Arc<Device>,
    /// a lower maxStorageBufferRange to enforce than the device's (tests of the size checks)
    range_limit: Option<u64>,
}

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    if severity.intersects(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
        let msg = unsafe {
            let d = &*data;
            if d.p_message.is_null() { String::from("(no message)") } else { CStr::from_ptr(d.p_message).to_string_lossy().into_owned() }
        };
        let m = unsafe { &*(user as *const Messages) };
        lock(&m.list).push(msg);
    }
    vk::FALSE
}

fn validation_requested() -> bool {
    std::env::var("KDTREE_VALIDATION").map(|v| v == "1").unwrap_or(false)
}

fn load_entry() -> Result<ash::Entry> {
    unsafe { ash::Entry::load() }.map_err(|e| Error::NoDevice(format!("cannot load the Vulkan loader (libvulkan): {e}")))
}

fn make_instance(entry: &ash::Entry, validation: bool) -> Result<ash::Instance> {
    let app = vk::ApplicationInfo::default()
        .application_name(c"kdtree-vk")
        .engine_name(c"kdtree-vk")
        .api_version(vk::API_VERSION_1_2);
    let mut layers = Vec::new();
    let mut exts = Vec::new();
    if validation {
        let avail = unsafe { entry.enumerate_instance_layer_properties() }.map_err(vk_err("vkEnumerateInstanceLayerProperties"))?;
        let has = avail.iter().any(|l| l.layer_name_as_c_str().map(|n| n == VALIDATION_LAYER).unwrap_or(false));
        if !has {
            return Err(Error::NoDevice(
                "KDTREE_VALIDATION=1 but VK_LAYER_KHRONOS_validation is not installed (Debian: vulkan-validationlayers)".into(),
            ));
        }
        layers.push(VALIDATION_LAYER.as_ptr());
        exts.push(ash::ext::debug_utils::NAME.as_ptr());
    }
    // with the layer on, synchronization validation is on too (hazards between passes are errors)
    let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
    let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
    let mut ci = vk::InstanceCreateInfo::default().application_info(&app).enabled_layer_names(&layers).enabled_extension_names(&exts);
    if validation {
        ci = ci.push_next(&mut features);
    }
    unsafe { entry.create_instance(&ci, None) }.map_err(|e| match e {
        vk::Result::ERROR_INCOMPATIBLE_DRIVER => Error::NoDevice("no Vulkan driver found (install mesa-vulkan-drivers for lavapipe)".into()),
        other => Error::Vulkan { call: "vkCreateInstance", result: format!("{other:?}") },
    })
}

fn kind_name(t: vk::PhysicalDeviceType) -> &'static str {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => "discrete GPU",
        vk::PhysicalDeviceType::INTEGRATED_GPU => "integrated GPU",
        vk::PhysicalDeviceType::VIRTUAL_GPU => "virtual GPU",
        vk::PhysicalDeviceType::CPU => "CPU",
        _ => "other",
    }
}

fn rank(t: vk::PhysicalDeviceType) -> u32 {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 3,
        _ => 4,
    }
}

/// Why a device cannot be used, or None.
fn unusable(instance: &ash::Instance, pd: vk::PhysicalDevice) -> Option<String> {
    let props = unsafe { instance.get_physical_device_properties(pd) };
    if props.api_version < vk::API_VERSION_1_2 {
        return Some("needs Vulkan 1.2".into());
    }
    let exts = unsafe { instance.enumerate_device_extension_properties(pd) }.unwrap_or_default();
    if !exts.iter().any(|e| e.extension_name_as_c_str().map(|n| n == ash::khr::push_descriptor::NAME).unwrap_or(false)) {
        return Some("lacks VK_KHR_push_descriptor".into());
    }
    let qf = unsafe { instance.get_physical_device_queue_family_properties(pd) };
    if !qf.iter().any(|q| q.queue_flags.contains(vk::QueueFlags::COMPUTE) && q.timestamp_valid_bits > 0) {
        return Some("no compute queue with timestamps".into());
    }
    // the builder's shaders use subgroup ids (basic) and subgroup minimum (arithmetic) in compute
    let mut sub = vk::PhysicalDeviceSubgroupProperties::default();
    let mut p2 = vk::PhysicalDeviceProperties2::default().push_next(&mut sub);
    unsafe { instance.get_physical_device_properties2(pd, &mut p2) };
    let ops = vk::SubgroupFeatureFlags::BASIC | vk::SubgroupFeatureFlags::ARITHMETIC;
    if !sub.supported_stages.contains(vk::ShaderStageFlags::COMPUTE) || !sub.supported_operations.contains(ops) {
        return Some("lacks basic and arithmetic subgroup operations in compute shaders".into());
    }
    None
}

/// (index, size) of the largest device-local heap.
fn largest_device_local_heap(instance: &ash::Instance, physical: vk::PhysicalDevice) -> (u32, u64) {
    let mem = unsafe { instance.get_physical_device_memory_properties(physical) };
    mem.memory_heaps[..mem.memory_heap_count as usize]
        .iter()
        .enumerate()
        .filter(|(_, h)| h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL))
        .map(|(i, h)| (i as u32, h.size))
        .max_by_key(|&(_, s)| s)
        .unwrap_or((0, 0))
}

/// The Vulkan devices visible to the loader.
pub fn list_devices() -> Result<Vec<DeviceInfo>> {
    let entry = load_entry()?;
    let instance = make_instance(&entry, false)?;
    let pds = unsafe { instance.enumerate_physical_devices() }.map_err(vk_err("vkEnumeratePhysicalDevices"));
    let out = pds.map(|pds| {
        pds.iter()
            .enumerate()
            .map(|(index, &pd)| {
                let p = unsafe { instance.get_physical_device_properties(pd) };
                let why = unusable(&instance, pd);
                DeviceInfo {
                    index,
                    name: p.device_name_as_c_str().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
                    kind: kind_name(p.device_type).into(),
                    api_version: format!("{}.{}.{}", vk::api_version_major(p.api_version), vk::api_version_minor(p.api_version), vk::api_version_patch(p.api_version)),
                    usable: why.is_none(),
                    why_not: why,
                }
            })
            .collect()
    });
    unsafe { instance.destroy_instance(None) };
    out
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
        let debug = if validation {
            let du = ash::ext::debug_utils::Instance::new(&entry, &instance);
            let ci = vk::DebugUtilsMessengerCreateInfoEXT::default()
                .message_severity(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR)
                .message_type(
                    vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                        | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE
                        | vk::DebugUtilsMessageTypeFlagsEXT::GENERAL,
                )
                .pfn_user_callback(Some(debug_callback))
                .user_data(&*messages as *const Messages as *mut c_void);
            let m = unsafe { du.create_debug_utils_messenger(&ci, None) }.map_err(vk_err("vkCreateDebugUtilsMessengerEXT"))?;
            Some((du, m))
        } else {
            None
        };
        // From here on, a failure must destroy what was made.
        let cleanup = |debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>, instance: &ash::Instance| unsafe {
            if let Some((du, m)) = debug {
                du.destroy_debug_utils_messenger(m, None);
            }
            instance.destroy_instance(None);
        };
        let pds = match unsafe { instance.enumerate_physical_devices() } {
            Ok(p) => p,
            Err(e) => {
                cleanup(debug, &instance);
                return Err(vk_err("vkEnumeratePhysicalDevices")(e));
            }
        };
        let chosen = match select {
            DeviceSelect::Index(i) => match pds.get(i) {
                None => Err(Error::NoDevice(format!("--device {i}: only {} device(s) found (see `kdtree-vk devices`)", pds.len()))),
                Some(&pd) => match unusable(&instance, pd) {
                    Some(why) => Err(Error::NoDevice(format!("device {i} cannot be used: {why}"))),
                    None => Ok(pd),
                },
            },
            DeviceSelect::Auto => {
                let mut c: Vec<_> = pds.iter().copied().filter(|&pd| unusable(&instance, pd).is_none()).collect();
                c.sort_by_key(|&pd| rank(unsafe { instance.get_physical_device_properties(pd) }.device_type));
                c.first().copied().ok_or_else(|| {
                    Error::NoDevice(if pds.is_empty() {
                        "the Vulkan loader found no devices (install mesa-vulkan-drivers for lavapipe)".into()
                    } else {
                        "no device supports Vulkan 1.2 compute with push descriptors".into()
                    })
                })
            }
        };
        let physical = match chosen {
            Ok(p) => p,
            Err(e) => {
                cleanup(debug, &instance);
                return Err(e);
            }
        };
        match Self::open(entry, instance.clone(), physical, debug, messages) {
            Ok(c) => Ok(c),
            Err((e, debug)) => {
                cleanup(debug, &instance);
                Err(e)
            }
        }
    }

    #[allow(clippy::type_complexity)]
    fn open(
        entry: ash::Entry,
        instance: ash::Instance,
        physical: vk::PhysicalDevice,
        debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
        messages: Box<Messages>,
    ) -> std::result::Result<Context, (Error, Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>)> {
        let props = unsafe { instance.get_physical_device_properties(physical) };
        let mut sub = vk::PhysicalDeviceSubgroupProperties::default();
        let mut p2 = vk::PhysicalDeviceProperties2::default().push_next(&mut sub);
        unsafe { instance.get_physical_device_properties2(physical, &mut p2) };
        let subgroup_size = sub.subgroup_size;
        let qfs = unsafe { instance.get_physical_device_queue_family_properties(physical) };
        let (queue_family, qf) = match qfs
            .iter()
            .enumerate()
            .filter(|(_, q)| q.queue_flags.contains(vk::QueueFlags::COMPUTE) && q.timestamp_valid_bits > 0)
            .min_by_key(|(_, q)| q.queue_flags.contains(vk::QueueFlags::GRAPHICS) as u32)
            .map(|(i, q)| (i as u32, *q))
        {
            Some(x) => x,
            None => return Err((Error::NoDevice("no compute queue with timestamps".into()), debug)),
        };
        let prio = [1.0f32];
        let qci = [vk::DeviceQueueCreateInfo::default().queue_family_index(queue_family).queue_priorities(&prio)];
        let avail = unsafe { instance.enumerate_device_extension_properties(physical) }.unwrap_or_default();
        let has = |n: &CStr| avail.iter().any(|e| e.extension_name_as_c_str().map(|x| x == n).unwrap_or(false));
        // ray tracing (for the driver's-BVH anchor in benchmarks), when the device has it all
        let mut rt_feat = vk::PhysicalDeviceRayTracingPipelineFeaturesKHR::default();
        let mut as_feat = vk::PhysicalDeviceAccelerationStructureFeaturesKHR::default();
        let mut f12q = vk::PhysicalDeviceVulkan12Features::default();
        {
            let mut q = vk::PhysicalDeviceFeatures2::default().push_next(&mut rt_feat).push_next(&mut as_feat).push_next(&mut f12q);
            unsafe { instance.get_physical_device_features2(physical, &mut q) };
        }
        let rt_ok = has(ash::khr::acceleration_structure::NAME)
            && has(ash::khr::ray_tracing_pipeline::NAME)
            && has(ash::khr::deferred_host_operations::NAME)
            && rt_feat.ray_tracing_pipeline == vk::TRUE
            && as_feat.acceleration_structure == vk::TRUE
            && f12q.buffer_device_address == vk::TRUE
            && std::env::var("KDTREE_NO_RT").is_err();
        let mut exts = vec![ash::khr::push_descriptor::NAME.as_ptr()];
        // live heap budgets, so a scene too large for the memory left fails before allocating
        let budget_ext = has(ash::ext::memory_budget::NAME);
        if budget_ext {
            exts.push(ash::ext::memory_budget::NAME.as_ptr());
        }
        if rt_ok {
            exts.extend([ash::khr::acceleration_structure::NAME.as_ptr(), ash::khr::ray_tracing_pipeline::NAME.as_ptr(), ash::khr::deferred_host_operations::NAME.as_ptr()]);
        }
        let mut f12 = vk::PhysicalDeviceVulkan12Features::default().buffer_device_address(rt_ok);
        let mut rt_on = vk::PhysicalDeviceRayTracingPipelineFeaturesKHR::default().ray_tracing_pipeline(true);
        let mut as_on = vk::PhysicalDeviceAccelerationStructureFeaturesKHR::default().acceleration_structure(true);
        let supported = unsafe { instance.get_physical_device_features(physical) };
        if supported.shader_float64 == vk::FALSE {
            return Err((Error::NoDevice(format!("{} lacks shaderFloat64 (needed for exact zero-area tests and hit distances)", props.device_name_as_c_str().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default())), debug));
        }
        let features = vk::PhysicalDeviceFeatures::default().shader_float64(true);
        let mut f2 = vk::PhysicalDeviceFeatures2::default().features(features);
        let mut dci = vk::DeviceCreateInfo::default().queue_create_infos(&qci).enabled_extension_names(&exts).push_next(&mut f12).push_next(&mut f2);
        if rt_ok {
            dci = dci.push_next(&mut rt_on).push_next(&mut as_on);
        }
        let raw = match unsafe { instance.create_device(physical, &dci, None) } {
            Ok(d) => d,
            Err(e) => return Err((vk_err("vkCreateDevice")(e), debug)),
        };
        let queue = unsafe { raw.get_device_queue(queue_family, 0) };
        let allocator = match Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: raw.clone(),
            physical_device: physical,
            debug_settings: Default::default(),
            buffer_device_address: rt_ok,
            allocation_sizes: Default::default(),
        }) {
            Ok(a) => a,
            Err(e) => {
                unsafe { raw.destroy_device(None) };
                return Err((Error::OutOfMemory { what: "allocator".into(), why: e.to_string() }, debug));
            }
        };
        let (device_heap, device_local_bytes) = largest_device_local_heap(&instance, physical);
        let debug_device = debug.as_ref().map(|_| ash::ext::debug_utils::Device::new(&instance, &raw));
        let push_desc = ash::khr::push_descriptor::Device::new(&instance, &raw);
        let rt = rt_ok.then(|| super::rt::RtDevice::new(&instance, &raw, physical));
        let dev = Device {
            _entry: entry,
            instance,
            physical,
            raw,
            push_desc,
            rt,
            queue,
            queue_family,
            allocator: ManuallyDrop::new(Arc::new(Mutex::new(allocator))),
            owned: true,
            limits: props.limits,
            name: props.device_name_as_c_str().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
            subgroup_size,
            timestamp_valid_bits: qf.timestamp_valid_bits,
            debug,
            debug_device,
            messages,
            submitter: Some(Submitter::new(queue, queue_family, None)),
            device_local_bytes,
            device_heap,
            memory_budget_ext: budget_ext,
            allocated: AtomicU64::new(0),
            memory_limit: AtomicU64::new(u64::MAX),
            graveyard: Mutex::new(Vec::new()),
        };
        Ok(Context { dev: Arc::new(dev), range_limit: None })
    }

    /// A context over an engine's own Vulkan objects. Nothing is created but what the crate's work
    /// needs later (pipelines, buffers through `allocator` or a new allocator over the engine's
    /// device), and on drop only those are destroyed: the instance, device and queue stay the
    /// engine's. With `queue` the context can also submit its own one-shot work (uploads,
    /// readbacks); without it, use only the `record_*` functions in the engine's command buffers.
    ///
    /// `queue_lock`: the lock the engine takes around its own use of `queue` (`vkQueueSubmit`,
    /// `vkQueueWaitIdle`, ...). The context takes it around each of its submissions, so the two
    /// never overlap, as Vulkan requires of a queue. Without it the context makes its own lock,
    /// and the engine must not use `queue` while any call of the context may submit.
    ///
    /// # Safety
    /// `entry`, `instance`, `device` and `physical` are valid, belong together and outlive the
    /// context and everything made from it. The device was created with VK_KHR_push_descriptor
    /// and the `shaderFloat64` feature enabled. `queue`, if given, is a queue of `queue_family` on
    /// `device`, used by the engine only under `queue_lock` (or not at all while the context may
    /// submit). `allocator`, if given, allocates from `device`.
    ///
    /// # Errors
    /// `Error::Invalid` if `queue_family` does not exist or has no compute; `Error::OutOfMemory` if
    /// no allocator is given and one cannot be created.
    #[allow(clippy::too_many_arguments)]
    pub unsafe fn from_raw(
        entry: ash::Entry,
        instance: ash::Instance,
        device: ash::Device,
        physical: vk::PhysicalDevice,
        queue_family: u32,
        queue: Option<vk::Queue>,
        queue_lock: Option<QueueLock>,
        allocator: Option<Arc<Mutex<Allocator>>>,
    ) -> Result<Context> {
        let props = unsafe { instance.get_physical_device_properties(physical) };
        let mut sub = vk::PhysicalDeviceSubgroupProperties::default();
        let mut p2 = vk::PhysicalDeviceProperties2::default().push_next(&mut sub);
        unsafe { instance.get_physical_device_properties2(physical, &mut p2) };
        let qfs = unsafe { instance.get_physical_device_queue_family_properties(physical) };
        let qf = qfs.get(queue_family as usize).ok_or_else(|| Error::Invalid(format!("queue family {queue_family} does not exist")))?;
        if !qf.queue_flags.contains(vk::QueueFlags::COMPUTE) {
            return Err(Error::Invalid(format!("queue family {queue_family} has no compute")));
        }
        let allocator = match allocator {
            Some(a) => a,
            None => Arc::new(Mutex::new(
                Allocator::new(&AllocatorCreateDesc {
                    instance: instance.clone(),
                    device: device.clone(),
                    physical_device: physical,
                    debug_settings: Default::default(),
                    buffer_device_address: false,
                    allocation_sizes: Default::default(),
                })
                .map_err(|e| Error::OutOfMemory { what: "allocator".into(), why: e.to_string() })?,
            )),
        };
        let (device_heap, device_local_bytes) = largest_device_local_heap(&instance, physical);
        let push_desc = ash::khr::push_descriptor::Device::new(&instance, &device);
        let dev = Device {
            _entry: entry,
            instance,
            physical,
            raw: device,
            push_desc,
            rt: None,
            queue: queue.unwrap_or(vk::Queue::null()),
            queue_family,
            allocator: ManuallyDrop::new(allocator),
            owned: false,
            limits: props.limits,
            name: props.device_name_as_c_str().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
            subgroup_size: sub.subgroup_size,
            timestamp_valid_bits: qf.timestamp_valid_bits,
            debug: None,
            debug_device: None,
            messages: Box::new(Messages { list: Mutex::new(Vec::new()) }),
            submitter: queue.map(|q| Submitter::new(q, queue_family, queue_lock)),
            device_local_bytes,
            device_heap,
            // the engine's enabled extensions are not known here: no live budget
            memory_budget_ext: false,
            allocated: AtomicU64::new(0),
            memory_limit: AtomicU64::new(u64::MAX),
            graveyard: Mutex::new(Vec::new()),
        };
        Ok(Context { dev: Arc::new(dev), range_limit: None })
    }

    /// The allocator the context allocates from (an engine may share it).
    pub fn allocator(&self) -> Arc<Mutex<Allocator>> {
        (*self.dev.allocator).clone()
    }

    /// The device's name, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)" or "NVIDIA H100 80GB HBM3".
    pub fn device_name(&self) -> &str {
        &self.dev.name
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
        Context { dev: self.dev.clone(), range_limit: Some(bytes) }
    }
    /// maxComputeWorkGroupCount.x.
    pub fn max_workgroup_count_x(&self) -> u32 {
        self.dev.limits.max_compute_work_group_count[0]
    }
    /// The most threads one 1-D workgroup can have (maxComputeWorkGroupInvocations and
    /// maxComputeWorkGroupSize.x).
    pub fn max_workgroup_invocations(&self) -> u32 {
        self.dev.limits.max_compute_work_group_invocations.min(self.dev.limits.max_compute_work_group_size[0])
    }
    /// maxComputeWorkGroupCount.y.
    pub fn max_workgroup_count_y(&self) -> u32 {
        self.dev.limits.max_compute_work_group_count[1]
    }
    /// Size of the largest device-local heap.
    pub fn device_local_bytes(&self) -> u64 {
        self.dev.device_local_bytes
    }
    /// Whether the device has (and we enabled) acceleration structures and ray-tracing pipelines.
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
            Error::Invalid("this context wraps an engine's device without a queue: record into the engine's command buffer instead".into())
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
