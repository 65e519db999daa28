//! Embedding in an engine: build a kd-tree from the engine's own vertex and index buffers inside the
//! engine's own command buffer, every frame, without reallocating; then traverse it from the
//! engine's shaders with the shipped GLSL (`KDTREE_TRACE_GLSL`, `COMMON_GLSL`).
//!
//! ```text
//! let req = kdtree_vk::vk::requirements();      // merge into the engine's VkDeviceCreateInfo
//! let ctx = unsafe { Context::from_raw(RawDevice { entry, instance, device, physical, queue_family,
//!     queue: None, queue_lock: None, allocator: Some(allocator),
//!     enabled_extensions: &exts, enabled_features: req.features })? };
//! let builder = KdBuilder::new(&ctx)?;
//! let mut out = builder.create_outputs(max_triangles, max_vertices)?;   // once
//! // every frame, inside the engine's command buffer:
//! unsafe { builder.record_build(cmd, &inputs, &mut out)? };
//! // ... engine's compute shaders bind out.tree(), out.leaf_refs(), out.vertices(), out.indices()
//! // after the engine's fence: out.status()? tells overflow (then recreate larger) and sizes
//! ```
//!
//! Threads: a `Context` and a `KdBuilder` (its pipelines) are `Send + Sync` and may be shared by any
//! number of threads, each recording builds into its own command buffers with its own
//! `BuildOutputs`. A `BuildOutputs` serves one build at a time: `record_build` takes it `&mut`, and
//! while that build is in flight (until the engine's fence signals) it must not be recorded into
//! again, read (`status`, `times`) or bound for another submission's writes. A context over the
//! engine's queue submits under the `QueueLock` given to `Context::from_raw` (or, without one, the
//! engine must keep its own use of that queue apart from the context's calls).
//!
//! Synchronization contract of `record_build`:
//! * entry: the engine's writes of the vertex and index buffers are made visible to compute-shader
//!   reads (a barrier with dstStage COMPUTE_SHADER, dstAccess SHADER_READ); earlier uses of the
//!   outputs were compute-shader reads (record_build waits for COMPUTE_SHADER and TRANSFER work first);
//! * exit: the outputs are written and visible to compute-shader reads; the status word is copied
//!   to host-visible memory and made visible to the host once the engine's fence signals.
//!
//! Bindings for traversal from an engine shader (see glsl/kdtree_trace.glsl): KD_BINDING + 0 tree,
//! + 1 leaf refs, + 2 vertices (packed xyz f32), + 3 indices (u32 x 3).
use crate::gpu_types::*;
use crate::kernels::build::expert::Plan;
use crate::kernels::build::{
    check_limits, paused_rest, phase_times, record, timestamp_count, Buffers, BuildInput, BuildKernels, BuildParams,
    Capacities, PhaseTimes,
};
use crate::vk::{Buffer, BufferUsage, Cmd, Context, Timestamps};
use crate::{Error, Result};
use ash::vk;

/// The text of glsl/common.glsl (the structs the traversal include needs). It includes
/// "shared_constants.glsl": give the engine's compiler `SHARED_CONSTANTS_GLSL` under that name.
pub const COMMON_GLSL: &str = include_str!("../glsl/common.glsl");
/// The constants shared by Rust and GLSL (`#define`s, written by build.rs from its table).
pub const SHARED_CONSTANTS_GLSL: &str = include_str!(concat!(env!("OUT_DIR"), "/shared_constants.glsl"));
/// The text of glsl/kdtree_trace.glsl: `kd_trace(o, d, tmin, tmax, any_hit, out t, out uv)`.
pub const KDTREE_TRACE_GLSL: &str = include_str!("../glsl/kdtree_trace.glsl");
/// The text of glsl/kdtree_instances.glsl (include it after `KDTREE_TRACE_GLSL`, with KD_LEAF_TRIS):
/// `kd_trace_instances(o, d, tmin, tmax, flags, mask, out instance, out t, out uv)` through a
/// `kernels::tlas::TopLevel` over a `kernels::tlas::MeshSet` (bindings KD_BINDING + 0-3 and + 4 the
/// set's, KD_INST_BINDING + 0-2 its table, the top level and the prepared instances).
pub const KDTREE_INSTANCES_GLSL: &str = include_str!("../glsl/kdtree_instances.glsl");

/// The engine's vertex positions: xyz f32 at `offset` bytes, every `stride` bytes (both multiples of
/// 4; stride >= 12). The buffer needs STORAGE_BUFFER usage.
#[derive(Clone, Copy, Debug)]
pub struct VertexInput {
    /// The engine's buffer (STORAGE_BUFFER usage).
    pub buffer: vk::Buffer,
    /// Byte offset into the buffer (a multiple of 4).
    pub offset: u64,
    /// Bytes from one vertex to the next (a multiple of 4, at least 12).
    pub stride: u64,
    /// Number of vertices.
    pub count: u32,
}

/// The engine's u32 triangle indices at `offset` bytes (a multiple of 4), STORAGE_BUFFER usage.
#[derive(Clone, Copy, Debug)]
pub struct IndexInput {
    /// The engine's buffer (STORAGE_BUFFER usage).
    pub buffer: vk::Buffer,
    /// Byte offset into the buffer (a multiple of 4).
    pub offset: u64,
}

#[derive(Clone, Copy, Debug)]
/// The engine geometry one build reads.
pub struct BuildInputs {
    /// Packed xyz f32 vertices (binding KD_BINDING + 2).
    pub vertices: VertexInput,
    /// None: non-indexed, vertices 3i, 3i+1, 3i+2 form triangle i
    pub indices: Option<IndexInput>,
    /// Number of triangles to build over.
    pub triangles: u32,
}

/// What a build of up to `triangles` triangles needs on the GPU, per buffer and in all.
#[derive(Clone, Debug)]
pub struct MemoryRequirements {
    /// All buffers together.
    pub total_bytes: u64,
    /// Per buffer: name and bytes.
    pub buffers: Vec<(&'static str, u64)>,
}

/// What the GPU reported about the last recorded build (read after the engine's fence).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BuildStatus {
    /// Nodes in the tree.
    pub nodes: u32,
    /// Leaf references (binding KD_BINDING + 1).
    pub leaf_refs: u32,
    /// Depth of the deepest level.
    pub depth: u32,
    /// Triangles left after dropping zero-area ones.
    pub valid_triangles: u32,
    /// capacity exceeded: the tree is incomplete; recreate the outputs larger (`grown`) and rebuild
    pub overflow: bool,
    /// an index was out of range or a vertex not finite: those triangles were left out
    pub bad_input: bool,
    /// the node scan by look-back waited too long for another workgroup (the device gives no
    /// forward progress between workgroups); the tree is incomplete: rebuild with the outputs of
    /// `KdBuilder::without_lookback`
    pub scan_stalled: bool,
    /// after `BuildOutputs::fit_levels`: the tree needed a level or a bin pass that was not
    /// recorded, and the build paused before it; the tree is incomplete: `KdBuilder::
    /// record_continuation` builds the rest, or `BuildOutputs::all_levels` and a rebuild (no
    /// allocation either way)
    pub levels_short: bool,
    /// after `BuildOutputs::fit_levels`: a level was wider than the bounds its dispatches were
    /// fitted to (`Capacities::bounds`), and the build stopped there; the tree is incomplete:
    /// `BuildOutputs::all_levels` and a rebuild (no allocation)
    pub bounds_short: bool,
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct GatherPush {
    vertex_count: u32,
    tri_count: u32,
    vertex_offset: u32,
    vertex_stride: u32,
    index_offset: u32,
    indexed: u32,
    pad: [u32; 2],
}

/// Scratch and output memory for builds of up to a fixed number of triangles and vertices.
pub struct BuildOutputs {
    max_triangles: u32,
    max_vertices: u32,
    cap: Capacities,
    levels: u32,
    plan: Plan,
    verts: Buffer,
    indices: Buffer,
    b: Buffers,
    /// the arrays through buffer device addresses (they exceed maxStorageBufferRange)
    addressed: bool,
    status: Buffer,
    ts: Timestamps,
    /// the vertex and triangle counts of the last build recorded (`record_continuation` goes on
    /// with them)
    last: Option<(u32, u32)>,
    /// the levels a continuation recorded last (its timestamps: the total alone), None after a build
    continued: Option<u32>,
}

impl BuildOutputs {
    /// Tree buffer (header + nodes) for the engine's shaders (binding KD_BINDING + 0).
    pub fn tree(&self) -> &Buffer {
        &self.b.tree
    }
    /// Leaf references (binding KD_BINDING + 1).
    pub fn leaf_refs(&self) -> &Buffer {
        &self.b.leaf_refs
    }
    /// Packed xyz f32 vertices (binding KD_BINDING + 2).
    pub fn vertices(&self) -> &Buffer {
        &self.verts
    }
    /// Packed u32 indices (binding KD_BINDING + 3).
    pub fn indices(&self) -> &Buffer {
        &self.indices
    }
    /// The most triangles these outputs can build over.
    pub fn max_triangles(&self) -> u32 {
        self.max_triangles
    }
    /// GPU memory these outputs hold.
    pub fn bytes(&self) -> u64 {
        self.b.bytes + self.verts.size + self.indices.size
    }

    /// The status of the last build; call only after the submission that recorded it completed.
    ///
    /// # Errors
    /// `Error::Gpu` if the status buffer is not host-visible (never for outputs from `create_outputs`).
    pub fn status(&self, ctx: &Context) -> Result<BuildStatus> {
        let st = self.state(ctx)?;
        Ok(BuildStatus {
            nodes: st.total_nodes,
            leaf_refs: st.leaf_refs,
            depth: st.depth,
            valid_triangles: st.valid_tris,
            overflow: st.overflow & BUILD_OVF_CAPACITY != 0,
            bad_input: st.overflow & (BUILD_OVF_BAD_INDEX | BUILD_OVF_BAD_VERTEX) != 0,
            scan_stalled: st.overflow & BUILD_OVF_SCAN_STALL != 0,
            levels_short: st.overflow & BUILD_OVF_LEVELS != 0,
            bounds_short: st.overflow & BUILD_OVF_BOUNDS != 0,
        })
    }

    /// The build state the last build (or continuation) copied into the status buffer.
    fn state(&self, ctx: &Context) -> Result<BuildState> {
        let bytes = ctx.read_mapped(&self.status)?;
        Ok(bytemuck::pod_read_unaligned(&bytes[..std::mem::size_of::<BuildState>()]))
    }

    /// Fits later builds to the last one's tree (after its submission completed, with no flag in
    /// its `status`): they record only the levels that tree used and the bin passes up to its
    /// last level with large nodes, each plus `Tuning::level_margin`, as `bench` does with
    /// `Capacities::levels`. For an engine that rebuilds the same (deforming) geometry every
    /// frame: empty levels cost their dispatches and barriers. Where the levels are dispatched
    /// directly, also the bounds of their dispatches (`Capacities::bounds`). A tree that needs
    /// more sets `BuildStatus::levels_short` (or `bounds_short`).
    ///
    /// # Errors
    /// As `status`.
    pub fn fit_levels(&mut self, ctx: &Context) -> Result<()> {
        let st = self.state(ctx)?;
        let t = &self.plan.tuning;
        let fit = self.cap.fitted(&st, self.plan.levels(self.max_triangles), t);
        let c = &mut self.cap;
        (self.levels, c.bin_levels, c.used, c.bounds) = (fit.levels, fit.bin_levels, fit.used, fit.bounds);
        Ok(())
    }

    /// Undoes `fit_levels`: every level and bin pass up to the depth cap, and no bounds (after
    /// `levels_short` or `bounds_short`).
    pub fn all_levels(&mut self) {
        self.levels = self.plan.levels(self.max_triangles);
        self.cap.bin_levels = self.levels;
        self.cap.bounds = None;
    }

    /// Test hook: the next builds record `levels` levels and as many bin passes (at least 1,
    /// at most the depth cap's).
    #[cfg(feature = "test-hooks")]
    pub fn shorten_levels(&mut self, levels: u32) {
        self.levels = levels.clamp(1, self.plan.levels(self.max_triangles));
        self.cap.bin_levels = self.levels;
    }

    /// Test hook: the next builds' direct levels are dispatched for `bounds`
    /// (`Capacities::bounds`; `fit_levels` and `all_levels` replace them).
    #[cfg(feature = "test-hooks")]
    pub fn set_bounds(&mut self, bounds: Option<crate::kernels::build::LevelBounds>) {
        self.cap.bounds = bounds;
    }

    /// Levels the next build records.
    pub fn recorded_levels(&self) -> u32 {
        self.levels
    }

    /// Per-phase GPU times of the last build (after its submission completed).
    ///
    /// # Errors
    /// `Error::Vulkan` if the timestamp queries cannot be read.
    pub fn times(&self, ctx: &Context) -> Result<PhaseTimes> {
        let st = self.status(ctx)?;
        if let Some(levels) = self.continued {
            // (a continuation writes the start and end alone: KdBuilder::record_continuation)
            let t = phase_times(&self.ts.read_ms(timestamp_count(levels, false))?, levels, st.depth, false);
            return Ok(PhaseTimes { continue_ms: t.total_ms, ..t });
        }
        let phases = self.plan.tuning.phase_timestamps;
        Ok(phase_times(&self.ts.read_ms(timestamp_count(self.levels, phases))?, self.levels, st.depth, phases))
    }
}

/// The GPU kd-tree builder on a context (the crate's own or one over an engine's handles).
pub struct KdBuilder {
    ctx: Context,
    k: BuildKernels,
}

impl KdBuilder {
    /// Creates the builder's pipelines on `ctx`.
    ///
    /// # Errors
    /// `Error::Vulkan` if a pipeline cannot be created.
    pub fn new(ctx: &Context) -> Result<KdBuilder> {
        Ok(KdBuilder { ctx: ctx.clone(), k: BuildKernels::new(ctx)? })
    }

    /// The context the builder records for.
    pub fn context(&self) -> &Context {
        &self.ctx
    }

    /// The plan of a build with `params` on this device (its tuning row).
    fn plan_for(&self, params: &BuildParams) -> Plan {
        Plan::for_device(params, &self.ctx)
    }

    fn plan(triangles: u32, plan: &Plan) -> (Capacities, u32) {
        (Capacities::for_build(triangles, plan), plan.levels(triangles))
    }

    /// Memory a build of up to `triangles` triangles over `vertices` vertices needs.
    pub fn memory_requirements(&self, triangles: u32, vertices: u32, params: &BuildParams) -> MemoryRequirements {
        let plan = self.plan_for(params);
        let (cap, _) = Self::plan(triangles, &plan);
        Self::requirements_for(triangles, vertices, &plan, &cap)
    }

    /// Every buffer `create_with` allocates, in its order.
    fn requirements_for(triangles: u32, vertices: u32, plan: &Plan, cap: &Capacities) -> MemoryRequirements {
        let mut buffers =
            vec![("kd vertices (packed)", vertices as u64 * 12), ("kd indices (packed)", triangles as u64 * 12)];
        buffers.extend(Buffers::sizes(triangles, cap, plan.bins));
        buffers.push(("kd build status", std::mem::size_of::<BuildState>() as u64));
        MemoryRequirements { total_bytes: buffers.iter().map(|b| b.1).sum(), buffers }
    }

    /// Allocates everything builds of up to `triangles` triangles over `vertices` vertices need.
    ///
    /// # Errors
    /// `Error::Invalid` for zero triangles or vertices; `Error::TooLarge` above the triangle limit or
    /// when a buffer would exceed maxStorageBufferRange (before anything is allocated);
    /// `Error::OutOfMemory` / `Error::Vulkan` if allocation fails.
    pub fn create_outputs(&self, triangles: u32, vertices: u32, params: &BuildParams) -> Result<BuildOutputs> {
        params.validate()?;
        self.create_with(triangles, vertices, &self.plan_for(params), None)
    }

    /// The same for a build with `plan` (a bench configuration's: `bench::BenchConfig::plan`, for
    /// measurement, as `animate --config` does) in place of the device's tuning.
    ///
    /// # Errors
    /// As `create_outputs`.
    pub fn create_outputs_planned(&self, triangles: u32, vertices: u32, plan: &Plan) -> Result<BuildOutputs> {
        plan.params.validate()?;
        self.create_with(triangles, vertices, plan, None)
    }

    /// The same outputs with doubled capacities (after `status().overflow`).
    ///
    /// # Errors
    /// As `create_outputs`.
    pub fn grown(&self, old: &BuildOutputs) -> Result<BuildOutputs> {
        let c = old.cap;
        let g = |x: u32| x.saturating_mul(2);
        let cap = Capacities {
            refs: g(c.refs),
            level_nodes: g(c.level_nodes),
            nodes: g(c.nodes),
            leaf_refs: g(c.leaf_refs),
            subtrees: g(c.subtrees),
            levels: c.levels,
            // (every bin pass again, as after `all_levels`)
            bin_levels: old.plan.levels(old.max_triangles),
            used: c.used,
            // (and no bounds, as after `all_levels`)
            bounds: None,
        };
        self.create_with(old.max_triangles, old.max_vertices, &old.plan, Some(cap))
    }

    /// The same outputs for builds whose node scan runs in three passes instead of by look-back
    /// (after `status().scan_stalled`: the device gives no forward progress between workgroups).
    ///
    /// # Errors
    /// As `create_outputs`.
    pub fn without_lookback(&self, old: &BuildOutputs) -> Result<BuildOutputs> {
        let mut plan = old.plan;
        plan.tuning.lookback_nodes = false;
        self.create_with(old.max_triangles, old.max_vertices, &plan, Some(old.cap))
    }

    fn create_with(&self, triangles: u32, vertices: u32, plan: &Plan, cap: Option<Capacities>) -> Result<BuildOutputs> {
        if triangles == 0 || vertices == 0 {
            return Err(Error::Invalid("outputs for zero triangles or vertices".into()));
        }
        if triangles as usize > crate::scene::MAX_TRIANGLES {
            return Err(Error::TooLarge(format!(
                "{triangles} triangles exceed the limit of {}",
                crate::scene::MAX_TRIANGLES
            )));
        }
        let ctx = &self.ctx;
        let (c0, levels) = Self::plan(triangles, plan);
        let cap = cap.unwrap_or(c0);
        let addressed = check_limits(ctx, triangles, &cap, plan.bins)?;
        let need = Self::requirements_for(triangles, vertices, plan, &cap).total_bytes;
        ctx.check_memory(&format!("build outputs for {triangles} triangles"), need)?;
        Ok(BuildOutputs {
            max_triangles: triangles,
            max_vertices: vertices,
            cap,
            levels,
            plan: *plan,
            verts: Buffer::new(ctx, "kd vertices (packed)", vertices as u64 * 12, BufferUsage::Storage)?,
            indices: Buffer::new(ctx, "kd indices (packed)", triangles as u64 * 12, BufferUsage::Storage)?,
            b: Buffers::new(ctx, triangles, &cap, plan.bins, addressed)?,
            addressed,
            status: Buffer::new(
                ctx,
                "kd build status",
                std::mem::size_of::<BuildState>() as u64,
                BufferUsage::Readback,
            )?,
            ts: Timestamps::new(ctx, timestamp_count(levels, plan.tuning.phase_timestamps))?,
            last: None,
            continued: None,
        })
    }

    /// Records a whole build into the engine's command buffer `cmd` (recording state). Only records:
    /// no submit, no wait, no host readback. See the module notes for the synchronization contract.
    ///
    /// # Errors
    /// Checked before anything is recorded: `Error::Invalid` for zero triangles, misaligned offsets
    /// or strides, or too few vertices for non-indexed geometry; `Error::TooLarge` when the inputs
    /// exceed what `out` was created for. Out-of-range indices and non-finite vertices are found on
    /// the GPU and reported by `BuildOutputs::status` (`bad_input`).
    ///
    /// # Safety
    /// * `cmd` is a valid command buffer of the builder's device, in the recording state, and no
    ///   other thread records into it or its pool during the call;
    /// * the buffers in `inputs` are valid, have STORAGE_BUFFER usage, hold at least what `inputs`
    ///   describes, and stay alive until the command buffer has finished executing;
    /// * `out` is not used by any other submission until this one has completed (the engine's
    ///   fence): a `BuildOutputs` whose build is in flight must not be shared, read or recorded
    ///   into again. The `&mut` keeps two recordings apart; the GPU side is the engine's to order.
    pub unsafe fn record_build(
        &self,
        cmd: vk::CommandBuffer,
        inputs: &BuildInputs,
        out: &mut BuildOutputs,
    ) -> Result<()> {
        let v = &inputs.vertices;
        if inputs.triangles == 0 {
            return Err(Error::Invalid("a build needs at least one triangle".into()));
        }
        if inputs.triangles > out.max_triangles || v.count > out.max_vertices {
            return Err(Error::TooLarge(format!(
                "{} triangles / {} vertices exceed the outputs' {} / {} (create larger outputs)",
                inputs.triangles, v.count, out.max_triangles, out.max_vertices
            )));
        }
        if inputs.indices.is_none() && (inputs.triangles as u64) * 3 > v.count as u64 {
            return Err(Error::Invalid(format!(
                "non-indexed: {} triangles need {} vertices, have {}",
                inputs.triangles,
                inputs.triangles * 3,
                v.count
            )));
        }
        let idx_off = inputs.indices.map_or(0, |i| i.offset);
        if !v.offset.is_multiple_of(4) || !v.stride.is_multiple_of(4) || v.stride < 12 || !idx_off.is_multiple_of(4) {
            return Err(Error::Invalid(format!(
                "vertex offset {} / stride {} / index offset {idx_off} must be multiples of 4 (stride >= 12)",
                v.offset, v.stride
            )));
        }
        let ctx = &self.ctx;
        let c = unsafe { Cmd::from_raw(cmd) };
        ctx.compute_and_transfer_to_compute_and_transfer(c);
        let gp = GatherPush {
            vertex_count: v.count,
            tri_count: inputs.triangles,
            vertex_offset: (v.offset / 4) as u32,
            vertex_stride: (v.stride / 4) as u32,
            index_offset: (idx_off / 4) as u32,
            indexed: inputs.indices.is_some() as u32,
            pad: [0; 2],
        };
        let src_idx = inputs.indices.map_or(v.buffer, |i| i.buffer);
        // SAFETY: the caller's buffers, by this function's contract; ours live in `out`
        unsafe { self.k.gather.bind_raw(c, &[v.buffer, src_idx, out.verts.raw(), out.indices.raw()], &gp) };
        self.k.gather.dispatch_1d(c, v.count.max(inputs.triangles) as u64);
        ctx.compute_to_compute(c);
        let input =
            BuildInput { verts: &out.verts, indices: &out.indices, vertex_count: v.count, tri_count: inputs.triangles };
        let k = if out.addressed { self.k.addressed(ctx)? } else { &self.k };
        record(ctx, k, c, &input, &out.b, &out.cap, &out.plan, out.levels, 0, &out.ts)?;
        Self::copy_status(ctx, c, out);
        (out.last, out.continued) = (Some((v.count, inputs.triangles)), None);
        Ok(())
    }

    /// Records into `cmd` the rest of the last build recorded into `out`, after its `status`
    /// said `levels_short` (and nothing else): the levels from the one it paused before, each
    /// with its bin pass (`CONTINUE_LEVELS` of them at least, and as far as the build recorded),
    /// then the subtree pass and the header, from the state and buffers it left in `out` (the
    /// geometry it gathered: no input is read). The tree a build of every level gives, without
    /// its first levels built again. `status` then tells as after a build (`levels_short` again
    /// where the tree goes deeper still: continue again); `times` gives the continuation's total.
    ///
    /// # Errors
    /// `Error::Invalid` where no build was recorded into `out`, or the last one did not pause
    /// (its status is not `levels_short` alone).
    ///
    /// # Safety
    /// * `cmd` is a valid command buffer of the builder's device, in the recording state, and no
    ///   other thread records into it or its pool during the call;
    /// * the submission of the build it continues has completed, and `out` is not used by any
    ///   other submission until this one has (as for `record_build`).
    pub unsafe fn record_continuation(&self, cmd: vk::CommandBuffer, out: &mut BuildOutputs) -> Result<()> {
        let ctx = &self.ctx;
        let Some((vertex_count, tri_count)) = out.last else {
            return Err(Error::Invalid("no build was recorded into these outputs to continue".into()));
        };
        let st = out.state(ctx)?;
        let Some(rest) = paused_rest(&st, &out.plan, &out.cap, out.levels, out.plan.levels(tri_count)) else {
            return Err(Error::Invalid(format!(
                "the last build did not pause (overflow flags {:#x}, {} nodes for level {})",
                st.overflow, st.paused_nodes, st.depth
            )));
        };
        // SAFETY: a valid command buffer of this device in the recording state, by the contract
        let c = unsafe { Cmd::from_raw(cmd) };
        ctx.compute_and_transfer_to_compute_and_transfer(c);
        let input = BuildInput { verts: &out.verts, indices: &out.indices, vertex_count, tri_count };
        let k = if out.addressed { self.k.addressed(ctx)? } else { &self.k };
        record(ctx, k, c, &input, &out.b, &rest.cap, &rest.plan, rest.levels, rest.from, &out.ts)?;
        Self::copy_status(ctx, c, out);
        out.continued = Some(rest.levels);
        Ok(())
    }

    /// The build state into the host-visible status buffer, after the build's passes.
    fn copy_status(ctx: &Context, c: Cmd, out: &BuildOutputs) {
        ctx.compute_to_transfer(c);
        ctx.cmd_copy(c, &out.b.state, &out.status, std::mem::size_of::<BuildState>() as u64);
        ctx.transfer_to_host(c);
    }
}
