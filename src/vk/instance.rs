//! The Vulkan instance: loading the loader, the validation layer and its message capture, and
//! the list of physical devices (`kdtree-vk devices`).
use super::caps::Caps;
use super::submit::lock;
use super::vk_err;
use crate::{Error, Result};
use ash::vk;
use std::ffi::{c_void, CStr};
use std::sync::Mutex;

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Description of one physical device, as `devices` lists it.
#[derive(Clone, Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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
    /// Every requirement it does not meet, with its value and the crate's (empty: usable).
    pub unmet: Vec<String>,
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

/// Validation messages collected by the debug callback.
pub(crate) struct Messages {
    pub(crate) list: Mutex<Vec<String>>,
}

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    if severity
        .intersects(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR)
    {
        let msg = unsafe {
            let d = &*data;
            if d.p_message.is_null() {
                String::from("(no message)")
            } else {
                CStr::from_ptr(d.p_message).to_string_lossy().into_owned()
            }
        };
        let m = unsafe { &*(user as *const Messages) };
        lock(&m.list).push(msg);
    }
    vk::FALSE
}

pub(crate) fn validation_requested() -> bool {
    std::env::var("KDTREE_VALIDATION").map(|v| v == "1").unwrap_or(false)
}

pub(crate) fn load_entry() -> Result<ash::Entry> {
    unsafe { ash::Entry::load() }
        .map_err(|e| Error::NoDevice(format!("cannot load the Vulkan loader (libvulkan): {e}")))
}

pub(crate) fn make_instance(entry: &ash::Entry, validation: bool) -> Result<ash::Instance> {
    let app = vk::ApplicationInfo::default()
        .application_name(c"kdtree-vk")
        .engine_name(c"kdtree-vk")
        .api_version(vk::API_VERSION_1_2);
    let mut layers = Vec::new();
    let mut exts = Vec::new();
    if validation {
        let avail = unsafe { entry.enumerate_instance_layer_properties() }
            .map_err(vk_err("vkEnumerateInstanceLayerProperties"))?;
        let has = avail.iter().any(|l| l.layer_name_as_c_str().map(|n| n == VALIDATION_LAYER).unwrap_or(false));
        if !has {
            return Err(Error::NoDevice(
                "KDTREE_VALIDATION=1 but VK_LAYER_KHRONOS_validation is not installed (Debian: \
                 vulkan-validationlayers)"
                    .into(),
            ));
        }
        layers.push(VALIDATION_LAYER.as_ptr());
        exts.push(ash::ext::debug_utils::NAME.as_ptr());
    }
    // MoltenVK-class drivers are listed only to an instance that asks for portability devices
    let avail_exts = unsafe { entry.enumerate_instance_extension_properties(None) }.unwrap_or_default();
    let names: Vec<&CStr> = avail_exts.iter().filter_map(|e| e.extension_name_as_c_str().ok()).collect();
    let portability = wants_portability_enumeration(&names);
    if portability {
        exts.push(ash::khr::portability_enumeration::NAME.as_ptr());
    }
    // with the layer on, synchronization validation is on too (hazards between passes are errors)
    let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
    let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
    let mut ci = vk::InstanceCreateInfo::default()
        .application_info(&app)
        .enabled_layer_names(&layers)
        .enabled_extension_names(&exts);
    if portability {
        ci = ci.flags(vk::InstanceCreateFlags::ENUMERATE_PORTABILITY_KHR);
    }
    if validation {
        ci = ci.push_next(&mut features);
    }
    unsafe { entry.create_instance(&ci, None) }.map_err(|e| match e {
        vk::Result::ERROR_INCOMPATIBLE_DRIVER => {
            Error::NoDevice("no Vulkan driver found (install mesa-vulkan-drivers for lavapipe)".into())
        }
        other => Error::Vulkan { call: "vkCreateInstance", result: format!("{other:?}") },
    })
}

/// Whether the instance enables VK_KHR_portability_enumeration (when the loader offers it).
pub(crate) fn wants_portability_enumeration(instance_extensions: &[&CStr]) -> bool {
    instance_extensions.contains(&ash::khr::portability_enumeration::NAME)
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

pub(crate) fn rank(t: vk::PhysicalDeviceType) -> u32 {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 3,
        _ => 4,
    }
}

/// The debug messenger that collects the layer's warnings and errors into `messages`.
pub(crate) type Debug = (ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT);

pub(crate) fn make_messenger(entry: &ash::Entry, instance: &ash::Instance, messages: &Messages) -> Result<Debug> {
    let du = ash::ext::debug_utils::Instance::new(entry, instance);
    let ci = vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR)
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE
                | vk::DebugUtilsMessageTypeFlagsEXT::GENERAL,
        )
        .pfn_user_callback(Some(debug_callback))
        .user_data(messages as *const Messages as *mut c_void);
    let m = unsafe { du.create_debug_utils_messenger(&ci, None) }.map_err(vk_err("vkCreateDebugUtilsMessengerEXT"))?;
    Ok((du, m))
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
                let caps = Caps::query(&instance, pd);
                let unmet = caps.unmet();
                DeviceInfo {
                    index,
                    name: p.device_name_as_c_str().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
                    kind: kind_name(p.device_type).into(),
                    api_version: format!(
                        "{}.{}.{}",
                        vk::api_version_major(p.api_version),
                        vk::api_version_minor(p.api_version),
                        vk::api_version_patch(p.api_version)
                    ),
                    usable: unmet.is_empty(),
                    unmet,
                }
            })
            .collect()
    });
    unsafe { instance.destroy_instance(None) };
    out
}
