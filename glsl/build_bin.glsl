// build_bin.comp: per reference of a large node with a bin slot (not those binned inline by their
// split workgroup, BUILD_BIN_INLINE), count its bounds into the node's bins on all three
// axes (starts by bin of min, ends by bin of max, flat-on-a-plane separately) and track the exact
// bounds of the node's references. A workgroup whose 256 references all belong to one node (the usual
// case near the root, where contention would hurt) adds up in shared memory (the bounds, which
// every reference updates, by subgroup first) and flushes once.
#extension GL_KHR_shader_subgroup_arithmetic : require
layout(local_size_x = 256) in;
#include "build_common.glsl"

shared uint s_bins[BUILD_BIN_STRIDE];
shared uint s_first_node;
shared bool s_uniform;

// (the node's bounds: this lane's in blo / bhi, for BIN_BOUNDS, where the workgroup is one node's)
void count_ref(uint tri, BuildNode nd, bool use_shared, inout uvec3 blo, inout uvec3 bhi) {
    vec3 lo = tri_min(tri), hi = tri_max(tri);
    uint base = nd.bin_slot * BUILD_BIN_STRIDE;
    for (uint a = 0u; a < 3u; ++a) {
        uvec4 cnt, mx;
        uvec2 v;
        if (!bin_events(nd, lo, hi, a, cnt, mx, v)) continue;
        if (use_shared) {
            BIN_COUNT(s_bins, 0u, cnt, mx, v)
            blo[a] = v.x;
            bhi[a] = v.y;
        } else {
            BIN_COUNT(bins, base, cnt, mx, v)
            atomicMax(bins[base + mx.x], v.x);
            atomicMax(bins[base + mx.y], v.y);
        }
    }
}

void main() {
    uint n = st.level_refs;
    uint g0 = group_id() * 256u;
    if (g0 >= n) return;
    // (dispatched directly, `Tuning::direct_levels_max`, on a level without slotted large nodes,
    // whose indirect arguments give no workgroups)
    uint direct_only = BUILD_FLAG_DIRECT_LEVELS | BUILD_FLAG_NO_ZERO_SKIP;
    if ((pc.flags & direct_only) == BUILD_FLAG_DIRECT_LEVELS && st.level_large == 0u) return;
    uint i = g0 + gl_LocalInvocationID.x;
    if (gl_LocalInvocationID.x == 0u) {
        uint a = cur_node[g0], b = cur_node[min(g0 + 255u, n - 1u)];
        s_first_node = a;
        // (a node binned inline, BUILD_BIN_INLINE, has no slot: its references count nowhere here)
        s_uniform = a == b && level[a].bin_slot < pc.cap_large;
    }
    for (uint k = gl_LocalInvocationID.x; k < BUILD_BIN_STRIDE; k += 256u) s_bins[k] = 0u;
    barrier();
    bool uni = s_uniform;
    uvec3 blo = uvec3(0u), bhi = uvec3(0u);
    if (i < n) {
        uint node = cur_node[i];
        BuildNode nd = level[node];
        if (nd.bin_slot < pc.cap_large) count_ref(cur_tri[i], nd, uni, blo, bhi);
    }
    if (!uni) return;
    BIN_BOUNDS(s_bins, 0u, blo, bhi)
    barrier();
    uint base = level[s_first_node].bin_slot * BUILD_BIN_STRIDE;
    for (uint k = gl_LocalInvocationID.x; k < BUILD_BIN_STRIDE; k += 256u) {
        uint v = s_bins[k];
        if (v != 0u) {
            if (k >= BUILD_SNAP_BASE) atomicMax(bins[base + k], v);
            else atomicAdd(bins[base + k], v);
        }
    }
}
