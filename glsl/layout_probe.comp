#version 460
// layout_probe.comp: writes one of each shared struct with distinct field values, so a test can read
// them back through the Rust mirrors and catch any layout drift (see src/gpu_types.rs).
#include "common.glsl"

layout(local_size_x = 1) in;
layout(std430, binding = 0) writeonly buffer Out {
    KdNode node;
    uint pad_node0;
    uint pad_node1;
    KdHeader header;
    Ray ray;
    Hit hit;
    TracePush trace;
    ShadePush shade;
    BuildNode bnode;
    BuildPush bpush;
    BuildState bstate;
    KdMeshInfo mesh;
    KdInstance instance;
    KdInstanceGpu instance_gpu;
    TlasHeader tlas;
    TlasNode tlas_node;
    InstanceHit ihit;
    TlasPush tpush;
};

uint k = 105u;
uint w() { return k++; }
uvec4 w4() { uvec4 v = uvec4(k, k + 1u, k + 2u, k + 3u); k += 4u; return v; }

void main() {
    node = KdNode(1u, 2u);
    pad_node0 = 3u; pad_node1 = 4u;
    header = KdHeader(vec4(5, 6, 7, 8), vec4(9, 10, 11, 12), 13u, 14u, 15u, 16u);
    ray = Ray(vec4(17, 18, 19, 20), vec4(21, 22, 23, 24));
    hit = Hit(25.0, 26u, 27.0, 28.0);
    trace = TracePush(vec4(29, 30, 31, 32), vec4(33, 34, 35, 36), vec4(37, 38, 39, 40), vec4(41, 42, 43, 44),
                      45u, 46u, 47u, 48u, 49u, 50u, 51u, 52u);
    shade = ShadePush(vec4(53, 54, 55, 56), vec4(57, 58, 59, 60), 61u, 62u, 63u, 64u,
                      1001u, 1002u, 1003u, 1004u);
    bnode = BuildNode(vec4(65, 66, 67, 68), vec4(69, 70, 71, 72), 73u, 74u, 75u, 76u, 77u, 78u, 79u, 80.0);
    bpush = BuildPush(85u, 86u, 87u, 88u, 89u, 90u, 91u, 92u, 93u, 94u, 95.0, 96.0, 97.0,
                      98u, 99u, 100u, 101u, 102u, 103u, 104u, 105u, 1005u, 1006u, 1007u);
    // BuildState: each 32-bit word gets the next number, in declaration order
    bstate.level_nodes = w(); bstate.level_refs = w(); bstate.total_nodes = w(); bstate.leaf_refs = w();
    bstate.large_counter = w(); bstate.overflow = w(); bstate.depth = w(); bstate.valid_tris = w();
    bstate.root_min = w4(); bstate.root_max = w4(); bstate.disp_refs = w4(); bstate.disp_refs_scan = w4();
    bstate.disp_split_wg = w4(); bstate.disp_nodes = w4(); bstate.disp_nodes_scan = w4();
    for (uint i = 0u; i < 64u; ++i) bstate.level_stats[i] = w4();
    bstate.disp_bin = w4();
    bstate.group_nodes = w(); bstate.group_next = w(); bstate.mid_nodes = w(); bstate.mid_next = w();
    bstate.disp_split_mid = w4();
    bstate.level_large = w(); bstate.subtrees = w(); bstate.subtree_depth = w(); bstate.subtree_node_base = w();
    bstate.disp_subtree = w4(); bstate.disp_subtree_scan = w4();
    bstate.subtree_ref_base = w(); bstate.scan_ticket = w(); bstate.scan_base = w(); bstate.groups_done = w();
    for (uint i = 0u; i < 64u; ++i) bstate.level_lists[i] = w4();
    bstate.scratch_nodes = w(); bstate.scratch_refs = w(); bstate.treelet_level_nodes = w(); bstate.treelet_pairs = w();
    bstate.disp_end = w4();
    bstate.disp_subtree_kept = w4(); bstate.disp_subtree_rebuild = w4();
    bstate.subtree_rebuilds = w(); bstate.root_refs = w(); bstate.paused_nodes = w();
    bstate.paused_refs = w(); bstate.paused_large = w(); bstate.paused_group = w(); bstate.paused_mid = w();
    for (uint i = 0u; i < 12u; ++i) bstate.subtree_clock[i] = w();
    bstate.state_pad = w();
    // the two-level scene's structs, numbered on (floats hold the same small integers)
    mesh = KdMeshInfo(vec4(w4()), vec4(w4()), w(), w(), w(), w(), w(), w(), w(), w());
    instance = KdInstance(vec4(w4()), vec4(w4()), vec4(w4()), w(), w(), w(), w());
    instance_gpu = KdInstanceGpu(vec4(w4()), vec4(w4()), vec4(w4()), vec4(w4()), vec4(w4()), vec4(w4()),
                                 vec4(w4()), vec4(w4()), w(), w(), w(), w());
    tlas = TlasHeader(vec4(w4()), vec4(w4()), w4(), w4(), w(), w(), w(), w());
    tlas_node = TlasNode(vec4(w4()), vec4(w4()), vec4(w4()), vec4(w4()));
    ihit = InstanceHit(float(w()), w(), float(w()), float(w()), w(), w(), w(), w());
    tpush = TlasPush(w(), w(), w(), w(), w(), w(), w(), w());
}
