//! Shared helpers for the integration tests: the scene directory (../shared/scenes, or
//! $KDTREE_SCENES), and the GPU (lavapipe in CI).
//! Without a Vulkan device the GPU tests skip with a message, unless KDTREE_REQUIRE_GPU=1 (CI sets
//! it), in which case a missing device fails them.
#![allow(dead_code)]
pub mod shapes;
use kdtree_vk::vk::DeviceSelect;
use kdtree_vk::Gpu;
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

pub fn scenes_dir() -> PathBuf {
    match std::env::var_os("KDTREE_SCENES") {
        Some(p) => PathBuf::from(p),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/scenes"),
    }
}

pub fn scene(name: &str) -> kdtree_vk::scene::Mesh {
    let p = scenes_dir().join(name);
    kdtree_vk::scene::load(&p).unwrap_or_else(|e| panic!("loading {}: {e}", p.display()))
}

/// One device for the whole test binary (lavapipe is slow to open); tests take turns on it.
pub fn gpu() -> Option<std::sync::MutexGuard<'static, Gpu>> {
    static GPU: OnceLock<Option<Mutex<Gpu>>> = OnceLock::new();
    let g = GPU.get_or_init(|| match Gpu::new(DeviceSelect::Auto) {
        Ok(g) => Some(Mutex::new(g)),
        Err(e) => {
            if std::env::var("KDTREE_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("KDTREE_REQUIRE_GPU=1 but no Vulkan device: {e}");
            }
            eprintln!("skipping GPU test: {e}");
            None
        }
    });
    g.as_ref().map(|m| m.lock().unwrap_or_else(|p| p.into_inner()))
}
