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
    /// Core features to enable: none (the shaders use no f64, int64 or int16; the exact tests are
    /// f32 and integer arithmetic).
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
        features: vk::PhysicalDeviceFeatures::default(),
        // (ARITHMETIC: the subtree pass's reductions; SHUFFLE: the split kernels' sort)
        subgroup_operations: vk::SubgroupFeatureFlags::BASIC
            | vk::SubgroupFeatureFlags::ARITHMETIC
            | vk::SubgroupFeatureFlags::SHUFFLE,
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

/// The core features `need` asks for that `have` lacks, as "VkPhysicalDeviceFeatures member N"
/// (the struct is 55 VkBool32 in the order of the spec).
pub(crate) fn missing_features(need: &vk::PhysicalDeviceFeatures, have: &vk::PhysicalDeviceFeatures) -> Vec<String> {
    const N: usize = std::mem::size_of::<vk::PhysicalDeviceFeatures>() / 4;
    // SAFETY: VkPhysicalDeviceFeatures is #[repr(C)] and holds only VkBool32 (u32) members
    let as_words =
        |f: &vk::PhysicalDeviceFeatures| unsafe { std::slice::from_raw_parts(f as *const _ as *const u32, N) };
    let (n, h) = (as_words(need), as_words(have));
    (0..N).filter(|&i| n[i] != 0 && h[i] == 0).map(|i| format!("VkPhysicalDeviceFeatures member {i}")).collect()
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
    v.extend(missing_features(&r.features, features).into_iter().map(|f| format!("{f} was not enabled (needed)")));
    v
}

#[cfg(test)]
mod tests {
    use super::missing_features;
    use ash::vk;

    #[test]
    fn a_missing_core_feature_is_named() {
        let need = vk::PhysicalDeviceFeatures::default().shader_float64(true).robust_buffer_access(true);
        let have = vk::PhysicalDeviceFeatures::default().robust_buffer_access(true);
        // shaderFloat64 is member 39 of VkPhysicalDeviceFeatures (0: robustBufferAccess)
        assert_eq!(missing_features(&need, &have), ["VkPhysicalDeviceFeatures member 39"]);
        assert!(missing_features(&have, &need).is_empty());
        assert!(missing_features(&super::requirements().features, &vk::PhysicalDeviceFeatures::default()).is_empty());
    }
}
