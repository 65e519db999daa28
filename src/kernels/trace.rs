//! Ray-cast passes: trace (closest or any hit), shade (spawn shadow rays), composite (pixels).
//! Bindings 0-3 are the scene (tree, refs, vertices, indices: see glsl/kdtree_trace.glsl).
//! Entry: the scene buffers and the pass inputs are visible to compute reads. Exit: the pass output
//! is written; the caller puts `compute_to_compute` (or `compute_to_transfer`) before reading it.
use super::Kernels;
use crate::gpu_types::{ShadePush, TracePush};
use crate::vk::{Buffer, Cmd, Kernel};

/// The four buffers every ray-cast pass reads.
pub struct SceneBuffers {
    /// Tree buffer: header + nodes.
    pub tree: Buffer,
    /// Leaf references.
    pub refs: Buffer,
    /// Vertex positions (xyz f32).
    pub verts: Buffer,
    /// Triangle indices.
    pub indices: Buffer,
}

/// The same four, borrowed (e.g. from an engine build's outputs).
#[derive(Clone, Copy)]
pub struct SceneRefs<'a> {
    /// Tree buffer: header + nodes.
    pub tree: &'a Buffer,
    /// Leaf references.
    pub refs: &'a Buffer,
    /// Vertex positions (xyz f32).
    pub verts: &'a Buffer,
    /// Triangle indices.
    pub indices: &'a Buffer,
}

impl SceneBuffers {
    /// All four, borrowed.
    pub fn refs(&self) -> SceneRefs<'_> {
        SceneRefs { tree: &self.tree, refs: &self.refs, verts: &self.verts, indices: &self.indices }
    }
}

/// The trace kernel as shipped, or one of the benchmark's ablations (glsl/trace.glsl).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TraceVariant {
    /// trace.comp.
    #[default]
    Shipped,
    /// Without the float-float refinement of the hit distance.
    NoRefine,
    /// The hardware's f32 division for the shear constants.
    HwDiv,
    /// Per-ray counters (`record_trace_counted`); not for timing.
    Count,
}

/// Records the trace pass.
pub fn record_trace(k: &Kernels, cmd: Cmd, s: SceneRefs, rays: &Buffer, hits: &Buffer, push: &TracePush) {
    record_trace_with(&k.trace, cmd, s, rays, hits, push);
}

/// Records the trace pass with the kernel `k` (`Kernels::trace_variant`; not the counting one).
pub fn record_trace_with(k: &Kernel, cmd: Cmd, s: SceneRefs, rays: &Buffer, hits: &Buffer, push: &TracePush) {
    k.bind(cmd, &[s.tree, s.refs, s.verts, s.indices, rays, hits], push);
    k.dispatch_1d(cmd, push.ray_count as u64);
}

/// Records the counting trace (`TraceVariant::Count`): per ray, (interior steps, leaves, triangle
/// tests, deepest stack) into `counts` (16 bytes a ray).
#[allow(clippy::too_many_arguments)]
pub fn record_trace_counted(
    k: &Kernel,
    cmd: Cmd,
    s: SceneRefs,
    rays: &Buffer,
    hits: &Buffer,
    counts: &Buffer,
    push: &TracePush,
) {
    k.bind(cmd, &[s.tree, s.refs, s.verts, s.indices, rays, hits, counts], push);
    k.dispatch_1d(cmd, push.ray_count as u64);
}

/// Records the shadow-ray setup pass.
pub fn record_shade(
    k: &Kernels,
    cmd: Cmd,
    s: SceneRefs,
    primary_hits: &Buffer,
    shadow_rays: &Buffer,
    push: &ShadePush,
) {
    k.shade.bind(cmd, &[s.tree, s.refs, s.verts, s.indices, primary_hits, shadow_rays], push);
    k.shade.dispatch_1d(cmd, push.ray_count as u64);
}

/// Records the composite pass; it also adds (primary hits, shadow rays, faults) into `stats`
/// (four u32, zeroed by the caller).
#[allow(clippy::too_many_arguments)]
pub fn record_composite(
    k: &Kernels,
    cmd: Cmd,
    s: SceneRefs,
    primary_hits: &Buffer,
    shadow_hits: &Buffer,
    pixels: &Buffer,
    stats: &Buffer,
    push: &ShadePush,
) {
    k.composite.bind(cmd, &[s.tree, s.refs, s.verts, s.indices, primary_hits, shadow_hits, pixels, stats], push);
    k.composite.dispatch_1d(cmd, push.ray_count as u64);
}
