//! Rust mirrors of the structs in `glsl/common.glsl`: the one place their layout is written in Rust.
//! All are `#[repr(C)]` with std430-compatible field order (vec4s first, then scalars); the test
//! `layout_probe` in tests/gpu.rs reads values written by a shader through these types.
use bytemuck::{Pod, Zeroable};

// the u32 constants shared with GLSL (KD_*, TRACE_*, BUILD_FLAG_*, BUILD_OVF_*, SENTINEL, ...),
// written once in build.rs's SHARED table
include!(concat!(env!("OUT_DIR"), "/shared_constants.rs"));

/// 8-byte kd-tree node; see `KdNode` in common.glsl for the bit layout.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Pod, Zeroable, Default)]
pub struct KdNode {
    /// Interior: split position bits; leaf: first leaf reference.
    pub a: u32,
    /// Low 2 bits: axis or 3 (leaf); high 30 bits: below child or reference count.
    pub b: u32,
}

impl KdNode {
    /// An interior node splitting `axis` at `split`, children at `below_child` and the next.
    pub fn interior(axis: usize, split: f32, below_child: u32) -> Self {
        debug_assert!(axis < 3 && below_child < (1 << 30));
        KdNode { a: split.to_bits(), b: (below_child << 2) | axis as u32 }
    }
    /// A leaf over `count` references starting at `first_ref`.
    pub fn leaf(first_ref: u32, count: u32) -> Self {
        debug_assert!(count < (1 << 30));
        KdNode { a: first_ref, b: (count << 2) | KD_LEAF }
    }
    /// Whether the node is a leaf.
    pub fn is_leaf(&self) -> bool {
        self.b & 3 == KD_LEAF
    }
    /// Split axis (0..2), or 3 for a leaf.
    pub fn axis(&self) -> usize {
        (self.b & 3) as usize
    }
    /// Split position.
    pub fn split(&self) -> f32 {
        f32::from_bits(self.a)
    }
    /// Interior: index of the below child (the above child is the next one).
    pub fn below_child(&self) -> u32 {
        self.b >> 2
    }
    /// Number of references.
    pub fn ref_count(&self) -> u32 {
        self.b >> 2
    }
    /// First of the node's references in the level arrays.
    pub fn first_ref(&self) -> u32 {
        self.a
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
/// Header at the start of the tree buffer (glsl `KdHeader`).
pub struct KdHeader {
    /// Cell minimum (xyz).
    pub bmin: [f32; 4],
    /// Cell maximum (xyz).
    pub bmax: [f32; 4],
    /// Nodes in the tree.
    pub node_count: u32,
    /// Number of references.
    pub ref_count: u32,
    /// Triangles in the index buffer.
    pub tri_count: u32,
    /// Maximum depth.
    pub max_depth: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
/// A ray as the shaders read it (glsl `Ray`).
pub struct GpuRay {
    /// Origin (xyz) and tmin (w).
    pub org_tmin: [f32; 4],
    /// Direction (xyz) and tmax (w).
    pub dir_tmax: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
/// A hit record as the shaders write it (glsl `Hit`).
pub struct GpuHit {
    /// Hit distance.
    pub t: f32,
    /// Triangle index, or KD_MISS / KD_FAULT / KD_SKIPPED.
    pub prim: u32,
    /// Barycentric u.
    pub u: f32,
    /// Barycentric v.
    pub v: f32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
/// Push constants of the trace pass (glsl `TracePush`).
pub struct TracePush {
    /// Camera position.
    pub eye: [f32; 4],
    /// Direction through the corner of pixel (0, 0).
    pub lower_left: [f32; 4],
    /// Step of one pixel along x.
    pub du: [f32; 4],
    /// Step of one pixel along y (downwards).
    pub dv: [f32; 4],
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Number of rays.
    pub ray_count: u32,
    /// TRACE_MODE_CAMERA or TRACE_MODE_BUFFER.
    pub mode: u32,
    /// Flag bits (TRACE_FLAG_*).
    pub flags: u32,
    /// Two-level scenes: an instance is tested when its mask shares a bit with this one.
    pub mask: u32,
    /// Padding.
    pub pad: [u32; 2],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
/// Push constants of the shade and composite passes (glsl `ShadePush`).
pub struct ShadePush {
    /// Point light position.
    pub light: [f32; 4],
    /// Camera position.
    pub eye: [f32; 4],
    /// Number of rays.
    pub ray_count: u32,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Flag bits.
    pub flags: u32,
    /// Seed of the diffuse rays' random stream (SHADE_FLAG_DIFFUSE).
    pub seed: u32,
    /// Padding.
    pub pad: [u32; 3],
}

// --- two-level scenes (glsl/common.glsl, "two-level scenes") --------------------------------------
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
/// One mesh of a mesh set: where its tree and geometry start in the set's buffers (glsl `KdMeshInfo`).
pub struct KdMeshInfo {
    /// Root cell minimum (xyz); an empty mesh has min > max.
    pub bmin: [f32; 4],
    /// Root cell maximum (xyz).
    pub bmax: [f32; 4],
    /// First node.
    pub node_base: u32,
    /// Nodes.
    pub node_count: u32,
    /// First leaf reference (and leaf triangle).
    pub ref_base: u32,
    /// Leaf references.
    pub ref_count: u32,
    /// First triangle.
    pub tri_base: u32,
    /// Triangles.
    pub tri_count: u32,
    /// First vertex.
    pub vert_base: u32,
    /// Vertices.
    pub vert_count: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
/// An instance as an engine writes it into the instance buffer (glsl `KdInstance`).
pub struct KdInstance {
    /// Object-to-world rows: world = M * (p, 1).
    pub rows: [[f32; 4]; 3],
    /// Mesh of the set.
    pub mesh: u32,
    /// Visibility mask (a ray's mask must share a bit).
    pub mask: u32,
    /// The engine's own value, carried to the prepared instance.
    pub custom: u32,
    /// Padding.
    pub pad: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
/// An instance as the top-level build prepares it (glsl `KdInstanceGpu`).
pub struct KdInstanceGpu {
    /// World-to-object rows.
    pub w2o: [[f32; 4]; 3],
    /// Object-to-world rows, as written.
    pub o2w: [[f32; 4]; 3],
    /// World bounds minimum, rounded outward (empty for an invalid instance).
    pub bmin: [f32; 4],
    /// World bounds maximum.
    pub bmax: [f32; 4],
    /// Mesh of the set.
    pub mesh: u32,
    /// Visibility mask.
    pub mask: u32,
    /// The engine's value.
    pub custom: u32,
    /// 0: a bad transform or mesh id (never hit).
    pub valid: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
/// The front of the top-level buffer (glsl `TlasHeader`).
pub struct TlasHeader {
    /// Padding (the root's bounds are its children's, in the root node).
    pub pad_a: [f32; 4],
    /// Padding.
    pub pad_b: [f32; 4],
    /// Centroid bounds, order-preserving uint encoding.
    pub cmin: [u32; 4],
    /// Centroid bounds, order-preserving uint encoding.
    pub cmax: [u32; 4],
    /// Instances in the top level.
    pub instance_count: u32,
    /// Root: a node, or TLAS_LEAF | instance; TLAS_NONE when empty.
    pub root: u32,
    /// Instances with a bad transform or mesh id.
    pub bad_instances: u32,
    /// Meshes in the set.
    pub mesh_count: u32,
}

impl TlasHeader {
    /// Byte offset of the status words (instance count, root, bad instances, mesh count), which
    /// a frame copies into its readback.
    pub const STATUS: u64 = std::mem::offset_of!(TlasHeader, instance_count) as u64;
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
/// A top-level node: both children's bounds, child references in the w components' bits.
pub struct TlasNode {
    /// Left child bounds min; w: its reference.
    pub lmin: [f32; 4],
    /// Left child bounds max.
    pub lmax: [f32; 4],
    /// Right child bounds min; w: its reference.
    pub rmin: [f32; 4],
    /// Right child bounds max.
    pub rmax: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
/// A hit in a two-level scene (glsl `InstanceHit`).
pub struct InstanceHit {
    /// Hit distance.
    pub t: f32,
    /// The instance's mesh's triangle, or KD_MISS / KD_FAULT / KD_SKIPPED.
    pub prim: u32,
    /// Barycentric u.
    pub u: f32,
    /// Barycentric v.
    pub v: f32,
    /// The instance hit (KD_MISS on a miss).
    pub instance: u32,
    /// Padding.
    pub pad: [u32; 3],
}

impl InstanceHit {
    /// The hit without its instance.
    pub fn hit(&self) -> GpuHit {
        GpuHit { t: self.t, prim: self.prim, u: self.u, v: self.v }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
/// Push constants of the top-level build passes (glsl `TlasPush`).
pub struct TlasPush {
    /// Instances.
    pub instance_count: u32,
    /// Sort length.
    pub n_pow2: u32,
    /// Bitonic stage.
    pub k: u32,
    /// Bitonic step (0 in sort_local: sort each block whole).
    pub j: u32,
    /// Meshes in the set.
    pub mesh_count: u32,
    /// Padding.
    pub pad: [u32; 3],
}

/// What `layout_probe.comp` writes, in order.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct LayoutProbe {
    /// A KdNode.
    pub node: KdNode,
    /// Padding after the node.
    pub pad_node: [u32; 2],
    /// A KdHeader.
    pub header: KdHeader,
    /// A GpuRay.
    pub ray: GpuRay,
    /// A GpuHit.
    pub hit: GpuHit,
    /// A TracePush.
    pub trace: TracePush,
    /// A ShadePush.
    pub shade: ShadePush,
    /// A BuildNode.
    pub bnode: BuildNode,
    /// A BuildPush.
    pub bpush: BuildPush,
    /// A BuildState, every word numbered in order from 101.
    pub bstate: BuildState,
    /// A KdMeshInfo, every word numbered on from the BuildState's.
    pub mesh: KdMeshInfo,
    /// A KdInstance.
    pub instance: KdInstance,
    /// A KdInstanceGpu.
    pub instance_gpu: KdInstanceGpu,
    /// A TlasHeader.
    pub tlas: TlasHeader,
    /// A TlasNode.
    pub tlas_node: TlasNode,
    /// An InstanceHit.
    pub ihit: InstanceHit,
    /// A TlasPush.
    pub tpush: TlasPush,
}

impl TracePush {
    /// Tracing the first `n` rays of a ray buffer (any hit when `any_hit`): what trace.comp and the
    /// driver's rt_trace.rgen both take. trace.comp runs one thread a ray (ray i: thread i); the
    /// driver's launch shape (`width` x `height`, ray i = y * width + x) is the RT layer's choice
    /// (`vk::rt::buffer_launch`), so this is one logical row.
    pub fn for_buffer(n: u32, any_hit: bool) -> TracePush {
        TracePush {
            width: n.max(1),
            height: 1,
            ray_count: n,
            mode: TRACE_MODE_BUFFER,
            flags: if any_hit { TRACE_FLAG_ANY_HIT } else { 0 },
            mask: u32::MAX,
            ..Default::default()
        }
    }
}

const _: () = assert!(std::mem::size_of::<KdNode>() == 8);
const _: () = assert!(std::mem::size_of::<KdHeader>() == 48);
const _: () = assert!(std::mem::size_of::<TracePush>() <= 128);
const _: () = assert!(std::mem::size_of::<ShadePush>() <= 128);

// --- GPU builder (glsl/common.glsl, "GPU builder") ------------------------------------------------
/// Workgroup sizes the group split kernel is built for (`GpuBuildParams::split_wg`; a
/// specialization constant of build_split.glsl).
pub const BUILD_SPLIT_WGS: [u32; 3] = [128, 256, 512];
/// Workgroup sizes the mid split kernel is built for (`GpuBuildParams::mid_wg`).
pub const BUILD_MID_WGS: [u32; 3] = [64, 128, 256];
/// Workgroup sizes the tiny split kernel is built for (`GpuBuildParams::tiny_wg`: 64 nodes a
/// workgroup, size / 64 lanes a node).
pub const BUILD_TINY_WGS: [u32; 3] = [64, 256, 512];
/// Workgroup sizes the subtree pass is built for (`GpuBuildParams::subtree_wg`).
pub const BUILD_SUBTREE_WGS: [u32; 3] = [64, 128, 256];
/// uints per large node in the bins buffer for `bins` bins per axis (glsl BUILD_BIN_STRIDE).
pub const fn bin_stride(bins: u32) -> u32 {
    15 * bins + 8
}
/// uints per large node in the bins buffer at the default bin count.
pub const BUILD_BIN_STRIDE: u32 = bin_stride(BUILD_TWIN_BINS);
/// All capacity bits.
pub const BUILD_OVF_CAPACITY: u32 =
    BUILD_OVF_REFS | BUILD_OVF_LEVEL_NODES | BUILD_OVF_NODES | BUILD_OVF_LEAF_REFS | BUILD_OVF_SUBTREES;

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
/// One active node of the level being built (glsl `BuildNode`).
pub struct BuildNode {
    /// Cell minimum (xyz).
    pub bmin: [f32; 4],
    /// Cell maximum (xyz).
    pub bmax: [f32; 4],
    /// First of the node's references in the level arrays.
    pub first_ref: u32,
    /// Number of references.
    pub ref_count: u32,
    /// Index of the node in the output tree.
    pub global_index: u32,
    /// Depth of the deepest level.
    pub depth: u32,
    /// pbrt's count of splits on the path that cost more than a leaf.
    pub bad_refines: u32,
    /// Slot in the bins buffer, or BUILD_NONE for small nodes.
    pub bin_slot: u32,
    /// Split axis (0..2), or 3 for a leaf.
    pub axis: u32,
    /// Split position.
    pub split: f32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
/// Counters and indirect-dispatch arguments kept on the GPU during a build (glsl `BuildState`).
pub struct BuildState {
    /// Active nodes of the current level.
    pub level_nodes: u32,
    /// References of the current level.
    pub level_refs: u32,
    /// Nodes written to the tree so far.
    pub total_nodes: u32,
    /// Leaf references.
    pub leaf_refs: u32,
    /// Bin slots handed out for the next level.
    pub large_counter: u32,
    /// Overflow and bad-input bits.
    pub overflow: u32,
    /// Depth of the deepest level.
    pub depth: u32,
    /// Triangles left after dropping zero-area ones.
    pub valid_tris: u32,
    /// Root cell minimum (order-preserving uints).
    pub root_min: [u32; 4],
    /// Root cell maximum (order-preserving uints).
    pub root_max: [u32; 4],
    /// Indirect arguments: 256 references per group.
    pub disp_refs: [u32; 4],
    /// Indirect arguments: reference scan.
    pub disp_refs_scan: [u32; 4],
    /// Indirect arguments: one workgroup per node of the group list.
    pub disp_split_wg: [u32; 4],
    /// Indirect arguments: 64 nodes per group.
    pub disp_nodes: [u32; 4],
    /// Indirect arguments: node scan.
    pub disp_nodes_scan: [u32; 4],
    /// Per level: nodes, references, leaves, large (binned) nodes.
    pub level_stats: [[u32; 4]; 64],
    /// Indirect arguments: the bin pass (no groups on a level without large nodes).
    pub disp_bin: [u32; 4],
    /// Length of the current level's group list.
    pub group_nodes: u32,
    /// Length of the next level's group list (counted up by emit).
    pub group_next: u32,
    /// Length of the current level's mid list.
    pub mid_nodes: u32,
    /// Length of the next level's mid list.
    pub mid_next: u32,
    /// Indirect arguments: one workgroup per node of the mid list.
    pub disp_split_mid: [u32; 4],
    /// Large nodes of the current level with bin slots (those the bin pass bins).
    pub level_large: u32,
    /// Subtree roots listed so far.
    pub subtrees: u32,
    /// Deepest node the subtree pass wrote.
    pub subtree_depth: u32,
    /// Index of the subtree pass's first node.
    pub subtree_node_base: u32,
    /// Indirect arguments: one workgroup per subtree root.
    pub disp_subtree: [u32; 4],
    /// Indirect arguments: the scan over subtree roots.
    pub disp_subtree_scan: [u32; 4],
    /// Index of the subtree pass's first leaf reference.
    pub subtree_ref_base: u32,
    /// Look-back scans: tickets handed out so far.
    pub scan_ticket: u32,
    /// Ticket of the current level's first reference-scan tile.
    pub scan_base: u32,
    /// Workgroups done with the dispatch last_workgroup.glsl counts (build_emit_scatter, a fused
    /// scan pass 1); the last one sets it back to 0.
    pub groups_done: u32,
    /// Per level: nodes on the group list that are not binned, nodes on the mid list, subtree
    /// roots, 0.
    pub level_lists: [[u32; 4]; 64],
    /// With `subtree_once`: scratch nodes and leaf references the subtree counting pass took.
    pub scratch_nodes: u32,
    /// (see `scratch_nodes`)
    pub scratch_refs: u32,
    /// The treelet pass: the levels' nodes (L: the tree's nodes before the subtree pass's).
    pub treelet_level_nodes: u32,
    /// The treelet pass: the sibling pairs among the levels' nodes it orders ((L - 1) / 2), 0
    /// where it does not run (an overflow, or no room in its scratch).
    pub treelet_pairs: u32,
    /// Indirect arguments: build_emit_scatter (256 nodes, then 256 references per group).
    pub disp_end: [u32; 4],
    /// Indirect arguments: build_subtree_kept, the copy of the subtrees the counting pass kept
    /// (build_subtree_end).
    pub disp_subtree_kept: [u32; 4],
    /// Indirect arguments: the subtree pass's write pass, for the subtrees the counting pass could
    /// not keep (one workgroup per root; none where it kept them all).
    pub disp_subtree_rebuild: [u32; 4],
    /// Subtrees the counting pass could not keep.
    pub subtree_rebuilds: u32,
    /// Leaf references of the subtree roots listed so far: the levels put them at the end of the
    /// leaf reference buffer (the last `root_refs` entries), where the subtree pass reads them, so
    /// that the tree's leaf references `[0, leaf_refs)` hold none of a root the pass splits.
    pub root_refs: u32,
    /// A paused build (BUILD_OVF_LEVELS): the next level's nodes, which its continuation moves
    /// back to `level_nodes` (the live counts are 0 meanwhile, so that the levels recorded after
    /// the pause find no work, directly dispatched ones too); 0 where it did not pause.
    pub paused_nodes: u32,
    /// (see `paused_nodes`) the next level's references
    pub paused_refs: u32,
    /// (see `paused_nodes`) the next level's large nodes
    pub paused_large: u32,
    /// (see `paused_nodes`) the next level's group list
    pub paused_group: u32,
    /// (see `paused_nodes`) the next level's mid list
    pub paused_mid: u32,
    /// With `Tuning::subtree_clock` (knob `st-clock`, a measurement): the subtree counting pass's
    /// stages in SM clock cycles from each workgroup's start, the most over its workgroups: the
    /// root loaded, its planes' masks, the subtree built, counted and kept; the fold (the last
    /// workgroup's, from its own start); the most frontier levels of a subtree; the workgroups;
    /// the last workgroup's build (its third stage); then the build's four steps a frontier level
    /// (the sweep, the offer or second sweep, the decisions and their scan, the children's
    /// writes; each to its barrier), summed over the levels. 0 without the knob.
    pub subtree_clock: [u32; 12],
    /// (the GLSL struct's size, a multiple of 16 bytes)
    pub pad: [u32; 1],
}

impl BuildState {
    /// Byte offsets of the indirect-dispatch arguments inside the state buffer (the layout probe
    /// test checks the struct against the GLSL one).
    pub const DISP_REFS: u64 = std::mem::offset_of!(BuildState, disp_refs) as u64;
    /// Offset of the arguments for the reference scan (1024 per group).
    pub const DISP_REFS_SCAN: u64 = std::mem::offset_of!(BuildState, disp_refs_scan) as u64;
    /// Offset of the arguments for one workgroup per node of the group list.
    pub const DISP_SPLIT_WG: u64 = std::mem::offset_of!(BuildState, disp_split_wg) as u64;
    /// Offset of the arguments for 64 nodes per group.
    pub const DISP_NODES: u64 = std::mem::offset_of!(BuildState, disp_nodes) as u64;
    /// Offset of the arguments for the node scan (1024 per group).
    pub const DISP_NODES_SCAN: u64 = std::mem::offset_of!(BuildState, disp_nodes_scan) as u64;
    /// Offset of the arguments for the bin pass.
    pub const DISP_BIN: u64 = std::mem::offset_of!(BuildState, disp_bin) as u64;
    /// Offset of the arguments for the mid list's split kernel.
    pub const DISP_SPLIT_MID: u64 = std::mem::offset_of!(BuildState, disp_split_mid) as u64;
    /// Offset of the arguments for one workgroup per subtree root.
    pub const DISP_SUBTREE: u64 = std::mem::offset_of!(BuildState, disp_subtree) as u64;
    /// Offset of the arguments for the scan over subtree roots.
    pub const DISP_SUBTREE_SCAN: u64 = std::mem::offset_of!(BuildState, disp_subtree_scan) as u64;
    /// Offset of the arguments for build_emit_scatter.
    pub const DISP_END: u64 = std::mem::offset_of!(BuildState, disp_end) as u64;
    /// Offset of the arguments for build_subtree_kept.
    pub const DISP_SUBTREE_KEPT: u64 = std::mem::offset_of!(BuildState, disp_subtree_kept) as u64;
    /// Offset of the arguments for the subtree pass's write pass (the subtrees not kept).
    pub const DISP_SUBTREE_REBUILD: u64 = std::mem::offset_of!(BuildState, disp_subtree_rebuild) as u64;
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
/// Push constants of every builder pass (glsl `BuildPush`).
pub struct BuildPush {
    /// Triangles in the index buffer.
    pub tri_count: u32,
    /// Maximum depth.
    pub max_depth: u32,
    /// What a scan counts: 0 level refs, 1 level nodes, 2 triangles, 3 subtree roots, 4 the
    /// treelet pass's pairs.
    pub n_source: u32,
    /// maxComputeWorkGroupCount.x used for 2-D grids.
    pub max_groups_x: u32,
    /// Capacity: references per level.
    pub cap_refs: u32,
    /// Capacity: active nodes per level.
    pub cap_level_nodes: u32,
    /// Capacity: tree nodes.
    pub cap_nodes: u32,
    /// Capacity: output leaf references.
    pub cap_leaf_refs: u32,
    /// Capacity: large-node bin slots.
    pub cap_large: u32,
    /// Nodes with at most this many references become leaves.
    pub max_leaf_refs: u32,
    /// SAH cost of one traversal step.
    pub cost_traversal: f32,
    /// SAH cost of one ray/triangle test.
    pub cost_intersect: f32,
    /// SAH discount for a split with an empty side.
    pub empty_bonus: f32,
    /// Flag bits.
    pub flags: u32,
    /// Number of vertices.
    pub vertex_count: u32,
    /// Nodes of at most this many references (at most `BUILD_TINY_MAX`) are split by one thread.
    pub tiny_refs: u32,
    /// Capacity: subtree roots.
    pub cap_subtrees: u32,
    /// Nodes of at most this many references (at most `BUILD_MID_MAX`) take build_split_mid.
    pub mid_refs: u32,
    /// Levels recorded with a bin pass (`Capacities::bin_levels`): a large node on a later level
    /// pauses the build (BUILD_OVF_LEVELS) before that level.
    pub bin_levels: u32,
    /// The first level this submission does not record (`record`'s `levels`): nodes for it pause
    /// the build (BUILD_OVF_LEVELS), which the host continues from there.
    pub levels_end: u32,
    /// Large nodes of at most this many references (at most `BUILD_BIN_INLINE_MAX`; 0: none) are
    /// binned by their split workgroup instead of the bin pass (`Tuning::bin_inline_max`).
    pub bin_inline_max: u32,
    /// Directly dispatched levels (BUILD_FLAG_DIRECT_LEVELS): the references and nodes a level's
    /// dispatches cover (`Capacities::bounds`, else the capacities); a level's end that finds the
    /// next level wider flags BUILD_OVF_BOUNDS.
    pub dir_refs: u32,
    /// See `dir_refs`: the level nodes.
    pub dir_nodes: u32,
    /// See `dir_refs`: the group list's nodes (the low 16 bits) and the mid list's (the high 16).
    pub dir_lists: u32,
}

const _: () = assert!(std::mem::size_of::<BuildNode>() == 64);
const _: () = assert!(std::mem::size_of::<BuildPush>() == 96);
const _: () = assert!(BuildState::DISP_REFS.is_multiple_of(16) && std::mem::size_of::<BuildState>().is_multiple_of(16));
