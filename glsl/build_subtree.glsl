// build_subtree.glsl: after the levels, one workgroup per subtree root (a node of at most
// BUILD_SUBTREE_MAX references that the levels left as a leaf, see is_subtree; with
// BUILD_FLAG_SUBTREE_BIG the larger roots are build_subtree_big.glsl's) builds the root's
// whole subtree in shared memory, so the deep, small-node part of the tree costs no per-level
// passes over references. A subtree node is a 64-bit mask over its root's references (kept in
// root order, so a node's references are in the order the levels' stable scatter would give
// them). Its split is the exact sweep of build_split_tiny / build_split_mid - the same candidates,
// numbered the same way, the same costs and the same tie rule - so the tree is the one the levels
// would build, numbered per subtree.
// Wide order (`build_wide`, shipped unless BUILD_FLAG_SUBTREE_DEEP): the subtree a level at a
// time, the candidates of every node of the level's frontier (up to ST_F nodes) shared by the
// workgroup's threads, a few barriers a level; its nodes numbered breadth-first. Deep order (the
// flag, and the fallback for a subtree whose frontier outgrows ST_F): a node at a time from a
// depth-first stack, a few barriers a node; numbered depth-first. Which order a subtree takes is
// decided by the subtree alone, so the counting and the write pass number it alike.
// As in Zhou et al.'s small-node stage, the root precomputes for each candidate plane (a bound of
// one of its references) the masks of the references `classify` sends below and above it; a
// node's counts for that plane are then two popcounts of its mask with them, and its children's
// masks two ANDs, so only the root pays for counting.
// Two passes make the placement deterministic: SUBTREE_WRITE undefined (build_subtree_count)
// counts each subtree's nodes and leaf references into scan_refs[root]; after their scan and
// build_subtree_end, the write pass writes at the scanned offsets. The counting pass also keeps
// what it built - nodes in local numbering in shared memory, then copied to a scratch area (the
// levels' reference buffers, free after the last level) - and build_subtree_kept.comp copies it to
// the scanned offsets; a subtree that does not fit (more than ST_OUT_N nodes or ST_OUT_R
// references, or the scratch is full) is built again by SUBTREE_WRITE defined
// (build_subtree_copy), dispatched only where there is one.
// The scratch's layout, the root's load, keeping and copying: build_subtree_io.glsl (shared with
// build_subtree_big.glsl).
#extension GL_KHR_shader_subgroup_arithmetic : require
#ifdef SUBTREE_CLOCK
#extension GL_ARB_shader_clock : require
#endif
// the workgroup size is specialization constant 0 (GpuBuildParams::subtree_wg: 64, 128 or 256)
#define ST_WG gl_WorkGroupSize.x
layout(local_size_x_id = 0, local_size_x = 32) in;
#include "build_common.glsl"

#define ST_N BUILD_SUBTREE_MAX
// a depth-first stack holds one pending node per depth below the root, at most MAX_DEPTH_LIMIT
#define ST_STACK KD_STACK_SIZE

shared uint s_tri[ST_N];
shared float s_lo[3][ST_N];       // the root's references' bounds
shared float s_hi[3][ST_N];
// per candidate plane (axis a, side (0: a reference's min, 1: its max), reference r at
// (2a + side) * ST_N + r): the references below it and above it
shared uvec2 s_below[6u * ST_N];
shared uvec2 s_above[6u * ST_N];
shared uint s_list[ST_N];         // the current node's references (root positions), in order
// the wide order's frontier, two buffers (a level's nodes, the next level's; node f of buffer b
// at FI(b, f)); per node its mask, cell and info (x: depth | bad refines << 16 | 1 << 31 for the
// root; y: tree node index). The frontier holds 32 nodes: the counting pass's shared memory bounds
// how many subtrees an SM holds, and a wider frontier is rare (such a subtree goes deep; either
// order gives the same tree, numbered its own way, and both passes decide alike, so that a
// subtree the write pass builds again is numbered as the counting pass would have kept it).
#define ST_F 32u
// buffer 1 is also the deep order's stack (ST_STACK entries)
#define ST_FB1 (ST_F > ST_STACK ? ST_F : ST_STACK)
#define FI(b, f) ((b) * ST_F + (f))
shared uvec2 s_fmask[ST_F + ST_FB1];
shared vec3 s_fmin[ST_F + ST_FB1];
shared vec3 s_fmax[ST_F + ST_FB1];
shared uvec2 s_finfo[ST_F + ST_FB1];
shared uint s_fcand0[ST_F + 1u];  // exclusive prefix of the frontier's candidate counts
shared uint s_fbest[ST_F];        // per frontier node: its lowest cost (f2o)
shared uint s_fc[ST_F];           // its lowest candidate at that cost
shared uint s_deepest;
shared uint s_cand2[ST_WG];       // wg_exclusive2's second value's scratch
shared uint s_two;                // 2 (the loop-limit probe's bound)
// the deep order's stack: one pending node per depth below the root (frontier buffer 1)
#define s_mask(i) s_fmask[ST_F + (i)]
#define s_bmin(i) s_fmin[ST_F + (i)]
#define s_bmax(i) s_fmax[ST_F + (i)]
#define s_info(i) s_finfo[ST_F + (i)]
#define ST_ROOT_BIT 0x80000000u
shared uint s_top;
shared uint s_nodes;              // nodes this subtree added so far
shared uint s_refs;               // leaf references this subtree added so far
// (room for every subtree of the shared scenes: at 256 and 512, sponza's 39 largest and the
// dragon's 3 were built again by the write pass, whose one subtree at a time made a tail of
// 0.2-0.4 ms; BENCHMARKS.md, twenty-fifth session)
#define ST_OUT_N 512u
#define ST_OUT_R 1536u
#ifndef SUBTREE_WRITE
shared uvec2 s_out_node[ST_OUT_N];   // the subtree's nodes, numbered from 0 (node_base in the write pass)
// its leaf references as root positions (< ST_N), a byte each, four a word (the copy to the
// scratch looks up their triangles): a quarter of the shared memory of triangle indices
shared uint s_out_ref[ST_OUT_R / 4u];
shared uvec2 s_out_root;             // the root's own record, as s_out_node's (ST_NO_ROOT: none yet)
shared uint s_fit;
shared uvec2 s_scratch;              // where the subtree went in the scratch area
#endif

bool in_mask(uvec2 mask, uint r) { return (((r < 32u ? mask.x : mask.y) >> (r & 31u)) & 1u) != 0u; }
// position of root reference r among the node's references
uint rank_in(uvec2 mask, uint r) {
    return r < 32u ? bitCount(mask.x & ((1u << r) - 1u))
                   : bitCount(mask.x) + bitCount(mask.y & ((1u << (r - 32u)) - 1u));
}
uvec2 first_bits(uint n) {
    uint lo = n >= 32u ? 0xFFFFFFFFu : (1u << n) - 1u;
    uint hi = n >= 64u ? 0xFFFFFFFFu : (n > 32u ? (1u << (n - 32u)) - 1u : 0u);
    return uvec2(lo, hi);
}
uint popcount2(uvec2 m) { return bitCount(m.x) + bitCount(m.y); }
// position of the q-th set bit of w (q < bitCount(w))
uint nth_bit32(uint w, uint q) {
    uint pos = 0u;
    for (uint s = 16u; s > 0u; s >>= 1u) {
        uint c = bitCount(w & ((1u << s) - 1u));
        if (q >= c) { q -= c; w >>= s; pos += s; }
    }
    return pos;
}
// the root position of a node's q-th reference (the deep order's s_list[q])
uint nth_ref(uvec2 mask, uint q) {
    uint c = bitCount(mask.x);
    return q < c ? nth_bit32(mask.x, q) : 32u + nth_bit32(mask.y, q - c);
}

// the lowest set bit of a nonzero mask, cleared from it (a node's references in root order)
uint take_lowest(inout uvec2 w) {
    uint r = w.x != 0u ? findLSB(w.x) : 32u + findLSB(w.y);
    if (r < 32u) w.x &= w.x - 1u; else w.y &= w.y - 1u;
    return r;
}

// The SAH cost of a node's candidate c = a * 2m + 2q + side (both orders number them so), whose
// q-th reference is root reference r: its plane at that reference's min (side 0) or max (side 1)
// on axis a, in x; 3.4e38 (never chosen) where the plane is not strictly inside the cell. One
// function for both orders, so that they compute every cost alike.
// (its axis: cand_axis, build_common.glsl) its reference's position q among the node's references
uint cand_q(uint c, uint m) { return (c - cand_axis(c, m) * 2u * m) >> 1u; }
float candidate_cost(uint c, uint m, uint r, uvec2 mask, vec3 bmin, vec3 bmax, vec3 ext, float inv_area,
                     out float x) {
    uint a = cand_axis(c, m), side_ = c & 1u;
    x = side_ == 0u ? s_lo[a][r] : s_hi[a][r];
    float lo = bmin[a], hi = bmax[a];
    if (!(x > lo && x < hi)) return 3.4e38;
    uint e = (2u * a + side_) * ST_N + r;
    uint nb = popcount2(mask & s_below[e]), na = popcount2(mask & s_above[e]);
    return sah(ext, a, lo, hi, x, nb, na, inv_area);
}

// what every thread of the workgroup shares about the subtree being built
uint g, t, n;
BuildNode root;
// SUBTREE_CLOCK (Tuning::subtree_clock, a measurement; the fold variant): thread 0's SM cycles
// from the workgroup's start at each stage (BuildState::subtree_clock), and its frontier levels
#ifdef SUBTREE_CLOCK
uint clk0, clk_levels = 0u, clk_step;
uint clk[4] = uint[4](0u, 0u, 0u, 0u);
uint clk_steps[4] = uint[4](0u, 0u, 0u, 0u);   // a frontier level's four steps, summed
void stamp(uint i) { if (t == 0u) clk[i] = clock2x32ARB().x - clk0; }
// (thread 0, after a barrier: the step since the last one)
void step_stamp(uint i) {
    if (t == 0u) {
        uint now = clock2x32ARB().x;
        clk_steps[i] += now - clk_step;
        clk_step = now;
    }
}
#define STAMP(i) stamp(i)
#define STEP(i) step_stamp(i)
#else
#define STAMP(i)
#define STEP(i)
#endif
#ifdef SUBTREE_WRITE
uint node_base, ref_base;
#endif
#ifndef SUBTREE_WRITE
// the counting pass's leaf reference i (local numbering): root position r kept, and its triangle
void keep_ref(uint i, uint r) { atomicOr(s_out_ref[i >> 2], r << ((i & 3u) * 8u)); }
uint kept_ref(uint i) { return s_tri[(s_out_ref[i >> 2] >> ((i & 3u) * 8u)) & 0xFFu]; }
// (before each build: keep_ref ORs its bytes in)
void clear_kept_refs() {
    for (uint i = t; i < ST_OUT_R / 4u; i += ST_WG) s_out_ref[i] = 0u;
}
#endif
#include "build_subtree_io.glsl"

// Exclusive prefixes over the workgroup of two values a thread, and their totals (every thread
// calls it, once a level; s_cand and s_cand2 its scratch: written before its barrier, read after
// it, and written again only after the level's last barrier).
uvec2 wg_exclusive2(uvec2 v, out uvec2 total) {
    uvec2 sg = subgroupAdd(v);
    uvec2 pre = subgroupExclusiveAdd(v);
    if (subgroupElect()) {
        s_cand[gl_SubgroupID] = sg.x;
        s_cand2[gl_SubgroupID] = sg.y;
    }
    barrier();
    uvec2 off = uvec2(0u), tot = uvec2(0u);
    for (uint i = 0u; i < gl_NumSubgroups; ++i) {
        uvec2 x = uvec2(s_cand[i], s_cand2[i]);
        off += i < gl_SubgroupID ? x : uvec2(0u);
        tot += x;
    }
    total = tot;
    return off + pre;
}

// One thread's result for frontier node f in `sweep`'s pass 0 (its lowest cost) or 1 (its lowest
// candidate at the node's lowest cost).
void sweep_flush(uint f, uint pass, float best, uint best_c) {
    if (pass == 0u && best < 3.4e38) atomicMin(s_fbest[f], f2o(best));
    if (pass == 1u && best_c != 0xFFFFFFFFu) atomicMin(s_fc[f], best_c);
}

// A level of at most ST_KEEP candidates a thread sweeps them once: each thread keeps, per frontier
// node its candidates fall in (ST_KEEP at most), its lowest cost and its lowest candidate at that
// cost (its candidates come in increasing order: the first at the lowest cost); after the lowest
// cost a node is known, a thread whose lowest equals it offers its candidate. A wider level (rare:
// more than ST_KEEP x ST_WG candidates) sweeps twice, computing every cost again (sweep's pass 1).
#define ST_KEEP 4u
uint keep_fc[ST_KEEP];    // per kept run of a thread: its node | its candidate << 8 (local)
float keep_cost[ST_KEEP]; // and that candidate's cost
uint n_kept;

// The end of a thread's run of frontier node f in `sweep`: its result flushed, and where `keep`
// the run kept for offer_kept.
void end_run(uint f, uint pass, bool keep, float best, uint best_c) {
    sweep_flush(f, pass, best, best_c);
    if (keep) {
        keep_fc[n_kept] = f | (best_c << 8);
        keep_cost[n_kept] = best;
        ++n_kept;
    }
}

// A frontier node's candidate loop, pass 0: each thread's lowest cost a node into s_fbest (f2o,
// atomicMin), and where `keep` its runs into keep_fc / keep_cost; pass 1: of the candidates at
// that cost, the lowest index into s_fc. Candidate c of the frontier is node f's local candidate
// c - s_fcand0[f], numbered as the deep order numbers them (a * 2m + 2q + side), and each thread
// takes its candidates in increasing order.
void sweep(uint b, uint total, uint pass, bool keep) {
    uint f = 0u, cur = ST_F, m = 0u;
    uvec2 mask = uvec2(0u);
    vec3 bmin = vec3(0.0), bmax = vec3(0.0), ext = vec3(0.0);
    float inv_area = 0.0, best = 3.4e38;
    uint best_c = 0xFFFFFFFFu;
    n_kept = 0u;
    for (uint c = t; c < total; c += ST_WG) {
        while (s_fcand0[f + 1u] <= c) ++f;
        if (f != cur) {
            if (cur != ST_F) end_run(cur, pass, keep, best, best_c);
            cur = f;
            best = 3.4e38;
            best_c = 0xFFFFFFFFu;
            mask = s_fmask[FI(b, f)];
            bmin = s_fmin[FI(b, f)];
            bmax = s_fmax[FI(b, f)];
            ext = max(bmax - bmin, vec3(0.0));
            inv_area = 1.0 / cell_area(ext);
            m = (s_fcand0[f + 1u] - s_fcand0[f]) / 6u;
        }
        uint lc = c - s_fcand0[f];
        float x;
        float cost = candidate_cost(lc, m, nth_ref(mask, cand_q(lc, m)), mask, bmin, bmax, ext, inv_area, x);
        if (pass == 0u) {
            if (cost < best) { best = cost; best_c = lc; }
        } else if (best_c == 0xFFFFFFFFu && cost < 3.4e38 && f2o(cost) == s_fbest[f]) {
            best_c = lc;
        }
    }
    if (cur != ST_F) end_run(cur, pass, keep, best, best_c);
}

// After a kept sweep's barrier: each kept run at its node's lowest cost offers its candidate.
void offer_kept() {
    for (uint k = 0u; k < ST_KEEP; ++k) {
        if (k >= n_kept) break;
        uint f = keep_fc[k] & 0xFFu;
        float best = keep_cost[k];
        if (best < 3.4e38 && f2o(best) == s_fbest[f]) atomicMin(s_fc[f], keep_fc[k] >> 8);
    }
}

// The wide order: the subtree a level at a time. Returns false (every thread alike) where a
// level's frontier would exceed `cap` nodes; the deep order then builds the subtree again from
// the start (overwriting what this one wrote: its numbering and counts are the deep order's).
// Each thread owns a chunk of the frontier (at most ST_F / ST_WG nodes) for the decisions and
// their scan, so those need no barrier of their own.
bool build_wide(uint cap, out uint deepest) {
    if (t == 0u) {
        s_fmask[FI(0, 0)] = first_bits(n);
        s_fmin[FI(0, 0)] = root.bmin.xyz;
        s_fmax[FI(0, 0)] = root.bmax.xyz;
        s_finfo[FI(0, 0)] = uvec2(root.depth | (root.bad_refines << 16) | ST_ROOT_BIT, root.global_index);
        s_deepest = root.depth;
    }
    // 1: each frontier node's candidates (6m where it is worth splitting) as a prefix over the
    // frontier, s_fcand0; the root's here, its descendants' where their parents split (step 4,
    // the prefix from step 3's scan: no pass over the frontier of its own)
    uint total = worth_splitting_cell(n, root.depth, root.bmin.xyz, root.bmax.xyz) ? 6u * n : 0u;
    if (t == 0u) {
        s_fcand0[0] = 0u;
        s_fcand0[1] = total;
        s_fbest[0] = 0xFFFFFFFFu;
        s_fc[0] = 0xFFFFFFFFu;
    }
#ifndef SUBTREE_WRITE
    clear_kept_refs();
#endif
    barrier();
    uint b = 0u, nf = 1u, nodes = 0u, refs = 0u;
    while (nf > 0u) {
#ifdef SUBTREE_CLOCK
        ++clk_levels;
        if (t == 0u) clk_step = clock2x32ARB().x;
#endif
        uint k = (nf + ST_WG - 1u) / ST_WG, f0 = min(t * k, nf), f1 = min(f0 + k, nf);
        // 2: the lowest cost a node, then the lowest candidate at that cost (the deep order's rule)
        bool once = total <= ST_KEEP * ST_WG;
        sweep(b, total, 0u, once);
        barrier();
        STEP(0);
        if (once) offer_kept();
        else sweep(b, total, 1u, false);
        barrier();
        STEP(1);
        // 3: the decisions of this thread's chunk: leaf references and children, the children's
        // candidates, then their prefixes
        uint outs = 0u, couts = 0u;
        uint code[ST_F / 32u];   // per chunk node: e | bad refines << 16 | axis << 24
        float xs[ST_F / 32u];    // its split position
        uint outv[ST_F / 32u];   // its leaf references | children << 16
        uint cv[ST_F / 32u];     // its children's candidates, below | above << 16
        for (uint f = f0; f < f1; ++f) {
            uvec2 mask = s_fmask[FI(b, f)];
            uvec2 info = s_finfo[FI(b, f)];
            uint m = popcount2(mask), bad = (info.x >> 16) & 0x7FFFu;
            bool try_split = s_fcand0[f + 1u] > s_fcand0[f];
            uint key = s_fbest[f], wc = s_fc[f];
            float wbest = key == 0xFFFFFFFFu ? 3.4e38 : o2f(key);
            uint axis = decide_axis(m, bad, try_split, false, wbest, wc);
            uint e = 0u, cc = 0u;
            float x = 0.0;
            if (axis != BUILD_AXIS_LEAF) {
                uint q = (wc - axis * 2u * m) >> 1u, side_ = wc & 1u, r = nth_ref(mask, q);
                x = side_ == 0u ? s_lo[axis][r] : s_hi[axis][r];
                e = (2u * axis + side_) * ST_N + r;
                // (step 1's rule on each child: its references, depth and cell)
                uint depth = info.x & 0xFFFFu;
                uint m0 = popcount2(mask & s_below[e]), m1 = popcount2(mask & s_above[e]);
                vec3 bmin = s_fmin[FI(b, f)], bmax = s_fmax[FI(b, f)];
                vec3 lo_hi = bmax, hi_lo = bmin;
                lo_hi[axis] = x;
                hi_lo[axis] = x;
                uint c0 = worth_splitting_cell(m0, depth + 1u, bmin, lo_hi) ? 6u * m0 : 0u;
                uint c1 = worth_splitting_cell(m1, depth + 1u, hi_lo, bmax) ? 6u * m1 : 0u;
                cc = c0 | (c1 << 16);
                couts += c0 + c1;
            }
            code[f - f0] = e | (bad << 16) | (axis << 24);
            xs[f - f0] = x;
            cv[f - f0] = cc;
            uint v = axis == BUILD_AXIS_LEAF ? m : (2u << 16);
            outv[f - f0] = v;
            outs += v;
        }
        uvec2 out_total;
        uvec2 at2 = wg_exclusive2(uvec2(outs, couts), out_total);
        STEP(2);
        uint at = at2.x, cat = at2.y;
        uint n_children = out_total.x >> 16, n_refs = out_total.x & 0xFFFFu;
        uint limit = cap;
#ifdef KD_TEST_HOOKS
        if ((pc.flags & BUILD_FLAG_TEST_NARROW) != 0u && (g & 1u) == 1u) limit = 2u;
#endif
        if (n_children > limit) return false;
        // 4: leaves written, interior nodes written and their children on the next frontier
        uint nb_ = b ^ 1u;
        for (uint f = f0; f < f1; ++f) {
            uint off = at;
            at += outv[f - f0];
            uvec2 mask = s_fmask[FI(b, f)];
            uvec2 info = s_finfo[FI(b, f)];
            uint cd = code[f - f0], e = cd & 0xFFFFu, bad = (cd >> 16) & 0xFFu, axis = cd >> 24;
            uint m = popcount2(mask), depth = info.x & 0xFFFFu, idx = info.y;
            bool is_root = (info.x & ST_ROOT_BIT) != 0u;
            if (axis == BUILD_AXIS_LEAF) {
                // (a root that stays a leaf too: the levels wrote its references where the tree's
                // leaves do not go, build_emit_scatter.glsl)
                uint refs_before = refs + (off & 0xFFFFu);
#ifdef SUBTREE_WRITE
                uint first = ref_base + refs_before;
                uvec2 w = mask;
                for (uint q = 0u; q < m; ++q) tree_refs[first + q] = s_tri[take_lowest(w)];
                tree_nodes[idx] = KdNode(first, (m << 2) | KD_LEAF);
#else
                if (refs_before + m <= ST_OUT_R && (is_root || idx < ST_OUT_N)) {
                    uvec2 w = mask;
                    for (uint q = 0u; q < m; ++q) keep_ref(refs_before + q, take_lowest(w));
                    if (is_root) s_out_root = uvec2(refs_before, (m << 2) | KD_LEAF);
                    else s_out_node[idx] = uvec2(refs_before, (m << 2) | KD_LEAF);
                } else {
                    s_fit = 0u;
                }
#endif
                continue;
            }
            uint ci = nodes + (off >> 16);
            float split = xs[f - f0];
#ifdef SUBTREE_WRITE
            uint cg = node_base + ci;
            tree_nodes[idx] = KdNode(floatBitsToUint(split), (cg << 2) | axis);
#else
            uint cg = ci;   // local numbering
            if (is_root) s_out_root = uvec2(floatBitsToUint(split), (cg << 2) | axis);
            else if (idx < ST_OUT_N) s_out_node[idx] = uvec2(floatBitsToUint(split), (cg << 2) | axis);
            if (ci + 2u > ST_OUT_N) s_fit = 0u;
#endif
            vec3 bmin = s_fmin[FI(b, f)], bmax = s_fmax[FI(b, f)];
            vec3 lo_hi = bmax, hi_lo = bmin;
            lo_hi[axis] = split;
            hi_lo[axis] = split;
            uint p = off >> 16, child_info = (depth + 1u) | (bad << 16);
            s_fmask[FI(nb_, p)] = mask & s_below[e];
            s_fmin[FI(nb_, p)] = bmin;
            s_fmax[FI(nb_, p)] = lo_hi;
            s_finfo[FI(nb_, p)] = uvec2(child_info, cg);
            s_fmask[FI(nb_, p + 1u)] = mask & s_above[e];
            s_fmin[FI(nb_, p + 1u)] = hi_lo;
            s_fmax[FI(nb_, p + 1u)] = bmax;
            s_finfo[FI(nb_, p + 1u)] = uvec2(child_info, cg + 1u);
            uint cc = cv[f - f0];
            s_fcand0[p] = cat;
            s_fcand0[p + 1u] = cat + (cc & 0xFFFFu);
            cat += (cc & 0xFFFFu) + (cc >> 16);
            s_fbest[p] = 0xFFFFFFFFu;
            s_fbest[p + 1u] = 0xFFFFFFFFu;
            s_fc[p] = 0xFFFFFFFFu;
            s_fc[p + 1u] = 0xFFFFFFFFu;
            atomicMax(s_deepest, depth + 1u);
        }
        if (t == 0u) s_fcand0[n_children] = out_total.y;
        total = out_total.y;
        barrier();
        STEP(3);
        nodes += n_children;
        refs += n_refs;
        nf = n_children;
        b = nb_;
    }
    if (t == 0u) {
        s_nodes = nodes;
        s_refs = refs;
    }
    barrier();
    deepest = s_deepest;
    return true;
}

// The deep order: a node at a time from a depth-first stack (the below child first).
uint build_deep() {
    if (t == 0u) {
        s_top = 1u;
        s_nodes = 0u;
        s_refs = 0u;
        s_mask(0) = first_bits(n);
        s_bmin(0) = root.bmin.xyz;
        s_bmax(0) = root.bmax.xyz;
        s_info(0) = uvec2(root.depth | (root.bad_refines << 16) | ST_ROOT_BIT, root.global_index);
#ifndef SUBTREE_WRITE
        s_fit = 1u;
        s_out_root = uvec2(0u, ST_NO_ROOT);
#endif
    }
#ifndef SUBTREE_WRITE
    clear_kept_refs();
#endif
    uint deepest = root.depth;
    barrier();
    for (;;) {
        // A: the node on top of the stack and the list of its references
        uint top = s_top;
        if (top == 0u) break;
        uvec2 mask = s_mask(top - 1u);
        vec3 bmin = s_bmin(top - 1u), bmax = s_bmax(top - 1u);
        uvec2 info = s_info(top - 1u);
        uint depth = info.x & 0xFFFFu;
        bool is_root = (info.x & ST_ROOT_BIT) != 0u;
        uint refs_before = s_refs;
        uint m = popcount2(mask);
        for (uint r = t; r < n; r += ST_WG)
            if (in_mask(mask, r)) s_list[rank_in(mask, r)] = r;
        vec3 ext = max(bmax - bmin, vec3(0.0));
        float area = cell_area(ext);
        bool try_split = worth_splitting_cell(m, depth, bmin, bmax) && top < ST_STACK;
        deepest = max(deepest, depth);
        barrier();
        // B: candidate c = a * 2m + 2q + side (q: the node's q-th reference), one per thread in turn
        float best = 3.4e38;
        uint best_c = 0xFFFFFFFFu;
        float best_x = 0.0;
        if (try_split) {
            float inv_area = 1.0 / area;
            for (uint c = t; c < 6u * m; c += ST_WG) {
                float x;
                float cost = candidate_cost(c, m, s_list[cand_q(c, m)], mask, bmin, bmax, ext, inv_area, x);
                // a thread's candidates come in increasing order: ties keep the first
                if (cost < best) { best = cost; best_c = c; best_x = x; }
            }
        }
        // the lowest cost, ties to the lowest candidate index: per subgroup, then across them
        sg_best_publish(best, best_c, best_x);
        barrier();
        // C: the decision (every thread the same); a leaf's references written
        float wbest, split;
        uint wc;
        wg_best(wbest, wc, split);
        uint bad = (info.x >> 16) & 0x7FFFu;
        uint axis = decide_axis(m, bad, try_split, false, wbest, wc);
#ifdef SUBTREE_WRITE
        if (axis == BUILD_AXIS_LEAF) {
            uint first = ref_base + refs_before;
            for (uint q = t; q < m; q += ST_WG) tree_refs[first + q] = s_tri[s_list[q]];
            if (t == 0u) tree_nodes[info.y] = KdNode(first, (m << 2) | KD_LEAF);
        }
#else
        // the same, kept in local numbering (info.y: the node's index from 0)
        // (the root's record in s_out_root)
        if (axis == BUILD_AXIS_LEAF && s_fit != 0u) {
            if (refs_before + m <= ST_OUT_R && (is_root || info.y < ST_OUT_N)) {
                for (uint q = t; q < m; q += ST_WG) keep_ref(refs_before + q, s_list[q]);
                if (t == 0u && is_root) s_out_root = uvec2(refs_before, (m << 2) | KD_LEAF);
                else if (t == 0u) s_out_node[info.y] = uvec2(refs_before, (m << 2) | KD_LEAF);
            } else if (t == 0u) s_fit = 0u;
        }
#endif
        // D: thread 0 pops the node, or replaces it with its children
        if (t == 0u) {
            if (axis == BUILD_AXIS_LEAF) {
                s_refs = refs_before + m;
                s_top = top - 1u;
            } else {
                uint q = (wc - axis * 2u * m) >> 1u;
                uint e = (2u * axis + (wc & 1u)) * ST_N + s_list[q];
                uint ci = s_nodes;
                s_nodes = ci + 2u;
#ifdef SUBTREE_WRITE
                uint cg = node_base + ci;
                tree_nodes[info.y] = KdNode(floatBitsToUint(split), (cg << 2) | axis);
#else
                uint cg = ci;   // local numbering
                if (is_root) s_out_root = uvec2(floatBitsToUint(split), (cg << 2) | axis);
                else if (info.y < ST_OUT_N) s_out_node[info.y] = uvec2(floatBitsToUint(split), (cg << 2) | axis);
                if (ci + 2u > ST_OUT_N) s_fit = 0u;
#endif
                vec3 lo_hi = bmax, hi_lo = bmin;
                lo_hi[axis] = split;
                hi_lo[axis] = split;
                uint child_info = (depth + 1u) | (bad << 16);
                // the above child replaces the node; the below child goes on top (built first)
                s_mask(top - 1u) = mask & s_above[e];
                s_bmin(top - 1u) = hi_lo;
                s_bmax(top - 1u) = bmax;
                s_info(top - 1u) = uvec2(child_info, cg + 1u);
                s_mask(top) = mask & s_below[e];
                s_bmin(top) = bmin;
                s_bmax(top) = lo_hi;
                s_info(top) = uvec2(child_info, cg);
                s_top = top + 1u;
            }
        }
        barrier();
    }
    return deepest;
}

// The subtree of root g (g and t set): counted and kept (the counting pass) or written.
void build_root() {
    if (g >= st.subtrees) return;
#ifdef SUBTREE_WRITE
    // (the counting pass kept this subtree: build_subtree_kept.comp copies it; this dispatch,
    // over every root, runs only where some other one was not kept)
    if (st.overflow != 0u || subtree_kept(g)) return;
    uvec2 offs = scan_refs[g];   // exclusive prefix over the roots of (nodes, leaf refs)
    node_base = st.subtree_node_base + offs.x;
    ref_base = st.subtree_ref_base + offs.y;
#endif
    root = subtree_roots[g];
    // (build_subtree_big.glsl takes the larger roots of BUILD_FLAG_SUBTREE_BIG)
    if (root.ref_count > ST_N) return;
    n = min(root.ref_count, ST_N);
    load_root();
#ifndef SUBTREE_WRITE
    if (t == 0u) {
        s_fit = 1u;
        s_out_root = uvec2(0u, ST_NO_ROOT);
    }
#endif
    barrier();
    STAMP(0);
    // every candidate plane's below / above masks (the `classify` rule, as the level kernels count)
    // (over the 6n planes the root has, not 6 ST_N: every thread takes one of them in turn)
    for (uint i = t; i < 6u * n; i += ST_WG) {
        uint as_ = i / n, r = i - as_ * n, a = as_ >> 1u, e = as_ * ST_N + r;
        float x = (as_ & 1u) == 0u ? s_lo[a][r] : s_hi[a][r];
        uvec2 below = uvec2(0u), above = uvec2(0u);
        // (each word's references in a loop of its own: no branch on the word a reference)
        for (uint q = 0u; q < min(n, 32u); ++q) {
            bvec2 sd = classify(s_lo[a][q], s_hi[a][q], x);
            below.x |= sd.x ? 1u << q : 0u;
            above.x |= sd.y ? 1u << q : 0u;
        }
        for (uint q = 32u; q < n; ++q) {
            bvec2 sd = classify(s_lo[a][q], s_hi[a][q], x);
            below.y |= sd.x ? 1u << (q - 32u) : 0u;
            above.y |= sd.y ? 1u << (q - 32u) : 0u;
        }
        s_below[e] = below;
        s_above[e] = above;
    }
    barrier();
    STAMP(1);
    uint deepest;
    bool wide = (pc.flags & BUILD_FLAG_SUBTREE_DEEP) == 0u && build_wide(ST_F, deepest);
    if (!wide) {
        barrier();   // (after a wide attempt: every thread done with the frontier the stack reuses)
        deepest = build_deep();
    }
    flag_loop_cut(false);
    STAMP(2);
#ifdef SUBTREE_WRITE
    if (t == 0u) atomicMax(st.subtree_depth, deepest);
#else
    count_and_keep(deepest);
#endif
    STAMP(3);
}

#ifdef SUBTREE_FOLD
#ifdef SUBTREE_WRITE
#error "SUBTREE_FOLD is a variant of the counting pass"
#endif
#include "last_workgroup.glsl"
// build_subtree_count_fold (`Tuning::subtree_fold`: at most BUILD_SUBTREE_FOLD_MAX roots, no big
// roots' kernel beside it): the counting pass's last workgroup does what the roots' scan and
// build_subtree_end would, two dispatches and two barriers later: the exclusive scan of the
// roots' counts in place, their totals at scan_refs[st.subtrees], and `subtree_place`. The
// counts are read by atomics, as count_and_keep writes them in this variant: scan_refs is not
// coherent.
void fold_place() {
    uint roots = st.subtrees;
    uvec2 carry = uvec2(0u);
    for (uint c = 0u; c < roots; c += ST_WG) {
        uint i = c + t;
        uvec2 v = i < roots ? uvec2(atomicAdd(scan_refs[i].x, 0u), atomicAdd(scan_refs[i].y, 0u)) : uvec2(0u);
        uvec2 total;
        uvec2 pre = wg_exclusive2(v, total);
        if (i < roots) scan_refs[i] = carry + pre;
        carry += total;
        barrier();
    }
    if (t == 0u) {
        scan_refs[roots] = carry;
        subtree_place(carry);
    }
}
#endif

void main() {
    g = group_id();
    t = gl_LocalInvocationID.x;
#ifdef SUBTREE_CLOCK
    clk0 = clock2x32ARB().x;
#endif
    build_root();
#ifdef SUBTREE_CLOCK
    // (the workgroups with a root: a dispatch may have more)
    if (t == 0u && g < st.subtrees) {
        for (uint i = 0u; i < 4u; ++i) atomicMax(st.subtree_clock[i], clk[i]);
        atomicMax(st.subtree_clock[5], clk_levels);
        for (uint i = 0u; i < 4u; ++i) atomicMax(st.subtree_clock[8u + i], clk_steps[i]);
        atomicAdd(st.subtree_clock[6], 1u);
    }
#endif
#ifdef SUBTREE_FOLD
    if (last_workgroup()) {
        fold_place();
#ifdef SUBTREE_CLOCK
        if (t == 0u) {
            st.subtree_clock[4] = clock2x32ARB().x - clk0;
            st.subtree_clock[7] = clk[2];
        }
#endif
    }
#endif
}
