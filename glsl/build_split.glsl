// build_split.comp: one workgroup per active node chooses its split by the SAH over all three axes,
// or makes it a leaf (no split beats the leaf cost after pbrt's three bad refines, too few
// references, or the depth cap).
// * large nodes (> BUILD_SMALL refs): candidates are the BINS-1 bin planes per axis, counted from
//   the bins, plus empty-space cuts at the exact bounds of the node's references (Zhou et al. 2008);
//   the bins are zeroed after reading, ready for the next level;
// * small nodes: an exact sweep - every reference bound strictly inside the cell is a candidate,
//   counted against all references in shared memory (the same candidates as the CPU builder).
// Ties break by candidate order, so the choice is deterministic.
layout(local_size_x = 64) in;
#include "build_common.glsl"

shared uint s_bins[BUILD_BIN_STRIDE];
shared vec3 s_lo[BUILD_SMALL];
shared vec3 s_hi[BUILD_SMALL];
shared float s_cost[64];
shared uint s_cand[64];
shared float s_pos[64];

float sah(vec3 ext, uint a, float lo, float hi, float x, uint nb, uint na, float inv_area) {
    uint o1 = (a + 1u) % 3u, o2 = (a + 2u) % 3u;
    float cross_ = ext[o1] * ext[o2], perim = ext[o1] + ext[o2];
    float pb = 2.0 * (cross_ + (x - lo) * perim) * inv_area;
    float pa = 2.0 * (cross_ + (hi - x) * perim) * inv_area;
    float eb = (nb == 0u || na == 0u) ? pc.empty_bonus : 0.0;
    return pc.cost_traversal + pc.cost_intersect * (1.0 - eb) * (pb * float(nb) + pa * float(na));
}

void main() {
    uint j = group_id();
    if (j >= st.level_nodes) return;
    uint t = gl_LocalInvocationID.x;
    BuildNode nd = level[j];
    uint n = nd.ref_count;
    vec3 ext = max(nd.bmax.xyz - nd.bmin.xyz, vec3(0.0));
    float area = cell_area(ext);
    bool large = nd.bin_slot != BUILD_NONE && nd.bin_slot < pc.cap_large;
    bool try_split = n > pc.max_leaf_refs && nd.depth < pc.max_depth && area > 0.0;

    float best = 3.4e38;
    uint best_c = 0xFFFFFFFFu;
    float best_x = 0.0;
    if (large) {
        uint base = nd.bin_slot * BUILD_BIN_STRIDE;
        for (uint k = t; k < BUILD_BIN_STRIDE; k += 64u) { s_bins[k] = bins[base + k]; bins[base + k] = 0u; }
    } else if (try_split) {
        for (uint k = t; k < n && k < BUILD_SMALL; k += 64u) {
            uint tri = cur_tri[nd.first_ref + k];
            s_lo[k] = tri_min(tri);
            s_hi[k] = tri_max(tri);
        }
    }
    barrier();
    if (try_split) {
        float inv_area = 1.0 / area;
        if (large) {
            // 3 x (BINS - 1) bin planes, then 6 empty-space cuts
            // 3 x (BINS - 1) bin planes, 6 empty-space cuts, 6 x BINS snapped event positions
            uint ncand = 3u * (BUILD_BINS - 1u) + 6u + 6u * BUILD_BINS;
            for (uint c = t; c < ncand; c += 64u) {
                uint a, nb = 0u, na = 0u;
                float x;
                if (c < 3u * (BUILD_BINS - 1u)) {
                    a = c / (BUILD_BINS - 1u);
                    uint k = c % (BUILD_BINS - 1u) + 1u;
                    float lo = nd.bmin[a], hi = nd.bmax[a];
                    if (!(hi > lo)) continue;
                    x = bin_plane(lo, hi, k);
                    if (!(x > lo && x < hi)) continue;
                    for (uint b = 0u; b < k; ++b) nb += s_bins[(a * 3u) * BUILD_BINS + b];
                    for (uint b = k; b < BUILD_BINS; ++b) na += s_bins[(a * 3u + 1u) * BUILD_BINS + b];
                    uint on = s_bins[(a * 3u + 2u) * BUILD_BINS + k];
                    nb += on; na += on;
                } else if (c >= 3u * (BUILD_BINS - 1u) + 6u) {
                    // a snapped candidate: the smallest min (kind 0) or largest max (kind 1) in bin b.
                    // One side's count is exact, the other an upper bound (refs of bin b itself).
                    uint e = c - 3u * (BUILD_BINS - 1u) - 6u;
                    a = e / (2u * BUILD_BINS);
                    uint kind = (e / BUILD_BINS) & 1u;
                    uint b = e % BUILD_BINS;
                    float lo = nd.bmin[a], hi = nd.bmax[a];
                    uint raw = s_bins[BUILD_SNAP_BASE + (a * 2u + kind) * BUILD_BINS + b];
                    if (raw == 0u) continue;
                    x = kind == 0u ? o2f(~raw) : o2f(raw);
                    if (!(x > lo && x < hi)) continue;
                    uint split_bin = kind == 0u ? b : b + 1u;   // starts below it and ends from it on
                    for (uint q = 0u; q < split_bin; ++q) nb += s_bins[(a * 3u) * BUILD_BINS + q];
                    for (uint q = kind == 0u ? b : b + 1u; q < BUILD_BINS; ++q) na += s_bins[(a * 3u + 1u) * BUILD_BINS + q];
                    // the ablation without empty-space cuts masks the snapped ones that are
                    if ((pc.flags & BUILD_FLAG_NO_EMPTY_CUT) != 0u && (nb == 0u || na == 0u)) continue;
                } else {
                    if ((pc.flags & BUILD_FLAG_NO_EMPTY_CUT) != 0u) continue;
                    uint e = c - 3u * (BUILD_BINS - 1u);
                    a = e / 2u;
                    float lo = nd.bmin[a], hi = nd.bmax[a];
                    uint raw = s_bins[BUILD_BOUNDS_BASE + a * 2u + (e & 1u)];
                    if (raw == 0u) continue;
                    x = (e & 1u) == 0u ? o2f(~raw) : o2f(raw);
                    if (!(x > lo && x < hi)) continue;
                    // everything lies on one side of the cut (flat refs exactly at x aside)
                    if ((e & 1u) == 0u) { nb = 0u; na = n; } else { nb = n; na = 0u; }
                }
                float cost = sah(ext, a, nd.bmin[a], nd.bmax[a], x, nb, na, inv_area);
                if (cost < best) { best = cost; best_c = c; best_x = x; }
            }
        } else {
            uint m = min(n, BUILD_SMALL);
            uint ncand = 6u * m;
            for (uint c = t; c < ncand; c += 64u) {
                uint a = c / (2u * m);
                uint r = (c % (2u * m)) >> 1u;
                float x = (c & 1u) == 0u ? s_lo[r][a] : s_hi[r][a];
                float lo = nd.bmin[a], hi = nd.bmax[a];
                if (!(x > lo && x < hi)) continue;
                uint nb = 0u, na = 0u;
                for (uint q = 0u; q < m; ++q) {
                    bvec2 side = classify(s_lo[q][a], s_hi[q][a], x);
                    nb += side.x ? 1u : 0u;
                    na += side.y ? 1u : 0u;
                }
                float cost = sah(ext, a, lo, hi, x, nb, na, inv_area);
                if (cost < best) { best = cost; best_c = c; best_x = x; }
            }
        }
    }
    s_cost[t] = best;
    s_cand[t] = best_c;
    s_pos[t] = best_x;
    barrier();
    if (t != 0u) return;
    for (uint q = 1u; q < 64u; ++q) {
        if (s_cost[q] < best || (s_cost[q] == best && s_cand[q] < best_c)) { best = s_cost[q]; best_c = s_cand[q]; best_x = s_pos[q]; }
    }
    uint axis = BUILD_AXIS_LEAF;
    uint bad = nd.bad_refines;
    if (try_split && best_c != 0xFFFFFFFFu) {
        float leaf_cost = pc.cost_intersect * float(n);
        if (best > leaf_cost) bad += 1u;
        bool leaf = ((best > 4.0 * leaf_cost && n < 16u) || bad >= 3u) && (pc.flags & BUILD_FLAG_NO_TERMINATION) == 0u;
        if (!leaf) {
            uint nb_ = 3u * (BUILD_BINS - 1u);
            axis = large ? (best_c < nb_ ? best_c / (BUILD_BINS - 1u)
                            : (best_c < nb_ + 6u ? (best_c - nb_) / 2u : (best_c - nb_ - 6u) / (2u * BUILD_BINS)))
                         : best_c / (2u * min(n, BUILD_SMALL));
        }
    }
    level[j].axis = axis;
    level[j].split = best_x;
    level[j].bad_refines = bad;
}
