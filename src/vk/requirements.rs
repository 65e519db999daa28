//! What the crate needs of a device, in a form an engine can merge into its own
//! `VkDeviceCreateInfo` before it creates the device (`requirements`), and the checks of a physical
//! device (`unmet_requirements`) and of a device the engine created (`Context::from_raw`).
use super::caps::Caps;
use ash::vk;
use std::ffi::CStr;

/// The crate's requirements of a device.
#[derive(Clone, Debug)]
pub struct Requirements {
    /// The lowest Vulkan API version.
    pub api_version: u32,
    /// Device extensions to enable.
    pub device_extensions: Vec<&'static CStr>,
    /// Device extensions to enable where the device offers them (VK_KHR_portability_subset: the
    /// spec requires enabling it on a device that exposes it; the crate uses none of the features
    /// the subset may withhold).
    pub device_extensions_if_offered: Vec<&'static CStr>,
    /// Core features to enable.
    pub features: vk::PhysicalDeviceFeatures,
    /// Subgroup operations the compute shaders use.
    pub subgroup_operations: vk::SubgroupFeatureFlags,
    /// A queue family with these flags, and timestamps.
    pub queue_flags: vk::QueueFlags,
}

/// The crate's requirements.
pub fn requirements() -> Requirements {
    Requirements {
        api_version: vk::API_VERSION_1_2,
        device_extensions: vec![ash::khr::push_descriptor::NAME],
        device_extensions_if_offered: vec![ash::khr::portability_subset::NAME],
        features: vk::PhysicalDeviceFeatures::default().shader_float64(true),
        subgroup_operations: vk::SubgroupFeatureFlags::BASIC | vk::SubgroupFeatureFlags::ARITHMETIC,
        queue_flags: vk::QueueFlags::COMPUTE,
    }
}

impl Requirements {
    /// The extensions to enable on `physical`: the required ones and those offered of the rest.
    ///
    /// # Safety
    /// `physical` is a physical device of `instance`.
    pub unsafe fn extensions_for(&self, instance: &ash::Instance, physical: vk::PhysicalDevice) -> Vec<&'static CStr> {
        let caps = Caps::query(instance, physical);
        let mut v = self.device_extensions.clone();
        v.extend(self.device_extensions_if_offered.iter().filter(|e| caps.has(e)));
        v
    }
}

/// Every requirement `physical` does not meet, with the device's value and the crate's need
/// (empty: the crate can use it).
///
/// # Safety
/// `physical` is a physical device of `instance`.
pub unsafe fn unmet_requirements(instance: &ash::Instance, physical: vk::PhysicalDevice) -> Vec<String> {
    Caps::query(instance, physical).unmet()
}

/// What a device was created with is not queryable in Vulkan: the engine says which extensions
/// and features it enabled, and this names every requirement they miss.
pub(crate) fn unmet_enabled(caps: &Caps, extensions: &[&CStr], features: &vk::PhysicalDeviceFeatures) -> Vec<String> {
    let r = requirements();
    let mut v = Vec::new();
    for e in &r.device_extensions {
        if !extensions.contains(e) {
            v.push(format!("{} was not enabled (needed)", e.to_string_lossy()));
        }
    }
    for e in &r.device_extensions_if_offered {
        if caps.has(e) && !extensions.contains(e) {
            v.push(format!("{} was not enabled (the device offers it, so the spec requires it)", e.to_string_lossy()));
        }
    }
    if r.features.shader_float64 == vk::TRUE && features.shader_float64 == vk::FALSE {
        v.push("shaderFloat64 was not enabled (needed)".into());
    }
    v
}
