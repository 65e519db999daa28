//! The logical device every Vulkan object of the crate keeps alive (`Arc<Device>`), and the one
//! way it is set up: `Device::create` makes a device on a physical device and hands it to
//! `Device::adopt`, which is also all `Context::from_raw` does with an engine's device.
use super::caps::Caps;
use super::instance::{Debug, Messages};
use super::submit::{lock, QueueLock, Submitter};
use super::vk_err;
use crate::{Error, Result};
use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use std::ffi::CStr;
use std::mem::ManuallyDrop;
use std::sync::atomic::AtomicU64;
use std::sync::{Arc, Mutex};

/// Shared core that every Vulkan object keeps alive.
pub struct Device {
    pub(crate) _entry: ash::Entry,
    pub(crate) instance: ash::Instance,
    pub(crate) physical: vk::PhysicalDevice,
    pub(crate) raw: ash::Device,
    pub(crate) push_desc: ash::khr::push_descriptor::Device,
    /// VK_KHR_pipeline_executable_properties, on devices the crate opened with
    /// KDTREE_PIPELINE_STATS set (`pipeline_stats_wanted`): every pipeline's compiler statistics
    pub(crate) exec_props: Option<ash::khr::pipeline_executable_properties::Device>,
    /// ray-tracing entry points and properties, where the device has them
    pub(crate) rt: Option<super::rt::RtDevice>,
    /// bufferDeviceAddress enabled: every buffer gets SHADER_DEVICE_ADDRESS usage
    pub(crate) bda: bool,
    /// shaderFloat64 enabled (only for the benchmark's f64 ablation: `f64_wanted`)
    pub(crate) f64: bool,
    /// VK_KHR_shader_clock enabled (`shader_clock_wanted`, devices the crate opened)
    pub(crate) shader_clock: bool,
    /// ours, or the engine's (shared)
    pub(crate) allocator: ManuallyDrop<Arc<Mutex<Allocator>>>,
    /// false for a context made from an engine's handles: then nothing but our own objects is destroyed
    pub(crate) owned: bool,
    pub(crate) limits: vk::PhysicalDeviceLimits,
    pub(crate) name: String,
    /// discrete, integrated, CPU, ... (the tuning row: `Tuning::for_device`)
    pub(crate) device_type: vk::PhysicalDeviceType,
    pub(crate) subgroup_size: u32,
    /// maxPushDescriptors
    pub(crate) max_push_descriptors: u32,
    pub(crate) timestamp_valid_bits: u32,
    pub(crate) debug: Option<Debug>,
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
    /// compute pipelines made on this device (a test checks that a limits error comes first)
    pub(crate) pipelines_made: AtomicU64,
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

/// What `Device::adopt` takes: the handles, and who owns them.
pub(crate) struct Adopt {
    pub(crate) entry: ash::Entry,
    pub(crate) instance: ash::Instance,
    pub(crate) raw: ash::Device,
    pub(crate) physical: vk::PhysicalDevice,
    pub(crate) queue_family: u32,
    pub(crate) queue: Option<vk::Queue>,
    pub(crate) queue_lock: Option<QueueLock>,
    pub(crate) allocator: Arc<Mutex<Allocator>>,
    /// false for an engine's device: then only the crate's own objects are destroyed
    pub(crate) owned: bool,
    /// ray tracing enabled on the device (the benchmark's anchors)
    pub(crate) ray_tracing: bool,
    /// VK_EXT_memory_budget enabled on the device
    pub(crate) memory_budget: bool,
    /// bufferDeviceAddress enabled on the device (and in the allocator)
    pub(crate) bda: bool,
    /// shaderFloat64 enabled on the device
    pub(crate) f64: bool,
    pub(crate) debug: Option<Debug>,
    pub(crate) messages: Box<Messages>,
}

/// A gpu-allocator allocator over `raw`.
pub(crate) fn make_allocator(
    instance: &ash::Instance,
    raw: &ash::Device,
    physical: vk::PhysicalDevice,
    bda: bool,
) -> Result<Arc<Mutex<Allocator>>> {
    let a = Allocator::new(&AllocatorCreateDesc {
        instance: instance.clone(),
        device: raw.clone(),
        physical_device: physical,
        debug_settings: Default::default(),
        buffer_device_address: bda,
        allocation_sizes: Default::default(),
    })
    .map_err(|e| Error::OutOfMemory { what: "allocator".into(), why: e.to_string() })?;
    Ok(Arc::new(Mutex::new(a)))
}

/// The device extensions the crate enables, given what the device offers (`has`): push
/// descriptors (required); VK_KHR_portability_subset where the device exposes it (the spec requires
/// enabling it then; the crate uses none of the features the subset may withhold - no events,
/// images, samplers, tessellation, triangle fans or vertex input: compute only); the memory budget
/// (live heap budgets, so a scene too large for the memory left fails before allocating); and, for
/// the benchmark's anchors, ray tracing.
pub(crate) fn device_extensions(has: &dyn Fn(&CStr) -> bool, ray_tracing: bool) -> Vec<&'static CStr> {
    let r = super::requirements::requirements();
    let mut v = r.device_extensions.clone();
    for optional in r.device_extensions_if_offered.iter().copied().chain([ash::ext::memory_budget::NAME]) {
        if has(optional) {
            v.push(optional);
        }
    }
    if ray_tracing {
        v.extend([
            ash::khr::acceleration_structure::NAME,
            ash::khr::ray_tracing_pipeline::NAME,
            ash::khr::deferred_host_operations::NAME,
        ]);
    }
    v
}

/// Whether to enable VK_KHR_pipeline_executable_properties (the compiler's statistics of every
/// pipeline, for `kdtree-vk kernel-stats`): asked for with KDTREE_PIPELINE_STATS, where offered.
/// Off by default: capturing statistics may change how a driver compiles.
pub(crate) fn pipeline_stats_wanted(caps: &Caps) -> bool {
    std::env::var_os("KDTREE_PIPELINE_STATS").is_some() && caps.has(ash::khr::pipeline_executable_properties::NAME)
}

/// Whether to enable VK_KHR_shader_clock (shaderSubgroupClock: SM cycle counters in shaders, for
/// the subtree pass's stage clock, `Tuning::subtree_clock`): asked for with KDTREE_SHADER_CLOCK,
/// where offered (the extension makes shaderSubgroupClock required). Off by default: a
/// measurement, on devices the crate opens.
pub(crate) fn shader_clock_wanted(caps: &Caps) -> bool {
    std::env::var_os("KDTREE_SHADER_CLOCK").is_some() && caps.has(ash::khr::shader_clock::NAME)
}

/// Whether a device the crate opens gets shaderFloat64, where it offers it: a device whose
/// shipped trace kernel is the f64 one (`f64_trace_pays`), or any with KDTREE_F64=1 (the
/// benchmark's f64 ablation, `trace=f64`); never with KDTREE_NO_F64=1, so that the validation
/// layer reports any pipeline that declares Float64 (nothing else needs it).
pub(crate) fn f64_wanted(caps: &Caps) -> bool {
    let set = |k: &str| std::env::var(k).is_ok_and(|v| v == "1");
    caps.features.shader_float64 == vk::TRUE
        && !set("KDTREE_NO_F64")
        && (set("KDTREE_F64") || f64_trace_pays(&caps.name))
}

/// Whether the trace kernel's f64 arithmetic (shear quotients and the hit distance's refinement in
/// double precision) measurably pays on the device named `name`: GH100 (H100, H200: FP64 at half
/// the FP32 rate), where it is 3-8% faster than the float-float one on primary and diffuse rays
/// (shadow rays within 1%; BENCHMARKS.md, nineteenth session, H200). Elsewhere FP64 runs at
/// 1/32-1/64 of FP32 or not at all, and the f64-free kernel ships.
pub(crate) fn f64_trace_pays(name: &str) -> bool {
    name.contains("H100") || name.contains("H200")
}

impl Device {
    /// Creates a logical device on `physical` (compute queue, push descriptors, the memory budget
    /// and ray tracing where the device has them). On failure nothing is left to
    /// destroy but the caller's instance.
    pub(crate) fn create_raw(
        instance: &ash::Instance,
        physical: vk::PhysicalDevice,
        caps: &Caps,
    ) -> Result<(ash::Device, u32, bool, bool, bool)> {
        if let Some(why) = caps.unusable() {
            return Err(Error::NoDevice(format!("{} cannot be used: {why}", caps.name)));
        }
        let (queue_family, _) =
            caps.compute_queue().ok_or_else(|| Error::NoDevice("no compute queue with timestamps".into()))?;
        let prio = [1.0f32];
        let qci = [vk::DeviceQueueCreateInfo::default().queue_family_index(queue_family).queue_priorities(&prio)];
        // ray tracing only for the driver's-BVH anchor in benchmarks
        let rt = caps.ray_tracing && std::env::var("KDTREE_NO_RT").is_err();
        let mut chosen = device_extensions(&|n| caps.has(n), rt);
        let stats = pipeline_stats_wanted(caps);
        if stats {
            chosen.push(ash::khr::pipeline_executable_properties::NAME);
        }
        let clock = shader_clock_wanted(caps);
        if clock {
            chosen.push(ash::khr::shader_clock::NAME);
        }
        let exts: Vec<*const std::ffi::c_char> = chosen.iter().map(|n| n.as_ptr()).collect();
        let budget = chosen.contains(&ash::ext::memory_budget::NAME);
        // buffer device addresses wherever the device has them: the ray-tracing anchors, and the
        // build of scenes whose arrays exceed maxStorageBufferRange
        let mut f12 = vk::PhysicalDeviceVulkan12Features::default().buffer_device_address(caps.bda);
        let mut rt_on = vk::PhysicalDeviceRayTracingPipelineFeaturesKHR::default().ray_tracing_pipeline(true);
        let mut as_on = vk::PhysicalDeviceAccelerationStructureFeaturesKHR::default().acceleration_structure(true);
        let f64 = f64_wanted(caps);
        let features = super::requirements::requirements().features.shader_float64(f64);
        let mut f2 = vk::PhysicalDeviceFeatures2::default().features(features);
        let mut dci = vk::DeviceCreateInfo::default()
            .queue_create_infos(&qci)
            .enabled_extension_names(&exts)
            .push_next(&mut f12)
            .push_next(&mut f2);
        if rt {
            dci = dci.push_next(&mut rt_on).push_next(&mut as_on);
        }
        let mut stats_on =
            vk::PhysicalDevicePipelineExecutablePropertiesFeaturesKHR::default().pipeline_executable_info(true);
        if stats {
            dci = dci.push_next(&mut stats_on);
        }
        let mut clock_on = vk::PhysicalDeviceShaderClockFeaturesKHR::default().shader_subgroup_clock(true);
        if clock {
            dci = dci.push_next(&mut clock_on);
        }
        let raw = unsafe { instance.create_device(physical, &dci, None) }.map_err(vk_err("vkCreateDevice"))?;
        Ok((raw, queue_family, rt, budget, f64))
    }

    /// Wraps a logical device (ours or an engine's) with everything the crate needs beside it.
    pub(crate) fn adopt(a: Adopt, caps: &Caps) -> Device {
        let qf = caps.queue_families.get(a.queue_family as usize).copied().unwrap_or_default();
        let debug_device = a.debug.as_ref().map(|_| ash::ext::debug_utils::Device::new(&a.instance, &a.raw));
        let push_desc = ash::khr::push_descriptor::Device::new(&a.instance, &a.raw);
        let rt = a.ray_tracing.then(|| super::rt::RtDevice::new(&a.instance, &a.raw, a.physical));
        let exec_props = (a.owned && pipeline_stats_wanted(caps))
            .then(|| ash::khr::pipeline_executable_properties::Device::new(&a.instance, &a.raw));
        Device {
            push_desc,
            exec_props,
            rt,
            allocator: ManuallyDrop::new(a.allocator),
            owned: a.owned,
            limits: caps.props.limits,
            name: caps.name.clone(),
            device_type: caps.props.device_type,
            subgroup_size: caps.subgroup.subgroup_size,
            max_push_descriptors: caps.max_push_descriptors,
            timestamp_valid_bits: qf.timestamp_valid_bits,
            debug: a.debug,
            debug_device,
            messages: a.messages,
            submitter: a.queue.map(|q| Submitter::new(q, a.queue_family, a.queue_lock)),
            device_local_bytes: caps.device_heap.1,
            device_heap: caps.device_heap.0,
            memory_budget_ext: a.memory_budget,
            bda: a.bda,
            f64: a.f64,
            shader_clock: a.owned && shader_clock_wanted(caps),
            allocated: AtomicU64::new(0),
            pipelines_made: AtomicU64::new(0),
            memory_limit: AtomicU64::new(u64::MAX),
            graveyard: Mutex::new(Vec::new()),
            _entry: a.entry,
            instance: a.instance,
            physical: a.physical,
            raw: a.raw,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn offers(list: &'static [&'static CStr]) -> impl Fn(&CStr) -> bool {
        move |n| list.contains(&n)
    }

    #[test]
    fn portability_subset_is_enabled_exactly_when_offered() {
        // a MoltenVK-like device: push descriptors and the portability subset
        let moltenvk: &[&CStr] = &[ash::khr::push_descriptor::NAME, ash::khr::portability_subset::NAME];
        let e = device_extensions(&offers(moltenvk), false);
        assert_eq!(e, vec![ash::khr::push_descriptor::NAME, ash::khr::portability_subset::NAME]);
        // lavapipe / NVIDIA-like: no subset, a memory budget
        let desktop: &[&CStr] = &[ash::khr::push_descriptor::NAME, ash::ext::memory_budget::NAME];
        let e = device_extensions(&offers(desktop), false);
        assert_eq!(e, vec![ash::khr::push_descriptor::NAME, ash::ext::memory_budget::NAME]);
        assert!(!device_extensions(&offers(desktop), true).contains(&ash::khr::portability_subset::NAME));
    }

    #[test]
    fn portability_enumeration_is_asked_for_exactly_when_the_loader_offers_it() {
        use crate::vk::instance::wants_portability_enumeration;
        assert!(wants_portability_enumeration(&[ash::ext::debug_utils::NAME, ash::khr::portability_enumeration::NAME]));
        assert!(!wants_portability_enumeration(&[ash::ext::debug_utils::NAME]));
        assert!(!wants_portability_enumeration(&[]));
    }
}
