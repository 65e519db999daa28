// build_bin.comp: per reference of a large node, count its bounds into the node's bins on all three
// axes (starts by bin of min, ends by bin of max, flat-on-a-plane separately) and track the exact
// bounds of the node's references. A workgroup whose 256 references all belong to one node (the usual
// case near the root, where contention would hurt) adds up in shared memory and flushes once.
layout(local_size_x = 256) in;
#include "build_common.glsl"

shared uint s_bins[BUILD_BIN_STRIDE];
shared uint s_first_node;
shared bool s_uniform;

void count_ref(uint tri, BuildNode nd, bool use_shared) {
    vec3 lo = tri_min(tri), hi = tri_max(tri);
    uint slot = nd.bin_slot;
    for (uint a = 0u; a < 3u; ++a) {
        float clo = nd.bmin[a], chi = nd.bmax[a];
        if (!(chi > clo)) continue;
        float x0 = max(lo[a], clo), x1 = min(hi[a], chi);
        uint b0 = bin_of_min(clo, chi, x0);
        uint b1 = bin_of_max(clo, chi, x1);
        bool on_plane = x0 == x1 && b0 > 0u && x0 == bin_plane(clo, chi, b0);
        uint i0 = (a * 3u + 0u) * BUILD_BINS + b0;
        uint i1 = (a * 3u + 1u) * BUILD_BINS + b1;
        uint i2 = (a * 3u + 2u) * BUILD_BINS + b0;
        uint j0 = BUILD_BOUNDS_BASE + a * 2u, j1 = j0 + 1u;
        uint k0 = BUILD_SNAP_BASE + (a * 2u) * BUILD_BINS + b0;        // smallest min in bin b0
        uint k1 = BUILD_SNAP_BASE + (a * 2u + 1u) * BUILD_BINS + b1;   // largest max in bin b1
        if (use_shared) {
            atomicAdd(s_bins[i0], 1u);
            atomicAdd(s_bins[i1], 1u);
            if (on_plane) atomicAdd(s_bins[i2], 1u);
            atomicMax(s_bins[j0], ~f2o(x0));
            atomicMax(s_bins[j1], f2o(x1));
            atomicMax(s_bins[k0], ~f2o(x0));
            atomicMax(s_bins[k1], f2o(x1));
        } else {
            uint base = slot * BUILD_BIN_STRIDE;
            atomicAdd(bins[base + i0], 1u);
            atomicAdd(bins[base + i1], 1u);
            if (on_plane) atomicAdd(bins[base + i2], 1u);
            atomicMax(bins[base + j0], ~f2o(x0));
            atomicMax(bins[base + j1], f2o(x1));
            atomicMax(bins[base + k0], ~f2o(x0));
            atomicMax(bins[base + k1], f2o(x1));
        }
    }
}

void main() {
    uint n = st.level_refs;
    uint g0 = group_id() * 256u;
    if (g0 >= n) return;
    uint i = g0 + gl_LocalInvocationID.x;
    if (gl_LocalInvocationID.x == 0u) {
        uint a = cur_node[g0], b = cur_node[min(g0 + 255u, n - 1u)];
        s_first_node = a;
        s_uniform = a == b && level[a].bin_slot != BUILD_NONE;
    }
    for (uint k = gl_LocalInvocationID.x; k < BUILD_BIN_STRIDE; k += 256u) s_bins[k] = 0u;
    barrier();
    bool uni = s_uniform;
    if (i < n) {
        uint node = cur_node[i];
        BuildNode nd = level[node];
        if (nd.bin_slot != BUILD_NONE && nd.bin_slot < pc.cap_large) count_ref(cur_tri[i], nd, uni);
    }
    if (!uni) return;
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
