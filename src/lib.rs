#![warn(missing_docs)]
//! kdtree-vk: kd-trees over triangle meshes, built on the CPU (reference) or GPU, and ray-cast with
//! Vulkan compute shaders (raw `ash`, SPIR-V compiled ahead of time by build.rs).
//!
//! Data flows one way: scene -> upload -> build the tree -> cast rays -> image.
//!
//! ```no_run
//! use kdtree_vk::{Gpu, BuilderKind, scene, vk::DeviceSelect};
//! let gpu = Gpu::new(DeviceSelect::Auto)?;
//! let mesh = scene::default_scene::mesh();
//! let built = gpu.build(&mesh, BuilderKind::Cpu)?;
//! let img = gpu.render(&mesh, &built.tree, &scene::default_scene::camera(), 640, 480)?;
//! img.save_png(std::path::Path::new("out.png"))?;
//! # Ok::<(), kdtree_vk::Error>(())
//! ```
pub mod animate;
pub mod bench;
pub mod embed;
pub mod error;
pub mod gpu_types;
pub mod kdtree;
pub mod kernels;
pub mod render;
pub mod scene;
pub mod vk;

pub use error::{Error, Result};

use kdtree::KdTree;
use render::{GpuScene, RenderOutput, VerifyReport};
use scene::{Camera, Mesh};

/// Which builder makes the tree.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BuilderKind {
    /// The sequential SAH reference builder.
    Cpu,
    /// The GPU builder.
    Gpu,
}

impl BuilderKind {
    /// Name used in messages.
    pub fn name(&self) -> &'static str {
        match self {
            BuilderKind::Cpu => "cpu",
            BuilderKind::Gpu => "gpu",
        }
    }
}

/// A tree and how long it took.
pub struct Built {
    /// The tree.
    pub tree: KdTree,
    /// Which builder made it.
    pub builder: BuilderKind,
    /// Wall time for the CPU builder, GPU-timestamp time for the GPU builder.
    pub build_ms: f64,
    /// GPU builder only: per-phase times, levels, memory.
    pub gpu: Option<GpuBuildInfo>,
}

/// What the GPU builder reports besides the tree.
#[derive(Clone, Debug, serde::Serialize)]
pub struct GpuBuildInfo {
    /// Per-phase GPU times.
    pub phases: kernels::build::PhaseTimes,
    /// Levels built.
    pub levels: usize,
    /// Per level: nodes, references, leaves (and subtree roots), large (binned) nodes, other nodes
    /// of the group kernel, nodes of the mid kernel, subtree roots.
    pub level_stats: Vec<[u32; 7]>,
    /// GPU memory the build allocated.
    pub peak_bytes: u64,
    /// Re-runs after an overflow.
    pub retries: u32,
}

/// A device with the crate's pipelines.
pub struct Gpu {
    /// The device.
    pub ctx: vk::Context,
    /// The crate's pipelines on that device.
    pub kernels: kernels::Kernels,
}

impl Gpu {
    /// Opens a device (see `DeviceSelect`) and creates the pipelines.
    pub fn new(select: vk::DeviceSelect) -> Result<Gpu> {
        let ctx = vk::Context::new(select)?;
        let kernels = kernels::Kernels::new(&ctx)?;
        Ok(Gpu { ctx, kernels })
    }

    /// The device's name.
    pub fn device_name(&self) -> &str {
        self.ctx.device_name()
    }

    /// Builds a kd-tree for a validated mesh (the GPU builder with its default parameters).
    pub fn build(&self, mesh: &Mesh, builder: BuilderKind) -> Result<Built> {
        self.build_with(mesh, builder, &Default::default())
    }

    /// The same with the GPU builder's parameters `params` (the CPU builder ignores them).
    pub fn build_with(&self, mesh: &Mesh, builder: BuilderKind, params: &kernels::build::GpuBuildParams) -> Result<Built> {
        mesh.validate()?;
        match builder {
            BuilderKind::Cpu => {
                let t0 = std::time::Instant::now();
                let tree = kdtree::cpu::build(mesh, &Default::default());
                Ok(Built { tree, builder, build_ms: t0.elapsed().as_secs_f64() * 1e3, gpu: None })
            }
            BuilderKind::Gpu => {
                let (tree, g) = kernels::build::build_mesh(&self.ctx, self.kernels.build(), mesh, params)?;
                let info = GpuBuildInfo {
                    levels: g.level_stats.len(),
                    level_stats: g.level_stats.clone(),
                    peak_bytes: g.peak_bytes,
                    retries: g.retries,
                    phases: g.times.clone(),
                };
                Ok(Built { tree, builder, build_ms: g.times.total_ms, gpu: Some(info) })
            }
        }
    }

    /// Renders with primary and shadow rays.
    pub fn render(&self, mesh: &Mesh, tree: &KdTree, cam: &Camera, width: u32, height: u32) -> Result<RenderOutput> {
        let s = GpuScene::upload(&self.ctx, mesh, tree)?;
        render::render(&self.ctx, &self.kernels, &s, cam, render::default_light(mesh), width, height)
    }

    /// Casts one primary ray per pixel through the tree on the GPU and compares every ray with the
    /// f64 brute force.
    pub fn verify(&self, mesh: &Mesh, tree: &KdTree, cam: &Camera, width: u32, height: u32) -> Result<VerifyReport> {
        cam.validate()?;
        render::check_size(&self.ctx, width, height)?;
        let s = GpuScene::upload(&self.ctx, mesh, tree)?;
        let (rays, _pix) = render::camera_rays(cam, width, height);
        let (hits, _) = render::trace_rays(&self.ctx, &self.kernels, &s, &rays, false)?;
        let reference = render::reference::closest_hits(mesh, &rays, 64);
        Ok(render::compare(&hits, &reference))
    }
}
