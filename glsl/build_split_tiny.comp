#version 460
#extension GL_EXT_control_flow_attributes : require
// build_split_tiny.comp: one thread per node decides every node not on the group list (see
// needs_group): subtree roots (left to build_subtree), leaves, and nodes of at most pc.tiny_refs
// references, by the same exact sweep as the
// workgroup kernel's small path (same candidates in the same order, same costs, ties to the first).
// The node's bounds on one axis sit in registers (loops unrolled to BUILD_TINY_MAX).
layout(local_size_x = 64) in;
#include "build_common.glsl"

void main() {
    uint j = thread_id();
    if (j >= st.level_nodes) return;
    BuildNode nd = level[j];
    if (needs_group(nd)) return;
    if (is_subtree(nd)) { level[j].axis = BUILD_AXIS_SUBTREE; return; }   // decided by build_subtree
    bool try_split = worth_splitting(nd);
    uint n = nd.ref_count;
    float best = 3.4e38;
    uint best_c = 0xFFFFFFFFu;
    float best_x = 0.0;
    if (try_split) {
        vec3 ext = max(nd.bmax.xyz - nd.bmin.xyz, vec3(0.0));
        float inv_area = 1.0 / cell_area(ext);
        uint tris[BUILD_TINY_MAX];
        [[unroll]] for (uint q = 0u; q < BUILD_TINY_MAX; ++q) tris[q] = q < n ? cur_tri[nd.first_ref + q] : 0u;
        for (uint a = 0u; a < 3u; ++a) {
            float lo = nd.bmin[a], hi = nd.bmax[a];
            float blo[BUILD_TINY_MAX], bhi[BUILD_TINY_MAX];
            [[unroll]] for (uint q = 0u; q < BUILD_TINY_MAX; ++q) {
                blo[q] = q < n ? tri_bounds[2u * tris[q]][a] : 0.0;
                bhi[q] = q < n ? tri_bounds[2u * tris[q] + 1u][a] : 0.0;
            }
            [[unroll]] for (uint r = 0u; r < BUILD_TINY_MAX; ++r) {
                if (r >= n) break;
                [[unroll]] for (uint side_ = 0u; side_ < 2u; ++side_) {
                    float x = side_ == 0u ? blo[r] : bhi[r];
                    if (!(x > lo && x < hi)) continue;
                    uint nb = 0u, na = 0u;
                    [[unroll]] for (uint q = 0u; q < BUILD_TINY_MAX; ++q) {
                        if (q >= n) break;
                        bvec2 side = classify(blo[q], bhi[q], x);
                        nb += side.x ? 1u : 0u;
                        na += side.y ? 1u : 0u;
                    }
                    float cost = sah(ext, a, lo, hi, x, nb, na, inv_area);
                    if (cost < best) { best = cost; best_c = a * 2u * n + 2u * r + side_; best_x = x; }
                }
            }
        }
    }
    decide_split(j, nd, try_split, false, best, best_c, best_x);
}
