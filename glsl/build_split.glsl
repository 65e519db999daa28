// build_split.comp: one workgroup per node of the group list (binned large nodes and small nodes too
// big for one thread; build_split_tiny decides the rest) chooses its split by the SAH over all three
// axes, or makes it a leaf (no split beats the leaf cost after pbrt's three bad refines, too few
// references, or the depth cap).
// * large nodes (> BUILD_SMALL refs): candidates are the BINS-1 bin planes per axis, counted from
//   the bins, plus empty-space cuts at the exact bounds of the node's references (Zhou et al. 2008)
//   and each bin's extreme event positions; the bin counts are prefix-summed first, so a candidate
//   costs O(1); the bins are zeroed after reading, ready for the next level;
// * small nodes: an exact sweep - every reference bound strictly inside the cell is a candidate
//   (the same candidates as the CPU builder), counted exactly: per axis the references' bounds are
//   sorted in shared memory (bitonic, as order-preserving uint keys; the short strides across
//   lanes, `sort_keys`), and a candidate's counts are
//   two binary searches. A flat reference (lo == hi on the axis) counts on both sides of a plane
//   through it: its left key is one below its position, its right key one above, so
//   #left = #(left keys < x) and #right = #(right keys > x) match the `classify` rule exactly.
// Ties break by candidate order, so the choice is deterministic.
// The mid variant (build_split_mid.comp: SPLIT_MID defined) takes the nodes of pc.tiny_refs+1 to
// pc.mid_refs refs from their own list, with fewer threads and less shared memory, so many more
// workgroups fit on a multiprocessor than with the big variant's. The big variant's
// workgroup size is a specialization constant: a level's split waits for its slowest node, a sweep
// over up to BUILD_SMALL references, so more threads per node shorten the level.
// The counting mid variant (build_split_mid_count.comp: SPLIT_COUNT defined, `Tuning::mid_count`)
// skips the sort: the node's bounds stay in shared memory as floats and each thread takes
// candidates c = t, t + SPLIT_WG, ... (the same numbering) and counts each over all m references
// by `classify`, like build_split_tiny: 6 m^2 compares spread over the workgroup and no barrier
// between load and reduction, where the sort takes ~lp^2 / 2 dependent stages (36 at p = 256), each
// ending in a barrier. The counts are the sort's, so the tree is the same.
// the workgroup size is specialization constant 0 (GpuBuildParams::split_wg: 128, 256 or 512;
// mid_wg: 64, 128 or 256)
#extension GL_KHR_shader_subgroup_shuffle : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#define SPLIT_WG gl_WorkGroupSize.x
#if defined(SPLIT_COUNT) && !defined(SPLIT_MID)
#error "SPLIT_COUNT is a variant of the mid kernel"
#endif
#ifdef SPLIT_MID
#define SPLIT_SMALL BUILD_MID_MAX
layout(local_size_x_id = 0, local_size_x = 64) in;
#else
#define SPLIT_SMALL BUILD_SMALL
layout(local_size_x_id = 0, local_size_x = 128) in;
#endif
#include "build_common.glsl"

// one shared array for both paths: bins (large) or the sorted keys, 2 per axis (small)
#ifdef SPLIT_MID
#define SPLIT_SHARED (6u * SPLIT_SMALL)
#else
#define SPLIT_SHARED (BUILD_BIN_STRIDE > 6u * SPLIT_SMALL ? BUILD_BIN_STRIDE : 6u * SPLIT_SMALL)
#endif
shared uint s_mem[SPLIT_SHARED];
// prefix sums: s_pre[a][k] = starts in bins < k, s_suf[a][k] = ends in bins >= k (k = 0..BINS)
#ifdef SPLIT_MID
#define SPLIT_PRE 1u   // no binned nodes here
#else
#define SPLIT_PRE (BUILD_BINS + 1u)
#endif
shared uint s_pre[3][SPLIT_PRE];
shared uint s_suf[3][SPLIT_PRE];
// the final reduction reuses s_mem (3 words a subgroup: its lowest cost, candidate, position), so
// the shared memory does not grow with the workgroup size
#define S_COST(i) s_mem[i]
#define S_CAND(i) s_mem[SPLIT_WG + (i)]
#define S_POS(i) s_mem[2u * SPLIT_WG + (i)]

// float -> uint with the same order as float comparison (-0 and +0 one key)
uint okey(float x) {
    uint u = floatBitsToUint(x);
    return u == 0x80000000u ? f2o(0.0) : f2o(x);
}
// number of keys < key (strict) / <= key in sorted array `arr` of length p
uint count_below(uint arr, uint p, uint key) {
    uint lo = 0u, len = p, base = arr * SPLIT_SMALL;
    while (len > 0u) {
        uint half_ = len >> 1u;
        if (s_mem[base + lo + half_] < key) { lo += half_ + 1u; len -= half_ + 1u; } else len = half_;
    }
    return lo;
}
uint count_at_most(uint arr, uint p, uint key) {
    uint lo = 0u, len = p, base = arr * SPLIT_SMALL;
    while (len > 0u) {
        uint half_ = len >> 1u;
        if (s_mem[base + lo + half_] <= key) { lo += half_ + 1u; len -= half_ + 1u; } else len = half_;
    }
    return lo;
}

// A reference's two keys on an axis from its bounds there: the left key one below a flat
// reference's position, the right key one above (the header's rule; both sweeps take these)
uvec2 sweep_keys(float lo, float hi) {
    uint flat_ = lo == hi ? 1u : 0u;
    return uvec2(okey(lo) - flat_, okey(hi) + flat_);
}

#ifdef SPLIT_BUCKET
// The bucketed sweep (`Tuning::bucket_sweep`): the sorted sweep's candidates and counts without
// the sort. Per axis the references' left and right keys (the sort's keys) fall in SB_BINS bins
// of the cell (sb_bin: monotone in the key, so every key of a lower bin is lower); a counting
// sort puts each bin's keys together, and a candidate's counts are the keys of the bins below
// (above) it plus those of its own bin below (above) it: the sort's exact counts, so the same
// costs and the same tree. Before the candidates, each bin's lower bound of its candidates' costs
// (sah_span from its lowest and highest candidate, the counts of the bins below and above) is
// checked against the lowest upper bound of any bin's: a bin whose bound is above it holds no
// candidate as cheap as the best (ties included), so its candidates are not counted.
// (128 bins in the group kernel, 64 in the mid kernel: fewer keys a bin to count a candidate
// against, measured no slower than 64 and 32 on any scene, BENCHMARKS.md, thirty-ninth session;
// 64 in the 128-bin group kernel, whose bins take the shared memory lavapipe's 32 KiB leaves)
#ifdef SPLIT_MID
#define SB_BINS 64u
#elif BUILD_BINS > 64
#define SB_BINS 64u
#else
#define SB_BINS 128u
#endif
// axis a, bin b: kind 0 / 1: the left / right keys' count, then its bin's start (exclusive
// prefix), then its end (the counting sort's cursor); kind 2: the lowest candidate key (order
// key of a float), kind 3: the highest, then the bin's lower bound (f2o) or 0xFFFFFFFF (none)
shared uint s_sb[12u * SB_BINS];
shared uint s_ub;   // f2o of the lowest upper bound (0xFFFFFFFF, a NaN, where none: no pruning)
// A node whose surviving bins would take more compares than SB_HEAVY times the sort's
// compare-exchanges (bins of many equal keys: a bin of k keys costs ~k^2) is swept sorted, the
// bounds' pruning kept: the same counts either way
#define SB_HEAVY 2u
shared uint s_work;   // the surviving bins' sum of k^2
#ifdef SPLIT_MID
// (the mid kernel: the node's references' bounds, kept by the bins pass for the counting sort and
// the candidates, which it takes a thread a candidate: 6m over the workgroup, not 6 a reference)
#define SB_SPREAD
shared float s_rlo[3][SPLIT_SMALL];
shared float s_rhi[3][SPLIT_SMALL];
#endif
#define SB(a, kind, b) s_sb[((a) * 4u + (kind)) * SB_BINS + (b)]

// The bin of a key on an axis of the cell from lo with SB_BINS / width `scale` (0: one bin):
// `precise`, so every call computes the same bin for a key
uint sb_bin(uint key, float lo, float scale) {
    if (!(scale > 0.0)) return 0u;
    precise float t = (o2f(key) - lo) * scale;
    return t >= float(SB_BINS - 1u) ? SB_BINS - 1u : (t > 0.0 ? uint(t) : 0u);
}
#endif

#ifdef SPLIT_BUCKET
// The counts of a candidate plane at `key` in bin b of axis a: references below it (nb) and above
// it (na), from the node's sorted keys where it is heavy (p = 2^lp of them), else the keys of the
// bins below (above) and its own bin's below (above) it, in the counting sort's order
uvec2 sb_counts(uint a, uint b, uint key, uint m, uint p, bool heavy) {
    if (heavy) return uvec2(count_below(2u * a, p, key), m - count_at_most(2u * a + 1u, p, key));
    uint l0 = b > 0u ? SB(a, 0u, b - 1u) : 0u, l1 = SB(a, 0u, b);
    uint r0 = b > 0u ? SB(a, 1u, b - 1u) : 0u, r1 = SB(a, 1u, b);
    uint nb = l0, na = m - r1;
    for (uint q = l0; q < l1; ++q) nb += s_mem[(2u * a) * SPLIT_SMALL + q] < key ? 1u : 0u;
    for (uint q = r0; q < r1; ++q) na += s_mem[(2u * a + 1u) * SPLIT_SMALL + q] > key ? 1u : 0u;
    return uvec2(nb, na);
}
#endif

// The six arrays of the sort's keys of the node's m references (sweep_keys), padded to p with
// 0xFFFFFFFF
void fill_sort_keys(BuildNode nd, uint m, uint p) {
    for (uint k = gl_LocalInvocationID.x; k < p; k += SPLIT_WG) {
        vec3 lo = vec3(0.0), hi = vec3(0.0);
        if (k < m) { uint tri = cur_tri[nd.first_ref + k]; lo = tri_min(tri); hi = tri_max(tri); }
        for (uint a = 0u; a < 3u; ++a) {
            uvec2 key = k < m ? sweep_keys(lo[a], hi[a]) : uvec2(0xFFFFFFFFu);
            s_mem[(2u * a) * SPLIT_SMALL + k] = key.x;
            s_mem[(2u * a + 1u) * SPLIT_SMALL + k] = key.y;
        }
    }
}

// Bitonic sort of the six arrays of p = 2^lp keys each (s_mem[arr * SPLIT_SMALL + k]), ascending.
// Sizes and strides are powers of two, so the index arithmetic is shifts and masks. A
// compare-exchange of stride >= the subgroup size goes through shared memory, a barrier after
// each; the strides below it run in registers, across lanes (subgroupShuffleXor: element e of the
// six arrays laid end to end in lane e mod S), each run of them between one load, one store and
// one barrier: for p = 1024 and S = 32, 21 barriers instead of 55. Either way the sorted arrays are
// the same: a sort has one result. (Where the workgroup is no whole number of subgroups, every
// stride goes through shared memory; the `_shared` variants, SPLIT_SORT_SHARED, always do:
// `Tuning::register_sort` off, measured faster on the H100.)
void sort_keys(uint lp) {
    uint t = gl_LocalInvocationID.x;
    uint p = 1u << lp, lh = lp - 1u;   // p / 2 = 2^lh compare-exchanges per array and step
    uint S = gl_SubgroupSize, LS = findLSB(S);
#ifdef SPLIT_SORT_SHARED
    bool reg = false;   // the `_shared` variants: every stride through shared memory
#else
    bool reg = S >= 2u && SPLIT_WG % S == 0u;
#endif
    uint span = gl_NumSubgroups * S;   // elements one register step covers
    uint ls = 1u;
    while (ls <= lp) {
        uint lst = ls;
        for (; lst > 0u && (!reg || lst - 1u >= LS); --lst) {
            uint stride = 1u << (lst - 1u);
            for (uint e = t; e < (6u << lh); e += SPLIT_WG) {
                uint arr = e >> lh, i = e & ((1u << lh) - 1u);
                uint i0 = ((i >> (lst - 1u)) << lst) | (i & (stride - 1u)), i1 = i0 + stride;
                uint base = arr * SPLIT_SMALL;
                uint x = s_mem[base + i0], y = s_mem[base + i1];
                bool up = (i0 & (1u << ls)) == 0u;
                if ((x > y) == up) { s_mem[base + i0] = y; s_mem[base + i1] = x; }
            }
            barrier();
        }
        if (lst == 0u) { ++ls; continue; }
        // registers: this step's strides from 2^(lst - 1) down, then every following step whose
        // strides are all below S
        uint ls_end = ls;
        while (ls_end < lp && ls_end < LS) ++ls_end;
        for (uint j = 0u; j * span < (6u << lp); ++j) {
            uint e = (j * gl_NumSubgroups + gl_SubgroupID) * S + gl_SubgroupInvocationID;
            bool live = e < (6u << lp);
            uint k = e & (p - 1u);
            uint addr = (e >> lp) * SPLIT_SMALL + k;
            uint x = live ? s_mem[addr] : 0u;
            for (uint l2 = ls; l2 <= ls_end; ++l2) {
                for (uint q = l2 == ls ? lst : l2; q > 0u; --q) {
                    uint stride = 1u << (q - 1u);
                    uint y = subgroupShuffleXor(x, stride);
                    // the lower of the pair keeps the minimum where this run ascends
                    bool keep_min = ((k & stride) == 0u) == ((k & (1u << l2)) == 0u);
                    x = keep_min ? min(x, y) : max(x, y);
                }
            }
            if (live) s_mem[addr] = x;
        }
        barrier();
        ls = ls_end + 1u;
    }
}

#ifdef SPLIT_RANKS
#define RANK_PRE 8u
// Ranked levels (build_common.glsl; the `_ranked` variants, which the host records
// for those levels alone: the rank pass's registers would cost every other level's split kernels
// their occupancy, BENCHMARKS.md, thirty-sixth session): thread 0's decision, for the rank pass
shared uvec2 s_dec;

// On a ranked level, the ranks of node j's references among those going left and right
// (classify, in reference order) into scan_refs, its totals into scan_nodes[j]: a workgroup scan
// a chunk of SPLIT_WG references, each subgroup's sums through s_mem (free once thread 0 has
// decided). In uniform control flow, after thread 0 wrote s_dec.
// (The node's record as the sweep had it: reading its range again costs a load's latency on
// every ranked level's critical path.)
void rank_refs(uint j, BuildNode nd) {
    uint first = nd.first_ref, n = nd.ref_count;
    barrier();
    uint axis = s_dec.x;
    float split = uintBitsToFloat(s_dec.y);
    if (axis >= 3u) return;   // (a leaf: uniform)
    uint t = gl_LocalInvocationID.x;
    // the first RANK_PRE chunks' sides, 2 bits a chunk, from loads issued together (unrolled,
    // unconditional: a clamped index), so that the chunks' scans wait on one chain of loads
    // instead of one each; later chunks (a large node's) load as they go
    uint bits = 0u;
    [[unroll]] for (uint c = 0u; c < RANK_PRE; ++c) {
        uint k = c * SPLIT_WG + t;
        uint tri = cur_tri[first + min(k, n - 1u)];
        bvec2 side = classify(tri_min(tri)[axis], tri_max(tri)[axis], split);
        uint two = (side.x ? 1u : 0u) | (side.y ? 2u : 0u);
        bits |= k < n ? two << (2u * c) : 0u;
    }
    uvec2 run = uvec2(0u);
    for (uint b = 0u, c = 0u; b < n; b += SPLIT_WG, ++c) {
        uint k = b + t;
        uvec2 f = uvec2(0u);
        if (c < RANK_PRE) {
            f = uvec2((bits >> (2u * c)) & 1u, (bits >> (2u * c + 1u)) & 1u);
        } else if (k < n) {
            uint tri = cur_tri[first + k];
            bvec2 side = classify(tri_min(tri)[axis], tri_max(tri)[axis], split);
            f = uvec2(side.x ? 1u : 0u, side.y ? 1u : 0u);
        }
        uvec2 ex = subgroupExclusiveAdd(f), sum = subgroupAdd(f);
        if (subgroupElect()) {
            s_mem[2u * gl_SubgroupID] = sum.x;
            s_mem[2u * gl_SubgroupID + 1u] = sum.y;
        }
        barrier();
        uvec2 off = uvec2(0u), tot = uvec2(0u);
        for (uint sg = 0u; sg < gl_NumSubgroups; ++sg) {
            uvec2 w = uvec2(s_mem[2u * sg], s_mem[2u * sg + 1u]);
            off += sg < gl_SubgroupID ? w : uvec2(0u);
            tot += w;
        }
        barrier();
        if (k < n) scan_refs[first + k] = run + off + ex;
        run += tot;
    }
    if (t == 0u) scan_nodes[j] = uvec4(run, 0u, 0u);
}
#endif

void main() {
    uint g = group_id();
    uint t = gl_LocalInvocationID.x;
#ifdef SPLIT_MID
    if (g >= st.mid_nodes) return;
    uint j = group_list[pc.cap_level_nodes + g];
    BuildNode nd = level[j];
    if (!is_mid(nd)) return;   // (a list of every node, as the pass tests give, is allowed)
#else
    if (g >= st.group_nodes) return;
    uint j = group_list[g];
    BuildNode nd = level[j];
    if (!needs_group(nd) || is_mid(nd)) return;
#endif
    uint n = nd.ref_count;
    vec3 ext = max(nd.bmax.xyz - nd.bmin.xyz, vec3(0.0));
    float area = cell_area(ext);
    float inv_area = 1.0 / area;
#ifdef SPLIT_MID
    bool large = false;
#else
    bool large = is_large(nd);
#endif
    bool try_split = worth_splitting(nd);

    float best = 3.4e38;
    uint best_c = 0xFFFFFFFFu;
    float best_x = 0.0;
#ifndef SPLIT_MID
    if (large && nd.bin_slot == BUILD_BIN_INLINE) {
        // (at most pc.bin_inline_max references: this workgroup counts them into its bins, the
        // bin pass's counts, so its decision; their level needs no bin pass)
        for (uint k = t; k < BUILD_BIN_STRIDE; k += SPLIT_WG) s_mem[k] = 0u;
        barrier();
        // (the node's bounds, which every reference updates, kept by lane, then by subgroup)
        uvec3 blo = uvec3(0u), bhi = uvec3(0u);
        for (uint r = t; r < n; r += SPLIT_WG) {
            uint tri = cur_tri[nd.first_ref + r];
            vec3 rlo = tri_min(tri), rhi = tri_max(tri);
            for (uint a = 0u; a < 3u; ++a) {
                uvec4 cnt, mx;
                uvec2 v;
                if (!bin_events(nd, rlo, rhi, a, cnt, mx, v)) continue;
                BIN_COUNT(s_mem, 0u, cnt, mx, v)
                blo[a] = max(blo[a], v.x);
                bhi[a] = max(bhi[a], v.y);
            }
        }
        BIN_BOUNDS(s_mem, 0u, blo, bhi)
    } else if (large) {
        uint base = nd.bin_slot * BUILD_BIN_STRIDE;
        for (uint k = t; k < BUILD_BIN_STRIDE; k += SPLIT_WG) { s_mem[k] = bins[base + k]; bins[base + k] = 0u; }
    }
#endif
    uint m = min(n, SPLIT_SMALL);
    // the sort's length p = 2^lp >= m (its keys padded with 0xFFFFFFFF), where a sort runs
    uint lp = 1u;
    while ((1u << lp) < m) ++lp;
    uint p = 1u << lp;
#ifdef SPLIT_COUNT
    if (try_split) {
        for (uint k = t; k < m; k += SPLIT_WG) {
            uint tri = cur_tri[nd.first_ref + k];
            vec3 lo = tri_min(tri), hi = tri_max(tri);
            for (uint a = 0u; a < 3u; ++a) {
                s_mem[(2u * a) * SPLIT_SMALL + k] = floatBitsToUint(lo[a]);
                s_mem[(2u * a + 1u) * SPLIT_SMALL + k] = floatBitsToUint(hi[a]);
            }
        }
    }
#elif defined(SPLIT_BUCKET)
    vec3 sb_scale = vec3(0.0);
    // (the bounds need every term of the cost monotone: an intersection cost of at least 0 and an
    // empty bonus of 0 to 1)
    bool prune = pc.cost_intersect >= 0.0 && pc.empty_bonus >= 0.0 && pc.empty_bonus <= 1.0;
    bool heavy = false;
    float ub = 0.0;
    if (!large && try_split) {
        for (uint a = 0u; a < 3u; ++a) {
            float w = nd.bmax[a] - nd.bmin[a];
            sb_scale[a] = w > 0.0 ? min(float(SB_BINS) / w, 3.0e38) : 0.0;
        }
        for (uint k = t; k < 12u * SB_BINS; k += SPLIT_WG) s_sb[k] = ((k / SB_BINS) & 3u) == 2u ? 0xFFFFFFFFu : 0u;
        if (t == 0u) { s_ub = 0xFFFFFFFFu; s_work = 0u; }
        barrier();
        // the keys' bins, and each bin's lowest and highest candidate
        for (uint r = t; r < m; r += SPLIT_WG) {
            uint tri = cur_tri[nd.first_ref + r];
            vec3 rlo = tri_min(tri), rhi = tri_max(tri);
#ifdef SB_SPREAD
            for (uint a = 0u; a < 3u; ++a) { s_rlo[a][r] = rlo[a]; s_rhi[a][r] = rhi[a]; }
#endif
            for (uint a = 0u; a < 3u; ++a) {
                float lo = nd.bmin[a], hi = nd.bmax[a];
                uvec2 k = sweep_keys(rlo[a], rhi[a]);
                atomicAdd(SB(a, 0u, sb_bin(k.x, lo, sb_scale[a])), 1u);
                atomicAdd(SB(a, 1u, sb_bin(k.y, lo, sb_scale[a])), 1u);
                for (uint side_ = 0u; side_ < 2u; ++side_) {
                    float x = side_ == 0u ? rlo[a] : rhi[a];
                    if (!(x > lo && x < hi)) continue;
                    uint key = okey(x), b = sb_bin(key, lo, sb_scale[a]);
                    atomicMin(SB(a, 2u, b), key);
                    atomicMax(SB(a, 3u, b), key);
                }
            }
        }
        barrier();
        // each bin's start: six exclusive prefixes, a subgroup each (each lane SB_BINS / S bins in
        // a row, or one where the subgroup has at least SB_BINS lanes)
        for (uint k = gl_SubgroupID; k < 6u; k += gl_NumSubgroups) {
            uint a = k >> 1u, kind = k & 1u;
            uint per = max(1u, SB_BINS / gl_SubgroupSize), b0 = gl_SubgroupInvocationID * per;
            uint own = 0u;
            for (uint q = 0u; q < per; ++q) own += b0 + q < SB_BINS ? SB(a, kind, b0 + q) : 0u;
            uint acc = subgroupExclusiveAdd(own);
            for (uint q = 0u; q < per; ++q) {
                if (b0 + q < SB_BINS) { uint c = SB(a, kind, b0 + q); SB(a, kind, b0 + q) = acc; acc += c; }
            }
        }
        barrier();
        // each bin's bounds (its lower bound in place of its highest candidate), the lowest upper
        for (uint i = t; i < 3u * SB_BINS; i += SPLIT_WG) {
            uint a = i / SB_BINS, b = i % SB_BINS;
            uint kmin = SB(a, 2u, b), kmax = SB(a, 3u, b);
            if (kmin == 0xFFFFFFFFu) { SB(a, 3u, b) = 0xFFFFFFFFu; continue; }
            uint l0 = SB(a, 0u, b), l1 = b + 1u < SB_BINS ? SB(a, 0u, b + 1u) : m;
            uint r1 = b + 1u < SB_BINS ? SB(a, 1u, b + 1u) : m;
            uint r0 = SB(a, 1u, b);
            float lo = nd.bmin[a], hi = nd.bmax[a], xmin = o2f(kmin), xmax = o2f(kmax);
            // below the plane at least the keys of the lower bins, at most with this bin's; above
            // at least the keys of the higher bins (m - r1), at most with this bin's
            float lb = sah_span(ext, a, lo, hi, xmin, xmax, l0, m - r1, inv_area);
            float ub = sah_span(ext, a, lo, hi, xmax, xmin, l1, m - r0, inv_area);
            SB(a, 3u, b) = f2o(lb);
            if (prune) atomicMin(s_ub, f2o(ub));
        }
        barrier();
        // (a margin of a few ulps: the bounds hold bit for bit where the compiler keeps
        // `precise`, and no tie is lost where one rounds another way)
        ub = o2f(s_ub);
        ub += abs(ub) * 1.0e-6;
        // the surviving bins' compares
        for (uint i = t; i < 3u * SB_BINS; i += SPLIT_WG) {
            uint a = i / SB_BINS, b = i % SB_BINS;
            if (SB(a, 3u, b) == 0xFFFFFFFFu || o2f(SB(a, 3u, b)) > ub) continue;
            uint k = (b + 1u < SB_BINS ? SB(a, 0u, b + 1u) + SB(a, 1u, b + 1u) : 2u * m) - SB(a, 0u, b) - SB(a, 1u, b);
            atomicAdd(s_work, k * k);
        }
        barrier();
        heavy = s_work > SB_HEAVY * 3u * p * (lp * (lp + 1u) / 2u);
    }
    if (!large && try_split && heavy) {
        fill_sort_keys(nd, m, p);
        barrier();
        sort_keys(lp);
    } else if (!large && try_split) {
        // the counting sort: each bin's keys together (its cursor ends at its end)
        for (uint r = t; r < m; r += SPLIT_WG) {
#ifdef SB_SPREAD
            vec3 rlo = vec3(s_rlo[0][r], s_rlo[1][r], s_rlo[2][r]);
            vec3 rhi = vec3(s_rhi[0][r], s_rhi[1][r], s_rhi[2][r]);
#else
            uint tri = cur_tri[nd.first_ref + r];
            vec3 rlo = tri_min(tri), rhi = tri_max(tri);
#endif
            for (uint a = 0u; a < 3u; ++a) {
                float lo = nd.bmin[a];
                uvec2 k = sweep_keys(rlo[a], rhi[a]);
                s_mem[(2u * a) * SPLIT_SMALL + atomicAdd(SB(a, 0u, sb_bin(k.x, lo, sb_scale[a])), 1u)] = k.x;
                s_mem[(2u * a + 1u) * SPLIT_SMALL + atomicAdd(SB(a, 1u, sb_bin(k.y, lo, sb_scale[a])), 1u)] = k.y;
            }
        }
    }
#else
    if (!large && try_split) {
        fill_sort_keys(nd, m, p);
        barrier();
        sort_keys(lp);
    }
#endif
    barrier();
#ifndef SPLIT_MID
    if (large && t < 6u) {
        // thread t: axis t / 2, starts (even) or ends (odd)
        uint a = t >> 1u;
        uint acc = 0u;
        if ((t & 1u) == 0u) {
            s_pre[a][0] = 0u;
            for (uint b = 0u; b < BUILD_BINS; ++b) { acc += s_mem[(a * 3u) * BUILD_BINS + b]; s_pre[a][b + 1u] = acc; }
        } else {
            s_suf[a][BUILD_BINS] = 0u;
            for (uint b = BUILD_BINS; b > 0u; --b) {
                acc += s_mem[(a * 3u + 1u) * BUILD_BINS + b - 1u];
                s_suf[a][b - 1u] = acc;
            }
        }
    }
#endif
    barrier();
    if (try_split) {
#ifndef SPLIT_MID
        if (large) {
            // 3 x (BINS - 1) bin planes, 6 empty-space cuts, 6 x BINS snapped event positions
            uint ncand = 3u * (BUILD_BINS - 1u) + 6u + 6u * BUILD_BINS;
            for (uint c = t; c < ncand; c += SPLIT_WG) {
                uint a, nb = 0u, na = 0u;
                float x;
                if (c < 3u * (BUILD_BINS - 1u)) {
                    a = c / (BUILD_BINS - 1u);
                    uint k = c % (BUILD_BINS - 1u) + 1u;
                    float lo = nd.bmin[a], hi = nd.bmax[a];
                    if (!(hi > lo)) continue;
                    x = bin_plane(lo, hi, k);
                    if (!(x > lo && x < hi)) continue;
                    uint on = s_mem[(a * 3u + 2u) * BUILD_BINS + k];
                    nb = s_pre[a][k] + on;
                    na = s_suf[a][k] + on;
                } else if (c >= 3u * (BUILD_BINS - 1u) + 6u) {
                    // a snapped candidate: the smallest min (kind 0) or largest max (kind 1) in bin b.
                    // One side's count is exact, the other an upper bound (refs of bin b itself).
                    uint e = c - 3u * (BUILD_BINS - 1u) - 6u;
                    a = e / (2u * BUILD_BINS);
                    uint kind = (e / BUILD_BINS) & 1u;
                    uint b = e % BUILD_BINS;
                    float lo = nd.bmin[a], hi = nd.bmax[a];
                    uint raw = s_mem[BUILD_SNAP_BASE + (a * 2u + kind) * BUILD_BINS + b];
                    if (raw == 0u) continue;
                    x = kind == 0u ? o2f(~raw) : o2f(raw);
                    if (!(x > lo && x < hi)) continue;
                    // starts below the split bin; ends from bin b (kind 0) or b + 1 (kind 1) on
                    uint split_bin = kind == 0u ? b : b + 1u;
                    nb = s_pre[a][split_bin];
                    na = s_suf[a][split_bin];
                    // the ablation without empty-space cuts masks the snapped ones that are
                    if ((pc.flags & BUILD_FLAG_NO_EMPTY_CUT) != 0u && (nb == 0u || na == 0u)) continue;
                } else {
                    if ((pc.flags & BUILD_FLAG_NO_EMPTY_CUT) != 0u) continue;
                    uint e = c - 3u * (BUILD_BINS - 1u);
                    a = e / 2u;
                    float lo = nd.bmin[a], hi = nd.bmax[a];
                    uint raw = s_mem[BUILD_BOUNDS_BASE + a * 2u + (e & 1u)];
                    if (raw == 0u) continue;
                    x = (e & 1u) == 0u ? o2f(~raw) : o2f(raw);
                    if (!(x > lo && x < hi)) continue;
                    // everything lies on one side of the cut (flat refs exactly at x aside)
                    if ((e & 1u) == 0u) { nb = 0u; na = n; } else { nb = n; na = 0u; }
                }
                float cost = sah(ext, a, nd.bmin[a], nd.bmax[a], x, nb, na, inv_area);
                if (cost < best) { best = cost; best_c = c; best_x = x; }
            }
        } else
#endif
#ifdef SPLIT_COUNT
        {
            // thread per candidate c = a * 2m + 2r + side, in increasing order per thread
            for (uint c = t; c < 6u * m; c += SPLIT_WG) {
                uint a = c / (2u * m), r = (c >> 1u) % m, side_ = c & 1u;
                float lo = nd.bmin[a], hi = nd.bmax[a];
                float x = uintBitsToFloat(s_mem[(2u * a + side_) * SPLIT_SMALL + r]);
                if (!(x > lo && x < hi)) continue;
                uint nb = 0u, na = 0u, blo = (2u * a) * SPLIT_SMALL, bhi = blo + SPLIT_SMALL;
                for (uint q = 0u; q < m; ++q) {
                    bvec2 sd = classify(uintBitsToFloat(s_mem[blo + q]), uintBitsToFloat(s_mem[bhi + q]), x);
                    nb += sd.x ? 1u : 0u;
                    na += sd.y ? 1u : 0u;
                }
                float cost = sah(ext, a, lo, hi, x, nb, na, inv_area);
                if (cost < best) { best = cost; best_c = c; best_x = x; }
            }
        }
#else
        {
            // thread per reference: its six bounds are the candidates a * 2m + 2r + (0: min, 1: max)
            // (the bucketed sweep skips those of a bin whose lower bound is above the lowest upper
            // bound, `ub` with its margin)
#ifdef SB_SPREAD
            // candidate c = a * 2m + 2r + side, a thread each in turn (the same candidates and
            // counts as a thread a reference, so the same costs and the same winner)
            for (uint c = t; c < 6u * m; c += SPLIT_WG) {
                uint a = cand_axis(c, m), rs = c - a * 2u * m;
                uint r = rs >> 1u, side_ = rs & 1u;
                float lo = nd.bmin[a], hi = nd.bmax[a];
                float x = side_ == 0u ? s_rlo[a][r] : s_rhi[a][r];
                if (!(x > lo && x < hi)) continue;
                uint key = okey(x);
                uint b = sb_bin(key, lo, sb_scale[a]);
                if (o2f(SB(a, 3u, b)) > ub) continue;
                uvec2 cnt = sb_counts(a, b, key, m, p, heavy);
                float cost = sah(ext, a, lo, hi, x, cnt.x, cnt.y, inv_area);
                // (a thread's candidates come in increasing order: ties keep the first)
                if (cost < best) { best = cost; best_c = c; best_x = x; }
            }
#else
            for (uint r = t; r < m; r += SPLIT_WG) {
                uint tri = cur_tri[nd.first_ref + r];
                vec3 rlo = tri_min(tri), rhi = tri_max(tri);
                for (uint a = 0u; a < 3u; ++a) {
                    float lo = nd.bmin[a], hi = nd.bmax[a];
                    for (uint side_ = 0u; side_ < 2u; ++side_) {
                        float x = side_ == 0u ? rlo[a] : rhi[a];
                        if (!(x > lo && x < hi)) continue;
                        uint key = okey(x);
#ifdef SPLIT_BUCKET
                        // the keys of the bins below (above) and its own bin's below (above) it
                        uint b = sb_bin(key, lo, sb_scale[a]);
                        if (o2f(SB(a, 3u, b)) > ub) continue;
                        uvec2 cnt = sb_counts(a, b, key, m, p, heavy);
                        uint nb = cnt.x, na = cnt.y;
#else
                        uint nb = count_below(2u * a, p, key);
                        uint na = m - count_at_most(2u * a + 1u, p, key);
#endif
                        float cost = sah(ext, a, lo, hi, x, nb, na, inv_area);
                        uint c = a * 2u * m + 2u * r + side_;
                        // candidates come out of order per thread now: ties to the lower index
                        if (cost < best || (cost == best && c < best_c)) { best = cost; best_c = c; best_x = x; }
                    }
                }
            }
#endif
        }
#endif
    }
    // the lowest cost, ties to the lowest candidate index: each subgroup's by subgroup operations
    // into s_mem (once every thread is done reading the sorted keys or bins), then thread 0 over
    // the subgroups' (two barriers, where a tree over the threads took one a halving)
    barrier();
    float sg_best = subgroupMin(best);
    uint sg_c = subgroupMin(best == sg_best ? best_c : 0xFFFFFFFFu);
    if (best == sg_best && best_c == sg_c && sg_c != 0xFFFFFFFFu) S_POS(gl_SubgroupID) = floatBitsToUint(best_x);
    if (subgroupElect()) { S_COST(gl_SubgroupID) = floatBitsToUint(sg_best); S_CAND(gl_SubgroupID) = sg_c; }
    barrier();
    if (t == 0u) {
        float wbest = uintBitsToFloat(S_COST(0));
        uint wc = S_CAND(0);
        float split = uintBitsToFloat(S_POS(0));
        for (uint sg = 1u; sg < gl_NumSubgroups; ++sg) {
            float c = uintBitsToFloat(S_COST(sg));
            if (c < wbest || (c == wbest && S_CAND(sg) < wc)) {
                wbest = c;
                wc = S_CAND(sg);
                split = uintBitsToFloat(S_POS(sg));
            }
        }
        uint axis = decide_split(j, nd, try_split, large, wbest, wc, split);
#ifdef SPLIT_RANKS
        s_dec = uvec2(axis, floatBitsToUint(split));
#endif
    }
#ifdef SPLIT_RANKS
    rank_refs(j, nd);
#endif
}
