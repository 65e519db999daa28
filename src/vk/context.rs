//! Instance, physical-device choice, logical device, queue and allocator; headless (no surface).
//! `Context::submit` records a one-time command buffer, submits it and waits for it. With
//! `KDTREE_VALIDATION=1` the Khronos validation layer (with synchronization validation) is on and every
//! message it sends is collected;
//! `submit` and `check_validation` turn collected messages into `Error::Validation`.
use super::{vk_err, Cmd};
use crate::{Error, Result};
use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use std::ffi::{c_void, CStr};
use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex};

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
    pub(crate) cmd_pool: vk::CommandPool,
    pub(crate) fence: vk::Fence,
    pub(crate) device_local_bytes: u64,
}

impl Drop for Device {
    fn drop(&mut self) {
        unsafe {
            if self.owned {
                let _ = self.raw.device_wait_idle();
            }
            if self.fence != vk::Fence::null() {
                self.raw.destroy_fence(self.fence, None);
            }
            if self.cmd_pool != vk::CommandPool::null() {
                self.raw.destroy_command_pool(self.cmd_pool, None);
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
        if let Ok(mut l) = m.list.lock() {
            l.push(msg);
        }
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

fn largest_device_local_heap(instance: &ash::Instance, physical: vk::PhysicalDevice) -> u64 {
    let mem = unsafe { instance.get_physical_device_memory_properties(physical) };
    mem.memory_heaps[..mem.memory_heap_count as usize]
        .iter()
        .filter(|h| h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL))
        .map(|h| h.size)
        .max()
        .unwrap_or(0)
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
        let (queue_family, qf) = qfs
            .iter()
            .enumerate()
            .filter(|(_, q)| q.queue_flags.contains(vk::QueueFlags::COMPUTE) && q.timestamp_valid_bits > 0)
            .min_by_key(|(_, q)| q.queue_flags.contains(vk::QueueFlags::GRAPHICS) as u32)
            .map(|(i, q)| (i as u32, *q))
            .expect("unusable() checked for a compute queue");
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
        let pool_ci = vk::CommandPoolCreateInfo::default().queue_family_index(queue_family).flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        let cmd_pool = unsafe { raw.create_command_pool(&pool_ci, None) }.expect("command pool");
        let fence = unsafe { raw.create_fence(&vk::FenceCreateInfo::default(), None) }.expect("fence");
        let device_local_bytes = largest_device_local_heap(&instance, physical);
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
            cmd_pool,
            fence,
            device_local_bytes,
        };
        Ok(Context { dev: Arc::new(dev), range_limit: None })
    }

    /// A context over an engine's own Vulkan objects. Nothing is created but what the crate's work
    /// needs later (pipelines, buffers through `allocator` or a new allocator over the engine's
    /// device), and on drop only those are destroyed: the instance, device and queue stay the
    /// engine's. The device must have been created with VK_KHR_push_descriptor and the
    /// `shaderFloat64` feature enabled. With `queue` the context can also submit its own one-shot work
    /// (uploads, readbacks; it then creates one command pool and one fence); without it, use only the
    /// `record_*` functions in the engine's command buffers.
    ///
    /// # Errors
    /// `Error::Invalid` if `queue_family` does not exist or has no compute; `Error::OutOfMemory` if
    /// no allocator is given and one cannot be created; `Error::Vulkan` for the pool or fence.
    #[allow(clippy::too_many_arguments)]
    pub fn from_raw(
        entry: ash::Entry,
        instance: ash::Instance,
        device: ash::Device,
        physical: vk::PhysicalDevice,
        queue_family: u32,
        queue: Option<vk::Queue>,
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
        let (cmd_pool, fence) = match queue {
            Some(_) => {
                let pool_ci = vk::CommandPoolCreateInfo::default().queue_family_index(queue_family).flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
                let pool = unsafe { device.create_command_pool(&pool_ci, None) }.map_err(vk_err("vkCreateCommandPool"))?;
                let fence = unsafe { device.create_fence(&vk::FenceCreateInfo::default(), None) }.map_err(vk_err("vkCreateFence"))?;
                (pool, fence)
            }
            None => (vk::CommandPool::null(), vk::Fence::null()),
        };
        let device_local_bytes = largest_device_local_heap(&instance, physical);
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
            cmd_pool,
            fence,
            device_local_bytes,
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
        std::mem::take(&mut *self.dev.messages.list.lock().unwrap())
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

    /// Records with `f` into a fresh command buffer, submits it and waits for the GPU.
    pub fn submit<R>(&self, f: impl FnOnce(Cmd) -> Result<R>) -> Result<R> {
        let d = &self.dev;
        if d.cmd_pool == vk::CommandPool::null() {
            return Err(Error::Invalid("this context wraps an engine's device without a queue: record into the engine's command buffer instead".into()));
        }
        let ai = vk::CommandBufferAllocateInfo::default().command_pool(d.cmd_pool).level(vk::CommandBufferLevel::PRIMARY).command_buffer_count(1);
        let cb = unsafe { d.raw.allocate_command_buffers(&ai) }.map_err(vk_err("vkAllocateCommandBuffers"))?[0];
        let res: Result<R> = (|| {
            let bi = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            unsafe { d.raw.begin_command_buffer(cb, &bi) }.map_err(vk_err("vkBeginCommandBuffer"))?;
            let r = f(Cmd(cb));
            unsafe { d.raw.end_command_buffer(cb) }.map_err(vk_err("vkEndCommandBuffer"))?;
            let r = r?;
            let cbs = [cb];
            let si = [vk::SubmitInfo::default().command_buffers(&cbs)];
            unsafe { d.raw.queue_submit(d.queue, &si, d.fence) }.map_err(vk_err("vkQueueSubmit"))?;
            let w = unsafe { d.raw.wait_for_fences(&[d.fence], true, u64::MAX) };
            unsafe { d.raw.reset_fences(&[d.fence]) }.map_err(vk_err("vkResetFences"))?;
            w.map_err(|e| match e {
                vk::Result::ERROR_DEVICE_LOST => Error::Gpu("device lost".into()),
                o => vk_err("vkWaitForFences")(o),
            })?;
            Ok(r)
        })();
        unsafe { d.raw.free_command_buffers(d.cmd_pool, &[cb]) };
        let r = res?;
        self.check_validation()?;
        Ok(r)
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
