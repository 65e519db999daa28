// common.glsl: every struct shared between Rust and GLSL, defined once here and mirrored by
// `#[repr(C)]` types in src/gpu_types.rs; the constants come from build.rs (shared_constants.glsl).
// The test `layout_probe` writes each struct from a shader and reads it back through the Rust type,
// so a drift in either definition fails a test.
#ifndef KD_COMMON_GLSL
#define KD_COMMON_GLSL
// the u32 constants, from build.rs's SHARED table (an engine gets the text as
// kdtree_vk::embed::SHARED_CONSTANTS_GLSL)
#include "shared_constants.glsl"

// --- kd-tree node: 8 bytes (pbrt-style, but both children explicit and adjacent) -----------------
// b & 3   : 0,1,2 = split axis of an interior node; 3 = leaf
// b >> 2  : interior: index of the below child (the above child is the next node); leaf: ref count
// a       : interior: split position (float bits); leaf: first index into the leaf-reference array
struct KdNode {
    uint a;
    uint b;
};

// Header at the front of the tree buffer; the nodes follow it.
struct KdHeader {
    vec4 bmin;        // root cell (xyz)
    vec4 bmax;
    uint node_count;
    uint ref_count;   // length of the leaf-reference array
    uint tri_count;   // triangles in the index buffer
    uint max_depth;
};

// A ray: origin, direction and the open interval (tmin, tmax) of accepted hits.
// The rule for hits near tmin, for every tracer here (trace.comp, the driver's pipeline in
// rt_trace.rgen, the CPU twin, the f64 brute force): a hit counts when tmin < t < tmax. Secondary
// rays (shade.comp) start at tmin = 0 from an origin moved off the surface (`offset_ray`), so the
// surface they leave is never within rounding of tmin and the driver's closed interval
// [tmin, tmax] picks the same hits.
struct Ray {
    vec4 org_tmin;
    vec4 dir_tmax;
};

// Result of a trace. Misses have prim == KD_MISS and t == -1.
struct Hit {
    float t;
    uint prim;
    float u;
    float v;
};


struct TracePush {
    vec4 eye;         // xyz camera position
    vec4 lower_left;  // direction through the corner of pixel (0, 0)
    vec4 du;          // step of one pixel along x
    vec4 dv;          // step of one pixel along y (downwards in the image)
    uint width;
    uint height;
    uint ray_count;
    uint mode;
    uint flags;
    uint mask;        // instanced scenes: an instance is tested when (its mask & mask) != 0
    uint pad1;
    uint pad2;
};

struct ShadePush {
    vec4 light;       // xyz point light position, w = intensity
    vec4 eye;         // xyz, w unused
    uint ray_count;
    uint width;
    uint height;
    uint flags;
    uint seed;        // diffuse rays (SHADE_FLAG_DIFFUSE): the random stream's seed
    uint pad0;
    uint pad1;
    uint pad2;
};

// --- two-level scenes: per-mesh kd-trees under a top level over instances ----------------------
// (glsl/kdtree_instances.glsl traverses them; glsl/tlas.glsl builds the top level)

// One mesh of a mesh set: where its tree, leaf references, triangles and vertices start in the
// set's concatenated buffers (node, reference and triangle ids in the tree stay the mesh's own).
struct KdMeshInfo {
    vec4 bmin;        // the tree's root cell (xyz); an empty mesh has bmin > bmax
    vec4 bmax;
    uint node_base;
    uint node_count;
    uint ref_base;    // also where its leaf triangles start (three cells a reference)
    uint ref_count;
    uint tri_base;
    uint tri_count;
    uint vert_base;
    uint vert_count;
};

// An instance as the engine writes it: object-to-world rows (world = M * (p, 1)), a mesh of the set,
// a visibility mask and a value of the engine's own.
struct KdInstance {
    vec4 row0;
    vec4 row1;
    vec4 row2;
    uint mesh;
    uint mask;
    uint custom;
    uint pad0;
};

// An instance as the top-level build prepares it for traversal.
struct KdInstanceGpu {
    vec4 w2o0;        // world-to-object rows
    vec4 w2o1;
    vec4 w2o2;
    vec4 o2w0;        // object-to-world rows, as the engine wrote them (the hit distance's refinement)
    vec4 o2w1;
    vec4 o2w2;
    vec4 bmin;        // world bounds, rounded outward; empty (+inf, -inf) for an invalid instance
    vec4 bmax;
    uint mesh;
    uint mask;
    uint custom;
    uint valid;       // 0: a bad transform or mesh id (never hit; TlasHeader::bad_instances counts it)
};

// At the front of the top-level buffer; its nodes follow.
struct TlasHeader {
    vec4 pad_a;       // (the root's bounds are its children's, in the root node)
    vec4 pad_b;
    uvec4 cmin;       // centroid bounds, order-preserving uint encoding (the Morton codes' frame)
    uvec4 cmax;
    uint instance_count;
    uint root;        // a node, or TLAS_LEAF | instance; TLAS_NONE with no instances
    uint bad_instances;
    uint mesh_count;
};

// A top-level node: both children's bounds, the child references in lmin.w and rmin.w (uint bits:
// a node index, or TLAS_LEAF | instance).
struct TlasNode {
    vec4 lmin;
    vec4 lmax;
    vec4 rmin;
    vec4 rmax;
};

// A hit in a two-level scene: the primitive is the instance's mesh's own triangle id.
struct InstanceHit {
    float t;
    uint prim;
    float u;
    float v;
    uint instance;
    uint pad0;
    uint pad1;
    uint pad2;
};

struct TlasPush {
    uint instance_count;
    uint n_pow2;      // sort length (power of two >= instance_count)
    uint k;           // bitonic stage
    uint j;           // bitonic step
    uint mesh_count;
    uint pad0;
    uint pad1;
    uint pad2;
};

// --- GPU builder -------------------------------------------------------------------------------
#ifndef BUILD_BINS
#define BUILD_BINS BUILD_TWIN_BINS   // bins per axis for large nodes (each variant defines it, build.rs)
#endif
// uints per large node: [0, 9B) 3 axes x (starts, ends, on-plane) x BINS counts; [9B, 15B) 3 axes x
// (smallest min, largest max) per bin, the exact event positions split candidates snap to;
// [15B, 15B + 6) the exact bounds of the node's references per axis; 2 pad
#define BUILD_SNAP_BASE (9u * BUILD_BINS)
#define BUILD_BOUNDS_BASE (15u * BUILD_BINS)
#define BUILD_BIN_STRIDE (15u * BUILD_BINS + 8u)

// One active node of the level being built.
struct BuildNode {
    vec4 bmin;            // cell
    vec4 bmax;
    uint first_ref;       // its references: [first_ref, first_ref + ref_count) of the level's arrays
    uint ref_count;
    uint global_index;    // index in the output tree
    uint depth;
    uint bad_refines;
    uint bin_slot;        // BUILD_NONE for small nodes
    uint axis;            // decision: 0..2 split axis, BUILD_AXIS_LEAF
    float split;
};

// Counters and indirect-dispatch arguments that stay on the GPU for the whole build.
struct BuildState {
    uint level_nodes;
    uint level_refs;
    uint total_nodes;
    uint leaf_refs;
    uint large_counter;
    uint overflow;        // bits: 0 refs, 1 level nodes, 2 tree nodes, 3 leaf refs (capacity: re-run
                          // larger); 4 index out of range, 5 non-finite vertex (bad input)
    uint depth;
    uint valid_tris;
    uvec4 root_min;       // order-preserving uint encoding of floats
    uvec4 root_max;
    uvec4 disp_refs;      // VkDispatchIndirectCommand for 256 threads per ref group
    uvec4 disp_refs_scan; // 1024 elements per group
    uvec4 disp_split_wg;  // one workgroup per node of the group list (large and mid-sized nodes)
    uvec4 disp_nodes;     // 64 nodes per group
    uvec4 disp_nodes_scan;
    uvec4 level_stats[64]; // per depth: nodes, refs, leaves, large (binned) nodes
    uvec4 disp_bin;       // the bin pass: as disp_refs, or no groups on a level without large nodes
    uint group_nodes;     // length of the current level's group list
    uint group_next;      // the next level's, counted up by emit
    uint mid_nodes;       // the same for the mid list (group_list[cap_level_nodes + i])
    uint mid_next;
    uvec4 disp_split_mid; // one workgroup per node of the mid list
    uint level_large;     // large nodes of the current level (bin slots handed out for it)
    uint subtrees;        // subtree roots listed so far (emit writes them in node-scan order)
    uint subtree_depth;   // deepest node build_subtree wrote
    uint subtree_node_base; // where build_subtree's nodes and leaf refs start (build_subtree_end)
    uvec4 disp_subtree;   // one workgroup per subtree root
    uvec4 disp_subtree_scan; // the scan over subtree roots (1024 per group)
    uint subtree_ref_base;
    uint scan_ticket;      // look-back scans: tickets handed out so far (build_scan_lb)
    uint scan_base;        // ticket of the current level's first reference-scan tile
    uint groups_done;      // workgroups done with a dispatch that last_workgroup.glsl counts
    uvec4 level_lists[64]; // per depth: nodes on the group list that are not binned, on the mid
                           // list, subtree roots, 0
    uint scratch_nodes;    // subtree_once: scratch nodes and references the counting pass took
    uint scratch_refs;
    uint treelet_level_nodes; // the treelet pass (build_treelet.glsl): the levels' nodes L
    uint treelet_pairs;      // and the pairs it orders ((L - 1) / 2; 0: it does not run)
    uvec4 disp_end;        // build_emit_scatter: 256 nodes, then 256 refs per group
    uvec4 disp_subtree_kept;    // build_subtree_kept: the kept subtrees' copy (build_subtree_end)
    uvec4 disp_subtree_rebuild; // the write pass of the subtrees not kept (none: no workgroups)
    uint subtree_rebuilds;  // subtrees the counting pass could not keep
    uint root_refs;         // the subtree roots' references, at the end of tree_refs (the last root_refs)
    // a paused build (build_level_end.glsl): the next level's nodes, references, large nodes and
    // group and mid lists, which its continuation's level_init moves back (paused_nodes 0: none)
    uint paused_nodes;
    uint paused_refs;
    uint paused_large;
    uint paused_group;
    uint paused_mid;
    uint subtree_clock[12]; // st-clock (build_subtree.glsl SUBTREE_CLOCK): the counting pass's stages
    uint state_pad;
};

struct BuildPush {
    uint tri_count;
    uint max_depth;
    uint n_source;        // what a scan counts: 0 level refs, 1 level nodes, 2 tri_count, 3 subtree roots,
                          // 4 treelet pairs
    uint max_groups_x;
    uint cap_refs;
    uint cap_level_nodes;
    uint cap_nodes;
    uint cap_leaf_refs;
    uint cap_large;
    uint max_leaf_refs;
    float cost_traversal;
    float cost_intersect;
    float empty_bonus;
    uint flags;
    uint vertex_count;
    uint tiny_refs;       // nodes of at most this many refs (<= BUILD_TINY_MAX) split in one thread
    uint cap_subtrees;    // subtree roots the list holds
    uint mid_refs;        // nodes of at most this many refs (<= BUILD_MID_MAX) take build_split_mid
    uint bin_levels;      // levels recorded with a bin pass: a large node past them pauses the build
    uint levels_end;      // the first level not recorded in this submission: nodes for it pause the build
    uint bin_inline_max;  // large nodes of at most this many refs are binned by their split workgroup (0: none)
    uint dir_refs;        // directly dispatched levels: the refs, nodes and group | mid << 16 list nodes
    uint dir_nodes;       // a level's dispatches cover (a wider next level flags BUILD_OVF_BOUNDS)
    uint dir_lists;
};

#define KD_MAX_STEPS (1u << 22)

#endif
