//! What a physical device offers, queried once (`Caps::query`): properties and limits, subgroup
//! support, queue families, extensions, features, the device-local heap. Both ways of making a
//! context (`Context::new`, `Context::from_raw`) and `kdtree-vk devices` read the same record.
use ash::vk;
use std::ffi::CStr;

/// One physical device's capabilities.
pub(crate) struct Caps {
    pub(crate) props: vk::PhysicalDeviceProperties,
    pub(crate) name: String,
    pub(crate) subgroup: vk::PhysicalDeviceSubgroupProperties<'static>,
    /// maxPushDescriptors (0 without VK_KHR_push_descriptor)
    pub(crate) max_push_descriptors: u32,
    pub(crate) queue_families: Vec<vk::QueueFamilyProperties>,
    extensions: Vec<vk::ExtensionProperties>,
    pub(crate) features: vk::PhysicalDeviceFeatures,
    /// acceleration structures and ray-tracing pipelines with buffer device addresses
    pub(crate) ray_tracing: bool,
    /// bufferDeviceAddress (the build's `_bda` kernels for scenes beyond maxStorageBufferRange)
    pub(crate) bda: bool,
    /// (index, size) of the largest device-local heap
    pub(crate) device_heap: (u32, u64),
}

impl Caps {
    pub(crate) fn query(instance: &ash::Instance, pd: vk::PhysicalDevice) -> Caps {
        let mut sub = vk::PhysicalDeviceSubgroupProperties::default();
        let mut push = vk::PhysicalDevicePushDescriptorPropertiesKHR::default();
        let props = {
            let mut p2 = vk::PhysicalDeviceProperties2::default().push_next(&mut sub).push_next(&mut push);
            unsafe { instance.get_physical_device_properties2(pd, &mut p2) };
            p2.properties
        };
        sub.p_next = std::ptr::null_mut();
        push.p_next = std::ptr::null_mut();
        let extensions = unsafe { instance.enumerate_device_extension_properties(pd) }.unwrap_or_default();
        let queue_families = unsafe { instance.get_physical_device_queue_family_properties(pd) };
        let features = unsafe { instance.get_physical_device_features(pd) };
        let mut rt_feat = vk::PhysicalDeviceRayTracingPipelineFeaturesKHR::default();
        let mut as_feat = vk::PhysicalDeviceAccelerationStructureFeaturesKHR::default();
        let mut f12 = vk::PhysicalDeviceVulkan12Features::default();
        {
            let mut q = vk::PhysicalDeviceFeatures2::default()
                .push_next(&mut rt_feat)
                .push_next(&mut as_feat)
                .push_next(&mut f12);
            unsafe { instance.get_physical_device_features2(pd, &mut q) };
        }
        let mem = unsafe { instance.get_physical_device_memory_properties(pd) };
        let device_heap = mem.memory_heaps[..mem.memory_heap_count as usize]
            .iter()
            .enumerate()
            .filter(|(_, h)| h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL))
            .map(|(i, h)| (i as u32, h.size))
            .max_by_key(|&(_, s)| s)
            .unwrap_or((0, 0));
        let mut c = Caps {
            props,
            name: props.device_name_as_c_str().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
            subgroup: sub,
            max_push_descriptors: push.max_push_descriptors,
            queue_families,
            extensions,
            features,
            ray_tracing: false,
            bda: f12.buffer_device_address == vk::TRUE,
            device_heap,
        };
        c.ray_tracing = c.has(ash::khr::acceleration_structure::NAME)
            && c.has(ash::khr::ray_tracing_pipeline::NAME)
            && c.has(ash::khr::deferred_host_operations::NAME)
            && rt_feat.ray_tracing_pipeline == vk::TRUE
            && as_feat.acceleration_structure == vk::TRUE
            && f12.buffer_device_address == vk::TRUE;
        c
    }

    /// Whether the device offers extension `name`.
    pub(crate) fn has(&self, name: &CStr) -> bool {
        self.extensions.iter().any(|e| e.extension_name_as_c_str().map(|n| n == name).unwrap_or(false))
    }

    /// The queue family the crate submits to: compute with timestamps, preferring one without
    /// graphics (an async compute queue).
    pub(crate) fn compute_queue(&self) -> Option<(u32, vk::QueueFamilyProperties)> {
        let flags = super::requirements::requirements().queue_flags;
        self.queue_families
            .iter()
            .enumerate()
            .filter(|(_, q)| q.queue_flags.contains(flags) && q.timestamp_valid_bits > 0)
            .min_by_key(|(_, q)| q.queue_flags.contains(vk::QueueFlags::GRAPHICS) as u32)
            .map(|(i, q)| (i as u32, *q))
    }

    /// Every requirement of the crate the device does not meet, each with what the device has
    /// and what the crate needs (empty: usable).
    pub(crate) fn unmet(&self) -> Vec<String> {
        // (what is needed is written once, in `requirements()`; this only compares)
        let r = super::requirements::requirements();
        let mut v = Vec::new();
        let ver = |x: u32| format!("{}.{}", vk::api_version_major(x), vk::api_version_minor(x));
        if self.props.api_version < r.api_version {
            v.push(format!("Vulkan {} (needs {})", ver(self.props.api_version), ver(r.api_version)));
        }
        for e in &r.device_extensions {
            if !self.has(e) {
                v.push(format!("no {} (needed)", e.to_string_lossy()));
            }
        }
        v.extend(
            super::requirements::missing_features(&r.features, &self.features)
                .into_iter()
                .map(|f| format!("no {f} (needed)")),
        );
        if self.compute_queue().is_none() {
            v.push(format!("no {:?} queue with timestamps (needed)", r.queue_flags));
        }
        if !self.subgroup.supported_stages.contains(vk::ShaderStageFlags::COMPUTE) {
            v.push(format!("no subgroup operations in compute shaders (needed: {:?})", r.subgroup_operations));
        } else if !self.subgroup.supported_operations.contains(r.subgroup_operations) {
            v.push(format!(
                "subgroup operations {:?} (needed: {:?})",
                self.subgroup.supported_operations, r.subgroup_operations
            ));
        }
        v
    }

    /// Why the crate cannot use the device (every unmet requirement), or None.
    pub(crate) fn unusable(&self) -> Option<String> {
        let u = self.unmet();
        (!u.is_empty()).then(|| u.join("; "))
    }
}
