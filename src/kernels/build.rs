//! The GPU kd-tree builder: level by level, parallel over references, the whole build in one
//! submission with no CPU wait between levels. Per level (see the .comp files for each pass):
//!
//! 1. `bin`      per reference: bin counts of large nodes (shared-memory atomics, one flush per group)
//! 2. `split`    per node: SAH over all three axes (binned for large nodes, exact for small), or a leaf
//! 3. `classify` per reference: left / right / both flags, fused into pass 1 of their scan
//! 4. the rest of the reference scan; node counts (fused into pass 1 of the node scan); node scan
//!    (with `GpuBuildParams::lookback_refs` / `lookback_nodes` a scan is one dispatch: decoupled
//!    look-back, scan_lb.glsl)
//! 5. `emit`     per node: final tree node, next level's child records (BFS order), and, in the
//!    same step (no barrier between them: both read only the scans),
//! 6. `scatter`  per reference: next level's references or the output leaf references
//! 7. `level_end` one thread: counters, capacity checks, next level's indirect-dispatch arguments
//!
//! With the subtree pass (`GpuBuildParams::subtree_pass`: scenes of `BUILD_SUBTREE_AUTO_TRIS`
//! triangles or more by default), a node of at most `BUILD_SUBTREE_MAX` references is a leaf for
//! the levels and goes on the subtree list; after the last level, `build_subtree` builds each one's
//! whole subtree in one workgroup (count, scan, write: deterministic placement after the levels'
//! nodes and leaf references).
//!
//! Counts never leave the GPU: every per-level dispatch is `vkCmdDispatchIndirect` from arguments the
//! previous level wrote, so a level with no work costs a few empty dispatches. Buffers are sized ahead
//! from the triangle count; on overflow the GPU stops writing and flags it, and `build` re-runs with
//! larger buffers. Degenerate (zero-area) triangles are dropped before level 0.
//!
//! Entry: vertex and index buffers readable by compute shaders. Exit: `tree` (header + nodes) and
//! `leaf_refs` written and visible to compute reads (the ray cast binds them directly).
use super::Kernels;
use crate::gpu_types::*;
use crate::kdtree::{default_max_depth, KdTree, SahCosts};
use crate::scene::{Aabb, Mesh};
use crate::vk::{Buffer, BufferUsage, Cmd, Context, Kernel, Timestamps};
use crate::{Error, Result};

/// Capacities of one build's buffers, in elements.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capacities {
    /// Leaf references.
    pub refs: u32,
    /// Active nodes of the current level.
    pub level_nodes: u32,
    /// Nodes.
    pub nodes: u32,
    /// Leaf references.
    pub leaf_refs: u32,
    /// Subtree roots (nodes the subtree pass finishes).
    pub subtrees: u32,
}

impl Capacities {
    /// Initial capacities for a build of `n` triangles with `p` (the subtree list only when the
    /// subtree pass is on).
    pub fn for_build(n: u32, p: &GpuBuildParams) -> Capacities {
        let c = Self::for_triangles(n);
        Capacities { subtrees: if p.subtree_pass(n) { c.subtrees } else { 0 }, ..c }
    }
    /// Initial capacities for `n` triangles (measured on the shared scenes).
    pub fn for_triangles(n: u32) -> Capacities {
        // measured on the shared scenes: up to ~6 references and ~8 nodes per triangle
        let refs = n.saturating_mul(7).saturating_add(4096);
        // a subtree root holds 2 to 64 refs; on the shared scenes there are fewer than refs / 20
        Capacities { refs, level_nodes: (refs / 6).max(4096), nodes: n.saturating_mul(10).saturating_add(4096), leaf_refs: refs, subtrees: refs / 16 + 1024 }
    }
    pub(crate) fn large(&self) -> u32 {
        self.refs / (BUILD_SMALL + 1) + 2
    }
}

/// Builder knobs (the CPU builder's constants by default).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GpuBuildParams {
    /// SAH cost constants.
    pub costs: SahCosts,
    /// Maximum depth.
    pub max_depth: Option<u32>,
    /// nodes with at most this many references become leaves
    pub max_leaf_refs: u32,
    /// bins per axis for large nodes: 16, 32, 64 or 128
    pub bins: u32,
    /// empty-space cut candidates at the exact bounds of a large node's references
    pub empty_cut: bool,
    /// leaf where no split pays (pbrt's bad refines); off: split down to the depth cap
    pub sah_termination: bool,
    /// nodes of at most this many references are split by one thread each instead of a workgroup
    /// (the small-node path; 0 sends every node to the workgroup kernel; clamped to `BUILD_TINY_MAX`)
    pub tiny_refs: u32,
    /// nodes of more than `tiny_refs` and at most this many references are split by the mid
    /// workgroup kernel (6 KiB of shared memory) instead of the 28 KiB one (clamped to `BUILD_MID_MAX`)
    pub mid_refs: u32,
    /// threads per workgroup of the group split kernel (nodes above `mid_refs` references and the
    /// binned ones): one of `BUILD_SPLIT_WGS` (128, 256, 512); on a device whose workgroups hold
    /// fewer threads, the largest that fits. The tree does not depend on it.
    pub split_wg: u32,
    /// threads per workgroup of the mid split kernel: one of `BUILD_MID_WGS` (64, 128, 256)
    pub mid_wg: u32,
    /// threads per workgroup of the subtree pass (one workgroup per subtree root): one of
    /// `BUILD_SUBTREE_WGS` (32, 64, 128)
    pub subtree_wg: u32,
    /// no bin-pass groups on levels without large nodes (indirect arguments of zero groups)
    pub skip_zero_work: bool,
    /// the level's reference scan (with the classification) in one dispatch by decoupled
    /// look-back (scan_lb.glsl) instead of three: 2 dispatches and barriers fewer per level. Relies
    /// on workgroups that have started making progress; a scan that waits too long is flagged and
    /// the build re-runs with the 3-pass scans.
    pub lookback_refs: bool,
    /// the same for the level's node scan (with the node counts)
    pub lookback_nodes: bool,
    /// Test only: every look-back wait fails after a few reads, as on a device without forward
    /// progress between workgroups (the build must flag it and re-run with the 3-pass scans).
    #[doc(hidden)]
    pub test_scan_stall: bool,
    /// the subtree pass for every scene: nodes of at most `BUILD_SUBTREE_MAX` references get
    /// their whole subtree built by one workgroup after the levels (otherwise they stay in the
    /// level-by-level build)
    pub subtrees: bool,
    /// the subtree pass for scenes of at least `BUILD_SUBTREE_AUTO_TRIS` triangles (on by
    /// default: on the H100 it paid on the dragon and the 4M-triangle terrain and cost time on
    /// sponza and the 203k-triangle dragon, BENCHMARKS.md)
    pub auto_subtrees: bool,
    /// the subtree pass builds each subtree once: the counting pass keeps what it built (in the
    /// levels' reference buffers, free by then) and the write pass copies it, building again only
    /// a subtree that did not fit (more than 256 nodes or 512 references, or the scratch full).
    /// On by default: -0.47 ms on the dragon on the H100, the same tree (84ba711, BENCHMARKS.md)
    pub subtree_once: bool,
    /// Test only: `subtree_once` keeps every other subtree, so the write pass both copies and
    /// builds again.
    #[doc(hidden)]
    pub test_subtree_rebuild: bool,
}

impl Default for GpuBuildParams {
    fn default() -> Self {
        GpuBuildParams { costs: SahCosts::default(), max_depth: None, max_leaf_refs: 1, bins: 64, empty_cut: true, sah_termination: true, tiny_refs: BUILD_TINY_DEFAULT, mid_refs: BUILD_MID_DEFAULT, split_wg: BUILD_SPLIT_WG_DEFAULT, mid_wg: BUILD_MID_WG_DEFAULT, subtree_wg: BUILD_SUBTREE_WG_DEFAULT, skip_zero_work: true, subtrees: false, auto_subtrees: true, subtree_once: true, test_subtree_rebuild: false, lookback_refs: false, lookback_nodes: true, test_scan_stall: false }
    }
}

impl GpuBuildParams {
    /// Named presets: `fast` (16 bins), `balanced` (the default: 64 bins) and `quality` (128 bins).
    /// (64 bins is the default because 32 left the full dragon 13% above the CPU reference's SAH.)
    pub fn preset(name: &str) -> Option<GpuBuildParams> {
        let d = GpuBuildParams::default();
        match name {
            "fast" => Some(GpuBuildParams { bins: 16, ..d }),
            "balanced" => Some(d),
            "quality" => Some(GpuBuildParams { bins: 128, ..d }),
            _ => None,
        }
    }
    /// Levels a build of `n` triangles runs: the depth cap (pbrt's 8 + 1.3 log2 n unless set) + 1.
    pub(crate) fn levels(&self, n: u32) -> u32 {
        self.max_depth.unwrap_or_else(|| default_max_depth(n as usize)).min(crate::kdtree::MAX_DEPTH_LIMIT) + 1
    }
    fn variant(&self) -> usize {
        match self.bins {
            16 => 0,
            64 => 2,
            128 => 3,
            _ => 1,
        }
    }
    /// Whether a build of `n` triangles runs the subtree pass (`subtrees`, `auto_subtrees`).
    pub fn subtree_pass(&self, n: u32) -> bool {
        self.subtrees || (self.auto_subtrees && n >= BUILD_SUBTREE_AUTO_TRIS)
    }
    fn flags(&self, n: u32) -> u32 {
        (if self.empty_cut { 0 } else { BUILD_FLAG_NO_EMPTY_CUT }) | (if self.sah_termination { 0 } else { BUILD_FLAG_NO_TERMINATION })
            | (if self.skip_zero_work { 0 } else { BUILD_FLAG_NO_ZERO_SKIP })
            | (if self.subtree_pass(n) { 0 } else { BUILD_FLAG_NO_SUBTREE })
            | (if self.test_scan_stall { BUILD_FLAG_TEST_STALL } else { 0 })
            | (if self.lookback_refs { BUILD_FLAG_LB_REFS } else { 0 })
            | (if self.test_subtree_rebuild { BUILD_FLAG_TEST_REBUILD } else { 0 })
    }
}

/// GPU ms of each build phase, summed over levels (flattened into the JSON of `stats` and `bench`).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct PhaseMs {
    /// Bounds, zero-area test and compaction.
    pub bounds_ms: f64,
    /// Binning of large nodes' references.
    pub bin_ms: f64,
    /// Split selection (binned SAH for large nodes, exact sweep for small ones).
    pub split_ms: f64,
    /// Classification of references (with pass 1 of their scan).
    pub classify_ms: f64,
    /// The rest of the prefix sums, and node counts.
    pub scan_ms: f64,
    /// Emit and scatter.
    pub scatter_ms: f64,
    /// The subtree pass after the levels (both builds of every small subtree, their scan) and the
    /// header.
    pub subtree_ms: f64,
}

impl PhaseMs {
    fn to_array(self) -> [f64; 7] {
        [self.bounds_ms, self.bin_ms, self.split_ms, self.classify_ms, self.scan_ms, self.scatter_ms, self.subtree_ms]
    }
    fn from_array(a: [f64; 7]) -> PhaseMs {
        PhaseMs { bounds_ms: a[0], bin_ms: a[1], split_ms: a[2], classify_ms: a[3], scan_ms: a[4], scatter_ms: a[5], subtree_ms: a[6] }
    }
    /// The per-phase medians of several builds (zero for none).
    pub fn median(all: &[PhaseMs]) -> PhaseMs {
        PhaseMs::from_array(std::array::from_fn(|i| crate::bench::median(&mut all.iter().map(|p| p.to_array()[i]).collect::<Vec<_>>())))
    }
}

/// GPU time of each phase, summed over levels, and per level, in ms.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct PhaseTimes {
    /// Per-phase sums.
    #[serde(flatten)]
    pub phases: PhaseMs,
    /// Total GPU ms.
    pub total_ms: f64,
    /// per level with nodes: (bin, split, classify, scan, scatter) ms
    pub levels: Vec<[f64; 5]>,
    /// Levels recorded (the deepest possible, `max_depth + 1`); those past the last with nodes
    /// run empty indirect dispatches.
    pub recorded_levels: u32,
}

/// The result of a GPU build, still on the GPU.
pub struct GpuTree {
    /// header + nodes, the layout the ray cast binds
    pub tree: Buffer,
    /// Leaf references.
    pub leaf_refs: Buffer,
    /// Nodes in the tree.
    pub node_count: u32,
    /// Number of references.
    pub ref_count: u32,
    /// Depth of the deepest level.
    pub depth: u32,
    /// Triangles left after dropping zero-area ones.
    pub valid_tris: u32,
    /// Per-phase GPU times.
    pub times: PhaseTimes,
    /// per level with work: nodes, refs, leaves (and subtree roots), large (binned) nodes, other
    /// nodes split by the group kernel, nodes split by the mid kernel, subtree roots
    pub level_stats: Vec<[u32; 7]>,
    /// bytes of all buffers the build allocated (its peak GPU memory)
    pub peak_bytes: u64,
    /// how many times the build re-ran after an overflow
    pub retries: u32,
    /// the capacities of the run that succeeded
    pub capacities: Capacities,
    /// tiles the look-back scans ran over all levels (0: the 3-pass scans ran)
    pub lookback_tiles: u32,
    /// the workgroup sizes the build ran with (after any fall-back to the device's limit): group
    /// split, mid split, subtree pass (0: no subtree pass)
    pub workgroup_sizes: [u32; 3],
    /// with `subtree_once`: nodes of the subtrees the counting pass kept for copying (plus any
    /// that found the scratch full); 0 without it
    pub subtree_scratch_nodes: u32,
}

pub(crate) struct Buffers {
    tri_bounds: Buffer,
    pub(crate) state: Buffer,
    ref_tri: [Buffer; 2],
    ref_node: [Buffer; 2],
    level: [Buffer; 2],
    bins: Buffer,
    scan_refs: Buffer,
    scan_nodes: Buffer,
    block_sums: Buffer,
    pub(crate) tree: Buffer,
    pub(crate) leaf_refs: Buffer,
    group_list: Buffer,
    subtree_roots: Buffer,
    scan_tiles: Buffer,
    pub(crate) bytes: u64,
}

impl Buffers {
    /// Name and bytes of every buffer a build of `n` triangles with capacities `cap` allocates, in
    /// the order `new` creates them (`KdBuilder::memory_requirements` reports the same list).
    pub(crate) fn sizes(n: u32, cap: &Capacities, bins: u32) -> [(&'static str, u64); 17] {
        let scan_len = cap.refs.max(n) as u64 + 1;
        let blocks = scan_len.max(cap.level_nodes as u64 + 1) / 1024 + 2;
        let (refs, nodes) = (cap.refs as u64, cap.level_nodes as u64);
        [
            ("build tri bounds", n as u64 * 32),
            ("build state", std::mem::size_of::<BuildState>() as u64),
            ("build refs tri A", refs * 4),
            ("build refs tri B", refs * 4),
            ("build refs node A", refs * 4),
            ("build refs node B", refs * 4),
            ("build level A", nodes * std::mem::size_of::<BuildNode>() as u64),
            ("build level B", nodes * std::mem::size_of::<BuildNode>() as u64),
            ("build bins", cap.large() as u64 * bin_stride(bins) as u64 * 4),
            ("build scan refs", scan_len * 8),
            ("build scan nodes", (nodes + 1) * 16),
            ("build block sums", blocks * 16),
            ("kd tree (gpu)", 48 + cap.nodes as u64 * 8),
            ("kd leaf refs (gpu)", cap.leaf_refs as u64 * 4),
            ("build group and mid lists", nodes * 8),
            ("build subtree roots", cap.subtrees.max(1) as u64 * std::mem::size_of::<BuildNode>() as u64),
            // look-back scan tiles (48 bytes each, glsl ScanTile): one per 1024 refs or nodes
            ("build scan tiles", blocks * 48),
        ]
    }

    pub(crate) fn new(ctx: &Context, n: u32, cap: &Capacities, bins: u32) -> Result<Buffers> {
        let sizes = Self::sizes(n, cap, bins);
        let mut bytes = 0u64;
        let mut mk = |i: usize| -> Result<Buffer> {
            let b = Buffer::new(ctx, sizes[i].0, sizes[i].1, BufferUsage::Storage)?;
            bytes += b.size;
            Ok(b)
        };
        Ok(Buffers {
            tri_bounds: mk(0)?,
            state: mk(1)?,
            ref_tri: [mk(2)?, mk(3)?],
            ref_node: [mk(4)?, mk(5)?],
            level: [mk(6)?, mk(7)?],
            bins: mk(8)?,
            scan_refs: mk(9)?,
            scan_nodes: mk(10)?,
            block_sums: mk(11)?,
            tree: mk(12)?,
            leaf_refs: mk(13)?,
            group_list: mk(14)?,
            subtree_roots: mk(15)?,
            scan_tiles: mk(16)?,
            bytes,
        })
    }
}

/// The builder's pipelines.
pub struct BuildKernels {
    pub(crate) gather: Kernel,
    prep: Kernel,
    compact: Kernel,
    level_init: Kernel,
    /// per bins variant: 16, 32, 64, 128
    bin: [Kernel; 4],
    /// per bins variant, at each of `BUILD_SPLIT_WGS` threads (made on first use)
    split: [SizedKernel; 4],
    split_tiny: Kernel,
    /// at each of `BUILD_MID_WGS` threads (made on first use)
    split_mid: SizedKernel,
    /// classification fused into pass 1 of the reference scan
    classify: Kernel,
    /// node counts fused into pass 1 of the node scan
    node_counts: Kernel,
    /// the whole reference scan (classification fused) in one look-back pass
    classify_lb: Kernel,
    /// the whole node scan (node counts fused) in one look-back pass
    node_counts_lb: Kernel,
    emit: Kernel,
    scatter: Kernel,
    level_end: Kernel,
    /// at each of `BUILD_SUBTREE_WGS` threads (made on first use), as `subtree_write`
    subtree_count: SizedKernel,
    subtree_end: Kernel,
    subtree_write: SizedKernel,
    /// `subtree_once`'s two passes: count and keep, copy (or build again)
    subtree_count_once: SizedKernel,
    subtree_copy: SizedKernel,
    finish: Kernel,
    scan2: [Kernel; 3],
    scan4: [Kernel; 3],
}

const BINDINGS: u32 = 19;

/// A kernel whose workgroup size is specialization constant 0 (`local_size_x_id = 0`), one
/// pipeline per size in `sizes`, each made on first use.
struct SizedKernel {
    name: &'static str,
    spv: &'static [u8],
    sizes: &'static [u32],
    made: [std::sync::OnceLock<Kernel>; 3],
}

impl SizedKernel {
    fn new(name: &'static str, spv: &'static [u8], sizes: &'static [u32; 3]) -> SizedKernel {
        SizedKernel { name, spv, sizes, made: Default::default() }
    }
    /// The pipeline of `wg` threads (`what` names the knob in the error for a size not in
    /// `sizes`); above the device's workgroup limit, the largest size that fits (the smallest
    /// always does: Vulkan promises 128 threads).
    fn get(&self, ctx: &Context, wg: u32, what: &str) -> Result<&Kernel> {
        let Some(i) = self.sizes.iter().position(|&w| w == wg) else {
            return Err(Error::Invalid(format!("{what} {wg} is not one of {:?}", self.sizes)));
        };
        let i = (0..=i).rev().find(|&i| self.sizes[i] <= ctx.max_workgroup_invocations()).unwrap_or(0);
        let cell = &self.made[i];
        if cell.get().is_none() {
            let wg = self.sizes[i];
            let k = Kernel::specialized(ctx, self.name, self.spv, BINDINGS, std::mem::size_of::<BuildPush>() as u32, wg, &[(0, wg)])?;
            let _ = cell.set(k);
        }
        Ok(cell.get().expect("set above"))
    }
}

impl BuildKernels {
    /// Creates the builder's pipelines.
    pub fn new(ctx: &Context) -> Result<BuildKernels> {
        let p = std::mem::size_of::<BuildPush>() as u32;
        let k = |name: &'static str, spv: &[u8], local: u32| Kernel::new(ctx, name, spv, BINDINGS, p, local);
        macro_rules! spv {
            ($n:literal) => {
                include_bytes!(concat!(env!("OUT_DIR"), "/", $n, ".spv"))
            };
        }
        Ok(BuildKernels {
            gather: Kernel::new(ctx, "build_gather", spv!("build_gather"), 4, 32, 256)?,
            prep: k("build_prep", spv!("build_prep"), 256)?,
            compact: k("build_compact", spv!("build_compact"), 256)?,
            level_init: k("build_level_init", spv!("build_level_init"), 1)?,
            bin: [
                k("build_bin_b16", spv!("build_bin_b16"), 256)?,
                k("build_bin", spv!("build_bin"), 256)?,
                k("build_bin_b64", spv!("build_bin_b64"), 256)?,
                k("build_bin_b128", spv!("build_bin_b128"), 256)?,
            ],
            split: [
                SizedKernel::new("build_split_b16", spv!("build_split_b16"), &BUILD_SPLIT_WGS),
                SizedKernel::new("build_split", spv!("build_split"), &BUILD_SPLIT_WGS),
                SizedKernel::new("build_split_b64", spv!("build_split_b64"), &BUILD_SPLIT_WGS),
                SizedKernel::new("build_split_b128", spv!("build_split_b128"), &BUILD_SPLIT_WGS),
            ],
            split_tiny: k("build_split_tiny", spv!("build_split_tiny"), 64)?,
            split_mid: SizedKernel::new("build_split_mid", spv!("build_split_mid"), &BUILD_MID_WGS),
            classify: k("scan2_p1_classify", spv!("scan2_p1_classify"), 256)?,
            node_counts: k("scan4_p1_counts", spv!("scan4_p1_counts"), 256)?,
            classify_lb: k("scan2_lb_classify", spv!("scan2_lb_classify"), 256)?,
            node_counts_lb: k("scan4_lb_counts", spv!("scan4_lb_counts"), 256)?,
            emit: k("build_emit", spv!("build_emit"), 64)?,
            scatter: k("build_scatter", spv!("build_scatter"), 256)?,
            level_end: k("build_level_end", spv!("build_level_end"), 1)?,
            subtree_count: SizedKernel::new("build_subtree_count", spv!("build_subtree_count"), &BUILD_SUBTREE_WGS),
            subtree_end: k("build_subtree_end", spv!("build_subtree_end"), 1)?,
            subtree_write: SizedKernel::new("build_subtree_write", spv!("build_subtree_write"), &BUILD_SUBTREE_WGS),
            subtree_count_once: SizedKernel::new("build_subtree_count_once", spv!("build_subtree_count_once"), &BUILD_SUBTREE_WGS),
            subtree_copy: SizedKernel::new("build_subtree_copy", spv!("build_subtree_copy"), &BUILD_SUBTREE_WGS),
            finish: k("build_finish", spv!("build_finish"), 1)?,
            scan2: [k("scan2_p1", spv!("scan2_p1"), 256)?, k("scan2_p2", spv!("scan2_p2"), 256)?, k("scan2_p3", spv!("scan2_p3"), 256)?],
            scan4: [k("scan4_p1", spv!("scan4_p1"), 256)?, k("scan4_p2", spv!("scan4_p2"), 256)?, k("scan4_p3", spv!("scan4_p3"), 256)?],
        })
    }
}

/// The pipelines of the kernels whose variant or workgroup size `GpuBuildParams` chooses.
pub(crate) struct SizedPipelines<'a> {
    split: &'a Kernel,
    split_mid: &'a Kernel,
    /// the subtree pass's count and write passes (None: a build without the pass)
    subtree: Option<(&'a Kernel, &'a Kernel)>,
}

impl SizedPipelines<'_> {
    /// The workgroup sizes a build runs with: group split, mid split, subtree pass (0: none).
    pub(crate) fn sizes(&self) -> [u32; 3] {
        [self.split.local_size, self.split_mid.local_size, self.subtree.map_or(0, |(c, _)| c.local_size)]
    }
}

impl BuildKernels {
    /// The pipelines `params` choose for a build of `n` triangles (bins variant, `split_wg`,
    /// `mid_wg`, and with the subtree pass `subtree_wg` and `subtree_once`).
    pub(crate) fn sized(&self, ctx: &Context, params: &GpuBuildParams, n: u32) -> Result<SizedPipelines<'_>> {
        let subtree = if params.subtree_pass(n) {
            let (count, write) = if params.subtree_once { (&self.subtree_count_once, &self.subtree_copy) } else { (&self.subtree_count, &self.subtree_write) };
            Some((count.get(ctx, params.subtree_wg, "subtree_wg")?, write.get(ctx, params.subtree_wg, "subtree_wg")?))
        } else {
            None
        };
        Ok(SizedPipelines { split: self.split[params.variant()].get(ctx, params.split_wg, "split_wg")?, split_mid: self.split_mid.get(ctx, params.mid_wg, "mid_wg")?, subtree })
    }
}

/// Input geometry on the GPU: xyz f32 vertices and u32 triangle indices.
pub struct BuildInput<'a> {
    /// Vertex positions (xyz f32).
    pub verts: &'a Buffer,
    /// Triangle indices.
    pub indices: &'a Buffer,
    /// Number of vertices.
    pub vertex_count: u32,
    /// Triangles in the index buffer.
    pub tri_count: u32,
}

pub(crate) fn initial_state() -> BuildState {
    let mut s: BuildState = bytemuck::Zeroable::zeroed();
    s.root_min = [u32::MAX; 4];
    s
}

/// Timestamps one build of `levels` levels writes: start, after compaction, five per level, end
/// (after the subtree pass and the header).
pub(crate) fn timestamp_count(levels: u32) -> u32 {
    3 + TS_PER_LEVEL * levels
}
const TS_PER_LEVEL: u32 = 5;

/// Records the whole build into `cmd`. `ts` gets `timestamp_count(levels)` timestamps.
#[allow(clippy::too_many_arguments)]
pub(crate) fn record(ctx: &Context, k: &BuildKernels, cmd: Cmd, input: &BuildInput, b: &Buffers, cap: &Capacities, params: &GpuBuildParams, levels: u32, ts: &Timestamps) -> Result<()> {
    let sized = k.sized(ctx, params, input.tri_count)?;
    let (split, split_mid) = (sized.split, sized.split_mid);
    let push = BuildPush {
        tri_count: input.tri_count,
        max_depth: levels - 1,
        n_source: 0,
        max_groups_x: ctx.max_workgroup_count_x(),
        cap_refs: cap.refs,
        cap_level_nodes: cap.level_nodes,
        cap_nodes: cap.nodes,
        cap_leaf_refs: cap.leaf_refs,
        cap_large: cap.large(),
        max_leaf_refs: params.max_leaf_refs,
        cost_traversal: params.costs.traversal as f32,
        cost_intersect: params.costs.intersect as f32,
        empty_bonus: params.costs.empty_bonus as f32,
        flags: params.flags(input.tri_count),
        vertex_count: input.vertex_count,
        tiny_refs: params.tiny_refs.min(BUILD_TINY_MAX),
        cap_subtrees: cap.subtrees,
        mid_refs: params.mid_refs.min(BUILD_MID_MAX),
        pad: [0; 2],
    };
    let set = |cur: usize| -> [&Buffer; BINDINGS as usize] {
        let nx = 1 - cur;
        [
            input.verts,
            input.indices,
            &b.tri_bounds,
            &b.state,
            &b.ref_tri[cur],
            &b.ref_node[cur],
            &b.ref_tri[nx],
            &b.ref_node[nx],
            &b.level[cur],
            &b.level[nx],
            &b.bins,
            &b.scan_refs,
            &b.scan_nodes,
            &b.block_sums,
            &b.tree,
            &b.leaf_refs,
            &b.group_list,
            &b.subtree_roots,
            &b.scan_tiles,
        ]
    };
    let sync = || ctx.compute_to_indirect(cmd);
    let direct = |kern: &Kernel, bufs: &[&Buffer; BINDINGS as usize], p: &BuildPush, threads: u64| {
        kern.bind(cmd, bufs, p);
        kern.dispatch_1d(cmd, threads);
        sync();
    };
    let indirect = |kern: &Kernel, bufs: &[&Buffer; BINDINGS as usize], p: &BuildPush, offset: u64| {
        kern.bind(cmd, bufs, p);
        kern.dispatch_indirect(cmd, &b.state, offset);
        sync();
    };
    ctx.cmd_update(cmd, &b.state, bytemuck::bytes_of(&initial_state()));
    ctx.cmd_fill(cmd, &b.bins, 0);
    if params.lookback_refs || params.lookback_nodes {
        ctx.cmd_fill(cmd, &b.scan_tiles, 0);
    }
    ctx.transfer_to_compute(cmd);
    ts.reset(cmd);
    ts.write(cmd, 0);
    let s0 = set(0);
    let n = input.tri_count as u64;
    direct(&k.prep, &s0, &push, n);
    let p_tri = BuildPush { n_source: 2, ..push };
    direct(&k.scan2[0], &s0, &p_tri, n.div_ceil(1024) * 256);
    direct(&k.scan2[1], &s0, &p_tri, 256);
    direct(&k.scan2[2], &s0, &p_tri, n.div_ceil(1024) * 256);
    direct(&k.compact, &s0, &push, n);
    direct(&k.level_init, &s0, &push, 1);
    ts.write(cmd, 1);
    let p_refs = BuildPush { n_source: 0, ..push };
    let p_nodes = BuildPush { n_source: 1, ..push };
    for level in 0..levels {
        let s = set((level % 2) as usize);
        let t0 = 2 + TS_PER_LEVEL * level;
        indirect(&k.bin[params.variant()], &s, &push, BuildState::DISP_BIN);
        ts.write(cmd, t0);
        // the split kernels decide disjoint sets of nodes (see needs_group / is_mid); each writes
        // only the decision fields (axis, split, bad refines) of its own nodes, which the others
        // load only with a node they skip (the choice of kernel reads none of them), so they run
        // concurrently: one barrier after the last. With the subtree pass and mid_refs at most
        // BUILD_SUBTREE_MAX the mid list is always empty (its nodes are subtree roots): not recorded.
        for (kern, offset) in [(&k.split_tiny, BuildState::DISP_NODES), (split, BuildState::DISP_SPLIT_WG)] {
            kern.bind(cmd, &s, &push);
            kern.dispatch_indirect(cmd, &b.state, offset);
        }
        if !params.subtree_pass(input.tri_count) || params.mid_refs.min(BUILD_MID_MAX) > BUILD_SUBTREE_MAX {
            split_mid.bind(cmd, &s, &push);
            split_mid.dispatch_indirect(cmd, &b.state, BuildState::DISP_SPLIT_MID);
        }
        sync();
        ts.write(cmd, t0 + 1);
        // "classify" is the classification with pass 1 of the reference scan (all of it by
        // look-back), "scan" the rest of the scans
        if params.lookback_refs {
            indirect(&k.classify_lb, &s, &p_refs, BuildState::DISP_REFS_SCAN);
            ts.write(cmd, t0 + 2);
        } else {
            indirect(&k.classify, &s, &p_refs, BuildState::DISP_REFS_SCAN);
            ts.write(cmd, t0 + 2);
            direct(&k.scan2[1], &s, &p_refs, 256);
            indirect(&k.scan2[2], &s, &p_refs, BuildState::DISP_REFS_SCAN);
        }
        if params.lookback_nodes {
            indirect(&k.node_counts_lb, &s, &p_nodes, BuildState::DISP_NODES_SCAN);
        } else {
            indirect(&k.node_counts, &s, &p_nodes, BuildState::DISP_NODES_SCAN);
            direct(&k.scan4[1], &s, &p_nodes, 256);
            indirect(&k.scan4[2], &s, &p_nodes, BuildState::DISP_NODES_SCAN);
        }
        ts.write(cmd, t0 + 3);
        // emit and scatter read the same scans and write disjoint buffers: one barrier for both
        k.emit.bind(cmd, &s, &push);
        k.emit.dispatch_indirect(cmd, &b.state, BuildState::DISP_NODES);
        indirect(&k.scatter, &s, &push, BuildState::DISP_REFS);
        direct(&k.level_end, &s, &push, 1);
        ts.write(cmd, t0 + 4);
    }
    let s = set(0);
    if let Some((subtree_count, subtree_write)) = sized.subtree {
        // the subtree pass: count, place (a scan over the roots), write
        let p_roots = BuildPush { n_source: 3, ..push };
        indirect(subtree_count, &s, &push, BuildState::DISP_SUBTREE);
        indirect(&k.scan2[0], &s, &p_roots, BuildState::DISP_SUBTREE_SCAN);
        direct(&k.scan2[1], &s, &p_roots, 256);
        indirect(&k.scan2[2], &s, &p_roots, BuildState::DISP_SUBTREE_SCAN);
        direct(&k.subtree_end, &s, &push, 1);
        indirect(subtree_write, &s, &push, BuildState::DISP_SUBTREE);
    }
    direct(&k.finish, &s, &push, 1);
    ts.write(cmd, timestamp_count(levels) - 1);
    Ok(())
}

/// Per-phase times from the timestamps `record` wrote.
pub(crate) fn phase_times(t: &[f64], levels: u32, depth: u32) -> PhaseTimes {
    let mut times = PhaseTimes { phases: PhaseMs { bounds_ms: t[1], ..Default::default() }, total_ms: t[timestamp_count(levels) as usize - 1], recorded_levels: levels, ..Default::default() };
    let mut prev = t[1];
    let k = TS_PER_LEVEL as usize;
    for l in 0..levels as usize {
        let b = 2 + k * l;
        let p = [t[b] - prev, t[b + 1] - t[b], t[b + 2] - t[b + 1], t[b + 3] - t[b + 2], t[b + 4] - t[b + 3]];
        prev = t[b + 4];
        times.phases.bin_ms += p[0];
        times.phases.split_ms += p[1];
        times.phases.classify_ms += p[2];
        times.phases.scan_ms += p[3];
        times.phases.scatter_ms += p[4];
        if (l as u32) <= depth {
            times.levels.push(p);
        }
    }
    times.phases.subtree_ms = times.total_ms - prev;
    times
}

/// Checks what the device can hold before any dispatch.
pub(crate) fn check_limits(ctx: &Context, n: u32, cap: &Capacities) -> Result<()> {
    let range = ctx.max_storage_buffer_range();
    let biggest = [("level node records", cap.level_nodes as u64 * std::mem::size_of::<BuildNode>() as u64), ("reference scan", (cap.refs.max(n) as u64 + 1) * 8), ("triangle bounds", n as u64 * 32)];
    for (what, bytes) in biggest {
        if bytes > range {
            return Err(Error::TooLarge(format!(
                "{n} triangles: the GPU build's {what} buffer needs {bytes} bytes, above the device's maxStorageBufferRange of {range} bytes"
            )));
        }
    }
    Ok(())
}

/// Builds a kd-tree on the GPU from geometry already there. Re-runs with larger buffers on overflow.
pub fn build_on_gpu(ctx: &Context, k: &BuildKernels, input: &BuildInput, params: &GpuBuildParams) -> Result<GpuTree> {
    build_with_capacities(ctx, k, input, params, Capacities::for_build(input.tri_count, params))
}

/// `build_on_gpu` starting from capacities `cap` (the overflow tests start small, so that every
/// capacity overflows and the build re-runs larger).
pub fn build_with_capacities(ctx: &Context, k: &BuildKernels, input: &BuildInput, params: &GpuBuildParams, cap: Capacities) -> Result<GpuTree> {
    let n = input.tri_count;
    if n == 0 {
        return Err(Error::Invalid("cannot build a tree over zero triangles".into()));
    }
    if n as usize > crate::scene::MAX_TRIANGLES {
        return Err(Error::TooLarge(format!("{n} triangles exceed the limit of {}", crate::scene::MAX_TRIANGLES)));
    }
    let levels = params.levels(n);
    let mut cap = cap;
    let mut params = *params; // (a stalled look-back scan turns the look-back scans off for the re-run)
    let mut retries = 0;
    loop {
        check_limits(ctx, n, &cap)?;
        let need: u64 = Buffers::sizes(n, &cap, params.bins).iter().map(|b| b.1).sum();
        ctx.check_memory(&format!("the GPU build of {n} triangles ({} buffers)", Buffers::sizes(n, &cap, params.bins).len()), need)?;
        let b = Buffers::new(ctx, n, &cap, params.bins)?;
        let ts = Timestamps::new(ctx, timestamp_count(levels))?;
        ctx.submit("GPU build", |cmd| {
            record(ctx, k, cmd, input, &b, &cap, &params, levels, &ts)
        })?;
        let st: BuildState = ctx.read::<BuildState>(&b.state, 1)?[0];
        if std::env::var("KDTREE_DEBUG_BUILD").is_ok() {
            eprintln!("build state: overflow {} depth {} nodes {} leaf refs {} valid {} cap {cap:?}", st.overflow, st.depth, st.total_nodes, st.leaf_refs, st.valid_tris);
            for (d, l) in st.level_stats.iter().enumerate().take_while(|(_, l)| l[0] > 0) {
                eprintln!("  level {d}: nodes {} refs {} leaves {} large {}", l[0], l[1], l[2], l[3]);
            }
        }
        if st.overflow & BUILD_OVF_BAD_INDEX != 0 {
            return Err(Error::Scene(format!("a triangle index is out of range ({} vertices)", input.vertex_count)));
        }
        if st.overflow & BUILD_OVF_BAD_VERTEX != 0 {
            return Err(Error::Scene("a vertex has a non-finite (NaN or infinite) coordinate".into()));
        }
        if st.overflow & BUILD_OVF_SCAN_STALL != 0 {
            // a look-back scan found a tile that never published (no forward progress between
            // workgroups on this device): the 3-pass scans need none
            params.lookback_refs = false;
            params.lookback_nodes = false;
        }
        if st.overflow != 0 {
            // grow what overflowed and run again
            let grow = |x: u32| x.saturating_mul(2);
            if st.overflow & (BUILD_OVF_REFS | BUILD_OVF_LEAF_REFS) != 0 {
                cap.refs = grow(cap.refs);
                cap.leaf_refs = grow(cap.leaf_refs);
            }
            if st.overflow & BUILD_OVF_LEVEL_NODES != 0 {
                cap.level_nodes = grow(cap.level_nodes);
            }
            if st.overflow & BUILD_OVF_NODES != 0 {
                cap.nodes = grow(cap.nodes);
            }
            if st.overflow & BUILD_OVF_SUBTREES != 0 {
                cap.subtrees = grow(cap.subtrees);
            }
            retries += 1;
            if retries > 8 {
                return Err(Error::TooLarge(format!("GPU build still overflows after {retries} re-runs (capacities {cap:?})")));
            }
            continue;
        }
        let times = phase_times(&ts.read_ms(timestamp_count(levels))?, levels, st.depth);
        let level_stats = st.level_stats.iter().zip(&st.level_lists).take_while(|(s, _)| s[0] > 0).map(|(s, l)| [s[0], s[1], s[2], s[3], l[0], l[1], l[2]]).collect();
        return Ok(GpuTree {
            tree: b.tree,
            leaf_refs: b.leaf_refs,
            node_count: st.total_nodes,
            ref_count: st.leaf_refs,
            depth: st.depth.max(st.subtree_depth),
            valid_tris: st.valid_tris,
            times,
            level_stats,
            peak_bytes: b.bytes,
            retries,
            capacities: cap,
            lookback_tiles: st.scan_ticket,
            subtree_scratch_nodes: st.scratch_nodes,
            workgroup_sizes: k.sized(ctx, &params, n)?.sizes(),
        });
    }
}

/// Builds on the GPU from a host mesh and reads the tree back (for checking, stats, the CLI).
pub fn build_mesh(ctx: &Context, k: &BuildKernels, mesh: &Mesh, params: &GpuBuildParams) -> Result<(KdTree, GpuTree)> {
    build_mesh_with_capacities(ctx, k, mesh, params, Capacities::for_build(mesh.triangle_count() as u32, params))
}

/// `build_mesh` starting from capacities `cap` (see `build_with_capacities`).
pub fn build_mesh_with_capacities(ctx: &Context, k: &BuildKernels, mesh: &Mesh, params: &GpuBuildParams, cap: Capacities) -> Result<(KdTree, GpuTree)> {
    let n = mesh.triangle_count() as u32;
    let mesh_bytes = mesh.positions.len() as u64 * 12 + n as u64 * 12;
    let build_bytes: u64 = Buffers::sizes(n, &cap, params.bins).iter().map(|b| b.1).sum();
    ctx.check_memory(&format!("the GPU build of {n} triangles (mesh and build buffers)"), mesh_bytes + build_bytes)?;
    let verts = Buffer::from_slice(ctx, "vertices", mesh.flat_positions())?;
    let indices = Buffer::from_slice(ctx, "indices", mesh.flat_indices())?;
    let input = BuildInput { verts: &verts, indices: &indices, vertex_count: mesh.positions.len() as u32, tri_count: mesh.triangle_count() as u32 };
    let g = build_with_capacities(ctx, k, &input, params, cap)?;
    let tree = read_tree(ctx, &g)?;
    Ok((tree, g))
}

/// Reads a GPU-built tree back into the host format.
pub fn read_tree(ctx: &Context, g: &GpuTree) -> Result<KdTree> {
    read_tree_buffers(ctx, &g.tree, &g.leaf_refs, g.node_count, g.ref_count, g.valid_tris)
}

/// Reads a tree from its GPU buffers (header + `nodes` nodes, `refs` leaf references).
pub fn read_tree_buffers(ctx: &Context, tree: &Buffer, leaf_refs: &Buffer, nodes: u32, refs: u32, valid_tris: u32) -> Result<KdTree> {
    let bytes = ctx.read_bytes(tree, 48 + nodes as u64 * 8)?;
    let header: KdHeader = bytemuck::pod_read_unaligned(&bytes[..48]);
    let nodes: Vec<KdNode> = bytemuck::pod_collect_to_vec(&bytes[48..]);
    let refs: Vec<u32> = if refs > 0 { ctx.read(leaf_refs, refs as usize)? } else { Vec::new() };
    let bounds = (valid_tris > 0).then(|| Aabb { min: glam::Vec3::from_slice(&header.bmin[..3]), max: glam::Vec3::from_slice(&header.bmax[..3]) });
    let tree = KdTree { bounds, nodes, refs, tri_count: header.tri_count, max_depth: header.max_depth };
    crate::kdtree::check::structure(&tree).map_err(|e| Error::Gpu(format!("the GPU build wrote a malformed tree: {e}")))?;
    Ok(tree)
}

/// Kernels for the tests of each pass against its CPU twin.
impl Kernels {
    /// The GPU builder's pipelines.
    pub fn build(&self) -> &BuildKernels {
        &self.build
    }
}

/// Hooks that run single builder passes on given inputs, so each pass can be tested against its CPU
/// twin (tests/build_kernels.rs). They allocate small buffers and are not for production use.
pub mod passes {
    use super::*;

    /// One level's input for `LevelInput::run`: the active nodes and their references (tri, node).
    pub struct LevelInput<'a> {
        /// The mesh.
        pub mesh: &'a Mesh,
        /// Nodes.
        pub nodes: &'a [BuildNode],
        /// Leaf references.
        pub refs: &'a [(u32, u32)],
        /// index the level's first child gets in the output tree
        pub total_nodes: u32,
        /// Maximum depth.
        pub max_depth: u32,
        /// override of maxComputeWorkGroupCount.x for the indirect dispatches (forces 2-D grids)
        pub max_groups_x: Option<u32>,
        /// `GpuBuildParams::tiny_refs` (0: every node the workgroup split kernel takes)
        pub tiny_refs: u32,
        /// `GpuBuildParams::lookback_refs` and `lookback_nodes`: the one-pass scans (then `LevelOutputs::flags` is empty:
        /// they keep no classification)
        pub lookback: bool,
    }

    fn one_shot<R>(ctx: &Context, f: impl FnOnce(Cmd) -> R) -> Result<R> {
        ctx.submit("build test pass", |cmd| Ok(f(cmd)))
    }

    fn dummy(ctx: &Context) -> Result<Buffer> {
        Buffer::new(ctx, "unused", 16, BufferUsage::Storage)
    }

    fn base_push(ctx: &Context, n: u32) -> BuildPush {
        BuildPush {
            tri_count: n,
            max_depth: 32,
            max_groups_x: ctx.max_workgroup_count_x(),
            cap_refs: u32::MAX,
            cap_level_nodes: u32::MAX,
            cap_nodes: u32::MAX,
            cap_leaf_refs: u32::MAX,
            cap_large: u32::MAX,
            max_leaf_refs: 1,
            cost_traversal: 1.0,
            cost_intersect: 80.0,
            empty_bonus: 0.5,
            ..Default::default()
        }
    }

    /// Runs `build_prep`: returns (per-triangle bounds [min, max], valid flags, root min, root max).
    #[allow(clippy::type_complexity)]
    pub fn prep(ctx: &Context, k: &BuildKernels, mesh: &Mesh) -> Result<(Vec<[[f32; 4]; 2]>, Vec<u32>, [f32; 3], [f32; 3], u32)> {
        let n = mesh.triangle_count() as u32;
        let verts = Buffer::from_slice(ctx, "v", mesh.flat_positions())?;
        let idx = Buffer::from_slice(ctx, "i", mesh.flat_indices())?;
        let tb = Buffer::new(ctx, "tb", n as u64 * 32, BufferUsage::Storage)?;
        let state = Buffer::new(ctx, "st", std::mem::size_of::<BuildState>() as u64, BufferUsage::Storage)?;
        let scan = Buffer::new(ctx, "scan", (n as u64 + 1) * 8, BufferUsage::Storage)?;
        let d = dummy(ctx)?;
        let mut push = base_push(ctx, n);
        push.vertex_count = mesh.positions.len() as u32;
        one_shot(ctx, |cmd| {
            ctx.cmd_update(cmd, &state, bytemuck::bytes_of(&initial_state()));
            ctx.cmd_fill(cmd, &tb, crate::render::SENTINEL);
            ctx.cmd_fill(cmd, &scan, crate::render::SENTINEL);
            ctx.transfer_to_compute(cmd);
            k.prep.bind(cmd, &[&verts, &idx, &tb, &state, &d, &d, &d, &d, &d, &d, &d, &scan, &d, &d, &d, &d, &d, &d, &d], &push);
            k.prep.dispatch_1d(cmd, n as u64);
            ctx.compute_to_transfer(cmd);
        })?;
        let bounds: Vec<[[f32; 4]; 2]> = ctx.read(&tb, n as usize)?;
        let flags: Vec<[u32; 2]> = ctx.read(&scan, n as usize)?;
        let st: BuildState = ctx.read(&state, 1)?[0];
        let o2f = |u: u32| f32::from_bits(if u & 0x8000_0000 != 0 { u & 0x7FFF_FFFF } else { !u });
        Ok((
            bounds,
            flags.iter().map(|f| f[0]).collect(),
            [o2f(st.root_min[0]), o2f(st.root_min[1]), o2f(st.root_min[2])],
            [o2f(st.root_max[0]), o2f(st.root_max[1]), o2f(st.root_max[2])],
            st.overflow,
        ))
    }

    /// Runs the 3-pass exclusive scan over `data` (uvec2 elements); returns n + 1 values (the last is
    /// the total).
    pub fn scan2(ctx: &Context, k: &BuildKernels, data: &[[u32; 2]]) -> Result<Vec<[u32; 2]>> {
        scan(ctx, &k.scan2, 11, data)
    }

    /// Same for uvec4 elements.
    pub fn scan4(ctx: &Context, k: &BuildKernels, data: &[[u32; 4]]) -> Result<Vec<[u32; 4]>> {
        scan(ctx, &k.scan4, 12, data)
    }

    fn scan<T: bytemuck::Pod>(ctx: &Context, passes: &[Kernel; 3], binding: usize, data: &[T]) -> Result<Vec<T>> {
        let n = data.len() as u32;
        let mut bytes: Vec<u8> = bytemuck::cast_slice(data).to_vec();
        bytes.extend(std::iter::repeat_n(0xEF, std::mem::size_of::<T>())); // the total's slot, poisoned
        let buf = Buffer::from_slice(ctx, "scan", &bytes)?;
        let blocks = Buffer::new(ctx, "blocks", (n as u64 / 1024 + 2) * 16, BufferUsage::Storage)?;
        let state = Buffer::new(ctx, "st", std::mem::size_of::<BuildState>() as u64, BufferUsage::Storage)?;
        let d = dummy(ctx)?;
        let push = BuildPush { n_source: 2, ..base_push(ctx, n) };
        let mut set = [&d; BINDINGS as usize];
        set[3] = &state;
        set[binding] = &buf;
        set[13] = &blocks;
        one_shot(ctx, |cmd| {
            for (i, kern) in passes.iter().enumerate() {
                kern.bind(cmd, &set, &push);
                kern.dispatch_1d(cmd, if i == 1 { 256 } else { (n as u64).div_ceil(1024) * 256 });
                ctx.compute_to_compute(cmd);
            }
            ctx.compute_to_transfer(cmd);
        })?;
        ctx.read(&buf, n as usize + 1)
    }
}

/// The outputs of one level, pass by pass (see `passes::run_level`).
#[derive(Clone, Debug, Default)]
pub struct LevelOutputs {
    /// Bins buffer after the bin pass.
    pub bins: Vec<u32>,
    /// Level nodes after the split pass.
    pub decided: Vec<BuildNode>,
    /// Flag bits.
    pub flags: Vec<[u32; 2]>,
    /// Level nodes after emit.
    pub emitted: Vec<BuildNode>,
    /// The reference scan after the level: exclusive prefix sums of the flags, total last.
    pub ref_scan: Vec<[u32; 2]>,
    /// The node scan after the level: exclusive prefix sums of the node counts, total last.
    pub node_scan: Vec<[u32; 4]>,
    /// Next level's node records.
    pub next_level: Vec<BuildNode>,
    /// Next level's references (triangle, node).
    pub next_refs: Vec<(u32, u32)>,
    /// Leaf references.
    pub leaf_refs: Vec<u32>,
    /// Output tree nodes.
    pub tree_nodes: Vec<KdNode>,
    /// Build state after the level.
    pub state: Option<BuildState>,
}

impl passes::LevelInput<'_> {
    fn host_dispatch(groups: u32, max_x: u32) -> [u32; 4] {
        if groups == 0 {
            return [0, 1, 1, 0];
        }
        let x = groups.min(max_x);
        [x, groups.div_ceil(x), 1, 0]
    }
}

impl passes::LevelInput<'_> {
    /// Runs one level of the builder on these nodes and references, one pass per submission, and
    /// reads back what each pass wrote.
    pub fn run(&self, ctx: &Context, k: &BuildKernels) -> Result<LevelOutputs> {
        let mesh = self.mesh;
        let n = mesh.triangle_count() as u32;
        let l = self.nodes.len() as u32;
        let r = self.refs.len() as u32;
        let cap = Capacities { refs: (r * 4).max(64), level_nodes: (l * 2).max(64), nodes: self.total_nodes + 2 * l + 64, leaf_refs: (r * 4).max(64), subtrees: l.max(64) };
        let b = Buffers::new(ctx, n, &cap, BUILD_BINS)?;
        let verts = Buffer::from_slice(ctx, "v", mesh.flat_positions())?;
        let idx = Buffer::from_slice(ctx, "i", mesh.flat_indices())?;
        let input = BuildInput { verts: &verts, indices: &idx, vertex_count: mesh.positions.len() as u32, tri_count: n };
        let maxx = self.max_groups_x.unwrap_or(ctx.max_workgroup_count_x());
        let push = BuildPush {
            tri_count: n,
            max_depth: self.max_depth,
            n_source: 0,
            max_groups_x: maxx,
            cap_refs: cap.refs,
            cap_level_nodes: cap.level_nodes,
            cap_nodes: cap.nodes,
            cap_leaf_refs: cap.leaf_refs,
            cap_large: cap.large(),
            max_leaf_refs: 1,
            cost_traversal: 1.0,
            cost_intersect: 80.0,
            empty_bonus: 0.5,
            // the level's own split kernels decide every node (the subtree pass is checked by
            // whole builds, tests/gpu_build.rs)
            flags: BUILD_FLAG_NO_SUBTREE | if self.lookback { BUILD_FLAG_LB_REFS } else { 0 },
            vertex_count: input.vertex_count,
            tiny_refs: self.tiny_refs.min(BUILD_TINY_MAX),
            cap_subtrees: cap.subtrees,
            mid_refs: BUILD_MID_DEFAULT,
            pad: [0; 2],
        };
        let mut st = initial_state();
        st.level_nodes = l;
        st.level_refs = r;
        st.total_nodes = self.total_nodes;
        st.disp_refs = Self::host_dispatch(r.div_ceil(256), maxx);
        st.disp_bin = st.disp_refs;
        st.disp_refs_scan = Self::host_dispatch(r.div_ceil(1024), maxx);
        st.disp_nodes = Self::host_dispatch(l.div_ceil(64), maxx);
        st.disp_nodes_scan = Self::host_dispatch(l.div_ceil(1024), maxx);
        // every node on the group list: the workgroup kernel takes the ones needs_group picks, and
        // build_split_tiny the rest
        st.group_nodes = l;
        st.disp_split_wg = Self::host_dispatch(l, maxx);
        st.mid_nodes = l;
        st.disp_split_mid = st.disp_split_wg;
        let mut all: Vec<u32> = (0..l).collect();
        all.resize(cap.level_nodes as usize, 0);
        all.extend(0..l);
        ctx.upload(&b.group_list, bytemuck::cast_slice(&all))?;
        let tris: Vec<u32> = self.refs.iter().map(|x| x.0).collect();
        let nodes: Vec<u32> = self.refs.iter().map(|x| x.1).collect();
        ctx.upload(&b.ref_tri[0], bytemuck::cast_slice(&tris))?;
        ctx.upload(&b.ref_node[0], bytemuck::cast_slice(&nodes))?;
        ctx.upload(&b.level[0], bytemuck::cast_slice(self.nodes))?;
        let set: [&Buffer; BINDINGS as usize] = [
            input.verts, input.indices, &b.tri_bounds, &b.state, &b.ref_tri[0], &b.ref_node[0], &b.ref_tri[1], &b.ref_node[1],
            &b.level[0], &b.level[1], &b.bins, &b.scan_refs, &b.scan_nodes, &b.block_sums, &b.tree, &b.leaf_refs, &b.group_list, &b.subtree_roots, &b.scan_tiles,
        ];
        let p_refs = BuildPush { n_source: 0, ..push };
        let p_nodes = BuildPush { n_source: 1, ..push };
        let sync = |cmd: Cmd| ctx.compute_to_indirect(cmd);
        // prep for the triangle bounds (its state changes are overwritten next)
        ctx.submit("build test pass", |cmd| {
            ctx.cmd_fill(cmd, &b.bins, 0);
            ctx.cmd_fill(cmd, &b.scan_refs, crate::render::SENTINEL);
            ctx.cmd_fill(cmd, &b.ref_tri[1], crate::render::SENTINEL);
            ctx.cmd_fill(cmd, &b.level[1], crate::render::SENTINEL);
            ctx.cmd_fill(cmd, &b.leaf_refs, crate::render::SENTINEL);
            ctx.cmd_fill(cmd, &b.tree, crate::render::SENTINEL);
            ctx.transfer_to_compute(cmd);
            k.prep.bind(cmd, &set, &push);
            k.prep.dispatch_1d(cmd, n as u64);
            sync(cmd);
            ctx.compute_to_transfer(cmd);
            ctx.cmd_update(cmd, &b.state, bytemuck::bytes_of(&st));
            ctx.transfer_to_compute(cmd);
            k.bin[1].bind(cmd, &set, &push);
            k.bin[1].dispatch_indirect(cmd, &b.state, BuildState::DISP_REFS);
            ctx.compute_to_transfer(cmd);
            Ok(())
        })?;
        let mut out = LevelOutputs { bins: ctx.read(&b.bins, (cap.large() * BUILD_BIN_STRIDE) as usize)?, ..Default::default() };
        let p = GpuBuildParams { bins: 32, ..Default::default() };
        let sized = k.sized(ctx, &p, self.mesh.triangle_count() as u32)?;
        let (split, split_mid) = (sized.split, sized.split_mid);
        ctx.submit("build test pass", |cmd| {
            k.split_tiny.bind(cmd, &set, &push);
            k.split_tiny.dispatch_indirect(cmd, &b.state, BuildState::DISP_NODES);
            sync(cmd);
            split.bind(cmd, &set, &push);
            split.dispatch_indirect(cmd, &b.state, BuildState::DISP_SPLIT_WG);
            sync(cmd);
            split_mid.bind(cmd, &set, &push);
            split_mid.dispatch_indirect(cmd, &b.state, BuildState::DISP_SPLIT_MID);
            ctx.compute_to_transfer(cmd);
            Ok(())
        })?;
        out.decided = ctx.read(&b.level[0], l as usize)?;
        if !self.lookback {
            ctx.submit("build test pass", |cmd| {
                k.classify.bind(cmd, &set, &p_refs);
                k.classify.dispatch_indirect(cmd, &b.state, BuildState::DISP_REFS_SCAN);
                ctx.compute_to_transfer(cmd);
                Ok(())
            })?;
            out.flags = ctx.read(&b.scan_refs, r as usize)?;
        }
        ctx.submit("build test pass", |cmd| {
            let ind = |kern: &Kernel, p: &BuildPush, off: u64| {
                kern.bind(cmd, &set, p);
                kern.dispatch_indirect(cmd, &b.state, off);
                sync(cmd);
            };
            let dir = |kern: &Kernel, p: &BuildPush| {
                kern.bind(cmd, &set, p);
                kern.dispatch_1d(cmd, 256);
                sync(cmd);
            };
            if self.lookback {
                ctx.cmd_fill(cmd, &b.scan_tiles, 0);
                ctx.transfer_to_compute(cmd);
                ind(&k.classify_lb, &p_refs, BuildState::DISP_REFS_SCAN);
                ind(&k.node_counts_lb, &p_nodes, BuildState::DISP_NODES_SCAN);
            } else {
                dir(&k.scan2[1], &p_refs);
                ind(&k.scan2[2], &p_refs, BuildState::DISP_REFS_SCAN);
                ind(&k.node_counts, &p_nodes, BuildState::DISP_NODES_SCAN);
                dir(&k.scan4[1], &p_nodes);
                ind(&k.scan4[2], &p_nodes, BuildState::DISP_NODES_SCAN);
            }
            // as in `record`: emit and scatter with no barrier between them
            k.emit.bind(cmd, &set, &push);
            k.emit.dispatch_indirect(cmd, &b.state, BuildState::DISP_NODES);
            ind(&k.scatter, &push, BuildState::DISP_REFS);
            k.level_end.bind(cmd, &set, &push);
            k.level_end.dispatch_1d(cmd, 1);
            ctx.compute_to_transfer(cmd);
            Ok(())
        })?;
        let s: BuildState = ctx.read(&b.state, 1)?[0];
        out.emitted = ctx.read(&b.level[0], l as usize)?;
        out.ref_scan = ctx.read(&b.scan_refs, r as usize + 1)?;
        out.node_scan = ctx.read(&b.scan_nodes, l as usize + 1)?;
        out.next_level = ctx.read(&b.level[1], s.level_nodes as usize)?;
        let nt: Vec<u32> = ctx.read(&b.ref_tri[1], s.level_refs as usize)?;
        let nn: Vec<u32> = ctx.read(&b.ref_node[1], s.level_refs as usize)?;
        out.next_refs = nt.into_iter().zip(nn).collect();
        out.leaf_refs = ctx.read(&b.leaf_refs, s.leaf_refs as usize)?;
        let tb = ctx.read_bytes(&b.tree, 48 + s.total_nodes as u64 * 8)?;
        out.tree_nodes = bytemuck::pod_collect_to_vec(&tb[48..]);
        out.state = Some(s);
        Ok(out)
    }
}
