//! Rust mirrors of the structs in `glsl/common.glsl`: the one place their layout is written in Rust.
//! All are `#[repr(C)]` with std430-compatible field order (vec4s first, then scalars); the test
//! `layout_probe` in tests/gpu.rs reads values written by a shader through these types.
use bytemuck::{Pod, Zeroable};

/// 8-byte kd-tree node; see `KdNode` in common.glsl for the bit layout.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Pod, Zeroable, Default)]
pub struct KdNode {
    pub a: u32,
    pub b: u32,
}

pub const KD_LEAF: u32 = 3;

impl KdNode {
    pub fn interior(axis: usize, split: f32, below_child: u32) -> Self {
        debug_assert!(axis < 3 && below_child < (1 << 30));
        KdNode { a: split.to_bits(), b: (below_child << 2) | axis as u32 }
    }
    pub fn leaf(first_ref: u32, count: u32) -> Self {
        debug_assert!(count < (1 << 30));
        KdNode { a: first_ref, b: (count << 2) | KD_LEAF }
    }
    pub fn is_leaf(&self) -> bool {
        self.b & 3 == KD_LEAF
    }
    pub fn axis(&self) -> usize {
        (self.b & 3) as usize
    }
    pub fn split(&self) -> f32 {
        f32::from_bits(self.a)
    }
    /// Interior: index of the below child (the above child is the next one).
    pub fn below_child(&self) -> u32 {
        self.b >> 2
    }
    pub fn ref_count(&self) -> u32 {
        self.b >> 2
    }
    pub fn first_ref(&self) -> u32 {
        self.a
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
pub struct KdHeader {
    pub bmin: [f32; 4],
    pub bmax: [f32; 4],
    pub node_count: u32,
    pub ref_count: u32,
    pub tri_count: u32,
    pub max_depth: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
pub struct GpuRay {
    pub org_tmin: [f32; 4],
    pub dir_tmax: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
pub struct GpuHit {
    pub t: f32,
    pub prim: u32,
    pub u: f32,
    pub v: f32,
}

pub const KD_MISS: u32 = 0xFFFF_FFFF;
pub const KD_FAULT: u32 = 0xFFFF_FFFE;
pub const KD_SKIPPED: u32 = 0xFFFF_FFFD;
pub const TRACE_MODE_CAMERA: u32 = 0;
pub const TRACE_MODE_BUFFER: u32 = 1;
pub const TRACE_FLAG_ANY_HIT: u32 = 1;
/// Must equal KD_STACK_SIZE in common.glsl: the deepest tree the traversal can walk.
pub const KD_STACK_SIZE: u32 = 64;

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
pub struct TracePush {
    pub eye: [f32; 4],
    pub lower_left: [f32; 4],
    pub du: [f32; 4],
    pub dv: [f32; 4],
    pub width: u32,
    pub height: u32,
    pub ray_count: u32,
    pub mode: u32,
    pub flags: u32,
    pub pad: [u32; 3],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
pub struct ShadePush {
    pub light: [f32; 4],
    pub eye: [f32; 4],
    pub ray_count: u32,
    pub width: u32,
    pub height: u32,
    pub flags: u32,
}

/// What `layout_probe.comp` writes, in order.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
pub struct LayoutProbe {
    pub node: KdNode,
    pub pad_node: [u32; 2],
    pub header: KdHeader,
    pub ray: GpuRay,
    pub hit: GpuHit,
    pub trace: TracePush,
    pub shade: ShadePush,
    pub bnode: BuildNode,
    pub bpush: BuildPush,
}

const _: () = assert!(std::mem::size_of::<KdNode>() == 8);
const _: () = assert!(std::mem::size_of::<KdHeader>() == 48);
const _: () = assert!(std::mem::size_of::<TracePush>() <= 128);
const _: () = assert!(std::mem::size_of::<ShadePush>() <= 128);

// --- GPU builder (glsl/common.glsl, "GPU builder") ------------------------------------------------
/// Default bins per axis (glsl BUILD_BINS); the variants are 16, 32 and 64.
pub const BUILD_BINS: u32 = 32;
pub const BUILD_SMALL: u32 = 256;
/// uints per large node in the bins buffer for `bins` bins per axis (glsl BUILD_BIN_STRIDE).
pub const fn bin_stride(bins: u32) -> u32 {
    15 * bins + 8
}
pub const BUILD_BIN_STRIDE: u32 = bin_stride(BUILD_BINS);
pub const BUILD_FLAG_NO_EMPTY_CUT: u32 = 1;
pub const BUILD_FLAG_NO_TERMINATION: u32 = 2;
pub const BUILD_NONE: u32 = 0xFFFF_FFFF;

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
pub struct BuildNode {
    pub bmin: [f32; 4],
    pub bmax: [f32; 4],
    pub first_ref: u32,
    pub ref_count: u32,
    pub global_index: u32,
    pub depth: u32,
    pub bad_refines: u32,
    pub bin_slot: u32,
    pub axis: u32,
    pub split: f32,
    pub out_left: u32,
    pub out_right: u32,
    pub out_leaf: u32,
    pub out_child: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct BuildState {
    pub level_nodes: u32,
    pub level_refs: u32,
    pub total_nodes: u32,
    pub leaf_refs: u32,
    pub large_counter: u32,
    pub overflow: u32,
    pub depth: u32,
    pub valid_tris: u32,
    pub root_min: [u32; 4],
    pub root_max: [u32; 4],
    pub disp_refs: [u32; 4],
    pub disp_refs_scan: [u32; 4],
    pub disp_nodes_wg: [u32; 4],
    pub disp_nodes: [u32; 4],
    pub disp_nodes_scan: [u32; 4],
    pub level_stats: [[u32; 4]; 64],
}

impl BuildState {
    /// Byte offsets of the indirect-dispatch arguments inside the state buffer.
    pub const DISP_REFS: u64 = 64;
    pub const DISP_REFS_SCAN: u64 = 80;
    pub const DISP_NODES_WG: u64 = 96;
    pub const DISP_NODES: u64 = 112;
    pub const DISP_NODES_SCAN: u64 = 128;
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, Default)]
pub struct BuildPush {
    pub tri_count: u32,
    pub max_depth: u32,
    pub n_source: u32,
    pub max_groups_x: u32,
    pub cap_refs: u32,
    pub cap_level_nodes: u32,
    pub cap_nodes: u32,
    pub cap_leaf_refs: u32,
    pub cap_large: u32,
    pub max_leaf_refs: u32,
    pub cost_traversal: f32,
    pub cost_intersect: f32,
    pub empty_bonus: f32,
    pub flags: u32,
    pub vertex_count: u32,
    pub pad: u32,
}

const _: () = assert!(std::mem::size_of::<BuildNode>() == 80);
const _: () = assert!(std::mem::offset_of!(BuildState, disp_refs) as u64 == BuildState::DISP_REFS);
const _: () = assert!(std::mem::offset_of!(BuildState, disp_nodes_scan) as u64 == BuildState::DISP_NODES_SCAN);
const _: () = assert!(std::mem::size_of::<BuildPush>() == 64);
