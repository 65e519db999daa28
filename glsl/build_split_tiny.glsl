#extension GL_EXT_control_flow_attributes : require
// build_split_tiny.glsl (build_split_tiny, and with SPLIT_RANKS build_split_tiny_ranked): decides
// every node not on the group list (see needs_group): subtree roots (left to build_subtree),
// leaves, and nodes of at most pc.tiny_refs references, by the same exact sweep as the workgroup
// kernel's small path (same candidates, same costs, ties to the first).
// A workgroup takes 64 consecutive nodes, TINY_LANES = workgroup size / 64 lanes each (the size is
// specialization constant 0, Tuning::tiny_wg: 64, 256 or 512): lane l sweeps the candidates of
// references l, l + TINY_LANES, ... in candidate order, counting each over all the node's
// references, and a reduction over the node's lanes in shared memory keeps the lowest cost, ties to
// the lowest candidate index: the first minimum of the one-thread sweep, so every lane count gives
// the same tree. With one lane a node's sweep is ~6 n^2 dependent steps in one thread, and a level
// of only tiny nodes waits for its slowest (about one warp per multiprocessor: latency, not work).
// The node's bounds on one axis sit in registers (loops unrolled to BUILD_TINY_MAX).
layout(local_size_x_id = 0, local_size_x = 64) in;
#include "build_common.glsl"

#define TINY_WG gl_WorkGroupSize.x
#define TINY_LANES (TINY_WG / 64u)
shared float s_cost[TINY_WG];
shared uint s_cand[TINY_WG];
shared float s_pos[TINY_WG];

void main() {
    uint t = gl_LocalInvocationID.x;
    uint lane = t % TINY_LANES;
    uint j = group_id() * 64u + t / TINY_LANES;
    // a workgroup past the level's nodes leaves at once (uniform: the same for all its
    // invocations; directly dispatched levels, `Tuning::direct_levels_max`, have many such);
    // every other invocation reaches the reduction's barriers: no early return
    if (group_id() * 64u >= st.level_nodes) return;
    bool sweep = false, try_split = false;
    BuildNode nd;
    if (j < st.level_nodes) {
        nd = level[j];
        if (!needs_group(nd)) {
            if (is_subtree(nd)) {
                if (lane == 0u) level[j].axis = BUILD_AXIS_SUBTREE;   // decided by build_subtree
            } else {
                sweep = true;
                try_split = worth_splitting(nd);
            }
        }
    }
    float best = 3.4e38;
    uint best_c = 0xFFFFFFFFu;
    float best_x = 0.0;
    if (sweep && try_split) {
        uint n = nd.ref_count;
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
            for (uint r = lane; r < n; r += TINY_LANES) {
                // (r differs between lanes: picked by an unrolled select, so the arrays stay in
                // registers instead of going to local memory for a dynamic index)
                float rlo = 0.0, rhi = 0.0;
                [[unroll]] for (uint q = 0u; q < BUILD_TINY_MAX; ++q) {
                    if (q == r) { rlo = blo[q]; rhi = bhi[q]; }
                }
                for (uint side_ = 0u; side_ < 2u; ++side_) {
                    float x = side_ == 0u ? rlo : rhi;
                    if (!(x > lo && x < hi)) continue;
                    uint nb = 0u, na = 0u;
                    [[unroll]] for (uint q = 0u; q < BUILD_TINY_MAX; ++q) {
                        if (q >= n) break;
                        bvec2 side = classify(blo[q], bhi[q], x);
                        nb += side.x ? 1u : 0u;
                        na += side.y ? 1u : 0u;
                    }
                    float cost = sah(ext, a, lo, hi, x, nb, na, inv_area);
                    // (this lane's candidates come in increasing index: ties keep the first)
                    if (cost < best) { best = cost; best_c = a * 2u * n + 2u * r + side_; best_x = x; }
                }
            }
        }
    }
    if (TINY_LANES > 1u) {
        s_cost[t] = best;
        s_cand[t] = best_c;
        s_pos[t] = best_x;
        barrier();
        for (uint off = TINY_LANES / 2u; off > 0u; off >>= 1u) {
            if (lane < off) {
                float c2 = s_cost[t + off];
                uint k2 = s_cand[t + off];
                if (c2 < s_cost[t] || (c2 == s_cost[t] && k2 < s_cand[t])) {
                    s_cost[t] = c2;
                    s_cand[t] = k2;
                    s_pos[t] = s_pos[t + off];
                }
            }
            barrier();
        }
        best = s_cost[t];
        best_c = s_cand[t];
        best_x = s_pos[t];
    }
    if (sweep && lane == 0u) {
        uint axis = decide_split(j, nd, try_split, false, best, best_c, best_x);
#ifdef SPLIT_RANKS
        if (axis < 3u) {
            // (a ranked level, build_common.glsl: the node's references' ranks left and right, and
            // its totals, by its first lane; at most tiny_refs of them)
            uint n = nd.ref_count;
            uvec2 run = uvec2(0u);
            [[unroll]] for (uint q = 0u; q < BUILD_TINY_MAX; ++q) {
                if (q >= n) break;
                uint tri = cur_tri[nd.first_ref + q];
                bvec2 side = classify(tri_bounds[2u * tri][axis], tri_bounds[2u * tri + 1u][axis], best_x);
                scan_refs[nd.first_ref + q] = run;
                run += uvec2(side.x ? 1u : 0u, side.y ? 1u : 0u);
            }
            scan_nodes[j] = uvec4(run, 0u, 0u);
        }
#endif
    }
}
