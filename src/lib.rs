#![warn(missing_docs)]
// `!(a <= b)` is how the NaN-aware comparisons (true for NaN) are written, as in the shaders
#![allow(clippy::neg_cmp_op_on_partial_ord)]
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
//! let img = gpu.render(&mesh, &built, &scene::default_scene::camera(), 640, 480)?;
//! img.save_png(std::path::Path::new("out.png"))?;
//! # Ok::<(), kdtree_vk::Error>(())
//! ```
pub mod animate;
#[cfg(feature = "bench")]
pub mod bench;
pub mod embed;
pub mod error;
pub mod gpu_types;
pub mod kdtree;
pub mod kernels;
pub mod render;
pub mod scene;
pub mod stats;
pub mod vk;

/// The ash and gpu-allocator versions the crate is built against, so an engine can name the same
/// types (`kdtree_vk::ash::vk::Buffer`); an engine on another ash version embeds through raw
/// handles (`vk::RawDevice` takes ash's types, which wrap the same `VkDevice`, `VkBuffer`, ...).
pub use ash;
pub use error::{Error, Result};
pub use gpu_allocator;

use kdtree::KdTree;
use kernels::build::expert::Plan;
pub use kernels::build::{BuildParams, Quality};
#[cfg(feature = "reference")]
use render::VerifyReport;
use render::{GpuScene, RenderOutput};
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

/// A tree and how long it took. A GPU build's tree stays on the GPU (render and verify bind it
/// there); `tree()` reads it to the host on first use.
pub struct Built {
    /// Which builder made it.
    pub builder: BuilderKind,
    /// Wall time for the CPU builder, GPU-timestamp time for the GPU builder.
    pub build_ms: f64,
    /// GPU builder only: per-phase times, levels, memory.
    pub gpu: Option<GpuBuildInfo>,
    host: std::sync::OnceLock<KdTree>,
    /// GPU builds: the tree and its mesh on the GPU, and the context to read them back with
    device: Option<(kernels::build::GpuTree, vk::Context)>,
}

impl Built {
    /// The tree on the host (for a GPU build, read back from the GPU on the first call).
    pub fn tree(&self) -> Result<&KdTree> {
        if let Some(t) = self.host.get() {
            return Ok(t);
        }
        let (g, ctx) =
            self.device.as_ref().ok_or_else(|| Error::Invalid("a build with neither a host nor a GPU tree".into()))?;
        let t = kernels::build::read_tree(ctx, g)?;
        Ok(self.host.get_or_init(|| t))
    }

    /// The host tree, by value.
    pub fn into_tree(self) -> Result<KdTree> {
        self.tree()?;
        Ok(self.host.into_inner().expect("read above"))
    }

    /// A GPU build's tree on the GPU (None for the CPU builder).
    pub fn on_gpu(&self) -> Option<&kernels::build::GpuTree> {
        self.device.as_ref().map(|d| &d.0)
    }
}

/// A tree to render or verify with: on the host (uploaded for the call), or a build's (a GPU build's
/// stays on the GPU with its mesh).
#[derive(Clone, Copy)]
pub enum TreeRef<'a> {
    /// A host tree.
    Host(&'a KdTree),
    /// A build.
    Built(&'a Built),
}

impl<'a> From<&'a KdTree> for TreeRef<'a> {
    fn from(t: &'a KdTree) -> Self {
        TreeRef::Host(t)
    }
}

impl<'a> From<&'a Built> for TreeRef<'a> {
    fn from(b: &'a Built) -> Self {
        TreeRef::Built(b)
    }
}

/// The scene buffers a render or verify binds: borrowed from a GPU build, or uploaded.
enum Scene<'a> {
    Borrowed(kernels::trace::SceneRefs<'a>),
    Uploaded(Box<GpuScene>),
}

impl Scene<'_> {
    fn refs(&self) -> kernels::trace::SceneRefs<'_> {
        match self {
            Scene::Borrowed(r) => *r,
            Scene::Uploaded(s) => s.buffers.refs(),
        }
    }
}

/// What the GPU builder reports besides the tree.
#[derive(Clone, Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct GpuBuildInfo {
    /// Per-phase GPU times.
    pub phases: kernels::build::PhaseTimes,
    /// Levels built.
    pub levels: usize,
    /// Per level: nodes, references, leaves (and subtree roots), large nodes the bin pass bins (not
    /// those binned inline, `Tuning::bin_inline_max`), other nodes of the group kernel, nodes of the
    /// mid kernel, subtree roots.
    pub level_stats: Vec<[u32; 7]>,
    /// GPU memory the build allocated.
    pub peak_bytes: u64,
    /// Re-runs after an overflow.
    pub retries: u32,
    /// Submissions that continued the build after it paused (its tree deeper than the levels
    /// recorded: `Capacities::levels`).
    pub continuations: u32,
    /// Whether the build's arrays were reached through buffer device addresses (some exceeded
    /// maxStorageBufferRange).
    pub addressed: bool,
    /// The subtree counting pass's stage clock with the knob `st-clock` (zeros without it): SM
    /// cycles from a workgroup's start, the most over its workgroups, to the root loaded, its
    /// planes' masks, the subtree built, counted and kept; the last workgroup's fold; the most
    /// frontier levels of a subtree; the workgroups; the last workgroup's build; the sweep, the
    /// offer, the decisions and the writes of a frontier level, summed over the levels (each the
    /// most over the workgroups).
    pub subtree_clock: [u32; 12],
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
    pub fn build_with(&self, mesh: &Mesh, builder: BuilderKind, params: &BuildParams) -> Result<Built> {
        self.build_expert(mesh, builder, params, &Expert::for_device(&self.ctx))
    }

    /// The same with the device's tuning replaced and ablations on (`kernels::build::expert`:
    /// for measurement, as `bench --config` does).
    pub fn build_expert(
        &self,
        mesh: &Mesh,
        builder: BuilderKind,
        params: &BuildParams,
        expert: &Expert,
    ) -> Result<Built> {
        self.build_from(mesh, builder, params, expert, None)
    }

    /// `build_expert` as a rebuild of `previous`'s scene: a GPU build starts from the capacities
    /// `previous` was fitted to (the levels its tree used and the margin, its ranked levels), as
    /// `bench`'s timed builds and an engine's rebuilds do; `previous` from the CPU builder (or
    /// none) gives a fresh build's. `previous` is meant to be a build of the same mesh: another
    /// mesh's capacities are only a first guess (a build that outgrows them re-runs larger).
    pub fn rebuild_expert(
        &self,
        mesh: &Mesh,
        params: &BuildParams,
        expert: &Expert,
        previous: &Built,
    ) -> Result<Built> {
        self.build_from(mesh, BuilderKind::Gpu, params, expert, Some(previous))
    }

    fn build_from(
        &self,
        mesh: &Mesh,
        builder: BuilderKind,
        params: &BuildParams,
        expert: &Expert,
        previous: Option<&Built>,
    ) -> Result<Built> {
        mesh.validate()?;
        match builder {
            BuilderKind::Cpu => {
                let t0 = std::time::Instant::now();
                let tree = kdtree::cpu::build(mesh, &Default::default());
                let build_ms = t0.elapsed().as_secs_f64() * 1e3;
                Ok(Built { builder, build_ms, gpu: None, host: tree.into(), device: None })
            }
            BuilderKind::Gpu => {
                params.validate()?;
                #[allow(unused_mut)]
                let mut plan = Plan::new(params, &expert.tuning, &expert.ablations);
                #[cfg(feature = "test-hooks")]
                {
                    plan.test = expert.test;
                }
                let cap = match previous.and_then(|b| b.device.as_ref()) {
                    Some((g, _)) => g.capacities,
                    None => kernels::build::Capacities::for_build(mesh.triangle_count() as u32, &plan),
                };
                let g = kernels::build::build_mesh_on_gpu(&self.ctx, self.kernels.build(), mesh, &plan, cap)?;
                let info = GpuBuildInfo {
                    levels: g.level_stats.len(),
                    level_stats: g.level_stats.clone(),
                    peak_bytes: g.peak_bytes,
                    retries: g.retries,
                    continuations: g.continuations,
                    addressed: g.addressed,
                    subtree_clock: g.subtree_clock,
                    phases: g.times.clone(),
                };
                Ok(Built {
                    builder,
                    build_ms: g.times.total_ms,
                    gpu: Some(info),
                    host: Default::default(),
                    device: Some((g, self.ctx.clone())),
                })
            }
        }
    }

    /// The scene buffers for `tree` over `mesh`: a GPU build's own (no upload), else uploaded.
    fn scene<'a>(&self, mesh: &Mesh, tree: TreeRef<'a>) -> Result<Scene<'a>> {
        if let TreeRef::Built(b) = tree {
            if let Some(g) = b.on_gpu() {
                if let Some((verts, indices)) = &g.mesh {
                    // the buffers were made from the mesh the tree was built over (`Buffer::from_slice`)
                    let made_from = |b: &vk::Buffer, bytes: u64| b.size == bytes.max(16);
                    let same = made_from(verts, mesh.positions.len() as u64 * 12)
                        && made_from(indices, mesh.triangle_count() as u64 * 12);
                    if !same {
                        return Err(Error::Invalid(format!("the build is over another mesh than '{}'", mesh.name)));
                    }
                    // the ray cast binds the tree as descriptors: its used part must fit the range
                    // (the buffers themselves may be larger, reached by address during the build)
                    let range = self.ctx.max_storage_buffer_range();
                    let (tree_bytes, ref_bytes) = (g.node_bytes(), g.ref_count as u64 * 4);
                    if tree_bytes.max(ref_bytes) > range {
                        return Err(Error::TooLarge(format!(
                            "the tree ({tree_bytes} bytes of nodes, {ref_bytes} of leaf references) exceeds the \
                             device's maxStorageBufferRange of {range} bytes for the ray cast"
                        )));
                    }
                    return Ok(Scene::Borrowed(kernels::trace::SceneRefs {
                        tree: &g.tree,
                        refs: &g.leaf_refs,
                        verts,
                        indices,
                        leaf_tris: g.leaf_tris.as_ref(),
                        wide: None,
                        boxes: g.leaf_boxes.as_ref(),
                    }));
                }
            }
        }
        let host = match tree {
            TreeRef::Host(t) => t,
            TreeRef::Built(b) => b.tree()?,
        };
        Ok(Scene::Uploaded(Box::new(GpuScene::upload(&self.ctx, mesh, host)?)))
    }

    /// The scene buffers, after the camera and the image size are checked (before any upload).
    fn checked_scene<'a>(&self, mesh: &Mesh, tree: TreeRef<'a>, cam: &Camera, w: u32, h: u32) -> Result<Scene<'a>> {
        cam.validate()?;
        render::check_size(&self.ctx, w, h)?;
        self.scene(mesh, tree)
    }

    /// Renders with primary and shadow rays.
    pub fn render<'a>(
        &self,
        mesh: &Mesh,
        tree: impl Into<TreeRef<'a>>,
        cam: &Camera,
        width: u32,
        height: u32,
    ) -> Result<RenderOutput> {
        let s = self.checked_scene(mesh, tree.into(), cam, width, height)?;
        render::render(&self.ctx, &self.kernels, s.refs(), cam, render::default_light(mesh), width, height)
    }

    /// Casts one primary ray per pixel through the tree on the GPU and compares every ray with the
    /// f64 brute force (feature `reference`).
    #[cfg(feature = "reference")]
    pub fn verify<'a>(
        &self,
        mesh: &Mesh,
        tree: impl Into<TreeRef<'a>>,
        cam: &Camera,
        width: u32,
        height: u32,
    ) -> Result<VerifyReport> {
        let s = self.checked_scene(mesh, tree.into(), cam, width, height)?;
        let (rays, _pix) = render::camera_rays(cam, width, height);
        let (hits, _) = render::trace_rays(&self.ctx, &self.kernels, s.refs(), &rays, false)?;
        let reference = render::reference::closest_hits(mesh, &rays, 64);
        Ok(render::compare(&hits, &reference))
    }
}

/// The device's tuning and the ablations of a build (`Gpu::build_expert`): for measurement.
#[derive(Clone, Debug, PartialEq)]
pub struct Expert {
    /// The hardware tuning.
    pub tuning: kernels::build::expert::Tuning,
    /// Ablations (the builder's; the ray cast's are `render::RenderOptions`).
    pub ablations: Vec<kernels::build::expert::Ablation>,
    /// Test-only switches.
    #[cfg(feature = "test-hooks")]
    pub test: kernels::build::expert::TestFlags,
}

impl Expert {
    /// The device's own tuning, no ablations.
    pub fn for_device(ctx: &vk::Context) -> Expert {
        Expert::with_tuning(kernels::build::expert::Tuning::for_device(ctx))
    }

    /// `tuning`, no ablations.
    pub fn with_tuning(tuning: kernels::build::expert::Tuning) -> Expert {
        Expert {
            tuning,
            ablations: Vec::new(),
            #[cfg(feature = "test-hooks")]
            test: Default::default(),
        }
    }
}
