// trace_steal.glsl (trace.glsl with KD_STEAL: the benchmark's `trace=steal`): the trace kernel with
// the lanes of a subgroup sharing their rays' work. Why: on the H100 a trace takes about as long as
// its longest ray's chain of dependent steps (BENCHMARKS.md, twenty-fourth session: about 1 us a
// step, whatever the mean), so a warp whose other lanes are done waits on one ray. Here a lane with
// no work takes the bottom entry of a busy lane's stack (the farthest pending subtree, the largest
// piece of its remaining work) and traverses it for that ray; the results meet in the ray's own
// lane.
//
// The same hits as the sequential kernel, bit for bit: each task (a ray's whole traversal, or a
// subtree taken from one) holds a range of the ray's traversal order ([key, key + 2^kw)); a donor
// keeps the lower half of its range and gives the upper half with its bottom entry, whose subtree
// the sequential order visits after everything else the donor holds. A ray's hits are ordered by
// t, then by key (closest hit), or by key alone (any hit: the first hit in traversal order), so
// the winner is the hit the sequential loop keeps: a task stops where the sequential loop would
// have, for a hit that comes before its whole range, and a task whose range comes before a hit's
// still accepts a hit at the same t (`kd_st_next_up`). Where they meet (after each leaf and pop of
// every lane, in uniform control flow) the lanes reduce each helped ray's best hit into its lane
// and tighten its tasks' limits, then pair idle lanes with donors.
#ifndef KD_LEAF_TRIS
#error "trace=steal reads the leaf triangles"
#endif
#ifdef KD_COUNT
#error "trace=steal has no counting kernel"
#endif

#define KD_ST_MASK (KD_STACK_SIZE - 1u)
#define KD_ST_NONE 0xFFFFFFFFu

// an order-preserving map of floats onto uints, and back
uint kd_st_f2o(float f) {
    uint u = floatBitsToUint(f);
    return (u & 0x80000000u) != 0u ? ~u : (u | 0x80000000u);
}
// the least float above a finite f
float kd_st_next_up(float f) {
    uint u = floatBitsToUint(f);
    if (f > 0.0) return uintBitsToFloat(u + 1u);
    if (f < 0.0) return uintBitsToFloat(u - 1u);
    return uintBitsToFloat(1u);
}
bool kd_st_none(bool b) { return subgroupBallotBitCount(subgroupBallot(b)) == 0u; }
// the lane of the q-th set bit of a ballot (q below its count)
uint kd_st_nth_lane(uvec4 b, uint q) {
    for (uint w = 0u; w < 4u; ++w) {
        uint c = bitCount(b[w]);
        if (q < c) {
            uint x = b[w], pos = 0u;
            for (uint s = 16u; s > 0u; s >>= 1u) {
                uint n = bitCount(x & ((1u << s) - 1u));
                if (q >= n) { q -= n; x >>= s; pos += s; }
            }
            return 32u * w + pos;
        }
        q -= c;
    }
    return 0u;
}

// Whether hit (ot, key) orders before (ot2, key2): ot is KD_ST_NONE for no hit, 0 for a fault, 1
// for any hit of an any-hit ray, else kd_st_f2o(t).
bool kd_st_before(uint ot, uint key, uint ot2, uint key2) {
    return ot < ot2 || (ot == ot2 && key < key2);
}

void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    uint lane = gl_SubgroupInvocationID;
    bool any_hit = (pc.flags & TRACE_FLAG_ANY_HIT) != 0u;
    bool cull_back = (pc.flags & TRACE_FLAG_CULL_BACK) != 0u;
    // this lane's own ray (every lane stays to the end: the others may read it)
    vec3 o = vec3(0.0), d = vec3(0.0, 0.0, 1.0);
    float tmin = 0.0, tmax = -1.0;
    bool valid = false;
    if (pc.mode == TRACE_MODE_CAMERA) {
        uint tiles_x = (pc.width + 7u) / 8u;
        uint tile = i / 64u, k = i % 64u;
        uint x = (tile % tiles_x) * 8u + k % 8u, y = (tile / tiles_x) * 8u + k / 8u;
        if (x < pc.width && y < pc.height) {
            valid = true;
            i = y * pc.width + x;
            o = pc.eye.xyz;
            d = normalize(pc.lower_left.xyz + (float(x) + 0.5) * pc.du.xyz + (float(y) + 0.5) * pc.dv.xyz);
            tmin = 0.0;
            tmax = 3.0e38;
        }
    } else if (i < pc.ray_count) {
        valid = true;
        Ray r = rays[i];
        o = r.org_tmin.xyz; tmin = r.org_tmin.w;
        d = r.dir_tmax.xyz; tmax = r.dir_tmax.w;
    }
    KdView view = kd_root_view();
    uint node_count = view.node_count, ref_count = view.ref_count, tri_count = view.tri_count;
    // the ray's best hit so far (its own task's and those its helpers delivered)
    uint res_ot = KD_ST_NONE, res_key = 0u, res_prim = KD_MISS;
    float res_t = -1.0;
    vec2 res_uv = vec2(0.0);

    // the task: whose ray (tr), its order range, the ray's constants, its traversal state and its
    // best hit (prim_hit, t_hit, uv_hit; closest bounds the tests and the pops)
    bool busy = false, pending = false;
    uint tr = lane, key = 0u, kw = 31u;
    vec3 to = o, td = d, tinv = vec3(0.0);
    float ttmin = tmin;
    KdRayPre tpre = KdRayPre(0u, 1u, 2u, 0.0, 0.0, 1.0);
    float closest = tmax, t_hit = -1.0, tn = 0.0, tf = 0.0;
    uint prim_hit = KD_MISS;
    vec2 uv_hit = vec2(0.0);
    KdNode nd = KdNode(0u, KD_LEAF);
    uint sp = 0u, sb = 0u, step = 0u;
    uint stack_node[KD_STACK_SIZE];
    float stack_t0[KD_STACK_SIZE];
    float stack_t1[KD_STACK_SIZE];

    if (valid && tmax >= tmin && view.bmin.x <= view.bmax.x && node_count > 0u) {
        // clip to the root cell (kd_trace_view's rule)
        float t0 = tmin, t1 = tmax;
        bool miss = false;
        for (uint k = 0u; k < 3u; ++k) {
            float lo = view.bmin[k], hi = view.bmax[k];
            if (d[k] == 0.0) {
                if (o[k] < lo || o[k] > hi) miss = true;
                tinv[k] = 0.0;
            } else {
                tinv[k] = 1.0 / d[k];
                float ta = (lo - o[k]) * tinv[k];
                float tb = (hi - o[k]) * tinv[k];
                if (ta > tb) { float s = ta; ta = tb; tb = s; }
                t0 = max(t0, ta - abs(ta) * KD_T_SLACK);
                t1 = min(t1, tb + abs(tb) * KD_T_SLACK);
            }
        }
        if (!miss && t0 <= t1) {
            tpre = kd_ray_pre(d);
            busy = true;
            tn = t0; tf = t1;
            nd = kd_fetch(view, 0u);
        }
    }

    for (uint it = 0u; it < KD_MAX_STEPS; ++it) {
        // 1. a leaf's worth of the task: down to a leaf, its tests, the pop
        if (busy) {
            bool fault = false;
            uint kind = nd.b & 3u;
            while (kind != KD_LEAF) {
                uint axis = kind;
                uint below = nd.b >> 2;
                float split = uintBitsToFloat(nd.a);
                float oa = to[axis], da = td[axis];
                bool below_first = (oa < split) || (oa == split && da <= 0.0);
                uint near_c = below_first ? below : below + 1u;
                uint far_c = below_first ? below + 1u : below;
                bool go_near, go_far;
                float near_t1 = tf, far_t0 = tn;
                if (da == 0.0) {
                    go_near = true;
                    go_far = (oa == split);
                } else {
                    float tp = (split - oa) * tinv[axis];
                    float slack = abs(tp) * KD_T_SLACK;
                    if (tp <= 0.0) {
                        go_near = true;
                        go_far = false;
                    } else {
                        near_t1 = min(tf, tp + slack);
                        far_t0 = max(tn, tp - slack);
                        go_near = near_t1 >= tn;
                        go_far = far_t0 <= tf;
                    }
                }
                uint next;
                if (go_near && go_far) {
                    if (sp - sb >= KD_STACK_SIZE || below + 1u >= node_count) { fault = true; break; }
                    uint e = sp & KD_ST_MASK;
                    stack_node[e] = far_c; stack_t0[e] = far_t0; stack_t1[e] = tf;
                    ++sp;
                    next = near_c; tf = near_t1;
                } else if (go_near) {
                    next = near_c; tf = near_t1;
                } else if (go_far) {
                    next = far_c; tn = far_t0;
                } else {
                    break;
                }
                if (next >= node_count) { fault = true; break; }
                nd = kd_fetch(view, next);
                ++step;
                if (step >= KD_MAX_STEPS) { fault = true; break; }
                kind = nd.b & 3u;
            }
            bool done = false;
            if (!fault && kind == KD_LEAF) {
                uint first = nd.a;
                uint count = nd.b >> 2;
                if (first > ref_count || count > ref_count - first) fault = true;
                for (uint k = 0u; k < count && !fault; ++k) {
                    uint cell = 3u * (view.ref_base + first + k);
                    uvec4 c0 = kd_leaf_tris[cell];
                    uvec4 c1 = kd_leaf_tris[cell + 1u];
                    uvec4 c2 = kd_leaf_tris[cell + 2u];
                    uint prim = c0.w;
                    if (prim >= tri_count) { fault = true; break; }
                    vec3 v0 = uintBitsToFloat(c0.xyz), v1 = uintBitsToFloat(c1.xyz), v2 = uintBitsToFloat(c2.xyz);
                    float t;
                    vec2 uv;
                    if (kd_intersect_cull(to, tpre, v0, v1, v2, ttmin, closest, cull_back, t, uv)) {
                        closest = t;
                        prim_hit = prim;
                        t_hit = t;
                        uv_hit = uv;
                        if (any_hit) { done = true; break; }
                    }
                }
            }
            if (fault) {
                prim_hit = KD_FAULT;
                done = true;
            }
            if (!done) {
                // pop the next pending node whose interval can still hold a hit the ray keeps
                done = true;
                while (sp > sb) {
                    --sp;
                    uint e = sp & KD_ST_MASK;
                    if (stack_t0[e] <= closest) {
                        uint nx = stack_node[e];
                        if (nx >= node_count) { prim_hit = KD_FAULT; break; }
                        nd = kd_fetch(view, nx);
                        tn = stack_t0[e]; tf = stack_t1[e];
                        done = false;
                        break;
                    }
                }
            }
            if (done) {
                busy = false;
                if (tr == lane) {
                    // the lane's own ray: its result directly
                    uint ot = prim_hit == KD_FAULT ? 0u
                            : (prim_hit == KD_MISS ? KD_ST_NONE : (any_hit ? 1u : kd_st_f2o(t_hit)));
                    if (kd_st_before(ot, key, res_ot, res_key)) {
                        res_ot = ot; res_key = key; res_prim = prim_hit; res_t = t_hit; res_uv = uv_hit;
                    }
                } else {
                    pending = true;
                }
            }
        }

        // 2. each ray that has a task in another lane: its best hit into its lane, its tasks'
        // limits tightened to it (one ray at a time, the lowest lane first)
        bool foreign = (busy || pending) && tr != lane;
        if (!kd_st_none(foreign)) {
            bool todo = foreign;
            for (uint round = 0u; round < gl_SubgroupSize && !kd_st_none(todo); ++round) {
                uint r = subgroupMin(todo ? tr : KD_ST_NONE);
                // this lane's candidate for ray r: its result as r's lane, its task's best
                uint cot = KD_ST_NONE, ckey = 0u, cprim = KD_MISS;
                float ct = -1.0;
                vec2 cuv = vec2(0.0);
                if (lane == r) { cot = res_ot; ckey = res_key; cprim = res_prim; ct = res_t; cuv = res_uv; }
                if (tr == r && (busy || pending) && prim_hit != KD_MISS) {
                    uint ot = prim_hit == KD_FAULT ? 0u : (any_hit ? 1u : kd_st_f2o(t_hit));
                    if (kd_st_before(ot, key, cot, ckey)) { cot = ot; ckey = key; cprim = prim_hit; ct = t_hit; cuv = uv_hit; }
                }
                uint bt = subgroupMin(cot);
                uint bk = subgroupMin(cot == bt ? ckey : KD_ST_NONE);
                if (bt != KD_ST_NONE) {
                    uint win = subgroupBallotFindLSB(subgroupBallot(cot == bt && ckey == bk));
                    float wt = subgroupShuffle(ct, win);
                    uint wp = subgroupShuffle(cprim, win);
                    vec2 wuv = subgroupShuffle(cuv, win);
                    if (lane == r) { res_ot = bt; res_key = bk; res_prim = wp; res_t = wt; res_uv = wuv; }
                    if (tr == r && busy) {
                        if (bt == 0u || (any_hit && bk < key)) {
                            // a fault, or an earlier hit of an any-hit ray: nothing left to find
                            busy = false;
                        } else if (!any_hit && bk != key) {
                            // a hit of another task: only a hit before it counts (at the same t if
                            // this task's range comes first)
                            closest = min(closest, bk < key ? wt : kd_st_next_up(wt));
                        }
                    }
                }
                if (tr == r) todo = false;
            }
            pending = false;
        }

        // 3. done when no lane has work
        if (kd_st_none(busy)) break;

        // 4. idle lanes take the bottom entries of busy lanes' stacks, the q-th idle lane the q-th
        // donor's
        bool idle = !busy;
        bool donor = busy && sp > sb && kw >= 1u;
        uvec4 ib = subgroupBallot(idle), db = subgroupBallot(donor);
        uint ni = subgroupBallotBitCount(ib), ndn = subgroupBallotBitCount(db);
        if (ni > 0u && ndn > 0u) {
            uint pairs = min(ni, ndn);
            uint q = subgroupBallotExclusiveBitCount(ib);
            uint qd = subgroupBallotExclusiveBitCount(db);
            bool take = idle && q < pairs;
            uint src = take ? kd_st_nth_lane(db, q) : lane;
            uint g_node = 0u;
            float g_t0 = 0.0, g_t1 = 0.0;
            if (donor) {
                uint e = sb & KD_ST_MASK;
                g_node = stack_node[e]; g_t0 = stack_t0[e]; g_t1 = stack_t1[e];
            }
            uint s_node = subgroupShuffle(g_node, src);
            float s_t0 = subgroupShuffle(g_t0, src), s_t1 = subgroupShuffle(g_t1, src);
            uint s_tr = subgroupShuffle(tr, src), s_key = subgroupShuffle(key, src), s_kw = subgroupShuffle(kw, src);
            float s_closest = subgroupShuffle(closest, src), s_tmin = subgroupShuffle(ttmin, src);
            vec3 s_o = subgroupShuffle(to, src), s_d = subgroupShuffle(td, src), s_inv = subgroupShuffle(tinv, src);
            uint s_k = subgroupShuffle(tpre.kx | (tpre.ky << 2) | (tpre.kz << 4), src);
            vec3 s_s = subgroupShuffle(vec3(tpre.sx, tpre.sy, tpre.sz), src);
            if (donor && qd < pairs) {
                // the donor keeps the lower half of its range
                ++sb;
                --kw;
            }
            if (take) {
                busy = true;
                tr = s_tr; kw = s_kw - 1u; key = s_key + (1u << kw);
                to = s_o; td = s_d; tinv = s_inv; ttmin = s_tmin;
                tpre = KdRayPre(s_k & 3u, (s_k >> 2) & 3u, (s_k >> 4) & 3u, s_s.x, s_s.y, s_s.z);
                closest = s_closest;
                prim_hit = KD_MISS; t_hit = -1.0; uv_hit = vec2(0.0);
                sp = 0u; sb = 0u; step = 0u;
                tn = s_t0; tf = s_t1;
                if (s_node >= node_count) {
                    prim_hit = KD_FAULT;
                    nd = KdNode(0u, KD_LEAF);
                    busy = false;
                    pending = true;
                } else {
                    nd = kd_fetch(view, s_node);
                }
            }
        }
    }
    if (busy) res_prim = KD_FAULT;  // (past the iteration bound)

    if (valid) {
        Hit h;
        h.u = 0.0; h.v = 0.0;
        if (!(tmax >= tmin)) {
            h.t = -1.0; h.prim = KD_SKIPPED;
        } else {
            float t = res_t;
#ifdef KD_REFINE_T
            // (kd_trace_view returns an any-hit ray's first hit unrefined)
            if (res_prim < KD_SKIPPED && !any_hit) t = kd_refine_t(view, o, d, res_prim, t);
#endif
            h.t = t; h.prim = res_prim; h.u = res_uv.x; h.v = res_uv.y;
            if (res_prim == KD_MISS || res_prim == KD_FAULT) { h.u = 0.0; h.v = 0.0; }
        }
        hits[i] = h;
    }
}
